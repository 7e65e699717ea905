//! Files from someone else can never hang or exhaust terrasim: study sizes
//! checked before they are expanded, override paths of bounded depth,
//! special files where results, goldens and manifests are read, patterns
//! matched in linear time, and every value echoed back cut short with its
//! control characters escaped. Each refusal names the file, the field or
//! the variable.

mod common;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn sandbox(name: &str) -> PathBuf {
    common::sandbox("bounded", name)
}

fn terrasim(cwd: &Path, args: &[&str]) -> Output {
    common::terrasim_in(cwd, args, &[])
}

use common::refused;

fn mkfifo(p: &Path) {
    let st = Command::new("mkfifo").arg(p).status().unwrap();
    assert!(st.success());
}

fn study_file(dir: &Path, body: &str) -> PathBuf {
    common::study_file(dir, "big", body)
}

#[test]
fn studies_too_large_for_memory_are_refused_before_they_are_expanded() {
    let d = sandbox("study_size");
    let values: Vec<String> = (0..1000)
        .map(|k| format!("{}", 0.1 + k as f64 * 1e-4))
        .collect();
    let grid = format!(
        "[[parameter]]\npath = \"formation.slip_pid.kp\"\nvalues = [{0}]\n\
         [[parameter]]\npath = \"formation.slip_pid.ki\"\nvalues = [{0}]\n\
         [[parameter]]\npath = \"formation.slip_pid.kd\"\nvalues = [{0}]\n",
        values.join(", ")
    );
    for (body, words) in [
        (
            grid.as_str(),
            &["study.toml", "1000000000 runs", "memory budget"][..],
        ),
        (
            "replicates = 1000000000\n",
            &["study.toml", "replicates", "memory budget"],
        ),
        (
            "[[parameter]]\npath = \"formation.slip_pid.kp\"\nrange = [0.1, 1.0]\n\
             [sampling]\nmethod = \"random\"\nsamples = 1000000000\n",
            &["study.toml", "sampling.samples", "memory budget"],
        ),
    ] {
        study_file(&d, body);
        refused(&terrasim(&d, &["plan", "study.toml", "--out", "s"]), words);
        assert!(!d.join("s").exists(), "a manifest was written");
    }
}

#[test]
fn override_paths_are_of_bounded_depth() {
    let d = sandbox("set_depth");
    let deep = format!("terrain.{}y=1", "x.".repeat(10_000));
    let scenario = common::repo("scenarios/straight_dry.toml");
    let e = refused(
        &terrasim(&d, &["check", scenario.to_str().unwrap(), "--set", &deep]),
        &["at most 32 steps"],
    );
    assert!(
        e.len() < 2_000,
        "the path was echoed in full: {} bytes",
        e.len()
    );
    // A huge value is echoed cut short, in an error and in a result.
    let value = "y".repeat(10 << 20);
    let o = terrasim::scenario::Override::parse(&format!("dt=\"{value}\"")).unwrap();
    let e = terrasim::scenario::Scenario::load_with(&scenario, &[o])
        .unwrap_err()
        .to_string();
    assert!(e.contains("dt"), "{e}");
    assert!(e.len() < 10_000, "a 10 MB value echoed: {} bytes", e.len());
}

#[test]
fn special_files_where_results_goldens_and_manifests_go_never_block() {
    let d = sandbox("fifos");
    study_file(&d, "replicates = 2\n");
    let o = terrasim(&d, &["plan", "study.toml", "--out", "s"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    // A FIFO as run 0's result: the batch does not block reading it; the
    // run is done and its result replaces the FIFO (renamed over it).
    std::fs::create_dir_all(d.join("s/runs/000000")).unwrap();
    mkfifo(&d.join("s/runs/000000/result.json"));
    let o = terrasim(&d, &["run", "s/manifest.json"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(
        std::fs::metadata(d.join("s/runs/000000/result.json"))
            .unwrap()
            .is_file()
    );
    // A FIFO as run 1's result when merging: reported as unreadable, not
    // as missing, and the merge fails.
    std::fs::remove_file(d.join("s/runs/000001/result.json")).unwrap();
    mkfifo(&d.join("s/runs/000001/result.json"));
    let o = terrasim(&d, &["merge", "s"]);
    assert!(!o.status.success());
    let report = String::from_utf8_lossy(&o.stdout);
    assert!(
        report.contains("Run 1: unreadable result") && report.contains("not a regular file"),
        "{report}"
    );
    // A FIFO as a golden.
    std::fs::create_dir_all(d.join("golden")).unwrap();
    mkfifo(&d.join("golden/g.json"));
    std::fs::write(
        d.join("suite.toml"),
        format!(
            "golden = \"golden\"\n[[case]]\nscenario = {:?}\nname = \"g\"\nset = [\"duration=0.05\"]\n",
            common::repo("scenarios/straight_dry.toml").display()
        ),
    )
    .unwrap();
    let o = terrasim(&d, &["regress", "suite.toml"]);
    assert!(!o.status.success());
    let all = String::from_utf8_lossy(&o.stdout).into_owned() + &String::from_utf8_lossy(&o.stderr);
    assert!(
        all.contains("g.json") && all.contains("not a regular file"),
        "{all}"
    );
    // A FIFO as the manifest, or as the study.
    mkfifo(&d.join("fifo.json"));
    refused(
        &terrasim(&d, &["run", "fifo.json"]),
        &["fifo.json", "not a regular file"],
    );
    mkfifo(&d.join("fifo.toml"));
    refused(&terrasim(&d, &["plan", "fifo.toml"]), &["fifo.toml"]);
}

#[test]
fn manifests_with_a_repeated_run_index_are_refused() {
    let d = sandbox("manifest_index");
    study_file(&d, "replicates = 3\n");
    let o = terrasim(&d, &["plan", "study.toml", "--out", "s"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let path = d.join("s/manifest.json");
    let mut m: serde_json::Value = serde_json::from_slice(&std::fs::read(&path).unwrap()).unwrap();
    m["runs"][2]["index"] = serde_json::json!(1);
    std::fs::write(&path, serde_json::to_string(&m).unwrap()).unwrap();
    refused(
        &terrasim(&d, &["run", "s/manifest.json"]),
        &["manifest.json", "runs[2].index", "expected 2"],
    );
}

#[test]
fn diff_tolerances_that_pass_or_fail_everything_are_refused() {
    let d = sandbox("tolerances");
    let rec = d.join("a");
    let o = terrasim(
        &common::repo(""),
        &[
            "run",
            "scenarios/straight_dry.toml",
            "--set",
            "duration=0.2",
            "--no-plots",
            "--out",
            rec.to_str().unwrap(),
        ],
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let mcap = rec.join("run.mcap");
    let m = mcap.to_str().unwrap();
    for (body, field) in [
        ("abs = nan\n", "abs"),
        ("rel = -1.0\n", "rel"),
        (
            "[[rule]]\nmatch = \"*\"\nabs = inf\nrel = 0.0\n",
            "rule[0].abs",
        ),
    ] {
        std::fs::write(d.join("tol.toml"), body).unwrap();
        let o = terrasim(&d, &["diff", m, m, "--tolerances", "tol.toml"]);
        assert_eq!(
            o.status.code(),
            Some(2),
            "{}",
            String::from_utf8_lossy(&o.stdout)
        );
        let e = String::from_utf8_lossy(&o.stderr);
        assert!(e.contains("tol.toml") && e.contains(field), "{e}");
    }
    // A pattern that backtracks exponentially in a naive matcher, over
    // every field of a real recording: answered (within tolerances).
    std::fs::write(
        d.join("tol.toml"),
        format!(
            "[[rule]]\nmatch = \"{}Q\"\nabs = 0.0\nrel = 0.0\n",
            "*".repeat(16)
        ),
    )
    .unwrap();
    let o = terrasim(&d, &["diff", m, m, "--tolerances", "tol.toml"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

#[test]
fn diff_shows_a_stranger_s_metadata_cut_short_and_escaped() {
    let d = sandbox("diff_meta");
    let write = |name: &str, value: &str| {
        let mut buf = std::io::Cursor::new(Vec::new());
        {
            let mut w = mcap::Writer::new(&mut buf).unwrap();
            w.write_metadata(&mcap::records::Metadata {
                name: "terrasim".into(),
                metadata: [("note".to_string(), value.to_string())].into(),
            })
            .unwrap();
            w.finish().unwrap();
        }
        std::fs::write(d.join(name), buf.into_inner()).unwrap();
    };
    write(
        "a.mcap",
        &format!("\x1b]0;owned\x07\x1b[2J{}", "z".repeat(4 << 20)),
    );
    write("b.mcap", "plain");
    let o = terrasim(&d, &["diff", "a.mcap", "b.mcap"]);
    assert_ne!(o.status.code(), Some(101));
    let shown = String::from_utf8_lossy(&o.stdout);
    assert!(shown.contains("metadata terrasim.note"), "{shown}");
    assert!(
        !shown.contains('\x1b') && !shown.contains('\x07'),
        "escapes reached the terminal"
    );
    assert!(
        shown.len() < 10_000,
        "a 4 MB value printed: {} bytes",
        shown.len()
    );
}

#[test]
fn scheduler_variables_out_of_range_are_named() {
    let d = sandbox("slurm");
    study_file(&d, "replicates = 3\n");
    let o = terrasim(&d, &["plan", "study.toml", "--out", "s"]);
    assert!(o.status.success());
    for (id, count) in [("99999", "3"), ("0", "0")] {
        let o = Command::new(env!("CARGO_BIN_EXE_terrasim"))
            .current_dir(&d)
            .env("SLURM_ARRAY_TASK_ID", id)
            .env("SLURM_ARRAY_TASK_COUNT", count)
            .args(["run", "s/manifest.json"])
            .output()
            .unwrap();
        refused(&o, &["SLURM_ARRAY_TASK_ID", "SLURM_ARRAY_TASK_COUNT", id]);
    }
}
