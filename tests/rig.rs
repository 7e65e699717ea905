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
            passes: 1,
            repo: common::repo(""),
            scratch: std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("rig"),
        };
        let r = run_rig(&req).unwrap().remove(0);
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

#[test]
fn later_passes_in_the_rut_sink_no_deeper_and_turn_the_wheel_as_easily() {
    // Three passes of the same wheel at the same load and slip along one
    // lane of deformable dry sand. Under Wong's repetitive loading a
    // wheel at the load that made the rut reloads elastically to exactly
    // the rut's history: the same total sinkage, no new plastic sinkage
    // (so no compaction), the same shear (same load) and so the same
    // torque. 2 % allows the carriage's settling between passes.
    let req = RigRequest {
        ground: "dry_sand_robot".into(),
        load: 24.525,
        slip: 0.3,
        speed: 0.5,
        wheel: (0.075, 0.076),
        duration: 3.0,
        passes: 3,
        repo: common::repo(""),
        scratch: std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("rig_passes"),
    };
    let r = run_rig(&req).unwrap();
    assert_eq!(r.len(), 3);
    // And the drawbar pull gains what the first pass paid for compaction
    // (DP = thrust - Rc, and Rc is now 0): the independent Wong-Reece's
    // Rc at the first pass's load and slip; 5 % for the rig's settling.
    let raw = common::wong_reece::soil("dry_sand_robot");
    let z = common::wong_reece::sinkage(&raw, 0.075, 0.076, r[0].load, r[0].slip);
    let [_, _, _, _, rc] =
        common::wong_reece::forces(&raw, 0.075, 0.076, z, r[0].slip, 0.0, 200_000);
    for p in &r[1..] {
        let gain = p.drawbar_pull - r[0].drawbar_pull;
        assert!(
            (gain - rc).abs() < 0.05 * rc,
            "DP gain {gain:.3} N against Rc {rc:.3} N"
        );
    }
    for p in &r[1..] {
        assert!(
            (p.sinkage - r[0].sinkage).abs() < 0.02 * r[0].sinkage,
            "sinkage {} mm against the first pass's {} mm",
            p.sinkage * 1e3,
            r[0].sinkage * 1e3
        );
        assert!((p.torque - r[0].torque).abs() < 0.02 * r[0].torque.abs());
    }
}
