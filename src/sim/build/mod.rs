//! Building a world from a scenario, in two stages as MuJoCo compiles a
//! model before it makes its data: [`Model::compile`] reads every file the scenario
//! names (heights, the surface and soil libraries, the URDFs, the gain
//! files) and checks the scenario against them, with no rapier state; it is
//! all `terrasim check` runs, so `check` accepts exactly what `run` accepts,
//! and returns the immutable [`Model`]. [`State::new`] then inserts the
//! ground, the robots (each with its drive and seeded estimator) and the
//! obstacles into a new rapier world.

mod controllers;
mod estimators;
mod ground;
mod start;

use std::path::PathBuf;
use std::sync::Arc;

use rapier3d::glamx::{DQuat, DVec3};
use rapier3d::prelude::*;

pub(crate) use ground::CasterModels;

use super::hooks::{self, Role};
use super::model::{Disturbance, Model, ModelParts};
use super::state::{Physics, State};
use super::{Monitor, RobotModel, RobotState, SimError, StableStep, stability};
use crate::GRAVITY;
use crate::estimate::{GainFile, Model as EstimatorModel};
use crate::input::{Check, FieldError};
use crate::robot::{Frame, RobotDesc};
use crate::scenario::{DriveSpec, ObstacleSpec, RobotSpec, Scenario};
use crate::terrain::heightfield_collider;
use crate::tyre::TyreModel;

/// One robot, compiled: its description, start and ground laws.
pub(crate) struct RobotPlan {
    /// Its description (shared between robots of one URDF).
    pub desc: Arc<RobotDesc>,
    /// Its root frame at the start, on the terrain.
    pub root: Frame,
    /// Its wheels' tyre law per surface index.
    pub models: Vec<Arc<dyn TyreModel>>,
    /// Per caster, per surface: the caster ball's soil law (`None` on hard ground).
    pub caster_models: CasterModels,
    /// Its filter model and gain file (scenarios with an `[estimator]`).
    pub estimator: Option<(EstimatorModel, GainFile)>,
}

impl Model {
    /// Compile scenario `s`: read every file it names (heights, the surface
    /// and soil libraries, the URDFs, the gain files), check it against
    /// them and derive everything a run needs. It is all `terrasim check`
    /// runs, so `check` accepts exactly what `run` accepts.
    pub fn compile(s: &Scenario) -> Result<Self, SimError> {
        compile(s)
    }
}

/// [`Model::compile`].
fn compile(s: &Scenario) -> Result<Model, SimError> {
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
    let robots = robots
        .into_iter()
        .zip(&s.robot)
        .map(|(plan, spec)| {
            let drive = controllers::drive(s, &spec.drive, &plan.desc);
            RobotModel::new(&spec.name, plan, drive)
        })
        .collect();
    Ok(Model::assemble(
        s,
        ModelParts {
            terrain,
            robots,
            disturbances,
            stable_step,
            warnings,
        },
    ))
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

impl State {
    /// The state of model `m` at its start, its random streams from `seed`:
    /// a new rapier world with the terrain's heightfield on a fixed ground
    /// body, each robot (with its drive and estimator) at its start frame,
    /// the obstacles; tick 0.
    pub fn new(m: &Model, seed: u64) -> Self {
        let mut physics = PhysicsWorld::new();
        physics.gravity = Vector::new(0.0, 0.0, -GRAVITY);
        physics.integration_parameters.num_solver_iterations = m.solver_iterations;
        physics.integration_parameters.dt = m.dt / m.substeps as f64;
        let ground = physics.insert_body(RigidBodyBuilder::fixed());
        physics.insert_collider(
            heightfield_collider(&m.terrain.grid)
                .friction(m.contact_friction)
                .user_data(hooks::tag(Role::Terrain, 0))
                .collision_groups(hooks::TERRAIN_GROUPS),
            Some(ground),
        );
        let robots: Vec<RobotState> =
            m.robots
                .iter()
                .enumerate()
                .map(|(k, r)| {
                    let estimator = r.estimator.as_ref().map(|(model, gain)| {
                        estimators::estimator(m, seed, k, &r.desc, model, gain)
                    });
                    RobotState::insert(
                        k as u32,
                        r,
                        m.contact_friction,
                        estimator,
                        ground,
                        &mut physics,
                    )
                })
                .collect();
        for o in &m.obstacles {
            insert_obstacle(o, m, &mut physics);
        }
        let g = &m.terrain.grid;
        let extent = [g.x0, g.y0, g.x0 + g.size_x(), g.y0 + g.size_y()];
        // rapier moves the bodies once per solver iteration of a substep.
        let position_step = physics.integration_parameters.dt
            / physics.integration_parameters.num_solver_iterations.max(1) as f64;
        let mut monitor = Monitor::new(m.monitor, extent, robots.len(), position_step);
        monitor.warnings.extend(m.warnings.iter().cloned());
        Self {
            model_id: m.id,
            physics: Physics(physics),
            robots,
            ruts: m.ruts_spacing.map(crate::terrain::ruts::RutMap::new),
            tick: 0,
            seed,
            monitor,
            scores: Default::default(),
            halted: None,
        }
    }
}

/// A static obstacle standing on the terrain.
fn insert_obstacle(o: &ObstacleSpec, m: &Model, physics: &mut PhysicsWorld) {
    let terrain = &m.terrain;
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
        shape
            .friction(m.contact_friction)
            .user_data(hooks::tag(Role::Obstacle, 0)),
        Some(body),
    );
}
