//! `terrasim sweep`: a formation scenario over seeds and moved starts.

use std::path::PathBuf;

use crate::study::sweep::{self, SweepSpec};
use anyhow::Context as _;

/// Run a formation scenario many times and score it.
#[derive(clap::Args)]
pub(super) struct Args {
    /// Study file (plan, run on all cores, merge), or a scenario file
    /// with a [formation] (its runs over seeds and moved starts).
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
    /// Change the scenario before it is read: PATH=VALUE with a TOML value
    /// (`formation.slip_pid.kp=0.5`, `robot[1].urdf="../robot_2wd.urdf"`,
    /// `robot[*].drive.cap=0.3`); repeatable. Checked like the file.
    #[arg(long = "set", value_name = "PATH=VALUE", value_parser = super::OverrideParser)]
    set: Vec<crate::scenario::Override>,
    /// Output folder (default: out/sweep/NAME).
    #[arg(long)]
    out: Option<PathBuf>,
}

impl Args {
    /// Run it.
    pub(super) fn exec(self) -> anyhow::Result<()> {
        if super::study::is_study(&self.scenario) {
            // A study file: plan, run on all cores, merge.
            let (_, root) = super::study::plan(&self.scenario, self.out)?;
            let manifest = super::study::manifest_path(&root);
            super::study::run(&manifest, None, None, self.threads)?;
            super::study::merge(&[root], None, None)?;
            return Ok(());
        }
        let (s, out) = super::scenario_and_out(&self.scenario, &self.set, self.out, "out/sweep")?;
        let threads = self.threads.unwrap_or_else(super::cores);
        let spec = SweepSpec {
            runs: self.runs,
            jitter: self.jitter,
            threads,
        };
        let v = sweep::run(&s, &spec, &out)?;
        out!("{}", sweep::describe(&v));
        let csv = out.join("sweep.csv");
        std::fs::write(&csv, sweep::csv(&v))
            .with_context(|| format!("writing {}", csv.display()))?;
        outln!("wrote {}", csv.display());
        Ok(())
    }
}
