//! Robots collide with each other and with obstacles through rapier, while
//! their wheels never touch the terrain through rapier.

mod common;

use terrasim::sim::World;

#[test]
fn two_robots_meeting_head_on_collide_and_do_not_pass_through() {
    let drive = "{ mode = \"torque\", torque = [0.3, 0.3, 0.3, 0.3] }";
    let robots = common::robot_entry("a", -2.0, 0.0, 0.0, drive)
        + &common::robot_entry("b", 2.0, 0.0, 180.0, drive);
    let s = common::scenario(
        "head_on",
        &common::flat_text("head_on", "robot_dry", 40.0, 4.0, 1e-3, 2, &robots),
    );
    let mut w = World::build(&s).unwrap();
    let mut min_gap = f64::INFINITY;
    for _ in 0..s.ticks() {
        w.step().unwrap();
        let gap = w.root_pose(1).0.x - w.root_pose(0).0.x;
        min_gap = min_gap.min(gap);
    }
    // Chassis boxes are 0.5 m long and the wheels stick out 0.0375 m beyond
    // them: the centres cannot come closer than ~0.5 m without interpenetration.
    assert!(
        min_gap > 0.45,
        "robots passed into each other: gap {min_gap}"
    );
    assert!(
        w.root_pose(1).0.x > w.root_pose(0).0.x,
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
    let mut w = World::build(&s).unwrap();
    let mut max_x = f64::NEG_INFINITY;
    for _ in 0..s.ticks() {
        w.step().unwrap();
        max_x = max_x.max(w.root_pose(0).0.x);
    }
    // Wall face at x = 2.8; the robot's front (chassis +0.25, wheel rims
    // +0.25) stops there: its centre stays below 2.8 - 0.25 (+1 cm contact slop).
    assert!(max_x < 2.56, "robot went into the wall: x = {max_x}");
    assert!(max_x > 2.3, "robot reached the wall: x = {max_x}");
}
