//! Plug your own controller into terrasim: a go-to-point controller for a
//! skid-steered robot (forward torque proportional to the distance left,
//! differential torque proportional to the bearing error), driving the 4WD
//! robot of `scenarios/straight_dry.toml` to a point 10 m ahead and 5 m to
//! the left.
//!
//!     cargo run --release --example custom_controller

use terrasim::control::{Controller, Observation, wrap_angle};
use terrasim::scenario::Scenario;
use terrasim::sim::World;

/// Go to `goal`: T = kd * distance (capped), split by kb * bearing error.
struct GoTo {
    goal: [f64; 2],
    /// Torque per metre left, N m/m.
    kd: f64,
    /// Differential torque per radian of bearing error, N m/rad.
    kb: f64,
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
        // Slow down near the goal and while the goal is off to the side.
        let forward = (self.kd * dist * bearing.cos().max(0.0)).min(self.cap);
        let turn = (self.kb * bearing).clamp(-self.cap, self.cap);
        obs.left
            .iter()
            .map(|&left| {
                let t = if left { forward - turn } else { forward + turn };
                t.clamp(-self.cap, self.cap)
            })
            .collect()
    }
}

fn main() -> anyhow::Result<()> {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/straight_dry.toml");
    let mut s = Scenario::load(&path)?;
    s.duration = 15.0;
    let mut world = World::build(&s)?;
    world.set_controller(
        0,
        Box::new(GoTo {
            goal: [world.root_pose(0).0.x + 10.0, world.root_pose(0).0.y + 5.0],
            kd: 0.2,
            kb: 0.8,
            cap: 0.6,
        }),
    );
    let ticks = s.ticks();
    for k in 0..ticks {
        world.step()?;
        if k % 2000 == 0 {
            let (p, _) = world.root_pose(0);
            println!(
                "t = {:5.1} s: at ({:6.2}, {:6.2}) m",
                world.time(),
                p.x,
                p.y
            );
        }
    }
    let (p, _) = world.root_pose(0);
    println!("final: ({:.2}, {:.2}) m", p.x, p.y);
    Ok(())
}
