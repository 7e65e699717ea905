//! `terrasim plan`, `merge`, and the study side of `run` and `sweep`: a
//! study file planned into a manifest, run whole or by shards, merged.

use std::path::{Path, PathBuf};

use crate::study::batch::{self, Shard};
use crate::study::manifest::{self, Manifest};
use crate::study::merge;
use crate::study::spec::StudySpec;
use anyhow::Context as _;

/// The manifest file of a study output folder.
pub(super) fn manifest_path(root: &Path) -> PathBuf {
    root.join("manifest.json")
}

/// Whether `path` is a study file (a top-level `scenario` key) rather than
/// a scenario.
pub(super) fn is_study(path: &Path) -> bool {
    crate::input::read_text(path, "study or scenario")
        .ok()
        .and_then(|t| toml::from_str::<toml::Table>(&t).ok())
        .is_some_and(|t| t.contains_key("scenario") && !t.contains_key("robot"))
}

/// Plan `study` into `out` (default out/study/NAME); returns the manifest
/// and the folder.
pub(super) fn plan(study: &Path, out: Option<PathBuf>) -> anyhow::Result<(Manifest, PathBuf)> {
    let spec = StudySpec::load(study)?;
    let m = manifest::plan(&spec)?;
    let root = out.unwrap_or_else(|| PathBuf::from("out/study").join(&spec.name));
    let path = manifest_path(&root);
    m.save(&path)
        .with_context(|| format!("writing {}", path.display()))?;
    Ok((m, root))
}

/// Run the manifest at `path` (its folder is the output folder): one shard
/// (`--shard`, else the scheduler's environment), or all of it.
pub(super) fn run(
    path: &Path,
    shard: Option<Shard>,
    shards: Option<usize>,
    threads: Option<usize>,
) -> anyhow::Result<()> {
    let m = Manifest::load(path)?;
    let root = path.parent().unwrap_or(Path::new(".")).to_path_buf();
    let shard = match shard {
        Some(s) => Some(s),
        None => Shard::from_env(|k| std::env::var(k).ok(), shards).map_err(anyhow::Error::msg)?,
    };
    let threads = threads.unwrap_or_else(super::cores);
    let r = batch::run_batch(
        &m,
        &root,
        shard,
        threads,
        true,
        Some(super::interrupt_flag()?),
    )?;
    let which = shard.map_or("all runs".to_string(), |s| format!("shard {}/{}", s.k, s.n));
    outln!(
        "{}: {which}: {} runs, {} done now ({} diverged or failed), {} already done; results in {}",
        m.study,
        r.selected,
        r.ran,
        r.not_ok,
        r.skipped,
        root.join("runs").display()
    );
    if r.interrupted {
        eprintln!("interrupted: the finished runs are kept; run again to finish");
        std::process::exit(130);
    }
    Ok(())
}

/// Rerun run `index` of the manifest with its full outputs (MCAP, plots)
/// into `out` (default: its folder under the study's).
pub(super) fn rerun(path: &Path, index: usize, out: Option<PathBuf>) -> anyhow::Result<()> {
    let m = Manifest::load(path)?;
    anyhow::ensure!(
        index < m.runs.len(),
        "--index {index}: {} has runs 0..={}",
        path.display(),
        m.runs.len().saturating_sub(1)
    );
    let s = m.scenario_of(index)?;
    let out = out.unwrap_or_else(|| {
        batch::run_dir(path.parent().unwrap_or(Path::new(".")), index).join("full")
    });
    let opts = crate::run::RunOptions {
        out: out.clone(),
        mcap: true,
        plots: true,
        ..Default::default()
    };
    let summary = crate::run::run(&s, &opts)?;
    out!("{}", crate::run::describe(&summary));
    outln!("run {index} of {}: outputs in {}", m.study, out.display());
    Ok(())
}

/// Merge the results in `dirs` (the manifest from `manifest` or the first
/// folder) into `out` (default: the first folder): merged.csv, report.md.
pub(super) fn merge(
    dirs: &[PathBuf],
    manifest: Option<PathBuf>,
    out: Option<PathBuf>,
) -> anyhow::Result<merge::Merged> {
    let first = dirs
        .first()
        .context("merge: give at least one study folder")?;
    let mpath = manifest.unwrap_or_else(|| manifest_path(first));
    let m = Manifest::load(&mpath)?;
    let merged = merge::merge(&m, dirs);
    let out = out.unwrap_or_else(|| first.clone());
    std::fs::create_dir_all(&out).with_context(|| format!("creating {}", out.display()))?;
    for (name, text) in [("merged.csv", &merged.csv), ("report.md", &merged.report)] {
        let p = out.join(name);
        std::fs::write(&p, text).with_context(|| format!("writing {}", p.display()))?;
    }
    for (k, (param, panels)) in merged.figures.iter().enumerate() {
        crate::plot::curve_plots(
            &out,
            &format!("study_param{k}"),
            &format!(
                "{}: the metrics against {param} (mean, min, max over the other runs)",
                m.study
            ),
            panels,
        )?;
    }
    out!("{}", merged.report);
    outln!(
        "wrote {}, {} and {} figures (study_paramK.png/.svg, K: the varied parameters in order)",
        out.join("merged.csv").display(),
        out.join("report.md").display(),
        merged.figures.len()
    );
    Ok(merged)
}

/// `terrasim plan`.
#[derive(clap::Args)]
pub(super) struct PlanArgs {
    /// Study file (TOML).
    study: PathBuf,
    /// Output folder (default: out/study/NAME); the manifest is
    /// OUT/manifest.json.
    #[arg(long)]
    out: Option<PathBuf>,
}

impl PlanArgs {
    /// Run it.
    pub(super) fn exec(self) -> anyhow::Result<()> {
        let (m, root) = plan(&self.study, self.out)?;
        outln!(
            "{}: {} runs varying {}; inputs hash {}; wrote {}",
            m.study,
            m.runs.len(),
            if m.varied.is_empty() {
                "the starts".to_string()
            } else {
                m.varied.join(", ")
            },
            m.inputs_hash,
            manifest_path(&root).display()
        );
        outln!(
            "next: terrasim run {} [--shard K/N], then terrasim merge {}",
            manifest_path(&root).display(),
            root.display()
        );
        Ok(())
    }
}

/// `terrasim merge`.
#[derive(clap::Args)]
pub(super) struct MergeArgs {
    /// Study output folders (the local one, or every shard's).
    #[arg(required = true)]
    dirs: Vec<PathBuf>,
    /// Manifest (default: the first folder's manifest.json).
    #[arg(long)]
    manifest: Option<PathBuf>,
    /// Where merged.csv and report.md go (default: the first folder).
    #[arg(long)]
    out: Option<PathBuf>,
}

impl MergeArgs {
    /// Run it; exit 1 when runs are missing, failed or mismatched.
    pub(super) fn exec(self) -> anyhow::Result<()> {
        let m = merge(&self.dirs, self.manifest, self.out)?;
        if !(m.missing.is_empty() && m.mismatched.is_empty() && m.corrupt.is_empty()) {
            std::process::exit(1);
        }
        Ok(())
    }
}
