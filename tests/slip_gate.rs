//! Slip mode and the robot's speed: a skid-steered robot at rest turns by
//! spinning its wheels, so below `slip_min_speed` no wheel may enter slip
//! mode (every wheel's engagement torque is infinite); above it the ground
//! decides.

mod common;

use terrasim::scenario::Scenario;
use terrasim::sim::Sim;

#[test]
fn slip_mode_may_not_engage_below_the_minimum_speed() {
    let s = Scenario::load(&common::repo("scenarios/fig10_on_robust.toml")).unwrap();
    let min = s.formation.as_ref().unwrap().slip_min_speed;
    assert!(min > 0.0);
    let mut w = Sim::build(&s).unwrap();
    // At rest: gated.
    let o = w.observe(0, 0.9);
    assert!(o.transmittable.iter().all(|t| t.is_infinite()), "{o:?}");
    // Under way (the formation drive accelerates the robots past 1 m/s in
    // well under 2 s): the ground's own limit, the torque at robot_wet's
    // force peak at each wheel's load: mu* R Fz, with mu* from the closed
    // form of its Burckhardt law (c1 0.217, c2 15, c3 0.087 in
    // terrain/surfaces.toml: l* = ln(c1 c2 / c3) / c2, mu* = 0.1902). Within
    // 0.1 %: the same peak, the load the observation reports. (Measured:
    // 0.302 N m front, 0.398 rear while accelerating; 0.349 at rest.)
    while w
        .robot(1)
        .world_velocity()
        .iter()
        .map(|v| v * v)
        .sum::<f64>()
        .sqrt()
        < 2.0 * min
    {
        w.step().unwrap();
        assert!(w.time() < 5.0, "the centre robot never got under way");
    }
    let o = w.observe(1, 0.9);
    let (c1, c2, c3) = (0.217f64, 15.0f64, 0.087f64);
    let l = (c1 * c2 / c3).ln() / c2;
    let mu = c1 * (1.0 - (-c2 * l).exp()) - c3 * l;
    for (t, load) in o.transmittable.iter().zip(&o.load) {
        let want = mu * load * 0.075;
        assert!(
            (t - want).abs() < 1e-3 * want,
            "{t} vs {want} at {load} N: {o:?}"
        );
    }
    // And they differ by the load transfer: the rear wheels carry more.
    assert!(
        o.load[2] > o.load[0] && o.load[3] > o.load[1],
        "{:?}",
        o.load
    );
}
