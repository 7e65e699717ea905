//! The passive rear pivot: follows the terrain's twist with every wheel
//! loaded, and stops at its 60 degree limit.

mod common;

use terrasim::scenario::Scenario;
use terrasim::sim::Sim;

#[test]
fn pivot_follows_the_terrain_twist_and_keeps_all_wheels_loaded() {
    let s = Scenario::load(&common::repo("scenarios/pivot_twist.toml")).unwrap();
    let mut w = Sim::build(&s).unwrap();
    let tw = 0.44;
    let roll = |w: &Sim, a: usize, b: usize| {
        // Cross-slope of an axle from the terrain under its two wheels (left up positive).
        let pl = w.robot(0).wheel(a).contact_point();
        let pr = w.robot(0).wheel(b).contact_point();
        let g = w.model();
        ((g.height(pl[0], pl[1]) - g.height(pr[0], pr[1])) / tw).atan()
    };
    let mut worst: f64 = 0.0;
    let mut max_twist: f64 = 0.0;
    let mut min_load = f64::INFINITY;
    for _ in 0..s.ticks() {
        w.step().unwrap();
        if w.time() < 1.0 {
            continue; // placement settles onto the saddles
        }
        let expected = roll(&w, 2, 3) - roll(&w, 0, 1);
        let pivot = w.robot(0).pivot_angles()[0];
        worst = worst.max((pivot - expected).abs());
        max_twist = max_twist.max(expected.abs());
        for x in w.robot(0).wheels() {
            min_load = min_load.min(x.fz());
        }
    }
    println!(
        "max twist {:.2} deg, worst pivot error {:.2} deg, min load {:.2} N",
        max_twist.to_degrees(),
        worst.to_degrees(),
        min_load
    );
    assert!(
        max_twist.to_degrees() > 8.0,
        "the terrain must twist the robot"
    );
    // 1.5 deg (measured 0.69): the axle roll from two contact points ignores
    // the tyres' unequal deflection (1-2 mm over 0.44 m = 0.2-0.3 deg) and the
    // chassis' own roll dynamics at 0.35 m/s over 1.4 m waves.
    assert!(
        worst.to_degrees() < 1.5,
        "pivot tracks the twist within 1.5 deg, worst {:.2}",
        worst.to_degrees()
    );
    // Every wheel keeps most of its 24.5 N static load (measured: at least
    // 20.2 N over 12.9 deg of twist). A rigid chassis could not: 12.9 deg
    // across the 0.44 m track is 0.10 m of height to take up, a hundred
    // times the 0.8 mm static tyre deflection, so one wheel would lift off
    // (load 0). Bound: half the static load.
    assert!(
        min_load > 12.26,
        "every wheel keeps load: min {min_load:.2} N"
    );
}

#[test]
fn pivot_stops_at_its_60_degree_limit() {
    // An internal torque on the joint (+ on the rear unit, - on the chassis,
    // like a motor in the bushing) drives it to its stop; no real terrain
    // needs 60 deg here.
    let mut rest = common::robot_entry(
        "r0",
        0.0,
        0.0,
        0.0,
        "{ mode = \"torque\", torque = [0.0, 0.0, 0.0, 0.0] }",
    );
    for (link, t) in [("rear_unit", 30.0), ("base_link", -30.0)] {
        rest += &format!(
            "[[disturbance]]\nrobot = \"r0\"\nlink = \"{link}\"\ntorque = [{t}, 0.0, 0.0]\nwindow = [0.5, 3.0]\n"
        );
    }
    let s = common::scenario(
        "pivot_limit",
        &common::flat_text("pivot_limit", "robot_dry", 20.0, 3.0, 1e-3, 4, &rest),
    );
    let mut w = Sim::build(&s).unwrap();
    let mut peak: f64 = 0.0;
    for _ in 0..s.ticks() {
        w.step().unwrap();
        peak = peak.max(w.robot(0).pivot_angles()[0].abs());
    }
    let end = w.robot(0).pivot_angles()[0].abs().to_degrees();
    println!("end {end:.3} deg, peak {:.3} deg", peak.to_degrees());
    // The plant issue's criterion: it stops at 60 +- 1 deg (also while it
    // gets there; measured 60.002 at rest, 60.08 at the peak). Fails if the
    // limit is not applied (the 30 N m pair spins the unit round) or is
    // compliant (rapier's multibody limits overshoot by degrees).
    assert!((end - 60.0).abs() < 1.0, "rests at {end}");
    assert!(
        peak.to_degrees() < 61.0,
        "overshoot to {}",
        peak.to_degrees()
    );
}
