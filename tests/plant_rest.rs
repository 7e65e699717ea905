//! The robot at rest on flat ground: static equilibrium is the analytic reference.

mod common;

use terrasim::sim::{GRAVITY, World};

#[test]
fn at_rest_for_10_s_loads_sum_to_mg_and_nothing_drifts() {
    let s = common::flat_one_robot(
        "rest",
        "robot_dry",
        "{ mode = \"torque\", torque = [0.0, 0.0, 0.0, 0.0] }",
        10.0,
        1e-3,
        4,
    );
    let mut w = World::build(&s).unwrap();
    // Let the initial placement settle (0.5 s), then measure 10 s.
    for _ in 0..500 {
        w.step().unwrap();
    }
    let (p0, _) = w.root_pose(0);
    let mg = 10.0 * GRAVITY;
    let mut worst_load: f64 = 0.0;
    let mut worst_pivot: f64 = 0.0;
    let mut worst_drift: f64 = 0.0;
    for _ in 0..10_000 {
        w.step().unwrap();
        let sum: f64 = w.robots[0].wheels.iter().map(|x| x.out.fz).sum();
        worst_load = worst_load.max((sum - mg).abs() / mg);
        worst_pivot = worst_pivot.max(w.pivot_angles(0)[0].abs().to_degrees());
        worst_drift = worst_drift.max((w.root_pose(0).0 - p0).length());
    }
    // Thresholds of the plant issue: 0.5 % of m g, 1 mm, 0.1 deg.
    assert!(
        worst_load < 0.005,
        "load sum off by {:.4} %",
        worst_load * 100.0
    );
    assert!(worst_drift < 1e-3, "drift {worst_drift} m");
    assert!(worst_pivot < 0.1, "pivot {worst_pivot} deg");
    // Symmetric robot with CoM at mid wheelbase: each wheel carries m g / 4
    // (1 % allows for the f32 rigid-body state).
    for x in &w.robots[0].wheels {
        assert!(
            (x.out.fz - mg / 4.0).abs() / (mg / 4.0) < 0.01,
            "wheel load {}",
            x.out.fz
        );
    }
}
