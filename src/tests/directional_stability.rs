//! Straight-line stability of the free-rolling robots, against the rigid
//! single-axle result. A body whose only lateral constraint is one axle a
//! distance b ahead of its centre of mass, moving forward at u, turns away
//! from the straight line at the rate
//!
//!   lambda = m b u / (I + m b^2)
//!
//! (the shopping cart pushed by its fixed end: lateral balance
//! m (dv/dt + u r) = F, yaw I dr/dt = b F, no side slip at the axle
//! v = -b r, so (I + m b^2) dr/dt = m b u r). Two things of a real axle
//! slow it: its tyres slip sideways (side force -C (v + b r) / u, which
//! gives the positive root of lambda^2 + C (1/m + b^2/I)/u lambda - C b/I
//! = 0), and its free-rolling wheels must spin up and down as the body
//! yaws (a wheel at lateral offset y turns at (u - r y)/R, so its spin
//! inertia J adds J y^2 / R^2 to the yaw inertia: I = I_z + sum J y^2/R^2).
//! The 2WD robot is that body (driven front axle, free rear caster):
//! coasting forward its heading must diverge at that rate, and in reverse
//! (u < 0) the same perturbation must die out. The 4WD robot, with axles
//! ahead of and behind its centre of mass, is stable both ways.
//!
//! This matters for every open-loop 2WD run: a straight forward run on a
//! symmetric robot stays straight only as long as nothing breaks the
//! symmetry, so the smallest asymmetry (a rounding difference between the
//! left and the right wheel) grows by a factor e every 1/lambda s.

use super::common;

use rapier3d::math::Vector;
use terrasim::robot::RobotDesc;
use terrasim::sim::World;

/// The robot on flat `robot_dry`, motors off, launched at `u` m/s with a
/// yaw rate `r0` rad/s; the yaw rate and forward speed every tick for
/// `duration` s.
fn coast(urdf: &str, u: f64, r0: f64, duration: f64) -> (Vec<f64>, Vec<f64>) {
    let driven = if urdf.contains("2wd") { 2 } else { 4 };
    let torques = vec!["0.0"; driven].join(", ");
    let text = format!(
        r#"
name = "stability"
duration = {duration}
dt = 0.001
control_rate_hz = 1000
surface_library = "../terrain/surfaces.toml"
[terrain]
kind = "flat"
size = [200.0, 200.0]
[surface]
default = "robot_dry"
[[robot]]
name = "r0"
urdf = "../{urdf}"
position = [-50.0, 0.0]
drive = {{ mode = "torque", torque = [{torques}] }}
"#
    );
    let s = common::scenario("stability", &text);
    let mut w = World::build(&s).unwrap();
    let desc = &w.model.robots[0].desc;
    let r = &mut w.state.robots[0];
    for &h in &r.bodies {
        let b = &mut w.state.physics.bodies[h];
        b.set_linvel(Vector::new(u, 0.0, 0.0), true);
        b.set_angvel(Vector::new(0.0, 0.0, r0), true);
    }
    for (ws, wd) in r.wheels.iter_mut().zip(&desc.wheels) {
        ws.spin.omega = u / wd.radius;
    }
    let ticks = (duration / w.model.dt).round() as usize;
    let (mut yaw_rate, mut speed) = (Vec::new(), Vec::new());
    for _ in 0..ticks {
        w.step().unwrap();
        let rb = &w.state.physics.bodies[w.state.robots[0].bodies[0]];
        yaw_rate.push(rb.angvel().z as f64);
        speed.push(w.robot_velocity(0).truncate().length());
    }
    (yaw_rate, speed)
}

/// The single-axle robot's figures: mass m, the axle's lead b over the
/// centre of mass, yaw inertia I about the centre of mass with the wheels'
/// reflected spin inertia (all from its URDF), and the axle's cornering
/// stiffness C, N/rad: the sum of each wheel's side-force slope at zero
/// slip angle on robot_dry (the surface library's own law), at the static
/// load it carries with the caster behind taking its lever's share.
struct SingleAxle {
    m: f64,
    b: f64,
    iz: f64,
    c: f64,
}

fn single_axle(urdf: &str) -> SingleAxle {
    let d = RobotDesc::load(&common::repo(urdf)).unwrap();
    assert_eq!(d.bodies.len(), 1, "{urdf}: one body expected");
    let body = &d.bodies[0];
    let axle = d.wheels.iter().map(|w| w.centre.x).sum::<f64>() / d.wheels.len() as f64;
    let b = axle - body.com.x;
    let span = axle - d.casters[0].centre.x;
    let load = body.mass * terrasim::GRAVITY * (1.0 - b / span) / d.wheels.len() as f64;
    let lib = terrasim::tyre::SurfaceLibrary::load(&common::repo("terrain/surfaces.toml")).unwrap();
    let model = &lib.get("robot_dry").unwrap().model;
    let fy = |a: f64| {
        model
            .forces(&terrasim::tyre::TyreContact {
                slip_angle: a,
                normal_load: load,
                speed: 2.0,
                radius: d.wheels[0].radius,
                width: d.wheels[0].width,
                ..Default::default()
            })
            .fy
    };
    let h = 1e-5;
    let per_wheel = ((fy(-h) - fy(h)) / (2.0 * h)).abs();
    let spin: f64 = d
        .wheels
        .iter()
        .map(|w| w.spin_inertia * (w.centre.y - body.com.y).powi(2) / (w.radius * w.radius))
        .sum();
    SingleAxle {
        m: body.mass,
        b,
        iz: body.inertia.z_axis.z + spin,
        c: per_wheel * d.wheels.len() as f64,
    }
}

impl SingleAxle {
    /// The rigid axle's rate, 1/s: m b u / (I + m b^2).
    fn rigid(&self, u: f64) -> f64 {
        self.m * self.b * u / (self.iz + self.m * self.b * self.b)
    }

    /// The rate with the tyres' side slip (front slip angle (v + b r) / u,
    /// side force -C times it): the positive root of
    /// lambda^2 + C (1/m + b^2/I)/u lambda - C b / I = 0, which tends
    /// to [`SingleAxle::rigid`] as C grows.
    fn with_tyres(&self, u: f64) -> f64 {
        let p = self.c * (1.0 / self.m + self.b * self.b / self.iz) / u;
        let q = self.c * self.b / self.iz;
        (-p + (p * p + 4.0 * q).sqrt()) / 2.0
    }
}

#[test]
fn a_2wd_robot_coasting_forward_turns_away_at_the_single_axle_rate() {
    let a = single_axle("robot_2wd.urdf");
    assert!(
        a.b > 0.0,
        "the axle is ahead of the centre of mass: b = {}",
        a.b
    );
    let (r, v) = coast("robot_2wd.urdf", 2.0, 1e-4, 1.2);
    // The growth rate over a window past the launch transient, while the
    // perturbation is still small (linear): from 0.2 s until |r| passes
    // 0.05 rad/s or the run ends.
    let start = 200;
    let end = (start..r.len())
        .find(|&k| r[k].abs() > 0.05)
        .unwrap_or(r.len() - 1);
    assert!(
        end - start > 200,
        "too short a window: ticks {start}..{end}"
    );
    let seen = (r[end].abs() / r[start].abs()).ln() / ((end - start) as f64 * 1e-3);
    let u = v[start..=end].iter().sum::<f64>() / (end - start + 1) as f64;
    let (rigid, tyres) = (a.rigid(u), a.with_tyres(u));
    eprintln!(
        "2WD forward: m {} kg, b {:.4} m, I {:.4} kg m^2, C {:.1} N/rad, u {u:.3} m/s: \
         rigid axle {rigid:.3} 1/s, with the tyres' side slip {tyres:.3} 1/s, seen {seen:.3} 1/s",
        a.m, a.b, a.iz, a.c
    );
    // Never faster than a rigid axle allows; within 10 % of the linear
    // single-axle model with the tyres' cornering stiffness and the wheels'
    // spin (measured 4 % below it; what it leaves out: the tyres' slip
    // relaxation over 2 cm, the wheels' longitudinal slip that couples
    // their spin less than rigidly, the caster's drag and the speed's fall
    // over the window).
    assert!(
        seen < rigid,
        "{seen:.3} 1/s beyond the rigid axle's {rigid:.3} 1/s"
    );
    assert!(
        (seen - tyres).abs() <= 0.10 * tyres,
        "growth rate {seen:.3} 1/s against the single-axle model's {tyres:.3} 1/s"
    );
}

#[test]
fn the_same_perturbation_dies_out_in_reverse_and_on_the_4wd_robot() {
    for (urdf, u) in [
        ("robot_2wd.urdf", -2.0),
        ("robot.urdf", 2.0),
        ("robot.urdf", -2.0),
    ] {
        let (r, _) = coast(urdf, u, 1e-3, 1.2);
        let late = r[r.len() - 100..]
            .iter()
            .fold(0.0f64, |a, x| a.max(x.abs()));
        assert!(
            late < 0.5e-3,
            "{urdf} at {u} m/s: yaw rate {late:.2e} rad/s after 1.2 s from 1e-3"
        );
    }
}
