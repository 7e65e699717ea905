//! `terrasim diff`: exit 0 on identical runs, 1 on a seed change, and a
//! tolerance decides at its edge; the attached inputs' differences named.

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;

fn record(name: &str, scenario: &str, extra: &[&str]) -> PathBuf {
    let out = std::env::temp_dir().join(format!("terrasim_diff_{name}"));
    let scenario = common::repo(&format!("scenarios/{scenario}.toml"));
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_terrasim"));
    cmd.args([
        "run",
        scenario.to_str().unwrap(),
        "--no-plots",
        "--set",
        "duration=2",
        "--out",
    ])
    .arg(&out)
    .args(extra);
    let o = cmd.output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    out
}

fn diff(a: &Path, b: &Path, tol: Option<&Path>) -> (i32, String) {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_terrasim"));
    cmd.arg("diff").arg(a).arg(b);
    if let Some(t) = tol {
        cmd.arg("--tolerances").arg(t);
    }
    let o = cmd.output().unwrap();
    (
        o.status.code().unwrap(),
        String::from_utf8_lossy(&o.stdout).into_owned() + &String::from_utf8_lossy(&o.stderr),
    )
}

#[test]
fn identical_runs_agree_and_a_seed_change_does_not() {
    // fig10_on_ekbf: the formation controllers act on the estimates, so the
    // sensor-noise seed moves the physics.
    let a = record("a", "fig10_on_ekbf", &[]);
    let b = record("b", "fig10_on_ekbf", &[]);
    let (rc, text) = diff(&a, &b, None);
    assert_eq!(rc, 0, "{text}");
    assert!(
        text.contains("0 differ") && text.contains("within tolerances"),
        "{text}"
    );
    let c = record("c", "fig10_on_ekbf", &["--seed", "9"]);
    let (rc, text) = diff(&a, &c.join("run.mcap"), None);
    assert_eq!(rc, 1, "{text}");
    assert!(text.contains("metadata terrasim.seed: 1 vs 9"), "{text}");
    assert!(text.contains("NOT within tolerances"), "{text}");
    // A file that is not a recording: exit 2, naming it.
    let junk = std::env::temp_dir().join("terrasim_diff_junk.mcap");
    std::fs::write(&junk, b"not an mcap").unwrap();
    let (rc, text) = diff(&a, &junk, None);
    assert_eq!(rc, 2, "{text}");
    assert!(text.contains("terrasim_diff_junk.mcap"), "{text}");
}

#[test]
fn a_tolerance_decides_at_its_edge() {
    // Two runs a hair apart: one torque cap nudged by one part in 10^4.
    let a = record("edge_a", "fig9_on_robust", &[]);
    let b = record(
        "edge_b",
        "fig9_on_robust",
        &["--set", "formation.max_side_torque=1.2131"],
    );
    let tol = terrasim::study::diff::Tolerances {
        abs: 0.0,
        rel: 0.0,
        rule: vec![],
    };
    let d = terrasim::study::diff::diff(&a, &b, &tol).unwrap();
    let worst = d.fields.iter().map(|f| f.max_abs).fold(0.0, f64::max);
    assert!(worst > 0.0, "the nudge changed nothing");
    let file = std::env::temp_dir().join("terrasim_diff_tol.toml");
    for (scale, want) in [(1.01, 0), (0.99, 1)] {
        std::fs::write(&file, format!("abs = {}\nrel = 0.0\n", worst * scale)).unwrap();
        let (rc, text) = diff(&a, &b, Some(&file));
        assert_eq!(
            rc, want,
            "abs tolerance {scale} x the largest difference {worst}: {text}"
        );
    }
    assert!(
        d.inputs
            .iter()
            .any(|l| l.contains("metadata terrasim.overrides")),
        "{:?}",
        d.inputs
    );
}
