//! The compiled model: everything a scenario's compile derives, complete
//! and immutable, shared behind an `Arc` by every [`super::Sim`] stepped from
//! it (as MuJoCo's `mjModel` is by its `mjData`). After compile nothing reads
//! the [`Scenario`]: the terrain and its surfaces, the robots and their
//! ground laws and tables, obstacles, disturbances, rates, formation gains,
//! monitor, sensor and estimator parameters and the provenance a recording
//! carries are all here.

use std::path::PathBuf;

use rapier3d::glamx::DVec3;
use std::sync::atomic::{AtomicU64, Ordering};

use super::hooks::ContactFilter;
use super::robot::RobotModel;
use super::{StableStep, Warning};
use crate::scenario::{
    EstimatorSpec, Feed, FormationSpec, MetricsSpec, MonitorSpec, ObstacleSpec, Scenario,
};
use crate::sensors::SensorSpec;
use crate::terrain::Terrain;

/// A scenario compiled against the files it names, every check passed:
/// what every run of it shares. Build one with [`Model::compile`] (or
/// [`Model::load`]), wrap it in an `Arc`, and step it with [`super::Sim`].
#[derive(Debug)]
pub struct Model {
    /// Which compile made it: a [`super::State`] restores only into a
    /// [`super::Sim`] of the same model.
    pub(crate) id: u64,
    /// Scenario name.
    pub(crate) name: String,
    /// The scenario's seed (a [`super::Sim`] given none uses it).
    pub(crate) seed: u64,
    /// Tick, s.
    pub(crate) dt: f64,
    /// Ticks in the scenario's duration.
    pub(crate) ticks: u64,
    /// Physics substeps per tick (each within the stable step).
    pub(crate) substeps: u32,
    /// rapier's solver iterations per substep.
    pub(crate) solver_iterations: usize,
    /// Coulomb friction of rapier's rigid contacts (`contact_friction`).
    pub(crate) contact_friction: f64,
    /// Ticks per control tick, per sensor sample, per record sample.
    pub(crate) control_every: u64,
    pub(crate) sensor_every: u64,
    pub(crate) record_every: u64,
    /// Heights and surfaces.
    pub(crate) terrain: Terrain,
    /// Node spacing of the deformation layer (`[deformation] enabled`), m.
    pub(crate) ruts_spacing: Option<f64>,
    /// The robots, in scenario order.
    pub(crate) robots: Vec<RobotModel>,
    /// Extra torques from the scenario.
    pub(crate) disturbances: Vec<Disturbance>,
    /// Static obstacles.
    pub(crate) obstacles: Vec<ObstacleSpec>,
    /// The formation controllers' table, when the scenario has one.
    pub(crate) formation: Option<FormationSpec>,
    /// Indices of the robots the formation drives.
    pub(crate) team: Vec<usize>,
    /// How formation runs are scored.
    pub(crate) metrics: MetricsSpec,
    /// The run's watch over its own physics.
    pub(crate) monitor: MonitorSpec,
    /// Sensor models (robots with an estimator).
    pub(crate) sensors: SensorSpec,
    /// The estimator table.
    pub(crate) estimator: Option<EstimatorSpec>,
    /// Slip set-point as a fraction of the peak slip.
    pub(crate) set_point_fraction: f64,
    /// Ground speed below which slip mode may not engage, m/s.
    pub(crate) slip_min_speed: f64,
    /// What the formation controllers observe.
    pub(crate) feed: Feed,
    /// The others a controller observes are the robots within this
    /// distance of it, m: the pair potential's range in formation runs (the
    /// potential is flat beyond it), infinite (every other robot) otherwise.
    pub(crate) neighbour_range: f64,
    /// The smallest stable step over the robots, and what sets it.
    pub(crate) stable_step: StableStep,
    /// What compile found the robots cannot do (reported with the run's
    /// monitor warnings).
    pub(crate) warnings: Vec<Warning>,
    /// rapier's contact filter over the terrain.
    pub(crate) hooks: ContactFilter,
    /// Where it came from, for a recording's provenance.
    pub(crate) source: Source,
}

/// What a recording says made its run: the scenario's file, the values it
/// was run with and the input files it names (read again when attached).
#[derive(Clone, Debug)]
pub struct Source {
    /// The scenario file (empty for a scenario built in code).
    pub file: PathBuf,
    /// Scenario name.
    pub name: String,
    /// Tick, s.
    pub dt: f64,
    /// Duration, s.
    pub duration: f64,
    /// `--set` overrides applied, as given.
    pub overrides: Vec<String>,
    /// Every input file: (as the scenario writes it, resolved).
    pub inputs: Vec<(PathBuf, PathBuf)>,
}

impl Source {
    fn of(s: &Scenario) -> Self {
        Self {
            file: s.file.clone(),
            name: s.name.clone(),
            dt: s.dt,
            duration: s.duration,
            overrides: s.overrides.clone(),
            inputs: s
                .inputs()
                .into_iter()
                .map(|p| {
                    let full = s.resolve(&p);
                    (p, full)
                })
                .collect(),
        }
    }
}

/// Each compile's id, for [`Model::id`].
static NEXT_ID: AtomicU64 = AtomicU64::new(1);

impl Model {
    /// [`Model::compile`] of the scenario file at `path` with `--set`-style
    /// overrides (`PATH=VALUE`). Errors name the file and the field:
    ///
    /// ```
    /// use terrasim::sim::Model;
    ///
    /// let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    /// let m = Model::load(&dir.join("scenarios/bumps_2wd.toml"), &["duration=2.0"])?;
    /// assert_eq!((m.name(), m.ticks()), ("bumps_2wd", 2000));
    /// let e = Model::load(&dir.join("scenarios/bumps_2wd.toml"), &["dt=-1.0"]).unwrap_err();
    /// assert!(e.to_string().contains("`dt`"));
    /// # Ok::<(), terrasim::sim::SimError>(())
    /// ```
    pub fn load(path: &std::path::Path, overrides: &[&str]) -> Result<Self, super::SimError> {
        let overrides = overrides
            .iter()
            .map(|o| {
                crate::scenario::Override::parse(o).map_err(|error| {
                    crate::scenario::ScenarioError::Override {
                        file: path.to_path_buf(),
                        error,
                    }
                })
            })
            .collect::<Result<Vec<_>, _>>()
            .map_err(Box::new)?;
        let s = Scenario::load_with(path, &overrides).map_err(Box::new)?;
        Self::compile(&s)
    }

    /// Assemble a model (the compile's last step).
    pub(crate) fn assemble(s: &Scenario, parts: ModelParts) -> Self {
        let formation = s.formation.as_ref();
        let team = (0..s.robot.len())
            .filter(|&k| matches!(s.robot[k].drive, crate::scenario::DriveSpec::Formation {}))
            .collect();
        // A tick longer than the stable step is split into substeps; the
        // controllers, sensors and recorder still run per tick.
        let substeps = (s.dt / parts.stable_step.dt).ceil().clamp(1.0, 1e6) as u32;
        let hooks = ContactFilter {
            terrain: crate::terrain::BlockMax::new(&parts.terrain.grid),
            grid: parts.terrain.grid.clone(),
        };
        Self {
            id: NEXT_ID.fetch_add(1, Ordering::Relaxed),
            name: s.name.clone(),
            seed: s.seed,
            dt: s.dt,
            ticks: s.ticks(),
            substeps,
            solver_iterations: s.solver_iterations,
            contact_friction: s.contact_friction,
            control_every: s.control_every(),
            sensor_every: s.sensor_every(),
            record_every: s.record_every(),
            ruts_spacing: s.deformation.enabled.then_some(s.deformation.spacing),
            terrain: parts.terrain,
            robots: parts.robots,
            disturbances: parts.disturbances,
            obstacles: s.obstacle.clone(),
            formation: s.formation.clone(),
            team,
            metrics: s.metrics,
            monitor: s.monitor,
            sensors: s.sensors,
            estimator: s.estimator.clone(),
            set_point_fraction: formation.map_or(0.9, |f| f.set_point_fraction),
            slip_min_speed: formation.map_or(0.0, |f| f.slip_min_speed),
            feed: formation.map_or(Default::default(), |f| f.estimator),
            neighbour_range: formation.map_or(f64::INFINITY, |f| f.pair_well.range),
            stable_step: parts.stable_step,
            warnings: parts.warnings,
            hooks,
            source: Source::of(s),
        }
    }

    /// Scenario name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// Tick length, s.
    pub fn dt(&self) -> f64 {
        self.dt
    }

    /// Ticks in the scenario's duration (what `terrasim run` steps).
    pub fn ticks(&self) -> u64 {
        self.ticks
    }

    /// The scenario's seed.
    pub fn seed(&self) -> u64 {
        self.seed
    }

    /// Robot names, in scenario order.
    pub fn robot_names(&self) -> impl Iterator<Item = &str> {
        self.robots.iter().map(|r| r.name.as_str())
    }

    /// Index of the robot named `name`.
    pub fn robot_index(&self, name: &str) -> Option<usize> {
        self.robots.iter().position(|r| r.name == name)
    }

    /// Physics substeps per tick (a tick longer than the stable step of
    /// the robots' force elements is split).
    pub fn substeps(&self) -> u32 {
        self.substeps
    }

    /// The smallest stable step over the robots, s, and what sets it.
    pub fn stable_step(&self) -> (f64, &str) {
        (self.stable_step.dt, &self.stable_step.element)
    }

    /// Terrain height under (x, y), m (bilinear over the grid; the
    /// deformation layer's ruts are the run's, [`super::Sim::ruts`]).
    pub fn height(&self, x: f64, y: f64) -> f64 {
        self.terrain.grid.height(x, y)
    }

    /// Ticks per record sample (the recorder's and the scores' rate).
    pub fn record_every(&self) -> u64 {
        self.record_every
    }
}

/// A constant torque on one body of a robot over a window of ticks.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Disturbance {
    /// Robot index.
    pub robot: usize,
    /// Body index in the robot's description.
    pub body: usize,
    /// Torque in the body's own axes, N m.
    pub torque: DVec3,
    /// First tick it acts in.
    pub on: u64,
    /// First tick it no longer acts in.
    pub off: u64,
}

/// What the compile derives before the model is assembled.
pub(crate) struct ModelParts {
    pub terrain: Terrain,
    pub robots: Vec<RobotModel>,
    pub disturbances: Vec<Disturbance>,
    pub stable_step: StableStep,
    pub warnings: Vec<Warning>,
}
