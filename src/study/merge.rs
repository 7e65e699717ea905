//! Joining a study's results, from one folder or from every shard's: one
//! tidy CSV (a row per run: index, seed, the varied parameters, status and
//! every metric column) and a short report (counts, what is missing,
//! failed or made from other inputs, and the report metrics' mean and
//! spread per parameter combination over seeds and jitter).

use std::collections::BTreeMap;
use std::path::PathBuf;

use super::batch::{RunResult, result_path};
use super::manifest::Manifest;

/// A merged study.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Merged {
    /// The tidy CSV.
    pub csv: String,
    /// The report (Markdown).
    pub report: String,
    /// Runs with no result in any folder.
    pub missing: Vec<usize>,
    /// Runs that diverged or failed.
    pub not_ok: Vec<usize>,
    /// Runs whose only results were made from other inputs.
    pub mismatched: Vec<usize>,
    /// Runs with no good result whose result file could not be read or
    /// parsed: (index, the file and why).
    pub corrupt: Vec<(usize, String)>,
    /// Per varied parameter: (its path, one panel per report metric: the
    /// metric's mean, min and max over all runs at each value of the
    /// parameter, i.e. spread over seeds and the other parameters).
    pub figures: Vec<(String, Vec<Panel>)>,
}

/// One plot panel: (title, x label, y label, curves).
pub type Panel = (String, String, String, Vec<crate::plot::Curve>);

fn number(v: Option<f64>) -> String {
    v.map_or(String::new(), |x| format!("{x}"))
}

/// The report's metric columns: those starting with one of the manifest's
/// `metrics` prefixes, or by default each robot's distance and energy and
/// the formation error and estimator errors where present.
fn report_columns(m: &Manifest, all: &[String]) -> Vec<String> {
    all.iter()
        .filter(|c| {
            if m.metrics.is_empty() {
                c.ends_with(".distance_m")
                    || c.ends_with(".energy_j")
                    || c.as_str() == "formation.formation_error_m"
                    || c.ends_with(".u_rms")
            } else {
                m.metrics.iter().any(|p| c.starts_with(p.as_str()))
            }
        })
        .cloned()
        .collect()
}

/// Merge the results in `dirs` (study output folders: the local one or
/// each shard's) against the manifest.
pub fn merge(m: &Manifest, dirs: &[PathBuf]) -> Merged {
    let mut results: Vec<Option<RunResult>> = vec![None; m.runs.len()];
    let mut out = Merged::default();
    for (i, slot) in results.iter_mut().enumerate() {
        let mut other_inputs = false;
        let mut corrupt = None;
        for d in dirs {
            let path = result_path(d, i);
            let text = match crate::input::read_text(&path, "run result") {
                Ok(text) => text,
                Err(crate::input::ReadError::Io { source, .. })
                    if source.kind() == std::io::ErrorKind::NotFound =>
                {
                    continue;
                }
                Err(e) => {
                    corrupt = Some(e.to_string());
                    continue;
                }
            };
            match serde_json::from_str::<RunResult>(&text) {
                Ok(r) if r.index == i && r.inputs_hash == m.inputs_hash => {
                    *slot = Some(r);
                    break;
                }
                Ok(_) => other_inputs = true,
                Err(e) => corrupt = Some(format!("{}: not a run result ({e})", path.display())),
            }
        }
        match slot {
            None if corrupt.is_some() => out.corrupt.push((i, corrupt.expect("some"))),
            None if other_inputs => out.mismatched.push(i),
            None => out.missing.push(i),
            Some(r) if r.status != "ok" => out.not_ok.push(i),
            Some(_) => {}
        }
    }
    // Metric columns: the union, in first-seen order.
    let mut cols: Vec<String> = Vec::new();
    for r in results.iter().flatten() {
        for (name, _) in &r.metrics {
            if !cols.contains(name) {
                cols.push(name.clone());
            }
        }
    }
    let params: Vec<&String> = m.varied.iter().filter(|p| p.as_str() != "seed").collect();
    let mut csv = String::from("index,seed");
    for p in &params {
        csv += ",";
        csv += &crate::record::csv_field(p);
    }
    csv += ",status";
    for c in &cols {
        csv += ",";
        csv += &crate::record::csv_field(c);
    }
    csv += "\n";
    for (i, r) in results.iter().enumerate() {
        let Some(r) = r else { continue };
        let run = &m.runs[i];
        csv += &format!("{i},{}", run.seed);
        for p in &params {
            csv += ",";
            csv += &crate::record::csv_field(run.params.get(*p).map_or("", String::as_str));
        }
        csv += ",";
        csv += &r.status;
        let values: BTreeMap<&str, Option<f64>> =
            r.metrics.iter().map(|(k, v)| (k.as_str(), *v)).collect();
        for c in &cols {
            csv += ",";
            csv += &number(values.get(c.as_str()).copied().flatten());
        }
        csv += "\n";
    }
    out.csv = csv;
    let shown = report_columns(m, &cols);
    out.report = report(m, &results, &params, &shown, &out);
    out.figures = figures(m, &results, &params, &shown);
    if !out.figures.is_empty() {
        out.report += "\nFigures (mean, min and max of each metric over the runs at each value):\n";
        for (k, (p, _)) in out.figures.iter().enumerate() {
            out.report += &format!("- `study_param{k}.png`: against `{p}`\n");
        }
    }
    out
}

/// The figures of [`Merged::figures`]. A parameter whose values are not all
/// numbers is plotted against the index of its value (the x label lists
/// them).
fn figures(
    m: &Manifest,
    results: &[Option<RunResult>],
    params: &[&String],
    cols: &[String],
) -> Vec<(String, Vec<Panel>)> {
    let mut out = Vec::new();
    for p in params {
        let mut values: Vec<String> = Vec::new();
        for r in results.iter().flatten() {
            let v = m.runs[r.index].params.get(*p).cloned().unwrap_or_default();
            if !values.contains(&v) {
                values.push(v);
            }
        }
        let numeric: Option<Vec<f64>> = values.iter().map(|v| v.parse::<f64>().ok()).collect();
        let x_of = |v: &str| -> f64 {
            match &numeric {
                Some(xs) => xs[values.iter().position(|w| w == v).expect("listed")],
                None => values.iter().position(|w| w == v).expect("listed") as f64,
            }
        };
        let x_label = match &numeric {
            Some(_) => (*p).clone(),
            None => format!(
                "{p}: {}",
                values
                    .iter()
                    .enumerate()
                    .map(|(i, v)| format!("{i} = {v}"))
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
        };
        let mut panels = Vec::new();
        for c in cols {
            let mut by_x: BTreeMap<u64, (f64, Vec<f64>)> = BTreeMap::new();
            for r in results.iter().flatten() {
                let v = m.runs[r.index].params.get(*p).cloned().unwrap_or_default();
                let Some(y) = r.metrics.iter().find(|(k, _)| k == c).and_then(|(_, y)| *y) else {
                    continue;
                };
                let x = x_of(&v);
                by_x.entry(x.to_bits()).or_insert((x, vec![])).1.push(y);
            }
            let mut pts: Vec<(f64, Vec<f64>)> = by_x.into_values().collect();
            pts.sort_by(|a, b| a.0.total_cmp(&b.0));
            let curve = |name: &str, f: &dyn Fn(&[f64]) -> f64| {
                crate::plot::Curve::new(name, pts.iter().map(|(x, ys)| (*x, f(ys))).collect())
            };
            panels.push((
                c.clone(),
                x_label.clone(),
                c.clone(),
                vec![
                    curve("mean", &|ys| ys.iter().sum::<f64>() / ys.len() as f64),
                    curve("min", &|ys| {
                        ys.iter().copied().fold(f64::INFINITY, f64::min)
                    }),
                    curve("max", &|ys| {
                        ys.iter().copied().fold(f64::NEG_INFINITY, f64::max)
                    }),
                ],
            ));
        }
        if !panels.is_empty() {
            out.push(((*p).clone(), panels));
        }
    }
    out
}

fn report(
    m: &Manifest,
    results: &[Option<RunResult>],
    params: &[&String],
    cols: &[String],
    merged: &Merged,
) -> String {
    let done = results.iter().flatten().count();
    let mut s = format!(
        "# Study `{}`\n\n{} runs planned, {} with results ({} ok); inputs hash {} (terrasim {}).\n\n",
        m.study,
        m.runs.len(),
        done,
        done - merged.not_ok.len(),
        m.inputs_hash,
        m.terrasim
    );
    let list = |v: &[usize]| {
        v.iter()
            .map(usize::to_string)
            .collect::<Vec<_>>()
            .join(", ")
    };
    for (what, v) in [
        ("Missing (no result in any folder)", &merged.missing),
        ("Diverged or failed", &merged.not_ok),
        (
            "Made from other inputs (plan again or rerun)",
            &merged.mismatched,
        ),
    ] {
        if !v.is_empty() {
            s += &format!("{what}: runs {}.\n\n", list(v));
        }
    }
    for (i, why) in &merged.corrupt {
        s += &format!(
            "Run {i}: unreadable result ({}).\n\n",
            crate::echo::shown(why)
        );
    }
    // Group runs by their parameter values (seeds and jitter pooled).
    let mut groups: BTreeMap<Vec<String>, Vec<&RunResult>> = BTreeMap::new();
    let mut order: Vec<Vec<String>> = Vec::new();
    for r in results.iter().flatten() {
        let key: Vec<String> = params
            .iter()
            .map(|p| m.runs[r.index].params.get(*p).cloned().unwrap_or_default())
            .collect();
        if !groups.contains_key(&key) {
            order.push(key.clone());
        }
        groups.entry(key).or_default().push(r);
    }
    s += "| ";
    for p in params {
        s += &format!("`{p}` | ");
    }
    s += "runs |";
    for c in cols {
        s += &format!(" `{c}` mean ± sd |");
    }
    s += "\n|";
    for _ in 0..params.len() + 1 + cols.len() {
        s += "---|";
    }
    s += "\n";
    for key in &order {
        let rs = &groups[key];
        s += "| ";
        for v in key {
            s += &format!("{v} | ");
        }
        s += &format!("{} |", rs.len());
        for c in cols {
            let xs: Vec<f64> = rs
                .iter()
                .filter_map(|r| r.metrics.iter().find(|(k, _)| k == c).and_then(|(_, v)| *v))
                .collect();
            s += &match xs.len() {
                0 => " – |".to_string(),
                n => {
                    let mean = xs.iter().sum::<f64>() / n as f64;
                    let var =
                        xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n.max(2) - 1) as f64;
                    format!(" {mean:.4} ± {:.4} |", var.sqrt())
                }
            };
        }
        s += "\n";
    }
    s
}
