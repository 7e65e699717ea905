//! Scenario files: the serde schema of one run, read through
//! `input.rs` and checked field by field (`check.rs`), with errors that
//! name the file and the field. Plain data, no rapier types. The schema is
//! split by what it describes: the robots (`robot.rs`), the world around
//! them (terrain and surfaces come from [`crate::terrain`]; recording,
//! monitor, obstacles and disturbances in `world.rs`), the formation
//! controller stack (`formation.rs`) and the estimator (`estimator.rs`).

use std::path::{Path, PathBuf};

use serde::Deserialize;

use crate::input::{FieldError, ReadError};
use crate::terrain::{HeightSource, SurfaceMapSpec, TerrainSpec};

mod check;
mod estimator;
mod formation;
mod overrides;
mod robot;
mod world;

pub use estimator::{CalibrationSpec, EstimatorSpec, OdometrySpec};
pub use formation::{
    Feed, FormationSpec, LeaderSpec, MetricsSpec, ObstaclePotentialSpec, PidSpec, WellSpec,
};
pub use overrides::{Override, OverrideError};
pub use robot::{DriveSpec, RobotSpec};
pub use world::{DeformationSpec, DisturbanceSpec, MonitorSpec, ObstacleSpec, OnEvent, RecordSpec};

/// A scenario that cannot be run, with where and why.
#[derive(Debug, thiserror::Error)]
pub enum ScenarioError {
    /// The file could not be read or parsed (the message names key and line).
    #[error(transparent)]
    Read(#[from] ReadError),
    /// A field's value is not acceptable.
    #[error(transparent)]
    Field(#[from] FieldError),
    /// An override cannot be understood or applied.
    #[error("{file}: {error}")]
    Override {
        /// Scenario file.
        file: PathBuf,
        /// What is wrong with it.
        error: OverrideError,
    },
    /// The scenario with its overrides is not acceptable (the file alone is).
    #[error("{source} (with --set {})", crate::echo::shown(.overrides))]
    Overridden {
        /// The overrides, as given.
        overrides: String,
        /// What is wrong.
        source: Box<ScenarioError>,
    },
}

impl ScenarioError {
    /// The file the error is in (the scenario, or the file it names).
    pub fn file(&self) -> Option<&Path> {
        match self {
            Self::Read(ReadError::Io { file, .. } | ReadError::Parse { file, .. }) => Some(file),
            Self::Field(f) => Some(&f.file),
            Self::Override { file, .. } => Some(file),
            Self::Overridden { source, .. } => source.file(),
        }
    }

    /// The dotted field the error names, when it names one
    /// (`robot[1].drive.torque`).
    pub fn field(&self) -> Option<&str> {
        match self {
            Self::Field(f) => Some(&f.field),
            Self::Overridden { source, .. } => source.field(),
            _ => None,
        }
    }
}

/// One run.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    /// Short name (used in outputs).
    pub name: String,
    /// What the scenario shows.
    #[serde(default)]
    pub description: String,
    /// Simulated duration, s.
    pub duration: f64,
    /// Physics step, s.
    #[serde(default = "default_dt")]
    pub dt: f64,
    /// Seed of every random draw in the run (overridable with `--seed`).
    #[serde(default)]
    pub seed: u64,
    /// Surface library, relative to the scenario file.
    pub surface_library: PathBuf,
    /// Soil library, relative to the scenario file (needed when a surface names a soil).
    #[serde(default)]
    pub soil_library: Option<PathBuf>,
    /// Control rate, Hz: drive commands are sampled at this rate and held
    /// (a divisor of the physics rate; default 100 Hz).
    #[serde(default = "default_control_rate")]
    pub control_rate_hz: f64,
    /// Rapier solver iterations per step.
    #[serde(default = "default_iterations")]
    pub solver_iterations: usize,
    /// Coulomb friction coefficient of rapier's rigid contacts: chassis on
    /// terrain, robots against obstacles and each other (-; default
    /// [`DEFAULT_CONTACT_FRICTION`]). It never touches a wheel's ground
    /// force, which the tyre and soil models give.
    #[serde(default = "default_contact_friction")]
    pub contact_friction: f64,
    /// Terrain heights and where the grid lies (`[terrain]`).
    pub terrain: TerrainSpec,
    /// Which surface lies where (`[surface]`).
    pub surface: SurfaceMapSpec,
    /// Recording.
    #[serde(default)]
    pub record: RecordSpec,
    /// Robots.
    pub robot: Vec<RobotSpec>,
    /// Static obstacles.
    #[serde(default)]
    pub obstacle: Vec<ObstacleSpec>,
    /// The potential-field controller stack for robots with `drive = { mode = "formation" }`.
    #[serde(default)]
    pub formation: Option<FormationSpec>,
    /// Test forces: external torques on a robot body (e.g. to drive a pivot to its limit).
    #[serde(default)]
    pub disturbance: Vec<DisturbanceSpec>,
    /// How formation runs are scored (`[metrics]`; defaults in docs/scenarios.md).
    #[serde(default)]
    pub metrics: MetricsSpec,
    /// Sensor models (`[sensors]`; defaults: the paper's Table II).
    #[serde(default)]
    pub sensors: crate::sensors::SensorSpec,
    /// The constant-gain EKBF on every robot (`[estimator]`; none: no estimation).
    #[serde(default)]
    pub estimator: Option<EstimatorSpec>,
    /// What the run watches for and what it does then (`[monitor]`).
    #[serde(default)]
    pub monitor: MonitorSpec,
    /// Soil that keeps its ruts (`[deformation]`; default off).
    #[serde(default)]
    pub deformation: DeformationSpec,
    /// File this was read from (not part of the TOML).
    #[serde(skip)]
    pub file: PathBuf,
    /// The `--set` overrides applied to the file, as `PATH=VALUE` (not
    /// part of the TOML).
    #[serde(skip)]
    pub overrides: Vec<String>,
}

fn default_dt() -> f64 {
    1e-3
}

fn default_control_rate() -> f64 {
    100.0
}

fn default_iterations() -> usize {
    2
}

/// The rigid contacts' friction coefficient unless a scenario says
/// (`contact_friction`): 0.5, a plastic or aluminium chassis on dry ground
/// (sliding friction of plastics on rock and soil is 0.3-0.6), and what
/// every bundled result was made with.
pub const DEFAULT_CONTACT_FRICTION: f64 = 0.5;

fn default_contact_friction() -> f64 {
    DEFAULT_CONTACT_FRICTION
}

impl Scenario {
    /// A scenario built in code (benchmark, rig) with a scenario file's
    /// defaults for everything but what is given: no obstacles, formation,
    /// disturbances or estimator; default dt, rates, solver iterations,
    /// recording, metrics and sensors.
    pub fn built(
        name: &str,
        file: PathBuf,
        surface_library: PathBuf,
        terrain: HeightSource,
        default_surface: &str,
        robot: Vec<RobotSpec>,
        duration: f64,
    ) -> Self {
        Self {
            name: name.into(),
            description: String::new(),
            duration,
            dt: default_dt(),
            seed: 0,
            surface_library,
            soil_library: None,
            control_rate_hz: default_control_rate(),
            solver_iterations: default_iterations(),
            contact_friction: DEFAULT_CONTACT_FRICTION,
            terrain: terrain.into(),
            surface: SurfaceMapSpec {
                default: default_surface.into(),
                label_image: None,
                region: vec![],
            },
            record: RecordSpec::default(),
            robot,
            obstacle: vec![],
            formation: None,
            disturbance: vec![],
            metrics: Default::default(),
            sensors: Default::default(),
            estimator: None,
            monitor: Default::default(),
            deformation: Default::default(),
            file,
            overrides: vec![],
        }
    }

    /// Read and validate a scenario file.
    pub fn load(path: &Path) -> Result<Self, ScenarioError> {
        Self::parse(&crate::input::read_text(path, "scenario")?, path)
    }

    /// Read a scenario file with `--set` overrides applied to its TOML
    /// before it is checked, so the result is checked exactly as a file
    /// saying the same would be. The file alone is checked first (its
    /// errors point at its lines).
    pub fn load_with(path: &Path, overrides: &[Override]) -> Result<Self, ScenarioError> {
        Self::parse_with(&crate::input::read_text(path, "scenario")?, path, overrides)
    }

    /// [`Scenario::load_with`] on text already read from `path`.
    pub fn parse_with(
        text: &str,
        path: &Path,
        overrides: &[Override],
    ) -> Result<Self, ScenarioError> {
        let base = Self::parse(text, path)?;
        if overrides.is_empty() {
            return Ok(base);
        }
        let mut table: toml::Table = crate::input::parse_toml(text, path)?;
        for o in overrides {
            o.apply(&mut table)
                .map_err(|error| ScenarioError::Override {
                    file: path.to_path_buf(),
                    error,
                })?;
        }
        let list: Vec<String> = overrides.iter().map(Override::to_string).collect();
        let joined = list.join(" --set ");
        let wrap = |source: ScenarioError| ScenarioError::Overridden {
            overrides: joined.clone(),
            source: Box::new(source),
        };
        let mut s = Self::deserialize(table).map_err(|e| {
            wrap(
                ReadError::Parse {
                    file: path.to_path_buf(),
                    message: e.to_string().trim_end().to_string(),
                }
                .into(),
            )
        })?;
        s.file = path.to_path_buf();
        s.overrides = list;
        s.validate().map_err(wrap)?;
        Ok(s)
    }

    /// Parse and validate scenario text; `path` names it and anchors relative paths.
    pub fn parse(text: &str, path: &Path) -> Result<Self, ScenarioError> {
        let mut s: Scenario = crate::input::parse_toml(text, path)?;
        s.file = path.to_path_buf();
        s.validate()?;
        Ok(s)
    }

    /// Every file a run of this scenario reads besides the scenario itself,
    /// as written in it (relative to its folder), each once: URDFs, ground
    /// libraries, heightmap, label image, estimator gain.
    pub fn inputs(&self) -> Vec<PathBuf> {
        let mut out: Vec<PathBuf> = Vec::new();
        let mut add = |p: &Path| {
            if !out.iter().any(|q| q == p) {
                out.push(p.to_path_buf());
            }
        };
        for r in &self.robot {
            add(&r.urdf);
        }
        add(&self.surface_library);
        if let Some(l) = &self.soil_library {
            add(l);
        }
        if let HeightSource::File { path, .. } | HeightSource::Geotiff { path, .. } =
            &self.terrain.heights
        {
            add(path);
        }
        if let Some(li) = &self.surface.label_image {
            add(&li.path);
        }
        if let Some(e) = &self.estimator {
            add(&e.gain);
        }
        out
    }

    /// Resolve a path written in the scenario against its folder.
    pub fn resolve(&self, p: &Path) -> PathBuf {
        self.file.parent().unwrap_or(Path::new(".")).join(p)
    }

    /// Number of physics ticks between records.
    pub fn record_every(&self) -> u64 {
        ((1.0 / self.record.rate_hz) / self.dt).round().max(1.0) as u64
    }

    /// Ticks between sensor samples.
    pub fn sensor_every(&self) -> u64 {
        (1.0 / (self.sensors.rate_hz * self.dt)).round().max(1.0) as u64
    }

    /// Sensor samples between GPS fixes.
    pub fn gps_every(&self) -> usize {
        (self.sensors.rate_hz / self.sensors.gps_rate_hz)
            .round()
            .max(1.0) as usize
    }

    /// Number of physics ticks between control ticks.
    pub fn control_every(&self) -> u64 {
        ((1.0 / self.control_rate_hz) / self.dt).round().max(1.0) as u64
    }

    /// Total physics ticks.
    pub fn ticks(&self) -> u64 {
        (self.duration / self.dt).round() as u64
    }
}
