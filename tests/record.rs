//! The MCAP recording read back with the mcap crate, and run reproducibility.

mod common;

use std::collections::BTreeMap;

use terrasim::cli::{self, RunOptions};

fn run_into(dir: &str, seed: Option<u64>) -> (std::path::PathBuf, terrasim::record::RunSummary) {
    let s = common::flat_one_robot(
        "rec",
        "robot_dry",
        "{ mode = \"torque\", torque = [0.4, 0.4, 0.4, 0.4] }",
        2.0,
        1e-3,
        2,
    );
    let out = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join(dir);
    let _ = std::fs::remove_dir_all(&out);
    let summary = cli::run(
        &s,
        &RunOptions {
            out: out.clone(),
            seed,
            mcap: true,
            csv: true,
            progress: false,
            plots: true,
        },
    )
    .unwrap();
    (out, summary)
}

#[test]
fn mcap_channels_schemas_and_counts_match_the_run() {
    let (out, summary) = run_into("record_a", None);
    let bytes = std::fs::read(out.join("run.mcap")).unwrap();
    assert_eq!(bytes.len() as u64, summary.mcap_bytes);
    let mut counts: BTreeMap<String, (String, usize)> = BTreeMap::new();
    let mut last_time = BTreeMap::new();
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        let m = m.unwrap();
        let schema = m
            .channel
            .schema
            .as_ref()
            .map(|s| s.name.clone())
            .unwrap_or_default();
        let e = counts.entry(m.channel.topic.clone()).or_insert((schema, 0));
        e.1 += 1;
        last_time.insert(m.channel.topic.clone(), m.log_time);
    }
    // 2 s at 100 Hz from t = 0: 201 samples per recorded channel; the scene once.
    let wheels = [
        "front_left_wheel",
        "front_right_wheel",
        "rear_left_wheel",
        "rear_right_wheel",
    ];
    let mut want: BTreeMap<String, (String, usize)> = BTreeMap::new();
    want.insert("/tf".into(), ("foxglove.FrameTransforms".into(), 201));
    want.insert("/scene".into(), ("foxglove.SceneUpdate".into(), 1));
    want.insert("/r0/state".into(), ("terrasim.BodyState".into(), 201));
    for w in wheels {
        want.insert(
            format!("/r0/wheel/{w}"),
            ("terrasim.WheelState".into(), 201),
        );
    }
    assert_eq!(counts, want);
    assert_eq!(
        last_time["/tf"], 2_000_000_000,
        "simulation-time stamps in ns"
    );
    // The per-wheel JSON carries the documented fields.
    let m = mcap::MessageStream::new(&bytes)
        .unwrap()
        .map(|m| m.unwrap())
        .find(|m| m.channel.topic == "/r0/wheel/front_left_wheel" && m.log_time == 1_000_000_000)
        .unwrap();
    let v: serde_json::Value = serde_json::from_slice(&m.data).unwrap();
    for k in [
        "slip",
        "slip_angle",
        "fx",
        "fy",
        "fz",
        "sinkage",
        "torque",
        "omega",
        "surface",
    ] {
        assert!(v.get(k).is_some(), "field {k} in {v}");
    }
    assert_eq!(v["surface"], "robot_dry");
    assert!(v["fz"].as_f64().unwrap() > 10.0);
    // CSV: header plus one row per record tick.
    let csv = std::fs::read_to_string(out.join("timeseries.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + 201);
    let js: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(js["robots"][0]["name"], "r0");
    assert!(js["robots"][0]["distance_m"].as_f64().unwrap() > 1.0);
}

#[test]
fn same_scenario_and_seed_give_a_byte_identical_mcap() {
    let (a, _) = run_into("record_b", Some(7));
    let (b, _) = run_into("record_c", Some(7));
    let x = std::fs::read(a.join("run.mcap")).unwrap();
    let y = std::fs::read(b.join("run.mcap")).unwrap();
    assert!(x.len() > 1000);
    assert!(x == y, "MCAP files differ");
}

#[test]
fn estimator_runs_record_estimate_and_truth_on_parallel_channels() {
    // fig8_clay with an estimator: /r0/estimate and /r0/estimate_truth carry
    // the same fields at the same times, and the estimation plots exist.
    let s = terrasim::scenario::Scenario::load(&common::repo("scenarios/fig8_clay.toml")).unwrap();
    let mut s = s.clone();
    s.duration = 1.0;
    let out = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("record_est");
    let _ = std::fs::remove_dir_all(&out);
    cli::run(
        &s,
        &RunOptions {
            out: out.clone(),
            mcap: true,
            plots: true,
            ..Default::default()
        },
    )
    .unwrap();
    let bytes = std::fs::read(out.join("run.mcap")).unwrap();
    let mut est = Vec::new();
    let mut tru = Vec::new();
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        let m = m.unwrap();
        let v: serde_json::Value = match m.channel.topic.as_str() {
            "/r0/estimate" | "/r0/estimate_truth" => serde_json::from_slice(&m.data).unwrap(),
            _ => continue,
        };
        if m.channel.topic == "/r0/estimate" {
            est.push((m.log_time, v));
        } else {
            tru.push((m.log_time, v));
        }
    }
    assert!(
        est.len() > 90 && est.len() == tru.len(),
        "{} vs {}",
        est.len(),
        tru.len()
    );
    for ((ta, a), (tb, b)) in est.iter().zip(&tru) {
        assert_eq!(ta, tb);
        for f in ["u", "v", "r", "slip", "slip_angle", "force", "lateral"] {
            assert!(a.get(f).is_some() && b.get(f).is_some(), "{f}");
        }
    }
    // Late in the second the estimate is close to the truth (the filter
    // started at t = 0 from the first sample).
    let (a, b) = (&est.last().unwrap().1, &tru.last().unwrap().1);
    let du = (a["u"].as_f64().unwrap() - b["u"].as_f64().unwrap()).abs();
    assert!(du < 0.2, "u estimate off by {du}");
    for f in ["estimation_r0.png", "force_slip_r0.svg"] {
        assert!(out.join(f).exists(), "{f}");
    }
}
