//! `terrasim rig`: the single-wheel rig beside the direct Wong-Reece solution.

use crate::tools::rig::{self, RigRequest};

/// Single-wheel rig: one wheel under a fixed load at a fixed slip, until steady.
#[derive(clap::Args)]
pub(super) struct Args {
    /// Ground (surface or soil name).
    #[arg(long, default_value = "lean_clay_robot")]
    ground: String,
    /// Vertical load, N (default: the robot's static wheel load, from robot.urdf).
    #[arg(long)]
    load: Option<f64>,
    /// Slip ratios to hold (repeatable).
    #[arg(long, default_values_t = [0.1, 0.3, 0.5, 0.8])]
    slip: Vec<f64>,
    /// Carriage speed, m/s.
    #[arg(long, default_value_t = 0.5)]
    speed: f64,
    /// Passes along the same lane; more than one makes the soil keep its
    /// ruts (`[deformation]` on), each later pass running in them.
    #[arg(long, default_value_t = 1)]
    passes: usize,
    /// Slip of the passes after the first (default: the first's): e.g.
    /// `--passes 2 --slip 0.1 --then-slip 0.9`, a wheel spinning harder in
    /// the rut of a gentle pass.
    #[arg(long)]
    then_slip: Option<f64>,
}

impl Args {
    /// Run it.
    pub(super) fn exec(self) -> anyhow::Result<()> {
        let repo = super::repo_root();
        let soils = crate::tyre::SoilLibrary::load(&repo.join("terrain/soils.toml"))?;
        let soil = soils.get(&self.ground).ok();
        let (wheel, static_load) = super::robot_wheel(&repo)?;
        let load = self.load.unwrap_or(static_load);
        let (ground, speed) = (&self.ground, self.speed);
        outln!(
            "single-wheel rig on {ground}, load {load:.3} N, carriage {speed} m/s, wheel r {} b {}",
            wheel.0,
            wheel.1
        );
        anyhow::ensure!(
            (1..=100).contains(&self.passes),
            "--passes: expected 1 to 100, got {}",
            self.passes
        );
        outln!(
            "{:>4} {:>6} {:>9} {:>9} {:>10} {:>11} | {:>10} {:>10} {:>11}",
            "pass",
            "slip",
            "load N",
            "DP N",
            "T N m",
            "sinkage mm",
            "direct DP",
            "direct T",
            "direct z mm"
        );
        if let Some(s) = self.then_slip {
            anyhow::ensure!(
                (0.0..0.95).contains(&s),
                "--then-slip: expected a slip in [0, 0.95), got {s}"
            );
            anyhow::ensure!(
                self.passes > 1,
                "--then-slip: sets the slip of the passes after the first; give --passes 2 or more"
            );
        }
        // The rig's URDF goes to a private folder, removed when it drops.
        let scratch = crate::contain::scratch("terrasim-rig-")?;
        for s in self.slip {
            anyhow::ensure!(
                (0.0..0.95).contains(&s),
                "--slip: expected a slip in [0, 0.95), got {s}"
            );
            let (passes, rtf) = rig::run_passes(&RigRequest {
                ground: self.ground.clone(),
                load,
                slip: s,
                then_slip: self.then_slip,
                speed,
                wheel,
                duration: 4.0,
                passes: self.passes,
                repo: repo.clone(),
                scratch: scratch.path().to_path_buf(),
            })?;
            for (k, r) in passes.iter().enumerate() {
                // The direct solution is of fresh soil: the first pass.
                let d = (k == 0)
                    .then(|| soil.and_then(|soil| rig::direct(soil, wheel, r)))
                    .flatten();
                let (dd, dt, dz) = d.map_or((f64::NAN, f64::NAN, f64::NAN), |d| {
                    (d.drawbar_pull, d.torque, d.sinkage * 1e3)
                });
                outln!(
                    "{:>4} {:>6.3} {:>9.3} {:>9.3} {:>10.4} {:>11.4} | {:>10.3} {:>10.4} {:>11.4}",
                    k + 1,
                    r.slip,
                    r.load,
                    r.drawbar_pull,
                    r.torque,
                    r.sinkage * 1e3,
                    dd,
                    dt,
                    dz
                );
            }
            outln!(
                "     ({} pass{} of 4 s at slip {s}: {rtf:.1}x real time{})",
                self.passes,
                if self.passes == 1 { "" } else { "es" },
                if self.passes > 1 {
                    ", deformation on, 1 cm nodes"
                } else {
                    ""
                }
            );
        }
        Ok(())
    }
}
