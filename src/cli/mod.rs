//! The command line: one module per subcommand, each a clap `Args` struct
//! with its `exec`. The work itself is in the library; these modules read
//! arguments, call it and print.

use std::path::{Path, PathBuf};

use clap::{Parser, Subcommand};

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

use crate::scenario::Override;

mod bench;
mod check;
mod compare;
mod curves;
mod diff;
mod gain;
mod init;
mod regress;
mod rig;
mod run;
mod study;
mod sweep;
mod table3;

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
    Run(run::Args),
    /// Speed benchmark on the peer bench's cases (a: 1 robot flat, b: 1 on
    /// terrain_256, c: 10 on terrain_256, d: 100 flat; and e: 1000 flat,
    /// terrasim's own), recording off and on; `--scaling` for the cost
    /// per robot from 10 to 1000 robots.
    Bench(bench::Args),
    /// Force-slip curves at the robot's static wheel load (from robot.urdf),
    /// as PNG, SVG and CSV. With no surface or soil named: the paper's Fig. 3
    /// (robot_dry, robot_wet; lean_clay_robot, dry_sand_robot).
    Curves(curves::Args),
    /// Single-wheel rig: one wheel under a fixed load at a fixed slip on a
    /// surface or soil, in the full 3D simulation, until steady; prints drawbar
    /// pull, resistive torque and sinkage beside the direct Wong-Reece solution.
    Rig(rig::Args),
    /// Run the Fig. 9/10 scenarios (fig9_off, fig9_on, fig10_off, fig10_on)
    /// and print a Table III-style table beside the paper's decoded values;
    /// writes table3.md, table3.csv and each run's plots.
    Table3(table3::Args),
    /// Run one scenario once per robot variant (every robot gets the
    /// variant's URDF) and print the metrics side by side, with a combined plot.
    Compare(compare::Args),
    /// Run a formation scenario many times (run k: the scenario's seed + k,
    /// every robot's start moved at random within --jitter m) and score how
    /// often each robot settles, its overshoot, the closest approach.
    Sweep(sweep::Args),
    /// Compute the estimator's constant gain: run the scenario's
    /// [estimator].calibration maneuver, iterate the filter covariance along
    /// it until the gain settles, and write the gain file the scenario names.
    Gain(gain::Args),
    /// Validate a URDF (.urdf) or a scenario (.toml) without running it.
    Check(check::Args),
    /// Plan a study file into a manifest of explicit runs (then `run
    /// MANIFEST [--shard K/N]` and `merge`).
    Plan(study::PlanArgs),
    /// Merge a study's results (one folder or every shard's) into
    /// merged.csv and report.md.
    Merge(study::MergeArgs),
    /// Compare two runs (folders or MCAP files) field by field against
    /// tolerances; exit 0 within them, 1 otherwise.
    Diff(diff::Args),
    /// Run a suite of scenarios against golden results stored in the
    /// repository (default regress/bundled.toml); --bless rewrites them.
    Regress(regress::Args),
    /// Write the bundled robots, terrain, scenarios and regression suite
    /// into a folder to run and edit (a binary installed with `cargo
    /// install` carries them inside).
    Init(init::Args),
}

/// Parse the command line and run the subcommand.
pub fn main() -> anyhow::Result<()> {
    match Args::parse().cmd {
        Cmd::Run(a) => a.exec(),
        Cmd::Bench(a) => a.exec(),
        Cmd::Curves(a) => a.exec(),
        Cmd::Rig(a) => a.exec(),
        Cmd::Table3(a) => a.exec(),
        Cmd::Compare(a) => a.exec(),
        Cmd::Sweep(a) => a.exec(),
        Cmd::Gain(a) => a.exec(),
        Cmd::Check(a) => a.exec(),
        Cmd::Plan(a) => a.exec(),
        Cmd::Merge(a) => a.exec(),
        Cmd::Diff(a) => a.exec(),
        Cmd::Regress(a) => a.exec(),
        Cmd::Init(a) => a.exec(),
    }
}

/// The bundled data's root: the working folder if it holds robot.urdf, else
/// the source tree the binary was built from, else the copy built into the
/// binary ([`crate::bundled::root`]).
/// A flag SIGINT and SIGTERM set to their number, so the run stops at the
/// current tick and writes its outputs instead of dying with them half done.
fn interrupt_flag() -> anyhow::Result<std::sync::Arc<std::sync::atomic::AtomicUsize>> {
    use signal_hook::consts::{SIGINT, SIGTERM};
    let flag = std::sync::Arc::new(std::sync::atomic::AtomicUsize::new(0));
    for s in [SIGINT, SIGTERM] {
        signal_hook::flag::register_usize(s, flag.clone(), s as usize)?;
    }
    Ok(flag)
}

fn repo_root() -> PathBuf {
    crate::bundled::root().unwrap_or_else(|e| {
        eprintln!("error: the bundled data: {e}");
        std::process::exit(1)
    })
}

/// A bundled file: relative to the working folder if it is there, else in
/// the bundled data ([`crate::bundled::root`]).
fn in_repo(file: &str) -> PathBuf {
    if Path::new(file).exists() {
        PathBuf::from(file)
    } else {
        repo_root().join(file)
    }
}

/// The machine's cores (1 if unknown).
fn cores() -> usize {
    std::thread::available_parallelism().map_or(1, std::num::NonZeroUsize::get)
}

/// Load a scenario and pick its output folder: `out` if given, else
/// `default_root/NAME`.
fn scenario_and_out(
    scenario: &Path,
    overrides: &[Override],
    out: Option<PathBuf>,
    default_root: &str,
) -> anyhow::Result<(crate::scenario::Scenario, PathBuf)> {
    let s = crate::scenario::Scenario::load_with(scenario, overrides)?;
    let out = out.unwrap_or_else(|| PathBuf::from(default_root).join(&s.name));
    Ok((s, out))
}

/// `--set PATH=VALUE` as clap reads it. A parser of our own rather than a
/// function, so that a refused value is shown as terrasim shows it (cut
/// short, escaped) instead of echoed whole by clap.
#[derive(Clone)]
struct OverrideParser;

impl clap::builder::TypedValueParser for OverrideParser {
    type Value = Override;

    fn parse_ref(
        &self,
        _cmd: &clap::Command,
        _arg: Option<&clap::Arg>,
        value: &std::ffi::OsStr,
    ) -> Result<Override, clap::Error> {
        use clap::error::ErrorKind;
        let text = value
            .to_str()
            .ok_or_else(|| clap::Error::raw(ErrorKind::InvalidUtf8, "--set: not UTF-8\n"))?;
        Override::parse(text)
            .map_err(|e| clap::Error::raw(ErrorKind::ValueValidation, format!("{e}\n")))
    }
}

/// The bundled robot's wheel (radius, width, m) and static contact load (N),
/// read from robot.urdf: the wheel the curves, the rig and the soil bench
/// are drawn for.
fn robot_wheel(repo: &Path) -> anyhow::Result<((f64, f64), f64)> {
    let d = crate::robot::RobotDesc::load(&repo.join("robot.urdf"))?;
    let w = d
        .wheels
        .first()
        .ok_or_else(|| anyhow::anyhow!("{}: no wheel", repo.join("robot.urdf").display()))?;
    Ok(((w.radius, w.width), d.static_contact_load()))
}
