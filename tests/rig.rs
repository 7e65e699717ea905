//! The single-wheel rig inside the full 3D simulation against the direct
//! Wong-Reece solution for the same load and slip.

mod common;

use terrasim::rig::{RigRequest, run_rig};
use terrasim::tyre::{SoilLibrary, WongReece};

#[test]
fn rig_steady_state_matches_direct_wong_reece_within_one_percent() {
    let lib = SoilLibrary::load(&common::repo("terrain/soils.toml")).unwrap();
    for (soil, slip) in [
        ("lean_clay_robot", 0.2),
        ("lean_clay_robot", 0.5),
        ("dry_sand_robot", 0.3),
    ] {
        let req = RigRequest {
            ground: soil.into(),
            load: 24.525,
            slip,
            speed: 0.5,
            wheel: (0.075, 0.076),
            duration: 4.0,
            repo: common::repo(""),
            scratch: std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("rig"),
        };
        let r = run_rig(&req).unwrap();
        // Reference: the direct integration at the load and slip the rig
        // actually held (the carriage weight, and the spin/speed ratio).
        let m = WongReece::new(lib.get(soil).unwrap().clone(), 0.075, 0.076);
        assert!(
            (r.load - 24.525).abs() / 24.525 < 0.005,
            "{soil}: load {}",
            r.load
        );
        assert!((r.slip - slip).abs() < 0.005, "{soil}: slip {}", r.slip);
        let z = m.sinkage_for_load(r.load, r.slip).unwrap();
        let d = m.forces_at(z, r.slip, 0.0);
        // 1 %, the bound: the rig reads the tabulated soil (within
        // 0.5 %) through the tyre-soil series split.
        assert!(
            (r.sinkage - z).abs() / z < 0.01,
            "{soil} s={slip}: sinkage {} vs {z}",
            r.sinkage
        );
        assert!(
            (r.drawbar_pull - d.drawbar_pull).abs() / d.drawbar_pull.abs() < 0.01,
            "{soil} s={slip}: DP {} vs {}",
            r.drawbar_pull,
            d.drawbar_pull
        );
        assert!(
            (r.torque - d.torque).abs() / d.torque < 0.01,
            "{soil} s={slip}: T {} vs {}",
            r.torque,
            d.torque
        );
    }
}
