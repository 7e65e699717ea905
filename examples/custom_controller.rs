//! Plug your own controller into terrasim: a go-to-point controller for a
//! skid-steered robot (forward torque proportional to the distance left,
//! less a damping term on the forward speed; differential torque
//! proportional to the bearing error, less one on the yaw rate), driving the 4WD
//! robot of `scenarios/straight_dry.toml` to a point 10 m ahead and 5 m to
//! the left.
//!
//!     cargo run --release --example custom_controller

use std::sync::Arc;

use terrasim::control::{Controller, Observation, wrap_angle};
use terrasim::sim::{Model, Sim};

/// Go to `goal`: T = kd * distance - kv * forward speed (capped), split by
/// kb * bearing error - kr * yaw rate. `Clone`, as every controller: a
/// snapshot of the run copies it.
#[derive(Clone)]
struct GoTo {
    goal: [f64; 2],
    /// Torque per metre left, N m/m.
    kd: f64,
    /// Torque per m/s of forward speed, N m s/m (damps the approach: with
    /// four wheels of 0.075 m on 13.6 kg of effective mass, kd 0.2 and kv
    /// 0.45 are critically damped).
    kv: f64,
    /// Differential torque per radian of bearing error, N m/rad.
    kb: f64,
    /// Differential torque per rad/s of yaw rate, N m s/rad.
    kr: f64,
    /// Cap of each wheel's torque, N m.
    cap: f64,
}

impl Controller for GoTo {
    fn command(&mut self, obs: &Observation, _dt: f64) -> Vec<f64> {
        let (dx, dy) = (
            self.goal[0] - obs.position[0],
            self.goal[1] - obs.position[1],
        );
        let dist = dx.hypot(dy);
        let bearing = wrap_angle(dy.atan2(dx) - obs.heading);
        let (s, c) = obs.heading.sin_cos();
        let speed = c * obs.velocity[0] + s * obs.velocity[1];
        // Slow down near the goal and while the goal is off to the side.
        let forward =
            (self.kd * dist * bearing.cos().max(0.0) - self.kv * speed).clamp(-self.cap, self.cap);
        let turn = (self.kb * bearing - self.kr * obs.yaw_rate).clamp(-self.cap, self.cap);
        obs.left
            .iter()
            .map(|&left| {
                let t = if left { forward - turn } else { forward + turn };
                t.clamp(-self.cap, self.cap)
            })
            .collect()
    }
}

/// Drive straight_dry's robot to a goal 10 m ahead and 5 m to the left for
/// `seconds`, printing progress every `print_every` ticks; returns the
/// final position and the goal.
fn drive(seconds: f64, print_every: u64) -> anyhow::Result<([f64; 2], [f64; 2])> {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/straight_dry.toml");
    let duration = format!("duration={seconds}");
    let model = Arc::new(Model::load(&path, &[&duration])?);
    let mut sim = Sim::new(model.clone(), None)?;
    let start = sim.robot(0).position();
    let goal = [start[0] + 10.0, start[1] + 5.0];
    sim.set_controller(
        0,
        Box::new(GoTo {
            goal,
            kd: 0.2,
            kv: 0.45,
            kb: 0.8,
            kr: 0.2,
            cap: 0.6,
        }),
    )?;
    for k in 0..model.ticks() {
        sim.step()?;
        if k % print_every == 0 {
            let p = sim.robot(0).position();
            println!(
                "t = {:5.1} s: at ({:6.2}, {:6.2}) m",
                sim.time(),
                p[0],
                p[1]
            );
        }
    }
    let p = sim.robot(0).position();
    Ok(([p[0], p[1]], goal))
}

fn main() -> anyhow::Result<()> {
    let (p, _) = drive(15.0, 2000)?;
    println!("final: ({:.2}, {:.2}) m", p[0], p[1]);
    Ok(())
}

#[cfg(test)]
mod tests {
    /// `cargo test` runs this (Cargo.toml: `test = true` for the example):
    /// the controller reaches its goal. Measured: 0.14 m from it after 15 s
    /// (README), at rest; bound 0.5 m (fails if its torques are dropped, its
    /// left/right split inverted, or its speed damping removed: the robot
    /// then orbits the goal, 2.2 m off at 15 s).
    #[test]
    fn the_go_to_point_controller_reaches_its_goal() {
        let (p, goal) = super::drive(15.0, u64::MAX).unwrap();
        let miss = (p[0] - goal[0]).hypot(p[1] - goal[1]);
        assert!(miss < 0.5, "ended at {p:?}, {miss:.2} m from {goal:?}");
    }
}
