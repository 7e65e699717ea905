//! `terrasim gain`: the estimator's constant gain from its calibration maneuver.

use std::path::PathBuf;

use crate::scenario::Scenario;
use anyhow::Context as _;

/// Compute the estimator's constant gain and write the gain file.
#[derive(clap::Args)]
pub(super) struct Args {
    /// Scenario file.
    scenario: PathBuf,
}

impl Args {
    /// Run it.
    pub(super) fn exec(self) -> anyhow::Result<()> {
        let s = Scenario::load(&self.scenario)?;
        // The maneuver and the gain's convergence take tens of seconds.
        let spinner = indicatif::ProgressBar::new_spinner();
        spinner.set_style(
            indicatif::ProgressStyle::with_template("{spinner} {msg} {elapsed_precise}")
                .expect("a valid template"),
        );
        spinner.set_message(format!("calibrating {}", s.name));
        spinner.enable_steady_tick(std::time::Duration::from_millis(200));
        let result = crate::tools::gain::calibrate(&s);
        spinner.finish_and_clear();
        let (g, path) =
            result.with_context(|| format!("calibrating {}", self.scenario.display()))?;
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
        Ok(())
    }
}
