//! `terrasim compare`: one scenario per robot variant, side by side.

use std::path::PathBuf;

use terrasim::study::compare;

/// Run one scenario once per robot variant and print the metrics side by side.
#[derive(clap::Args)]
pub struct Args {
    /// Scenario file.
    scenario: PathBuf,
    /// Robot URDF (repeatable; e.g. --urdf robot.urdf --urdf robot_2wd.urdf).
    #[arg(long, required = true)]
    urdf: Vec<PathBuf>,
    /// Output folder (default: out/compare/NAME).
    #[arg(long)]
    out: Option<PathBuf>,
}

impl Args {
    /// Run it.
    pub fn exec(self) -> anyhow::Result<()> {
        let (s, out) = super::scenario_and_out(&self.scenario, self.out, "out/compare")?;
        let v = compare::run(&s, &self.urdf, &out)?;
        out!("{}", compare::describe(&v));
        compare::plot(&v, &s.name, &out)?;
        outln!("outputs in {}", out.display());
        Ok(())
    }
}
