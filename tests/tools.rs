//! The commands besides `run`, in small fast variants: `bench` (a one-second
//! case), `table3` (the four Fig. 9/10 runs shortened), `compare` (4WD
//! against 2WD on straight_dry).

mod common;

use std::path::{Path, PathBuf};

use terrasim::scenario::Scenario;
use terrasim::tools::bench::{Case, Setup, run_case};

fn scratch(name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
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

#[test]
fn table3_runs_the_four_scenarios_and_tabulates_them_beside_the_paper() {
    // The four bundled scenarios, shortened to 20 s (the robots are on
    // their way, none has settled) and with absolute paths, so the table's
    // plumbing is exercised in a few seconds.
    let dir = scratch("tools_table3");
    let scenarios = dir.join("scenarios");
    std::fs::create_dir_all(&scenarios).unwrap();
    let repo = common::repo("");
    for n in ["fig9_off", "fig9_on", "fig10_off", "fig10_on"] {
        let text = std::fs::read_to_string(common::repo(&format!("scenarios/{n}.toml")))
            .unwrap()
            .replace("\"../", &format!("\"{}/", repo.display()))
            .replace("duration = 60.0", "duration = 20.0");
        assert!(
            text.contains("duration = 20.0"),
            "{n}: duration not replaced"
        );
        std::fs::write(scenarios.join(format!("{n}.toml")), text).unwrap();
    }
    let rows = terrasim::study::table3::run(&scenarios, &dir.join("out"), false).unwrap();
    // Two adhesions x three robots, flanking and centre roles.
    assert_eq!(rows.len(), 6);
    let roles: Vec<_> = rows
        .iter()
        .map(|r| (r.adhesion.as_str(), r.role.as_str()))
        .collect();
    assert_eq!(roles.iter().filter(|r| r.0 == "high").count(), 3);
    assert_eq!(roles.iter().filter(|r| r.1 == "centre").count(), 2);
    // Every robot moves out at speed in 20 s (peaks measured 10.8-11.0 m/s).
    for r in &rows {
        assert!(
            r.off.peak_speed_mps > 5.0 && r.on.peak_speed_mps > 5.0,
            "{r:?}"
        );
    }
    let md = terrasim::study::table3::markdown(&rows);
    assert_eq!(
        md.lines()
            .filter(|l| l.starts_with("| high") || l.starts_with("| low"))
            .count(),
        6
    );
    // The paper's decoded cells stand beside ours (Table III: 32 / 19 s
    // flanking high adhesion, 15.7 / 12.5 m centre low adhesion).
    assert!(md.contains("| 32 |") && md.contains("| 19 |"), "{md}");
    assert!(md.contains("| 15.7 |") && md.contains("| 12.5 |"), "{md}");
    let [mdp, csvp] = terrasim::study::table3::write(&rows, &dir.join("out")).unwrap();
    assert!(mdp.exists());
    let csv = std::fs::read_to_string(csvp).unwrap();
    // Tidy: the header, then six robots x three quantities x off/on.
    assert_eq!(csv.lines().count(), 1 + 36, "{csv}");
    assert_eq!(
        csv.lines().next(),
        Some(terrasim::study::table3::CSV_HEADER)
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
