//! `terrasim gain`: the estimator's constant gain from its calibration maneuver.

use std::path::PathBuf;

use anyhow::Context as _;
use terrasim::scenario::Scenario;

/// Compute the estimator's constant gain and write the gain file.
#[derive(clap::Args)]
pub struct Args {
    /// Scenario file.
    scenario: PathBuf,
}

impl Args {
    /// Run it.
    pub fn exec(self) -> anyhow::Result<()> {
        let s = Scenario::load(&self.scenario)?;
        let (g, path) = terrasim::tools::gain::calibrate(&s)
            .with_context(|| format!("calibrating {}", self.scenario.display()))?;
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
