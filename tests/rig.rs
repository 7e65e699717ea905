//! The single-wheel rig inside the full 3D simulation against an
//! independent Wong-Reece solution (tests/common/wong_reece.rs) for the same
//! load and slip: the tables, the series split, the hub hold and the rig
//! together. Fails if, e.g., the compaction resistance is not applied (DP
//! +30 % on clay at s = 0.2), or a soil's units are converted wrongly.

mod common;

use terrasim::tools::rig::{RigRequest, run_rig};

/// The reference's drawbar pull (N) and torque (N m).
struct Direct {
    drawbar_pull: f64,
    torque: f64,
}

#[test]
fn rig_steady_state_matches_direct_wong_reece_within_one_percent() {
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
        // Reference: an independent Wong-Reece (tests/common/wong_reece.rs:
        // the soil read from the TOML with its units converted by hand, plain
        // Simpson, no production code) at the load and slip the rig actually
        // held (the carriage weight, and the spin/speed ratio).
        let raw = common::wong_reece::soil(soil);
        assert!(
            (r.load - 24.525).abs() / 24.525 < 0.005,
            "{soil}: load {}",
            r.load
        );
        assert!((r.slip - slip).abs() < 0.005, "{soil}: slip {}", r.slip);
        let z = common::wong_reece::sinkage(&raw, 0.075, 0.076, r.load, r.slip);
        let [_, dp, t, _, _] =
            common::wong_reece::forces(&raw, 0.075, 0.076, z, r.slip, 0.0, 200_000);
        let d = Direct {
            drawbar_pull: dp,
            torque: t,
        };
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
