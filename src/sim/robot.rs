//! One robot in the rapier world: its bodies, pivot joints and wheel states,
//! and the per-tick wheel force element.

use std::f64::consts::PI;
use std::sync::Arc;

use rapier3d::glamx::{DQuat, DVec3};
use rapier3d::prelude::*;

use super::command::Drive;
use super::hooks::{Role, WHEEL_GROUPS, tag};
use crate::drive::{DriveCommand, Motor};
use crate::estimate::RobotEstimator;
use crate::force::wheel::{self, WheelParams};
use crate::force::{RadialTyre, WheelPose, caster};
pub(crate) use crate::force::{WheelOutput, WheelSim};
use crate::robot::urdf::Geometry;
use crate::robot::{Frame, RobotDesc};
use crate::terrain::Ground;
use crate::tyre::slip::SlipParams;
use crate::tyre::{TyreContact, TyreModel};

pub(super) use crate::GRAVITY;

/// One robot of a [`super::Model`]: everything compile derived for it,
/// never changed by a run (its description, its start, its ground laws and
/// the tables built from them, its motor and its initial drive).
#[derive(Debug)]
pub(crate) struct RobotModel {
    /// Name (frame and topic prefix).
    pub name: String,
    /// Description.
    pub desc: Arc<RobotDesc>,
    /// Its root frame at the start, on the terrain.
    pub root: Frame,
    /// Tyre model per surface index, for this robot's wheel size.
    pub(crate) models: Vec<Arc<dyn TyreModel>>,
    /// Per caster, per surface: the soil's law for the caster ball (a
    /// Wong-Reece wheel of the ball's radius and equivalent width), `None`
    /// on hard ground.
    pub(crate) caster_models: Vec<Vec<Option<Arc<dyn TyreModel>>>>,
    /// Per surface, on deformable ground: rows [load N, slip, torque N m] of
    /// the maximum-efficiency operating point, tabulated over 0.25-3x the
    /// static load at compile (a scan costs ~0.2 ms: too much per tick).
    efficiency: Vec<Option<Vec<[f64; 3]>>>,
    motor: Motor,
    slip_params: SlipParams,
    radial: Vec<RadialTyre>,
    /// Static load per ground contact (for load-scaled damping), N.
    static_load: f64,
    /// How its driven wheels are commanded at the start.
    pub(crate) drive: Drive,
    /// Its filter model and gain file (scenarios with an `[estimator]`).
    pub(crate) estimator: Option<(crate::estimate::Model, crate::estimate::GainFile)>,
}

/// One robot's part of a run's [`super::State`]: its rapier handles, wheel
/// spins and slip states, caster contacts, held motor commands, drive and
/// estimator state and energy counters.
#[derive(Clone, Debug)]
pub(crate) struct RobotState {
    /// Rapier bodies, in `desc.bodies` order.
    pub bodies: Vec<RigidBodyHandle>,
    /// Wheel states, in `desc.wheels` order.
    pub wheels: Vec<WheelSim>,
    /// Caster normal loads of the last tick, N.
    pub caster_loads: Vec<f64>,
    /// Caster soil sinkages of the last tick, m (0 on hard ground).
    pub caster_sinkage: Vec<f64>,
    /// What each caster pressed into deformable soil this tick, for the
    /// world to apply with the wheels' imprints.
    pub(crate) caster_imprints: Vec<Option<crate::terrain::ruts::Imprint>>,
    /// Each caster ball's lowest point on soil last tick [x, y], m.
    caster_last: Vec<Option<[f64; 2]>>,
    /// How its driven wheels are commanded.
    pub drive: Drive,
    /// Its sensors and state estimator (scenarios with an `[estimator]`).
    pub estimator: Option<RobotEstimator>,
    /// Motor command per wheel, held between control ticks.
    held: Vec<DriveCommand>,
    /// Mechanical energy the motors delivered, J.
    pub energy: f64,
    /// Net mechanical work of the motors (delivered minus taken back), J.
    pub work: f64,
    /// Work of the scenario's disturbance torques on this robot, J.
    pub disturbance_work: f64,
    /// Per wheel, on robots that may meet soil: a rapier joint to the ground
    /// whose velocity motor (target 0, force capped at the compaction
    /// resistance) is an implicit Coulomb resistance on the hub's travel.
    hubs: Vec<ImpulseJointHandle>,
    /// This tick's forces and torques, computed and not yet written.
    pending: Vec<BodyLoad>,
    /// This tick's hub-hold updates, computed and not yet written.
    pending_holds: Vec<HubHold>,
}

/// A force (N) and torque (N m) on one body, world frame, computed by
/// [`RobotState::compute_forces`] for [`RobotState::write_forces`]. A torque
/// alone (the yaw damping) adds no force: not even a zero one, whose sum
/// could turn a -0.0 into +0.0.
#[derive(Clone, Copy, Debug)]
struct BodyLoad {
    body: RigidBodyHandle,
    force: Option<Vector>,
    torque: Vector,
}

/// A hub hold's new ground frame and force cap (N).
#[derive(Clone, Copy, Debug)]
struct HubHold {
    joint: ImpulseJointHandle,
    frame: Pose,
    max_force: f64,
}

/// Damping of the hub hold's velocity motor, N s/m: stiff enough that the
/// solver treats it as a velocity constraint, so only its force cap (the
/// compaction resistance) decides what it does.
const HUB_HOLD_DAMPING: f64 = 1e6;

fn pose_of(fr: &Frame) -> Pose {
    Pose::from_parts(fr.pos, fr.rot)
}

fn collider_for(g: &Geometry) -> Option<ColliderBuilder> {
    match g {
        Geometry::Box(s) => Some(ColliderBuilder::cuboid(s[0] / 2.0, s[1] / 2.0, s[2] / 2.0)),
        Geometry::Sphere(r) => Some(ColliderBuilder::ball(*r)),
        // URDF cylinders run along z, rapier's along y: the caller rotates.
        Geometry::Cylinder { radius, length } => {
            Some(ColliderBuilder::cylinder(*length / 2.0, *radius))
        }
        Geometry::Mesh { .. } => None,
    }
}

/// URDF cylinder (axis z) to rapier cylinder (axis y): rotate +90 deg about x.
fn shape_frame(fr: &Frame, g: &Geometry) -> Frame {
    match g {
        Geometry::Cylinder { .. } => fr.mul(&Frame {
            rot: DQuat::from_rotation_x(PI / 2.0),
            pos: DVec3::ZERO,
        }),
        _ => *fr,
    }
}

impl RobotModel {
    /// Robot `plan` of a compiled scenario, named `name`, starting with
    /// `drive`: its motor, slip and tyre parameters and the tables the
    /// controllers read (the maximum-efficiency point per soil and load).
    pub(crate) fn new(name: &str, plan: super::RobotPlan, drive: Drive) -> Self {
        let super::RobotPlan {
            desc,
            root,
            models,
            caster_models,
            estimator,
        } = plan;
        let t = &desc.tyre;
        let radial = desc
            .wheels
            .iter()
            .map(|w| RadialTyre {
                radius: w.radius,
                width: w.width,
                stiffness: t.radial_stiffness,
                damping: t.radial_damping,
                slices: t.slices,
            })
            .collect();
        let static_load = desc.static_contact_load();
        let radius = desc.wheels.first().map_or(0.0, |w| w.radius);
        let efficiency = models
            .iter()
            .map(|m| {
                let rows: Vec<[f64; 3]> = (1..=12)
                    .filter_map(|k| {
                        let load = 0.25 * k as f64 * static_load;
                        m.efficiency_point(load, radius).map(|(s, t)| [load, s, t])
                    })
                    .collect();
                (!rows.is_empty()).then_some(rows)
            })
            .collect();
        Self {
            name: name.to_string(),
            motor: Motor {
                stall_torque: desc.drive.stall_torque,
                no_load_speed: desc.drive.no_load_speed,
                torque_limit: desc.drive.torque_limit,
            },
            slip_params: SlipParams {
                sigma_long: t.relaxation_length,
                sigma_lat: t.lateral_relaxation_length,
                v_floor: t.slip_speed_floor,
            },
            static_load,
            efficiency,
            caster_models,
            radial,
            root,
            desc,
            drive,
            estimator,
            models,
        }
    }

    /// Whether any surface of the run is deformable for this robot's wheels
    /// (so its hubs get their compaction holds).
    fn meets_soil(&self) -> bool {
        self.models.iter().any(|m| m.deformable())
    }

    /// For wheel `k` in state `w`, from the ground under it at its current
    /// load: the torque beyond which slip control engages (N m) and the slip
    /// set-point (-). On hard ground: the torque transmitted at the force
    /// peak and `fraction` x the slip of the peak (just below it); on soil,
    /// which has no peak: the torque and slip of maximum tractive
    /// efficiency. Infinite torque (never engage) off the ground.
    pub(crate) fn ground_limits(&self, w: &WheelSim, k: usize, fraction: f64) -> (f64, f64) {
        let o = &w.out;
        let wd = &self.desc.wheels[k];
        let m = &self.models[o.surface as usize];
        if o.fz <= 0.0 {
            return (f64::INFINITY, 1.0);
        }
        if let Some(s) = m.peak_slip(o.fz) {
            let f = m.forces(&TyreContact {
                slip: s,
                normal_load: o.fz,
                radius: wd.radius,
                width: wd.width,
                ..Default::default()
            });
            return (f.fx * wd.radius, fraction * s);
        }
        match &self.efficiency[o.surface as usize] {
            Some(rows) => {
                let i = rows
                    .partition_point(|r| r[0] < o.fz)
                    .clamp(1, rows.len().max(2) - 1);
                if rows.len() == 1 {
                    return (rows[0][2], rows[0][1]);
                }
                let (a, b) = (rows[i - 1], rows[i]);
                let t = ((o.fz - a[0]) / (b[0] - a[0])).clamp(0.0, 1.0);
                (a[2] + t * (b[2] - a[2]), a[1] + t * (b[1] - a[1]))
            }
            None => (f64::INFINITY, 1.0),
        }
    }
}

impl RobotState {
    /// Insert robot `index` of a model into a rapier world at its start
    /// frame, with its drive and `estimator`, its colliders' rigid-contact
    /// `friction` (-); `ground` is the fixed body its hub holds (on soil)
    /// are jointed to.
    pub(crate) fn insert(
        index: u32,
        m: &RobotModel,
        friction: f64,
        estimator: Option<RobotEstimator>,
        ground: RigidBodyHandle,
        world: &mut PhysicsWorld,
    ) -> Self {
        let (desc, root) = (&m.desc, &m.root);
        let mut bodies = Vec::new();
        for b in &desc.bodies {
            let fr = root.mul(&b.frame);
            let mp = MassProperties::with_inertia_matrix(b.com, b.mass, b.inertia);
            let rb = RigidBodyBuilder::dynamic()
                .pose(pose_of(&fr))
                .additional_mass_properties(mp)
                .can_sleep(false)
                .build();
            let h = world.insert_body(rb);
            for s in &b.collisions {
                if let Some(c) = collider_for(&s.geometry) {
                    let c = c
                        .position(pose_of(&shape_frame(&s.frame, &s.geometry)))
                        .density(0.0)
                        .friction(friction)
                        .user_data(tag(Role::Chassis, index))
                        .active_hooks(ActiveHooks::FILTER_CONTACT_PAIRS);
                    world.insert_collider(c, Some(h));
                }
            }
            bodies.push(h);
        }
        for w in &desc.wheels {
            let g = Geometry::Cylinder {
                radius: w.radius,
                length: w.width,
            };
            let fr = Frame {
                rot: DQuat::from_rotation_arc(DVec3::Z, w.axis),
                pos: w.centre,
            };
            let c = collider_for(&g)
                .expect("cylinder")
                .position(pose_of(&shape_frame(&fr, &g)))
                .density(0.0)
                .friction(friction)
                .user_data(tag(Role::Wheel, index))
                .collision_groups(WHEEL_GROUPS)
                .active_hooks(ActiveHooks::FILTER_CONTACT_PAIRS);
            world.insert_collider(c, Some(bodies[w.body]));
        }
        for c in &desc.casters {
            let cb = ColliderBuilder::ball(c.radius)
                .translation(c.centre)
                .density(0.0)
                .friction(friction)
                .user_data(tag(Role::Wheel, index))
                .collision_groups(WHEEL_GROUPS)
                .active_hooks(ActiveHooks::FILTER_CONTACT_PAIRS);
            world.insert_collider(cb, Some(bodies[c.body]));
        }
        for p in &desc.pivots {
            let arc = DQuat::from_rotation_arc(DVec3::X, p.axis);
            let mut j = RevoluteJointBuilder::new(Vector::X)
                .limits([p.limits[0], p.limits[1]])
                .motor_velocity(0.0, p.damping)
                .motor_model(MotorModel::ForceBased)
                .build();
            j.data
                .set_local_frame1(Pose::from_parts(p.frame.pos, p.frame.rot * arc));
            j.data.set_local_frame2(Pose::from_parts(Vector::ZERO, arc));
            world.insert_impulse_joint(bodies[p.parent], bodies[p.child], j);
        }
        // Compaction resistance holds the hub: a joint per wheel to the ground
        // with no locked axis, only a velocity motor along the wheel's
        // heading, so rapier's solver applies it implicitly (static at rest,
        // -Rc sgn(v) in travel, never a push). Its ground frame is moved to
        // the wheel every tick (rapier applies a free axis's force at it).
        let hubs = if m.meets_soil() {
            desc.wheels
                .iter()
                .map(|w| {
                    let rot = DQuat::from_rotation_arc(DVec3::Y, w.axis);
                    let j = GenericJointBuilder::new(JointAxesMask::empty())
                        .local_frame1(Pose::from_parts(w.centre, rot))
                        .motor_model(JointAxis::LinX, MotorModel::ForceBased)
                        .motor_velocity(JointAxis::LinX, 0.0, HUB_HOLD_DAMPING)
                        .motor_max_force(JointAxis::LinX, 0.0)
                        // The ground body carries the terrain: its contacts
                        // with the chassis (bellying out) must stay on.
                        .contacts_enabled(true)
                        .build();
                    world.insert_impulse_joint(bodies[w.body], ground, j)
                })
                .collect()
        } else {
            Vec::new()
        };
        Self {
            wheels: vec![WheelSim::default(); desc.wheels.len()],
            held: vec![DriveCommand::Torque(0.0); desc.wheels.len()],
            caster_loads: vec![0.0; desc.casters.len()],
            caster_sinkage: vec![0.0; desc.casters.len()],
            caster_imprints: vec![None; desc.casters.len()],
            caster_last: vec![None; desc.casters.len()],
            bodies,
            drive: m.drive.clone(),
            estimator,
            energy: 0.0,
            work: 0.0,
            disturbance_work: 0.0,
            hubs,
            pending: Vec::new(),
            pending_holds: Vec::new(),
        }
    }

    /// Control tick at time `t` (s): sample the drive for every driven wheel
    /// and hold it until the next control tick.
    pub(crate) fn control(&mut self, m: &RobotModel, t: f64) {
        let mut driven = 0;
        for k in 0..m.desc.wheels.len() {
            self.held[k] = if m.desc.wheels[k].driven {
                driven += 1;
                self.drive.command(driven - 1, t)
            } else {
                DriveCommand::Torque(0.0)
            };
        }
    }

    /// Compute every wheel and caster force of this tick and advance wheel
    /// spins and slip states, reading rapier's body states into plain poses
    /// (the force element, [`crate::force`], computes); nothing is written
    /// to rapier: [`RobotState::write_forces`] does that. Robots compute
    /// side by side on threads (they share nothing writable), and write in
    /// a fixed order, so the bits do not depend on the thread count.
    pub(crate) fn compute_forces(
        &mut self,
        m: &RobotModel,
        bodies: &RigidBodySet,
        ground: Ground,
        dt: f64,
    ) {
        self.pending.clear();
        self.pending_holds.clear();
        for (k, wd) in m.desc.wheels.iter().enumerate() {
            let h = self.bodies[wd.body];
            let rb = &bodies[h];
            let pose = rb.position();
            let rot = pose.rotation;
            let centre = pose.translation + rot * wd.centre;
            let com = rb.center_of_mass();
            let omega_b = rb.angvel();
            let wp = WheelPose {
                centre,
                axis: rot * wd.axis,
                velocity: rb.linvel() + omega_b.cross(centre - com),
                angular_velocity: omega_b,
            };
            let params = WheelParams {
                wheel: wd,
                tyre: &m.desc.tyre,
                radial: &m.radial[k],
                slip: &m.slip_params,
                motor: &m.motor,
                viscous_damping: m.desc.drive.viscous_damping,
                static_load: m.static_load,
            };
            let cmd = self.held[k];
            let ws = &mut self.wheels[k];
            let out = wheel::step(ws, &params, &wp, com, ground, &m.models, cmd, dt);
            // Soil: the compaction resistance, through the hub hold (an
            // implicit Coulomb resistance on the hub's travel).
            if let Some(&jh) = self.hubs.get(k) {
                self.pending_holds.push(HubHold {
                    joint: jh,
                    frame: Pose::from_parts(centre, rot),
                    max_force: out.compaction,
                });
            }
            self.energy += out.power.max(0.0) * dt;
            self.work += out.power * dt;
            self.pending.push(BodyLoad {
                body: h,
                force: Some(out.force),
                torque: out.torque,
            });
        }
        for (k, c) in m.desc.casters.iter().enumerate() {
            let h = self.bodies[c.body];
            let rb = &bodies[h];
            let pose = rb.position();
            let centre = pose.translation + pose.rotation * c.centre;
            let com = rb.center_of_mass();
            let v = rb.linvel() + rb.angvel().cross(centre - com);
            let model = &m.caster_models[k];
            let last = &mut self.caster_last[k];
            let out = caster::step(c, &m.desc.tyre, centre, v, com, ground, model, last);
            self.caster_loads[k] = out.load;
            self.caster_sinkage[k] = out.sinkage;
            self.caster_imprints[k] = out.imprint;
            self.pending.push(BodyLoad {
                body: h,
                force: Some(out.force),
                torque: out.torque,
            });
        }
        if m.desc.drive.yaw_damping > 0.0 {
            let h = self.bodies[0];
            let rb = &bodies[h];
            let z = rb.position().rotation * DVec3::Z;
            let r = rb.angvel().dot(z);
            self.pending.push(BodyLoad {
                body: h,
                force: None,
                torque: -z * m.desc.drive.yaw_damping * r,
            });
        }
    }

    /// Write what [`RobotState::compute_forces`] computed into rapier: the
    /// bodies' forces of the last tick cleared, this tick's added in the
    /// order they were computed (wheels, casters, yaw damping), the hub
    /// holds moved to their wheels and capped at the compaction resistance.
    pub(crate) fn write_forces(&mut self, bodies: &mut RigidBodySet, joints: &mut ImpulseJointSet) {
        for &h in &self.bodies {
            let rb = &mut bodies[h];
            rb.reset_forces(false);
            rb.reset_torques(false);
        }
        for hold in &self.pending_holds {
            if let Some(j) = joints.get_mut(hold.joint, false) {
                j.data
                    .set_local_frame2(hold.frame)
                    .set_motor_max_force(JointAxis::LinX, hold.max_force);
            }
        }
        for load in &self.pending {
            let rb = &mut bodies[load.body];
            if let Some(f) = load.force {
                rb.add_force(f, false);
            }
            rb.add_torque(load.torque, false);
        }
    }

    /// After rapier's step: add the force the hub hold applied (read from its
    /// motor impulse) to each wheel's reported longitudinal force, so `fx`
    /// is the whole ground force along the wheel (on soil: the shear's
    /// thrust less the compaction resistance, the drawbar pull). `substep`
    /// is the solver's substep, s: rapier keeps the last substep's impulse,
    /// each capped at the force times the substep.
    pub(crate) fn read_holds(&mut self, joints: &ImpulseJointSet, substep: f64) {
        for (ws, &jh) in self.wheels.iter_mut().zip(&self.hubs) {
            if let Some(m) = joints.get(jh).and_then(|j| j.data.motor(JointAxis::LinX)) {
                ws.out.fx += m.impulse / substep;
            }
        }
    }

    /// Mechanical energy of the robot: its bodies' kinetic and potential
    /// energy (m g z of the centre of mass) and its wheels' spin energy, and
    /// the kinetic part alone, J. Rapier fills in body masses at the first
    /// step: before it, both read 0.
    pub(crate) fn mechanical_energy(&self, m: &RobotModel, bodies: &RigidBodySet) -> (f64, f64) {
        let mut kinetic = 0.0;
        let mut potential = 0.0;
        for &h in &self.bodies {
            let rb = &bodies[h];
            kinetic += rb.kinetic_energy();
            potential += rb.mass() * GRAVITY * rb.center_of_mass().z;
        }
        for (ws, wd) in self.wheels.iter().zip(&m.desc.wheels) {
            kinetic += 0.5 * wd.spin_inertia * ws.spin.omega * ws.spin.omega;
        }
        (kinetic + potential, kinetic)
    }

    /// How far the pivot furthest past its limit is past it, rad (<= 0
    /// while every pivot is within its limits; -inf without pivots).
    pub(crate) fn joint_excess(&self, m: &RobotModel, bodies: &RigidBodySet) -> f64 {
        self.pivot_angles(m, bodies)
            .iter()
            .zip(&m.desc.pivots)
            .map(|(a, p)| (p.limits[0] - a).max(a - p.limits[1]))
            .fold(f64::NEG_INFINITY, f64::max)
    }

    /// Angle of each pivot (child relative to parent about the pivot axis), rad.
    pub(crate) fn pivot_angles(&self, m: &RobotModel, bodies: &RigidBodySet) -> Vec<f64> {
        m.desc
            .pivots
            .iter()
            .map(|p| {
                let q1 = bodies[self.bodies[p.parent]].rotation() * p.frame.rot;
                let q2 = bodies[self.bodies[p.child]].rotation();
                let rel = q1.inverse() * q2;
                let s = DVec3::new(rel.x, rel.y, rel.z).dot(p.axis);
                2.0 * s.atan2(rel.w)
            })
            .map(|a| if a > PI { a - 2.0 * PI } else { a })
            .collect()
    }
}
