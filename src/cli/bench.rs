//! `terrasim bench`: the speed benchmark on the peer bench's cases.

use std::path::PathBuf;

use crate::tools::bench::{self, Case};
use crate::tools::memory;
use anyhow::Context as _;

/// Speed benchmark on the peer bench's cases, recording off and on.
#[derive(clap::Args)]
pub(super) struct Args {
    /// Cases to run, e.g. "abcd" (e, 1000 robots on flat ground, is not
    /// in the peer bench and not run by default).
    #[arg(long, default_value = "abcd")]
    cases: String,
    /// Robot variant: 4wd or 2wd.
    #[arg(long, default_value = "4wd")]
    robot: String,
    /// Runs per case (the median is reported).
    #[arg(long, default_value_t = 3)]
    runs: usize,
    /// Simulated seconds per run.
    #[arg(long, default_value_t = 20.0)]
    seconds: f64,
    /// Also append the results as JSON lines to this file.
    #[arg(long)]
    json: Option<PathBuf>,
    /// Internal: run one case in this process and print its JSON.
    #[arg(long, hide = true)]
    one: Option<String>,
    /// Internal: with --one, record MCAP.
    #[arg(long, hide = true)]
    record: bool,
    /// Instead of the robot cases: the soil tables' build time and per-evaluation cost.
    #[arg(long)]
    soil: bool,
    /// Instead of the robot cases: what soil memory costs (`ruts_4wd`
    /// with `[deformation]` on and off, alternated; `--runs`, `--seconds`).
    #[arg(long)]
    deformation: bool,
    /// Instead of the speed cases: peak memory of whole runs against
    /// simulated time (`--memory-seconds`), robots (`--memory-robots`) and
    /// recording (MCAP and plots off, then on).
    #[arg(long)]
    memory: bool,
    /// With --memory: simulated durations, s.
    #[arg(long, value_delimiter = ',', default_value = "60,600,3600")]
    memory_seconds: Vec<f64>,
    /// With --memory: robot counts (1 and 3: fig10_on_ekbf; more: circling
    /// robots on flat ground).
    #[arg(long, value_delimiter = ',', default_value = "1,3,100")]
    memory_robots: Vec<usize>,
    /// Instead of the speed cases: the study machinery's cost (plan and
    /// merge of 10^4 runs, a run's overhead beyond the simulation).
    #[arg(long)]
    study: bool,
    /// Instead of the peer cases: how the cost grows with the team, robots
    /// on flat ground (case e's layout) at each of these counts, recording
    /// off (`--runs`, `--seconds`).
    #[arg(long, value_delimiter = ',', num_args = 0.., default_missing_value = "10,100,1000")]
    scaling: Option<Vec<usize>>,
    /// Simulation threads: with one count, every case runs on it; with
    /// several (`1,2`), instead of the peer table, each case runs at every
    /// count, recording off, with its speedup over the first (run it
    /// without `taskset`: the threads need the cores).
    #[arg(long, value_delimiter = ',', default_value = "1",
          value_parser = clap::builder::RangedU64ValueParser::<usize>::new().range(1..=4096))]
    threads: Vec<usize>,
    /// Also run MuJoCo on each peer case, once at the start of every round,
    /// with the peer bench's own script in this folder (default:
    /// ../shared/peer-bench beside the repository; `$TERRASIM_PYTHON` or
    /// python3 with the `mujoco` package), and print terrasim's rtf over
    /// MuJoCo's (the median of the rounds' ratios).
    #[arg(long, value_name = "DIR")]
    // `--peer` alone is Some(None): clap's form for a flag with an optional value.
    peer: Option<Option<PathBuf>>,
    /// Internal: run one memory case (ROBOTS:SECONDS[:rec]) in this process.
    #[arg(long, hide = true)]
    memory_one: Option<String>,
}

impl Args {
    /// Run it.
    pub(super) fn exec(self) -> anyhow::Result<()> {
        let repo = super::repo_root();
        if self.soil {
            return soil(&repo);
        }
        if self.deformation {
            return self.deformation_figures(&repo);
        }
        if let Some(spec) = &self.memory_one {
            let (robots, seconds, rec) = memory::parse_spec(spec).with_context(|| {
                format!("--memory-one: expected ROBOTS:SECONDS[:rec], got {spec}")
            })?;
            let out = crate::contain::scratch("terrasim-memory-")?;
            let r = memory::run_case(robots, seconds, rec, &repo, out.path());
            drop(out);
            outln!("{}", serde_json::to_string(&r?)?);
            return Ok(());
        }
        if self.memory {
            return self.memory_table();
        }
        if let Some(counts) = &self.scaling {
            return self.scaling_table(counts);
        }
        if self.study {
            return study_figures(&repo);
        }
        let four_wd = match self.robot.as_str() {
            "4wd" => true,
            "2wd" => false,
            other => anyhow::bail!("--robot: expected 4wd or 2wd, got {other}"),
        };
        let setup = bench::Setup {
            robot: if four_wd { "4wd" } else { "2wd" },
            recording: self.record,
            runs: self.runs,
            seconds: self.seconds,
            threads: if self.threads.len() == 1 {
                self.threads[0]
            } else {
                1
            },
        };
        if let Some(c) = &self.one {
            let case = Case::parse(c)
                .with_context(|| format!("--one: expected a, b, c, d or e, got {c}"))?;
            let scratch = crate::contain::scratch("terrasim-bench-")?;
            let r = bench::run_case(case, &setup, &repo, scratch.path())?;
            outln!("{}", serde_json::to_string(&r)?);
            return Ok(());
        }
        let cases = self
            .cases
            .chars()
            .map(|c| {
                Case::parse(&c.to_string()).with_context(|| format!("--cases: unknown case {c}"))
            })
            .collect::<anyhow::Result<Vec<_>>>()?;
        let peer = self.peer.as_ref().map(|p| {
            p.clone()
                .unwrap_or_else(|| repo.join("../shared/peer-bench"))
        });
        let exe = std::env::current_exe()?;
        if self.threads.len() > 1 {
            return self.threads_table(&exe, &cases, &setup);
        }
        outln!(
            "{}",
            bench::table_header(&self.robot, self.seconds, self.runs)
        );
        if setup.threads > 1 {
            outln!("(simulation threads: {})", setup.threads);
        }
        for &case in &cases {
            let (lines, off, on, mujoco) =
                bench::run_alternating(&exe, case, &setup, peer.as_deref())?;
            if let Some(j) = &self.json {
                use std::io::Write;
                let mut f = std::fs::OpenOptions::new()
                    .create(true)
                    .append(true)
                    .open(j)
                    .with_context(|| format!("--json {}", j.display()))?;
                for line in lines {
                    write!(f, "{line}")?;
                }
            }
            outln!("{}", bench::table_row(&off, &on, mujoco.as_ref()));
        }
        Ok(())
    }

    /// `--deformation`: ruts_4wd with the deformation layer off and on.
    fn deformation_figures(&self, repo: &std::path::Path) -> anyhow::Result<()> {
        eprintln!(
            "  ruts_4wd, {} s simulated, {} runs each way ...",
            self.seconds, self.runs
        );
        let f = crate::tools::deformation_bench::measure(repo, self.runs, self.seconds)?;
        outln!(
            "terrasim bench --deformation: ruts_4wd (4WD on dry sand), {} s simulated, median of {}, one thread, no recording\n\
             deformation off {:.1}x real time, on {:.1}x; on / off wall time {:.3} (target <= 1.5)\n\
             {} nodes touched at {} m spacing, {:.1} bytes per touched node (tiles included)",
            f.seconds,
            f.runs,
            f.rtf_off,
            f.rtf_on,
            f.cost_ratio,
            f.touched_nodes,
            f.spacing_m,
            f.bytes_per_node
        );
        Ok(())
    }

    fn threads_table(
        &self,
        exe: &std::path::Path,
        cases: &[Case],
        setup: &bench::Setup,
    ) -> anyhow::Result<()> {
        outln!(
            "terrasim bench --threads: {}, dt = 1 ms, {} s simulated, recording off, median of {} rounds (each runs every count, a process each); \
             speedup: paired over rounds, against {} thread(s); outputs byte-identical for every count\n\
             {:<5} {:>6} {:>7} {:>10} {:>8} {:>10} {:>23}",
            setup.robot,
            self.seconds,
            self.runs,
            self.threads[0],
            "case",
            "robots",
            "threads",
            "rtf",
            "speedup",
            "us/rb-step",
            "ctl/tyre/rapier/mon us"
        );
        for &case in cases {
            eprintln!("  case {} at {:?} threads ...", case.letter(), self.threads);
            for (r, speedup) in bench::run_threads(exe, case, setup, &self.threads)? {
                outln!(
                    "{:<5} {:>6} {:>7} {:>10.3} {:>7.2}x {:>10.2} {:>23}",
                    r.case,
                    r.robots,
                    r.threads,
                    r.rtf,
                    speedup,
                    r.us_per_robot_step,
                    r.split_us.map(|v| format!("{v:.2}")).join("/")
                );
            }
        }
        Ok(())
    }
}

impl Args {
    fn scaling_table(&self, counts: &[usize]) -> anyhow::Result<()> {
        anyhow::ensure!(
            !counts.is_empty() && counts.iter().all(|&n| n > 0),
            "--scaling: expected robot counts above 0, e.g. 10,100,1000"
        );
        let exe = std::env::current_exe()?;
        outln!(
            "terrasim bench --scaling: {}, flat ground, columns of 40 robots 2 m apart, dt = 1 ms, {} s simulated, median of {}, one thread, recording off
             {:>6} {:>10} {:>14} {:>10} {:>13} {:>13} {:>9} {:>13}",
            self.robot,
            self.seconds,
            self.runs,
            "robots",
            "rtf",
            "us/robot-step",
            "vs first",
            "us/wheel",
            "rapier us/rb",
            "peak MB",
            "kB per robot"
        );
        let mut first: Option<(f64, bench::CaseResult)> = None;
        for &n in counts {
            eprintln!("  {n} robots ...");
            let setup = bench::Setup {
                robot: &self.robot,
                recording: false,
                runs: self.runs,
                seconds: self.seconds,
                threads: 1,
            };
            let (_, r) = bench::run_in_child(&exe, Case::E(n), &setup)?;
            // Wall time per robot and tick: 1 / (rtf x ticks per second x robots).
            let per = 1e6 / (r.rtf * 1000.0 * n as f64);
            let (base, kb) = match &first {
                Some((p, f)) => (
                    per / p,
                    1024.0 * (r.peak_rss_mb - f.peak_rss_mb) / (n - f.robots).max(1) as f64,
                ),
                None => (1.0, f64::NAN),
            };
            outln!(
                "{:>6} {:>10.3} {:>14.2} {:>10.2} {:>13.3} {:>13.3} {:>9.1} {:>13.1}",
                n,
                r.rtf,
                per,
                base,
                r.terrasim_us_per_wheel,
                r.rapier_us_per_robot,
                r.peak_rss_mb,
                kb
            );
            if first.is_none() {
                first = Some((per, r));
            }
        }
        Ok(())
    }

    fn memory_table(&self) -> anyhow::Result<()> {
        let exe = std::env::current_exe()?;
        outln!("{}", memory::table_header());
        for &robots in &self.memory_robots {
            for rec in [false, true] {
                let mut first = None;
                for &seconds in &self.memory_seconds {
                    eprintln!("  running {robots} robots for {seconds} s, recording {rec} ...");
                    let r = memory::run_in_child(&exe, robots, seconds, rec)?;
                    let f = first.get_or_insert_with(|| r.clone());
                    outln!("{}", memory::table_row(&r, f));
                }
            }
        }
        Ok(())
    }
}

fn soil(repo: &std::path::Path) -> anyhow::Result<()> {
    let lib = crate::tyre::SoilLibrary::load(&repo.join("terrain/soils.toml"))?;
    let ((r, b), load) = super::robot_wheel(repo)?;
    outln!("soil tables for the robot's wheel (r {r} m, b {b} m), one thread");
    outln!(
        "{:<26} {:>9} {:>10} {:>10} {:>10} {:>11}",
        "soil",
        "build s",
        "cached s",
        "eval us",
        "split us",
        "direct us"
    );
    let names: Vec<&str> = lib.names().collect();
    let bar = crate::run::progress_bar(names.len() as u64, "soil tables", "{pos}/{len}");
    for name in names {
        bar.set_message(format!("building {name}"));
        let f = bench::soil_figures(lib.get(name)?, r, b, load);
        bar.inc(1);
        bar.suspend(|| {
            outln!(
                "{:<26} {:>9.2} {:>10.4} {:>10.3} {:>10.3} {:>11.2}",
                f.soil,
                f.build_s,
                f.cached_s,
                f.eval_us,
                f.split_us,
                f.direct_us
            )
        });
    }
    bar.finish_and_clear();
    Ok(())
}

/// `--study`: the cost of planning, merging and running studies.
fn study_figures(repo: &std::path::Path) -> anyhow::Result<()> {
    let scratch = crate::contain::scratch("terrasim-study-bench-")?;
    let f = crate::tools::study_bench::measure(repo, scratch.path(), 100, 200)
        .map_err(anyhow::Error::msg);
    drop(scratch);
    let f = f?;
    outln!(
        "terrasim bench --study: plan of {} runs {:.3} s (target < 1 s); merge of {} results {:.3} s (target < 5 s); \
         per-run overhead {:.2} ms over {} one-tick runs (scenario, compile, world, outputs, result; target < 5 ms)",
        f.runs,
        f.plan_s,
        f.runs,
        f.merge_s,
        f.overhead_ms,
        f.overhead_runs
    );
    Ok(())
}
