//! `terrasim table3`: runs the Fig. 9/10 scenarios (three robots, high and
//! low adhesion, slip control off and on) in both bundled tunings, the
//! paper-faithful one (`fig9_off.toml`, ...) and the robust one
//! (`fig9_off_robust.toml`, ...), each once as bundled and, optionally,
//! as a sweep (`terrasim sweep`: other noise seeds, starts moved within a
//! disc), and sets the paper's cells beside each.

use std::path::{Path, PathBuf};

use crate::metrics::{FormationMetrics, RobotMetrics};
use crate::run::{RunError, RunOptions};
use crate::scenario::Scenario;
use crate::study::sweep::{self, SweepError, SweepSpec};

/// The four scenarios, as (file stem, adhesion, slip control).
pub const SCENARIOS: [(&str, &str, bool); 4] = [
    ("fig9_off", "high", false),
    ("fig9_on", "high", true),
    ("fig10_off", "low", false),
    ("fig10_on", "low", true),
];

/// The tunings, as (label, suffix of the file stems): the stems of
/// [`SCENARIOS`] with the suffix name the tuning's files.
pub const TUNINGS: [(&str, &str); 2] = [("paper-faithful", ""), ("robust", "_robust")];

/// The quantities of a cell, as (CSV name, unit).
pub const QUANTITIES: [(&str, &str); 3] = [
    ("settling_time", "s"),
    ("peak_speed", "m/s"),
    ("overshoot", "m"),
];

/// The decoded Table III: (adhesion, role, settle off/on s, peak off/on
/// m/s, overshoot off/on m); `None` is an empty cell, and a settling time
/// of `f64::INFINITY` is the paper's "fails".
pub const PAPER: [(&str, &str, [Option<f64>; 6]); 4] = [
    (
        "high",
        "flanking",
        [Some(32.0), Some(19.0), Some(10.0), Some(10.0), None, None],
    ),
    (
        "high",
        "centre",
        [
            Some(18.0),
            Some(16.0),
            Some(11.2),
            Some(11.2),
            Some(8.8),
            Some(5.0),
        ],
    ),
    (
        "low",
        "flanking",
        [
            Some(f64::INFINITY),
            Some(22.0),
            None,
            Some(8.3),
            None,
            Some(4.5),
        ],
    ),
    (
        "low",
        "centre",
        [
            Some(32.0),
            Some(18.0),
            Some(8.5),
            Some(10.8),
            Some(15.7),
            Some(12.5),
        ],
    ),
];

/// The band a cell counts as reproduced in: ours / paper within 1 -+ 0.25.
pub const TOLERANCE: f64 = 0.25;

/// Whether `ours` lies within [`TOLERANCE`] of a finite, non-zero `paper`.
fn within_band(ours: f64, paper: f64) -> bool {
    paper.is_finite() && paper != 0.0 && (ours / paper - 1.0).abs() <= TOLERANCE + 1e-12
}

/// Whether one run's value (`None`: never settles) reproduces a filled
/// paper cell: within [`TOLERANCE`], or never settling where the paper's
/// robots "fail" (`paper` infinite).
fn value_reproduces(value: Option<f64>, paper: f64) -> bool {
    if paper.is_infinite() {
        value.is_none()
    } else {
        value.is_some_and(|v| within_band(v, paper))
    }
}

/// The caveat of the paper's notes, printed with the table.
pub const CAVEAT: &str = "Paper values: Table III of Ray et al. 2006 as decoded from a scrambled OCR (the most plausible reading, not a certain one). \"fails\": the robots never arrive; \"-\": an empty cell. Flanking: the mean of the left and right robots (a settling time only if both settle). Overshoot: for the centre robot how far it ran past the well along its approach (h0 less the least distance left to the leader along the start-leader line; past h0 it ran through the leader's point), for the flanking robots how far inside the well they came (h0 - min h); their approach lines pass beside the leader, so along them their own ring place counts as ~h0. Ratio: ours / paper; \"ok\": within 25 %. In band: the sweep's runs that alone would count as reproducing the cell. Sweep \"ok\": the sweep's mean within 25 % (for a settling time, with most runs settling; for \"fails\", most runs never settle).";

/// How `table3` runs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Table3Spec {
    /// Sweep runs per scenario (0: the bundled runs only).
    pub sweep_runs: usize,
    /// Radius of the disc the sweep moves each start within, m.
    pub jitter: f64,
    /// Runs in flight at once.
    pub threads: usize,
}

/// Errors of `table3`.
#[derive(Debug, thiserror::Error)]
pub enum Table3Error {
    /// A scenario file is missing or invalid.
    #[error(transparent)]
    Scenario(#[from] crate::scenario::ScenarioError),
    /// A bundled run failed.
    #[error(transparent)]
    Run(#[from] RunError),
    /// A sweep failed.
    #[error(transparent)]
    Sweep(#[from] SweepError),
    /// A scenario is not a three-robot Fig. 9/10 formation run.
    #[error(
        "{file}: table3 scores formation runs with a robot named \"centre\" and flanking robots beside it; {found}"
    )]
    Roles {
        /// Scenario file.
        file: PathBuf,
        /// What it holds instead.
        found: String,
    },
    /// The bundled runs' worker threads could not be started.
    #[error("table3: cannot start {threads} thread(s): {message}")]
    Threads {
        /// Threads asked for.
        threads: usize,
        /// What the system said.
        message: String,
    },
    /// An output could not be written.
    #[error("{file}: {source}")]
    Io {
        /// File.
        file: PathBuf,
        /// Cause.
        source: std::io::Error,
    },
}

/// One scenario's scores: its bundled run and its sweep's runs.
#[derive(Clone, Debug, Default)]
pub struct Scored {
    /// The run as bundled.
    pub bundled: FormationMetrics,
    /// The sweep's runs (empty without a sweep).
    pub sweep: Vec<FormationMetrics>,
}

/// One tuning's four scenarios, in [`SCENARIOS`] order.
#[derive(Clone, Debug)]
pub struct TuningRuns {
    /// Its label ("paper-faithful", "robust").
    pub label: String,
    /// The scenarios' scores.
    pub scored: Vec<Scored>,
}

/// Run every tuning's four scenarios from `scenarios` (a folder): each
/// bundled run's outputs (with plots) under `out/STEM/`, its sweep's under
/// `out/sweep/STEM/`.
pub fn run(
    scenarios: &Path,
    out: &Path,
    spec: &Table3Spec,
    progress: bool,
) -> Result<Vec<TuningRuns>, Table3Error> {
    // Every file read and checked before any run spends minutes.
    let mut loaded = Vec::new();
    for (_, suffix) in TUNINGS {
        for (stem, _, _) in SCENARIOS {
            let stem = format!("{stem}{suffix}");
            let s = Scenario::load(&scenarios.join(format!("{stem}.toml")))?;
            loaded.push((stem, s));
        }
    }
    // The bundled runs side by side (one thread each; outputs in file order),
    // then each sweep on all the threads.
    if progress && spec.threads > 1 {
        eprintln!(
            "table3: {} bundled runs, {} at a time",
            loaded.len(),
            spec.threads.min(loaded.len())
        );
    }
    let bundled = super::workers::map_ordered(&loaded, spec.threads, |(stem, s)| {
        let opts = RunOptions {
            out: out.join(stem),
            plots: true,
            progress: progress && spec.threads <= 1,
            threads: Some(1),
            ..Default::default()
        };
        crate::run::run(s, &opts).map(|r| r.formation.unwrap_or_default())
    })
    .map_err(|e| Table3Error::Threads {
        threads: spec.threads,
        message: e.to_string(),
    })?;
    let mut runs = loaded.iter().zip(bundled);
    let mut all = Vec::new();
    for (label, _) in TUNINGS {
        let mut scored = Vec::new();
        for ((stem, s), bundled) in runs.by_ref().take(SCENARIOS.len()) {
            let bundled = bundled?;
            check_roles(&s.file, &bundled)?;
            let sweep = if spec.sweep_runs == 0 {
                Vec::new()
            } else {
                let sweep_spec = SweepSpec {
                    runs: spec.sweep_runs,
                    jitter: spec.jitter,
                    threads: spec.threads,
                };
                sweep::run(s, &sweep_spec, &out.join("sweep").join(stem))?
                    .into_iter()
                    .map(|r| r.metrics)
                    .collect()
            };
            scored.push(Scored { bundled, sweep });
        }
        all.push(TuningRuns {
            label: label.into(),
            scored,
        });
    }
    Ok(all)
}

fn check_roles(file: &Path, m: &FormationMetrics) -> Result<(), Table3Error> {
    let names: Vec<&str> = m.robots.iter().map(|r| r.name.as_str()).collect();
    let centre = names.iter().filter(|n| **n == "centre").count();
    if centre == 1 && names.len() >= 2 {
        return Ok(());
    }
    Err(Table3Error::Roles {
        file: file.to_path_buf(),
        found: if names.is_empty() {
            "it has no [formation] robots".into()
        } else {
            format!("its robots are {names:?}")
        },
    })
}

/// A robot's role: "centre" for the robot named so, else "flanking".
pub fn role(robot: &RobotMetrics) -> &'static str {
    if robot.name == "centre" {
        "centre"
    } else {
        "flanking"
    }
}

/// One role's value of quantity `q` (an index into [`QUANTITIES`]) in one
/// run: the mean over the role's robots; a settling time only if all of
/// them settle (`None`: never), and `None` if the run has no such robot.
pub fn role_value(m: &FormationMetrics, role_name: &str, q: usize) -> Option<f64> {
    let robots: Vec<&RobotMetrics> = m.robots.iter().filter(|r| role(r) == role_name).collect();
    if robots.is_empty() {
        return None;
    }
    let mut sum = 0.0;
    for r in &robots {
        sum += match q {
            0 => r.settling_s?,
            1 => r.peak_speed_mps,
            _ if role_name == "centre" => r.overshoot_along_m,
            _ => r.overshoot_m,
        };
    }
    Some(sum / robots.len() as f64)
}

/// A cell's statistics over a sweep's runs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SweepStats {
    /// Runs in the sweep.
    pub runs: usize,
    /// Runs with a value (for a settling time: the runs that settled).
    pub with_value: usize,
    /// Mean, least and largest value over those runs (NaN if none).
    pub mean: f64,
    /// Least value.
    pub min: f64,
    /// Largest value.
    pub max: f64,
    /// Runs that alone would reproduce the paper's cell (within
    /// [`TOLERANCE`], or never settling where the paper "fails"); 0 for an
    /// empty paper cell. How often the paper's number is among the
    /// outcomes of nearby starts, where the mean may miss it.
    pub in_band: usize,
}

impl SweepStats {
    /// The statistics of a cell's values over a sweep (`None`: never
    /// settles) against the paper's value (`None`: empty; infinite:
    /// "fails"); `None` without runs.
    fn of(values: &[Option<f64>], paper: Option<f64>) -> Option<Self> {
        if values.is_empty() {
            return None;
        }
        let v: Vec<f64> = values.iter().flatten().copied().collect();
        let (mean, min, max) = if v.is_empty() {
            (f64::NAN, f64::NAN, f64::NAN)
        } else {
            (
                sweep::mean(&v),
                v.iter().copied().fold(f64::INFINITY, f64::min),
                v.iter().copied().fold(f64::NEG_INFINITY, f64::max),
            )
        };
        let in_band = paper.map_or(0, |p| {
            values.iter().filter(|&&x| value_reproduces(x, p)).count()
        });
        Some(Self {
            runs: values.len(),
            with_value: v.len(),
            mean,
            min,
            max,
            in_band,
        })
    }

    /// Whether the sweep reproduces the paper's cell (`None` for an empty
    /// one): for the paper's "fails", most runs never settle; for a
    /// settling time, most runs settle and their mean lies within
    /// [`TOLERANCE`]; otherwise the mean does. A judgement on the sweep
    /// rather than on one run, because the lightly damped paper-faithful
    /// loop turns a 0.3 m move of a start into a different run.
    pub fn reproduces(&self, paper: Option<f64>, settling: bool) -> Option<bool> {
        let p = paper?;
        Some(if p.is_infinite() {
            2 * self.with_value < self.runs
        } else {
            (!settling || 2 * self.with_value > self.runs)
                && self.with_value > 0
                && within_band(self.mean, p)
        })
    }
}

/// One tuning's side of a cell.
#[derive(Clone, Debug, PartialEq)]
pub struct Ours {
    /// The bundled run's value (`None`: never settles).
    pub value: Option<f64>,
    /// Over the sweep, if one ran.
    pub sweep: Option<SweepStats>,
    /// The sweep's values run by run (`None`: never settles; empty
    /// without a sweep), for the figure.
    pub runs: Vec<Option<f64>>,
}

impl Ours {
    /// Ours / paper, if both are numbers.
    pub fn ratio(&self, paper: Option<f64>) -> Option<f64> {
        match (self.value, paper) {
            (Some(v), Some(p)) if p.is_finite() && p != 0.0 => Some(v / p),
            _ => None,
        }
    }

    /// Whether the bundled run reproduces the paper's cell: within
    /// [`TOLERANCE`], or never settling where the paper "fails"; `None`
    /// for an empty paper cell.
    pub fn reproduces(&self, paper: Option<f64>) -> Option<bool> {
        paper.map(|p| value_reproduces(self.value, p))
    }
}

/// One cell of Table III: a role, quantity and slip-control setting on one
/// adhesion, the paper's value and each tuning's.
#[derive(Clone, Debug, PartialEq)]
pub struct Cell {
    /// "high" or "low".
    pub adhesion: &'static str,
    /// "flanking" or "centre".
    pub role: &'static str,
    /// Index into [`QUANTITIES`].
    pub quantity: usize,
    /// Slip control on.
    pub slip: bool,
    /// The paper's value (`None`: empty; infinite: "fails").
    pub paper: Option<f64>,
    /// Each tuning's, in the order of the runs given to [`cells`].
    pub ours: Vec<Ours>,
}

/// Every cell (adhesion, role, quantity, slip control off then on) of the
/// runs.
pub fn cells(tunings: &[TuningRuns]) -> Vec<Cell> {
    let mut out = Vec::new();
    for (adhesion, role_name, paper) in PAPER {
        for q in 0..QUANTITIES.len() {
            for slip in [false, true] {
                let k = SCENARIOS
                    .iter()
                    .position(|s| s.1 == adhesion && s.2 == slip)
                    .expect("every adhesion and setting has a scenario");
                let p = paper[2 * q + usize::from(slip)];
                let ours = tunings
                    .iter()
                    .map(|t| {
                        let s = &t.scored[k];
                        let sweep: Vec<Option<f64>> = s
                            .sweep
                            .iter()
                            .map(|m| role_value(m, role_name, q))
                            .collect();
                        Ours {
                            value: role_value(&s.bundled, role_name, q),
                            sweep: SweepStats::of(&sweep, p),
                            runs: sweep,
                        }
                    })
                    .collect();
                out.push(Cell {
                    adhesion,
                    role: role_name,
                    quantity: q,
                    slip,
                    paper: p,
                    ours,
                });
            }
        }
    }
    out
}

/// How many of the paper's cells one tuning reproduces.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Reproduced {
    /// Cells the bundled run reproduces.
    pub bundled: usize,
    /// Cells the sweep reproduces ([`SweepStats::reproduces`]); `None`
    /// without a sweep.
    pub sweep: Option<usize>,
    /// Cells the paper fills.
    pub of: usize,
}

/// For each tuning, how many cells it reproduces.
pub fn reproduced(cells: &[Cell], tunings: usize) -> Vec<Reproduced> {
    (0..tunings)
        .map(|t| {
            let filled = cells.iter().filter(|c| c.paper.is_some());
            let sweep = filled.clone().map(|c| {
                c.ours[t]
                    .sweep
                    .map(|w| w.reproduces(c.paper, c.quantity == 0) == Some(true))
            });
            Reproduced {
                bundled: filled
                    .clone()
                    .filter(|c| c.ours[t].reproduces(c.paper) == Some(true))
                    .count(),
                sweep: sweep
                    .collect::<Option<Vec<bool>>>()
                    .map(|v| v.iter().filter(|&&b| b).count()),
                of: filled.count(),
            }
        })
        .collect()
}

fn paper_text(p: Option<f64>) -> String {
    match p {
        Some(x) if x.is_infinite() => "fails".into(),
        Some(x) => format!("{x}"),
        None => "-".into(),
    }
}

fn value_text(v: Option<f64>, q: usize) -> String {
    match v {
        Some(x) => format!("{x:.1}"),
        None if q == 0 => "never".into(),
        None => "-".into(),
    }
}

fn ratio_text(o: &Ours, paper: Option<f64>) -> String {
    let mark = match o.reproduces(paper) {
        Some(true) => " ok",
        _ => "",
    };
    match (o.ratio(paper), paper) {
        (Some(r), _) => format!("{r:.2}{mark}"),
        (None, Some(p)) if p.is_infinite() => {
            if o.value.is_none() {
                "ok".into()
            } else {
                "settles".into()
            }
        }
        _ => "-".into(),
    }
}

fn sweep_text(s: &Option<SweepStats>, q: usize, paper: Option<f64>) -> String {
    let Some(s) = s else {
        return "-".into();
    };
    let mark = if s.reproduces(paper, q == 0) == Some(true) {
        " ok"
    } else {
        ""
    };
    let range = if s.with_value == 0 {
        "-".to_string()
    } else {
        format!("{:.1} ({:.1}-{:.1})", s.mean, s.min, s.max)
    };
    let settle = if q == 0 {
        format!(", {}/{} settle", s.with_value, s.runs)
    } else {
        String::new()
    };
    let band = if paper.is_some() {
        format!(", {}/{} in band", s.in_band, s.runs)
    } else {
        String::new()
    };
    format!("{range}{settle}{band}{mark}")
}

/// The Markdown table: one row per cell, the paper's value, then per
/// tuning the bundled run's value, its ratio to the paper and the sweep's
/// mean (range); then how many cells each tuning reproduces, and the caveat.
pub fn markdown(cells: &[Cell], labels: &[&str]) -> String {
    let mut head = vec!["adhesion", "role", "quantity", "slip control", "paper"];
    let cols: Vec<String> = labels
        .iter()
        .flat_map(|l| [l.to_string(), "ratio".into(), format!("{l} sweep")])
        .collect();
    head.extend(cols.iter().map(String::as_str));
    let mut s = format!("| {} |\n|", head.join(" | "));
    s += &"---|".repeat(head.len());
    s.push('\n');
    for c in cells {
        let (q, unit) = QUANTITIES[c.quantity];
        let mut row = vec![
            c.adhesion.to_string(),
            c.role.to_string(),
            format!("{} ({unit})", q.replace('_', " ")),
            if c.slip { "on" } else { "off" }.to_string(),
            paper_text(c.paper),
        ];
        for o in &c.ours {
            row.push(value_text(o.value, c.quantity));
            row.push(ratio_text(o, c.paper));
            row.push(sweep_text(&o.sweep, c.quantity, c.paper));
        }
        s += &format!("| {} |\n", row.join(" | "));
    }
    s.push('\n');
    for (label, r) in labels.iter().zip(reproduced(cells, labels.len())) {
        let sweep = r.sweep.map_or(String::new(), |n| {
            format!("; by the sweep, {n} of {}", r.of)
        });
        s += &format!(
            "{label}: {} of the paper's {} cells reproduced by the bundled run (within 25 %, or never settling where it fails){sweep}\n",
            r.bundled, r.of
        );
    }
    s + "\n" + CAVEAT + "\n"
}

/// Header of `table3.csv`: a tidy table, one row per cell and tuning.
pub const CSV_HEADER: &str = "adhesion,role,quantity,unit,slip_control,paper,paper_note,tuning,terrasim,terrasim_note,ratio,reproduced,sweep_runs,sweep_with_value,sweep_mean,sweep_min,sweep_max,sweep_in_band,sweep_reproduced";

/// The tidy CSV: numbers only in the number columns, empty where there is
/// none, with the reason in the notes ("never settles"; the paper's
/// "fails" or an empty cell).
pub fn csv(cells: &[Cell], labels: &[&str]) -> String {
    let mut s = String::from(CSV_HEADER) + "\n";
    let num = |x: Option<f64>| {
        x.filter(|v| v.is_finite())
            .map_or(String::new(), |v| v.to_string())
    };
    for c in cells {
        let (q, unit) = QUANTITIES[c.quantity];
        let (p, p_note) = match c.paper {
            Some(v) if v.is_infinite() => (String::new(), "fails"),
            Some(v) => (v.to_string(), ""),
            None => (String::new(), "no value"),
        };
        for (label, o) in labels.iter().zip(&c.ours) {
            let t_note = if o.value.is_none() && c.quantity == 0 {
                "never settles"
            } else {
                ""
            };
            let rep = o
                .reproduces(c.paper)
                .map_or(String::new(), |b| b.to_string());
            let sw = o
                .sweep
                .map_or([String::new(), String::new(), String::new()], |w| {
                    let band = if c.paper.is_some() {
                        w.in_band.to_string()
                    } else {
                        String::new()
                    };
                    [w.runs.to_string(), w.with_value.to_string(), band]
                });
            let st = o
                .sweep
                .map_or([None; 3], |w| [Some(w.mean), Some(w.min), Some(w.max)]);
            let sw_rep = o
                .sweep
                .and_then(|w| w.reproduces(c.paper, c.quantity == 0))
                .map_or(String::new(), |b| b.to_string());
            s += &format!(
                "{},{},{q},{unit},{},{p},{p_note},{},{},{t_note},{},{rep},{},{},{},{},{},{},{sw_rep}\n",
                c.adhesion,
                c.role,
                if c.slip { "on" } else { "off" },
                crate::record::csv_field(label),
                num(o.value),
                num(o.ratio(c.paper)),
                sw[0],
                sw[1],
                num(st[0]),
                num(st[1]),
                num(st[2]),
                sw[2],
            );
        }
    }
    s
}

/// Write `table3.md` and `table3.csv` into `out`; returns their paths.
pub fn write(cells: &[Cell], labels: &[&str], out: &Path) -> Result<[PathBuf; 2], Table3Error> {
    let md = out.join("table3.md");
    let cv = out.join("table3.csv");
    std::fs::create_dir_all(out).map_err(|source| Table3Error::Io {
        file: out.to_path_buf(),
        source,
    })?;
    for (p, text) in [(&md, markdown(cells, labels)), (&cv, csv(cells, labels))] {
        std::fs::write(p, text).map_err(|source| Table3Error::Io {
            file: p.clone(),
            source,
        })?;
    }
    Ok([md, cv])
}

#[cfg(test)]
mod tests {
    use super::*;

    fn robot(name: &str, settle: Option<f64>, overshoot: f64, along: f64) -> RobotMetrics {
        RobotMetrics {
            name: name.into(),
            settling_s: settle,
            peak_speed_mps: 10.0,
            overshoot_m: overshoot,
            overshoot_along_m: along,
            ..Default::default()
        }
    }

    fn run_of(robots: Vec<RobotMetrics>) -> FormationMetrics {
        FormationMetrics {
            robots,
            ..Default::default()
        }
    }

    #[test]
    fn roles_average_flanking_and_take_each_roles_overshoot() {
        let m = run_of(vec![
            robot("left", Some(20.0), 1.0, 10.0),
            robot("centre", Some(18.0), 3.0, 16.0),
            robot("right", Some(30.0), 2.0, 10.0),
        ]);
        assert_eq!(role_value(&m, "flanking", 0), Some(25.0));
        assert_eq!(role_value(&m, "centre", 0), Some(18.0));
        // Centre: along its approach (through the leader: beyond h0).
        assert_eq!(role_value(&m, "centre", 2), Some(16.0));
        // Flanking: inside the well, not their ring place along the line.
        assert_eq!(role_value(&m, "flanking", 2), Some(1.5));
        // One flanking robot never settles: the pair has not.
        let m = run_of(vec![
            robot("left", None, 0.0, 10.0),
            robot("centre", Some(18.0), 0.0, 0.0),
            robot("right", Some(30.0), 0.0, 10.0),
        ]);
        assert_eq!(role_value(&m, "flanking", 0), None);
        assert_eq!(role_value(&m, "flanking", 1), Some(10.0));
    }

    #[test]
    fn a_cell_is_reproduced_within_a_quarter_or_by_failing_where_the_paper_fails() {
        let o = |v: Option<f64>| Ours {
            value: v,
            sweep: None,
            runs: Vec::new(),
        };
        assert_eq!(o(Some(24.0)).reproduces(Some(19.0)), Some(false));
        assert_eq!(o(Some(23.75)).reproduces(Some(19.0)), Some(true));
        assert_eq!(o(Some(14.25)).reproduces(Some(19.0)), Some(true));
        assert_eq!(o(Some(14.0)).reproduces(Some(19.0)), Some(false));
        assert_eq!(o(None).reproduces(Some(19.0)), Some(false));
        assert_eq!(o(None).reproduces(Some(f64::INFINITY)), Some(true));
        assert_eq!(o(Some(40.0)).reproduces(Some(f64::INFINITY)), Some(false));
        assert_eq!(o(Some(4.0)).reproduces(None), None);
    }

    #[test]
    fn a_sweep_reproduces_a_cell_by_its_mean_and_by_how_many_runs_settle() {
        let stats = |values: &[Option<f64>]| SweepStats::of(values, Some(19.0)).unwrap();
        // Mean 19 of two settled runs out of three: most settle, in band,
        // though neither run alone is within 25 % of 19 (14.25-23.75).
        let s = stats(&[Some(14.0), Some(24.0), None]);
        assert_eq!(s.reproduces(Some(19.0), true), Some(true));
        assert_eq!(s.in_band, 0);
        // The same values out of four runs: half settle, not most.
        let s = stats(&[Some(14.0), Some(24.0), None, None]);
        assert_eq!(s.reproduces(Some(19.0), true), Some(false));
        // Not a settling time: the mean alone decides.
        assert_eq!(s.reproduces(Some(19.0), false), Some(true));
        assert_eq!(s.reproduces(Some(15.0), false), Some(false));
        // The paper's "fails": most runs must never settle.
        assert_eq!(s.reproduces(Some(f64::INFINITY), true), Some(false));
        let s = SweepStats::of(&[Some(40.0), None, None], Some(f64::INFINITY)).unwrap();
        assert_eq!(s.reproduces(Some(f64::INFINITY), true), Some(true));
        assert_eq!(s.in_band, 2);
        // Runs in band counted one by one, the band's edges included.
        let s = stats(&[Some(14.25), Some(23.75), Some(30.0), None]);
        assert_eq!((s.in_band, s.with_value, s.runs), (2, 3, 4));
        // No run with a value cannot be in the band; an empty cell is not judged.
        let s = SweepStats::of(&[None, None], Some(4.5)).unwrap();
        assert_eq!(s.reproduces(Some(4.5), false), Some(false));
        assert_eq!(s.in_band, 0);
        let s = SweepStats::of(&[Some(4.5)], None).unwrap();
        assert_eq!((s.reproduces(None, false), s.in_band), (None, 0));
        assert!(SweepStats::of(&[], Some(4.5)).is_none());
    }

    #[test]
    fn the_tables_hold_every_cell_once_per_tuning_and_the_csv_is_tidy() {
        let three = |settle_left: Option<f64>| {
            run_of(vec![
                robot("left", settle_left, 1.0, 10.0),
                robot("centre", Some(18.0), 3.0, 12.0),
                robot("right", Some(30.0), 2.0, 10.0),
            ])
        };
        let tuning = |label: &str, left: Option<f64>| TuningRuns {
            label: label.into(),
            scored: (0..4)
                .map(|k| Scored {
                    bundled: three(if k == 2 { left } else { Some(20.0) }),
                    sweep: vec![three(left), three(Some(22.0))],
                })
                .collect(),
        };
        let runs = [tuning("paper-faithful", None), tuning("robust", Some(26.0))];
        let c = cells(&runs);
        // Two adhesions x two roles x three quantities x off/on.
        assert_eq!(c.len(), 24);
        // Low adhesion, flanking, off: the paper's "fails"; the first
        // tuning's left robot never settles (reproduced), the second's does.
        let fail = c
            .iter()
            .find(|c| c.adhesion == "low" && c.role == "flanking" && c.quantity == 0 && !c.slip)
            .unwrap();
        assert_eq!(fail.ours[0].reproduces(fail.paper), Some(true));
        assert_eq!(fail.ours[1].reproduces(fail.paper), Some(false));
        assert_eq!(fail.ours[0].sweep.unwrap().with_value, 1);
        assert_eq!(fail.ours[1].sweep.unwrap().with_value, 2);
        let labels = ["paper-faithful", "robust"];
        let md = markdown(&c, &labels);
        assert_eq!(
            md.lines()
                .filter(|l| l.starts_with("| high") || l.starts_with("| low"))
                .count(),
            24
        );
        assert!(md.contains("| fails | never | ok |"), "{md}");
        // Sweeps: [left, 22] settle in every run but the first tuning's
        // low-adhesion runs, where one of two never settles (not "fails":
        // that needs most runs to fail).
        let r = reproduced(&c, 2);
        assert_eq!(r[0].of, 20);
        assert!(r.iter().all(|r| r.sweep.is_some() && r.bundled <= r.of));
        assert!(md.contains("cells reproduced by the bundled run"), "{md}");
        let text = csv(&c, &labels);
        let mut lines = text.lines();
        assert_eq!(lines.next(), Some(CSV_HEADER));
        let body: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
        assert_eq!(body.len(), 48);
        let width = CSV_HEADER.split(',').count();
        for f in &body {
            assert_eq!(f.len(), width, "{f:?}");
            assert!(["", "true", "false"].contains(&f[18]), "{f:?}");
            for col in [5, 8, 10, 14, 15, 16, 17] {
                assert!(f[col].is_empty() || f[col].parse::<f64>().is_ok(), "{f:?}");
            }
        }
        let row = body
            .iter()
            .find(|f| {
                f[0] == "low"
                    && f[1] == "flanking"
                    && f[2] == "settling_time"
                    && f[4] == "off"
                    && f[7] == "paper-faithful"
            })
            .unwrap();
        assert_eq!(
            (row[5], row[6], row[8], row[9], row[11]),
            ("", "fails", "", "never settles", "true")
        );
    }
}
