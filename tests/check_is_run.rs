//! `terrasim check` runs the compile step a run starts with, so it accepts
//! exactly what `run` accepts: for every class of scenario error (a field,
//! a file the scenario names, the scenario against its URDF, its libraries,
//! its terrain or its gain file) both refuse with the same message, and every
//! bundled scenario passes both.

mod common;

use terrasim::run::{self, Checked};
use terrasim::scenario::Scenario;
use terrasim::sim::Sim;

const GOOD: &str = r#"
name = "check_is_run"
duration = 0.01
surface_library = "../terrain/surfaces.toml"
soil_library = "../terrain/soils.toml"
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

/// What `check` says of `text` (written to a scratch folder, its relative
/// paths made absolute) and what building it for a run says.
fn both(name: &str, text: &str) -> (Result<(), String>, Result<(), String>) {
    let dir = std::env::temp_dir().join("terrasim_check_is_run");
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(format!("{name}.toml"));
    let repo = common::repo("");
    let text = text
        .replace("\"../", &format!("\"{}/", repo.display()))
        .replace(
            "\"gains/",
            &format!("\"{}/scenarios/gains/", repo.display()),
        );
    std::fs::write(&path, text).unwrap();
    let checked = run::check(&path).map(|_| ()).map_err(|e| e.to_string());
    let built = Scenario::load(&path)
        .map_err(|e| e.to_string())
        .and_then(|s| Sim::build(&s).map(|_| ()).map_err(|e| e.to_string()));
    std::fs::remove_file(&path).unwrap();
    (checked, built)
}

#[test]
fn check_and_run_refuse_the_same_scenarios_with_the_same_message() {
    let (c, b) = both("good", GOOD);
    assert!(c.is_ok() && b.is_ok(), "{c:?} {b:?}");
    let cases = [
        // A field on its own.
        ("duration = 0.01", "duration = -1.0", "duration"),
        // The URDF the scenario names is missing.
        (
            "urdf = \"../robot.urdf\"",
            "urdf = \"../nowhere.urdf\"",
            "nowhere.urdf",
        ),
        // The drive against the URDF's driven wheels.
        (
            "torque = [0.1, 0.1, 0.1, 0.1]",
            "torque = [0.1, 0.1]",
            "drive.torque",
        ),
        // A surface name in neither library.
        (
            "default = \"robot_dry\"",
            "default = \"moon_dust\"",
            "moon_dust",
        ),
        // A library file that is missing.
        (
            "../terrain/surfaces.toml",
            "../terrain/none.toml",
            "none.toml",
        ),
        // A start off the terrain.
        (
            "position = [0.0, 0.0]",
            "position = [9.9, 0.0]",
            "robot[0].position",
        ),
        // A terrain that cannot be built.
        ("size = [20.0, 20.0]", "size = [20.0, -1.0]", "terrain.size"),
        // A disturbance on a link the URDF does not have.
        (
            "[[robot]]",
            "[[disturbance]]\nrobot = \"r0\"\nlink = \"nolink\"\ntorque = [0.0, 0.0, 1.0]\nwindow = [0.0, 1.0]\n[[robot]]",
            "disturbance[0].link",
        ),
        // A gain file that is missing.
        (
            "[[robot]]",
            "[estimator]\nformulation = \"hard\"\norder = 1\ngain = \"gains/none.json\"\nq_motion = [0.01, 0.01, 0.001, 0.1]\nq_force = 5.0\ntolerance = 1e-4\ncalibration = { drive = { mode = \"torque\", torque = [0.65, 0.65, 0.65, 0.65] }, duration = 8.0 }\n[[robot]]",
            "none.json",
        ),
    ];
    for (k, (from, to, word)) in cases.iter().enumerate() {
        assert_eq!(GOOD.matches(from).count(), 1, "{from}");
        let (c, b) = both(&format!("case{k}"), &GOOD.replacen(from, to, 1));
        let (Err(c), Err(b)) = (&c, &b) else {
            panic!("case {k} ({to}): check {c:?}, run {b:?}");
        };
        assert_eq!(c, b, "case {k}");
        assert!(c.contains(word), "case {k}: {c}");
    }
}

#[test]
fn every_bundled_scenario_passes_check() {
    let mut n = 0;
    for e in std::fs::read_dir(common::repo("scenarios")).unwrap() {
        let p = e.unwrap().path();
        if p.extension().is_some_and(|x| x == "toml") {
            match run::check(&p) {
                Ok(Checked::Scenario(_)) => n += 1,
                other => panic!("{}: {:?}", p.display(), other.err()),
            }
        }
    }
    assert!(n >= 27, "{n} scenarios");
}
