//! What the `terrasim` command does, as library functions (so tests and
//! other front ends run exactly the same code).

use std::path::{Path, PathBuf};
use std::time::Instant;

use crate::metrics::{History, RunMetrics, RunSummary, SummaryTracker};
use crate::out_dir::partial;
use crate::record::{CsvWriter, LiveOptions, Recorder};
use crate::robot::RobotDesc;
use crate::scenario::{Override, Scenario};
use crate::sim::{SimError, World};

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
    /// the outputs are closed and written, and summary.json says when. The
    /// value is the signal's number (0: run on).
    pub interrupt: Option<std::sync::Arc<std::sync::atomic::AtomicUsize>>,
    /// Threads the simulation steps on (`None`: [`World::default_threads`]
    /// for the team's size). The outputs are the same for every count.
    pub threads: Option<usize>,
}

/// Errors of a run.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// Bad scenario.
    #[error(transparent)]
    Scenario(#[from] crate::scenario::ScenarioError),
    /// World could not be built.
    #[error(transparent)]
    Sim(Box<SimError>),
    /// Recording failed.
    #[error(transparent)]
    Record(#[from] crate::record::RecordError),
    /// A plot could not be written.
    #[error(transparent)]
    Plot(#[from] crate::plot::PlotError),
    /// Output I/O failed.
    #[error("{file}: {source}")]
    Io {
        /// File.
        file: PathBuf,
        /// Error.
        source: std::io::Error,
    },
    /// The output folder is in use or cannot be made.
    #[error(transparent)]
    Out(#[from] crate::out_dir::OutError),
    /// The simulation diverged; outputs up to that point were written.
    #[error("{error} (outputs so far are in {out})")]
    Diverged {
        /// The divergence.
        error: Box<SimError>,
        /// Output folder.
        out: PathBuf,
        /// Summary up to the divergence.
        summary: Box<RunSummary>,
    },
}

impl From<SimError> for RunError {
    fn from(e: SimError) -> Self {
        Self::Sim(Box::new(e))
    }
}

fn io(file: &Path) -> impl FnOnce(std::io::Error) -> RunError + '_ {
    move |source| RunError::Io {
        file: file.to_path_buf(),
        source,
    }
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
    let mut s = scenario.clone();
    if let Some(seed) = opts.seed {
        s.seed = seed;
    }
    // One run per folder at a time; what an earlier run left is removed,
    // and every output is written under a temporary name until complete.
    let _lock = crate::out_dir::OutLock::take(&opts.out)?;
    let mut world = World::build(&s)?;
    world.set_threads(
        opts.threads
            .unwrap_or_else(|| World::default_threads(world.robots.len())),
    )?;
    crate::out_dir::clear_outputs(&opts.out).map_err(io(&opts.out))?;
    let mcap_path = opts.out.join("run.mcap");
    let mcap_part = partial(&mcap_path);
    let mut rec = if opts.mcap || opts.live.is_some() {
        let r = Recorder::create(
            opts.mcap.then_some(mcap_part.as_path()),
            opts.live.as_ref(),
            &world,
            &s,
        )?;
        r.describe_run(&s)?;
        Some(r)
    } else {
        None
    };
    if rec.is_some() {
        let lp = opts.out.join("layout.json");
        let text =
            serde_json::to_string_pretty(&crate::record::layout::layout(&world, &s)).expect("json");
        std::fs::write(partial(&lp), text).map_err(io(&lp))?;
        crate::out_dir::publish(&lp).map_err(io(&lp))?;
    }
    let stopped = || {
        opts.interrupt
            .as_ref()
            .is_some_and(|f| f.load(std::sync::atomic::Ordering::Relaxed) != 0)
    };
    if let Some(live) = rec.as_mut().and_then(Recorder::live) {
        eprintln!("live: open {} in Foxglove", live.url());
        if opts.live.as_ref().is_some_and(|o| o.wait) {
            eprintln!("live: waiting for a client to subscribe (Ctrl-C to stop)");
            live.wait_for_client(&stopped);
        }
    }
    let csv_path = opts.out.join("timeseries.csv");
    let mut csv = if opts.csv {
        Some(CsvWriter::create(&partial(&csv_path), &world).map_err(io(&csv_path))?)
    } else {
        None
    };
    let every = s.record_every();
    let ticks = s.ticks();
    let bar = opts
        .progress
        .then(|| progress_bar(ticks, &s.name, "{percent}% sim"));
    let mut tracker = SummaryTracker::new(&world);
    let t0 = Instant::now();
    let mut diverged = None;
    let mut metrics = RunMetrics::new(&s, &world);
    let record = |w: &World,
                  rec: &mut Option<Recorder>,
                  csv: &mut Option<CsvWriter>,
                  metrics: &mut RunMetrics|
     -> Result<(), RunError> {
        metrics.record(w);
        if let Some(r) = rec {
            r.record(w)?;
        }
        if let Some(c) = csv {
            c.record(w).map_err(io(&csv_path))?;
        }
        Ok(())
    };
    record(&world, &mut rec, &mut csv, &mut metrics)?;
    // The whole loop on the world's step pool: no hand-over per tick.
    let interrupted = world.on_pool(|world| -> Result<_, RunError> {
        for k in 0..ticks {
            if let Some(flag) = &opts.interrupt {
                let signal = flag.load(std::sync::atomic::Ordering::Relaxed);
                if signal != 0 {
                    return Ok(Some(crate::metrics::Interrupted {
                        time_s: world.time(),
                        ticks: world.tick,
                        signal: signal as i32,
                    }));
                }
            }
            if let Err(e) = world.step() {
                diverged = Some(e);
                break;
            }
            tracker.update(world);
            if world.tick.is_multiple_of(every) {
                record(world, &mut rec, &mut csv, &mut metrics)?;
            }
            if let Some(b) = &bar
                && k % 256 == 0
            {
                b.set_position(k);
            }
        }
        Ok(None)
    })?;
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    let wall = t0.elapsed().as_secs_f64();
    let mcap_bytes = match rec {
        Some(mut r) => {
            r.record_end(&world)?;
            let n = r.finish()?;
            if opts.mcap {
                crate::out_dir::publish(&mcap_path).map_err(io(&mcap_path))?;
            }
            n
        }
        None => 0,
    };
    if let Some(c) = csv {
        c.finish().map_err(io(&csv_path))?;
        crate::out_dir::publish(&csv_path).map_err(io(&csv_path))?;
        let wheels = crate::record::wheels_path(&csv_path);
        crate::out_dir::publish(&wheels).map_err(io(&wheels))?;
    }
    let formation = metrics.formation();
    let history = &metrics.history;
    if opts.plots {
        crate::plot::run_plots(history, &s.name, &opts.out)?;
        crate::plot_terrain::terrain_plot(&world.terrain, history, &s.name, &opts.out)?;
        if let Some(ruts) = &world.terrain.ruts {
            crate::plot_ruts::ruts_plot(ruts, history, &s.name, &opts.out)?;
        }
        crate::plot::estimation_plots(history, &s.name, &opts.out)?;
        if let (Some(f), Some(m)) = (&s.formation, &formation) {
            let obstacles: Vec<_> = s.obstacle.iter().map(|o| o.footprint()).collect();
            crate::plot::formation_plots(history, f, m, &obstacles, &s.name, &opts.out)?;
        }
    }
    let summary = RunSummary {
        scenario: s.name.clone(),
        seed: s.seed,
        overrides: s.overrides.clone(),
        simulated_s: world.time(),
        ticks: world.tick,
        wall_s: wall,
        realtime_factor: world.time() / wall.max(1e-9),
        mcap_bytes,
        diverged: diverged.as_ref().map(|e| e.to_string()),
        robots: tracker.finish(&world),
        formation,
        estimation: metrics.estimation(),
        physics_substeps: world.substeps,
        stable_step_s: world.stable_step.dt,
        stable_step_element: world.stable_step.element.clone(),
        warnings: world.monitor.warnings.clone(),
        interrupted,
        ruts: world.terrain.ruts.as_ref().map(|m| m.stats()),
    };
    let sp = opts.out.join("summary.json");
    std::fs::write(
        partial(&sp),
        serde_json::to_string_pretty(&summary).expect("json"),
    )
    .map_err(io(&sp))?;
    crate::out_dir::publish(&sp).map_err(io(&sp))?;
    Ok((summary, metrics.history, diverged.map(Box::new)))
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
        crate::sim::compile(&s)?;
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
