//! The simulated world and its tick loop: the only module that knows every
//! other. Per tick: wheel contact patches and tyre forces, drivetrain,
//! then one rapier step.

pub(crate) mod build;
mod command;
mod hooks;
mod measure;
mod model;
pub(crate) mod monitor;
pub(crate) mod neighbours;
mod robot;
mod scores;
pub(crate) mod stability;
mod state;
mod team;
mod tick;
mod view;

use std::sync::Arc;

use rapier3d::glamx::{DQuat, DVec3};
use rapier3d::prelude::*;

pub(crate) use build::RobotPlan;
pub(crate) use command::Drive;

pub use model::Model;
pub(crate) use model::Source;
pub(crate) use robot::{RobotModel, RobotState, WheelSim};
pub use state::State;

pub use view::{RobotView, WheelView};

use crate::control::Controller;
pub(crate) use crate::estimate::robot::{PlanarSample, RobotEstimator};
use crate::robot::UrdfError;
use crate::sensors::Truth;
use crate::terrain::TerrainError;
use crate::tyre::{Soil, SurfaceLibraryError, TyreModel};
pub(crate) use monitor::Monitor;
pub use monitor::Warning;
pub(crate) use stability::StableStep;

/// Why a world could not be built or stepped.
#[derive(Debug, thiserror::Error)]
pub enum SimError {
    /// The scenario file is unusable.
    #[error(transparent)]
    Scenario(#[from] Box<crate::scenario::ScenarioError>),
    /// A robot URDF is unusable.
    #[error(transparent)]
    Urdf(#[from] UrdfError),
    /// The terrain could not be built.
    #[error(transparent)]
    Terrain(#[from] TerrainError),
    /// The surface library or a surface name is bad.
    #[error(transparent)]
    Surface(#[from] SurfaceLibraryError),
    /// Scenario and robot do not fit together.
    #[error(transparent)]
    Field(#[from] crate::input::FieldError),
    /// The estimator's gain file is missing or does not fit.
    #[error(transparent)]
    Gain(#[from] crate::estimate::GainError),
    /// The world's worker threads could not be started.
    #[error("cannot start {threads} simulation thread(s): {message}")]
    Threads {
        /// Threads asked for.
        threads: usize,
        /// What the system said.
        message: String,
    },
    /// A drive command from code does not fit the robot.
    #[error("{call}: {what}")]
    Command {
        /// The call.
        call: &'static str,
        /// What is wrong.
        what: String,
    },
    /// [`Sim::restore`] was given the state of another model's run.
    #[error("restore: the state is of a run of another model")]
    ForeignState,
    /// The run stopped earlier (it diverged, or its monitor stopped it) and
    /// steps no further.
    #[error("the run stopped earlier and steps no further: {0}")]
    Halted(String),
    /// The run's monitor stopped it (`[monitor]`).
    #[error("run stopped at t = {time:.3} s (tick {tick}): robot `{robot}`: {what}")]
    Stopped {
        /// Tick.
        tick: u64,
        /// Time, s.
        time: f64,
        /// Robot name.
        robot: String,
        /// What was seen.
        what: String,
    },
    /// The simulation blew up.
    #[error("simulation diverged at t = {time:.3} s (tick {tick}): robot `{robot}`: {what}")]
    Diverged {
        /// Tick.
        tick: u64,
        /// Time, s.
        time: f64,
        /// Robot name.
        robot: String,
        /// What went wrong.
        what: String,
    },
}

/// What a surface of the run is: a hard-surface tyre law, or a soil (whose
/// Wong-Reece model depends on the wheel's size, so each robot builds its own).
#[derive(Clone, Debug)]
pub(crate) enum SurfaceKind {
    /// Hard ground.
    Hard(Arc<dyn TyreModel>),
    /// Deformable ground.
    Soil(Soil),
}

/// A run of a [`Model`]: the model (shared, immutable), the run's
/// [`State`] and the workspace that steps it. This is the engine a front
/// end drives: [`Sim::step`], read-only views per robot and wheel
/// ([`Sim::robot`]), drive commands that override the scenario's
/// ([`Sim::set_torques`], [`Sim::set_speed_targets`], [`Sim::set_controller`]),
/// [`Sim::snapshot`] / [`Sim::restore`] and the summary so far.
///
/// ```
/// use std::sync::Arc;
/// use terrasim::sim::{Model, Sim};
///
/// let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/straight_dry.toml");
/// let model = Arc::new(Model::load(&path, &["duration=0.5"])?);
/// let mut sim = Sim::new(model, None)?;
/// sim.step_n(100)?;
/// let robot = sim.robot(0);
/// println!("{} at x = {:.3} m, wheel 0 slip {:.3}", robot.name(), robot.position()[0],
///          robot.wheel(0).slip());
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub struct Sim {
    /// What is simulated.
    pub(crate) model: Arc<Model>,
    /// Where the run is.
    pub(crate) state: State,
    /// Wall time spent per stage so far.
    pub(crate) profile: StepProfile,
    /// The pool its step runs on ([`Sim::set_threads`]): the per-robot
    /// work and, built with the `parallel` feature, rapier's parallel parts
    /// (which then need a pool of their own even for one thread). None: the
    /// calling thread, alone.
    pool: Option<Arc<rayon::ThreadPool>>,
}

impl std::fmt::Debug for Sim {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Sim")
            .field("model", &self.model.name)
            .field("tick", &self.state.tick)
            .field("threads", &self.threads())
            .finish_non_exhaustive()
    }
}

/// The engine's name inside the crate (the tools and tests were written
/// against it).
pub(crate) type World = Sim;

/// A pool of `threads` (>= 1) workers for a world's step.
fn step_pool(threads: usize) -> Result<Arc<rayon::ThreadPool>, SimError> {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .thread_name(|i| format!("terrasim-step-{i}"))
        .build()
        .map(Arc::new)
        .map_err(|e| SimError::Threads {
            threads,
            message: e.to_string(),
        })
}

/// `f(model, state, input)` for every robot and its input, side by side
/// on the current pool when `parallel`, in order otherwise.
fn each_robot<T: Send>(
    models: &[RobotModel],
    robots: &mut [RobotState],
    parallel: bool,
    inputs: Vec<T>,
    f: impl Fn(&RobotModel, &mut RobotState, T) + Sync,
) {
    use rayon::prelude::*;
    if parallel {
        robots
            .par_iter_mut()
            .zip(models)
            .zip(inputs)
            .for_each(|((r, m), x)| f(m, r, x));
    } else {
        for ((r, m), x) in robots.iter_mut().zip(models).zip(inputs) {
            f(m, r, x);
        }
    }
}

/// Wall time spent in each stage of the tick (for the benchmark); the four
/// add up to the whole of [`Sim::step`].
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct StepProfile {
    /// Sensors, estimators, controllers and the drive commands, s.
    pub control_s: f64,
    /// terrasim's contact, tyre, soil and drivetrain work (with the ruts
    /// pressed and the disturbances), s.
    pub terrasim_s: f64,
    /// rapier's step (with reading the hub holds back), s.
    pub rapier_s: f64,
    /// The run's watch over its physics (`[monitor]`), s.
    pub monitor_s: f64,
}

impl StepProfile {
    /// All four stages, s.
    pub fn total_s(&self) -> f64 {
        self.control_s + self.terrasim_s + self.rapier_s + self.monitor_s
    }
}

impl Sim {
    /// A run of `model` at its start, its random streams (the sensors')
    /// from `seed` (`None`: the scenario's), stepped on one thread
    /// ([`Sim::set_threads`] for more).
    pub fn new(model: Arc<Model>, seed: Option<u64>) -> Result<Self, SimError> {
        let state = State::new(&model, seed.unwrap_or(model.seed));
        let mut sim = Self {
            model,
            state,
            profile: StepProfile::default(),
            pool: None,
        };
        sim.set_threads(1)?;
        sim.start_scores();
        Ok(sim)
    }

    /// Compile scenario `s` and start a run of it with its own seed
    /// ([`Model::compile`], [`Sim::new`]).
    pub fn build(s: &crate::scenario::Scenario) -> Result<Self, SimError> {
        Self::new(Arc::new(Model::compile(s)?), None)
    }

    /// The model this run steps.
    pub fn model(&self) -> &Arc<Model> {
        &self.model
    }

    /// A copy of the run's state now: [`Sim::restore`] it to go back here
    /// (the copy holds every body, contact, wheel, controller, estimator,
    /// random stream and rut; none of it is shared with the run). Two
    /// futures from one state:
    ///
    /// ```
    /// # use std::sync::Arc;
    /// # use terrasim::sim::{Model, Sim};
    /// # let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    /// # let model = Arc::new(Model::load(&dir.join("scenarios/straight_dry.toml"), &["duration=2.0"])?);
    /// let mut sim = Sim::new(model, None)?;
    /// sim.step_n(500)?;
    /// let fork = sim.snapshot();
    /// sim.set_torques(0, &[1.5])?;
    /// sim.step_n(500)?;
    /// let pushed = sim.robot(0).velocity()[0];
    /// sim.restore(&fork)?;
    /// sim.step_n(500)?;
    /// assert!(sim.robot(0).velocity()[0] < pushed);
    /// # Ok::<(), terrasim::sim::SimError>(())
    /// ```
    pub fn snapshot(&self) -> State {
        self.state.clone()
    }

    /// Continue from `state` (a [`Sim::snapshot`] of a run of this same
    /// model): the run then goes on bit for bit as it did from there.
    pub fn restore(&mut self, state: &State) -> Result<(), SimError> {
        if state.model_id != self.model.id {
            return Err(SimError::ForeignState);
        }
        self.state = state.clone();
        self.attach_pool();
        Ok(())
    }

    /// Back to the start, with the random streams from `seed` (`None`: the
    /// seed this run started from).
    pub fn reset(&mut self, seed: Option<u64>) {
        self.state = State::new(&self.model, seed.unwrap_or(self.state.seed));
        self.attach_pool();
        self.start_scores();
    }

    /// The scores' first sample (the run's start is a record tick).
    fn start_scores(&mut self) {
        let mut scores = scores::Scores::new(self);
        scores.record(self);
        self.state.scores = scores;
    }

    /// Threads the step runs on: rapier's parallel parts (its solver per
    /// island, its body and collider updates) and terrasim's per-robot work
    /// (contact, tyre, soil and drivetrain; sensors, estimators and
    /// controllers). Every thread count gives the same bits: robots are
    /// computed apart and their results applied in robot order, and rapier
    /// 0.36 keeps its results independent of its pool's size.
    pub fn threads(&self) -> usize {
        self.pool.as_ref().map_or(1, |p| p.current_num_threads())
    }

    /// Step on `threads` threads from now on (see [`Sim::threads`]).
    pub fn set_threads(&mut self, threads: usize) -> Result<(), SimError> {
        if threads == 0 {
            return Err(SimError::Threads {
                threads,
                message: "at least one is needed".into(),
            });
        }
        // rapier's parallel step (feature `parallel`) runs on whatever pool
        // it is called in, rayon's global one from outside any: it gets a
        // pool of its own even for one thread. Without it one thread needs
        // no pool at all.
        let pooled = threads > 1 || cfg!(feature = "parallel");
        if threads == self.threads() && self.pool.is_some() == pooled {
            return Ok(());
        }
        self.pool = if pooled {
            Some(step_pool(threads)?)
        } else {
            None
        };
        self.attach_pool();
        Ok(())
    }

    /// Hand rapier's pipeline (new after a restore) the step pool.
    fn attach_pool(&mut self) {
        #[cfg(feature = "parallel")]
        self.state
            .physics
            .physics_pipeline
            .set_thread_pool(self.pool.clone());
    }

    /// The thread count a run of `robots` robots gets unless told: every
    /// core for teams of 64 or more, whose per-robot work pays for waking
    /// the threads at every tick (measured: 10 robots ran 4 % slower on two
    /// threads than on one, 100 robots 9 % faster); one thread below that.
    pub fn default_threads(robots: usize) -> usize {
        if robots >= 64 {
            std::thread::available_parallelism().map_or(1, |n| n.get())
        } else {
            1
        }
    }

    /// Run `f` on this run's step pool: a loop of [`Sim::step`]s inside
    /// it hands nothing between threads per tick (a step called from
    /// outside the pool hands itself over to it and waits).
    pub(crate) fn on_pool<R: Send>(&mut self, f: impl FnOnce(&mut Sim) -> R + Send) -> R {
        match self.pool.clone() {
            Some(pool) => pool.install(|| f(self)),
            None => f(self),
        }
    }

    /// Simulated time, s.
    pub fn time(&self) -> f64 {
        self.state.tick as f64 * self.model.dt
    }

    /// Ticks done.
    pub fn tick(&self) -> u64 {
        self.state.tick
    }

    /// Tick length, s.
    pub fn dt(&self) -> f64 {
        self.model.dt
    }

    /// Number of robots.
    pub fn robot_count(&self) -> usize {
        self.model.robots.len()
    }

    /// Robot `k` (scenario order), read-only. Panics if `k` is out of
    /// range ([`Sim::robot_count`]).
    pub fn robot(&self, k: usize) -> RobotView<'_> {
        RobotView::new(self, k)
    }

    /// Every robot, in scenario order.
    pub fn robots(&self) -> impl Iterator<Item = RobotView<'_>> {
        (0..self.robot_count()).map(|k| self.robot(k))
    }

    /// Advance one tick (on the run's step pool; [`Sim::step_n`] hands the
    /// whole loop to it). A run the monitor stopped or that diverged
    /// refuses to step on.
    pub fn step(&mut self) -> Result<(), SimError> {
        self.on_pool(Self::step_on_pool)
    }

    /// Advance `n` ticks (stopping at the first error).
    pub fn step_n(&mut self, n: u64) -> Result<(), SimError> {
        self.on_pool(|sim| {
            for _ in 0..n {
                sim.step_on_pool()?;
            }
            Ok(())
        })
    }

    /// Drive robot `k` with `controller` from its next control tick: it gets
    /// the robot's [`crate::control::Observation`] and returns one torque per driven wheel
    /// (N m), in the robot's wheel order. Replaces the robot's drive.
    pub fn set_controller(
        &mut self,
        k: usize,
        controller: Box<dyn Controller + Send>,
    ) -> Result<(), SimError> {
        self.robot_index(k, "set_controller")?;
        self.state.robots[k].drive = Drive::controller(controller);
        Ok(())
    }

    /// Drive robot `k`'s driven wheels with constant torques (N m, one per
    /// driven wheel in URDF order, or one for all) from the next tick on,
    /// in place of its scenario drive.
    pub fn set_torques(&mut self, k: usize, torques: &[f64]) -> Result<(), SimError> {
        let t = self.per_driven_wheel(k, "set_torques", torques)?;
        let now = self.time();
        let r = &mut self.state.robots[k];
        r.drive = Drive::Torque(t);
        r.control(&self.model.robots[k], now);
        Ok(())
    }

    /// Drive robot `k`'s driven wheels to speeds (rad/s, one per driven
    /// wheel or one for all) from the next tick on, in place of its
    /// scenario drive, through the robot's own speed loop: its URDF's
    /// `<terrasim><speed_loop kp ki/>` (capped at the motor's torque limit),
    /// else the PI loop of its scenario speed drive. A robot with neither is
    /// an error.
    pub fn set_speed_targets(&mut self, k: usize, speeds: &[f64]) -> Result<(), SimError> {
        let target = self.per_driven_wheel(k, "set_speed_targets", speeds)?;
        let now = self.time();
        let m = &self.model.robots[k];
        let (kp, ki, cap) = match (&m.desc.drive.speed_loop, &m.drive) {
            (Some(l), _) => (l.kp, l.ki, m.desc.drive.torque_limit),
            (None, Drive::Speed { kp, ki, cap, .. }) => (*kp, *ki, *cap),
            (None, _) => {
                return Err(SimError::Command {
                    call: "set_speed_targets",
                    what: format!(
                        "robot `{}` has no speed loop: give {} a <terrasim><speed_loop kp=\"..\" \
                         ki=\"..\"/> or the robot a speed drive in the scenario",
                        m.name,
                        m.desc.file.display()
                    ),
                });
            }
        };
        let r = &mut self.state.robots[k];
        r.drive = Drive::Speed {
            target,
            kp,
            ki,
            cap,
        };
        r.control(m, now);
        Ok(())
    }

    /// Robot `k`'s model, or the error of `call` naming a robot the model
    /// does not have.
    fn robot_index(&self, k: usize, call: &'static str) -> Result<&RobotModel, SimError> {
        self.model.robots.get(k).ok_or_else(|| SimError::Command {
            call,
            what: format!("no robot {k}: the model has {}", self.model.robots.len()),
        })
    }

    /// `values` as one per driven wheel of robot `k` (one value is for all):
    /// finite, and as many as it has.
    fn per_driven_wheel(
        &self,
        k: usize,
        call: &'static str,
        values: &[f64],
    ) -> Result<Vec<f64>, SimError> {
        let m = self.robot_index(k, call)?;
        let n = m.desc.wheels.iter().filter(|w| w.driven).count();
        if let Some(v) = values.iter().find(|v| !v.is_finite()) {
            return Err(SimError::Command {
                call,
                what: format!("robot `{}`: every value finite, got {v}", m.name),
            });
        }
        match values.len() {
            1 => Ok(vec![values[0]; n]),
            len if len == n => Ok(values.to_vec()),
            len => Err(SimError::Command {
                call,
                what: format!(
                    "robot `{}`: one value per driven wheel ({n}) or one for all, got {len}",
                    m.name
                ),
            }),
        }
    }

    /// The run's summary so far: what `summary.json` holds at the end of a
    /// run stepped to here (its wall time is the time spent stepping, and it
    /// has no recording).
    pub fn summary(&self) -> crate::metrics::RunSummary {
        let wall = self.profile.total_s();
        let scores = &self.state.scores;
        crate::metrics::RunSummary {
            scenario: self.model.name.clone(),
            seed: self.state.seed,
            overrides: self.model.source.overrides.clone(),
            simulated_s: self.time(),
            ticks: self.state.tick,
            wall_s: wall,
            realtime_factor: self.time() / wall.max(1e-9),
            mcap_bytes: 0,
            diverged: self.state.halted.clone(),
            robots: scores.robots(self),
            formation: scores.formation(),
            estimation: scores.estimation(),
            physics_substeps: self.model.substeps,
            stable_step_s: self.model.stable_step.dt,
            stable_step_element: self.model.stable_step.element.clone(),
            warnings: self.state.monitor.warnings.clone(),
            interrupted: None,
            ruts: self.state.ruts.as_ref().map(|m| m.stats()),
        }
    }

    /// Wall time this run has spent per stage of its ticks so far.
    pub fn profile(&self) -> StepProfile {
        self.profile
    }

    /// What the run's watch over its own physics (`[monitor]`) and the
    /// compile have seen so far: one entry per robot and kind, with its
    /// first time, tick count and worst value.
    pub fn warnings(&self) -> &[Warning] {
        &self.state.monitor.warnings
    }

    /// What the robots have pressed into deformable soil so far (`None`
    /// without `[deformation] enabled`).
    pub fn ruts(&self) -> Option<&crate::terrain::ruts::RutMap> {
        self.state.ruts.as_ref()
    }

    /// Whether this tick's per-robot work goes side by side on threads.
    fn side_by_side(&self) -> bool {
        self.threads() > 1 && self.model.robots.len() > 1
    }

    /// For every robot, `read` from the run, then `write` what it read
    /// into the robot: side by side on the step pool with more than one
    /// thread, robot by robot otherwise. `read` sees no robot's `write`
    /// of this call on either path, so the results are the same.
    fn for_robots<T: Send>(
        &mut self,
        read: impl Fn(&Sim, usize) -> T + Sync,
        write: impl Fn(&RobotModel, &mut RobotState, T) + Sync,
    ) {
        use rayon::prelude::*;
        let parallel = self.side_by_side();
        let read: Vec<T> = if parallel {
            let sim = &*self;
            (0..self.model.robots.len())
                .into_par_iter()
                .map(|k| read(sim, k))
                .collect()
        } else {
            (0..self.model.robots.len())
                .map(|k| read(self, k))
                .collect()
        };
        let model = self.model.clone();
        each_robot(&model.robots, &mut self.state.robots, parallel, read, write);
    }

    /// The true state robot `k`'s sensors see (its root body).
    pub(crate) fn truth(&self, k: usize) -> Truth {
        let rb = &self.state.physics.bodies[self.state.robots[k].bodies[0]];
        Truth {
            time: self.time(),
            position: rb.center_of_mass(),
            rotation: rapier3d::glamx::DMat3::from_quat(*rb.rotation()),
            velocity: rb.linvel(),
            angular_velocity: rb.angvel(),
            wheel_speed: self.state.robots[k]
                .wheels
                .iter()
                .map(|w| w.spin.omega)
                .collect(),
        }
    }

    /// Yaw rate of robot `k`'s root body about its own up axis (what a gyro
    /// on it reads without noise), rad/s.
    pub(crate) fn yaw_rate(&self, k: usize) -> f64 {
        let rb = &self.state.physics.bodies[self.state.robots[k].bodies[0]];
        rb.angvel().dot(rb.rotation() * DVec3::Z)
    }

    /// Root body pose of robot `k`: (position m, orientation).
    pub(crate) fn root_pose(&self, k: usize) -> (DVec3, DQuat) {
        self.body_pose(k, 0)
    }

    /// Whole-robot CoM velocity of robot `k`, m/s.
    pub(crate) fn robot_velocity(&self, k: usize) -> DVec3 {
        let (m, r) = (&self.model.robots[k], &self.state.robots[k]);
        let mut p = DVec3::ZERO;
        let mut mass = 0.0;
        // Masses from the description: rapier fills in rb.mass() only at the first step.
        for (&h, b) in r.bodies.iter().zip(&m.desc.bodies) {
            let rb = &self.state.physics.bodies[h];
            // rapier's linvel is the velocity of the body's centre of mass.
            p += rb.linvel() * b.mass;
            mass += b.mass;
        }
        p / mass
    }

    /// Pivot angles of robot `k`, rad.
    pub(crate) fn pivot_angles(&self, k: usize) -> Vec<f64> {
        self.state.robots[k].pivot_angles(&self.model.robots[k], &self.state.physics.bodies)
    }

    /// Pose of body `b` of robot `k` in the world.
    pub(crate) fn body_pose(&self, k: usize, b: usize) -> (DVec3, DQuat) {
        let rb = &self.state.physics.bodies[self.state.robots[k].bodies[b]];
        (rb.translation(), *rb.rotation())
    }
}
