//! Slip mode and the robot's speed: a skid-steered robot at rest turns by
//! spinning its wheels, so below `slip_min_speed` no wheel may enter slip
//! mode (every wheel's engagement torque is infinite); above it the ground
//! decides.

mod common;

use terrasim::scenario::Scenario;
use terrasim::sim::World;

#[test]
fn slip_mode_may_not_engage_below_the_minimum_speed() {
    let s = Scenario::load(&common::repo("scenarios/fig10_on.toml")).unwrap();
    let min = s.formation.as_ref().unwrap().slip_min_speed;
    assert!(min > 0.0);
    let mut w = World::build(&s).unwrap();
    // At rest: gated.
    let o = w.observe(0, 0.9);
    assert!(o.transmittable.iter().all(|t| t.is_infinite()), "{o:?}");
    // Under way (the formation drive accelerates the robots past 1 m/s in
    // well under 2 s): the ground's own limit, robot_wet's peak torque
    // 0.19 x 24.5 N x 0.075 m = 0.35 N m per wheel, within 15 % (load
    // transfer while accelerating).
    while w.robot_velocity(1).length() < 2.0 * min {
        w.step().unwrap();
        assert!(w.time() < 5.0, "the centre robot never got under way");
    }
    let o = w.observe(1, 0.9);
    for t in &o.transmittable {
        assert!((t / 0.349 - 1.0).abs() < 0.15, "{o:?}");
    }
}
