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
