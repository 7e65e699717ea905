//! `terrasim compare`: one scenario per robot variant, side by side.

use std::path::PathBuf;

use crate::study::compare;

/// Run one scenario once per robot variant and print the metrics side by side.
#[derive(clap::Args)]
pub(super) struct Args {
    /// Scenario file.
    scenario: PathBuf,
    /// Robot URDF (repeatable; e.g. --urdf robot.urdf --urdf robot_2wd.urdf).
    #[arg(long, required = true)]
    urdf: Vec<PathBuf>,
    /// Change the scenario before it is read: PATH=VALUE with a TOML value
    /// (`formation.slip_pid.kp=0.5`, `robot[1].urdf="../robot_2wd.urdf"`,
    /// `robot[*].drive.cap=0.3`); repeatable. Checked like the file.
    #[arg(long = "set", value_name = "PATH=VALUE", value_parser = super::OverrideParser)]
    set: Vec<crate::scenario::Override>,
    /// Output folder (default: out/compare/NAME).
    #[arg(long)]
    out: Option<PathBuf>,
}

impl Args {
    /// Run it.
    pub(super) fn exec(self) -> anyhow::Result<()> {
        let (s, out) = super::scenario_and_out(&self.scenario, &self.set, self.out, "out/compare")?;
        let v = compare::run(&s, &self.urdf, &out)?;
        out!("{}", compare::describe(&v));
        compare::plot(&v, &s.name, &out)?;
        outln!("outputs in {}", out.display());
        Ok(())
    }
}
