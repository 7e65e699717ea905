//! `terrasim regress SUITE`: scenarios run against golden results stored in
//! the repository (each run's summary figures and a 1 Hz trace per robot:
//! x, y, speed, pivot), failing with the figure, the values and the first
//! time a trace leaves its band. `--bless` rewrites the goldens; `--junit`
//! writes a JUnit XML report for CI dashboards.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::input::{Check, FieldError, ReadError};
use crate::scenario::{Override, Scenario};

/// One case of a suite.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Case {
    /// Scenario, relative to the suite file.
    pub scenario: PathBuf,
    /// Golden name (default: the scenario's name).
    #[serde(default)]
    pub name: Option<String>,
    /// Overrides.
    #[serde(default)]
    pub set: Vec<String>,
}

/// A suite file.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Suite {
    /// Folder of the golden files, relative to the suite file.
    pub golden: PathBuf,
    /// Scenario files or `DIR/*.toml` patterns, relative to the suite file.
    #[serde(default)]
    pub scenarios: Vec<String>,
    /// Cases with overrides or their own names.
    #[serde(default)]
    pub case: Vec<Case>,
    /// Relative tolerance of the summary figures.
    #[serde(default = "default_rel")]
    pub rel: f64,
    /// Absolute tolerance of the summary figures.
    #[serde(default = "default_abs")]
    pub abs: f64,
    /// Band of the traces (m, m/s, rad).
    #[serde(default = "default_trace")]
    pub trace_abs: f64,
    /// File this was read from.
    #[serde(skip)]
    pub file: PathBuf,
}

fn default_rel() -> f64 {
    1e-6
}
fn default_abs() -> f64 {
    1e-9
}
fn default_trace() -> f64 {
    1e-4
}

/// A golden result.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct Golden {
    /// Case name.
    pub name: String,
    /// Its overrides.
    pub overrides: Vec<String>,
    /// Summary figures (null: undefined).
    pub metrics: Vec<(String, Option<f64>)>,
    /// Per robot: rows [t, x, y, speed, pivot] at whole seconds.
    pub traces: Vec<(String, Vec<[f64; 5]>)>,
}

/// Errors of a suite.
#[derive(Debug, thiserror::Error)]
pub enum RegressError {
    /// The suite file.
    #[error(transparent)]
    Read(#[from] ReadError),
    /// A field of it.
    #[error(transparent)]
    Field(#[from] FieldError),
    /// A case's scenario.
    #[error("{case}: {message}")]
    Case {
        /// Case name or scenario.
        case: String,
        /// What went wrong.
        message: String,
    },
}

/// What one case found.
#[derive(Clone, Debug, PartialEq)]
pub struct Outcome {
    /// Case name.
    pub name: String,
    /// Empty: passed. Else one line per failure.
    pub failures: Vec<String>,
    /// Wall time, s.
    pub wall_s: f64,
}

impl Suite {
    /// Read and check a suite file.
    pub fn load(path: &Path) -> Result<Self, RegressError> {
        let mut s: Suite = crate::input::read_toml(path, "regression suite")?;
        s.file = path.to_path_buf();
        let c = Check::new(path);
        c.non_negative("rel", s.rel, "tolerance")?;
        c.non_negative("abs", s.abs, "tolerance")?;
        c.non_negative("trace_abs", s.trace_abs, "tolerance")?;
        // Goldens are written here by --bless: a folder inside the suite's.
        if let Err(e) = crate::contain::relative(&s.golden) {
            return Err(c
                .err("golden", format!("a folder inside the suite's folder: {e}"))
                .into());
        }
        for (k, case) in s.case.iter().enumerate() {
            if let Some(Err(e)) = case.name.as_deref().map(crate::contain::component) {
                return Err(c
                    .err(
                        format!("case[{k}].name"),
                        format!("a name that can be a file name (NAME.json): {e}"),
                    )
                    .into());
            }
        }
        Ok(s)
    }

    fn dir(&self) -> &Path {
        self.file.parent().unwrap_or(Path::new("."))
    }

    /// Every case: the `scenarios` (patterns expanded, sorted) then `case`.
    pub fn cases(&self) -> Result<Vec<Case>, RegressError> {
        let mut out = Vec::new();
        for (k, p) in self.scenarios.iter().enumerate() {
            match p.rsplit_once("/*") {
                Some((dir, ext)) => {
                    let d = self.dir().join(dir);
                    let mut files: Vec<PathBuf> = std::fs::read_dir(&d)
                        .map_err(|e| {
                            Check::new(&self.file).err(
                                format!("scenarios[{k}]"),
                                format!("a readable folder {}: {e}", d.display()),
                            )
                        })?
                        .filter_map(|e| e.ok().map(|e| e.path()))
                        .filter(|f| f.to_string_lossy().ends_with(ext))
                        .collect();
                    files.sort();
                    for f in files {
                        let rel = Path::new(dir).join(f.file_name().expect("a file"));
                        out.push(Case {
                            scenario: rel,
                            name: None,
                            set: vec![],
                        });
                    }
                }
                None => out.push(Case {
                    scenario: p.into(),
                    name: None,
                    set: vec![],
                }),
            }
        }
        out.extend(self.case.iter().cloned());
        Ok(out)
    }

    /// The scenario of a case and its golden name.
    pub fn scenario(&self, c: &Case) -> Result<(Scenario, String), RegressError> {
        let label = c
            .name
            .clone()
            .unwrap_or_else(|| c.scenario.display().to_string());
        let err = |message: String| RegressError::Case {
            case: label.clone(),
            message,
        };
        let sets = c
            .set
            .iter()
            .map(|s| Override::parse(s).map_err(|e| err(e.to_string())))
            .collect::<Result<Vec<_>, _>>()?;
        let s = Scenario::load_with(&self.dir().join(&c.scenario), &sets)
            .map_err(|e| err(e.to_string()))?;
        let name = c.name.clone().unwrap_or_else(|| s.name.clone());
        Ok((s, name))
    }

    /// Golden file of a case, relative to the suite's folder.
    fn golden_rel(&self, name: &str) -> PathBuf {
        self.golden.join(format!("{name}.json"))
    }

    /// Golden file of a case.
    pub fn golden_path(&self, name: &str) -> PathBuf {
        self.dir().join(self.golden_rel(name))
    }
}

/// Run a scenario and take its golden figures.
pub fn measure(s: &Scenario, name: &str, scratch: &Path) -> Result<Golden, RegressError> {
    let err = |message: String| RegressError::Case {
        case: name.to_string(),
        message,
    };
    let opts = crate::run::RunOptions {
        out: scratch.join(name),
        // Cases run side by side, one thread each.
        threads: Some(1),
        ..Default::default()
    };
    let (summary, h, diverged) =
        crate::run::run_with_history(s, &opts).map_err(|e| err(e.to_string()))?;
    let _ = std::fs::remove_dir_all(scratch.join(name));
    let mut metrics = super::flatten::columns(&summary);
    if let Some(d) = diverged {
        metrics.push((format!("diverged: {d}"), None));
    }
    let traces = h
        .robots
        .iter()
        .map(|r| {
            let rows =
                h.t.iter()
                    .enumerate()
                    .filter(|(_, t)| (*t - t.round()).abs() < 1e-9)
                    .map(|(i, &t)| [t.round(), r.x[i], r.y[i], r.speed[i], r.pivot[i]])
                    .collect();
            (r.name.clone(), rows)
        })
        .collect();
    Ok(Golden {
        name: name.to_string(),
        overrides: s.overrides.clone(),
        metrics,
        traces,
    })
}

/// Compare a run's figures with its golden: one line per failure.
pub fn compare(now: &Golden, gold: &Golden, suite: &Suite) -> Vec<String> {
    let mut out = Vec::new();
    let show = |v: Option<f64>| v.map_or("none".to_string(), |x| format!("{x}"));
    for (k, g) in &gold.metrics {
        match now.metrics.iter().find(|(n, _)| n == k) {
            None => out.push(format!("{k}: missing (golden {})", show(*g))),
            Some((_, v)) => {
                let ok = match (v, g) {
                    (Some(a), Some(b)) => {
                        let d = (a - b).abs();
                        d <= suite.abs || d <= suite.rel * a.abs().max(b.abs())
                    }
                    (None, None) => true,
                    _ => false,
                };
                if !ok {
                    let rel = match (v, g) {
                        (Some(a), Some(b)) if *b != 0.0 => {
                            format!(" ({:+.3} %)", 100.0 * (a - b) / b.abs())
                        }
                        _ => String::new(),
                    };
                    out.push(format!(
                        "{k} = {} against golden {}{rel}; tolerance abs {} / rel {}",
                        show(*v),
                        show(*g),
                        suite.abs,
                        suite.rel
                    ));
                }
            }
        }
    }
    for (k, _) in &now.metrics {
        if !gold.metrics.iter().any(|(n, _)| n == k) {
            out.push(format!(
                "{k}: new figure, not in the golden (bless to accept)"
            ));
        }
    }
    let names = ["x", "y", "speed", "pivot"];
    for (robot, rows) in &gold.traces {
        let Some((_, mine)) = now.traces.iter().find(|(n, _)| n == robot) else {
            out.push(format!("robot {robot}: missing"));
            continue;
        };
        if mine.len() != rows.len() {
            out.push(format!(
                "robot {robot}: trace of {} s, golden {} s",
                mine.len(),
                rows.len()
            ));
            continue;
        }
        'rows: for (a, b) in mine.iter().zip(rows) {
            for (j, name) in names.iter().enumerate() {
                let d = (a[j + 1] - b[j + 1]).abs();
                let both_nan = a[j + 1].is_nan() && b[j + 1].is_nan();
                let within = d <= suite.trace_abs || both_nan;
                if !within {
                    out.push(format!(
                        "robot {robot}: {name} leaves its band at t = {} s: {} against golden {} (band {})",
                        b[0],
                        a[j + 1],
                        b[j + 1],
                        suite.trace_abs
                    ));
                    break 'rows;
                }
            }
        }
    }
    out
}

/// Run every case (on `threads` threads): compare with its golden, or with
/// `bless` write it.
pub fn run(suite: &Suite, bless: bool, threads: usize) -> Result<Vec<Outcome>, RegressError> {
    let cases = suite.cases()?;
    // One private folder with a random name, removed (with every case's
    // output in it) when it drops; nothing else is ever deleted.
    let scratch_dir =
        crate::contain::scratch("terrasim-regress-").map_err(|e| RegressError::Case {
            case: "suite".into(),
            message: e.to_string(),
        })?;
    let scratch = scratch_dir.path();
    let out = super::workers::map_ordered(&cases, threads, |c| -> Result<Outcome, RegressError> {
        let t0 = std::time::Instant::now();
        let (s, name) = suite.scenario(c)?;
        let now = measure(&s, &name, scratch)?;
        let path = suite.golden_path(&name);
        let failures = if bless {
            let text = serde_json::to_string_pretty(&now).expect("JSON") + "\n";
            crate::contain::Within::new(suite.dir())
                .and_then(|w| w.write_atomic(&suite.golden_rel(&name), text.as_bytes()))
                .map_err(|e| RegressError::Case {
                    case: name.clone(),
                    message: e.to_string(),
                })?;
            vec![]
        } else {
            match crate::input::read_text(&path, "golden") {
                Err(e) => vec![format!(
                    "no golden at {} ({}): run with --bless",
                    path.display(),
                    e.reason()
                )],
                Ok(text) => match serde_json::from_str::<Golden>(&text) {
                    Err(e) => vec![format!("{}: unreadable golden ({e})", path.display())],
                    Ok(gold) => compare(&now, &gold, suite),
                },
            }
        };
        Ok(Outcome {
            name,
            failures,
            wall_s: t0.elapsed().as_secs_f64(),
        })
    })
    .map_err(|e| RegressError::Case {
        case: "suite".into(),
        message: format!("cannot start {threads} thread(s): {e}"),
    })
    .and_then(|outcomes| outcomes.into_iter().collect::<Result<Vec<_>, _>>());
    drop(scratch_dir);
    out
}

fn xml_escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// A JUnit XML report of a suite's outcomes.
pub fn junit(suite_name: &str, outcomes: &[Outcome]) -> String {
    let failed = outcomes.iter().filter(|o| !o.failures.is_empty()).count();
    let time: f64 = outcomes.iter().map(|o| o.wall_s).sum();
    let mut s = format!(
        "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<testsuites>\n  <testsuite name=\"{}\" tests=\"{}\" failures=\"{failed}\" time=\"{time:.3}\">\n",
        xml_escape(suite_name),
        outcomes.len()
    );
    for o in outcomes {
        s += &format!(
            "    <testcase classname=\"{}\" name=\"{}\" time=\"{:.3}\"",
            xml_escape(suite_name),
            xml_escape(&o.name),
            o.wall_s
        );
        if o.failures.is_empty() {
            s += "/>\n";
        } else {
            s += &format!(
                ">\n      <failure message=\"{}\">{}</failure>\n    </testcase>\n",
                xml_escape(&o.failures[0]),
                xml_escape(&o.failures.join("\n"))
            );
        }
    }
    s += "  </testsuite>\n</testsuites>\n";
    s
}
