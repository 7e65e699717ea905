//! `terrasim sweep`: one formation scenario run many times, each with its
//! own noise seed and, optionally, every robot's start moved at random
//! within a disc; scored per run and over all runs. A claim that holds from
//! one start and one seed may be luck; this says how often it holds.

use std::path::{Path, PathBuf};

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::metrics::FormationMetrics;
use crate::run::{RunError, RunOptions};
use crate::scenario::{Scenario, ScenarioError};

/// What to vary.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SweepSpec {
    /// Number of runs; run k uses the scenario's seed + k.
    pub runs: usize,
    /// Radius of the disc each robot's start is moved within, m (0: as in
    /// the file).
    pub jitter: f64,
    /// Runs in flight at once.
    pub threads: usize,
}

/// One run of a sweep.
#[derive(Clone, Debug, PartialEq)]
pub struct SweepRun {
    /// Run index, from 0.
    pub index: usize,
    /// Its seed (sensor noise, generated terrain).
    pub seed: u64,
    /// Each robot's start offset [dx, dy], m.
    pub offsets: Vec<[f64; 2]>,
    /// Its scores.
    pub metrics: FormationMetrics,
}

/// Errors of a sweep.
#[derive(Debug, thiserror::Error)]
pub enum SweepError {
    /// The scenario has no `[formation]` to score.
    #[error(
        "{file}: sweep needs a [formation] scenario (its runs are scored by the formation metrics)"
    )]
    NoFormation {
        /// Scenario file.
        file: PathBuf,
    },
    /// A bad number of runs or jitter.
    #[error("sweep: {what}")]
    Spec {
        /// What was expected and what was found.
        what: String,
    },
    /// A moved start made the scenario invalid (robots overlapping, say).
    #[error("sweep run {run} (seed {seed}, starts moved): {source}")]
    Jitter {
        /// Run index.
        run: usize,
        /// Its seed.
        seed: u64,
        /// What the check found.
        source: ScenarioError,
    },
    /// A run failed (or diverged).
    #[error("sweep run {run} (seed {seed}): {source}")]
    Run {
        /// Run index.
        run: usize,
        /// Its seed.
        seed: u64,
        /// The run's error.
        source: RunError,
    },
    /// The sweep's worker threads could not be started.
    #[error("sweep: cannot start {threads} thread(s): {message}")]
    Threads {
        /// Threads asked for.
        threads: usize,
        /// What the system said.
        message: String,
    },
}

/// Start offsets [dx, dy] (m) of the run with `seed` for `robots` robots,
/// uniform over a disc of radius `jitter` (m), from a generator seeded by
/// the run's own seed (so a run's starts do not depend on how many runs
/// the sweep has).
pub fn offsets(seed: u64, robots: usize, jitter: f64) -> Vec<[f64; 2]> {
    if jitter <= 0.0 {
        return vec![[0.0, 0.0]; robots];
    }
    let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0x5757_4545_5050_0000);
    (0..robots)
        .map(|_| {
            let r = jitter * rng.random::<f64>().sqrt();
            let a = std::f64::consts::TAU * rng.random::<f64>();
            [r * a.cos(), r * a.sin()]
        })
        .collect()
}

/// Run the sweep; run k's outputs (summary.json) go to `out/run_K/`.
pub fn run(scenario: &Scenario, spec: &SweepSpec, out: &Path) -> Result<Vec<SweepRun>, SweepError> {
    if scenario.formation.is_none() {
        return Err(SweepError::NoFormation {
            file: scenario.file.clone(),
        });
    }
    if spec.runs == 0 || !(spec.jitter.is_finite() && spec.jitter >= 0.0) {
        return Err(SweepError::Spec {
            what: format!(
                "at least one run and a jitter >= 0 m, got {} runs, jitter {}",
                spec.runs, spec.jitter
            ),
        });
    }
    // Check every run's starts before spending time on any.
    let mut jobs = Vec::with_capacity(spec.runs);
    for index in 0..spec.runs {
        let seed = scenario.seed.wrapping_add(index as u64);
        let offsets = offsets(seed, scenario.robot.len(), spec.jitter);
        let mut s = scenario.clone();
        s.seed = seed;
        for (r, d) in s.robot.iter_mut().zip(&offsets) {
            r.position = [r.position[0] + d[0], r.position[1] + d[1]];
        }
        s.validate().map_err(|source| SweepError::Jitter {
            run: index,
            seed,
            source,
        })?;
        jobs.push((index, seed, offsets, s));
    }
    let bar = indicatif::ProgressBar::new(spec.runs as u64);
    bar.set_style(
        indicatif::ProgressStyle::with_template("{msg} [{bar:30}] {pos}/{len} runs, eta {eta}")
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    bar.set_message(format!("sweep {}", scenario.name));
    let results: Vec<Result<SweepRun, SweepError>> =
        super::workers::map_ordered(&jobs, spec.threads, |(index, seed, offsets, s)| {
            let opts = RunOptions {
                out: out.join(format!("run_{index}")),
                // The sweep's runs go side by side, one thread each.
                threads: Some(1),
                ..Default::default()
            };
            let r = crate::run::run(s, &opts)
                .map_err(|source| SweepError::Run {
                    run: *index,
                    seed: *seed,
                    source,
                })
                .map(|summary| SweepRun {
                    index: *index,
                    seed: *seed,
                    offsets: offsets.clone(),
                    metrics: summary.formation.unwrap_or_default(),
                });
            bar.inc(1);
            r
        })
        .map_err(|e| SweepError::Threads {
            threads: spec.threads,
            message: e.to_string(),
        })?;
    bar.finish_and_clear();
    // In job order, which is index order.
    results.into_iter().collect()
}

/// The sweep as text: one line per run, then per robot and overall.
pub fn describe(runs: &[SweepRun]) -> String {
    let mut s = String::new();
    let Some(first) = runs.first() else {
        return s;
    };
    let n = runs.len();
    let cell = |m: &crate::metrics::RobotMetrics| match m.settling_s {
        Some(t) => format!("{t:5.1} s {:5.2} m", m.overshoot_m),
        None => format!("never   {:5.2} m", m.overshoot_m),
    };
    s += &format!("{:>4} {:>6}", "run", "seed");
    for r in &first.metrics.robots {
        s += &format!("  {:>18}", format!("{} settle/over", r.name));
    }
    s += "  closest (m)\n";
    for run in runs {
        s += &format!("{:>4} {:>6}", run.index, run.seed);
        for r in &run.metrics.robots {
            s += &format!("  {:>18}", cell(r));
        }
        s += &format!("  {:.2}\n", closest(&run.metrics));
    }
    for (k, r) in first.metrics.robots.iter().enumerate() {
        let mine: Vec<_> = runs
            .iter()
            .filter_map(|x| x.metrics.robots.get(k))
            .collect();
        let settled: Vec<f64> = mine.iter().filter_map(|m| m.settling_s).collect();
        let over: Vec<f64> = mine.iter().map(|m| m.overshoot_m).collect();
        s += &format!(
            "{}: settled in {} of {n} runs (mean {}), overshoot mean {:.2} m, max {:.2} m\n",
            r.name,
            settled.len(),
            if settled.is_empty() {
                "-".to_string()
            } else {
                format!("{:.1} s", mean(&settled))
            },
            mean(&over),
            over.iter().copied().fold(0.0, f64::max),
        );
    }
    let all = runs
        .iter()
        .filter(|x| x.metrics.robots.iter().all(|r| r.settling_s.is_some()))
        .count();
    let close: Vec<f64> = runs.iter().map(|x| closest(&x.metrics)).collect();
    s += &format!(
        "all robots settled in {all} of {n} runs; closest approach mean {:.2} m, min {:.2} m\n",
        mean(&close),
        close.iter().copied().fold(f64::INFINITY, f64::min)
    );
    s
}

/// The sweep as CSV, one row per run and robot.
pub fn csv(runs: &[SweepRun]) -> String {
    let mut s = String::from(
        "run,seed,robot,dx_m,dy_m,settling_s,overshoot_m,peak_speed_mps,final_h_m,closest_robot_m\n",
    );
    for run in runs {
        for (r, d) in run.metrics.robots.iter().zip(&run.offsets) {
            s += &format!(
                "{},{},{},{:.4},{:.4},{},{:.4},{:.4},{:.4},{}\n",
                run.index,
                run.seed,
                r.name,
                d[0],
                d[1],
                r.settling_s.map_or(String::new(), |t| format!("{t:.3}")),
                r.overshoot_m,
                r.peak_speed_mps,
                r.final_h_m,
                r.min_robot_distance_m
                    .map_or(String::new(), |v| format!("{v:.4}")),
            );
        }
    }
    s
}

fn closest(m: &FormationMetrics) -> f64 {
    m.robots
        .iter()
        .filter_map(|r| r.min_robot_distance_m)
        .fold(f64::INFINITY, f64::min)
}

/// Arithmetic mean; NaN for no values.
pub(crate) fn mean(v: &[f64]) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    v.iter().sum::<f64>() / v.len() as f64
}
