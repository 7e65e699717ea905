//! `terrasim curves`: force-slip curves of surfaces and soils.

use std::path::PathBuf;

/// Force-slip curves at the robot's static wheel load.
#[derive(clap::Args)]
pub(super) struct Args {
    /// Hard surface from terrain/surfaces.toml (repeatable).
    #[arg(long)]
    surface: Vec<String>,
    /// Soil from terrain/soils.toml (repeatable).
    #[arg(long)]
    soil: Vec<String>,
    /// Output folder.
    #[arg(long, default_value = "out/curves")]
    out: PathBuf,
}

impl Args {
    /// Run it.
    pub(super) fn exec(self) -> anyhow::Result<()> {
        let repo = super::repo_root();
        let (surfaces, soils) = if self.surface.is_empty() && self.soil.is_empty() {
            (
                vec!["robot_dry".into(), "robot_wet".into()],
                vec!["lean_clay_robot".into(), "dry_sand_robot".into()],
            )
        } else {
            (self.surface, self.soil)
        };
        let (wheel, load) = super::robot_wheel(&repo)?;
        let req = crate::tools::curves::CurvesRequest {
            surfaces,
            soils,
            load,
            wheel,
            out: self.out,
        };
        let surfaces = crate::tyre::SurfaceLibrary::load(&repo.join("terrain/surfaces.toml"))?;
        let soils = crate::tyre::SoilLibrary::load(&repo.join("terrain/soils.toml"))?;
        for f in crate::tools::curves::curves(&req, &surfaces, &soils)? {
            outln!("wrote {}", f.display());
        }
        Ok(())
    }
}
