//! `terrasim table3`: the paper's Table III from the Fig. 9/10 scenarios.

use std::path::PathBuf;

use terrasim::study::table3;

/// Run the Fig. 9/10 scenarios and print a Table III-style table.
#[derive(clap::Args)]
pub struct Args {
    /// Folder holding the four scenario files.
    #[arg(long)]
    scenarios: Option<PathBuf>,
    /// Output folder.
    #[arg(long, default_value = "out/table3")]
    out: PathBuf,
}

impl Args {
    /// Run it.
    pub fn exec(self) -> anyhow::Result<()> {
        let dir = self
            .scenarios
            .unwrap_or_else(|| super::repo_root().join("scenarios"));
        let rows = table3::run(&dir, &self.out, true)?;
        out!("{}", table3::markdown(&rows));
        let [md, csv] = table3::write(&rows, &self.out)?;
        outln!("wrote {} and {}", md.display(), csv.display());
        Ok(())
    }
}
