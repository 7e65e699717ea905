//! `terrasim regress`: a suite of scenarios against golden results.

use std::path::PathBuf;

use crate::study::regress::{self, Suite};
use anyhow::Context as _;

/// Run a suite's scenarios against their golden results (summary figures
/// and 1 Hz traces); exit 1 when any differs beyond the suite's tolerances.
#[derive(clap::Args)]
pub(super) struct Args {
    /// Suite file (default: the bundled regress/bundled.toml).
    suite: Option<PathBuf>,
    /// Write the goldens from this run instead of comparing.
    #[arg(long)]
    bless: bool,
    /// Also write a JUnit XML report here.
    #[arg(long)]
    junit: Option<PathBuf>,
    /// Cases in flight at once (default: all cores).
    #[arg(long)]
    threads: Option<usize>,
}

impl Args {
    /// Run it.
    pub(super) fn exec(self) -> anyhow::Result<()> {
        let path = self
            .suite
            .unwrap_or_else(|| super::in_repo("regress/bundled.toml"));
        let suite = Suite::load(&path)?;
        let outcomes = regress::run(
            &suite,
            self.bless,
            self.threads.unwrap_or_else(super::cores),
        )?;
        let mut failed = 0;
        for o in &outcomes {
            if o.failures.is_empty() {
                outln!("ok      {} ({:.1} s)", o.name, o.wall_s);
            } else {
                failed += 1;
                outln!("FAILED  {}", o.name);
                for f in &o.failures {
                    outln!("          {f}");
                }
            }
        }
        if let Some(j) = &self.junit {
            let name = path
                .file_stem()
                .map_or("regress".into(), |s| s.to_string_lossy().into_owned());
            std::fs::write(j, regress::junit(&name, &outcomes))
                .with_context(|| format!("writing {}", j.display()))?;
        }
        outln!(
            "{}: {} cases, {} {}",
            path.display(),
            outcomes.len(),
            if self.bless { "blessed" } else { "failed:" },
            if self.bless {
                String::new()
            } else {
                failed.to_string()
            }
        );
        if failed > 0 {
            std::process::exit(1);
        }
        Ok(())
    }
}
