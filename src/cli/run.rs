//! `terrasim run`: one scenario, with its outputs.

use std::path::PathBuf;

use crate::run::{self as runner, RunOptions};
use anyhow::Context as _;

/// Run a scenario and write run.mcap, summary.json (and timeseries.csv).
#[derive(clap::Args)]
pub(super) struct Args {
    /// Scenario file (default: the bundled scenarios/straight_dry.toml), or
    /// a study's manifest.json (see `terrasim plan`).
    scenario: Option<PathBuf>,
    /// Change the scenario before it is read: PATH=VALUE with a TOML value
    /// (`formation.slip_pid.kp=0.5`, `robot[1].urdf="../robot_2wd.urdf"`,
    /// `robot[*].drive.cap=0.3`); repeatable. Checked like the file.
    #[arg(long = "set", value_name = "PATH=VALUE", value_parser = super::OverrideParser)]
    set: Vec<crate::scenario::Override>,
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
    /// With a study manifest: run only shard K of N (K from 0); default:
    /// the scheduler's (SLURM_ARRAY_TASK_ID, JOB_COMPLETION_INDEX,
    /// HQ_TASK_ID), else all runs.
    #[arg(long, value_parser = crate::study::batch::Shard::parse)]
    shard: Option<crate::study::batch::Shard>,
    /// With a study manifest: the shard count where the scheduler gives
    /// only an index (JOB_COMPLETION_INDEX, HQ_TASK_ID).
    #[arg(long)]
    shards: Option<usize>,
    /// With a study manifest: rerun this one run with its full outputs.
    #[arg(long)]
    index: Option<usize>,
    /// Threads: for a scenario, the threads its simulation steps on
    /// (default: all cores for 64 robots or more, else 1; the outputs are
    /// byte-identical for every count); for a study manifest, the runs in
    /// flight at once, one thread each (default: all cores).
    #[arg(long, value_parser = clap::builder::RangedU64ValueParser::<usize>::new().range(1..=4096))]
    threads: Option<usize>,
    /// Serve the run live over the Foxglove WebSocket protocol (open
    /// ws://HOST:PORT in Foxglove: "Open connection"), with the MCAP's
    /// channels; the MCAP is written as without --live.
    #[arg(long)]
    live: bool,
    /// With --live: the interface to listen on (0.0.0.0: all).
    #[arg(long, default_value = "127.0.0.1", requires = "live")]
    host: String,
    /// With --live: the TCP port (0: any free one, printed).
    #[arg(long, default_value_t = 8765, requires = "live")]
    port: u16,
    /// With --live: simulated seconds per wall-clock second (1: real time,
    /// 0.5: half speed, `max`: as fast as it runs).
    #[arg(long, value_name = "X", default_value = "1", requires = "live",
          value_parser = crate::record::live::parse_realtime)]
    // Spelled out so that clap takes the parser's Option<f64> as the value
    // (a bare `Option<T>` field means "T, if given").
    realtime: std::option::Option<f64>,
    /// With --live: hold the run at t = 0 until a client subscribes.
    #[arg(long, requires = "live")]
    wait: bool,
    /// Rerun the run a terrasim MCAP recorded, from the scenario, inputs,
    /// overrides and seed attached to it (output: --out, default
    /// out/rerun/NAME); the new MCAP is byte-identical.
    #[arg(long, value_name = "RUN.MCAP", conflicts_with = "scenario")]
    from: Option<PathBuf>,
}

impl Args {
    /// Run it.
    pub(super) fn exec(self) -> anyhow::Result<()> {
        let path = self
            .scenario
            .unwrap_or_else(|| super::in_repo("scenarios/straight_dry.toml"));
        if path.extension().is_some_and(|e| e == "json") {
            // A study manifest: run its runs (or one of them).
            return match self.index {
                Some(i) => super::study::rerun(&path, i, self.out),
                None => super::study::run(&path, self.shard, self.shards, self.threads),
            };
        }
        // A rerun's inputs go to a private folder with a random name, removed
        // when `scratch` drops (on every return below; dropped by hand before
        // an exit, which runs no destructor).
        let mut scratch = None;
        let (s, out) = match &self.from {
            Some(mcap) => {
                anyhow::ensure!(
                    self.set.is_empty() && self.seed.is_none(),
                    "--from reruns a recording as it was: no --set or --seed"
                );
                let dir = scratch.insert(crate::contain::scratch("terrasim-rerun-")?);
                let s = crate::record::provenance::scenario_from(mcap, dir.path())?;
                let out = self
                    .out
                    .unwrap_or_else(|| PathBuf::from("out/rerun").join(&s.name));
                (s, out)
            }
            None => super::scenario_and_out(&path, &self.set, self.out, "out")?,
        };
        let opts = RunOptions {
            out: out.clone(),
            seed: self.seed,
            mcap: !self.no_mcap,
            csv: self.csv,
            plots: !self.no_plots,
            progress: s.duration * s.robot.len() as f64 > 20.0,
            interrupt: Some(super::interrupt_flag()?),
            live: self.live.then(|| crate::record::LiveOptions {
                host: self.host.clone(),
                port: self.port,
                realtime: self.realtime,
                wait: self.wait,
            }),
            threads: self.threads,
        };
        let result = runner::run(&s, &opts);
        drop(scratch);
        let summary = result.with_context(|| format!("running {}", s.file.display()))?;
        out!("{}", runner::describe(&summary));
        outln!("outputs in {}", out.display());
        if let Some(i) = &summary.interrupted {
            eprintln!(
                "interrupted by signal {} at t = {:.3} s (tick {}); outputs cover the run up to then",
                i.signal, i.time_s, i.ticks
            );
            // The shell's convention: 128 + the signal (130 SIGINT, 143 SIGTERM).
            std::process::exit(128 + i.signal);
        }
        Ok(())
    }
}
