//! `terrasim table3`: the paper's Table III from the Fig. 9/10 scenarios,
//! paper-faithful and robust tunings side by side.

use std::path::PathBuf;

use crate::study::table3;

/// Run both tunings' Fig. 9/10 scenarios (and their sweeps) and print
/// Table III beside the paper's.
#[derive(clap::Args)]
pub(super) struct Args {
    /// Folder holding the scenario files (fig9_off.toml ... and
    /// fig9_off_robust.toml ...).
    #[arg(long)]
    scenarios: Option<PathBuf>,
    /// Output folder.
    #[arg(long, default_value = "out/table3")]
    out: PathBuf,
    /// Sweep runs per scenario (other noise seeds, starts moved; 0: none).
    #[arg(long, default_value_t = 16)]
    runs: usize,
    /// Radius the sweep moves each start within, m.
    #[arg(long, default_value_t = 1.0)]
    jitter: f64,
    /// Sweep runs in flight at once (default: all cores).
    #[arg(long)]
    threads: Option<usize>,
}

impl Args {
    /// Run it.
    pub(super) fn exec(self) -> anyhow::Result<()> {
        let dir = self
            .scenarios
            .unwrap_or_else(|| super::repo_root().join("scenarios"));
        let spec = table3::Table3Spec {
            sweep_runs: self.runs,
            jitter: self.jitter,
            threads: self.threads.unwrap_or_else(super::cores),
        };
        let runs = table3::run(&dir, &self.out, &spec, true)?;
        let labels: Vec<&str> = runs.iter().map(|t| t.label.as_str()).collect();
        let cells = table3::cells(&runs);
        out!("{}", table3::markdown(&cells, &labels));
        let [md, csv] = table3::write(&cells, &labels, &self.out)?;
        let plots = crate::plot_table3::table3_plot(&cells, &labels, &self.out)?;
        outln!(
            "wrote {}, {} and {}",
            md.display(),
            csv.display(),
            plots[0].display()
        );
        Ok(())
    }
}
