//! Robots collide with each other and with obstacles through rapier, while
//! their wheels never touch the terrain through rapier.

mod common;

use terrasim::sim::Sim;

#[test]
fn two_robots_meeting_head_on_collide_and_do_not_pass_through() {
    let drive = "{ mode = \"torque\", torque = [0.3, 0.3, 0.3, 0.3] }";
    let robots = common::robot_entry("a", -2.0, 0.0, 0.0, drive)
        + &common::robot_entry("b", 2.0, 0.0, 180.0, drive);
    let s = common::scenario(
        "head_on",
        &common::flat_text("head_on", "robot_dry", 40.0, 4.0, 1e-3, 2, &robots),
    );
    let mut w = Sim::build(&s).unwrap();
    let mut min_gap = f64::INFINITY;
    for _ in 0..s.ticks() {
        w.step().unwrap();
        let gap = w.robot(1).position()[0] - w.robot(0).position()[0];
        min_gap = min_gap.min(gap);
    }
    // Chassis boxes are 0.5 m long and the wheels stick out 0.0375 m beyond
    // them: the centres cannot come closer than ~0.5 m without interpenetration.
    assert!(
        min_gap > 0.45,
        "robots passed into each other: gap {min_gap}"
    );
    // And they met (4 m apart, ~1.4 m/s each by the meeting): the chassis
    // faces touch at a 0.5 m gap; 0.6 allows the wheels' rims, which reach
    // 0.0375 m beyond them, to touch first. Fails if collisions are culled
    // (the gap goes negative) or if the robots never move (it stays 4 m).
    assert!(min_gap < 0.6, "the robots never met: closest gap {min_gap}");
    assert!(
        w.robot(1).position()[0] > w.robot(0).position()[0],
        "robots swapped sides"
    );
}

#[test]
fn a_box_obstacle_stops_a_robot() {
    let drive = "{ mode = \"torque\", torque = [0.3, 0.3, 0.3, 0.3] }";
    let rest = common::robot_entry("a", 0.0, 0.0, 0.0, drive)
        + "[[obstacle]]\nshape = \"box\"\nposition = [3.0, 0.0]\nsize = [0.4, 4.0, 0.5]\n";
    let s = common::scenario(
        "wall",
        &common::flat_text("wall", "robot_dry", 40.0, 5.0, 1e-3, 2, &rest),
    );
    let mut w = Sim::build(&s).unwrap();
    let mut max_x = f64::NEG_INFINITY;
    for _ in 0..s.ticks() {
        w.step().unwrap();
        max_x = max_x.max(w.robot(0).position()[0]);
    }
    // Wall face at x = 2.8; the robot's front (chassis +0.25, wheel rims
    // +0.25) stops there: its centre stays below 2.8 - 0.25 (+1 cm contact slop).
    assert!(max_x < 2.56, "robot went into the wall: x = {max_x}");
    assert!(max_x > 2.3, "robot reached the wall: x = {max_x}");
}

#[test]
fn a_chassis_hitting_a_terrain_step_is_stopped_by_rapier_contact() {
    // A 0.2 m step (above the 7.5 cm ground clearance): the chassis box must
    // meet the step's face; the contact-pair cull may only drop chassis-terrain
    // pairs that are clear of the ground.
    let text = common::flat_text(
        "step_wall",
        "robot_dry",
        20.0,
        4.0,
        1e-3,
        2,
        &common::robot_entry(
            "a",
            -2.0,
            0.0,
            0.0,
            "{ mode = \"torque\", torque = [0.4, 0.4, 0.4, 0.4] }",
        ),
    )
    .replace(
        "kind = \"flat\"\nsize = [20, 20]",
        "kind = \"step\"\nsize = [20, 20]\nresolution = 401\nx = 0.0\nheight = 0.2",
    );
    assert!(text.contains("kind = \"step\""), "{text}");
    let s = common::scenario("step_wall", &text);
    let mut w = Sim::build(&s).unwrap();
    let mut max_x = f64::NEG_INFINITY;
    for _ in 0..s.ticks() {
        w.step().unwrap();
        max_x = max_x.max(w.robot(0).position()[0]);
    }
    // Chassis front at +0.25 m: its centre cannot pass x = -0.25 (+5 cm for
    // the step's 5 cm grid ramp and contact slop) while the step blocks it.
    assert!(
        max_x < -0.15,
        "the chassis went through the step: x = {max_x}"
    );
    // It reached the step (from x = -2 at 0.4 N m): its centre came within
    // 10 cm of where the chassis front meets the face. Fails if the robot
    // never moves or stops short.
    assert!(
        max_x > -0.35,
        "the robot never reached the step: x = {max_x}"
    );
}

#[test]
fn the_4wd_climbs_a_steeper_sand_grade_than_the_2wd() {
    // scenarios/sand_slope_*.toml: grade = 0.1 per metre past x = 0.
    let reach = |f: &str| {
        let s = terrasim::scenario::Scenario::load(&common::repo(f)).unwrap();
        let mut w = Sim::build(&s).unwrap();
        let mut x: f64 = f64::NEG_INFINITY;
        for _ in 0..s.ticks() {
            w.step().unwrap();
            x = x.max(w.robot(0).position()[0]);
        }
        x
    };
    let (x4, x2) = (
        reach("scenarios/sand_slope_4wd.toml"),
        reach("scenarios/sand_slope_2wd.toml"),
    );
    assert!(x4 > 1.0 && x2 > 0.5, "both climb a little: {x4} {x2}");
    // The 4WD's stall against an independent steady-state balance (the
    // soil from tests/common/wong_reece.rs; each wheel carries m g cos(t) /
    // 4, spinning at slip 1 as the 20 rad/s speed loop keeps it): it climbs
    // while 4 DP(1) > m g sin(t), and once stopped the hub hold keeps it up
    // to 4 (DP(1) + 2 Rc) = 4 (thrust + Rc), so it stays where it stops.
    // It stops past the climb limit by momentum (arriving at ~1.4 m/s; the
    // grade is 0.1 x): at most 1 m further (0.1 in grade; measured 0.35 m)
    // and below the hold limit. Fails if the compaction resistance is
    // dropped (the climb limit rises by ~0.2) or doubled (it stops short).
    let raw = common::wong_reece::soil("dry_sand_robot");
    let (r, b, mg) = (0.075, 0.076, 10.0 * 9.81);
    let at = |t: f64| {
        let w = mg * t.cos() / 4.0;
        let z = common::wong_reece::sinkage(&raw, r, b, w, 1.0);
        let f = common::wong_reece::forces(&raw, r, b, z, 1.0, 0.0, 20_000);
        (f[1], f[4])
    };
    let grade_where = |push: &dyn Fn(f64) -> f64| {
        let (mut lo, mut hi) = (0.0f64, 1.0f64);
        for _ in 0..30 {
            let t = 0.5 * (lo + hi);
            if 4.0 * push(t) > mg * t.sin() {
                lo = t;
            } else {
                hi = t;
            }
        }
        (0.5 * (lo + hi)).tan()
    };
    let climb = grade_where(&|t| at(t).0);
    let hold = grade_where(&|t| {
        let (dp, rc) = at(t);
        dp + 2.0 * rc
    });
    eprintln!(
        "4WD reached grade {:.3} (climb limit {climb:.3}, hold limit {hold:.3}); 2WD {:.3}",
        0.1 * x4,
        0.1 * x2
    );
    let top = (climb + 0.1).min(hold);
    assert!(
        (climb..=top).contains(&(0.1 * x4)),
        "4WD grade {:.3} outside [{climb:.3}, {top:.3}]",
        0.1 * x4
    );
    // The 2WD the same way: its two driven wheels (robot_2wd.urdf: CoM
    // 0.235 m behind the front axle of a 0.35 m base, ~0.09 m up, so they
    // carry m g (0.671 cos t - 0.26 sin t)) against the grade and the ball
    // caster's compaction resistance (radius 0.04 m, its equivalent width
    // from the fixed point at the mean static load per contact, as built)
    // plus its rolling resistance 0.03 at the rest of the load.
    let (rc_ball, mut bw) = (0.04, 0.04);
    for _ in 0..6 {
        let z = common::wong_reece::sinkage(&raw, rc_ball, bw, mg / 3.0, 0.0);
        bw = std::f64::consts::PI * (rc_ball * z / 2.0).sqrt();
    }
    let bw = (bw * 1e6).round() / 1e6;
    let climb2 = grade_where(&|t| {
        let front = mg * (0.671 * t.cos() - 0.26 * t.sin());
        let caster = mg * t.cos() - front;
        let zw = common::wong_reece::sinkage(&raw, r, b, front / 2.0, 1.0);
        let dp = common::wong_reece::forces(&raw, r, b, zw, 1.0, 0.0, 20_000)[1];
        let zc = common::wong_reece::sinkage(&raw, rc_ball, bw, caster, 0.0);
        let rc = common::wong_reece::forces(&raw, rc_ball, bw, zc, 0.0, 0.0, 20_000)[4];
        // grade_where compares 4 x this with m g sin t.
        (2.0 * dp - rc - 0.03 * caster) / 4.0
    });
    eprintln!("2WD climb limit {climb2:.3}");
    assert!(
        (climb2..=climb2 + 0.1).contains(&(0.1 * x2)),
        "2WD grade {:.3} outside [{climb2:.3}, {:.3}]",
        0.1 * x2,
        climb2 + 0.1
    );
    assert!(
        x4 > x2 + 0.5,
        "4WD (grade {:.0} %) must beat 2WD (grade {:.0} %)",
        10.0 * x4,
        10.0 * x2
    );
}
