//! The `terrasim` command.

use std::path::PathBuf;

use anyhow::Context as _;
use clap::{Parser, Subcommand};
use terrasim::bench::{self, Case};
use terrasim::cli::{self, Checked, RunOptions};
use terrasim::scenario::Scenario;

/// Write to stdout; a closed pipe (`terrasim ... | head`) ends the program
/// quietly instead of panicking as `print!` would.
macro_rules! out {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        if let Err(e) = write!(std::io::stdout(), $($arg)*) {
            if e.kind() == std::io::ErrorKind::BrokenPipe {
                std::process::exit(0);
            }
        }
    }};
}

/// [`out!`] with a newline.
macro_rules! outln {
    ($($arg:tt)*) => {{
        out!($($arg)*);
        out!("\n");
    }};
}

/// Co-simulation of wheeled robots on rough, deformable terrain.
#[derive(Parser)]
#[command(version, about)]
struct Args {
    #[command(subcommand)]
    cmd: Cmd,
}

#[derive(Subcommand)]
enum Cmd {
    /// Run a scenario and write run.mcap, summary.json (and timeseries.csv).
    Run {
        /// Scenario file (default: the bundled scenarios/straight_dry.toml).
        scenario: Option<PathBuf>,
        /// Output folder (default: out/NAME).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Seed, overriding the scenario's.
        #[arg(long)]
        seed: Option<u64>,
        /// Also write the time series as CSV.
        #[arg(long)]
        csv: bool,
        /// Do not write the MCAP.
        #[arg(long)]
        no_mcap: bool,
        /// Do not draw the PNG/SVG plots.
        #[arg(long)]
        no_plots: bool,
    },
    /// Speed benchmark on the peer bench's cases (a: 1 robot flat, b: 1 on
    /// terrain_256, c: 10 on terrain_256, d: 100 flat), recording off and on.
    Bench {
        /// Cases to run, e.g. "abcd".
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
    },
    /// Force-slip curves at the 10 kg robot's static wheel load, as PNG, SVG
    /// and CSV. With no surface or soil named: the paper's Fig. 3 (robot_dry,
    /// robot_wet; lean_clay_robot, dry_sand_robot).
    Curves {
        /// Hard surface from terrain/surfaces.toml (repeatable).
        #[arg(long)]
        surface: Vec<String>,
        /// Soil from terrain/soils.toml (repeatable).
        #[arg(long)]
        soil: Vec<String>,
        /// Output folder.
        #[arg(long, default_value = "out/curves")]
        out: PathBuf,
    },
    /// Single-wheel rig: one wheel under a fixed load at a fixed slip on a
    /// surface or soil, in the full 3D simulation, until steady; prints drawbar
    /// pull, resistive torque and sinkage beside the direct Wong-Reece solution.
    Rig {
        /// Ground (surface or soil name).
        #[arg(long, default_value = "lean_clay_robot")]
        ground: String,
        /// Vertical load, N.
        #[arg(long, default_value_t = 24.525)]
        load: f64,
        /// Slip ratios to hold (repeatable).
        #[arg(long, default_values_t = [0.1, 0.3, 0.5, 0.8])]
        slip: Vec<f64>,
        /// Carriage speed, m/s.
        #[arg(long, default_value_t = 0.5)]
        speed: f64,
    },
    /// Run the Fig. 9/10 scenarios (fig9_off, fig9_on, fig10_off, fig10_on)
    /// and print a Table III-style table beside the paper's decoded values;
    /// writes table3.md, table3.csv and each run's plots.
    Table3 {
        /// Folder holding the four scenario files.
        #[arg(long)]
        scenarios: Option<PathBuf>,
        /// Output folder.
        #[arg(long, default_value = "out/table3")]
        out: PathBuf,
    },
    /// Run one scenario once per robot variant (every robot gets the
    /// variant's URDF) and print the metrics side by side, with a combined plot.
    Compare {
        /// Scenario file.
        scenario: PathBuf,
        /// Robot URDF (repeatable; e.g. --urdf robot.urdf --urdf robot_2wd.urdf).
        #[arg(long, required = true)]
        urdf: Vec<PathBuf>,
        /// Output folder (default: out/compare/NAME).
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Run a formation scenario many times (run k: the scenario's seed + k,
    /// every robot's start moved at random within --jitter m) and score how
    /// often each robot settles, its overshoot, the closest approach.
    Sweep {
        /// Scenario file (with a [formation]).
        scenario: PathBuf,
        /// Number of runs.
        #[arg(long, default_value_t = 8)]
        runs: usize,
        /// Radius of the disc each start is moved within, m (0: as in the file).
        #[arg(long, default_value_t = 0.0)]
        jitter: f64,
        /// Runs in flight at once (default: the machine's cores).
        #[arg(long)]
        threads: Option<usize>,
        /// Output folder (default: out/sweep/NAME).
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Compute the estimator's constant gain: run the scenario's
    /// [estimator].calibration maneuver, iterate the filter covariance along
    /// it until the gain settles, and write the gain file the scenario names.
    Gain {
        /// Scenario file.
        scenario: PathBuf,
    },
    /// Validate a URDF (.urdf) or a scenario (.toml) without running it.
    Check {
        /// File to check.
        file: PathBuf,
    },
}

fn default_scenario() -> PathBuf {
    let here = PathBuf::from("scenarios/straight_dry.toml");
    if here.exists() {
        here
    } else {
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("scenarios/straight_dry.toml")
    }
}

fn repo_root() -> PathBuf {
    if PathBuf::from("robot.urdf").exists() {
        PathBuf::from(".")
    } else {
        PathBuf::from(env!("CARGO_MANIFEST_DIR"))
    }
}

#[allow(clippy::too_many_arguments)]
fn bench(
    cases: &str,
    robot: &str,
    runs: usize,
    seconds: f64,
    json: Option<PathBuf>,
    one: Option<String>,
    record: bool,
) -> anyhow::Result<()> {
    let four_wd = match robot {
        "4wd" => true,
        "2wd" => false,
        other => anyhow::bail!("--robot: expected 4wd or 2wd, got {other}"),
    };
    let repo = repo_root();
    if let Some(c) = one {
        let case =
            Case::parse(&c).with_context(|| format!("--one: expected a, b, c or d, got {c}"))?;
        let r = bench::run_case(
            case,
            four_wd,
            record,
            runs,
            seconds,
            &repo,
            &std::env::temp_dir(),
        )?;
        outln!("{}", serde_json::to_string(&r)?);
        return Ok(());
    }
    // Each case runs in its own process so its peak memory is its own.
    let exe = std::env::current_exe()?;
    outln!(
        "terrasim bench: {robot}, dt = 1 ms, {seconds} s simulated, median of {runs}, one thread"
    );
    outln!(
        "{:<5} {:>6} {:>10} {:>10} {:>9} {:>13} {:>13} {:>9} {:>8}",
        "case",
        "robots",
        "rtf (off)",
        "rtf (rec)",
        "terrasim",
        "us/wheel",
        "rapier us/rb",
        "dist m",
        "peak MB"
    );
    for c in cases.chars() {
        let case =
            Case::parse(&c.to_string()).with_context(|| format!("--cases: unknown case {c}"))?;
        let mut res = Vec::new();
        for rec in [false, true] {
            let mut cmd = std::process::Command::new(&exe);
            cmd.args([
                "bench",
                "--one",
                case.letter(),
                "--robot",
                robot,
                "--runs",
                &runs.to_string(),
                "--seconds",
                &seconds.to_string(),
            ]);
            if rec {
                cmd.arg("--record");
            }
            let out = cmd.output()?;
            anyhow::ensure!(
                out.status.success(),
                "case {c}: {}",
                String::from_utf8_lossy(&out.stderr)
            );
            let line = String::from_utf8(out.stdout)?;
            if let Some(j) = &json {
                use std::io::Write;
                let mut f = std::fs::OpenOptions::new()
                    .create(true)
                    .append(true)
                    .open(j)?;
                write!(f, "{line}")?;
            }
            res.push(serde_json::from_str::<serde_json::Value>(line.trim())?);
        }
        let (off, on) = (&res[0], &res[1]);
        outln!(
            "{:<5} {:>6} {:>10.2} {:>10.2} {:>8.0}% {:>13.2} {:>13.2} {:>9.2} {:>8.1}",
            c,
            off["robots"],
            off["rtf"].as_f64().unwrap_or(f64::NAN),
            on["rtf"].as_f64().unwrap_or(f64::NAN),
            100.0 * off["terrasim_share"].as_f64().unwrap_or(f64::NAN),
            off["terrasim_us_per_wheel"].as_f64().unwrap_or(f64::NAN),
            off["rapier_us_per_robot"].as_f64().unwrap_or(f64::NAN),
            off["distance_mean_m"].as_f64().unwrap_or(f64::NAN),
            on["peak_rss_mb"].as_f64().unwrap_or(f64::NAN),
        );
    }
    Ok(())
}

fn bench_soil() -> anyhow::Result<()> {
    let lib = terrasim::tyre::SoilLibrary::load(&repo_root().join("terrain/soils.toml"))?;
    outln!("soil tables for the robot's wheel (r 0.075 m, b 0.076 m), one thread");
    outln!(
        "{:<26} {:>9} {:>10} {:>10} {:>10} {:>11}",
        "soil",
        "build s",
        "cached s",
        "eval us",
        "split us",
        "direct us"
    );
    for name in lib.names() {
        let f = bench::soil_figures(lib.get(name)?);
        outln!(
            "{:<26} {:>9.2} {:>10.4} {:>10.3} {:>10.3} {:>11.2}",
            f.soil,
            f.build_s,
            f.cached_s,
            f.eval_us,
            f.split_us,
            f.direct_us
        );
    }
    Ok(())
}

fn main() -> anyhow::Result<()> {
    let args = Args::parse();
    match args.cmd {
        Cmd::Run {
            scenario,
            out,
            seed,
            csv,
            no_mcap,
            no_plots,
        } => {
            let path = scenario.unwrap_or_else(default_scenario);
            let s = Scenario::load(&path)?;
            let out = out.unwrap_or_else(|| PathBuf::from("out").join(&s.name));
            let opts = RunOptions {
                out: out.clone(),
                seed,
                mcap: !no_mcap,
                csv,
                plots: !no_plots,
                progress: s.duration * s.robot.len() as f64 > 20.0,
            };
            let summary =
                cli::run(&s, &opts).with_context(|| format!("running {}", path.display()))?;
            out!("{}", cli::describe(&summary));
            outln!("outputs in {}", out.display());
        }
        Cmd::Bench {
            cases,
            robot,
            runs,
            seconds,
            json,
            one,
            record,
            soil,
        } => {
            if soil {
                bench_soil()?;
            } else {
                bench(&cases, &robot, runs, seconds, json, one, record)?;
            }
        }
        Cmd::Curves { surface, soil, out } => {
            let repo = repo_root();
            let (surface, soil) = if surface.is_empty() && soil.is_empty() {
                (
                    vec!["robot_dry".into(), "robot_wet".into()],
                    vec!["lean_clay_robot".into(), "dry_sand_robot".into()],
                )
            } else {
                (surface, soil)
            };
            let req = terrasim::curves::CurvesRequest {
                surfaces: surface,
                soils: soil,
                load: 10.0 * 9.81 / 4.0,
                wheel: (0.075, 0.076),
                out,
            };
            let surfaces =
                terrasim::tyre::SurfaceLibrary::load(&repo.join("terrain/surfaces.toml"))?;
            let soils = terrasim::tyre::SoilLibrary::load(&repo.join("terrain/soils.toml"))?;
            for f in terrasim::curves::curves(&req, &surfaces, &soils)? {
                outln!("wrote {}", f.display());
            }
        }
        Cmd::Rig {
            ground,
            load,
            slip,
            speed,
        } => {
            let repo = repo_root();
            let soils = terrasim::tyre::SoilLibrary::load(&repo.join("terrain/soils.toml"))?;
            let direct = soils
                .get(&ground)
                .ok()
                .map(|s| terrasim::tyre::WongReece::new(s.clone(), 0.075, 0.076));
            outln!(
                "single-wheel rig on {ground}, load {load} N, carriage {speed} m/s, wheel r 0.075 b 0.076"
            );
            outln!(
                "{:>6} {:>9} {:>9} {:>10} {:>11} | {:>10} {:>10} {:>11}",
                "slip",
                "load N",
                "DP N",
                "T N m",
                "sinkage mm",
                "direct DP",
                "direct T",
                "direct z mm"
            );
            for s in slip {
                anyhow::ensure!(
                    (0.0..0.95).contains(&s),
                    "--slip: expected a slip in [0, 0.95), got {s}"
                );
                let r = terrasim::rig::run_rig(&terrasim::rig::RigRequest {
                    ground: ground.clone(),
                    load,
                    slip: s,
                    speed,
                    wheel: (0.075, 0.076),
                    duration: 4.0,
                    repo: repo.clone(),
                    scratch: std::env::temp_dir().join("terrasim-rig"),
                })?;
                let d = direct.as_ref().and_then(|m| {
                    m.sinkage_for_load(r.load, r.slip)
                        .map(|z| (z, m.forces_at(z, r.slip, 0.0)))
                });
                let (dd, dt, dz) = d.map_or((f64::NAN, f64::NAN, f64::NAN), |(z, f)| {
                    (f.drawbar_pull, f.torque, z * 1e3)
                });
                outln!(
                    "{:>6.3} {:>9.3} {:>9.3} {:>10.4} {:>11.4} | {:>10.3} {:>10.4} {:>11.4}",
                    r.slip,
                    r.load,
                    r.drawbar_pull,
                    r.torque,
                    r.sinkage * 1e3,
                    dd,
                    dt,
                    dz
                );
            }
        }
        Cmd::Table3 { scenarios, out } => {
            let dir = scenarios.unwrap_or_else(|| repo_root().join("scenarios"));
            let rows = terrasim::table3::run(&dir, &out, true)?;
            out!("{}", terrasim::table3::markdown(&rows));
            let [md, csv] = terrasim::table3::write(&rows, &out)?;
            outln!("wrote {} and {}", md.display(), csv.display());
        }
        Cmd::Compare {
            scenario,
            urdf,
            out,
        } => {
            let s = Scenario::load(&scenario)?;
            let out = out.unwrap_or_else(|| PathBuf::from("out/compare").join(&s.name));
            let v = terrasim::compare::run(&s, &urdf, &out)?;
            out!("{}", terrasim::compare::describe(&v));
            terrasim::compare::plot(&v, &s.name, &out)?;
            outln!("outputs in {}", out.display());
        }
        Cmd::Sweep {
            scenario,
            runs,
            jitter,
            threads,
            out,
        } => {
            let s = Scenario::load(&scenario)?;
            let out = out.unwrap_or_else(|| PathBuf::from("out/sweep").join(&s.name));
            let threads = threads.unwrap_or_else(|| {
                std::thread::available_parallelism().map_or(1, std::num::NonZeroUsize::get)
            });
            let spec = terrasim::sweep::SweepSpec {
                runs,
                jitter,
                threads,
            };
            let v = terrasim::sweep::run(&s, &spec, &out)?;
            out!("{}", terrasim::sweep::describe(&v));
            let csv = out.join("sweep.csv");
            std::fs::write(&csv, terrasim::sweep::csv(&v))
                .with_context(|| format!("writing {}", csv.display()))?;
            outln!("wrote {}", csv.display());
        }
        Cmd::Gain { scenario } => {
            let s = Scenario::load(&scenario)?;
            let (g, path) = terrasim::calibrate::calibrate(&s)
                .with_context(|| format!("calibrating {}", scenario.display()))?;
            outln!(
                "{}: {:?} formulation, order {}, {} states, {} samples, last change {:.2e} ({}), gain written to {}",
                s.name,
                g.formulation,
                g.order,
                g.states.len(),
                g.samples,
                g.final_change,
                if g.converged {
                    "converged"
                } else {
                    "maneuver ended first"
                },
                path.display()
            );
        }
        Cmd::Check { file } => match cli::check(&file)? {
            Checked::Robot(d) => outln!(
                "{}: robot '{}' OK: {} bodies, {} wheels ({} driven), {} pivots, {} casters, mass {:.3} kg",
                file.display(),
                d.name,
                d.bodies.len(),
                d.wheels.len(),
                d.wheels.iter().filter(|w| w.driven).count(),
                d.pivots.len(),
                d.casters.len(),
                d.total_mass()
            ),
            Checked::Scenario(s) => outln!(
                "{}: scenario '{}' OK: {} robots, {:.1} s at dt = {} s",
                file.display(),
                s.name,
                s.robot.len(),
                s.duration,
                s.dt
            ),
        },
    }
    Ok(())
}
