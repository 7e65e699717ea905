//! The single-wheel rig inside the full 3D simulation against an
//! independent Wong-Reece solution (tests/common/wong_reece.rs) for the same
//! load and slip: the tables, the series split, the hub hold and the rig
//! together. Fails if, e.g., the compaction resistance is not applied (DP
//! +30 % on clay at s = 0.2), or a soil's units are converted wrongly.

use super::common;

use terrasim::tools::rig::{RigRequest, RigResult, run_passes};

fn run_rig(req: &RigRequest) -> Result<Vec<RigResult>, terrasim::run::RunError> {
    Ok(run_passes(req)?.0)
}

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
            then_slip: None,
            speed: 0.5,
            wheel: (0.075, 0.076),
            duration: 4.0,
            passes: 1,
            repo: common::repo(""),
            scratch: common::tmp().join("rig"),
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
        then_slip: None,
        speed: 0.5,
        wheel: (0.075, 0.076),
        duration: 3.0,
        passes: 3,
        repo: common::repo(""),
        scratch: common::tmp().join("rig_passes"),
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

#[test]
fn a_wheel_spinning_harder_in_a_rut_digs_it_deeper_and_a_gentler_one_does_not() {
    // Two passes along one lane of deformable dry sand (Wong's Table 2.3
    // LLL sand), the second at another slip. In Wong-Reece the stress peak
    // moves forward with slip (theta_m = (c1 + c2 i) theta_1), so a wheel
    // at slip 0.8 needs ~14 % more sinkage to carry the same load than at
    // 0.1. Driven harder over the gentle pass's rut, the wheel must dig down
    // to that deeper sinkage (the soil below the rut is virgin beyond its
    // history); driven gently over the hard pass's rut, it rides the
    // elastic reload line inside it and sinks no deeper than the rut.
    let raw = common::wong_reece::soil("dry_sand");
    let (r, b) = (0.075, 0.076);
    let fresh = |p: &RigResult| common::wong_reece::sinkage(&raw, r, b, p.load, p.slip);
    let passes = |slip: f64, then: f64| {
        run_rig(&RigRequest {
            ground: "dry_sand".into(),
            load: 24.525,
            slip,
            then_slip: Some(then),
            speed: 0.5,
            wheel: (r, b),
            duration: 3.0,
            passes: 2,
            repo: common::repo(""),
            scratch: common::tmp().join(format!("rig_dig_{slip}_{then}")),
        })
        .unwrap()
    };
    let up = passes(0.1, 0.8);
    let down = passes(0.8, 0.1);
    for (what, p) in [("gentle first", &up[0]), ("hard first", &down[0])] {
        // Fresh soil: the independent Wong-Reece sinkage at the pass's own
        // load and slip; 2 % as the first rig test's sinkage (1 %) plus the
        // settling at the lane's start that the averaging window still sees.
        let z = fresh(p);
        assert!(
            (p.sinkage - z).abs() < 0.02 * z,
            "{what}: sinkage {:.3} mm against fresh soil's {:.3} mm at slip {:.3}",
            p.sinkage * 1e3,
            z * 1e3,
            p.slip
        );
    }
    // Harder in the rut: as deep as fresh soil at the harder slip, which
    // is deeper than the rut.
    let show = |p: &[RigResult], z: f64| {
        eprintln!(
            "slip {:.2} then {:.2}: {:.3} then {:.3} mm (fresh soil at the second slip {:.3} mm)",
            p[0].slip,
            p[1].slip,
            p[0].sinkage * 1e3,
            p[1].sinkage * 1e3,
            z * 1e3
        )
    };
    let z_hard = fresh(&up[1]);
    show(&up, z_hard);
    assert!(
        (up[1].sinkage - z_hard).abs() < 0.02 * z_hard,
        "dug to {:.3} mm against fresh soil's {:.3} mm at slip {:.3}",
        up[1].sinkage * 1e3,
        z_hard * 1e3,
        up[1].slip
    );
    assert!(up[1].sinkage > 1.08 * up[0].sinkage, "no dig-in: {up:?}");
    // Gentler in the rut: no deeper than the rut the hard pass left, and
    // deeper than it would sink in fresh soil at its own slip (the rut
    // bottom is already below that).
    let z_gentle = fresh(&down[1]);
    show(&down, z_gentle);
    assert!(
        down[1].sinkage <= 1.005 * down[0].sinkage,
        "a gentler wheel sank deeper than the rut: {down:?}"
    );
    assert!(
        down[1].sinkage > z_gentle,
        "the gentle wheel sank only {:.3} mm, as on fresh soil ({:.3} mm)",
        down[1].sinkage * 1e3,
        z_gentle * 1e3
    );
}
