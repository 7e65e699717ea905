//! Shared helpers of the integration tests.
#![allow(dead_code)]

pub mod wong_reece;

use std::path::{Path, PathBuf};

use terrasim::scenario::Scenario;

/// A path inside the repository.
pub fn repo(p: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(p)
}

/// Parse scenario text as if it were the file `scenarios/NAME.toml`.
pub fn scenario(name: &str, text: &str) -> Scenario {
    Scenario::parse(text, &repo(&format!("scenarios/{name}.toml"))).unwrap()
}

/// Scenario text on flat ground (`size` m square, one surface or soil) with
/// the given run settings; `rest` adds robots, obstacles, disturbances and
/// tables.
/// Control runs at the physics rate, so plant tests see the drive exactly.
pub fn flat_text(
    name: &str,
    surface: &str,
    size: f64,
    duration: f64,
    dt: f64,
    iterations: usize,
    rest: &str,
) -> String {
    let control = 1.0 / dt;
    format!(
        r#"
name = "{name}"
duration = {duration}
dt = {dt}
control_rate_hz = {control}
solver_iterations = {iterations}
surface_library = "../terrain/surfaces.toml"
soil_library = "../terrain/soils.toml"
[terrain]
kind = "flat"
size = [{size}, {size}]
[surface]
default = "{surface}"
{rest}
"#
    )
}

/// A `[[robot]]` entry of robot.urdf.
pub fn robot_entry(name: &str, x: f64, y: f64, yaw_deg: f64, drive: &str) -> String {
    format!(
        "[[robot]]\nname = \"{name}\"\nurdf = \"../robot.urdf\"\nposition = [{x}, {y}]\nyaw_deg = {yaw_deg}\ndrive = {drive}\n"
    )
}

/// A one-robot scenario on flat ground with the given surface, drive table and duration.
pub fn flat_one_robot(
    name: &str,
    surface: &str,
    drive: &str,
    duration: f64,
    dt: f64,
    iterations: usize,
) -> Scenario {
    scenario(
        name,
        &flat_text(
            name,
            surface,
            400.0,
            duration,
            dt,
            iterations,
            &robot_entry("r0", -150.0, 0.0, 0.0, drive),
        ),
    )
}

/// Build a `file` terrain of a 4 m x 2 m extent from heightmap `file`, as a
/// scenario `scenario` would name it; the error as text.
pub fn load_heightmap(
    format: terrasim::terrain::HeightFormat,
    file: &Path,
    shape: Option<[usize; 2]>,
    range: Option<[f64; 2]>,
    scenario: &Path,
) -> Result<terrasim::terrain::HeightGrid, String> {
    terrasim::terrain::HeightSource::File {
        path: file.to_path_buf(),
        format,
        size: [4.0, 2.0],
        shape,
        height_range: range,
    }
    .build(scenario)
    .map_err(|e| e.to_string())
}

/// The tests' temporary folder: Cargo gives integration tests one; the
/// crate's unit tests (src/tests/, which share these helpers) use the same
/// place.
pub fn tmp() -> PathBuf {
    option_env!("CARGO_TARGET_TMPDIR").map_or_else(|| repo("target/tmp"), PathBuf::from)
}

/// A fresh, empty folder `group/name` under the tests' temporary folder.
pub fn sandbox(group: &str, name: &str) -> PathBuf {
    let d = tmp().join(group).join(name);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// `terrasim ARGS` in folder `cwd` with the extra environment `env`; its
/// output.
pub fn terrasim_in(
    cwd: &Path,
    args: &[&str],
    env: &[(&str, &std::ffi::OsStr)],
) -> std::process::Output {
    // Only the integration tests (tests/) have the binary; the unit tests
    // that share these helpers never call this.
    let Some(exe) = option_env!("CARGO_BIN_EXE_terrasim") else {
        unreachable!("the command line runs from the integration tests in tests/")
    };
    let mut c = std::process::Command::new(exe);
    c.current_dir(cwd).env("RUST_BACKTRACE", "0").args(args);
    for (k, v) in env {
        c.env(k, v);
    }
    c.output().unwrap()
}

/// Assert that a command refused cleanly (a non-zero exit of its own: not
/// a panic, not a signal) with every one of `words` in its stderr, which
/// is returned.
pub fn refused(o: &std::process::Output, words: &[&str]) -> String {
    let e = String::from_utf8_lossy(&o.stderr).into_owned();
    assert!(!o.status.success(), "accepted: {e}");
    assert_ne!(o.status.code(), Some(101), "panicked: {e}");
    assert!(
        o.status.code().is_some(),
        "killed by a signal (an abort?): {e}"
    );
    for w in words {
        assert!(e.contains(w), "{w:?} missing in: {e}");
    }
    e
}

/// The first entry of folder `dir` whose name starts with `prefix`.
pub fn entry_starting(dir: &Path, prefix: &str) -> PathBuf {
    std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .find(|p| p.file_name().unwrap().to_string_lossy().starts_with(prefix))
        .unwrap_or_else(|| panic!("no {prefix}* in {}", dir.display()))
}

/// Run `s` with its MCAP into `out`; the MCAP's bytes.
pub fn recorded_mcap(s: &Scenario, out: &Path) -> Vec<u8> {
    terrasim::run::run(
        s,
        &terrasim::run::RunOptions {
            out: out.to_path_buf(),
            mcap: true,
            ..Default::default()
        },
    )
    .unwrap();
    std::fs::read(out.join("run.mcap")).unwrap()
}

/// A study file `dir/study.toml` named `name` over the bundled
/// straight_dry (0.05 s runs), with `body` after; its path.
pub fn study_file(dir: &Path, name: &str, body: &str) -> PathBuf {
    let p = dir.join("study.toml");
    let text = format!(
        "name = {}\nscenario = {:?}\nset = [\"duration=0.05\"]\n{body}",
        toml::Value::String(name.into()),
        repo("scenarios/straight_dry.toml").display()
    );
    std::fs::write(&p, text).unwrap();
    p
}
