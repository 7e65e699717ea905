//! `terrasim table3`: runs the Fig. 9/10 scenarios (three robots, high and
//! low adhesion, slip control off and on) and sets their metrics beside the
//! paper's Table III as decoded in `docs/PAPER.md`.

use std::path::{Path, PathBuf};

use crate::metrics::{FormationMetrics, RobotMetrics};
use crate::run::{RunError, RunOptions};
use crate::scenario::Scenario;

/// The four scenarios, as (file stem, adhesion, slip control).
pub const SCENARIOS: [(&str, &str, bool); 4] = [
    ("fig9_off", "high", false),
    ("fig9_on", "high", true),
    ("fig10_off", "low", false),
    ("fig10_on", "low", true),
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

/// The caveat of `docs/PAPER.md`, printed with the table.
pub const CAVEAT: &str = "Paper values: Table III of Ray et al. 2006 as decoded in docs/PAPER.md from a scrambled OCR (the most plausible reading, not a certain one); treat them as targets of magnitude. \"fails\": the robots never arrive; \"-\": an empty cell.";

/// One row of our table: adhesion, robot, role, and the metrics with slip control off and on.
#[derive(Clone, Debug)]
pub struct Row {
    /// "high" or "low".
    pub adhesion: String,
    /// Robot name.
    pub robot: String,
    /// "flanking" or "centre".
    pub role: String,
    /// Slip control off.
    pub off: RobotMetrics,
    /// Slip control on.
    pub on: RobotMetrics,
}

/// Run the four scenarios from `scenarios` (a folder), writing each run's
/// outputs under `out/NAME/`; returns the rows (robot order of the files).
pub fn run(scenarios: &Path, out: &Path, progress: bool) -> Result<Vec<Row>, RunError> {
    let mut metrics: Vec<(&str, bool, FormationMetrics)> = Vec::new();
    for (stem, adhesion, slip) in SCENARIOS {
        let s = Scenario::load(&scenarios.join(format!("{stem}.toml")))?;
        let opts = RunOptions {
            out: out.join(stem),
            mcap: false,
            plots: true,
            progress,
            ..Default::default()
        };
        let summary = crate::run::run(&s, &opts)?;
        let m = summary.formation.ok_or_else(|| {
            RunError::Scenario(crate::scenario::ScenarioError::Field(
                crate::input::Check::new(&s.file).err(
                    "formation",
                    "a [formation] table (table3 scores formation runs)",
                ),
            ))
        })?;
        metrics.push((adhesion, slip, m));
    }
    let mut rows = Vec::new();
    for adhesion in ["high", "low"] {
        let pick = |slip: bool| {
            metrics
                .iter()
                .find(|(a, s, _)| *a == adhesion && *s == slip)
                .map(|x| &x.2)
                .expect("all four ran")
        };
        let (off, on) = (pick(false), pick(true));
        for (k, r) in off.robots.iter().enumerate() {
            rows.push(Row {
                adhesion: adhesion.into(),
                robot: r.name.clone(),
                role: if r.name == "centre" {
                    "centre"
                } else {
                    "flanking"
                }
                .into(),
                off: r.clone(),
                on: on.robots.get(k).cloned().unwrap_or_default(),
            });
        }
    }
    Ok(rows)
}

fn cell(v: Option<f64>, prec: usize) -> String {
    match v {
        Some(x) if x.is_infinite() => "fails".into(),
        Some(x) => format!("{x:.prec$}"),
        None => "-".into(),
    }
}

fn ours(r: &RobotMetrics) -> [String; 3] {
    [
        r.settling_s.map_or("never".into(), |t| format!("{t:.1}")),
        format!("{:.1}", r.peak_speed_mps),
        format!("{:.1}", r.overshoot_m),
    ]
}

/// Header of the table (Markdown and CSV share it).
pub const HEADER: [&str; 15] = [
    "adhesion",
    "robot",
    "role",
    "settle off (s)",
    "paper",
    "settle on (s)",
    "paper",
    "peak off (m/s)",
    "paper",
    "peak on (m/s)",
    "paper",
    "overshoot off (m)",
    "paper",
    "overshoot on (m)",
    "paper",
];

/// The table's cells, one row per robot and run pair.
pub fn cells(rows: &[Row]) -> Vec<Vec<String>> {
    rows.iter()
        .map(|r| {
            let paper = PAPER
                .iter()
                .find(|p| p.0 == r.adhesion && p.1 == r.role)
                .map(|p| p.2)
                .unwrap_or([None; 6]);
            let (o, n) = (ours(&r.off), ours(&r.on));
            let mut c = vec![r.adhesion.clone(), r.robot.clone(), r.role.clone()];
            for (i, prec) in [(0, 0), (1, 1), (2, 1)] {
                c.push(o[i].clone());
                c.push(cell(paper[2 * i], prec));
                c.push(n[i].clone());
                c.push(cell(paper[2 * i + 1], prec));
            }
            c
        })
        .collect()
}

/// Markdown table with the caveat.
pub fn markdown(rows: &[Row]) -> String {
    let mut s = format!("| {} |\n|", HEADER.join(" | "));
    s += &"---|".repeat(HEADER.len());
    s.push('\n');
    for c in cells(rows) {
        s += &format!("| {} |\n", c.join(" | "));
    }
    s + "\n" + CAVEAT + "\n"
}

/// Header of `table3.csv`: a tidy table, one row per robot, quantity and
/// slip-control setting (the Markdown table's repeated "paper" columns and
/// words among numbers do not load as data).
pub const CSV_HEADER: &str =
    "adhesion,robot,role,quantity,unit,slip_control,terrasim,terrasim_note,paper,paper_note";

/// The tidy CSV: numbers in `terrasim` and `paper`, empty where there is
/// none, with the reason in the note ("never settles"; the paper's
/// "fails" or an empty cell).
pub fn csv(rows: &[Row]) -> String {
    let mut s = String::from(CSV_HEADER) + "\n";
    let quantities = [
        ("settling_time", "s"),
        ("peak_speed", "m/s"),
        ("overshoot", "m"),
    ];
    for r in rows {
        let paper = PAPER
            .iter()
            .find(|p| p.0 == r.adhesion && p.1 == r.role)
            .map(|p| p.2)
            .unwrap_or([None; 6]);
        for (i, (q, unit)) in quantities.iter().enumerate() {
            for (j, (control, m)) in [("off", &r.off), ("on", &r.on)].into_iter().enumerate() {
                let ours = match i {
                    0 => m.settling_s,
                    1 => Some(m.peak_speed_mps),
                    _ => Some(m.overshoot_m),
                };
                let (t, t_note) = match ours {
                    Some(v) => (v.to_string(), ""),
                    None => (String::new(), "never settles"),
                };
                let (p, p_note) = match paper[2 * i + j] {
                    Some(v) if v.is_infinite() => (String::new(), "fails"),
                    Some(v) => (v.to_string(), ""),
                    None => (String::new(), "no value"),
                };
                s += &format!(
                    "{},{},{},{q},{unit},{control},{t},{t_note},{p},{p_note}\n",
                    crate::record::csv_field(&r.adhesion),
                    crate::record::csv_field(&r.robot),
                    crate::record::csv_field(&r.role),
                );
            }
        }
    }
    s
}

/// Write `table3.md` and `table3.csv` into `out`; returns their paths.
pub fn write(rows: &[Row], out: &Path) -> Result<[PathBuf; 2], RunError> {
    let md = out.join("table3.md");
    let cv = out.join("table3.csv");
    for (p, text) in [(&md, markdown(rows)), (&cv, csv(rows))] {
        std::fs::write(p, text).map_err(|source| RunError::Io {
            file: p.clone(),
            source,
        })?;
    }
    Ok([md, cv])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_csv_is_tidy_numbers_with_notes() {
        let m = |settle: Option<f64>| RobotMetrics {
            settling_s: settle,
            peak_speed_mps: 10.5,
            overshoot_m: 1.25,
            ..Default::default()
        };
        let rows = vec![
            Row {
                adhesion: "low".into(),
                robot: "left".into(),
                role: "flanking".into(),
                off: m(None),
                on: m(Some(28.5)),
            },
            Row {
                adhesion: "high".into(),
                robot: "centre".into(),
                role: "centre".into(),
                off: m(Some(49.9)),
                on: m(Some(49.8)),
            },
        ];
        let text = csv(&rows);
        let mut lines = text.lines();
        assert_eq!(lines.next(), Some(CSV_HEADER));
        let body: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
        // Two robots x three quantities x slip control off and on.
        assert_eq!(body.len(), 12);
        for f in &body {
            assert_eq!(f.len(), 10, "{f:?}");
            for col in [6, 8] {
                assert!(f[col].is_empty() || f[col].parse::<f64>().is_ok(), "{f:?}");
            }
        }
        let find = |robot: &str, q: &str, c: &str| {
            body.iter()
                .find(|f| f[1] == robot && f[3] == q && f[5] == c)
                .unwrap()
                .clone()
        };
        // Ours never settled; the paper's flanking robots fail there too.
        let f = find("left", "settling_time", "off");
        assert_eq!((f[6], f[7], f[8], f[9]), ("", "never settles", "", "fails"));
        let f = find("left", "settling_time", "on");
        assert_eq!((f[6], f[8]), ("28.5", "22"));
        let f = find("centre", "overshoot", "on");
        assert_eq!((f[4], f[6], f[8]), ("m", "1.25", "5"));
    }
}
