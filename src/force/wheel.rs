//! One wheel's step: contact patch, slip states, the ground law (tyre or
//! soil), the low-speed tyre damper, rolling resistance and the drivetrain;
//! out come the wheel's output, the force and torque on its carrier, and the
//! compaction resistance the hub hold is to apply (on soil).

use std::f64::consts::PI;

use crate::math::DVec3;

use super::contact::{self, RadialTyre, WheelPose};
use crate::drive::{DriveCommand, Motor, Spin};
use crate::robot::{TyreData, WheelDesc};
use crate::terrain::Ground;
use crate::terrain::ruts::{Imprint, RutMap};
use crate::tyre::memory::Rut;
use crate::tyre::slip::SlipParams;
use crate::tyre::{SlipState, TyreContact, TyreModel};

/// What one wheel did in the last tick.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct WheelOutput {
    /// Slip ratio (-).
    pub slip: f64,
    /// Slip angle, rad.
    pub slip_angle: f64,
    /// Longitudinal force, N.
    pub fx: f64,
    /// Lateral force, N.
    pub fy: f64,
    /// Normal load, N.
    pub fz: f64,
    /// Soil sinkage, m (0 on hard ground).
    pub sinkage: f64,
    /// Motor torque, N m.
    pub torque: f64,
    /// Torque the ground puts against the spin (tyre or soil, plus rolling
    /// resistance), N m.
    pub resistive_torque: f64,
    /// Spin rate, rad/s.
    pub omega: f64,
    /// Surface index under the wheel.
    pub surface: u16,
    /// Contact point, world, m.
    pub point: [f64; 3],
}

/// A wheel's simulation state.
#[derive(Clone, Debug, Default)]
pub(crate) struct WheelSim {
    /// Spin.
    pub spin: Spin,
    /// Slip lag.
    pub slip: SlipState,
    /// Last tick's output.
    pub out: WheelOutput,
    /// What this tick pressed into deformable soil, for the world to
    /// apply once every wheel has read the soil as the tick found it.
    pub imprint: Option<Imprint>,
    /// Where the wheel's lowest point was on soil last tick [x, y], m.
    last_bottom: Option<[f64; 2]>,
}

/// A wheel looks for the soil's memory this far ahead of its lowest point
/// at least, m: where its front arc meets the ground, clear of the strip
/// it pressed itself in the last tick (which reaches half a node past it).
const LEAD_MIN: f64 = 0.02;

/// What the soil ahead of a wheel or ball of radius `r` (m) whose lowest
/// point is `point` (along unit `ahead`, where its front arc meets the
/// ground for a penetration `d`) remembers, averaged across its width `b`
/// (along unit `lateral`).
pub(crate) fn rut_ahead(
    ruts: &RutMap,
    point: DVec3,
    ahead: DVec3,
    lateral: DVec3,
    d: f64,
    r: f64,
    b: f64,
) -> Rut {
    let z = d.clamp(0.0, 0.5 * r);
    let reach = (r * (1.0 - (1.0 - z / r).powi(2)).sqrt()).max(LEAD_MIN.max(ruts.spacing() * 2.0));
    let lead = point + ahead * reach;
    let mut acc = Rut::default();
    for k in [-1.0, 0.0, 1.0] {
        let p = lead + lateral * (k * b / 3.0);
        let m = ruts.at(p.x, p.y);
        acc.reached += m.reached / 3.0;
        acc.plastic += m.plastic / 3.0;
    }
    acc
}

/// The strip swept since `last` (the lowest point's last position on
/// soil, [x, y], m; forgotten past 0.25 m, a jump) up to `point`, `width`
/// wide across `lateral`, pressed to `rut`; `last` moves to `point`.
pub(crate) fn sweep(
    last: &mut Option<[f64; 2]>,
    point: DVec3,
    lateral: DVec3,
    width: f64,
    rut: Rut,
) -> Imprint {
    let to = [point.x, point.y];
    let from = last
        .filter(|f| (f[0] - to[0]).hypot(f[1] - to[1]) < 0.25)
        .unwrap_or(to);
    *last = Some(to);
    let l = lateral.truncate().normalize_or(crate::math::DVec2::Y);
    Imprint {
        from,
        to,
        half_width: 0.5 * width,
        lateral: [l.x, l.y],
        rut,
    }
}

/// What a wheel is made of: its description, tyre, drivetrain and the
/// robot's load scale.
#[derive(Clone, Copy, Debug)]
pub(crate) struct WheelParams<'a> {
    /// The wheel (radius, width, spin inertia).
    pub wheel: &'a WheelDesc,
    /// The robot's tyre data.
    pub tyre: &'a TyreData,
    /// The tyre's radial spring and damper for the contact.
    pub radial: &'a RadialTyre,
    /// Slip relaxation.
    pub slip: &'a SlipParams,
    /// The motor.
    pub motor: &'a Motor,
    /// Drivetrain viscous damping, N m s/rad.
    pub viscous_damping: f64,
    /// Static load per ground contact (the damper's load scale), N.
    pub static_load: f64,
}

/// The result of one wheel step, world frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct WheelStep {
    /// Force on the carrier body at its centre of mass, N.
    pub force: DVec3,
    /// Torque on the carrier body about its centre of mass, N m.
    pub torque: DVec3,
    /// The soil's compaction resistance for the hub hold, N (0 on hard ground).
    pub compaction: f64,
    /// Motor power (torque x spin after the step), W.
    pub power: f64,
}

/// What the wheel presses into deformable soil this tick (`deformable`:
/// the ground under it remembers): the strip its lowest point swept since
/// the last tick, pressed to this tick's `sinkage` (m, below the pristine
/// surface), as `state.imprint`.
#[inline]
fn press(
    state: &mut WheelSim,
    deformable: bool,
    cp: &contact::ContactPatch,
    model: &dyn TyreModel,
    sinkage: f64,
    width: f64,
) {
    state.imprint = None;
    let pressed = (deformable && cp.in_contact && sinkage > 0.0)
        .then(|| model.rut(sinkage, width))
        .flatten();
    match pressed {
        Some(rut) => {
            let m = sweep(&mut state.last_bottom, cp.point, cp.lateral, width, rut);
            state.imprint = Some(m);
        }
        None => state.last_bottom = None,
    }
}

/// Low-speed damping of the tyre deflection (Kelvin-Voigt beside the
/// relaxation spring), load-scaled and faded out by `low_speed`, added to
/// `tf` at contact speed `speed` (m/s) under `normal_load` (N). Only there
/// is the lateral state's rate the deflection's (sigma d tan a / dt ~ v_lat
/// at rest); a wheel sliding sideways with little forward speed (a spinning
/// robot) changes tan a = v_lat / |v_long| through v_long, and damping that
/// rate pushes with the slide, making energy. So the caller's speed counts
/// the whole contact speed, sideways too.
#[inline]
fn low_speed_damping(
    tf: &mut crate::tyre::TyreForces,
    state: &WheelSim,
    p: &WheelParams,
    speed: f64,
    normal_load: f64,
) {
    let tyre = p.tyre;
    if speed < tyre.low_speed && normal_load > 0.0 {
        let fade = 0.5 * (1.0 + (PI * speed / tyre.low_speed).cos());
        let c = tyre.low_speed_damping * fade * normal_load / p.static_load;
        let dfx = c * p.slip.sigma_long * state.slip.slip_rate;
        tf.fx += dfx;
        tf.fy -= c * p.slip.sigma_lat * state.slip.tan_alpha_rate;
        tf.resistive_torque += dfx * p.wheel.radius;
    }
}

/// Advance wheel `state` by `dt` (s) under motor command `cmd`: `pose` is
/// its carrier at the wheel, `com` the carrier's centre of mass (m), `model`
/// the ground law per surface index. Updates the spin, the slip states and
/// `state.out`.
#[allow(clippy::too_many_arguments)]
pub(crate) fn step(
    state: &mut WheelSim,
    p: &WheelParams,
    pose: &WheelPose,
    com: DVec3,
    ground: Ground,
    models: &[std::sync::Arc<dyn TyreModel>],
    cmd: DriveCommand,
    dt: f64,
) -> WheelStep {
    let (wd, tyre) = (p.wheel, p.tyre);
    let cp = contact::patch(
        &ground.terrain.grid,
        &ground.terrain.surfaces,
        pose,
        p.radial,
    );
    let wr = state.spin.omega * wd.radius;
    state.slip.update(p.slip, cp.v_long, cp.v_lat, wr, dt);
    let model = &models[cp.surface as usize];
    // Direction of travel from the mean of hub and rim speed: +-1 once
    // rolling, fading to 0 at rest over the rolling speed.
    let travel = (0.5 * (cp.v_long + wr) / tyre.rolling_speed).tanh();
    let mut input = TyreContact {
        slip: state.slip.slip,
        slip_angle: state.slip.slip_angle(),
        normal_load: 0.0,
        sinkage: 0.0,
        speed: cp.v_long,
        radius: wd.radius,
        width: wd.width,
        travel,
        rut: Rut::default(),
    };
    let ruts = ground.ruts.filter(|_| model.deformable());
    if let Some(m) = ruts {
        let ahead = cp.forward * input.direction();
        let (d, r, b) = (cp.penetration, wd.radius, wd.width);
        input.rut = rut_ahead(m, cp.point, ahead, cp.lateral, d, r, b);
    }
    // On soil the penetration splits into tyre deflection and sinkage;
    // the tyre spring then carries k (d - z) = W_soil(z).
    input.sinkage = model.sinkage(
        cp.penetration,
        tyre.radial_stiffness,
        input.travel_slip(),
        input.rut,
    );
    press(
        state,
        ruts.is_some(),
        &cp,
        model.as_ref(),
        input.sinkage,
        wd.width,
    );
    let normal_load = (cp.normal_load - tyre.radial_stiffness * input.sinkage).max(0.0);
    input.normal_load = normal_load;
    let mut tf = model.forces(&input);
    low_speed_damping(
        &mut tf,
        state,
        p,
        cp.v_long.hypot(cp.v_lat).max(wr.abs()),
        normal_load,
    );
    // Resistance to rolling, a Coulomb torque on the spin (static at
    // rest, so a robot holds on a grade below it): the tyre's own
    // hysteresis, on soil too (it flexes under the same load).
    let rolling = tyre.rolling_resistance * normal_load * wd.radius;
    let spin = state.spin.step(
        cmd,
        p.motor,
        wd.spin_inertia,
        p.viscous_damping,
        tf.resistive_torque,
        rolling,
        dt,
    );
    let force = cp.forward * tf.fx + cp.lateral * tf.fy + cp.normal * normal_load;
    // Ground force at the contact point, minus its moment about the
    // axle (that moment is the wheel's resistive torque), plus the
    // motor's and the drivetrain damper's reaction on the carrier.
    let arm = cp.point - pose.centre;
    let axis = pose.axis;
    let axial = axis * axis.dot(arm.cross(force));
    let torque = (cp.point - com).cross(force) - axial - axis * (spin.torque - spin.damping_torque);
    state.out = WheelOutput {
        slip: state.slip.slip,
        slip_angle: state.slip.slip_angle(),
        fx: tf.fx,
        fy: tf.fy,
        fz: normal_load,
        sinkage: input.sinkage,
        torque: spin.torque,
        resistive_torque: tf.resistive_torque + spin.rolling_torque,
        omega: state.spin.omega,
        surface: cp.surface,
        point: cp.point.to_array(),
    };
    WheelStep {
        force,
        torque,
        compaction: tf.compaction,
        power: spin.torque * state.spin.omega,
    }
}
