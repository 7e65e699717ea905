//! The commands besides `run`, in small fast variants: `bench` (a one-second
//! case), `table3` (the four Fig. 9/10 runs shortened), `compare` (4WD
//! against 2WD on straight_dry).

use super::common;

use std::path::{Path, PathBuf};

use terrasim::scenario::Scenario;
use terrasim::tools::bench::{Case, Setup, run_case};

fn scratch(name: &str) -> PathBuf {
    let d = common::tmp().join(name);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn bench_runs_a_one_second_case_and_reports_honest_figures() {
    let dir = scratch("tools_bench");
    let setup = Setup {
        robot: "4wd",
        recording: true,
        runs: 1,
        seconds: 1.0,
        threads: 1,
    };
    let r = run_case(Case::A, &setup, &common::repo(""), &dir).unwrap();
    assert_eq!(
        (r.case.as_str(), r.robot.as_str(), r.robots, r.threads),
        ("a", "4wd", 1, 1)
    );
    assert!(r.rtf.is_finite() && r.rtf > 0.0, "{r:?}");
    // The peer bench's drive: every wheel tracks 10 rad/s (0.75 m/s at the
    // rim) under a 0.5 N m cap. From rest in 1 s the robot covers more than
    // half of what the target speed allows and never more than all of it:
    // fails if the speed loop tracks the wrong speed or the robot stands.
    assert!(
        (0.375..0.75).contains(&r.distance_mean_m),
        "{} m",
        r.distance_mean_m
    );
    assert!((0.0..=1.0).contains(&r.terrasim_share), "{r:?}");
    assert!(r.terrasim_us_per_wheel > 0.0 && r.rapier_us_per_robot > 0.0);
    // Ten robots on two threads drive exactly as on one.
    let ten = |threads| {
        let s = Setup {
            recording: false,
            threads,
            ..setup
        };
        run_case(Case::E(10), &s, &common::repo(""), &dir).unwrap()
    };
    let (one, two) = (ten(1), ten(2));
    assert_eq!((one.threads, two.threads), (1, 2));
    assert_eq!(one.distance_mean_m.to_bits(), two.distance_mean_m.to_bits());
}

#[test]
fn bench_peer_folder_without_the_script_is_named() {
    let dir = scratch("tools_bench_peer");
    let e = terrasim::tools::bench::mujoco_rtf(&dir, Case::A, "4wd", 1)
        .unwrap_err()
        .to_string();
    assert!(e.contains("--peer") && e.contains("bench_mujoco.py"), "{e}");
    // Case e has no peer counterpart: nothing is run, even without a script.
    assert_eq!(
        terrasim::tools::bench::mujoco_rtf(&dir, Case::E(1000), "4wd", 1).unwrap(),
        None
    );
}

/// Both tunings' Fig. 9/10 scenarios copied into `dir` with absolute
/// paths and each (from, to) of `edits` made (each must apply).
fn table3_copies(dir: &Path, edits: &[(&str, &str)]) {
    std::fs::create_dir_all(dir).unwrap();
    let repo = common::repo("");
    for (stem, _, _) in terrasim::study::table3::SCENARIOS {
        for (_, suffix) in terrasim::study::table3::TUNINGS {
            let n = format!("{stem}{suffix}");
            let mut text = std::fs::read_to_string(common::repo(&format!("scenarios/{n}.toml")))
                .unwrap()
                .replace("\"../", &format!("\"{}/", repo.display()));
            for (from, to) in edits {
                assert!(text.contains(from), "{n}: no {from:?}");
                text = text.replace(from, to);
            }
            std::fs::write(dir.join(format!("{n}.toml")), text).unwrap();
        }
    }
}

#[test]
fn table3_runs_both_tunings_and_their_sweeps_and_tabulates_them_beside_the_paper() {
    // Both tunings' four bundled scenarios, shortened to 20 s (the robots
    // are on their way, none has settled) and with absolute paths, and a
    // sweep of two runs each, so the table's plumbing is exercised in
    // seconds.
    let dir = scratch("tools_table3");
    let scenarios = dir.join("scenarios");
    table3_copies(&scenarios, &[("duration = 60.0", "duration = 20.0")]);
    let spec = terrasim::study::table3::Table3Spec {
        sweep_runs: 2,
        jitter: 0.5,
        threads: 2,
    };
    let out = dir.join("out");
    let runs = terrasim::study::table3::run(&scenarios, &out, &spec, false).unwrap();
    assert_eq!(runs.len(), 2);
    for t in &runs {
        assert_eq!(t.scored.len(), 4);
        for s in &t.scored {
            assert_eq!(s.bundled.robots.len(), 3);
            assert_eq!(s.sweep.len(), 2);
            // Every robot moves out at speed in 20 s (peaks measured 10.8-11.2 m/s).
            for r in s
                .bundled
                .robots
                .iter()
                .chain(s.sweep.iter().flat_map(|m| &m.robots))
            {
                assert!(r.peak_speed_mps > 5.0, "{}: {r:?}", t.label);
            }
        }
    }
    // Each bundled run's outputs (plots included) and each sweep's.
    assert!(out.join("fig9_on").join("summary.json").exists());
    assert!(out.join("fig10_off_robust").join("summary.json").exists());
    assert!(
        out.join("sweep/fig10_on_robust/run_1/summary.json")
            .exists()
    );
    let labels: Vec<&str> = runs.iter().map(|t| t.label.as_str()).collect();
    assert_eq!(labels, ["paper-faithful", "robust"]);
    let cells = terrasim::study::table3::cells(&runs);
    let md = terrasim::study::table3::markdown(&cells, &labels);
    // Two adhesions x two roles x three quantities x off/on.
    assert_eq!(
        md.lines()
            .filter(|l| l.starts_with("| high") || l.starts_with("| low"))
            .count(),
        24
    );
    // The paper's decoded cells stand beside ours (Table III: 32 / 19 s
    // flanking high adhesion, 15.7 / 12.5 m centre low adhesion), and no
    // robot has settled after 20 s: the sweeps say so too.
    assert!(md.contains("| 32 |") && md.contains("| 19 |"), "{md}");
    assert!(md.contains("| 15.7 |") && md.contains("| 12.5 |"), "{md}");
    assert!(md.contains("0/2 settle"), "{md}");
    // The sweeps are judged too: no run settles, so the paper's "fails"
    // (low adhesion, flanking, no slip control) is reproduced by them, and
    // its settling times are not; both runs of that cell are in its band.
    assert!(md.contains("-, 0/2 settle, 2/2 in band ok"), "{md}");
    assert!(md.contains("-, 0/2 settle, 0/2 in band |"), "{md}");
    assert!(md.contains("cells reproduced by the bundled run"), "{md}");
    assert!(md.contains("; by the sweep, "), "{md}");
    assert!(
        md.contains("paper-faithful: ") && md.contains("robust: "),
        "{md}"
    );
    let [mdp, csvp] = terrasim::study::table3::write(&cells, &labels, &out).unwrap();
    assert!(mdp.exists());
    // The figure: a PNG and an SVG with a row per filled cell.
    let plots = terrasim::plot_table3::table3_plot(&cells, &labels, &out).unwrap();
    assert_eq!(plots.len(), 2);
    let svg = std::fs::read_to_string(&plots[1]).unwrap();
    assert!(svg.contains("low centre overshoot on"), "{svg:.300}");
    assert!(std::fs::metadata(&plots[0]).unwrap().len() > 10_000);
    let csv = std::fs::read_to_string(csvp).unwrap();
    // Tidy: the header, then 24 cells x two tunings.
    assert_eq!(csv.lines().count(), 1 + 48, "{csv}");
    assert_eq!(
        csv.lines().next(),
        Some(terrasim::study::table3::CSV_HEADER)
    );
}

#[test]
fn table3_names_a_scenario_without_the_papers_robots() {
    // A formation file from elsewhere: robots not named as Fig. 9's.
    let dir = scratch("tools_table3_roles");
    table3_copies(
        &dir,
        &[
            ("duration = 60.0", "duration = 0.1"),
            ("name = \"centre\"", "name = \"middle\""),
        ],
    );
    let spec = terrasim::study::table3::Table3Spec {
        sweep_runs: 0,
        jitter: 0.0,
        threads: 1,
    };
    let e = terrasim::study::table3::run(&dir, &dir.join("out"), &spec, false)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("fig9_off.toml") && e.contains("\"centre\"") && e.contains("middle"),
        "{e}"
    );
    // A tuning's file missing: named, and found before any run.
    std::fs::remove_file(dir.join("fig10_on_robust.toml")).unwrap();
    let out = dir.join("out_missing");
    let e = terrasim::study::table3::run(&dir, &out, &spec, false)
        .unwrap_err()
        .to_string();
    assert!(e.contains("fig10_on_robust.toml"), "{e}");
    assert!(
        !out.join("fig9_off").exists(),
        "ran before checking every file"
    );
}

#[test]
fn compare_runs_each_urdf_and_tables_and_plots_them() {
    let dir = scratch("tools_compare");
    let mut s = Scenario::load(&common::repo("scenarios/straight_dry.toml")).unwrap();
    s.duration = 3.0;
    // straight_dry drives four wheels; give the 2WD its two.
    let urdfs = [common::repo("robot.urdf"), common::repo("robot_2wd.urdf")];
    let four = terrasim::study::compare::run(&s, &urdfs[..1], &dir).unwrap();
    assert_eq!(four.len(), 1);
    assert_eq!(four[0].label, "robot");
    let d4 = four[0].summary.robots[0].distance_m;
    let text = std::fs::read_to_string(common::repo("scenarios/straight_dry.toml"))
        .unwrap()
        .replace("torque = [0.3, 0.3, 0.3, 0.3]", "torque = [0.3, 0.3]");
    let mut s2 = Scenario::parse(&text, &common::repo("scenarios/straight_dry.toml")).unwrap();
    s2.duration = 3.0;
    let both = terrasim::study::compare::run(&s2, &urdfs[1..], &dir).unwrap();
    let d2 = both[0].summary.robots[0].distance_m;
    // Half the driven wheels at the same per-wheel torque: about half the
    // thrust on the same 10 kg, so clearly less distance in 3 s (fails if
    // the variant's URDF is ignored and the 4WD runs twice).
    assert!(d2 < 0.8 * d4 && d2 > 0.2 * d4, "2WD {d2} m vs 4WD {d4} m");
    let all: Vec<_> = four.into_iter().chain(both).collect();
    let (header, rows) = terrasim::study::compare::table(&all);
    // Robot, metric, then one column per variant.
    assert_eq!(header[2..], ["robot", "robot_2wd"], "{header:?}");
    let dist = rows
        .iter()
        .find(|r| r[1].contains("distance"))
        .unwrap_or_else(|| panic!("{rows:?}"));
    assert_eq!(dist[2], format!("{d4:.1}"), "{dist:?}");
    let files = terrasim::study::compare::plot(&all, "straight_dry", &dir).unwrap();
    assert!(!files.is_empty());
    for f in files {
        assert!(
            std::fs::metadata(&f).unwrap().len() > 1000,
            "{}",
            f.display()
        );
    }
}
