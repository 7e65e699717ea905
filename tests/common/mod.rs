//! Shared helpers of the integration tests.
#![allow(dead_code)]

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
        &format!(
            r#"
name = "{name}"
duration = {duration}
dt = {dt}
solver_iterations = {iterations}
surface_library = "../terrain/surfaces.toml"
[terrain]
kind = "flat"
size = [400.0, 400.0]
[surface]
default = "{surface}"
[[robot]]
name = "r0"
urdf = "../robot.urdf"
position = [-150.0, 0.0]
drive = {drive}
"#
        ),
    )
}
