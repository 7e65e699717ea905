//! Building a world from a scenario, in two stages as MuJoCo compiles a
//! model before it makes its data: [`compile`] reads every file the scenario
//! names (heights, the surface and soil libraries, the URDFs, the gain
//! files) and checks the scenario against them, with no rapier state; it is
//! all `terrasim check` runs, so `check` accepts exactly what `run` accepts.
//! [`World::build`] then inserts the ground, the robots (each with its drive
//! and estimator), the obstacles and the disturbances into a rapier world.

mod controllers;
mod estimators;
mod ground;
mod start;

use std::path::PathBuf;
use std::sync::Arc;

use rapier3d::glamx::{DQuat, DVec3};
use rapier3d::prelude::*;

pub use ground::CasterModels;

use super::hooks::{self, ContactFilter, Role};
use super::{Monitor, RobotSim, SimError, StableStep, StepProfile, SurfaceKind, World, stability};
use crate::GRAVITY;
use crate::estimate::{GainFile, Model};
use crate::input::{Check, FieldError};
use crate::robot::{Frame, RobotDesc};
use crate::scenario::{DriveSpec, ObstacleSpec, RobotSpec, Scenario};
use crate::terrain::{BlockMax, Terrain, heightfield_collider};
use crate::tyre::TyreModel;

/// A scenario compiled against the files it names: everything a world is
/// built from, every cross-file check passed.
pub struct Compiled {
    /// The terrain.
    pub terrain: Terrain,
    /// What each surface index of the terrain is.
    pub surfaces: Vec<SurfaceKind>,
    /// Each robot, in scenario order.
    pub robots: Vec<RobotPlan>,
    /// The disturbances, resolved to robot and body indices.
    pub disturbances: Vec<Disturbance>,
    /// The smallest stable step over the robots, and what sets it.
    pub stable_step: StableStep,
    /// What the scenario asks that the robots cannot do (open-loop torques
    /// beyond a motor's limit, clamped to it), reported with the run's
    /// monitor warnings.
    pub warnings: Vec<super::Warning>,
}

/// One robot, compiled: its description, start and ground laws.
pub struct RobotPlan {
    /// Its description (shared between robots of one URDF).
    pub desc: Arc<RobotDesc>,
    /// Its root frame at the start, on the terrain.
    pub root: Frame,
    /// Its wheels' tyre law per surface index.
    pub models: Vec<Arc<dyn TyreModel>>,
    /// Per caster, per surface: the caster ball's soil law (`None` on hard ground).
    pub caster_models: CasterModels,
    /// Its filter model and gain file (scenarios with an `[estimator]`).
    pub estimator: Option<(Model, GainFile)>,
}

/// A constant torque on one body of a robot over a window of ticks.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Disturbance {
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

/// Read every file `s` names and check the scenario against them.
pub fn compile(s: &Scenario) -> Result<Compiled, SimError> {
    let (terrain, surfaces) = ground::ground(s)?;
    let mut soil_cache = Vec::new();
    // Per URDF, once: the description and its casters' soil laws (the
    // ball's width fixed point is a few ms per soil).
    let mut urdfs: Vec<(PathBuf, Arc<RobotDesc>, CasterModels)> = Vec::new();
    let mut robots = Vec::new();
    let mut warnings = Vec::new();
    let mut stable_step = StableStep {
        dt: f64::INFINITY,
        element: String::new(),
    };
    for (k, r) in s.robot.iter().enumerate() {
        let path = s.resolve(&r.urdf);
        let (desc, caster_models) = match urdfs.iter().find(|(p, _, _)| *p == path) {
            Some((_, d, c)) => (d.clone(), c.clone()),
            None => {
                let d = Arc::new(RobotDesc::load(&path)?);
                let c = ground::caster_models_for(&surfaces, &d, &mut soil_cache);
                urdfs.push((path.clone(), d.clone(), c.clone()));
                (d, c)
            }
        };
        check_drive(&Check::new(&s.file), k, r, &desc)?;
        warnings.extend(beyond_motor(k, r, &desc));
        let root = start::place(&desc, &terrain, r.position, r.yaw_deg.to_radians());
        start::check_start(s, k, &desc, &root, &terrain)?;
        let models = ground::models_for(&surfaces, &desc, &mut soil_cache)
            .map_err(|e| Check::new(&s.file).err(format!("robot[{k}].urdf"), e))?;
        let st = stability::stable_step(&desc, &models);
        if st.dt < stable_step.dt {
            stable_step = StableStep {
                dt: st.dt,
                element: format!("robot `{}`: {}", r.name, st.element),
            };
        }
        robots.push(RobotPlan {
            desc,
            root,
            models,
            caster_models,
            estimator: None,
        });
    }
    let disturbances = disturbances(s, &robots)?;
    if let Some(e) = &s.estimator {
        for p in &mut robots {
            p.estimator = Some(estimators::gain(s, e, &p.desc)?);
        }
    }
    Ok(Compiled {
        terrain,
        surfaces,
        robots,
        disturbances,
        stable_step,
        warnings,
    })
}

/// An open-loop drive asking more torque than the motor gives: the motor
/// clamps it, and the run says so once (the largest such value).
fn beyond_motor(k: usize, r: &RobotSpec, desc: &RobotDesc) -> Option<super::Warning> {
    let limit = desc.drive.torque_limit;
    let (field, values): (&str, Vec<f64>) = match &r.drive {
        DriveSpec::Torque { torque } => ("torque", torque.clone()),
        DriveSpec::Schedule { points } => (
            "points",
            points.iter().flat_map(|p| p[1..].to_vec()).collect(),
        ),
        DriveSpec::Speed { cap, .. } => ("cap", vec![*cap]),
        DriveSpec::Formation {} => return None,
    };
    let worst = values.iter().map(|v| v.abs()).fold(0.0, f64::max);
    (worst > limit).then(|| super::Warning {
        robot: r.name.clone(),
        kind: "drive_beyond_motor",
        first_s: 0.0,
        ticks: 0,
        worst,
        detail: format!(
            "robot[{k}].drive.{field} asks up to {worst} N m, beyond the motor's torque limit \
             of {limit} N m ({}): the motor gives at most its limit",
            desc.file.display()
        ),
    })
}

/// A drive must give one value per driven wheel of the robot's URDF (or
/// one for all).
fn check_drive(c: &Check, k: usize, r: &RobotSpec, desc: &RobotDesc) -> Result<(), FieldError> {
    let n_driven = desc.wheels.iter().filter(|w| w.driven).count();
    let (name, len) = match &r.drive.for_wheels(n_driven) {
        DriveSpec::Torque { torque } => ("torque", torque.len()),
        DriveSpec::Schedule { points } => ("points[0]", points[0].len() - 1),
        DriveSpec::Speed { target, .. } => ("target", target.len()),
        DriveSpec::Formation {} => ("mode", n_driven),
    };
    c.ensure(len == n_driven, format!("robot[{k}].drive.{name}"), || {
        format!(
            "one value per driven wheel of {} ({n_driven}) or one for all, found {len}",
            desc.file.display()
        )
    })
}

/// Each disturbance's robot and body (the link must be the root link of one
/// of the robot's bodies) and its window in ticks.
fn disturbances(s: &Scenario, robots: &[RobotPlan]) -> Result<Vec<Disturbance>, FieldError> {
    let mut out = Vec::new();
    for (k, d) in s.disturbance.iter().enumerate() {
        let robot = s
            .robot
            .iter()
            .position(|r| r.name == d.robot)
            .expect("validated");
        let body = robots[robot]
            .desc
            .bodies
            .iter()
            .position(|b| b.name == d.link);
        let Some(body) = body else {
            return Err(Check::new(&s.file).err(
                format!("disturbance[{k}].link"),
                format!(
                    "the root link of one of robot `{}`'s bodies, got `{}`",
                    d.robot, d.link
                ),
            ));
        };
        out.push(Disturbance {
            robot,
            body,
            torque: DVec3::from_array(d.torque),
            on: (d.window[0] / s.dt).round() as u64,
            off: (d.window[1] / s.dt).round() as u64,
        });
    }
    Ok(out)
}

impl World {
    /// Build the world a scenario describes: [`compile`], then [`World::from_compiled`].
    pub fn build(s: &Scenario) -> Result<Self, SimError> {
        Self::from_compiled(s, compile(s)?)
    }

    /// Insert a compiled scenario into a new rapier world, stepped on one
    /// thread ([`World::set_threads`] for more).
    pub fn from_compiled(s: &Scenario, c: Compiled) -> Result<Self, SimError> {
        let (mut physics, ground) = physics(s, &c.terrain);
        let robots: Vec<RobotSim> = c
            .robots
            .into_iter()
            .enumerate()
            .map(|(k, plan)| {
                let spec = &s.robot[k];
                let drive = controllers::drive(s, &spec.drive, &plan.desc);
                let estimator = plan
                    .estimator
                    .as_ref()
                    .map(|(model, gain)| estimators::estimator(s, k, &plan.desc, model, gain));
                RobotSim::insert(
                    k as u32,
                    &spec.name,
                    plan,
                    drive,
                    estimator,
                    ground,
                    &mut physics,
                )
            })
            .collect();
        for o in &s.obstacle {
            insert_obstacle(o, &c.terrain, &mut physics);
        }
        let g = &c.terrain.grid;
        let extent = [g.x0, g.y0, g.x0 + g.size_x(), g.y0 + g.size_y()];
        // A tick longer than the stable step is split into substeps; the
        // controllers, sensors and recorder still run per tick.
        let substeps = (s.dt / c.stable_step.dt).ceil().clamp(1.0, 1e6) as u32;
        physics.integration_parameters.dt = s.dt / substeps as f64;
        // rapier moves the bodies once per solver iteration of a substep.
        let position_step = physics.integration_parameters.dt
            / physics.integration_parameters.num_solver_iterations.max(1) as f64;
        let mut monitor = Monitor::new(s.monitor, extent, robots.len(), position_step);
        monitor.warnings.extend(c.warnings);
        let hooks = ContactFilter {
            terrain: BlockMax::new(g),
            grid: g.clone(),
        };
        let formation = s.formation.as_ref();
        let mut world = Self {
            physics,
            terrain: c.terrain,
            surfaces: c.surfaces,
            robots,
            dt: s.dt,
            tick: 0,
            control_every: s.control_every(),
            disturbances: c.disturbances,
            hooks,
            profile: StepProfile::default(),
            set_point_fraction: formation.map_or(0.9, |f| f.set_point_fraction),
            slip_min_speed: formation.map_or(0.0, |f| f.slip_min_speed),
            sensor_every: s.sensor_every(),
            feed: formation.map_or(Default::default(), |f| f.estimator),
            neighbour_range: formation.map_or(f64::INFINITY, |f| f.pair_well.range),
            monitor,
            substeps,
            stable_step: c.stable_step,
            pool: None,
        };
        world.set_threads(1)?;
        Ok(world)
    }
}

/// A rapier world with the scenario's gravity, step and solver, and the
/// terrain's heightfield on a fixed ground body (returned).
fn physics(s: &Scenario, terrain: &Terrain) -> (PhysicsWorld, RigidBodyHandle) {
    let mut physics = PhysicsWorld::new();
    physics.gravity = Vector::new(0.0, 0.0, -GRAVITY);
    physics.integration_parameters.dt = s.dt;
    physics.integration_parameters.num_solver_iterations = s.solver_iterations;
    let ground = physics.insert_body(RigidBodyBuilder::fixed());
    physics.insert_collider(
        heightfield_collider(&terrain.grid)
            .friction(0.5)
            .user_data(hooks::tag(Role::Terrain, 0))
            .collision_groups(hooks::TERRAIN_GROUPS),
        Some(ground),
    );
    (physics, ground)
}

/// A static obstacle standing on the terrain.
fn insert_obstacle(o: &ObstacleSpec, terrain: &Terrain, physics: &mut PhysicsWorld) {
    let shape = match o {
        ObstacleSpec::Box { size, .. } => {
            ColliderBuilder::cuboid(size[0] / 2.0, size[1] / 2.0, size[2] / 2.0)
        }
        ObstacleSpec::Cylinder { radius, height, .. } => ColliderBuilder::cylinder(
            *height / 2.0,
            *radius,
        )
        .rotation(Vector::new(std::f64::consts::FRAC_PI_2, 0.0, 0.0)),
    };
    let (c, yaw) = o.placement(|x, y| terrain.grid.height(x, y));
    let body = physics.insert_body(RigidBodyBuilder::fixed().pose(Pose::from_parts(
        Vector::new(c[0], c[1], c[2]),
        DQuat::from_rotation_z(yaw),
    )));
    physics.insert_collider(
        shape.friction(0.5).user_data(hooks::tag(Role::Obstacle, 0)),
        Some(body),
    );
}
