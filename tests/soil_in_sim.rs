//! Soil inside the 3D simulation: the tyre spring and the soil in series.

mod common;

use terrasim::sim::World;
use terrasim::tyre::{SoilLibrary, WongReece};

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
    )
    .replace(
        "surface_library =",
        "soil_library = \"../terrain/soils.toml\"\nsurface_library =",
    );
    let s = common::scenario("rest_clay", &text);
    let mut w = World::build(&s).unwrap();
    for _ in 0..s.ticks() {
        w.step().unwrap();
    }
    let lib = SoilLibrary::load(&common::repo("terrain/soils.toml")).unwrap();
    let m = WongReece::new(lib.get("lean_clay_robot").unwrap().clone(), 0.075, 0.076);
    let total: f64 = w.robots[0].wheels.iter().map(|x| x.out.fz).sum();
    assert!(
        (total - 10.0 * 9.81).abs() / (10.0 * 9.81) < 0.005,
        "loads sum to m g: {total}"
    );
    for x in &w.robots[0].wheels {
        let z = m.sinkage_for_load(x.out.fz, x.out.slip).unwrap();
        assert!(
            (x.out.sinkage - z).abs() / z < 0.01,
            "sinkage {} vs direct {z} at load {}",
            x.out.sinkage,
            x.out.fz
        );
        assert_eq!(
            w.terrain.surfaces.names[x.out.surface as usize],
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
            s_clay = s_clay.max(w.robots[0].wheels[0].out.slip);
            z_clay = z_clay.max(w.robots[0].wheels[0].out.sinkage);
        }
    }
    assert!(v_clay < 0.98 * v_dry, "clay {v_clay} vs dry {v_dry}");
    assert!(
        s_clay > 0.02 && z_clay > 1e-4,
        "slip {s_clay}, sinkage {z_clay}"
    );
    // Back on hard ground the sinkage is zero again.
    assert_eq!(w.robots[0].wheels[0].out.sinkage, 0.0);
}
