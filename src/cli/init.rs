//! `terrasim init`: write the bundled data (robots, terrain, scenarios,
//! regression suite) into a folder to run and edit.

use std::path::PathBuf;

/// Write the bundled robots, terrain and soil libraries, scenarios and
/// regression suite into a folder (default: ./terrasim-data), to run and
/// edit them (`terrasim run DIR/scenarios/straight_dry.toml`).
#[derive(clap::Args)]
pub(super) struct Args {
    /// Folder to write into (created if missing).
    #[arg(default_value = "terrasim-data")]
    dir: PathBuf,
    /// Overwrite bundled files already there (other files are left alone).
    #[arg(long)]
    force: bool,
}

impl Args {
    /// Run it.
    pub(super) fn exec(self) -> anyhow::Result<()> {
        let files = crate::bundled::write_to(&self.dir, self.force)?;
        outln!(
            "{} files written under {}; try: terrasim run {}",
            files.len(),
            self.dir.display(),
            self.dir.join("scenarios/straight_dry.toml").display()
        );
        Ok(())
    }
}
