//! The robot at rest on flat ground: static equilibrium is the analytic reference.

mod common;

use terrasim::GRAVITY;
use terrasim::sim::Sim;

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
    let mut w = Sim::build(&s).unwrap();
    // Let the initial placement settle (0.5 s), then measure 10 s.
    for _ in 0..500 {
        w.step().unwrap();
    }
    let p0 = w.robot(0).position();
    let mg = 10.0 * GRAVITY;
    let mut worst_load: f64 = 0.0;
    let mut worst_pivot: f64 = 0.0;
    let mut worst_drift: f64 = 0.0;
    for _ in 0..10_000 {
        w.step().unwrap();
        let sum: f64 = w.robot(0).wheels().map(|x| x.fz()).sum();
        worst_load = worst_load.max((sum - mg).abs() / mg);
        worst_pivot = worst_pivot.max(w.robot(0).pivot_angles()[0].abs().to_degrees());
        let p = w.robot(0).position();
        let drift = (0..3).map(|i| (p[i] - p0[i]).powi(2)).sum::<f64>().sqrt();
        worst_drift = worst_drift.max(drift);
    }
    // Measured: load sum 9e-7 of m g, drift 2e-12 m, pivot 2e-9 deg (the
    // contact solver holds the robot exactly; what is left is the solver's
    // rounding). The bounds sit ~100x above that and far below the plant
    // issue's own (0.5 %, 1 mm, 0.1 deg): a soft-contact or gravity-scale
    // slip (e.g. wheel masses left out of the load sum: 2 kg of 10) would
    // leave percent-level errors.
    assert!(
        worst_load < 1e-4,
        "load sum off by {:.4} %",
        worst_load * 100.0
    );
    assert!(worst_drift < 1e-6, "drift {worst_drift} m");
    assert!(worst_pivot < 1e-4, "pivot {worst_pivot} deg");
    // Symmetric robot with CoM at mid wheelbase: each wheel carries m g / 4
    // (measured within 3e-5 of it, the tyre springs' settling; a CoM moved 1 cm
    // along the 0.35 m wheelbase would move 5.7 % of a wheel's load).
    for x in w.robot(0).wheels() {
        assert!(
            (x.fz() - mg / 4.0).abs() / (mg / 4.0) < 1e-3,
            "wheel load {}",
            x.fz()
        );
    }
}
