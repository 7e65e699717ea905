//! The study machinery's own cost, beside the simulation's: planning a
//! 10^4-run study, merging 10^4 results, and a run's overhead (scenario,
//! compile, world, outputs and result file) measured on runs of one tick.

use std::path::Path;
use std::time::Instant;

use crate::study::batch::{self, RunResult};
use crate::study::manifest;
use crate::study::merge;
use crate::study::spec::StudySpec;

/// What the study benchmark measured.
#[derive(Clone, Debug)]
pub(crate) struct StudyFigures {
    /// Runs planned.
    pub runs: usize,
    /// Time to plan them, s.
    pub plan_s: f64,
    /// Time to merge as many results, s.
    pub merge_s: f64,
    /// One-tick runs timed for the overhead.
    pub overhead_runs: usize,
    /// Mean wall time of a one-tick run through the batch, ms.
    pub overhead_ms: f64,
}

/// A straight_dry study of `side` x `side` grid points (torque x yaw).
fn study(repo: &Path, scratch: &Path, side: usize, duration: f64) -> Result<StudySpec, String> {
    let scenario =
        std::path::absolute(repo.join("scenarios/straight_dry.toml")).map_err(|e| e.to_string())?;
    let values = |lo: f64, step: f64| {
        (0..side)
            .map(|i| format!("{}", lo + step * i as f64))
            .collect::<Vec<_>>()
            .join(", ")
    };
    let text = format!(
        "name = \"bench\"\nscenario = {:?}\nset = [\"duration={duration}\"]\n\
         [[parameter]]\npath = \"robot[0].drive.torque\"\nvalues = [{}]\n\
         [[parameter]]\npath = \"robot[0].yaw_deg\"\nvalues = [{}]\n",
        scenario.to_string_lossy(),
        values(0.1, 0.001),
        values(-10.0, 0.01)
    );
    std::fs::create_dir_all(scratch).map_err(|e| e.to_string())?;
    let path = scratch.join("bench_study.toml");
    std::fs::write(&path, text).map_err(|e| e.to_string())?;
    StudySpec::load(&path).map_err(|e| e.to_string())
}

/// Measure: plan `side`^2 runs, merge as many results (copies of one real
/// result), and time `overhead_runs` one-tick runs.
pub(crate) fn measure(
    repo: &Path,
    scratch: &Path,
    side: usize,
    overhead_runs: usize,
) -> Result<StudyFigures, String> {
    let spec = study(repo, scratch, side, 1e-3)?;
    let t0 = Instant::now();
    let m = manifest::plan(&spec).map_err(|e| e.to_string())?;
    let plan_s = t0.elapsed().as_secs_f64();

    let root = scratch.join("bench_study_out");
    let _ = std::fs::remove_dir_all(&root);
    let n = overhead_runs.min(m.runs.len());
    let t1 = Instant::now();
    for i in 0..n {
        batch::run_one(&m, i, &root, false, None).map_err(|e| e.to_string())?;
    }
    let overhead_ms = t1.elapsed().as_secs_f64() * 1e3 / n.max(1) as f64;

    // Every other run's result: the first one's, renumbered.
    let first: RunResult = serde_json::from_str(
        &std::fs::read_to_string(batch::result_path(&root, 0)).map_err(|e| e.to_string())?,
    )
    .map_err(|e| e.to_string())?;
    for i in n..m.runs.len() {
        let mut r = first.clone();
        r.index = i;
        r.seed = m.runs[i].seed;
        r.overrides = m.runs[i].overrides.clone();
        let p = batch::result_path(&root, i);
        std::fs::create_dir_all(p.parent().expect("a folder")).map_err(|e| e.to_string())?;
        std::fs::write(&p, serde_json::to_string_pretty(&r).expect("JSON"))
            .map_err(|e| e.to_string())?;
    }
    let t2 = Instant::now();
    let merged = merge::merge(&m, std::slice::from_ref(&root));
    let merge_s = t2.elapsed().as_secs_f64();
    if !merged.missing.is_empty() {
        return Err(format!(
            "{} results missing in the merge",
            merged.missing.len()
        ));
    }
    let _ = std::fs::remove_dir_all(&root);
    Ok(StudyFigures {
        runs: m.runs.len(),
        plan_s,
        merge_s,
        overhead_runs: n,
        overhead_ms,
    })
}
