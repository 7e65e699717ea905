//! `terrasim diff`: two recordings compared field by field.

use std::path::PathBuf;

use crate::study::diff::{self, Tolerances};

/// Compare two runs (folders or MCAP files): per channel and field the
/// largest absolute and relative difference and the first time a tolerance
/// is passed, and what differs in their inputs. Exit 0 within tolerances,
/// 1 otherwise, 2 when a file cannot be read.
#[derive(clap::Args)]
pub(super) struct Args {
    /// First run (folder with run.mcap, or an MCAP file).
    a: PathBuf,
    /// Second run.
    b: PathBuf,
    /// Tolerance file (TOML: `abs`, `rel`, `[[rule]] match = "CHANNEL:FIELD"`,
    /// `abs`, `rel`); default abs 1e-9, rel 1e-6.
    #[arg(long)]
    tolerances: Option<PathBuf>,
}

impl Args {
    /// Run it.
    pub(super) fn exec(self) -> anyhow::Result<()> {
        let tol = match &self.tolerances {
            Some(p) => Tolerances::load(p).unwrap_or_else(|e| fail(e)),
            None => Tolerances::default(),
        };
        let d = diff::diff(&self.a, &self.b, &tol).unwrap_or_else(|e| fail(e));
        out!("{}", d.describe());
        if !d.within() {
            std::process::exit(1);
        }
        Ok(())
    }
}

/// A file that cannot be read: exit 2 (1 means "they differ").
fn fail(e: impl std::fmt::Display) -> ! {
    eprintln!("Error: {e}");
    std::process::exit(2)
}
