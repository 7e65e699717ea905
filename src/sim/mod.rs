//! The simulated world and its tick loop: the only module that knows every
//! other. Per tick: wheel contact patches and tyre forces, drivetrain,
//! then one rapier step.

pub mod build;
mod command;
mod hooks;
pub mod monitor;
pub mod neighbours;
mod robot;
pub mod stability;

use std::sync::Arc;

use rapier3d::glamx::{DQuat, DVec3};
use rapier3d::prelude::*;

pub use build::{Compiled, Disturbance, RobotPlan, compile};
pub use command::Drive;
pub use hooks::{ContactFilter, Role};
pub use robot::{GRAVITY, RobotSim, WheelOutput, WheelSim};

use crate::control::{Controller, Observation};
pub use crate::estimate::robot::{PlanarSample, RobotEstimator};
use crate::robot::UrdfError;
use crate::sensors::Truth;
use crate::terrain::{Terrain, TerrainError};
use crate::tyre::{Soil, SurfaceLibraryError, TyreModel};
pub use monitor::{Monitor, Warning};
pub use stability::StableStep;

/// Why a world could not be built or stepped.
#[derive(Debug, thiserror::Error)]
pub enum SimError {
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
pub enum SurfaceKind {
    /// Hard ground.
    Hard(Arc<dyn TyreModel>),
    /// Deformable ground.
    Soil(Soil),
}

/// A built world ready to step.
pub struct World {
    /// Rapier state.
    pub physics: PhysicsWorld,
    /// Terrain.
    pub terrain: Terrain,
    /// What each surface index of `terrain.surfaces` is.
    pub surfaces: Vec<SurfaceKind>,
    /// Robots.
    pub robots: Vec<RobotSim>,
    /// Physics step, s.
    pub dt: f64,
    /// Ticks done.
    pub tick: u64,
    /// Physics ticks per control tick.
    pub control_every: u64,
    /// Extra torques from the scenario.
    disturbances: Vec<Disturbance>,
    hooks: ContactFilter,
    /// Wall time spent per stage so far.
    pub profile: StepProfile,
    /// Slip set-point as a fraction of the peak slip.
    set_point_fraction: f64,
    /// Ground speed below which slip mode may not engage, m/s.
    slip_min_speed: f64,
    /// Physics ticks per sensor sample.
    pub sensor_every: u64,
    /// What the formation controllers observe.
    pub feed: crate::scenario::Feed,
    /// The others a controller observes are the robots within this
    /// distance of it, m: the pair potential's range in formation runs (the
    /// potential is flat beyond it), infinite (every other robot) otherwise.
    pub neighbour_range: f64,
    /// The run's watch over its own physics (`[monitor]`).
    pub monitor: Monitor,
    /// Physics substeps per tick: the tick `dt` split so that each substep
    /// is within the stable step of every robot's force element.
    pub substeps: u32,
    /// The smallest stable step over the robots, and what sets it.
    pub stable_step: StableStep,
    /// The pool its step runs on ([`World::set_threads`]): the per-robot
    /// work and, built with the `parallel` feature, rapier's parallel parts
    /// (which then need a pool of their own even for one thread). None: the
    /// calling thread, alone.
    pool: Option<Arc<rayon::ThreadPool>>,
}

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

/// `f(robot, input)` for every robot and its input, side by side on the
/// current pool when `parallel`, in order otherwise.
fn each_robot<T: Send>(
    robots: &mut [RobotSim],
    parallel: bool,
    inputs: Vec<T>,
    f: impl Fn(&mut RobotSim, T) + Sync,
) {
    use rayon::prelude::*;
    if parallel {
        robots.par_iter_mut().zip(inputs).for_each(|(r, x)| f(r, x));
    } else {
        for (r, x) in robots.iter_mut().zip(inputs) {
            f(r, x);
        }
    }
}

/// The team's positions at one control tick: true, and broadcast with
/// `feed = "ekbf"`.
struct TeamViews {
    truth: Vec<[f64; 2]>,
    broadcast: Option<Vec<[f64; 2]>>,
    range: f64,
}

/// The neighbour searches over [`TeamViews`].
struct TeamGrids<'a> {
    truth: neighbours::Neighbours<'a>,
    broadcast: Option<neighbours::Neighbours<'a>>,
}

impl TeamViews {
    fn grids(&self) -> TeamGrids<'_> {
        TeamGrids {
            truth: neighbours::Neighbours::new(&self.truth, self.range),
            broadcast: self
                .broadcast
                .as_ref()
                .map(|b| neighbours::Neighbours::new(b, self.range)),
        }
    }
}

/// Wall time spent in each stage of the tick (for the benchmark); the four
/// add up to the whole of [`World::step`].
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct StepProfile {
    /// Sensors, estimators, controllers and the drive commands, s.
    pub control_s: f64,
    /// terrasim's contact, tyre, soil and drivetrain work (with the ruts
    /// pressed and the disturbances), s.
    pub terrasim_s: f64,
    /// rapier's step (with reading the hub holds back), s.
    pub rapier_s: f64,
    /// The run's watch over its physics ([`Monitor`]), s.
    pub monitor_s: f64,
}

impl StepProfile {
    /// All four stages, s.
    pub fn total_s(&self) -> f64 {
        self.control_s + self.terrasim_s + self.rapier_s + self.monitor_s
    }
}

impl World {
    /// Threads the step runs on: rapier's parallel parts (its solver per
    /// island, its body and collider updates) and terrasim's per-robot work
    /// (contact, tyre, soil and drivetrain; sensors, estimators and
    /// controllers). Every thread count gives the same bits: robots are
    /// computed apart and their results applied in robot order, and rapier
    /// 0.36 keeps its results independent of its pool's size.
    pub fn threads(&self) -> usize {
        self.pool.as_ref().map_or(1, |p| p.current_num_threads())
    }

    /// Step on `threads` threads from now on (see [`World::threads`]).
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
        #[cfg(feature = "parallel")]
        self.physics
            .physics_pipeline
            .set_thread_pool(self.pool.clone());
        Ok(())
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

    /// Run `f` on this world's step pool: a loop of [`World::step`]s inside
    /// it hands nothing between threads per tick (a step called from
    /// outside the pool hands itself over to it and waits).
    pub fn on_pool<R: Send>(&mut self, f: impl FnOnce(&mut World) -> R + Send) -> R {
        match self.pool.clone() {
            Some(pool) => pool.install(|| f(self)),
            None => f(self),
        }
    }

    /// Whether this tick's per-robot work goes side by side on threads.
    fn side_by_side(&self) -> bool {
        self.threads() > 1 && self.robots.len() > 1
    }

    /// For every robot, `read` from the world, then `write` what it read
    /// into the robot: side by side on the step pool with more than one
    /// thread, robot by robot otherwise. `read` sees no robot's `write`
    /// of this call on either path, so the results are the same.
    fn for_robots<T: Send>(
        &mut self,
        read: impl Fn(&World, usize) -> T + Sync,
        write: impl Fn(&mut RobotSim, T) + Sync,
    ) {
        use rayon::prelude::*;
        let read: Vec<T> = if self.side_by_side() {
            let world = &*self;
            (0..self.robots.len())
                .into_par_iter()
                .map(|k| read(world, k))
                .collect()
        } else {
            (0..self.robots.len()).map(|k| read(self, k)).collect()
        };
        let parallel = self.side_by_side();
        each_robot(&mut self.robots, parallel, read, write);
    }

    /// The true state robot `k`'s sensors see (its root body).
    pub fn truth(&self, k: usize) -> Truth {
        let rb = &self.physics.bodies[self.robots[k].bodies[0]];
        Truth {
            time: self.time(),
            position: rb.center_of_mass(),
            rotation: rapier3d::glamx::DMat3::from_quat(*rb.rotation()),
            velocity: rb.linvel(),
            angular_velocity: rb.angvel(),
            wheel_speed: self.robots[k].wheels.iter().map(|w| w.spin.omega).collect(),
        }
    }

    /// Yaw rate of robot `k`'s root body about its own up axis (what a gyro
    /// on it reads without noise), rad/s.
    pub fn yaw_rate(&self, k: usize) -> f64 {
        let rb = &self.physics.bodies[self.robots[k].bodies[0]];
        rb.angvel().dot(rb.rotation() * DVec3::Z)
    }

    /// The true values of what robot `k`'s filter estimates (None without a filter).
    pub fn true_planar(&self, k: usize) -> Option<PlanarSample> {
        let e = self.robots[k].estimator.as_ref()?;
        let r = &self.robots[k];
        let (_, q) = self.root_pose(k);
        let (yaw, _, _) = q.to_euler(rapier3d::glamx::EulerRot::ZYX);
        let v = DQuat::from_rotation_z(-yaw) * self.robot_velocity(k);
        let yaw_rate = self.yaw_rate(k);
        let deformable = e.model.formulation == crate::estimate::Formulation::Deformable;
        let mut lateral = [0.0; 2];
        for (i, &w) in e.wheels.iter().enumerate() {
            let axle = usize::from(e.model.p.wheels[i][0] < 0.0);
            lateral[axle] += r.wheels[w].out.fy;
        }
        let out = |f: &dyn Fn(&robot::WheelOutput) -> f64| -> Vec<f64> {
            e.wheels.iter().map(|&w| f(&r.wheels[w].out)).collect()
        };
        Some(PlanarSample {
            u: v.x,
            v: v.y,
            r: yaw_rate,
            slip: out(&|o| o.slip),
            slip_angle: out(&|o| o.slip_angle),
            force: out(&|o| if deformable { o.resistive_torque } else { o.fx }),
            lateral,
        })
    }

    /// Robot `k`'s (truth, estimate) of what its filter estimates, once
    /// the filter has an estimate (None without a filter or before).
    pub fn estimate_pair(&self, k: usize) -> Option<(PlanarSample, PlanarSample)> {
        let est = self.robots[k].estimator.as_ref()?.estimate()?;
        Some((self.true_planar(k)?, est))
    }

    fn run_estimators(&mut self) {
        if self.robots.iter().all(|r| r.estimator.is_none()) {
            return;
        }
        self.for_robots(
            |w, k| w.robots[k].estimator.is_some().then(|| w.truth(k)),
            |r, truth| {
                if let (Some(truth), Some(e)) = (truth, r.estimator.as_mut()) {
                    let torques: Vec<f64> = r.wheels.iter().map(|w| w.out.torque).collect();
                    e.update(&truth, &torques);
                }
            },
        );
    }

    /// Drive robot `k` with `controller` from now on: at every control tick it
    /// gets the robot's [`Observation`] and returns one torque per driven
    /// wheel (N m), in the robot's wheel order. Replaces the robot's drive.
    pub fn set_controller(&mut self, k: usize, controller: Box<dyn Controller + Send>) {
        self.robots[k].drive = Drive::controller(controller);
    }

    /// What robot `k`'s controller observes: the true state, or with
    /// `feed = "ekbf"` its estimator's view of it; the others within
    /// [`World::neighbour_range`].
    pub fn observe(&self, k: usize, fraction: f64) -> Observation {
        let views = self.team_views();
        self.observe_among(k, fraction, &views.grids())
    }

    /// Every robot's true position and, with `feed = "ekbf"`, its broadcast
    /// one (its dead-reckoned position where it has a filter, its true one
    /// otherwise): what the neighbour searches of one control tick run over.
    fn team_views(&self) -> TeamViews {
        let truth: Vec<[f64; 2]> = (0..self.robots.len())
            .map(|j| {
                let p = self.root_pose(j).0;
                [p.x, p.y]
            })
            .collect();
        let broadcast = (self.feed == crate::scenario::Feed::Ekbf).then(|| {
            self.robots
                .iter()
                .zip(&truth)
                .map(|(r, &t)| match &r.estimator {
                    Some(e) if e.filter.is_some() => e.pose.0,
                    _ => t,
                })
                .collect()
        });
        TeamViews {
            truth,
            broadcast,
            range: self.neighbour_range,
        }
    }

    /// [`World::observe`] with the tick's neighbour searches done once for
    /// the whole team.
    fn observe_among(&self, k: usize, fraction: f64, grids: &TeamGrids) -> Observation {
        let r = &self.robots[k];
        let mut near = Vec::new();
        grids.truth.within(k, &mut near);
        let (p, q) = self.root_pose(k);
        let v = self.robot_velocity(k);
        let (yaw, _, _) = q.to_euler(rapier3d::glamx::EulerRot::ZYX);
        let mut o = Observation {
            time: self.time(),
            position: [p.x, p.y],
            velocity: [v.x, v.y],
            heading: yaw,
            yaw_rate: self.yaw_rate(k),
            others: near.iter().map(|&j| grids.truth.position(j)).collect(),
            ..Default::default()
        };
        for (i, wd) in r.desc.wheels.iter().enumerate().filter(|(_, w)| w.driven) {
            let b = &r.desc.bodies[wd.body];
            let (t_max, set_point) = r.ground_limits(i, fraction);
            o.slip.push(r.wheels[i].out.slip);
            o.load.push(r.wheels[i].out.fz);
            o.left.push((b.frame.pos + b.frame.rot * wd.centre).y > 0.0);
            o.transmittable.push(t_max);
            o.slip_set_point.push(set_point);
        }
        if let Some(broadcast) = &grids.broadcast
            && let Some(e) = &self.robots[k].estimator
            && let Some(est) = e.estimate()
        {
            self.estimated_view(&mut o, e, &est, fraction);
            broadcast.within(k, &mut near);
            o.others = near.iter().map(|&j| broadcast.position(j)).collect();
        }
        self.gate_slip_mode(&mut o);
        o
    }

    /// Replace an observation's true values by what robot `k`'s estimator
    /// knows: dead-reckoned position and heading, estimated velocity and
    /// slips, the online characteristic's set-points and the static load
    /// (the others' broadcast positions are the caller's).
    fn estimated_view(
        &self,
        o: &mut Observation,
        e: &RobotEstimator,
        est: &PlanarSample,
        fraction: f64,
    ) {
        let (p, yaw) = e.pose;
        let (s, c) = yaw.sin_cos();
        o.position = p;
        o.heading = yaw;
        o.velocity = [c * est.u - s * est.v, s * est.u + c * est.v];
        o.yaw_rate = est.r;
        let static_load = e.model.p.mass * GRAVITY / e.model.wheels().max(1) as f64;
        for i in 0..o.slip.len().min(est.slip.len()) {
            o.slip[i] = est.slip[i];
            o.load[i] = static_load;
            let (t_max, set) = e.set_point(i, fraction, est.slip[i]);
            o.transmittable[i] = t_max;
            o.slip_set_point[i] = set;
        }
    }

    /// Below `slip_min_speed` slip mode may not engage: a skid-steered robot
    /// at rest turns by spinning its wheels against the scrub, with a slip
    /// near 1 whatever the torque, and a slip controller there would hold
    /// it still; with estimates, the slip at walking pace is noise over
    /// noise (the GPS speed moves u by tenths of m/s).
    fn gate_slip_mode(&self, o: &mut Observation) {
        if o.velocity[0].hypot(o.velocity[1]) < self.slip_min_speed {
            o.transmittable.iter_mut().for_each(|t| *t = f64::INFINITY);
        }
    }

    fn run_controllers(&mut self) {
        if !self
            .robots
            .iter()
            .any(|r| matches!(r.drive, Drive::Controller { .. }))
        {
            return;
        }
        let dt = self.control_every as f64 * self.dt;
        let views = self.team_views();
        let grids = views.grids();
        self.for_robots(
            |w, k| {
                matches!(w.robots[k].drive, Drive::Controller { .. })
                    .then(|| w.observe_among(k, w.set_point_fraction, &grids))
            },
            |r, obs| {
                if let (Some(obs), Drive::Controller { controller, torque }) = (obs, &mut r.drive) {
                    *torque = controller.command(&obs, dt);
                }
            },
        );
    }

    /// Simulated time, s.
    pub fn time(&self) -> f64 {
        self.tick as f64 * self.dt
    }

    /// Advance one physics tick (on the world's step pool: see
    /// [`World::on_pool`] to run a loop of them there).
    pub fn step(&mut self) -> Result<(), SimError> {
        self.on_pool(Self::step_on_pool)
    }

    fn step_on_pool(&mut self) -> Result<(), SimError> {
        let t = self.time();
        let t0 = std::time::Instant::now();
        if self.tick.is_multiple_of(self.sensor_every) {
            self.run_estimators();
        }
        let control = self.tick.is_multiple_of(self.control_every);
        if control {
            self.run_controllers();
        }
        if control {
            for r in &mut self.robots {
                r.control(t);
            }
        }
        let h = self.dt / self.substeps as f64;
        let mut t0 = {
            let now = std::time::Instant::now();
            self.profile.control_s += (now - t0).as_secs_f64();
            now
        };
        for _ in 0..self.substeps {
            let parallel = self.side_by_side();
            let (bodies, terrain) = (&self.physics.bodies, &self.terrain);
            let none = vec![(); self.robots.len()];
            each_robot(&mut self.robots, parallel, none, |r, ()| {
                r.compute_forces(bodies, terrain, h)
            });
            for r in &mut self.robots {
                r.write_forces(&mut self.physics.bodies, &mut self.physics.impulse_joints);
            }
            // Every wheel read the soil as the tick found it; now what
            // they pressed, in a fixed order.
            if let Some(ruts) = &mut self.terrain.ruts {
                for r in &mut self.robots {
                    let wheels = r.wheels.iter_mut().filter_map(|w| w.imprint.take());
                    for m in wheels {
                        ruts.press(&m);
                    }
                    for m in r.caster_imprints.iter_mut().filter_map(Option::take) {
                        ruts.press(&m);
                    }
                }
            }
            for d in &self.disturbances {
                if (d.on..d.off).contains(&self.tick) {
                    let rb = &mut self.physics.bodies[self.robots[d.robot].bodies[d.body]];
                    let w = rb.rotation() * d.torque;
                    rb.add_torque(w, false);
                    let work = w.dot(rb.angvel()) * h;
                    self.robots[d.robot].disturbance_work += work;
                }
            }
            let t1 = std::time::Instant::now();
            self.physics.step_with_events(&self.hooks, &());
            // Every body keeps rapier's default of no extra solver
            // iterations, so each solver substep is h / iterations.
            let solver = h / self.physics.integration_parameters.num_solver_iterations as f64;
            for r in &mut self.robots {
                r.read_holds(&self.physics.impulse_joints, solver);
            }
            let t2 = std::time::Instant::now();
            self.profile.terrasim_s += (t1 - t0).as_secs_f64();
            self.profile.rapier_s += (t2 - t1).as_secs_f64();
            t0 = t2;
        }
        self.tick += 1;
        let checked = self.check();
        self.profile.monitor_s += t0.elapsed().as_secs_f64();
        checked
    }

    fn check(&mut self) -> Result<(), SimError> {
        let time = self.time();
        for (k, r) in self.robots.iter().enumerate() {
            for &h in &r.bodies {
                let rb = &self.physics.bodies[h];
                let p = rb.translation();
                let v = rb.linvel();
                // A body more than a metre below the ground under it has
                // fallen through (the contact is never that deep).
                let ground = if p.is_finite() {
                    self.terrain.grid.height(p.x, p.y)
                } else {
                    0.0
                };
                let bad = if !p.is_finite() || !v.is_finite() || !rb.angvel().is_finite() {
                    Some("non-finite body state".to_string())
                } else if v.length() > 100.0 {
                    Some(format!("body speed {:.1} m/s exceeds 100 m/s", v.length()))
                } else if p.z < ground - 1.0 {
                    Some(format!(
                        "fell through the terrain (z = {:.2} m, ground {ground:.2} m below it)",
                        p.z
                    ))
                } else {
                    None
                };
                if let Some(what) = bad {
                    return Err(SimError::Diverged {
                        tick: self.tick,
                        time,
                        robot: r.name.clone(),
                        what,
                    });
                }
            }
            // Body masses are filled in by rapier's first step.
            if self.tick == 0 {
                continue;
            }
            let (energy, kinetic) = r.mechanical_energy(&self.physics.bodies);
            let root = &self.physics.bodies[r.bodies[0]];
            let p = root.translation();
            let reach = r.bodies.iter().fold(0.0f64, |m, &h| {
                let q = self.physics.bodies[h].translation();
                m.max(q.x.abs()).max(q.y.abs()).max(q.z.abs())
            });
            let reading = monitor::Reading {
                energy,
                kinetic,
                motor_work: r.work,
                motor_energy: r.energy,
                disturbance_work: r.disturbance_work,
                position: [p.x, p.y],
                joint_excess: r.joint_excess(&self.physics.bodies),
                reach,
                speed: root.linvel().length(),
            };
            if let Err(stop) = self.monitor.watch(k, &r.name, time, &reading) {
                return Err(SimError::Stopped {
                    tick: self.tick,
                    time,
                    robot: stop.robot,
                    what: stop.what,
                });
            }
        }
        Ok(())
    }

    /// Root body pose of robot `k`: (position m, orientation).
    pub fn root_pose(&self, k: usize) -> (DVec3, DQuat) {
        let rb = &self.physics.bodies[self.robots[k].bodies[0]];
        (rb.translation(), *rb.rotation())
    }

    /// Whole-robot CoM velocity of robot `k`, m/s.
    pub fn robot_velocity(&self, k: usize) -> DVec3 {
        let r = &self.robots[k];
        let mut p = DVec3::ZERO;
        let mut m = 0.0;
        // Masses from the description: rapier fills in rb.mass() only at the first step.
        for (&h, b) in r.bodies.iter().zip(&r.desc.bodies) {
            let rb = &self.physics.bodies[h];
            // rapier's linvel is the velocity of the body's centre of mass.
            p += rb.linvel() * b.mass;
            m += b.mass;
        }
        p / m
    }

    /// Pivot angles of robot `k`, rad.
    pub fn pivot_angles(&self, k: usize) -> Vec<f64> {
        self.robots[k].pivot_angles(&self.physics.bodies)
    }

    /// Pose of body `b` of robot `k` in the world.
    pub fn body_pose(&self, k: usize, b: usize) -> (DVec3, DQuat) {
        let rb = &self.physics.bodies[self.robots[k].bodies[b]];
        (rb.translation(), *rb.rotation())
    }
}
