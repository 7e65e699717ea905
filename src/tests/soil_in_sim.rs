//! Soil inside the 3D simulation: the tyre spring and the soil in series.

use super::common;

use terrasim::sim::World;

#[test]
fn resting_sinkage_matches_the_direct_wong_reece_solution() {
    // Robot at rest on lean_clay_robot: each wheel's tabulated series split
    // must land on the sinkage that the direct Wong-Reece integration gives
    // for that wheel's load. 1 %: the load table is interpolated in log z.
    let text = common::flat_text(
        "rest_clay",
        "lean_clay_robot",
        20.0,
        3.0,
        1e-3,
        4,
        &common::robot_entry(
            "r0",
            0.0,
            0.0,
            0.0,
            "{ mode = \"torque\", torque = [0.0, 0.0, 0.0, 0.0] }",
        ),
    );
    let s = common::scenario("rest_clay", &text);
    let mut w = World::build(&s).unwrap();
    for _ in 0..s.ticks() {
        w.step().unwrap();
    }
    // Reference: the independent Wong-Reece of tests/common (the soil's
    // units converted there, plain Simpson).
    let raw = common::wong_reece::soil("lean_clay_robot");
    let total: f64 = w.state.robots[0].wheels.iter().map(|x| x.out.fz).sum();
    assert!(
        (total - 10.0 * 9.81).abs() / (10.0 * 9.81) < 0.005,
        "loads sum to m g: {total}"
    );
    for x in &w.state.robots[0].wheels {
        let z = common::wong_reece::sinkage(&raw, 0.075, 0.076, x.out.fz, x.out.slip);
        assert!(
            (x.out.sinkage - z).abs() / z < 0.01,
            "sinkage {} vs direct {z} at load {}",
            x.out.sinkage,
            x.out.fz
        );
        assert_eq!(
            w.model.terrain.surfaces.names[x.out.surface as usize],
            "lean_clay_robot"
        );
    }
}

#[test]
fn clay_strip_raises_slip_and_slows_the_robot() {
    // scenarios/asphalt_to_clay.toml: at a fixed wheel-speed target the
    // ground speed on clay is lower than on hard ground, by the slip.
    let s = terrasim::scenario::Scenario::load(&common::repo("scenarios/asphalt_to_clay.toml"))
        .unwrap();
    let mut w = World::build(&s).unwrap();
    let (mut v_dry, mut v_clay, mut s_clay, mut z_clay) = (0.0, 0.0, 0.0f64, 0.0f64);
    for _ in 0..s.ticks() {
        w.step().unwrap();
        let x = w.root_pose(0).0.x;
        let v = w.robot_velocity(0).x;
        if (-40.0..-37.0).contains(&x) {
            v_dry = v;
        }
        if (-29.0..-27.0).contains(&x) {
            v_clay = v;
            s_clay = s_clay.max(w.state.robots[0].wheels[0].out.slip);
            z_clay = z_clay.max(w.state.robots[0].wheels[0].out.sinkage);
        }
    }
    assert!(v_clay < 0.98 * v_dry, "clay {v_clay} vs dry {v_dry}");
    assert!(
        s_clay > 0.02 && z_clay > 1e-4,
        "slip {s_clay}, sinkage {z_clay}"
    );
    // Back on hard ground the sinkage is zero again.
    assert_eq!(w.state.robots[0].wheels[0].out.sinkage, 0.0);
}

#[test]
fn the_2wd_caster_sinks_into_sand_by_its_own_size() {
    // The caster ball (robot_2wd.urdf: radius 0.04 m) is a rigid wheel of its
    // radius whose width b gives a ball's front contact area at its sinkage,
    // b = pi sqrt(r z / 2) (docs/invariants.md). At rest on dry_sand_robot its sinkage
    // must be the direct Wong-Reece solution for its load at that width,
    // within 1 % (the tabulated series split, as for the wheels), and the
    // loads must sum to m g. Before, a hard ball on every ground: 0 mm.
    let text = r#"
name = "caster_rest"
duration = 2.0
surface_library = "../terrain/surfaces.toml"
soil_library = "../terrain/soils.toml"
solver_iterations = 4
[terrain]
kind = "flat"
size = [20.0, 20.0]
[surface]
default = "dry_sand_robot"
[[robot]]
name = "r0"
urdf = "../robot_2wd.urdf"
position = [0.0, 0.0]
drive = { mode = "torque", torque = [0.0, 0.0] }
"#;
    let s = common::scenario("caster_rest", text);
    let mut w = World::build(&s).unwrap();
    for _ in 0..s.ticks() {
        w.step().unwrap();
    }
    let r = &w.state.robots[0];
    let (load, sinkage) = (r.caster_loads[0], r.caster_sinkage[0]);
    let total: f64 = r.wheels.iter().map(|x| x.out.fz).sum::<f64>() + load;
    assert!((total - 98.1).abs() / 98.1 < 0.005, "loads sum to {total}");
    // Reference: the independent Wong-Reece of tests/common, with the
    // width's fixed point at the mean static load per contact (as built).
    let raw = common::wong_reece::soil("dry_sand_robot");
    let mut b = 0.04;
    for _ in 0..6 {
        let z = common::wong_reece::sinkage(&raw, 0.04, b, 98.1 / 3.0, 0.0);
        b = std::f64::consts::PI * (0.04 * z / 2.0).sqrt();
    }
    let b = (b * 1e6).round() / 1e6;
    let z = common::wong_reece::sinkage(&raw, 0.04, b, load, 0.0);
    let rc = common::wong_reece::forces(&raw, 0.04, b, z, 0.0, 0.0, 200_000)[4];
    eprintln!(
        "caster: load {load:.2} N, sinkage {:.2} mm (direct {:.2} mm), width {b:.4} m, compaction {rc:.2} N ({:.3} of its load)",
        sinkage * 1e3,
        z * 1e3,
        rc / load
    );
    assert!(sinkage > 1e-3, "the ball sinks: {sinkage}");
    assert!(
        (sinkage - z).abs() / z < 0.01,
        "caster sinkage {sinkage} vs direct {z} at {load} N (width {b})"
    );
}
