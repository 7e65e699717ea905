//! Robots collide with each other and with obstacles through rapier, while
//! their wheels never touch the terrain through rapier.

mod common;

use terrasim::sim::World;

#[test]
fn two_robots_meeting_head_on_collide_and_do_not_pass_through() {
    let s = common::scenario(
        "head_on",
        r#"
name = "head_on"
duration = 4.0
surface_library = "../terrain/surfaces.toml"
[terrain]
kind = "flat"
size = [40.0, 40.0]
[surface]
default = "robot_dry"
[[robot]]
name = "a"
urdf = "../robot.urdf"
position = [-2.0, 0.0]
drive = { mode = "torque", torque = [0.3, 0.3, 0.3, 0.3] }
[[robot]]
name = "b"
urdf = "../robot.urdf"
position = [2.0, 0.0]
yaw_deg = 180.0
drive = { mode = "torque", torque = [0.3, 0.3, 0.3, 0.3] }
"#,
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
    let s = common::scenario(
        "wall",
        r#"
name = "wall"
duration = 5.0
surface_library = "../terrain/surfaces.toml"
[terrain]
kind = "flat"
size = [40.0, 40.0]
[surface]
default = "robot_dry"
[[robot]]
name = "a"
urdf = "../robot.urdf"
position = [0.0, 0.0]
drive = { mode = "torque", torque = [0.3, 0.3, 0.3, 0.3] }
[[obstacle]]
shape = "box"
position = [3.0, 0.0]
size = [0.4, 4.0, 0.5]
"#,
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
