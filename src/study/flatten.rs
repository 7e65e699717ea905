//! A run's summary as flat metric columns: `r0.distance_m`,
//! `formation.r1.settling_s`, `estimation.r0.u_rms`, `warnings`,
//! `diverged`. Everything numeric in summary.json except what is not
//! reproducible (wall time, real-time factor, MCAP size) or not a result.

use crate::metrics::RunSummary;

/// One metric column's name and value (None: undefined, e.g. never settled).
pub type Column = (String, Option<f64>);

/// Fields of summary.json that are not per-run results.
const SKIP: [&str; 10] = [
    "scenario",
    "seed",
    "overrides",
    "wall_s",
    "realtime_factor",
    "mcap_bytes",
    "stable_step_element",
    "interrupted",
    "physics_substeps",
    "stable_step_s",
];

fn walk(prefix: &str, v: &serde_json::Value, out: &mut Vec<Column>) {
    let key = |k: &str| {
        if prefix.is_empty() {
            k.to_string()
        } else {
            format!("{prefix}.{k}")
        }
    };
    match v {
        serde_json::Value::Number(n) => out.push((prefix.to_string(), n.as_f64())),
        serde_json::Value::Bool(b) => out.push((prefix.to_string(), Some(f64::from(u8::from(*b))))),
        serde_json::Value::Null => out.push((prefix.to_string(), None)),
        serde_json::Value::Object(m) => {
            for (k, x) in m {
                if k != "name" {
                    walk(&key(k), x, out);
                }
            }
        }
        serde_json::Value::Array(a) => {
            for (i, x) in a.iter().enumerate() {
                // Lists of named entries (robots) are keyed by name.
                let name = x.get("name").and_then(|n| n.as_str());
                let k = match name {
                    Some(n) => key(n),
                    None => format!("{prefix}[{i}]"),
                };
                walk(&k, x, out);
            }
        }
        serde_json::Value::String(_) => {}
    }
}

/// The metric columns of a run (keys in alphabetical order at each level).
pub fn columns(s: &RunSummary) -> Vec<Column> {
    let v = serde_json::to_value(s).expect("a summary is JSON");
    let mut out = Vec::new();
    let serde_json::Value::Object(m) = v else {
        return out;
    };
    for (k, x) in &m {
        match k.as_str() {
            k if SKIP.contains(&k) => {}
            "diverged" => out.push(("diverged".into(), Some(f64::from(u8::from(!x.is_null()))))),
            "warnings" => out.push((
                "warnings".into(),
                Some(x.as_array().map_or(0, Vec::len) as f64),
            )),
            // Robots are keyed by name at the top: `r0.distance_m`.
            "robots" => walk("", x, &mut out),
            // A section the run does not have (no [formation]).
            _ if x.is_null() => {}
            _ => walk(k, x, &mut out),
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::metrics::RobotSummary;

    #[test]
    fn robots_are_keyed_by_name_and_wall_time_is_left_out() {
        let s = RunSummary {
            scenario: "x".into(),
            simulated_s: 2.0,
            wall_s: 9.0,
            diverged: Some("boom".into()),
            robots: vec![RobotSummary {
                name: "r0".into(),
                distance_m: 3.5,
                final_position_m: [1.0, 2.0, 3.0],
                ..Default::default()
            }],
            ..Default::default()
        };
        let c = columns(&s);
        let get = |k: &str| c.iter().find(|(n, _)| n == k).map(|(_, v)| *v);
        assert_eq!(get("simulated_s"), Some(Some(2.0)));
        assert_eq!(get("diverged"), Some(Some(1.0)));
        assert_eq!(get("r0.distance_m"), Some(Some(3.5)));
        assert_eq!(get("r0.final_position_m[2]"), Some(Some(3.0)));
        assert_eq!(get("wall_s"), None);
        assert_eq!(get("formation"), None, "absent sections make no column");
    }
}
