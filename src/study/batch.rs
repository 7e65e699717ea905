//! Running a planned study, all of it or one shard: each run's result is
//! written atomically to `ROOT/runs/NNNNNN/result.json`, and a run whose
//! result exists (made from the same inputs) is skipped, so a retried
//! shard or pod redoes nothing. Shards come from `--shard K/N` or from the
//! scheduler's environment (Slurm job arrays, Kubernetes Indexed Jobs,
//! HyperQueue).

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering};

use serde::{Deserialize, Serialize};

use super::flatten::{Column, columns};
use super::manifest::Manifest;
use crate::run::{RunError, RunOptions};

/// Shard `k` of `n` (0-based): the runs whose index is k modulo n.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shard {
    /// This shard, 0..n.
    pub k: usize,
    /// Shards in all.
    pub n: usize,
}

impl Shard {
    /// Parse `K/N` (0 <= K < N).
    pub fn parse(s: &str) -> Result<Self, String> {
        let bad = || format!("expected K/N with 0 <= K < N (K from 0), got `{s}`");
        let (k, n) = s.split_once('/').ok_or_else(bad)?;
        let (k, n): (usize, usize) = (
            k.trim().parse().map_err(|_| bad())?,
            n.trim().parse().map_err(|_| bad())?,
        );
        (k < n).then_some(Self { k, n }).ok_or_else(bad)
    }

    /// Whether run `index` is in this shard.
    pub fn contains(&self, index: usize) -> bool {
        index % self.n == self.k
    }

    /// The shard a scheduler gave this process, from its environment
    /// (`var` reads a variable): Slurm's `SLURM_ARRAY_TASK_ID` with
    /// `SLURM_ARRAY_TASK_COUNT` (IDs counted from `SLURM_ARRAY_TASK_MIN`),
    /// else Kubernetes' `JOB_COMPLETION_INDEX` or HyperQueue's
    /// `HQ_TASK_ID` with `shards` as the count. None: no scheduler.
    pub fn from_env(
        var: impl Fn(&str) -> Option<String>,
        shards: Option<usize>,
    ) -> Result<Option<Self>, String> {
        let num = |name: &str| -> Result<Option<usize>, String> {
            match var(name) {
                None => Ok(None),
                Some(v) => v.trim().parse().map(Some).map_err(|_| {
                    format!("{name}={}: expected a whole number", crate::echo::shown(&v))
                }),
            }
        };
        if let Some(id) = num("SLURM_ARRAY_TASK_ID")? {
            let n = num("SLURM_ARRAY_TASK_COUNT")?.or(shards).ok_or(
                "SLURM_ARRAY_TASK_ID is set but not SLURM_ARRAY_TASK_COUNT (give --shards)",
            )?;
            let min = num("SLURM_ARRAY_TASK_MIN")?.unwrap_or(0);
            let k = id.checked_sub(min).ok_or(format!(
                "SLURM_ARRAY_TASK_ID {id} below SLURM_ARRAY_TASK_MIN {min}"
            ))?;
            return Self::parse(&format!("{k}/{n}")).map(Some).map_err(|_| {
                format!(
                    "SLURM_ARRAY_TASK_ID={id} (less SLURM_ARRAY_TASK_MIN={min}) with \
                     SLURM_ARRAY_TASK_COUNT={n}: expected a task ID from {min} to {} \
                     and a count of at least 1",
                    (min + n).saturating_sub(1)
                )
            });
        }
        for name in ["JOB_COMPLETION_INDEX", "HQ_TASK_ID"] {
            if let Some(k) = num(name)? {
                let n = shards.ok_or(format!(
                    "{name} is set: give the shard count with --shards (or plan --shards)"
                ))?;
                return Self::parse(&format!("{k}/{n}"))
                    .map(Some)
                    .map_err(|e| format!("{name}: {e}"));
            }
        }
        Ok(None)
    }
}

/// What became of one run.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct RunResult {
    /// Run index in the manifest.
    pub index: usize,
    /// Its seed.
    pub seed: u64,
    /// The manifest's input hash the run was made from.
    pub inputs_hash: String,
    /// Its overrides.
    pub overrides: Vec<String>,
    /// `ok`, `diverged` (a physics result: the run stopped with a report)
    /// or `failed` (it could not run; see `error`).
    pub status: String,
    /// Why it diverged or failed.
    pub error: Option<String>,
    /// Metric columns (null: undefined).
    pub metrics: Vec<Column>,
}

/// Folder of run `index` relative to a study's output folder.
fn run_rel(index: usize) -> PathBuf {
    Path::new("runs").join(format!("{index:06}"))
}

/// Folder of run `index` under a study's output folder.
pub fn run_dir(root: &Path, index: usize) -> PathBuf {
    root.join(run_rel(index))
}

/// The result file of run `index`.
pub fn result_path(root: &Path, index: usize) -> PathBuf {
    run_dir(root, index).join("result.json")
}

/// A complete result of run `index` made from the manifest's inputs, if
/// `root` holds one.
pub fn existing(root: &Path, m: &Manifest, index: usize) -> Option<RunResult> {
    let text = crate::input::read_text(&result_path(root, index), "run result").ok()?;
    let r: RunResult = serde_json::from_str(&text).ok()?;
    (r.index == index && r.inputs_hash == m.inputs_hash).then_some(r)
}

/// Errors of a batch.
#[derive(Debug, thiserror::Error)]
pub enum BatchError {
    /// A result could not be written.
    #[error("{file}: {source}")]
    Io {
        /// File.
        file: PathBuf,
        /// Error.
        source: std::io::Error,
    },
    /// A run's folder or result could not be made inside the study's folder.
    #[error(transparent)]
    Contained(#[from] Box<crate::contain::ContainError>),
    /// The inputs changed since the plan.
    #[error("inputs changed since the study was planned: {}; plan it again", .files.join(", "))]
    Changed {
        /// The changed files.
        files: Vec<String>,
    },
    /// The inputs could not be read.
    #[error(transparent)]
    Study(#[from] super::spec::StudyError),
    /// The thread pool could not start.
    #[error("cannot start {threads} threads: {message}")]
    Threads {
        /// Threads asked for.
        threads: usize,
        /// Why.
        message: String,
    },
}

/// Run `index` of the manifest into `root` (its outputs in
/// [`run_dir`]; MCAP and plots with `full`), write its result and return
/// it. None when `interrupt` stopped it (no result written).
pub fn run_one(
    m: &Manifest,
    index: usize,
    root: &Path,
    full: bool,
    interrupt: Option<Arc<AtomicUsize>>,
) -> Result<Option<RunResult>, BatchError> {
    let planned = &m.runs[index];
    // Made level by level below the study's folder, refusing a symbolic
    // link on the way: a study folder from elsewhere cannot send a run's
    // outputs out of it.
    let within = crate::contain::Within::new(root).map_err(Box::new)?;
    let rel = run_rel(index);
    let out = within.dir(&rel).map_err(Box::new)?;
    let mut result = RunResult {
        index,
        seed: planned.seed,
        inputs_hash: m.inputs_hash.clone(),
        overrides: planned.overrides.clone(),
        status: "ok".into(),
        error: None,
        metrics: vec![],
    };
    match m.scenario_of(index) {
        Err(e) => {
            result.status = "failed".into();
            result.error = Some(e.to_string());
        }
        Ok(s) => {
            let opts = RunOptions {
                out: out.clone(),
                mcap: full,
                plots: full,
                interrupt,
                // The batch runs side by side, one thread each.
                threads: Some(1),
                ..Default::default()
            };
            match crate::run::run(&s, &opts) {
                Ok(sum) if sum.interrupted.is_some() => return Ok(None),
                Ok(sum) => result.metrics = columns(&sum),
                Err(RunError::Diverged { error, summary, .. }) => {
                    result.status = "diverged".into();
                    result.error = Some(error.to_string());
                    result.metrics = columns(&summary);
                }
                Err(e) => {
                    result.status = "failed".into();
                    result.error = Some(e.to_string());
                }
            }
        }
    }
    let text = serde_json::to_string_pretty(&result).expect("a result is JSON") + "\n";
    within
        .write_atomic(&rel.join("result.json"), text.as_bytes())
        .map_err(Box::new)?;
    Ok(Some(result))
}

/// What a batch did.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct BatchReport {
    /// Runs of the shard.
    pub selected: usize,
    /// Runs done now.
    pub ran: usize,
    /// Runs skipped: their result existed.
    pub skipped: usize,
    /// Runs that diverged or failed (of those done now).
    pub not_ok: usize,
    /// Set when a signal stopped the batch (finished runs are kept).
    pub interrupted: bool,
}

/// Run the manifest's runs in `shard` (all without one) on `threads`
/// threads into `root`, skipping those with a result; `progress` shows a
/// bar with an ETA. Refuses to start when the inputs changed since the plan.
pub fn run_batch(
    m: &Manifest,
    root: &Path,
    shard: Option<Shard>,
    threads: usize,
    progress: bool,
    interrupt: Option<Arc<AtomicUsize>>,
) -> Result<BatchReport, BatchError> {
    let changed = m.changed_inputs()?;
    if !changed.is_empty() {
        return Err(BatchError::Changed {
            files: changed.iter().map(|p| p.display().to_string()).collect(),
        });
    }
    let selected: Vec<usize> = (0..m.runs.len())
        .filter(|&i| shard.is_none_or(|s| s.contains(i)))
        .collect();
    let todo: Vec<usize> = selected
        .iter()
        .copied()
        .filter(|&i| existing(root, m, i).is_none())
        .collect();
    let bar = progress
        .then(|| crate::run::progress_bar(todo.len() as u64, &m.study, "{pos}/{len} runs,"));
    let stopped = || {
        interrupt
            .as_ref()
            .is_some_and(|f| f.load(Ordering::Relaxed) != 0)
    };
    let outcomes: Vec<Result<Option<RunResult>, BatchError>> =
        super::workers::map_ordered(&todo, threads, |&i| {
            if stopped() {
                return Ok(None);
            }
            let r = run_one(m, i, root, false, interrupt.clone());
            if let Some(b) = &bar {
                b.inc(1);
            }
            r
        })
        .map_err(|e| BatchError::Threads {
            threads,
            message: e.to_string(),
        })?;
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    let mut report = BatchReport {
        selected: selected.len(),
        skipped: selected.len() - todo.len(),
        ..Default::default()
    };
    for o in outcomes {
        match o? {
            Some(r) => {
                report.ran += 1;
                report.not_ok += usize::from(r.status != "ok");
            }
            None => report.interrupted = true,
        }
    }
    Ok(report)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards_partition_the_runs() {
        for n in 1..7 {
            for i in 0..50 {
                let owners = (0..n).filter(|&k| Shard { k, n }.contains(i)).count();
                assert_eq!(owners, 1, "run {i} of {n} shards");
            }
        }
        assert_eq!(Shard::parse("2/4"), Ok(Shard { k: 2, n: 4 }));
        for bad in ["4/4", "1", "a/2", "-1/2", "1/0"] {
            assert!(Shard::parse(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn the_schedulers_environment_gives_the_shard() {
        let env = |pairs: &'static [(&'static str, &'static str)]| {
            move |k: &str| {
                pairs
                    .iter()
                    .find(|(n, _)| *n == k)
                    .map(|(_, v)| v.to_string())
            }
        };
        let slurm = env(&[
            ("SLURM_ARRAY_TASK_ID", "3"),
            ("SLURM_ARRAY_TASK_COUNT", "3"),
            ("SLURM_ARRAY_TASK_MIN", "1"),
        ]);
        assert_eq!(Shard::from_env(slurm, None), Ok(Some(Shard { k: 2, n: 3 })));
        let k8s = env(&[("JOB_COMPLETION_INDEX", "1")]);
        assert_eq!(
            Shard::from_env(k8s, Some(4)),
            Ok(Some(Shard { k: 1, n: 4 }))
        );
        assert!(Shard::from_env(k8s, None).unwrap_err().contains("--shards"));
        let hq = env(&[("HQ_TASK_ID", "5")]);
        assert!(Shard::from_env(hq, Some(4)).is_err());
        assert_eq!(Shard::from_env(env(&[]), Some(4)), Ok(None));
    }
}
