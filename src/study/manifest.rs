//! A study's plan: every run spelled out (its seed and its full list of
//! overrides), with a content hash of everything the runs read (scenario,
//! URDFs, ground libraries, heightmaps and label images) and the terrasim
//! version. Any machine can run any slice of it and a merge can tell a
//! result made from other inputs. Written as `manifest.json`.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use rand::seq::SliceRandom;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use super::spec::{Method, StudyError, StudySpec};
use crate::input::ReadError;
use crate::scenario::{Override, Scenario};

/// One planned run.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct PlannedRun {
    /// Index in the manifest, from 0.
    pub index: usize,
    /// Its seed.
    pub seed: u64,
    /// Value of each varied parameter, by path, as shown in the CSV (TOML
    /// text, strings without their quotes).
    pub params: BTreeMap<String, String>,
    /// Every override of the run, in the order applied (fixed ones, start
    /// jitter, then the varied parameters).
    pub overrides: Vec<String>,
}

/// One input file and its content hash.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct InputFile {
    /// Path as the runs read it.
    pub file: PathBuf,
    /// FNV-1a 64-bit hash of its bytes (hex).
    pub hash: String,
}

/// A study's plan.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct Manifest {
    /// terrasim version that planned it.
    pub terrasim: String,
    /// Study name.
    pub study: String,
    /// Base scenario (absolute path).
    pub scenario: PathBuf,
    /// Varied parameter paths, in the study's order, then `seed` if several.
    pub varied: Vec<String>,
    /// The report's metric columns (prefixes; empty: a default set).
    pub metrics: Vec<String>,
    /// Hash over the version and every input file (hex).
    pub inputs_hash: String,
    /// Every file the runs read.
    pub inputs: Vec<InputFile>,
    /// The runs.
    pub runs: Vec<PlannedRun>,
}

/// FNV-1a, 64 bit: a stable content hash for telling changed inputs
/// apart (not a defence against tampering).
pub fn fnv1a(bytes: &[u8], mut h: u64) -> u64 {
    for b in bytes {
        h ^= u64::from(*b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

/// FNV-1a's offset basis.
pub const FNV_OFFSET: u64 = 0xcbf2_9ce4_8422_2325;

/// Every file a scenario's run reads, besides the scenario itself, added
/// to `out` once each (resolved against the scenario's folder).
fn inputs_of(s: &Scenario, out: &mut Vec<PathBuf>) {
    for p in s.inputs() {
        let p = s.resolve(&p);
        if !out.contains(&p) {
            out.push(p);
        }
    }
}

/// Hash the files' contents (the version first); errors name the file.
pub fn hash_inputs(files: &[PathBuf]) -> Result<(String, Vec<InputFile>), StudyError> {
    let mut all = fnv1a(env!("CARGO_PKG_VERSION").as_bytes(), FNV_OFFSET);
    let mut out = Vec::new();
    for f in files {
        let bytes = crate::input::read_bytes(f, "study input", crate::budget::limit())
            .map_err(StudyError::Read)?;
        let h = fnv1a(&bytes, FNV_OFFSET);
        // Contents only: the same inputs checked out elsewhere hash alike.
        all = fnv1a(&h.to_le_bytes(), all);
        out.push(InputFile {
            file: f.clone(),
            hash: format!("{h:016x}"),
        });
    }
    Ok((format!("{all:016x}"), out))
}

/// The rows of the sampled parameters: `samples` points in `ranges`.
fn samples(method: Method, n: usize, seed: u64, ranges: &[[f64; 2]]) -> Vec<Vec<f64>> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut rows = vec![vec![0.0; ranges.len()]; n];
    for (d, [lo, hi]) in ranges.iter().enumerate() {
        let mut strata: Vec<usize> = (0..n).collect();
        if method == Method::LatinHypercube {
            strata.shuffle(&mut rng);
        }
        for (i, row) in rows.iter_mut().enumerate() {
            let u: f64 = rng.random();
            let x = match method {
                Method::Random => u,
                Method::LatinHypercube => (strata[i] as f64 + u) / n as f64,
            };
            row[d] = lo + x * (hi - lo);
        }
    }
    rows
}

/// A varied parameter's values for one run, as override values.
type Point = Vec<(String, toml::Value)>;

/// Plan a study: enumerate its runs (grid values, first parameter slowest;
/// then the sampled points; then the seeds), check each run's scenario as
/// `--set` would, and hash the inputs.
pub fn plan(spec: &StudySpec) -> Result<Manifest, StudyError> {
    // Absolute, so that every path the runs read is: a shard may run in
    // another working folder (a Slurm job's, a pod's).
    let scenario_path = spec.scenario_path();
    let scenario_path = std::path::absolute(&scenario_path).unwrap_or(scenario_path);
    let scen_err = |source| StudyError::Scenario {
        study: spec.file.clone(),
        source,
    };
    let fixed = spec.fixed()?;
    // Read once: every run's scenario is this text with its overrides.
    let text =
        crate::input::read_text(&scenario_path, "scenario").map_err(|e| scen_err(e.into()))?;
    let base = Scenario::parse_with(&text, &scenario_path, &fixed).map_err(scen_err)?;

    // Grid points, then sampled rows.
    let mut points: Vec<Point> = vec![vec![]];
    for p in spec.parameter.iter().filter(|p| p.range.is_none()) {
        points = points
            .into_iter()
            .flat_map(|pt| {
                p.values.iter().map(move |v| {
                    let mut q = pt.clone();
                    q.push((p.path.clone(), v.clone()));
                    q
                })
            })
            .collect();
    }
    let ranged: Vec<_> = spec
        .parameter
        .iter()
        .filter(|p| p.range.is_some())
        .collect();
    if let (Some(sm), false) = (&spec.sampling, ranged.is_empty()) {
        let ranges: Vec<[f64; 2]> = ranged.iter().map(|p| p.range.expect("ranged")).collect();
        let rows = samples(sm.method, sm.samples, sm.seed, &ranges);
        let (rows, ranged) = (&rows, &ranged);
        points = points
            .into_iter()
            .flat_map(|pt| {
                rows.iter().map(move |row| {
                    let mut q = pt.clone();
                    for (p, x) in ranged.iter().zip(row) {
                        q.push((p.path.clone(), toml::Value::Float(*x)));
                    }
                    q
                })
            })
            .collect();
    }
    let seeds: Vec<u64> = match (spec.replicates, spec.seeds.is_empty()) {
        (Some(n), _) => (0..n as u64).map(|k| base.seed + k).collect(),
        (None, false) => spec.seeds.clone(),
        (None, true) => vec![base.seed],
    };
    let mut varied: Vec<String> = spec.parameter.iter().map(|p| p.path.clone()).collect();
    if seeds.len() > 1 {
        varied.push("seed".into());
    }
    if varied.is_empty() && spec.jitter_m == 0.0 {
        return Err(StudyError::Field(crate::input::Check::new(&spec.file).err(
            "parameter",
            "something to vary (a [[parameter]], several seeds or replicates, or jitter_m > 0): \
             as written every run would be the same run",
        )));
    }

    let mut files = vec![scenario_path.clone()];
    let mut runs = Vec::new();
    for pt in &points {
        for &seed in &seeds {
            let index = runs.len();
            let mut overrides: Vec<String> = spec.set.clone();
            let offsets = super::sweep::offsets(seed, base.robot.len(), spec.jitter_m);
            if spec.jitter_m > 0.0 {
                for (k, (r, o)) in base.robot.iter().zip(&offsets).enumerate() {
                    let p = toml::Value::Array(vec![
                        toml::Value::Float(r.position[0] + o[0]),
                        toml::Value::Float(r.position[1] + o[1]),
                    ]);
                    overrides.push(format!("robot[{k}].position={p}"));
                }
            }
            let mut params = BTreeMap::new();
            for (path, v) in pt {
                overrides.push(format!("{path}={v}"));
                let shown = match v {
                    toml::Value::String(text) => text.clone(),
                    other => other.to_string(),
                };
                params.insert(path.clone(), shown);
            }
            overrides.push(format!("seed={seed}"));
            let parsed =
                parse_all(&overrides).map_err(|e| scen_err(e.into_scenario(&scenario_path)))?;
            let s = Scenario::parse_with(&text, &scenario_path, &parsed).map_err(scen_err)?;
            inputs_of(&s, &mut files);
            runs.push(PlannedRun {
                index,
                seed,
                params,
                overrides,
            });
        }
    }
    let (inputs_hash, inputs) = hash_inputs(&files)?;
    Ok(Manifest {
        terrasim: env!("CARGO_PKG_VERSION").to_string(),
        study: spec.name.clone(),
        scenario: scenario_path,
        varied,
        metrics: spec.metrics.clone(),
        inputs_hash,
        inputs,
        runs,
    })
}

/// An override of a manifest that does not parse.
#[derive(Debug)]
pub struct BadOverride(pub crate::scenario::OverrideError);

impl BadOverride {
    fn into_scenario(self, file: &Path) -> crate::scenario::ScenarioError {
        crate::scenario::ScenarioError::Override {
            file: file.to_path_buf(),
            error: self.0,
        }
    }
}

/// Parse override strings.
pub fn parse_all(list: &[String]) -> Result<Vec<Override>, BadOverride> {
    list.iter()
        .map(|s| Override::parse(s).map_err(BadOverride))
        .collect()
}

impl Manifest {
    /// Write as pretty JSON to `path` (atomically: a `.part` renamed).
    pub fn save(&self, path: &Path) -> std::io::Result<()> {
        if let Some(d) = path.parent() {
            std::fs::create_dir_all(d)?;
        }
        let text = serde_json::to_string_pretty(self).expect("a manifest is JSON") + "\n";
        std::fs::write(crate::out_dir::partial(path), text)?;
        crate::out_dir::publish(path)
    }

    /// Read a manifest file.
    pub fn load(path: &Path) -> Result<Self, ReadError> {
        let text = crate::input::read_text(path, "study manifest")?;
        let m: Self = serde_json::from_str(&text).map_err(|e| ReadError::Parse {
            file: path.to_path_buf(),
            message: format!("not a terrasim study manifest: {e}"),
        })?;
        // Run k is written to runs/k: a repeated or missing index would make
        // two runs share a result, or a run none.
        if let Some((k, r)) = m.runs.iter().enumerate().find(|(k, r)| r.index != *k) {
            return Err(ReadError::Parse {
                file: path.to_path_buf(),
                message: format!(
                    "field `runs[{k}].index`: expected {k} (runs are numbered in order from 0), got {}",
                    r.index
                ),
            });
        }
        Ok(m)
    }

    /// The scenario of run `index`, as planned.
    pub fn scenario_of(&self, index: usize) -> Result<Scenario, crate::scenario::ScenarioError> {
        let run = &self.runs[index];
        let o = parse_all(&run.overrides).map_err(|e| e.into_scenario(&self.scenario))?;
        Scenario::load_with(&self.scenario, &o)
    }

    /// The inputs that changed since the plan (empty: none).
    pub fn changed_inputs(&self) -> Result<Vec<PathBuf>, StudyError> {
        let files: Vec<PathBuf> = self.inputs.iter().map(|i| i.file.clone()).collect();
        let (_, now) = hash_inputs(&files)?;
        Ok(self
            .inputs
            .iter()
            .zip(now)
            .filter(|(a, b)| a.hash != b.hash)
            .map(|(a, _)| a.file.clone())
            .collect())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn latin_hypercube_puts_one_point_in_each_stratum() {
        let rows = samples(Method::LatinHypercube, 10, 3, &[[0.0, 1.0], [10.0, 20.0]]);
        for d in 0..2 {
            let mut strata: Vec<usize> = rows
                .iter()
                .map(|r| {
                    let x = if d == 0 { r[0] } else { (r[1] - 10.0) / 10.0 };
                    (x * 10.0).floor() as usize
                })
                .collect();
            strata.sort();
            assert_eq!(strata, (0..10).collect::<Vec<_>>(), "dimension {d}");
        }
        // Random draws stay in range and are reproducible from the seed.
        let a = samples(Method::Random, 50, 9, &[[-1.0, 1.0]]);
        assert!(a.iter().all(|r| (-1.0..=1.0).contains(&r[0])));
        assert_eq!(a, samples(Method::Random, 50, 9, &[[-1.0, 1.0]]));
        assert_ne!(a, samples(Method::Random, 50, 10, &[[-1.0, 1.0]]));
    }

    #[test]
    fn fnv_matches_its_published_vectors() {
        // From the FNV reference (isthe.com/chongo/tech/comp/fnv): "" and "a".
        assert_eq!(fnv1a(b"", FNV_OFFSET), 0xcbf2_9ce4_8422_2325);
        assert_eq!(fnv1a(b"a", FNV_OFFSET), 0xaf63_dc4c_8601_ec8c);
        assert_eq!(fnv1a(b"foobar", FNV_OFFSET), 0x8594_4171_f739_67e8);
    }
}
