//! `terrasim bench`: the speed benchmark on the peer bench's cases.

use std::path::PathBuf;

use anyhow::Context as _;
use terrasim::tools::bench::{self, Case};

/// Speed benchmark on the peer bench's cases, recording off and on.
#[derive(clap::Args)]
pub struct Args {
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
}

impl Args {
    /// Run it.
    pub fn exec(self) -> anyhow::Result<()> {
        let repo = super::repo_root();
        if self.soil {
            return soil(&repo);
        }
        let four_wd = match self.robot.as_str() {
            "4wd" => true,
            "2wd" => false,
            other => anyhow::bail!("--robot: expected 4wd or 2wd, got {other}"),
        };
        if let Some(c) = &self.one {
            let case =
                Case::parse(c).with_context(|| format!("--one: expected a, b, c or d, got {c}"))?;
            let scratch = std::env::temp_dir();
            let r = bench::run_case(
                case,
                four_wd,
                self.record,
                self.runs,
                self.seconds,
                &repo,
                &scratch,
            )?;
            outln!("{}", serde_json::to_string(&r)?);
            return Ok(());
        }
        let exe = std::env::current_exe()?;
        outln!(
            "{}",
            bench::table_header(&self.robot, self.seconds, self.runs)
        );
        for c in self.cases.chars() {
            let case = Case::parse(&c.to_string())
                .with_context(|| format!("--cases: unknown case {c}"))?;
            let mut res = Vec::new();
            for rec in [false, true] {
                let (line, r) =
                    bench::run_in_child(&exe, case, &self.robot, self.runs, self.seconds, rec)?;
                if let Some(j) = &self.json {
                    use std::io::Write;
                    let mut f = std::fs::OpenOptions::new()
                        .create(true)
                        .append(true)
                        .open(j)
                        .with_context(|| format!("--json {}", j.display()))?;
                    write!(f, "{line}")?;
                }
                res.push(r);
            }
            outln!("{}", bench::table_row(&res[0], &res[1]));
        }
        Ok(())
    }
}

fn soil(repo: &std::path::Path) -> anyhow::Result<()> {
    let lib = terrasim::tyre::SoilLibrary::load(&repo.join("terrain/soils.toml"))?;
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
    for name in lib.names() {
        let f = bench::soil_figures(lib.get(name)?, r, b, load);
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
