//! `--set PATH=VALUE`: an overridden scenario is the scenario a file saying
//! the same would give, and a bad override says which one, where and what
//! the valid keys or indices are.

mod common;

use terrasim::scenario::{DriveSpec, Override, Scenario};

fn sets(list: &[&str]) -> Vec<Override> {
    list.iter().map(|s| Override::parse(s).unwrap()).collect()
}

fn load(name: &str, list: &[&str]) -> Result<Scenario, String> {
    Scenario::load_with(
        &common::repo(&format!("scenarios/{name}.toml")),
        &sets(list),
    )
    .map_err(|e| e.to_string())
}

/// The bundled file with `from` replaced by `to`, parsed as a file.
fn edited(name: &str, from: &str, to: &str) -> Scenario {
    let path = common::repo(&format!("scenarios/{name}.toml"));
    let text = std::fs::read_to_string(&path).unwrap();
    assert_eq!(text.matches(from).count(), 1, "{from}");
    Scenario::parse(&text.replacen(from, to, 1), &path).unwrap()
}

#[test]
fn an_override_gives_the_scenario_of_the_edited_file() {
    let cases = [
        (
            "bumps_4wd",
            "terrain.amplitude=0.2",
            "amplitude = 0.08",
            "amplitude = 0.2",
        ),
        (
            "fig9_on_robust",
            "formation.slip_pid.kp=0.5",
            "slip_pid = { kp = 2.0,",
            "slip_pid = { kp = 0.5,",
        ),
        (
            "fig9_on_robust",
            "robot[1].position=[1.0, 2.0]",
            "position = [0.0, 0.0]",
            "position = [1.0, 2.0]",
        ),
        (
            "bumps_4wd",
            "surface.default=robot_wet",
            "default = \"robot_dry\"",
            "default = \"robot_wet\"",
        ),
    ];
    for (name, set, from, to) in cases {
        let mut got = load(name, &[set]).unwrap_or_else(|e| panic!("{set}: {e}"));
        assert_eq!(
            got.overrides,
            vec![set.replace("robot_wet", "\"robot_wet\"")]
        );
        got.overrides.clear();
        assert_eq!(got, edited(name, from, to), "{set}");
    }
}

#[test]
fn every_robot_and_one_value_for_all_wheels() {
    let s = load(
        "bumps_4wd",
        &[
            "robot[*].urdf=\"../robot_2wd.urdf\"",
            "robot[0].drive.target=10",
        ],
    )
    .unwrap();
    assert_eq!(
        s.robot[0].urdf,
        std::path::PathBuf::from("../robot_2wd.urdf")
    );
    // A single target is every driven wheel's: the 2WD robot's two.
    terrasim::sim::Sim::build(&s).unwrap();
    match s.robot[0].drive.for_wheels(2) {
        DriveSpec::Speed { target, .. } => assert_eq!(target, vec![10.0, 10.0]),
        other => panic!("{other:?}"),
    }
    let f = load("fig9_on_robust", &["robot[*].yaw_deg=45"]).unwrap();
    assert!(f.robot.iter().all(|r| r.yaw_deg == 45.0));
}

#[test]
fn bad_overrides_name_the_override_and_the_valid_keys() {
    let cases: [(&str, &[&str]); 6] = [
        (
            "formation.slip_pid.kpp=0.5",
            &[
                "fig9_on_robust.toml",
                "unknown field `kpp`, expected one of `kp`, `ki`, `kd`",
                "--set formation.slip_pid.kpp=0.5",
            ],
        ),
        (
            "durration=1",
            &[
                "unknown field `durration`, expected one of `name`",
                "`duration`",
            ],
        ),
        (
            "robot[5].urdf=\"x\"",
            &[
                "--set robot[5].urdf=\"x\"",
                "`robot` has 3 entries: expected an index 0..=2",
            ],
        ),
        (
            "duration.x=1",
            &["`duration` is a float, not a table or an array"],
        ),
        (
            "duration=-1",
            &[
                "field `duration`",
                "expected a positive duration",
                "got -1",
                "--set duration=-1",
            ],
        ),
        ("terrain.kind=lunar", &["unknown variant `lunar`"]),
    ];
    for (set, words) in cases {
        let e = load("fig9_on_robust", &[set]).expect_err(set);
        for w in words {
            assert!(e.contains(w), "{set}: {w:?} missing in: {e}");
        }
    }
    // A file that is bad on its own is reported as before, at its line.
    let e = Override::parse("no_equals_sign").unwrap_err().to_string();
    assert!(e.contains("expected PATH=VALUE"), "{e}");
}

#[test]
fn a_run_says_which_overrides_made_it() {
    let s = load(
        "straight_dry",
        &["duration=0.2", "robot[0].drive.torque=0.1"],
    )
    .unwrap();
    let out = std::env::temp_dir().join("terrasim_overrides_run");
    let sum = terrasim::run::run(
        &s,
        &terrasim::run::RunOptions {
            out: out.clone(),
            ..Default::default()
        },
    )
    .unwrap();
    assert_eq!(sum.overrides, ["duration=0.2", "robot[0].drive.torque=0.1"]);
    let text = std::fs::read_to_string(out.join("summary.json")).unwrap();
    assert!(text.contains("\"robot[0].drive.torque=0.1\""), "{text}");
}
