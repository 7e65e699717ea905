//! The engine's own parts: what compile puts into the model reaches
//! rapier's world as the scenario says.

use super::common;

use terrasim::sim::{Model, State};

/// `contact_friction` is the friction of every rigid collider (terrain,
/// chassis, wheels against obstacles, obstacles), its default 0.5.
#[test]
fn contact_friction_reaches_every_rigid_collider() {
    let drive = "{ mode = \"torque\", torque = [0.0] }";
    let rest = common::robot_entry("r0", 0.0, 0.0, 0.0, drive)
        + "[[obstacle]]\nshape = \"box\"\nposition = [3.0, 0.0]\nsize = [0.4, 4.0, 0.5]\n";
    for (line, mu) in [("", 0.5), ("contact_friction = 0.8\n", 0.8)] {
        let text = common::flat_text("mu", "robot_dry", 20.0, 1.0, 1e-3, 2, &rest);
        let text = format!("{line}{text}");
        let s = common::scenario("mu", &text);
        let m = Model::compile(&s).unwrap();
        let st = State::new(&m, 1);
        let colliders: Vec<f64> = st
            .physics
            .colliders
            .iter()
            .map(|(_, c)| c.friction())
            .collect();
        // Terrain, the chassis box, four wheels, the obstacle.
        assert!(colliders.len() >= 7, "{colliders:?}");
        assert!(colliders.iter().all(|&f| f == mu), "{mu}: {colliders:?}");
    }
}
