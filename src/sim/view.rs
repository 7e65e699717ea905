//! Read-only views of a run for code that embeds terrasim: one robot
//! ([`RobotView`]: pose, body velocity, pivots, energy) and one wheel
//! ([`WheelView`]: slip, slip angle, forces, sinkage, torque, speed,
//! surface). They borrow the [`Sim`] and copy nothing until asked; every
//! value is SI (m, rad, s, N, N m, J), world frame z-up, body frame REP-103
//! (x forward, y left, z up).

use rapier3d::glamx::EulerRot;

use super::{RobotModel, RobotState, Sim, WheelSim};

/// Robot `k` of a run, read-only ([`Sim::robot`]).
#[derive(Clone, Copy)]
pub struct RobotView<'a> {
    sim: &'a Sim,
    k: usize,
}

impl<'a> RobotView<'a> {
    pub(super) fn new(sim: &'a Sim, k: usize) -> Self {
        assert!(
            k < sim.model.robots.len(),
            "robot {k} of a model with {} robots",
            sim.model.robots.len()
        );
        Self { sim, k }
    }

    fn model(&self) -> &'a RobotModel {
        &self.sim.model.robots[self.k]
    }

    fn state(&self) -> &'a RobotState {
        &self.sim.state.robots[self.k]
    }

    /// Its index in the scenario.
    pub fn index(&self) -> usize {
        self.k
    }

    /// Its name (the scenario's `robot[k].name`).
    pub fn name(&self) -> &'a str {
        &self.model().name
    }

    /// Root body origin [x, y, z], world, m.
    pub fn position(&self) -> [f64; 3] {
        self.sim.root_pose(self.k).0.to_array()
    }

    /// Root body orientation as a unit quaternion [x, y, z, w].
    pub fn orientation(&self) -> [f64; 4] {
        crate::metrics::quat_array(self.sim.root_pose(self.k).1)
    }

    /// Root body roll, pitch, yaw (ZYX Euler), rad.
    pub fn rpy(&self) -> [f64; 3] {
        let (yaw, pitch, roll) = self.sim.root_pose(self.k).1.to_euler(EulerRot::ZYX);
        [roll, pitch, yaw]
    }

    /// Whole-robot centre-of-mass velocity in the root body's axes
    /// [u forward, v left, w up], m/s.
    pub fn velocity(&self) -> [f64; 3] {
        let q = self.sim.root_pose(self.k).1;
        (q.inverse() * self.sim.robot_velocity(self.k)).to_array()
    }

    /// Whole-robot centre-of-mass velocity, world [x, y, z], m/s.
    pub fn world_velocity(&self) -> [f64; 3] {
        self.sim.robot_velocity(self.k).to_array()
    }

    /// Root body angular velocity in its own axes [p, q, r], rad/s.
    pub fn angular_velocity(&self) -> [f64; 3] {
        let rb = &self.sim.state.physics.bodies[self.state().bodies[0]];
        (rb.rotation().inverse() * rb.angvel()).to_array()
    }

    /// Yaw rate about the root body's up axis, rad/s.
    pub fn yaw_rate(&self) -> f64 {
        self.sim.yaw_rate(self.k)
    }

    /// Each passive pivot's angle (child relative to parent), rad, in URDF order.
    pub fn pivot_angles(&self) -> Vec<f64> {
        self.sim.pivot_angles(self.k)
    }

    /// Mechanical energy the motors delivered so far, J.
    pub fn motor_energy(&self) -> f64 {
        self.state().energy
    }

    /// Net mechanical work of the motors so far (delivered less taken
    /// back), J.
    pub fn motor_work(&self) -> f64 {
        self.state().work
    }

    /// The robot's mechanical energy now (its bodies' kinetic and
    /// potential energy, m g z, and its wheels' spin energy), J. Zero
    /// before the first tick (rapier fills in masses then).
    pub fn mechanical_energy(&self) -> f64 {
        self.state()
            .mechanical_energy(self.model(), &self.sim.state.physics.bodies)
            .0
    }

    /// How many wheels it has.
    pub fn wheel_count(&self) -> usize {
        self.model().desc.wheels.len()
    }

    /// Wheel `i` (URDF order). Panics if out of range.
    pub fn wheel(&self, i: usize) -> WheelView<'a> {
        let n = self.wheel_count();
        assert!(
            i < n,
            "wheel {i} of robot `{}` with {n} wheels",
            self.name()
        );
        WheelView {
            robot: *self,
            i,
            state: &self.state().wheels[i],
        }
    }

    /// Every wheel, in URDF order.
    pub fn wheels(&self) -> impl Iterator<Item = WheelView<'a>> + use<'a> {
        let me = *self;
        (0..self.wheel_count()).map(move |i| me.wheel(i))
    }

    /// Each caster's normal load of the last tick, N.
    pub fn caster_loads(&self) -> &'a [f64] {
        &self.state().caster_loads
    }
}

/// One wheel of a robot, read-only ([`RobotView::wheel`]); the values are
/// the last tick's.
#[derive(Clone, Copy)]
pub struct WheelView<'a> {
    robot: RobotView<'a>,
    i: usize,
    state: &'a WheelSim,
}

impl<'a> WheelView<'a> {
    /// Its link's name in the URDF.
    pub fn name(&self) -> &'a str {
        &self.robot.model().desc.wheels[self.i].link
    }

    /// Whether its motor drives it.
    pub fn driven(&self) -> bool {
        self.robot.model().desc.wheels[self.i].driven
    }

    /// Longitudinal slip ratio (-; + driving, - braking).
    pub fn slip(&self) -> f64 {
        self.state.out.slip
    }

    /// Slip angle, rad.
    pub fn slip_angle(&self) -> f64 {
        self.state.out.slip_angle
    }

    /// The ground's force along the wheel's heading (on soil: the drawbar
    /// pull, thrust less compaction resistance), N.
    pub fn fx(&self) -> f64 {
        self.state.out.fx
    }

    /// The ground's lateral force, N.
    pub fn fy(&self) -> f64 {
        self.state.out.fy
    }

    /// Normal load, N.
    pub fn fz(&self) -> f64 {
        self.state.out.fz
    }

    /// Soil sinkage, m (0 on hard ground).
    pub fn sinkage(&self) -> f64 {
        self.state.out.sinkage
    }

    /// Motor torque at the wheel, N m.
    pub fn torque(&self) -> f64 {
        self.state.out.torque
    }

    /// Spin rate, rad/s.
    pub fn speed(&self) -> f64 {
        self.state.out.omega
    }

    /// The name of the surface under it.
    pub fn surface(&self) -> &'a str {
        let names = &self.robot.sim.model.terrain.surfaces.names;
        names
            .get(self.state.out.surface as usize)
            .map_or("", String::as_str)
    }

    /// Its contact point, world [x, y, z], m.
    pub fn contact_point(&self) -> [f64; 3] {
        self.state.out.point
    }
}
