//! Study files (`studies/*.toml`): one base scenario and what to vary over
//! it. Parameters are override paths (as `--set`) with a list of values
//! (a grid: every combination is run) or a range sampled at random or by a
//! Latin hypercube (seeded); then seeds (replicates) and start jitter. The
//! plan ([`super::manifest`]) turns it into an explicit list of runs.
//!
//! ```toml
//! name = "sand_grade"
//! scenario = "../scenarios/sand_slope_4wd.toml"   # relative to this file
//! set = ["duration=10"]                            # fixed overrides, every run
//! seeds = [1, 2, 3]                                # or: replicates = 3
//! jitter_m = 0.0                                   # start moved within a disc, m
//! metrics = ["r0.distance_m", "r0.energy_j"]       # the report's columns (CSV: all)
//!
//! [[parameter]]
//! path = "robot[*].urdf"
//! values = ["../robot.urdf", "../robot_2wd.urdf"]  # relative to the scenario
//!
//! [[parameter]]
//! path = "robot[*].drive.torque"
//! range = [0.2, 0.6]                               # needs [sampling]
//!
//! [sampling]
//! method = "latin_hypercube"                       # or "random"
//! samples = 8
//! seed = 7
//! ```

use std::path::{Path, PathBuf};

use serde::Deserialize;

use crate::input::{Check, FieldError, ReadError};
use crate::scenario::Override;

/// One varied parameter.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ParameterSpec {
    /// Override path (`formation.slip_pid.kp`, `robot[*].urdf`).
    pub path: String,
    /// Values of a grid parameter (TOML values).
    #[serde(default)]
    pub values: Vec<toml::Value>,
    /// [low, high] of a sampled parameter.
    #[serde(default)]
    pub range: Option<[f64; 2]>,
}

/// How range parameters are sampled.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum Method {
    /// Independent uniform draws.
    Random,
    /// One draw per stratum of each range, strata paired at random.
    LatinHypercube,
}

/// `[sampling]`.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SamplingSpec {
    /// Method.
    pub method: Method,
    /// Points drawn.
    pub samples: usize,
    /// Seed of the draws.
    #[serde(default)]
    pub seed: u64,
}

/// A study file.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct StudySpec {
    /// Short name (the default output folder).
    pub name: String,
    /// What it is for.
    #[serde(default)]
    pub description: String,
    /// Base scenario, relative to the study file.
    pub scenario: PathBuf,
    /// Overrides applied to every run, `PATH=VALUE`.
    #[serde(default)]
    pub set: Vec<String>,
    /// Varied parameters.
    #[serde(default)]
    pub parameter: Vec<ParameterSpec>,
    /// Sampling of the range parameters.
    #[serde(default)]
    pub sampling: Option<SamplingSpec>,
    /// Seeds, each run once per seed (default: the scenario's seed).
    #[serde(default)]
    pub seeds: Vec<u64>,
    /// Instead of `seeds`: this many seeds from the scenario's.
    #[serde(default)]
    pub replicates: Option<usize>,
    /// Radius of the disc each robot's start is moved within, m.
    #[serde(default)]
    pub jitter_m: f64,
    /// Columns shown in the report (prefixes of the CSV's metric columns;
    /// empty: a default set).
    #[serde(default)]
    pub metrics: Vec<String>,
    /// File this was read from.
    #[serde(skip)]
    pub file: PathBuf,
}

/// A study that cannot be planned.
#[derive(Debug, thiserror::Error)]
pub enum StudyError {
    /// Unreadable or not TOML of this schema.
    #[error(transparent)]
    Read(#[from] ReadError),
    /// A field is not acceptable.
    #[error(transparent)]
    Field(#[from] FieldError),
    /// Its scenario is not acceptable with the study's overrides.
    #[error("{study}: {source}")]
    Scenario {
        /// Study file.
        study: PathBuf,
        /// What is wrong.
        source: crate::scenario::ScenarioError,
    },
}

impl StudySpec {
    /// Read and check a study file.
    pub fn load(path: &Path) -> Result<Self, StudyError> {
        let mut s: StudySpec = crate::input::read_toml(path, "study")?;
        s.file = path.to_path_buf();
        s.validate()?;
        Ok(s)
    }

    /// The base scenario's path.
    pub fn scenario_path(&self) -> PathBuf {
        self.file
            .parent()
            .unwrap_or(Path::new("."))
            .join(&self.scenario)
    }

    /// The fixed overrides, parsed.
    pub fn fixed(&self) -> Result<Vec<Override>, FieldError> {
        let c = Check::new(&self.file);
        self.set
            .iter()
            .enumerate()
            .map(|(k, s)| Override::parse(s).map_err(|e| c.err(format!("set[{k}]"), e.reason)))
            .collect()
    }

    fn validate(&self) -> Result<(), FieldError> {
        let c = Check::new(&self.file);
        self.fixed()?;
        for (k, p) in self.parameter.iter().enumerate() {
            let f = |n: &str| format!("parameter[{k}].{n}");
            Override::parse(&format!("{}=0", p.path)).map_err(|e| c.err(f("path"), e.reason))?;
            match (&p.range, p.values.is_empty()) {
                (None, true) => {
                    return Err(c.err(f("values"), "a list of values or a `range = [low, high]`"));
                }
                (Some(_), false) => {
                    return Err(c.err(f("range"), "either `values` or `range`, not both"));
                }
                (Some([lo, hi]), true) => {
                    c.finite(&f("range[0]"), *lo)?;
                    c.finite(&f("range[1]"), *hi)?;
                    c.ensure(lo <= hi, f("range"), || {
                        format!("low <= high, got [{lo}, {hi}]")
                    })?;
                    c.ensure(self.sampling.is_some(), f("range"), || {
                        "a [sampling] table (method, samples) to draw the range from".into()
                    })?;
                }
                (None, false) => {}
            }
            if let Some(j) = self.parameter[..k].iter().position(|q| q.path == p.path) {
                return Err(c.err(
                    f("path"),
                    format!("a path not varied twice: parameter[{j}] has it"),
                ));
            }
        }
        if let Some(sm) = &self.sampling {
            c.ensure(sm.samples >= 1, "sampling.samples", || "at least 1".into())?;
            c.ensure(
                self.parameter.iter().any(|p| p.range.is_some()),
                "sampling",
                || "a parameter with a `range` to sample".into(),
            )?;
        }
        if let Some(n) = self.replicates {
            c.ensure(n >= 1, "replicates", || "at least 1".into())?;
            c.ensure(self.seeds.is_empty(), "replicates", || {
                "either `seeds` or `replicates`, not both".into()
            })?;
        }
        c.non_negative("jitter_m", self.jitter_m, "radius in m")?;
        if let Err(e) = crate::contain::component(&self.name) {
            return Err(c.err(
                "name",
                format!("a name that can be a folder name (out/study/NAME): {e}"),
            ));
        }
        self.check_size()
    }

    /// The number of runs the plan expands to (grid values x samples x
    /// seeds), None if it overflows.
    pub fn run_count(&self) -> Option<u64> {
        let mut n: u64 = 1;
        for p in self.parameter.iter().filter(|p| p.range.is_none()) {
            n = n.checked_mul(p.values.len() as u64)?;
        }
        if let Some(sm) = &self.sampling
            && self.parameter.iter().any(|p| p.range.is_some())
        {
            n = n.checked_mul(sm.samples as u64)?;
        }
        let seeds = match (self.replicates, self.seeds.len()) {
            (Some(r), _) => r as u64,
            (None, 0) => 1,
            (None, k) => k as u64,
        };
        n.checked_mul(seeds)
    }

    /// Refuse, before anything is expanded, a study whose runs would not fit
    /// the memory budget (each planned run's overrides, its check and its
    /// manifest entry: [`PLANNED_RUN_BYTES`]).
    fn check_size(&self) -> Result<(), FieldError> {
        let n = self.run_count();
        let what = format!(
            "a study of {} runs (grid values x samples x seeds)",
            n.map_or("more than 2^64".to_string(), |n| n.to_string())
        );
        crate::budget::check(
            &self.file,
            "parameter, sampling.samples, seeds or replicates",
            &what,
            n,
            PLANNED_RUN_BYTES,
        )
    }
}

/// What one planned run costs while a study is planned, bytes (its override
/// strings, its parsed check and its manifest entry, rounded up).
pub const PLANNED_RUN_BYTES: u64 = 8 << 10;
