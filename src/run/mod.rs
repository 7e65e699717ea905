//! What the `terrasim` command does, as library functions (so tests and
//! other front ends run exactly the same code).

pub(crate) mod error;
pub mod sink;

pub use error::RunError;

use std::path::{Path, PathBuf};
use std::sync::Arc;

use crate::metrics::{History, RunSummary};
use crate::record::LiveOptions;
use crate::robot::RobotDesc;
use crate::scenario::{Override, Scenario};
use crate::sim::{Model, Sim, SimError};
use sink::{CsvSink, Interrupt, PlotSink, RecordSink, Sink, SummarySink, run_sinks};

/// Options of `terrasim run`.
#[derive(Clone, Debug, Default)]
pub struct RunOptions {
    /// Output folder (created if missing).
    pub out: PathBuf,
    /// Seed override.
    pub seed: Option<u64>,
    /// Write the MCAP recording.
    pub mcap: bool,
    /// Write the CSV time series.
    pub csv: bool,
    /// Show a progress bar.
    pub progress: bool,
    /// Write PNG/SVG plots (trajectory, time histories).
    pub plots: bool,
    /// Serve the run live over the Foxglove WebSocket protocol, paced.
    pub live: Option<LiveOptions>,
    /// Set (by a signal handler, say) to stop the run at the current tick:
    /// the outputs are closed and written, and summary.json says when.
    pub interrupt: Option<Interrupt>,
    /// Threads the simulation steps on (`None`: [`Sim::default_threads`]
    /// for the team's size). The outputs are the same for every count.
    pub threads: Option<usize>,
}

/// Run a scenario to its end, writing `run.mcap` (and `layout.json`, a
/// Foxglove layout for it), `summary.json` and optionally `timeseries.csv`
/// and `wheels.csv` into `opts.out`.
pub fn run(scenario: &Scenario, opts: &RunOptions) -> Result<RunSummary, RunError> {
    let (summary, _, diverged) = run_with_history(scenario, opts)?;
    match diverged {
        Some(error) => Err(RunError::Diverged {
            error,
            out: opts.out.clone(),
            summary: Box::new(summary),
        }),
        None => Ok(summary),
    }
}

/// [`run`], also returning the recorded history; a divergence is returned
/// beside the outputs written up to it rather than as an error.
pub fn run_with_history(
    scenario: &Scenario,
    opts: &RunOptions,
) -> Result<(RunSummary, History, Option<Box<SimError>>), RunError> {
    let model = Arc::new(Model::compile(scenario)?);
    let mut sim = Sim::new(model, opts.seed)?;
    run_sim(&mut sim, opts)
}

/// Run `sim` from where it is to its scenario's end with the outputs of
/// `terrasim run` into `opts.out` (its seed and threads as given to it; the
/// options' seed is not read here): the same files, byte for byte, as
/// `terrasim run` writes for a run stepped from the start. Returns the
/// summary, the plots' history and the divergence, if any.
pub fn run_sim(
    sim: &mut Sim,
    opts: &RunOptions,
) -> Result<(RunSummary, History, Option<Box<SimError>>), RunError> {
    // One run per folder at a time; what an earlier run left is removed,
    // and every output is written under a temporary name until complete.
    let _lock = crate::out_dir::OutLock::take(&opts.out)?;
    sim.set_threads(
        opts.threads
            .unwrap_or_else(|| Sim::default_threads(sim.robot_count())),
    )?;
    crate::out_dir::clear_outputs(&opts.out).map_err(sink::io(&opts.out))?;
    let sim = &mut *sim;
    let mut record = if opts.mcap || opts.live.is_some() {
        Some(RecordSink::create(
            sim,
            &opts.out,
            opts.mcap,
            opts.live.as_ref(),
            opts.interrupt.clone(),
        )?)
    } else {
        None
    };
    let mut csv = match opts.csv {
        true => Some(CsvSink::create(sim, &opts.out)?),
        false => None,
    };
    let mut plots = PlotSink::new(sim, opts.plots.then_some(opts.out.as_path()));
    let mut summary = SummarySink::new(&opts.out);
    let mut sinks: Vec<&mut dyn Sink> = Vec::new();
    if let Some(r) = &mut record {
        sinks.push(r);
    }
    if let Some(c) = &mut csv {
        sinks.push(c);
    }
    sinks.push(&mut plots);
    sinks.push(&mut summary);
    let ticks = sim.model().ticks().saturating_sub(sim.tick());
    let bar = opts
        .progress
        .then(|| progress_bar(ticks, sim.model().name(), "{percent}% sim"));
    let end = run_sinks(
        sim,
        &mut sinks,
        ticks,
        opts.interrupt.as_ref(),
        bar.as_ref(),
    )?;
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    Ok((end.summary, plots.history, end.diverged.map(Box::new)))
}

/// A progress bar over `len` steps labelled `msg`, showing `what` (an
/// indicatif template fragment such as `{percent}%`), the elapsed time
/// and an ETA.
pub fn progress_bar(len: u64, msg: &str, what: &str) -> indicatif::ProgressBar {
    let b = indicatif::ProgressBar::new(len);
    b.set_style(
        indicatif::ProgressStyle::with_template(&format!(
            "{{msg}} [{{bar:40}}] {what} {{elapsed_precise}} eta {{eta}}"
        ))
        .expect("a valid template")
        .progress_chars("=> "),
    );
    b.set_message(msg.to_string());
    b
}

/// What `terrasim check` found valid.
#[derive(Debug)]
pub enum Checked {
    /// A robot URDF.
    Robot(Box<RobotDesc>),
    /// A scenario (its world was built too).
    Scenario(Box<Scenario>),
}

/// Validate a URDF or a scenario (by extension) without running it.
pub fn check(path: &Path) -> Result<Checked, RunError> {
    check_with(path, &[])
}

/// [`check`] with `--set` overrides (for a scenario; a URDF takes none).
pub fn check_with(path: &Path, overrides: &[Override]) -> Result<Checked, RunError> {
    if path.extension().is_some_and(|e| e == "urdf") {
        if let Some(o) = overrides.first() {
            return Err(crate::scenario::ScenarioError::Override {
                file: path.to_path_buf(),
                error: crate::scenario::OverrideError {
                    text: o.to_string(),
                    reason: "overrides apply to scenarios, not to URDFs".into(),
                },
            }
            .into());
        }
        let d = RobotDesc::load(path).map_err(SimError::from)?;
        Ok(Checked::Robot(Box::new(d)))
    } else {
        let s = Scenario::load_with(path, overrides)?;
        // The compile step reads and checks every file the run would; it
        // builds no rapier world.
        Model::compile(&s)?;
        Ok(Checked::Scenario(Box::new(s)))
    }
}

/// Human-readable summary lines.
pub fn describe(s: &RunSummary) -> String {
    let mut out = format!(
        "{}: {:.2} s simulated in {:.2} s wall ({:.1}x real time), MCAP {} bytes\n",
        s.scenario, s.simulated_s, s.wall_s, s.realtime_factor, s.mcap_bytes
    );
    if s.physics_substeps > 1 {
        out += &format!(
            "  physics substepped {}x per tick: dt exceeds the stable step {:.2} ms of {}\n",
            s.physics_substeps,
            s.stable_step_s * 1e3,
            s.stable_step_element
        );
    }
    for w in &s.warnings {
        out += &format!(
            "  warning: {} {} from {:.3} s ({} ticks, worst {:.3}): {}\n",
            w.robot, w.kind, w.first_s, w.ticks, w.worst, w.detail
        );
    }
    for r in &s.robots {
        out += &format!(
            "  {}: distance {:.2} m, peak speed {:.2} m/s, final ({:.2}, {:.2}) yaw {:.1} deg, max |pivot| {:.2} deg, wheel unloaded {:.3} s, energy {:.1} J\n",
            r.name,
            r.distance_m,
            r.peak_speed_mps,
            r.final_position_m[0],
            r.final_position_m[1],
            r.final_yaw_deg,
            r.max_abs_pivot_deg,
            r.wheel_unloaded_s,
            r.energy_j
        );
    }
    if let Some(r) = &s.ruts {
        out += &format!(
            "  ruts: deepest {:.2} mm, deformed area {:.2} m^2, {} nodes touched ({} tiles, {:.1} kB)\n",
            r.max_depth_m * 1e3,
            r.deformed_area_m2,
            r.touched_nodes,
            r.tiles,
            r.bytes as f64 / 1e3
        );
    }
    if let Some(m) = &s.formation {
        out += &crate::metrics::describe(m);
    }
    for e in &s.estimation {
        out += &format!(
            "  estimator {} ({} samples above 0.5 m/s): RMS error u {:.3} m/s, r {:.4} rad/s, slip {:.4}, force {:.3}\n",
            e.name, e.samples, e.u_rms, e.r_rms, e.slip_rms, e.force_rms
        );
    }
    out
}
