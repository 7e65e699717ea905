//! The 3D co-simulation on flat ground against an independent planar
//! reference: the paper's equations 1-7 integrated here by RK4, with the same
//! tyre law (robot_dry from terrain/surfaces.toml), the same slip relaxation,
//! rolling resistance, drivetrain and motor envelope, plus quasi-static load
//! transfer (the 3D model pitches and rolls; the planar one cannot).

use super::common;

use std::f64::consts::PI;
use std::sync::Arc;

use terrasim::GRAVITY;
use terrasim::drive::Motor;
use terrasim::robot::RobotDesc;
use terrasim::sim::World;
use terrasim::tyre::{SurfaceLibrary, TyreContact, TyreModel};

/// Planar robot: state [vx, vy, r, w(4), s(4), tan_a(4)], wheels fl, fr, rl, rr.
struct Planar {
    m: f64,
    izz: f64,
    iw: f64,
    radius: f64,
    b: f64,
    pos: [[f64; 2]; 4],
    h: f64,
    rear_h: f64,
    wheelbase: f64,
    track: f64,
    sigma: f64,
    sigma_y: f64,
    v_floor: f64,
    rr: f64,
    c_low: f64,
    v_low: f64,
    rr_speed: f64,
    motor: Motor,
    tyre: Arc<dyn TyreModel>,
    torque: [f64; 4],
    /// Torques ramp linearly from 0 over this time, s.
    ramp: f64,
}

const N: usize = 15;

/// Both models ramp the torque up over 0.25 s: a step would ring the 3D
/// model's pitch-and-bounce mode (~20 Hz on the tyre springs), which a
/// planar model with quasi-static load transfer cannot have by construction.
const RAMP: f64 = 0.25;

impl Planar {
    fn new(torque: [f64; 4]) -> Self {
        let d = RobotDesc::load(&common::repo("robot.urdf")).unwrap();
        let lib = SurfaceLibrary::load(&common::repo("terrain/surfaces.toml")).unwrap();
        let (l, tw) = (0.35, 0.44);
        Self {
            m: 10.0,
            izz: 0.24,
            iw: 0.005,
            radius: 0.075,
            b: d.drive.viscous_damping,
            pos: [
                [l / 2.0, tw / 2.0],
                [l / 2.0, -tw / 2.0],
                [-l / 2.0, tw / 2.0],
                [-l / 2.0, -tw / 2.0],
            ],
            // CoM height above ground: axle at R - static deflection, chassis CoM 0.02 above it.
            h: 0.075 - 10.0 * GRAVITY / 4.0 / d.tyre.radial_stiffness + 0.02 * 7.5 / 10.0,
            rear_h: 0.075,
            wheelbase: l,
            track: tw,
            sigma: d.tyre.relaxation_length,
            sigma_y: d.tyre.lateral_relaxation_length,
            v_floor: d.tyre.slip_speed_floor,
            rr: d.tyre.rolling_resistance,
            c_low: d.tyre.low_speed_damping,
            v_low: d.tyre.low_speed,
            rr_speed: d.tyre.rolling_speed,
            motor: Motor {
                stall_torque: d.drive.stall_torque,
                no_load_speed: d.drive.no_load_speed,
                torque_limit: d.drive.torque_limit,
            },
            tyre: lib.get("robot_dry").unwrap().model.clone(),
            torque,
            ramp: RAMP,
        }
    }

    /// Derivative of the state; `acc` carries (ax, ay, Fy_rear) for the load transfer
    /// and the wheels' total spin-up torque, refined by fixed-point iteration.
    fn deriv(&self, t: f64, x: &[f64; N], acc: &mut [f64; 4]) -> [f64; N] {
        let (vx, vy, r) = (x[0], x[1], x[2]);
        let mut out = [0.0; N];
        for _ in 0..4 {
            let (ax, ay, fy_rear, spin_up) = (acc[0], acc[1], acc[2], acc[3]);
            let mut fx_sum = 0.0;
            let mut fy_sum = 0.0;
            let mut fy_r = 0.0;
            let mut mz = 0.0;
            let mut rr_sum = 0.0;
            for i in 0..4 {
                let [px, py] = self.pos[i];
                let front = i < 2;
                let left = i % 2 == 0;
                // Pitch: m ax h over the wheelbase. Roll: the rear unit pivots
                // freely, so the rear axle only carries its own lateral force at
                // axle height; the front axle carries the rest of m ay h.
                // The pitch balance also carries the wheels' spin-up (sum of
                // Iw dw/dt) and the rolling-resistance moments (the ground's
                // normal force acts ahead of each axle).
                let long = -(self.m * ax * self.h + spin_up) / self.wheelbase / 2.0;
                let lat_moment = if front {
                    self.m * ay * self.h - fy_rear * self.rear_h
                } else {
                    fy_rear * self.rear_h
                };
                let lat = lat_moment / self.track * if left { -1.0 } else { 1.0 };
                let fz = (self.m * GRAVITY / 4.0 + if front { long } else { -long } + lat).max(0.0);
                let u = vx - r * py;
                let w = vy + r * px;
                let om = x[3 + i];
                let s = x[7 + i];
                let ta = x[11 + i];
                let wr = om * self.radius;
                let vref = wr.abs().max(u.abs()).max(self.v_floor);
                let s_dot = (wr - u - vref * s) / self.sigma;
                let vl = u.abs().max(self.v_floor);
                let ta_dot = (w - vl * ta) / self.sigma_y;
                let mut f = self.tyre.forces(&TyreContact {
                    slip: s,
                    slip_angle: ta.atan(),
                    normal_load: fz,
                    speed: u,
                    radius: self.radius,
                    width: 0.076,
                    sinkage: 0.0,
                    travel: (0.5 * (u + wr) / self.rr_speed).tanh(),
                    ..Default::default()
                });
                let speed = u.abs().max(wr.abs());
                if speed < self.v_low {
                    let fade = 0.5 * (1.0 + (PI * speed / self.v_low).cos());
                    let c = self.c_low * fade * fz / (self.m * GRAVITY / 4.0);
                    f.fx += c * self.sigma * s_dot;
                    f.fy -= c * self.sigma_y * ta_dot;
                }
                let (lo, hi) = self.motor.range(om);
                let t = (self.torque[i] * (t / self.ramp).min(1.0)).clamp(lo, hi);
                // Rolling resistance, a Coulomb torque: limit x sign(w) while
                // the wheel turns, the static reaction (up to the limit)
                // while it is at rest (a launch from rest leaves w = 0 only
                // once, so the switch is exact for RK4 here).
                let limit = self.rr * fz * self.radius;
                let t_net = t - f.fx * self.radius - self.b * om;
                let t_rr = if om != 0.0 {
                    limit * om.signum()
                } else {
                    t_net.clamp(-limit, limit)
                };
                rr_sum += t_rr;
                out[3 + i] = (t_net - t_rr) / self.iw;
                out[7 + i] = s_dot;
                out[11 + i] = ta_dot;
                fx_sum += f.fx;
                fy_sum += f.fy;
                if !front {
                    fy_r += f.fy;
                }
                mz += px * f.fy - py * f.fx;
            }
            out[0] = fx_sum / self.m + vy * r;
            out[1] = fy_sum / self.m - vx * r;
            out[2] = mz / self.izz;
            let spin_up = self.iw * (out[3] + out[4] + out[5] + out[6]) + rr_sum;
            *acc = [fx_sum / self.m, fy_sum / self.m, fy_r, spin_up];
        }
        out
    }

    /// RK4 over [0, t_end] with step h; returns samples every `every` steps.
    fn run(&self, t_end: f64, h: f64, every: usize) -> Vec<[f64; N]> {
        let mut x = [0.0; N];
        let mut acc = [0.0; 4];
        let mut out = vec![x];
        let n = (t_end / h).round() as usize;
        let add = |a: &[f64; N], k: &[f64; N], s: f64| {
            let mut r = *a;
            for i in 0..N {
                r[i] += k[i] * s;
            }
            r
        };
        for step in 1..=n {
            let t = (step - 1) as f64 * h;
            let k1 = self.deriv(t, &x, &mut acc);
            let k2 = self.deriv(t + h / 2.0, &add(&x, &k1, h / 2.0), &mut acc);
            let k3 = self.deriv(t + h / 2.0, &add(&x, &k2, h / 2.0), &mut acc);
            let k4 = self.deriv(t + h, &add(&x, &k3, h), &mut acc);
            for i in 0..N {
                x[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
            }
            if step % every == 0 {
                out.push(x);
            }
        }
        out
    }
}

/// 3D run sampled every 1 ms: [vx, vy, r, w_fl, s_fl] per sample.
fn run_3d(torque: [f64; 4], t_end: f64, dt: f64) -> Vec<[f64; 5]> {
    let drive = format!(
        "{{ mode = \"schedule\", points = [[0.0, 0.0, 0.0, 0.0, 0.0], [{RAMP}, {}, {}, {}, {}]] }}",
        torque[0], torque[1], torque[2], torque[3]
    );
    let s = common::flat_one_robot("planar_check", "robot_dry", &drive, t_end, dt, 4);
    let mut w = World::build(&s).unwrap();
    let every = (1e-3 / dt).round() as u64;
    let sample = |w: &World| {
        let (_, q) = w.root_pose(0);
        let v = q.inverse() * w.robot_velocity(0);
        let rb = &w.state.physics.bodies[w.state.robots[0].bodies[0]];
        let r = rb.angvel().z;
        let o = &w.state.robots[0].wheels[0].out;
        [v.x, v.y, r, o.omega, o.slip]
    };
    let mut out = vec![sample(&w)];
    for _ in 0..s.ticks() {
        w.step().unwrap();
        if w.state.tick.is_multiple_of(every) {
            out.push(sample(&w));
        }
    }
    out
}

fn max_err(a: &[f64], b: &[f64]) -> (f64, f64) {
    let peak = b.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let err = a
        .iter()
        .zip(b)
        .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
    (err, peak)
}

#[test]
fn straight_run_matches_the_planar_reference() {
    // 0.4 N m per wheel: a strong launch inside robot_dry's peak (0.6 N m
    // transmittable per wheel at the static load).
    let torque = [0.4; 4];
    let reference = Planar::new(torque).run(5.0, 1e-4, 10);
    let sim = run_3d(torque, 5.0, 1e-3);
    assert_eq!(reference.len(), sim.len());
    // The threshold: max error over 5 s within 2 % of the reference's peak.
    for (name, ri, si) in [("vx", 0, 0), ("wheel speed", 3, 3), ("slip", 7, 4)] {
        let a: Vec<f64> = sim.iter().map(|x| x[si]).collect();
        let b: Vec<f64> = reference.iter().map(|x| x[ri]).collect();
        let (err, peak) = max_err(&a, &b);
        assert!(
            err <= 0.02 * peak,
            "{name}: max error {err:.5} vs 2 % of peak {peak:.5}"
        );
    }
}

#[test]
fn steady_torque_split_turn_matches_the_planar_reference_yaw_rate() {
    // Left 0.2, right 0.4 N m per wheel: the robot turns left (counter-clockwise).
    let torque = [0.2, 0.4, 0.2, 0.4];
    let reference = Planar::new(torque).run(5.0, 1e-4, 10);
    let sim = run_3d(torque, 5.0, 1e-3);
    let a: Vec<f64> = sim.iter().map(|x| x[2]).collect();
    let b: Vec<f64> = reference.iter().map(|x| x[2]).collect();
    let (err, peak) = max_err(&a, &b);
    assert!(
        b.last().unwrap() > &0.1,
        "reference must turn left: r = {}",
        b.last().unwrap()
    );
    // Threshold of the issue: yaw rate within 5 % (of the reference's peak).
    assert!(
        err <= 0.05 * peak,
        "yaw rate: max error {err:.5} vs 5 % of peak {peak:.5}"
    );
}

#[test]
fn half_millisecond_and_one_millisecond_steps_agree() {
    // Time-step independence: the straight run at dt = 0.5 ms and 1 ms, within 1 %.
    let torque = [0.6; 4];
    let fine = run_3d(torque, 5.0, 5e-4);
    let coarse = run_3d(torque, 5.0, 1e-3);
    for (name, k) in [("vx", 0), ("wheel speed", 3), ("slip", 4)] {
        let a: Vec<f64> = coarse.iter().map(|x| x[k]).collect();
        let b: Vec<f64> = fine.iter().map(|x| x[k]).collect();
        let (err, peak) = max_err(&a, &b);
        assert!(err <= 0.01 * peak, "{name}: {err:.5} vs 1 % of {peak:.5}");
    }
}
