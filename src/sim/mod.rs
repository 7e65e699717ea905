//! The simulated world and its tick loop: the only module that knows every
//! other. Per tick: wheel contact patches and tyre forces, drivetrain,
//! then one rapier step.

pub mod estimation;
mod hooks;
pub mod monitor;
mod robot;
pub mod stability;

use std::path::PathBuf;
use std::sync::Arc;

use rapier3d::glamx::{DQuat, DVec3};
use rapier3d::prelude::*;

pub use hooks::{ContactFilter, Role};
pub use robot::{GRAVITY, RobotSim, WheelOutput, WheelSim, d as to_f64};

use crate::control::{
    Controller, Dissipation, FormationController, LogWell, Observation, Obstacle, Pid,
    PotentialField, SlipController, Steering,
};
use crate::estimate::{GainFile, Model};
use crate::robot::{Frame, RobotDesc, UrdfError};
use crate::scenario::{DriveSpec, ObstacleSpec, Scenario};
use crate::sensors::{Sensors, Truth};
use crate::terrain::{BlockMax, SurfaceMap, Terrain, TerrainError, heightfield_collider};
use crate::tyre::{Soil, SoilLibrary, SoilWheel, SurfaceLibrary, SurfaceLibraryError, TyreModel};
pub use estimation::{PlanarSample, RobotEstimator};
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

/// A soil model built for one wheel size: (soil name, radius, width, model).
type SoilCache = Vec<(String, f64, f64, Arc<dyn TyreModel>)>;

/// The tyre model of every surface for one robot's wheels.
fn models_for(
    kinds: &[SurfaceKind],
    desc: &RobotDesc,
    cache: &mut SoilCache,
) -> Result<Vec<Arc<dyn TyreModel>>, String> {
    let w0 = &desc.wheels[0];
    kinds
        .iter()
        .map(|k| match k {
            SurfaceKind::Hard(m) => Ok(m.clone()),
            SurfaceKind::Soil(soil) => {
                if desc
                    .wheels
                    .iter()
                    .any(|w| w.radius != w0.radius || w.width != w0.width)
                {
                    return Err(format!(
                        "{}: wheels of one size on soil (terrasim builds one soil table per robot)",
                        desc.file.display()
                    ));
                }
                Ok(soil_model(soil, w0.radius, w0.width, cache))
            }
        })
        .collect()
}

/// Per caster, per surface: the soil's law for the caster ball (`None` on
/// hard ground).
type CasterModels = Vec<Vec<Option<Arc<dyn TyreModel>>>>;

/// Per caster of `desc`, per surface: the soil's law for the caster ball,
/// `None` on hard ground. The ball is taken as a rigid wheel of its radius
/// whose width gives the same front contact area at the static sinkage: a
/// ball sunk z touches a half disc of area pi r z, a wheel of width b about
/// b sqrt(2 r z), so b = pi sqrt(r z / 2), found by iterating the sinkage
/// of the direct Wong-Reece solution at the mean static load per contact.
fn caster_models_for(
    kinds: &[SurfaceKind],
    desc: &RobotDesc,
    cache: &mut SoilCache,
) -> CasterModels {
    let load = desc.static_contact_load();
    desc.casters
        .iter()
        .map(|c| {
            kinds
                .iter()
                .map(|k| match k {
                    SurfaceKind::Hard(_) => None,
                    SurfaceKind::Soil(soil) => {
                        let mut b = c.radius;
                        for _ in 0..6 {
                            let m = crate::tyre::WongReece::new(soil.clone(), c.radius, b);
                            match m.sinkage_for_load(load, 0.0) {
                                Some(z) => b = std::f64::consts::PI * (c.radius * z / 2.0).sqrt(),
                                None => break,
                            }
                        }
                        // Rounded so the table cache sees one width per soil.
                        let b = (b * 1e6).round() / 1e6;
                        Some(soil_model(soil, c.radius, b, cache))
                    }
                })
                .collect()
        })
        .collect()
}

/// The tabulated soil model of a wheel size, built once per run.
fn soil_model(soil: &Soil, radius: f64, width: f64, cache: &mut SoilCache) -> Arc<dyn TyreModel> {
    if let Some(m) = cache
        .iter()
        .find(|c| c.0 == soil.name && c.1 == radius && c.2 == width)
    {
        return m.3.clone();
    }
    let m: Arc<dyn TyreModel> = Arc::new(SoilWheel::new(soil.clone(), radius, width));
    cache.push((soil.name.clone(), radius, width, m.clone()));
    m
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
    /// Extra torques from the scenario: (robot, body, torque in body axes, start tick, end tick).
    disturbances: Vec<(usize, usize, DVec3, u64, u64)>,
    hooks: ContactFilter,
    /// Wall time spent per stage so far.
    pub profile: StepProfile,
    /// Controller of each robot with a formation drive (the scenario's
    /// `[formation]` stack, or one set with [`World::set_controller`]).
    controllers: Vec<Option<Box<dyn Controller + Send>>>,
    /// Slip set-point as a fraction of the peak slip.
    set_point_fraction: f64,
    /// Ground speed below which slip mode may not engage, m/s.
    slip_min_speed: f64,
    /// Sensors and filter of each robot (scenarios with an `[estimator]`).
    pub estimators: Vec<Option<RobotEstimator>>,
    /// Physics ticks per sensor sample.
    pub sensor_every: u64,
    /// What the formation controllers observe.
    pub feed: crate::scenario::Feed,
    /// The run's watch over its own physics (`[monitor]`).
    pub monitor: Monitor,
    /// Physics substeps per tick: the tick `dt` split so that each substep
    /// is within the stable step of every robot's force element.
    pub substeps: u32,
    /// The smallest stable step over the robots, and what sets it.
    pub stable_step: StableStep,
}

/// Wall time spent in each stage of the tick (for the benchmark).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct StepProfile {
    /// terrasim's contact, tyre and drivetrain work, s.
    pub terrasim_s: f64,
    /// rapier's step, s.
    pub rapier_s: f64,
}

impl World {
    /// Build the world a scenario describes.
    pub fn build(s: &Scenario) -> Result<Self, SimError> {
        let grid = s.terrain.build(&s.file)?;
        let surfaces = SurfaceMap::with_labels(
            &s.surface,
            &s.file,
            [grid.x0, grid.y0],
            [grid.size_x(), grid.size_y()],
        )?;
        let lib = SurfaceLibrary::load(&s.resolve(&s.surface_library))?;
        let soils = match &s.soil_library {
            Some(p) => Some(SoilLibrary::load(&s.resolve(p))?),
            None => None,
        };
        let kinds = surfaces
            .names
            .iter()
            .map(|n| match (lib.get(n), &soils) {
                (Ok(x), _) => Ok(SurfaceKind::Hard(x.model.clone())),
                (Err(_), Some(sl)) if sl.get(n).is_ok() => {
                    Ok(SurfaceKind::Soil(sl.get(n).expect("checked").clone()))
                }
                (Err(e), None) => Err(SimError::from(e)),
                (Err(_), Some(sl)) => Err(SimError::Field(crate::input::FieldError {
                    file: s.file.clone(),
                    field: "surface".into(),
                    expected: format!(
                        "names from {} ({}) or {} ({}), got `{n}`",
                        lib.file.display(),
                        lib.names().collect::<Vec<_>>().join(", "),
                        sl.file.display(),
                        sl.names().collect::<Vec<_>>().join(", ")
                    ),
                })),
            })
            .collect::<Result<Vec<_>, _>>()?;
        let terrain = Terrain { grid, surfaces };

        let mut physics = PhysicsWorld::new();
        physics.gravity = Vector::new(0.0, 0.0, -GRAVITY as f32);
        physics.integration_parameters.dt = s.dt as f32;
        physics.integration_parameters.num_solver_iterations = s.solver_iterations;
        let ground = physics.insert_body(RigidBodyBuilder::fixed());
        let mut stable = StableStep {
            dt: f64::INFINITY,
            element: String::new(),
        };
        physics.insert_collider(
            heightfield_collider(&terrain.grid)
                .friction(0.5)
                .user_data(hooks::tag(Role::Terrain, 0)),
            Some(ground),
        );

        let field = |field: String, expected: String| {
            SimError::Field(crate::input::FieldError {
                file: s.file.clone(),
                field,
                expected,
            })
        };
        let mut robots = Vec::new();
        let mut soil_cache = Vec::new();
        // Per URDF, once: the description and its casters' soil laws (the
        // ball's width fixed point is a few ms per soil).
        let mut cache: Vec<(PathBuf, Arc<RobotDesc>, CasterModels)> = Vec::new();
        for (k, r) in s.robot.iter().enumerate() {
            let path = s.resolve(&r.urdf);
            let (desc, caster_models) = match cache.iter().find(|(p, _, _)| *p == path) {
                Some((_, d, c)) => (d.clone(), c.clone()),
                None => {
                    let d = Arc::new(RobotDesc::load(&path)?);
                    let c = caster_models_for(&kinds, &d, &mut soil_cache);
                    cache.push((path.clone(), d.clone(), c.clone()));
                    (d, c)
                }
            };
            let n_driven = desc.wheels.iter().filter(|w| w.driven).count();
            let (name, len) = match &r.drive {
                DriveSpec::Torque { torque } => ("torque", torque.len()),
                DriveSpec::Schedule { points } => ("points[0]", points[0].len() - 1),
                DriveSpec::Speed { target, .. } => ("target", target.len()),
                DriveSpec::Formation {} => ("mode", n_driven),
            };
            if len != n_driven {
                return Err(field(
                    format!("robot[{k}].drive.{name}"),
                    format!(
                        "one value per driven wheel of {} ({n_driven}), found {len}",
                        path.display()
                    ),
                ));
            }
            let root = place(&desc, &terrain, r.position, r.yaw_deg.to_radians());
            check_start(s, k, &desc, &root, &terrain)?;
            let models = models_for(&kinds, &desc, &mut soil_cache)
                .map_err(|e| field(format!("robot[{k}].urdf"), e))?;
            let st = stability::stable_step(&desc, &models);
            if st.dt < stable.dt {
                stable = StableStep {
                    dt: st.dt,
                    element: format!("robot `{}`: {}", r.name, st.element),
                };
            }
            robots.push(RobotSim::insert(
                k as u32,
                &r.name,
                desc,
                root,
                r.drive.clone(),
                models,
                caster_models,
                ground,
                &mut physics,
            ));
        }
        for o in &s.obstacle {
            let (shape, pos, yaw, h) = match o {
                ObstacleSpec::Box {
                    position,
                    size,
                    yaw_deg,
                } => (
                    ColliderBuilder::cuboid(
                        size[0] as f32 / 2.0,
                        size[1] as f32 / 2.0,
                        size[2] as f32 / 2.0,
                    ),
                    *position,
                    yaw_deg.to_radians(),
                    size[2],
                ),
                ObstacleSpec::Cylinder {
                    position,
                    radius,
                    height,
                } => (
                    ColliderBuilder::cylinder(*height as f32 / 2.0, *radius as f32)
                        .rotation(Vector::new(std::f32::consts::FRAC_PI_2, 0.0, 0.0)),
                    *position,
                    0.0,
                    *height,
                ),
            };
            let z = terrain.grid.height(pos[0], pos[1]) + h / 2.0;
            let body = physics.insert_body(RigidBodyBuilder::fixed().pose(Pose::from_parts(
                Vector::new(pos[0] as f32, pos[1] as f32, z as f32),
                DQuat::from_rotation_z(yaw).as_quat(),
            )));
            physics.insert_collider(
                shape.friction(0.5).user_data(hooks::tag(Role::Obstacle, 0)),
                Some(body),
            );
        }
        let mut disturbances = Vec::new();
        for (k, dspec) in s.disturbance.iter().enumerate() {
            let ri = s
                .robot
                .iter()
                .position(|r| r.name == dspec.robot)
                .expect("validated");
            let bi = robots[ri]
                .desc
                .bodies
                .iter()
                .position(|b| b.name == dspec.link)
                .ok_or_else(|| {
                    field(
                        format!("disturbance[{k}].link"),
                        format!(
                            "the root link of one of robot `{}`'s bodies, got `{}`",
                            dspec.robot, dspec.link
                        ),
                    )
                })?;
            let t0 = (dspec.window[0] / s.dt).round() as u64;
            let t1 = (dspec.window[1] / s.dt).round() as u64;
            disturbances.push((ri, bi, DVec3::from_array(dspec.torque), t0, t1));
        }
        let controllers = robots
            .iter()
            .map(|r| match (&r.drive, &s.formation) {
                (DriveSpec::Formation {}, Some(f)) => Some(Box::new(formation_controller(
                    f,
                    &s.obstacle,
                    r.desc.wheels.iter().filter(|w| w.driven).count(),
                ))
                    as Box<dyn Controller + Send>),
                _ => None,
            })
            .collect();
        let estimators = match &s.estimator {
            None => vec![None; robots.len()],
            Some(e) => {
                let mut v = Vec::new();
                for (k, r) in robots.iter().enumerate() {
                    let model = Model {
                        p: estimation::planar_params(&r.desc),
                        formulation: e.formulation,
                        order: e.order,
                    };
                    let dt = 1.0 / s.sensors.rate_hz;
                    let gain = GainFile::load(&s.resolve(&e.gain), &model, dt, s.gps_every())?;
                    v.push(Some(RobotEstimator {
                        sensors: Sensors::new(
                            s.sensors,
                            r.desc.wheels.len(),
                            s.seed.wrapping_add(1000 + k as u64),
                        ),
                        filter: None,
                        gains: gain.matrices(),
                        model,
                        wheels: (0..r.desc.wheels.len())
                            .filter(|&i| r.desc.wheels[i].driven)
                            .collect(),
                        last: None,
                        pose: ([0.0; 2], 0.0),
                        dt,
                        characteristics: vec![
                            crate::estimate::Characteristic::new(
                                e.characteristic_bin,
                                e.characteristic_samples,
                                e.characteristic_span
                            );
                            r.desc.wheels.iter().filter(|w| w.driven).count()
                        ],
                        // Only read with estimator = "ekbf", which requires it.
                        fallback_set_point: e.fallback_set_point.unwrap_or(f64::NAN),
                        gps_blend: e.gps_blend,
                        odometry: e.odometry,
                    }));
                }
                v
            }
        };
        let extent = [
            terrain.grid.x0,
            terrain.grid.y0,
            terrain.grid.x0 + terrain.grid.size_x(),
            terrain.grid.y0 + terrain.grid.size_y(),
        ];
        let monitor = Monitor::new(s.monitor, extent, robots.len());
        // A tick longer than the stable step is split into substeps; the
        // controllers, sensors and recorder still run per tick.
        let substeps = (s.dt / stable.dt).ceil().clamp(1.0, 1e6) as u32;
        physics.integration_parameters.dt = (s.dt / substeps as f64) as f32;
        let block_max = BlockMax::new(&terrain.grid);
        let grid_copy = terrain.grid.clone();
        Ok(Self {
            physics,
            terrain,
            surfaces: kinds,
            robots,
            dt: s.dt,
            tick: 0,
            control_every: s.control_every(),
            disturbances,
            hooks: ContactFilter {
                terrain: block_max,
                grid: grid_copy,
            },
            profile: StepProfile::default(),
            controllers,
            set_point_fraction: s.formation.as_ref().map_or(0.9, |f| f.set_point_fraction),
            slip_min_speed: s.formation.as_ref().map_or(0.0, |f| f.slip_min_speed),
            estimators,
            sensor_every: s.sensor_every(),
            feed: s
                .formation
                .as_ref()
                .map_or(Default::default(), |f| f.estimator),
            monitor,
            substeps,
            stable_step: stable,
        })
    }

    /// The true state robot `k`'s sensors see (its root body).
    pub fn truth(&self, k: usize) -> Truth {
        let rb = &self.physics.bodies[self.robots[k].bodies[0]];
        Truth {
            time: self.time(),
            position: robot::d(rb.center_of_mass()).to_array(),
            rotation: estimation::rotation_rows(rb.rotation().as_dquat()),
            velocity: robot::d(rb.linvel()).to_array(),
            angular_velocity: robot::d(rb.angvel()).to_array(),
            wheel_speed: self.robots[k].wheels.iter().map(|w| w.spin.omega).collect(),
        }
    }

    /// Yaw rate of robot `k`'s root body about its own up axis (what a gyro
    /// on it reads without noise), rad/s.
    pub fn yaw_rate(&self, k: usize) -> f64 {
        let rb = &self.physics.bodies[self.robots[k].bodies[0]];
        robot::d(rb.angvel()).dot(rb.rotation().as_dquat() * DVec3::Z)
    }

    /// The true values of what robot `k`'s filter estimates (None without a filter).
    pub fn true_planar(&self, k: usize) -> Option<PlanarSample> {
        let e = self.estimators[k].as_ref()?;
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

    fn run_estimators(&mut self) {
        for k in 0..self.robots.len() {
            if self.estimators[k].is_none() {
                continue;
            }
            let truth = self.truth(k);
            let torques: Vec<f64> = self.robots[k].wheels.iter().map(|w| w.out.torque).collect();
            self.estimators[k]
                .as_mut()
                .expect("checked")
                .update(&truth, &torques);
        }
    }

    /// Drive robot `k` with `controller` from now on: at every control tick it
    /// gets the robot's [`Observation`] and returns one torque per driven
    /// wheel (N m), in the robot's wheel order. Replaces the robot's drive.
    pub fn set_controller(&mut self, k: usize, controller: Box<dyn Controller + Send>) {
        self.robots[k].drive = DriveSpec::Formation {};
        self.controllers[k] = Some(controller);
    }

    /// Observation of robot `k` from the true state (the estimator issue will
    /// substitute estimates).
    pub fn observe(&self, k: usize, fraction: f64) -> Observation {
        let r = &self.robots[k];
        let (p, q) = self.root_pose(k);
        let v = self.robot_velocity(k);
        let (yaw, _, _) = q.to_euler(rapier3d::glamx::EulerRot::ZYX);
        let mut o = Observation {
            time: self.time(),
            position: [p.x, p.y],
            velocity: [v.x, v.y],
            heading: yaw,
            yaw_rate: self.yaw_rate(k),
            others: (0..self.robots.len())
                .filter(|&j| j != k)
                .map(|j| {
                    let p = self.root_pose(j).0;
                    [p.x, p.y]
                })
                .collect(),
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
        if self.feed == crate::scenario::Feed::Ekbf
            && let Some(e) = &self.estimators[k]
            && let Some(est) = e.estimate()
        {
            self.estimated_view(&mut o, k, e, &est, fraction);
        }
        self.gate_slip_mode(&mut o);
        o
    }

    /// Replace an observation's true values by what robot `k`'s estimator
    /// knows: dead-reckoned position and heading, estimated velocity and
    /// slips, the online characteristic's set-points, the static load, and
    /// the others' dead-reckoned positions (as if broadcast).
    fn estimated_view(
        &self,
        o: &mut Observation,
        k: usize,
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
        o.others = (0..self.robots.len())
            .filter(|&j| j != k)
            .map(|j| match &self.estimators[j] {
                Some(ej) if ej.filter.is_some() => ej.pose.0,
                _ => {
                    let p = self.root_pose(j).0;
                    [p.x, p.y]
                }
            })
            .collect();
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

    fn run_controllers(&mut self, _t: f64) {
        let dt = self.control_every as f64 * self.dt;
        for k in 0..self.robots.len() {
            if self.controllers[k].is_none() {
                continue;
            }
            let fraction = self.set_point_fraction;
            let obs = self.observe(k, fraction);
            let torques = self.controllers[k]
                .as_mut()
                .expect("checked")
                .command(&obs, dt);
            self.robots[k].formation_torque = torques;
        }
    }

    /// Simulated time, s.
    pub fn time(&self) -> f64 {
        self.tick as f64 * self.dt
    }

    /// Advance one physics tick.
    pub fn step(&mut self) -> Result<(), SimError> {
        let t = self.time();
        let t0 = std::time::Instant::now();
        if self.tick.is_multiple_of(self.sensor_every) {
            self.run_estimators();
        }
        let control = self.tick.is_multiple_of(self.control_every);
        if control {
            self.run_controllers(t);
        }
        if control {
            for r in &mut self.robots {
                r.control(t);
            }
        }
        let h = self.dt / self.substeps as f64;
        let mut t0 = t0;
        for _ in 0..self.substeps {
            for r in &mut self.robots {
                r.apply_forces(
                    &mut self.physics.bodies,
                    &mut self.physics.impulse_joints,
                    &self.terrain,
                    h,
                );
            }
            for &(ri, bi, torque, on, off) in &self.disturbances {
                if (on..off).contains(&self.tick) {
                    let rb = &mut self.physics.bodies[self.robots[ri].bodies[bi]];
                    let w = rb.rotation().as_dquat() * torque;
                    rb.add_torque(robot::f(w), false);
                    let work = w.dot(robot::d(rb.angvel())) * h;
                    self.robots[ri].disturbance_work += work;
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
        self.check()
    }

    fn check(&mut self) -> Result<(), SimError> {
        let time = self.time();
        for (k, r) in self.robots.iter().enumerate() {
            for &h in &r.bodies {
                let rb = &self.physics.bodies[h];
                let p = robot::d(rb.translation());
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
            let p = robot::d(self.physics.bodies[r.bodies[0]].translation());
            let reading = monitor::Reading {
                energy,
                kinetic,
                motor_work: r.work,
                motor_energy: r.energy,
                disturbance_work: r.disturbance_work,
                position: [p.x, p.y],
                joint_excess: r.joint_excess(&self.physics.bodies),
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
        (robot::d(rb.translation()), rb.rotation().as_dquat())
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
            p += robot::d(rb.linvel()) * b.mass;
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
        (robot::d(rb.translation()), rb.rotation().as_dquat())
    }
}

/// The controller stack a `[formation]` table describes, for a robot with
/// `n_driven` driven wheels among the scenario's obstacles.
fn formation_controller(
    f: &crate::scenario::FormationSpec,
    obstacles: &[ObstacleSpec],
    n_driven: usize,
) -> FormationController {
    let well = |w: &crate::scenario::WellSpec| LogWell {
        gain: w.gain,
        rest: w.rest,
        range: w.range,
    };
    FormationController {
        field: PotentialField {
            leaders: f.leaders(),
            leader_well: well(&f.leader_well),
            pair_well: well(&f.pair_well),
            obstacles: f
                .obstacle_potential
                .map(|p| {
                    obstacles
                        .iter()
                        .map(|o| Obstacle {
                            shape: o.footprint(),
                            gain: p.gain,
                            influence: p.influence,
                        })
                        .collect()
                })
                .unwrap_or_default(),
            dissipation: Dissipation {
                gain: f.dissipation_gain,
                n: f.dissipation_n,
                m: f.dissipation_m,
            },
        },
        steering: Steering {
            torque_per_force: f.torque_per_force,
            max_torque: f.max_side_torque,
            pid: Pid::new(f.steering.kp, f.steering.ki, f.steering.kd, [-1.0, 1.0]),
            reverse_angle: f.reverse_angle_deg.to_radians(),
            reversing: false,
        },
        slip: if f.slip_control {
            (0..n_driven)
                .map(|_| SlipController {
                    set_point: 0.0,
                    pid: Pid::new(
                        f.slip_pid.kp,
                        f.slip_pid.ki,
                        f.slip_pid.kd,
                        [0.0, f.max_side_torque],
                    ),
                    active: false,
                    direction: 1.0,
                })
                .collect()
        } else {
            vec![]
        },
    }
}

/// A robot's start must put all of it on the terrain and clear of every
/// obstacle: an error naming `robot[k].position` otherwise.
fn check_start(
    s: &Scenario,
    k: usize,
    desc: &RobotDesc,
    root: &Frame,
    terrain: &Terrain,
) -> Result<(), SimError> {
    let g = &terrain.grid;
    let (x0, y0) = (g.x0, g.y0);
    let (x1, y1) = (x0 + g.size_x(), y0 + g.size_y());
    let err = |expected: String| {
        SimError::Field(crate::input::FieldError {
            file: s.file.clone(),
            field: format!("robot[{k}].position"),
            expected,
        })
    };
    // Ground contacts (wheel and caster centres, a radius each way) and the
    // corners of every collision box, in the world plane.
    let mut reach: f64 = 0.0;
    let contact = |link: &str, body: usize, centre: DVec3, radius: f64| {
        let b = &desc.bodies[body];
        (link.to_string(), b.frame.pos + b.frame.rot * centre, radius)
    };
    let mut points: Vec<(String, DVec3, f64)> = desc
        .wheels
        .iter()
        .map(|w| contact(&w.link, w.body, w.centre, w.radius))
        .chain(
            desc.casters
                .iter()
                .map(|c| contact(&c.link, c.body, c.centre, c.radius)),
        )
        .collect();
    for b in &desc.bodies {
        for sh in &b.collisions {
            if let crate::robot::urdf::Geometry::Box(size) = sh.geometry {
                let f = b.frame.mul(&sh.frame);
                for corner in 0..4 {
                    let sx = if corner & 1 == 0 { -0.5 } else { 0.5 };
                    let sy = if corner & 2 == 0 { -0.5 } else { 0.5 };
                    let p = f.pos + f.rot * DVec3::new(sx * size[0], sy * size[1], 0.0);
                    points.push((b.name.clone(), p, 0.0));
                }
            }
        }
    }
    for (name, p, radius) in &points {
        let w = root.pos + root.rot * *p;
        reach = reach.max((w.x - root.pos.x).hypot(w.y - root.pos.y) + radius);
        let inside =
            w.x - radius >= x0 && w.x + radius <= x1 && w.y - radius >= y0 && w.y + radius <= y1;
        if !inside {
            return Err(err(format!(
                "a start with the whole robot on the terrain (x {x0}..{x1}, y {y0}..{y1} m); \
                 `{name}` of {} would stand at ({:.2}, {:.2})",
                desc.file.display(),
                w.x,
                w.y
            )));
        }
    }
    for (i, o) in s.obstacle.iter().enumerate() {
        let (clear, _) = o.footprint().clearance([root.pos.x, root.pos.y]);
        if clear < reach {
            return Err(err(format!(
                "a start clear of every obstacle: the robot reaches {reach:.2} m from its \
                 position, obstacle[{i}] is {clear:.2} m from it"
            )));
        }
    }
    Ok(())
}

/// Root frame that puts a robot's wheels on the terrain at (x, y) with heading
/// `yaw`: the highest wheel contact decides, lowered by the static tyre deflection.
fn place(desc: &RobotDesc, terrain: &Terrain, xy: [f64; 2], yaw: f64) -> Frame {
    let rot = DQuat::from_rotation_z(yaw);
    let base = DVec3::new(xy[0], xy[1], 0.0);
    // (carrier body, centre in its frame, radius) of every ground contact.
    let contacts: Vec<(usize, DVec3, f64)> = desc
        .wheels
        .iter()
        .map(|w| (w.body, w.centre, w.radius))
        .chain(desc.casters.iter().map(|c| (c.body, c.centre, c.radius)))
        .collect();
    let mut z: f64 = f64::NEG_INFINITY;
    for &(body, centre, radius) in &contacts {
        let b = &desc.bodies[body];
        let c = rot * (b.frame.pos + b.frame.rot * centre);
        let p = base + c;
        z = z.max(terrain.grid.height(p.x, p.y) + radius - c.z);
    }
    let contacts = contacts.len() as f64;
    let deflection = desc.total_mass() * GRAVITY / (contacts * desc.tyre.radial_stiffness);
    Frame {
        rot,
        pos: DVec3::new(xy[0], xy[1], z - deflection),
    }
}
