//! `terrasim compare`: the same scenario run once per robot variant (every
//! robot of the scenario gets the variant's URDF), scored side by side, with
//! one combined plot of all variants' paths and speeds.

use std::path::{Path, PathBuf};

use crate::metrics::{History, RunSummary};
use crate::run::{RunError, RunOptions};
use crate::scenario::Scenario;

/// One variant's run.
#[derive(Clone, Debug)]
pub struct Variant {
    /// Label (the URDF's file stem).
    pub label: String,
    /// The URDF used.
    pub urdf: PathBuf,
    /// The run's summary (with formation metrics if the scenario has a `[formation]`).
    pub summary: RunSummary,
    /// The run's history (for the combined plot).
    pub history: History,
}

/// Run `scenario` once per URDF in `urdfs`, each into `out/LABEL/`.
pub fn run(scenario: &Scenario, urdfs: &[PathBuf], out: &Path) -> Result<Vec<Variant>, RunError> {
    let mut variants = Vec::new();
    for u in urdfs {
        let urdf = std::fs::canonicalize(u).map_err(|source| RunError::Io {
            file: u.clone(),
            source,
        })?;
        let label = u
            .file_stem()
            .map_or("robot".into(), |s| s.to_string_lossy().into_owned());
        let mut s = scenario.clone();
        for r in &mut s.robot {
            r.urdf = urdf.clone();
        }
        let opts = RunOptions {
            out: out.join(&label),
            mcap: true,
            plots: true,
            progress: true,
            ..Default::default()
        };
        // A variant that diverges is reported in the table, not fatal.
        let (summary, history, _) = crate::run::run_with_history(&s, &opts)?;
        variants.push(Variant {
            label,
            urdf,
            summary,
            history,
        });
    }
    Ok(variants)
}

/// Rows (robot, metric) by columns (variant), as text cells.
pub fn table(variants: &[Variant]) -> (Vec<String>, Vec<Vec<String>>) {
    let mut header = vec!["robot".to_string(), "metric".to_string()];
    header.extend(variants.iter().map(|v| v.label.clone()));
    let Some(first) = variants.first() else {
        return (header, vec![]);
    };
    let mut rows = Vec::new();
    for (k, r) in first.summary.robots.iter().enumerate() {
        let mut metric = |name: &str, f: &dyn Fn(&RunSummary) -> Option<String>| {
            let mut row = vec![r.name.clone(), name.to_string()];
            row.extend(
                variants
                    .iter()
                    .map(|v| f(&v.summary).unwrap_or_else(|| "-".into())),
            );
            rows.push(row);
        };
        let fm = |s: &RunSummary| s.formation.as_ref().and_then(|m| m.robots.get(k).cloned());
        metric("distance (m)", &|s| {
            s.robots.get(k).map(|x| format!("{:.1}", x.distance_m))
        });
        metric("peak speed (m/s)", &|s| {
            s.robots.get(k).map(|x| format!("{:.2}", x.peak_speed_mps))
        });
        metric("energy (J)", &|s| {
            s.robots.get(k).map(|x| format!("{:.0}", x.energy_j))
        });
        metric("max |pivot| (deg)", &|s| {
            s.robots
                .get(k)
                .map(|x| format!("{:.1}", x.max_abs_pivot_deg))
        });
        metric("final position (m)", &|s| {
            s.robots.get(k).map(|x| {
                format!(
                    "({:.1}, {:.1})",
                    x.final_position_m[0], x.final_position_m[1]
                )
            })
        });
        if first.summary.formation.is_some() {
            metric("settling (s)", &|s| {
                fm(s).map(|x| x.settling_s.map_or("never".into(), |t| format!("{t:.1}")))
            });
            metric("overshoot (m)", &|s| {
                fm(s).map(|x| format!("{:.2}", x.overshoot_m))
            });
            metric("final h (m)", &|s| {
                fm(s).map(|x| format!("{:.2}", x.final_h_m))
            });
        }
    }
    if first.summary.formation.is_some() {
        let mut row = vec!["all".to_string(), "formation error (m)".to_string()];
        row.extend(variants.iter().map(|v| {
            v.summary
                .formation
                .as_ref()
                .map_or("-".into(), |m| format!("{:.2}", m.formation_error_m))
        }));
        rows.push(row);
    }
    let mut row = vec!["all".to_string(), "stopped early".to_string()];
    row.extend(
        variants
            .iter()
            .map(|v| v.summary.diverged.clone().unwrap_or_else(|| "no".into())),
    );
    rows.push(row);
    (header, rows)
}

/// The table as aligned text.
pub fn describe(variants: &[Variant]) -> String {
    let (header, rows) = table(variants);
    let widths: Vec<usize> = (0..header.len())
        .map(|c| {
            rows.iter()
                .map(|r| r[c].len())
                .chain([header[c].len()])
                .max()
                .unwrap_or(0)
        })
        .collect();
    let line = |cells: &[String]| {
        cells
            .iter()
            .zip(&widths)
            .map(|(c, w)| format!("{c:<w$}"))
            .collect::<Vec<_>>()
            .join("  ")
            .trim_end()
            .to_string()
            + "\n"
    };
    let mut s = line(&header);
    for r in &rows {
        s += &line(r);
    }
    s
}

/// The combined plot: every variant's robots in one history, named
/// "ROBOT (VARIANT)"; drawn as `compare_trajectory` and `compare_timeseries`.
pub fn plot(variants: &[Variant], title: &str, out: &Path) -> Result<Vec<PathBuf>, RunError> {
    let mut h = History::default();
    for v in variants {
        if v.history.t.len() > h.t.len() {
            h.t = v.history.t.clone();
        }
        for r in &v.history.robots {
            let mut r = r.clone();
            r.name = format!("{} ({})", r.name, v.label);
            h.robots.push(r);
        }
    }
    std::fs::create_dir_all(out).map_err(|source| RunError::Io {
        file: out.to_path_buf(),
        source,
    })?;
    Ok(crate::plot::run_plots_named(
        &h,
        &format!("{title}: variants"),
        out,
        "compare_",
    )?)
}
