//! A run's outputs as sinks: each is told when the run begins, at every
//! record tick (the start included) and when it ends (at the scenario's end,
//! a divergence or an interrupt), and sees the run through its [`Sim`]. The
//! run loop ([`run_sinks`]) only iterates them; adding an output
//! is one `impl Sink`. Here: the MCAP recording and live view, the CSV time
//! series, the plots and `summary.json`.

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

use super::error::RunError;
use crate::metrics::{History, RunSummary};
use crate::out_dir::{partial, publish};
use crate::record::{CsvWriter, Recorder};
use crate::sim::{Sim, SimError};

/// A flag a signal handler sets to stop a run at the current tick: the
/// signal's number (0: run on).
pub type Interrupt = Arc<AtomicUsize>;

/// The signal an interrupt flag holds (0: none, or no flag).
pub(crate) fn signalled(flag: Option<&Interrupt>) -> usize {
    flag.map_or(0, |f| f.load(Ordering::Relaxed))
}

/// How a run through [`run_sinks`] ended.
pub struct RunEnd {
    /// Its summary (as the sinks left it).
    pub summary: RunSummary,
    /// Its divergence or monitor stop, if it had one (the outputs up to it
    /// are written).
    pub diverged: Option<SimError>,
}

/// Step `sim` `ticks` ticks (or until it diverges, or `interrupt` is set),
/// telling every sink: `begin`, `tick` at the start and at every record
/// tick, `end` in order (so `summary.json` last sees what the others
/// added). `bar` shows progress.
pub fn run_sinks(
    sim: &mut Sim,
    sinks: &mut [&mut dyn Sink],
    ticks: u64,
    interrupt: Option<&Interrupt>,
    bar: Option<&indicatif::ProgressBar>,
) -> Result<RunEnd, RunError> {
    for s in sinks.iter_mut() {
        s.begin(sim)?;
    }
    for s in sinks.iter_mut() {
        s.tick(sim)?;
    }
    let every = sim.model().record_every();
    let t0 = Instant::now();
    let mut diverged = None;
    // The whole loop on the run's step pool: no hand-over per tick.
    let interrupted = sim.on_pool(|sim| -> Result<_, RunError> {
        for k in 0..ticks {
            let signal = signalled(interrupt);
            if signal != 0 {
                return Ok(Some(crate::metrics::Interrupted {
                    time_s: sim.time(),
                    ticks: sim.tick(),
                    signal: signal as i32,
                }));
            }
            if let Err(e) = sim.step() {
                diverged = Some(e);
                break;
            }
            if sim.tick().is_multiple_of(every) {
                for s in sinks.iter_mut() {
                    s.tick(sim)?;
                }
            }
            if let Some(b) = bar
                && k % 256 == 0
            {
                b.set_position(k);
            }
        }
        Ok(None)
    })?;
    let wall = t0.elapsed().as_secs_f64();
    let mut summary = sim.summary();
    summary.wall_s = wall;
    summary.realtime_factor = sim.time() / wall.max(1e-9);
    summary.interrupted = interrupted;
    summary.diverged = diverged.as_ref().map(|e: &SimError| e.to_string());
    for s in sinks.iter_mut() {
        s.end(sim, &mut summary)?;
    }
    Ok(RunEnd { summary, diverged })
}

/// One output of a run. Counting record ticks:
///
/// ```
/// # use std::sync::Arc;
/// use terrasim::metrics::RunSummary;
/// use terrasim::run::RunError;
/// use terrasim::sim::{Model, Sim};
/// use terrasim::sink::{Sink, run_sinks};
///
/// struct Ticks(u64);
/// impl Sink for Ticks {
///     fn tick(&mut self, _: &Sim) -> Result<(), RunError> {
///         self.0 += 1;
///         Ok(())
///     }
///     fn end(&mut self, _: &Sim, _: &mut RunSummary) -> Result<(), RunError> {
///         Ok(())
///     }
/// }
/// # let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
/// let model = Arc::new(Model::load(&dir.join("scenarios/straight_dry.toml"), &["duration=1.0"])?);
/// let mut sim = Sim::new(model.clone(), None)?;
/// let mut ticks = Ticks(0);
/// run_sinks(&mut sim, &mut [&mut ticks], model.ticks(), None, None)?;
/// assert_eq!(ticks.0, 1 + model.ticks() / model.record_every());
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub trait Sink: Send {
    /// Before the first tick. The default does nothing.
    fn begin(&mut self, _sim: &Sim) -> Result<(), RunError> {
        Ok(())
    }

    /// At a record tick (every [`crate::sim::Model::record_every`] ticks,
    /// and at the start).
    fn tick(&mut self, sim: &Sim) -> Result<(), RunError>;

    /// After the last tick: finish and publish what it writes. `summary` is
    /// the run's, as the sinks before it left it (a sink may add its own
    /// figures, as the recording adds its size).
    fn end(&mut self, sim: &Sim, summary: &mut RunSummary) -> Result<(), RunError>;
}

/// The error of writing `file`.
pub(crate) fn io(file: &Path) -> impl FnOnce(std::io::Error) -> RunError + '_ {
    move |source| RunError::Io {
        file: file.to_path_buf(),
        source,
    }
}

/// `run.mcap` (and `layout.json`, a Foxglove layout for it) and/or the
/// live Foxglove view.
pub struct RecordSink {
    rec: Option<Recorder>,
    /// The finished file, when there is one.
    mcap: Option<PathBuf>,
    /// Set to stop waiting for a live client.
    stop: Option<Interrupt>,
    /// Wait for a live client before the first tick.
    wait: bool,
}

impl RecordSink {
    /// Record `sim` into `out`/run.mcap (`mcap`) and/or serve it `live`:
    /// the static scene, the metadata and the inputs go out now, and
    /// `layout.json` is written.
    pub fn create(
        sim: &Sim,
        out: &Path,
        mcap: bool,
        live: Option<&crate::record::LiveOptions>,
        stop: Option<Interrupt>,
    ) -> Result<Self, RunError> {
        let path = out.join("run.mcap");
        let part = partial(&path);
        let rec = Recorder::create(mcap.then_some(part.as_path()), live, sim)?;
        rec.describe_run(sim)?;
        let lp = out.join("layout.json");
        let text = serde_json::to_string_pretty(&crate::record::layout::layout(sim)).expect("json");
        std::fs::write(partial(&lp), text).map_err(io(&lp))?;
        publish(&lp).map_err(io(&lp))?;
        Ok(Self {
            rec: Some(rec),
            mcap: mcap.then_some(path),
            stop,
            wait: live.is_some_and(|o| o.wait),
        })
    }
}

impl Sink for RecordSink {
    fn begin(&mut self, _sim: &Sim) -> Result<(), RunError> {
        if let Some(live) = self.rec.as_mut().and_then(Recorder::live) {
            eprintln!("live: open {} in Foxglove", live.url());
            if self.wait {
                eprintln!("live: waiting for a client to subscribe (Ctrl-C to stop)");
                let stop = self.stop.clone();
                live.wait_for_client(&|| signalled(stop.as_ref()) != 0);
            }
        }
        Ok(())
    }

    fn tick(&mut self, sim: &Sim) -> Result<(), RunError> {
        match &mut self.rec {
            Some(r) => Ok(r.record(sim)?),
            None => Ok(()),
        }
    }

    fn end(&mut self, sim: &Sim, summary: &mut RunSummary) -> Result<(), RunError> {
        let Some(mut r) = self.rec.take() else {
            return Ok(());
        };
        r.record_end(sim)?;
        summary.mcap_bytes = r.finish()?;
        if let Some(path) = &self.mcap {
            publish(path).map_err(io(path))?;
        }
        Ok(())
    }
}

/// `timeseries.csv` and `wheels.csv`.
pub struct CsvSink {
    csv: Option<CsvWriter>,
    path: PathBuf,
}

impl CsvSink {
    /// The CSV files of `sim` in `out`.
    pub fn create(sim: &Sim, out: &Path) -> Result<Self, RunError> {
        let path = out.join("timeseries.csv");
        let csv = CsvWriter::create(&partial(&path), sim).map_err(io(&path))?;
        Ok(Self {
            csv: Some(csv),
            path,
        })
    }
}

impl Sink for CsvSink {
    fn tick(&mut self, sim: &Sim) -> Result<(), RunError> {
        match &mut self.csv {
            Some(c) => c.record(sim).map_err(io(&self.path)),
            None => Ok(()),
        }
    }

    fn end(&mut self, _sim: &Sim, _summary: &mut RunSummary) -> Result<(), RunError> {
        let Some(c) = self.csv.take() else {
            return Ok(());
        };
        c.finish().map_err(io(&self.path))?;
        publish(&self.path).map_err(io(&self.path))?;
        let wheels = crate::record::wheels_path(&self.path);
        publish(&wheels).map_err(io(&wheels))
    }
}

/// The run's bounded history, and the plots drawn from it at the end
/// (when given a folder).
pub struct PlotSink {
    /// What the plots are drawn from (thinned as the run grows).
    pub history: History,
    out: Option<PathBuf>,
}

impl PlotSink {
    /// Keep `sim`'s history; draw the plots into `out` at the end (None:
    /// keep the history only).
    pub fn new(sim: &Sim, out: Option<&Path>) -> Self {
        Self {
            history: History::new(sim),
            out: out.map(Path::to_path_buf),
        }
    }
}

impl Sink for PlotSink {
    fn tick(&mut self, sim: &Sim) -> Result<(), RunError> {
        self.history.record(sim);
        Ok(())
    }

    fn end(&mut self, sim: &Sim, summary: &mut RunSummary) -> Result<(), RunError> {
        let Some(out) = &self.out else {
            return Ok(());
        };
        let (h, m, name) = (&self.history, sim.model(), sim.model().name());
        crate::plot::run_plots(h, name, out)?;
        crate::plot_terrain::terrain_plot(&m.terrain, h, name, out)?;
        if let Some(ruts) = &sim.state.ruts {
            crate::plot_ruts::ruts_plot(ruts, h, name, out)?;
        }
        crate::plot::estimation_plots(h, name, out)?;
        if let (Some(f), Some(fm)) = (&m.formation, &summary.formation) {
            let obstacles: Vec<_> = m.obstacles.iter().map(|o| o.footprint()).collect();
            crate::plot::formation_plots(h, f, fm, &obstacles, name, out)?;
        }
        Ok(())
    }
}

/// `summary.json`: the run's summary as the sinks before it left it.
pub struct SummarySink {
    path: PathBuf,
}

impl SummarySink {
    /// `summary.json` in `out`.
    pub fn new(out: &Path) -> Self {
        Self {
            path: out.join("summary.json"),
        }
    }
}

impl Sink for SummarySink {
    fn tick(&mut self, _sim: &Sim) -> Result<(), RunError> {
        Ok(())
    }

    fn end(&mut self, _sim: &Sim, summary: &mut RunSummary) -> Result<(), RunError> {
        let text = serde_json::to_string_pretty(summary).expect("json");
        std::fs::write(partial(&self.path), text).map_err(io(&self.path))?;
        publish(&self.path).map_err(io(&self.path))
    }
}
