//! `terrasim check`: validate a URDF or a scenario without running it.

use std::path::PathBuf;

use crate::run::{Checked, check_with};

/// Validate a URDF (.urdf) or a scenario (.toml) without running it.
#[derive(clap::Args)]
pub(super) struct Args {
    /// File to check.
    file: PathBuf,
    /// Change the scenario (a .toml) before it is read: PATH=VALUE with a TOML value
    /// (`formation.slip_pid.kp=0.5`, `robot[1].urdf="../robot_2wd.urdf"`,
    /// `robot[*].drive.cap=0.3`); repeatable. Checked like the file.
    #[arg(long = "set", value_name = "PATH=VALUE", value_parser = super::OverrideParser)]
    set: Vec<crate::scenario::Override>,
}

impl Args {
    /// Run it.
    pub(super) fn exec(self) -> anyhow::Result<()> {
        let file = self.file.display();
        match check_with(&self.file, &self.set)? {
            Checked::Robot(d) => outln!(
                "{file}: robot '{}' OK: {} bodies, {} wheels ({} driven), {} pivots, {} casters, mass {:.3} kg",
                d.name,
                d.bodies.len(),
                d.wheels.len(),
                d.wheels.iter().filter(|w| w.driven).count(),
                d.pivots.len(),
                d.casters.len(),
                d.total_mass()
            ),
            Checked::Scenario(s) => outln!(
                "{file}: scenario '{}' OK: {} robots, {:.1} s at dt = {} s",
                s.name,
                s.robot.len(),
                s.duration,
                s.dt
            ),
        }
        Ok(())
    }
}
