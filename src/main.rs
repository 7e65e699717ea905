//! The `terrasim` command.

use std::path::PathBuf;

use anyhow::Context as _;
use clap::{Parser, Subcommand};
use terrasim::cli::{self, Checked, RunOptions};
use terrasim::scenario::Scenario;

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

fn main() -> anyhow::Result<()> {
    let args = Args::parse();
    match args.cmd {
        Cmd::Run {
            scenario,
            out,
            seed,
            csv,
            no_mcap,
        } => {
            let path = scenario.unwrap_or_else(default_scenario);
            let s = Scenario::load(&path)?;
            let out = out.unwrap_or_else(|| PathBuf::from("out").join(&s.name));
            let opts = RunOptions {
                out: out.clone(),
                seed,
                mcap: !no_mcap,
                csv,
                progress: s.duration * s.robot.len() as f64 > 20.0,
            };
            let summary =
                cli::run(&s, &opts).with_context(|| format!("running {}", path.display()))?;
            print!("{}", cli::describe(&summary));
            println!("outputs in {}", out.display());
        }
        Cmd::Check { file } => match cli::check(&file)? {
            Checked::Robot(d) => println!(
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
            Checked::Scenario(s) => println!(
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
