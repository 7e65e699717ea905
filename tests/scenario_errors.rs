//! Bad scenarios stop with an error naming the file and the field; a run
//! that diverges stops with a report and leaves a readable MCAP.

mod common;

use terrasim::run::{self, RunError, RunOptions};
use terrasim::scenario::Scenario;
use terrasim::sim::Sim;

const GOOD: &str = r#"
name = "t"
duration = 1.0
surface_library = "../terrain/surfaces.toml"
[terrain]
kind = "flat"
size = [20.0, 20.0]
[surface]
default = "robot_dry"
[[robot]]
name = "r0"
urdf = "../robot.urdf"
position = [0.0, 0.0]
drive = { mode = "torque", torque = [0.1, 0.1, 0.1, 0.1] }
"#;

fn path() -> std::path::PathBuf {
    common::repo("scenarios/bad_case.toml")
}

/// Parse (and build, which checks names against URDFs and the library) a mutated scenario.
fn error_of(from: &str, to: &str) -> String {
    assert_eq!(GOOD.matches(from).count(), 1, "pattern {from:?}");
    let text = GOOD.replacen(from, to, 1);
    match Scenario::parse(&text, &path()) {
        Err(e) => e.to_string(),
        Ok(s) => match Sim::build(&s) {
            Err(e) => e.to_string(),
            Ok(_) => panic!("scenario with {to:?} was accepted"),
        },
    }
}

fn check(from: &str, to: &str, words: &[&str]) {
    let e = error_of(from, to);
    for w in words {
        assert!(e.contains(w), "{w:?} missing in: {e}");
    }
}

#[test]
fn the_good_scenario_builds() {
    let s = Scenario::parse(GOOD, &path()).unwrap();
    Sim::build(&s).unwrap();
}

#[test]
fn nan_and_out_of_range_values_name_the_field() {
    check(
        "duration = 1.0",
        "duration = nan",
        &["bad_case.toml", "`duration`", "finite"],
    );
    check(
        "duration = 1.0",
        "duration = -1.0",
        &["bad_case.toml", "`duration`", "positive"],
    );
    check(
        "position = [0.0, 0.0]",
        "position = [0.0, inf]",
        &["bad_case.toml", "robot[0].position[1]"],
    );
    check(
        "torque = [0.1, 0.1, 0.1, 0.1]",
        "torque = [0.1, nan, 0.1, 0.1]",
        &["robot[0].drive.torque[1]"],
    );
    check(
        "duration = 1.0",
        "duration = 1.0\ndt = 0.5",
        &["`dt`", "[1e-5, 0.01]"],
    );
    // The deformation layer's spacing: a grid of nothing, of NaN, or so
    // coarse it could not hold a rut.
    for bad in ["0.0", "nan", "0.5"] {
        check(
            "[[robot]]",
            &format!("[deformation]\nenabled = true\nspacing = {bad}\n[[robot]]"),
            &["bad_case.toml", "deformation.spacing"],
        );
    }
    check(
        "[[robot]]",
        "[deformation]\nenable = true\n[[robot]]",
        &["bad_case.toml", "enable"],
    );
    for bad in ["nan", "-0.1", "3.0"] {
        check(
            "duration = 1.0",
            &format!("duration = 1.0\ncontact_friction = {bad}"),
            &["bad_case.toml", "`contact_friction`"],
        );
    }
}

#[test]
fn schema_errors_name_the_key() {
    check(
        "duration = 1.0",
        "duration = \"long\"",
        &["bad_case.toml", "duration"],
    );
    check(
        "name = \"t\"",
        "name = \"t\"\nspeed_of_light = 3",
        &["bad_case.toml", "speed_of_light"],
    );
    check(
        "kind = \"flat\"",
        "kind = \"lunar\"",
        &["bad_case.toml", "lunar"],
    );
    check(
        "drive = { mode = \"torque\", torque = [0.1, 0.1, 0.1, 0.1] }",
        "",
        &["bad_case.toml", "drive"],
    );
}

#[test]
fn errors_inside_tagged_tables_name_the_field_and_the_variant() {
    // [terrain], drives, regions and obstacles are tables whose variant is
    // one of their fields; an error inside one names the field it is in.
    check(
        "size = [20.0, 20.0]",
        "size = [20.0, 20.0]\nresolution = 0.25",
        &[
            "bad_case.toml",
            "unknown field `resolution`",
            "kind = \"flat\"",
        ],
    );
    check(
        "kind = \"flat\"\nsize = [20.0, 20.0]",
        "kind = \"bumps\"\nsize = [20.0, 20.0]\nresolution = 0.25\namplitude = 0.1\nwavelength = [2.0, 2.0]",
        &[
            "bad_case.toml",
            "field `resolution` (with kind = \"bumps\")",
            "expected usize",
        ],
    );
    check(
        "kind = \"flat\"\n",
        "",
        &["bad_case.toml", "missing field `kind`"],
    );
    check(
        "torque = [0.1, 0.1, 0.1, 0.1]",
        "torque = [0.1, 0.1, 0.1, \"x\"]",
        &["bad_case.toml", "field `torque` (with mode = \"torque\")"],
    );
    check(
        "mode = \"torque\"",
        "mode = 3",
        &[
            "bad_case.toml",
            "field `mode`: expected a string, got integer",
        ],
    );
    // A region's misspelt key was silently ignored under `flatten`.
    check(
        "default = \"robot_dry\"",
        "default = \"robot_dry\"\nregion = [{ shape = \"circle\", centre = [0.0, 0.0], radius = 1.0, radus = 2.0, surface = \"robot_wet\" }]",
        &[
            "bad_case.toml",
            "unknown field `radus`",
            "shape = \"circle\"",
        ],
    );
    check(
        "default = \"robot_dry\"",
        "default = \"robot_dry\"\nregion = [{ shape = \"circle\", centre = [0.0, 0.0], radius = 1.0 }]",
        &["bad_case.toml", "missing field `surface`"],
    );
    check(
        "[surface]",
        "[[obstacle]]\nshape = \"box\"\ncentre = [5.0, 5.0]\nsize = [1.0, 1.0, 1.0]\n[surface]",
        &["bad_case.toml", "shape = \"box\": unknown field `centre`"],
    );
}

#[test]
fn unknown_surface_is_named_with_the_library() {
    check(
        "default = \"robot_dry\"",
        "default = \"moon_dust\"",
        &["surfaces.toml", "moon_dust", "robot_wet"],
    );
}

#[test]
fn drive_must_match_the_robots_driven_wheels() {
    check(
        "torque = [0.1, 0.1, 0.1, 0.1]",
        "torque = [0.1, 0.1]",
        &["bad_case.toml", "robot[0].drive.torque", "4", "found 2"],
    );
}

#[test]
fn missing_urdf_and_overlapping_robots() {
    check(
        "urdf = \"../robot.urdf\"",
        "urdf = \"../nope.urdf\"",
        &["nope.urdf", "cannot read"],
    );
    check(
        "drive = { mode = \"torque\", torque = [0.1, 0.1, 0.1, 0.1] }",
        "drive = { mode = \"torque\", torque = [0.1, 0.1, 0.1, 0.1] }\n[[robot]]\nname = \"r1\"\nurdf = \"../robot.urdf\"\nposition = [0.3, 0.0]\ndrive = { mode = \"torque\", torque = [0.1, 0.1, 0.1, 0.1] }",
        &["robot[1].position", "0.7 m apart"],
    );
}

#[test]
fn a_diverging_run_stops_with_a_report_and_a_readable_mcap() {
    // A huge external torque spins the chassis past 100 m/s at its corners.
    let text = GOOD.replacen(
        "drive = { mode = \"torque\", torque = [0.1, 0.1, 0.1, 0.1] }",
        "drive = { mode = \"torque\", torque = [0.1, 0.1, 0.1, 0.1] }\n[[disturbance]]\nrobot = \"r0\"\nlink = \"base_link\"\ntorque = [0.0, 0.0, 1e7]\nwindow = [0.2, 1.0]",
        1,
    );
    let s = Scenario::parse(&text, &path()).unwrap();
    let out = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("diverge");
    let _ = std::fs::remove_dir_all(&out);
    let opts = RunOptions {
        out: out.clone(),
        mcap: true,
        ..Default::default()
    };
    match run::run(&s, &opts) {
        Err(RunError::Diverged { error, summary, .. }) => {
            let msg = error.to_string();
            assert!(msg.contains("diverged") && msg.contains("r0"), "{msg}");
            assert!(summary.simulated_s > 0.19 && summary.simulated_s < 1.0);
        }
        other => panic!("expected divergence, got {other:?}"),
    }
    let bytes = std::fs::read(out.join("run.mcap")).unwrap();
    let n = mcap::MessageStream::new(&bytes)
        .unwrap()
        .collect::<Result<Vec<_>, _>>()
        .unwrap()
        .len();
    assert!(n > 100, "the MCAP so far is readable ({n} messages)");
    let js: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert!(js["diverged"].as_str().unwrap().contains("diverged"));
}

#[test]
fn formation_errors_name_the_field() {
    let text = std::fs::read_to_string(common::repo("scenarios/fig9_off_robust.toml")).unwrap();
    let p = common::repo("scenarios/formation_bad.toml");
    let err = |from: &str, to: &str| {
        assert_eq!(text.matches(from).count(), 1, "{from}");
        Scenario::parse(&text.replacen(from, to, 1), &p)
            .unwrap_err()
            .to_string()
    };
    // h1 below the start distances (100-101 m): the leader would exert no force.
    let e = err("range = 150.0", "range = 50.0");
    assert!(
        e.contains("formation_bad.toml")
            && e.contains("formation.leader_well.range")
            && e.contains("start distance"),
        "{e}"
    );
    let e = err("torque_per_force = 0.0375", "torque_per_force = -0.0375");
    assert!(e.contains("formation.torque_per_force"), "{e}");
    let e = err("dissipation_n = 1.0\n", "");
    assert!(e.contains("dissipation_n"), "{e}");
    let e = err("rest = 17.32, range = 17.32", "rest = 17.32, range = 10.0");
    assert!(e.contains("formation.pair_well.range"), "{e}");
    let e = err(
        "set_point_fraction = 0.9",
        "set_point_fraction = 0.9\nslip_min_speed = -1.0",
    );
    assert!(e.contains("formation.slip_min_speed"), "{e}");
    let e = err("reverse_angle_deg = 100.0", "reverse_angle_deg = 45.0");
    assert!(
        e.contains("formation.reverse_angle_deg") && e.contains("(90, 180]"),
        "{e}"
    );
    let e = err("path = [[100.0, 0.0]]", "path = [[100.0, nan]]");
    assert!(e.contains("formation.leader[0].path"), "{e}");
    // No leader at all: the parser names the table and the missing key.
    let e = err("[[formation.leader]]\npath = [[100.0, 0.0]]\n", "");
    assert!(
        e.contains("[formation]") && e.contains("missing field `leader`"),
        "{e}"
    );
    // A leader inside an obstacle (formation_obstacles has a disc of radius 2 at (70, 1.5)).
    let text = std::fs::read_to_string(common::repo("scenarios/formation_obstacles.toml")).unwrap();
    let e = Scenario::parse(
        &text.replacen("path = [[100.0, 0.0]]", "path = [[70.5, 1.0]]", 1),
        &p,
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("formation.leader[0].path[0]") && e.contains("inside obstacle[1]"),
        "{e}"
    );
    let e = Scenario::parse(
        &text.replacen(
            "gain = 300.0, influence = 3.0",
            "gain = 300.0, influence = -3.0",
            1,
        ),
        &p,
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("formation.obstacle_potential.influence"), "{e}");
    let e = Scenario::parse(&format!("{text}\n[metrics]\nsettle_band = 0.0\n"), &p)
        .unwrap_err()
        .to_string();
    assert!(e.contains("metrics.settle_band"), "{e}");
}

#[test]
fn estimator_errors_name_the_field() {
    let text = std::fs::read_to_string(common::repo("scenarios/fig6_longitudinal.toml")).unwrap();
    let p = common::repo("scenarios/estimator_bad.toml");
    assert_eq!(text.matches("[estimator]\n").count(), 1);
    for (line, field) in [
        ("characteristic_span = 0.0", "estimator.characteristic_span"),
        ("q_level_fraction = nan", "estimator.q_level_fraction"),
        (
            "initial_variance = [1.0, -100.0]",
            "estimator.initial_variance[1]",
        ),
        (
            "odometry = { torque = 0.1, gain = 1.5 }",
            "estimator.odometry.gain",
        ),
        (
            "odometry = { torque = -0.1, gain = 0.02 }",
            "estimator.odometry.torque",
        ),
    ] {
        let bad = text.replacen("[estimator]\n", &format!("[estimator]\n{line}\n"), 1);
        let e = Scenario::parse(&bad, &p).unwrap_err().to_string();
        assert!(
            e.contains("estimator_bad.toml") && e.contains(field),
            "{line}: {e}"
        );
    }
}

/// An error names its file and field to code as well as in words
/// (`ScenarioError::file`, `field`), through `--set` overrides too.
#[test]
fn errors_name_their_file_and_field_to_code() {
    let e =
        Scenario::parse(&GOOD.replace("duration = 1.0", "duration = -1.0"), &path()).unwrap_err();
    assert_eq!(
        (e.file(), e.field()),
        (Some(path().as_path()), Some("duration"))
    );
    let o = terrasim::scenario::Override::parse("robot[0].position=[0.0, inf]").unwrap();
    let e = Scenario::parse_with(GOOD, &path(), &[o]).unwrap_err();
    assert_eq!(e.field(), Some("robot[0].position[1]"), "{e}");
    assert_eq!(e.file(), Some(path().as_path()));
    let e = Scenario::load(&common::repo("scenarios/no_such.toml")).unwrap_err();
    assert_eq!(
        (e.file(), e.field()),
        (Some(common::repo("scenarios/no_such.toml").as_path()), None)
    );
}
