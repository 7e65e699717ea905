//! The Wong-Reece soil model against the check cases of
//! the analytic n = 1 integrals, the independent Wong-Reece of tests/common,
//! and the behaviour the soil issue requires of every library soil.

mod common;

use terrasim::tyre::{Soil, SoilLibrary, WongReece};

const R: f64 = 0.075;
const B: f64 = 0.076;
/// Static wheel load of the 10 kg robot, N.
const W: f64 = 10.0 * 9.81 / 4.0;

fn library() -> SoilLibrary {
    SoilLibrary::load(&common::repo("terrain/soils.toml")).unwrap()
}

fn model(name: &str) -> WongReece {
    WongReece::new(library().get(name).unwrap().clone(), R, B)
}

#[test]
fn janosi_identity() {
    // tau(j = K) / tau_max = 1 - 1/e exactly (§5.1), tol 1e-9.
    assert!((WongReece::janosi(0.01, 0.01) - 0.632121).abs() < 1e-6);
    assert!((WongReece::janosi(0.01, 0.01) - (1.0 - (-1f64).exp())).abs() < 1e-12);
    assert!((WongReece::janosi(-0.02, 0.01) + (1.0 - (-2f64).exp())).abs() < 1e-12);
}

fn n1_soil() -> Soil {
    Soil {
        name: "n1".into(),
        n: 1.0,
        kc: 990.0,
        kphi: 1.52843e6,
        cohesion: 0.0,
        phi: 0.0,
        k_shear: 0.01,
        k_lateral: 0.01,
        c1: 0.0,
        c2: 0.0,
        rebound: None,
    }
}

#[test]
fn n_equal_one_load_and_compaction_integrals_are_analytic() {
    // §5.2: r = 0.075, b = 0.0762, theta1 = 20 deg, sigma = k_eq (cos t - cos t1),
    // no shear, theta2 = 0: W = r b k_eq (t1 - sin t1 cos t1) / 2 = 9.14135 N (tol 1e-4 rel).
    let m = WongReece::new(n1_soil(), 0.075, 0.0762);
    let t1 = 20f64.to_radians();
    let z = 0.075 * (1.0 - t1.cos());
    let f = m.forces_at(z, 0.0, 0.0);
    assert!((f.load - 9.14135).abs() / 9.14135 < 1e-4, "{}", f.load);
    // Compaction resistance of the same stress: DP = -r b k_eq (1 - cos t1)^2 / 2.
    let k_eq = (990.0 / 0.0762 + 1.52843e6) * 0.075;
    let dp = -0.075 * 0.0762 * k_eq * (1.0 - t1.cos()).powi(2) / 2.0;
    assert!(
        (f.drawbar_pull - dp).abs() / dp.abs() < 1e-6,
        "{} vs {dp}",
        f.drawbar_pull
    );
}

#[test]
fn production_quadrature_matches_an_independent_one_for_every_soil() {
    // The reference (tests/common/wong_reece.rs) reads each soil from the
    // TOML and converts its units itself, and integrates by plain Simpson:
    // so a wrong unit conversion in the library (a cohesion 20 % off moves
    // clay's DP(0.2) by ~18 %), a wrong lateral shear or a wrong compaction
    // integral fails here, not only a wrong quadrature. Within 0.1 % (the
    // soil issue's bound): load, torque, compaction and lateral force
    // relative to themselves, drawbar pull (which crosses zero) relative to
    // the load.
    let lib = library();
    for name in lib.names() {
        let s = lib.get(name).unwrap();
        let raw = common::wong_reece::soil(name);
        let m = WongReece::new(s.clone(), R, B);
        let z0 = m
            .sinkage_for_load(W.min(0.5 * m.capacity(0.2)), 0.2)
            .unwrap();
        for z in [0.5 * z0, z0, 2.0 * z0] {
            for (slip, beta) in [(-0.3, 0.0), (0.1, 0.1), (0.5, 0.3), (1.0, 0.0)] {
                let f = m.forces_at(z, slip, beta);
                let [w, dp, t, fy, rc] =
                    common::wong_reece::forces(&raw, R, B, z, slip, beta, 200_000);
                // (quantity, production, reference, scale of the 0.1 % bound)
                for (q, got, want, scale) in [
                    ("W", f.load, w, w),
                    ("DP", f.drawbar_pull, dp, w),
                    ("T", f.torque, t, t),
                    ("Rc", f.compaction, rc, rc),
                    ("Fy", f.lateral, fy, fy),
                ] {
                    assert!(
                        (got - want).abs() <= 1e-3 * scale.abs().max(1e-9),
                        "{name} z={z} s={slip} b={beta}: {q} {got} vs {want}"
                    );
                }
            }
        }
    }
}

#[test]
fn the_calibrated_soils_give_the_curves_soils_toml_states() {
    // terrain/soils.toml states the robot-scale calibrations' curves (at
    // the static wheel load W = 24.53 N); the independent model must give
    // them, to the digits stated (half a unit of the last digit), so the
    // numbers there are guarded: lean_clay_robot sinkage 0.55-0.63 mm,
    // DP(0.2) 4.6 N, DP(0.5) 12.3 N, DP(1) 23.3 N, T(1) 1.87 N m;
    // dry_sand_robot sinkage 8.1-8.3 mm, DP(0.2) 3.6 N, DP(0.5) 7.0 N,
    // DP(1) 8.7 N, T(1) 1.00 N m.
    let load = 24.525;
    for (name, (z_lo, z_hi), dps, t1) in [
        (
            "lean_clay_robot",
            (0.55e-3, 0.63e-3),
            [(0.2, 4.6), (0.5, 12.3), (1.0, 23.3)],
            1.87,
        ),
        (
            "dry_sand_robot",
            (8.1e-3, 8.3e-3),
            [(0.2, 3.6), (0.5, 7.0), (1.0, 8.7)],
            1.00,
        ),
    ] {
        let raw = common::wong_reece::soil(name);
        // Sinkage over the driving slips (0.1-1), as the file states it.
        for s in [0.1, 0.2, 0.5, 1.0] {
            let z = common::wong_reece::sinkage(&raw, R, B, load, s);
            assert!(
                z >= z_lo - 0.005e-3 && z <= z_hi + 0.005e-3,
                "{name} s={s}: sinkage {:.3} mm",
                z * 1e3
            );
        }
        for (s, want) in dps {
            let z = common::wong_reece::sinkage(&raw, R, B, load, s);
            let [_, dp, t, _, _] = common::wong_reece::forces(&raw, R, B, z, s, 0.0, 200_000);
            assert!(
                (dp - want).abs() <= 0.05,
                "{name}: DP({s}) {dp:.3} vs {want}"
            );
            if s == 1.0 {
                assert!((t - t1).abs() <= 0.005, "{name}: T(1) {t:.4} vs {t1}");
            }
        }
    }
}

#[test]
fn sinkage_round_trip() {
    let lib = library();
    for name in lib.names() {
        let m = WongReece::new(lib.get(name).unwrap().clone(), R, B);
        for (load, slip) in [(W, 0.0), (W, 0.4), (2.0 * W, 0.8), (0.3 * W, -0.5)] {
            let Some(z) = m.sinkage_for_load(load, slip) else {
                // Past the soil's capacity the wheel sinks to its axle.
                assert!(
                    m.capacity(slip) < load,
                    "{name}: no sinkage found below capacity"
                );
                continue;
            };
            let back = m.forces_at(z, slip, 0.0).load;
            assert!(
                (back - load).abs() / load < 1e-6,
                "{name}: {load} -> z {z} -> {back}"
            );
        }
    }
}

#[test]
fn drawbar_pull_and_torque_rise_with_slip_and_braking_pulls_back() {
    let lib = library();
    for name in lib.names() {
        let m = WongReece::new(lib.get(name).unwrap().clone(), R, B);
        // Soils too soft for the robot's weight (fresh snow sinks the wheel to
        // its axle) are checked at half their capacity instead.
        let cap = [-0.5, -0.1, 0.05, 0.5, 1.0]
            .iter()
            .map(|&s| m.capacity(s))
            .fold(f64::INFINITY, f64::min);
        let load = W.min(0.5 * cap);
        let at = |slip: f64| m.forces_at(m.sinkage_for_load(load, slip).unwrap(), slip, 0.0);
        let mut last = at(0.05);
        for k in 2..=20 {
            let f = at(0.05 * k as f64);
            assert!(
                f.drawbar_pull > last.drawbar_pull,
                "{name}: DP falls at slip {}",
                0.05 * k as f64
            );
            assert!(
                f.torque > last.torque,
                "{name}: T falls at slip {}",
                0.05 * k as f64
            );
            last = f;
        }
        // Braking up to a 50 % skid. A fully locked wheel (s = -1) on a
        // cohesive soil is outside the shortcut braking law (theta_m with |s|,
        // sign-aware shear): there the backward shear outweighs the normal
        // stress and the load no longer rises with sinkage. (At light braking
        // a deeply sunk wheel still shears forward at the front of its contact,
        // where the rim moves mostly downward: j > 0 there for s = -0.1 in
        // fresh snow, as the kinematics say, and its net torque can stay
        // positive; the drawbar pull is negative from 30 % skid on.)
        for s in [-0.3, -0.5] {
            let f = at(s);
            assert!(
                f.drawbar_pull < 0.0,
                "{name}: braking at {s}: DP {} T {}",
                f.drawbar_pull,
                f.torque
            );
        }
    }
}

#[test]
fn fresh_snow_cannot_carry_the_robot() {
    // U.S. snow: p(z = r) = (kc / b + kphi) r^n = 4.05 kPa over a contact of
    // ~r b -> ~20 N < 24.5 N: the 10 kg robot sinks to its axles.
    let m = model("snow_us");
    assert!(
        m.capacity(0.0) < W && m.capacity(0.0) > 10.0,
        "{}",
        m.capacity(0.0)
    );
    assert!(m.sinkage_for_load(W, 0.0).is_none());
}

#[test]
fn large_vehicle_soils_reproduce_the_small_wheel_pitfall() {
    // The small-wheel pitfall (computed for this project from Wong's Table
    // 2.3 rows and the robot's 0.075 m x 0.076 m wheel at 24.5 N): dry sand
    // sinks 13-16 mm with DP/W ~ -0.14 at i = 0.1; WES lean clay sinks
    // ~0.02 mm with DP/W ~ 0.01 at i = 0.2. Tolerance 15 %: two digits given.
    let sand = model("dry_sand");
    let z = sand.sinkage_for_load(W, 0.1).unwrap();
    assert!((0.013..=0.016).contains(&z), "{z}");
    let r = sand.forces_at(z, 0.1, 0.0).drawbar_pull / W;
    assert!((r + 0.14).abs() < 0.15 * 0.14, "{r}");
    let clay = model("lean_clay_22");
    let z = clay.sinkage_for_load(W, 0.2).unwrap();
    assert!((z - 2e-5).abs() < 0.15 * 2e-5, "{z}");
    let r = clay.forces_at(z, 0.2, 0.0).drawbar_pull / W;
    assert!((r - 0.01).abs() < 0.15 * 0.01, "{r}");
}

#[test]
fn robot_calibrations_meet_the_papers_fig_3b() {
    // Ray et al. 2006, Fig. 3b: lean clay net Fx to roughly 20-25 N by slip 1, dry sand less,
    // resistive torque up to ~2 N m, and DP r <= T at every driving slip.
    let at = |m: &WongReece, s: f64| m.forces_at(m.sinkage_for_load(W, s).unwrap(), s, 0.0);
    let clay = model("lean_clay_robot");
    let sand = model("dry_sand_robot");
    let (c1, s1) = (at(&clay, 1.0), at(&sand, 1.0));
    assert!(
        (20.0..=25.0).contains(&c1.drawbar_pull),
        "clay DP(1) {}",
        c1.drawbar_pull
    );
    assert!(c1.torque <= 2.2, "clay T(1) {}", c1.torque);
    assert!(
        s1.drawbar_pull > 0.0 && s1.drawbar_pull < c1.drawbar_pull,
        "sand {}",
        s1.drawbar_pull
    );
    for m in [&clay, &sand] {
        for k in 1..=10 {
            let f = at(m, 0.1 * k as f64);
            assert!(
                f.drawbar_pull * R <= f.torque,
                "{}: DP r {} > T {}",
                m.soil.name,
                f.drawbar_pull * R,
                f.torque
            );
        }
    }
}

#[test]
fn lateral_force_opposes_the_slip_angle() {
    let m = model("lean_clay_robot");
    let z = m.sinkage_for_load(W, 0.2).unwrap();
    let f = m.forces_at(z, 0.2, 0.2);
    let g = m.forces_at(z, 0.2, -0.2);
    assert!(
        f.lateral < 0.0 && (f.lateral + g.lateral).abs() < 1e-9,
        "{} {}",
        f.lateral,
        g.lateral
    );
    assert!(m.forces_at(z, 0.2, 0.4).lateral < f.lateral);
}

#[test]
fn bad_soil_values_name_file_entry_and_field() {
    let p = std::path::Path::new("bad_soils.toml");
    let good = "[soil.x]\nn = 0.5\nkc_kN = 1.0\nkphi_kN = 100.0\nc_kPa = 1.0\nphi_deg = 20.0\nK_m = 0.01\nKy_m = 0.01\nc1 = 0.4\nc2 = 0.3\nsource = \"t\"\n";
    assert!(SoilLibrary::parse(good, p).is_ok());
    for (from, to, field) in [
        ("n = 0.5", "n = 0.0", "`n`"),
        ("n = 0.5", "n = -1.0", "`n`"),
        ("K_m = 0.01", "K_m = 0.0", "`K_m`"),
        ("phi_deg = 20.0", "phi_deg = 75.0", "`phi_deg`"),
        ("phi_deg = 20.0", "phi_deg = -1.0", "`phi_deg`"),
        ("c_kPa = 1.0", "c_kPa = -3.0", "`c_kPa`"),
        ("kphi_kN = 100.0", "kphi_kN = nan", "`kphi_kN`"),
        // The rebound of soil that keeps its ruts.
        ("c2 = 0.3", "c2 = 0.3\nk0_kN = -5.0", "`k0_kN`"),
        ("c2 = 0.3", "c2 = 0.3\nAu_kN = nan", "`Au_kN`"),
        ("c2 = 0.3", "c2 = 0.3\nk0_kN = 0.0\nAu_kN = 0.0", "`k0_kN`"),
    ] {
        let e = SoilLibrary::parse(&good.replace(from, to), p)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("bad_soils.toml") && e.contains("`x`") && e.contains(field),
            "{e}"
        );
    }
    // A misspelt rebound field is refused, naming what is known.
    let e = SoilLibrary::parse(&good.replace("c2 = 0.3", "c2 = 0.3\nk0 = 5.0"), p)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("bad_soils.toml") && e.contains("`k0`") && e.contains("k0_kN"),
        "{e}"
    );
    // A rebound given by either field alone is read, in SI.
    let one = SoilLibrary::parse(&good.replace("c2 = 0.3", "c2 = 0.3\nAu_kN = 2.0"), p).unwrap();
    let r = one.get("x").unwrap().rebound.unwrap();
    assert_eq!((r.k0, r.a_u), (0.0, 2000.0));
    assert!(
        SoilLibrary::parse(good, p)
            .unwrap()
            .get("x")
            .unwrap()
            .rebound
            .is_none()
    );
    let e = SoilLibrary::parse(&good.replace("Ky_m = 0.01\n", ""), p)
        .unwrap_err()
        .to_string();
    assert!(e.contains("bad_soils.toml") && e.contains("Ky_m"), "{e}");
    let e = library().get("moon_dust").unwrap_err().to_string();
    assert!(
        e.contains("soils.toml") && e.contains("moon_dust") && e.contains("lean_clay_robot"),
        "{e}"
    );
}

#[test]
fn cached_tables_equal_freshly_built_ones() {
    use terrasim::tyre::SoilWheel;
    let soil = library().get("lean_clay_robot").unwrap().clone();
    let a = SoilWheel::new(soil.clone(), R, B); // builds or reads the cache
    let b = SoilWheel::new(soil.clone(), R, B); // reads the cache
    let c = SoilWheel::new_uncached(soil, R, B);
    assert!(
        a == c && b == c,
        "cached tables must be bit-identical to built ones"
    );
}

/// Picks one force of a wheel result.
type Quantity = dyn Fn(&terrasim::tyre::SoilForces) -> f64;

#[test]
fn force_tables_match_direct_integration_within_half_a_percent_of_peak() {
    // The bound: over the whole table range, table error <= 0.5 % of
    // the curve's peak (per quantity and soil), at points between grid nodes.
    use terrasim::tyre::SoilWheel;
    let lib = library();
    for name in lib.names() {
        let t = SoilWheel::new(lib.get(name).unwrap().clone(), R, B);
        let m = &t.model;
        // Sinkages from a tenth to four times the static one (at half the
        // capacity for a soil too soft for the robot), within the table's
        // range (up to half the radius).
        let z0 = m
            .sinkage_for_load(W.min(0.5 * m.capacity(0.2)), 0.2)
            .unwrap();
        let mut pts = Vec::new();
        for kz in 0..7 {
            let z = (z0 * 0.1 * 40f64.powf(kz as f64 / 6.0 + 0.037)).min(0.499 * R);
            // Slips from 50 % skid up: below that the shortcut braking law
            // can give a non-physical (negative) load on weak soils, where
            // the table deliberately keeps the load monotone and >= 0.
            for ks in 0..9 {
                let s = -0.48 + 1.46 * (ks as f64 + 0.31) / 9.0;
                for b in [0.0, 0.07, 0.33, 0.9] {
                    pts.push((z, s, b));
                }
            }
        }
        let direct: Vec<_> = pts.iter().map(|&(z, s, b)| m.forces_at(z, s, b)).collect();
        let table: Vec<_> = pts.iter().map(|&(z, s, b)| t.forces_at(z, s, b)).collect();
        let peak = |f: &Quantity| direct.iter().map(|d| f(d).abs()).fold(0.0, f64::max);
        let quantities: [(&str, &Quantity); 4] = [
            ("W", &|f| f.load),
            ("DP", &|f| f.drawbar_pull),
            ("T", &|f| f.torque),
            ("Fy", &|f| f.lateral),
        ];
        for (q, f) in quantities {
            let p = peak(f);
            for (k, (d, tb)) in direct.iter().zip(&table).enumerate() {
                let e = (f(d) - f(tb)).abs();
                assert!(
                    e <= 0.005 * p,
                    "{name} {q} at {:?}: table {} vs direct {} (peak {p})",
                    pts[k],
                    f(tb),
                    f(d)
                );
            }
        }
    }
}

#[test]
fn tabulated_max_efficiency_slip_matches_a_direct_scan() {
    // The slip controller's set-point on soil: the slip of maximum tractive
    // efficiency DP R (1 - s) / T at the static wheel load. Independent
    // reference: the direct Wong-Reece integrals (no table) at the sinkage
    // that carries the load, scanned on the same 0.01 grid; the table may
    // differ by one grid step (its forces are within 0.5 % of the direct).
    use terrasim::tyre::{SoilWheel, TyreModel};
    let lib = library();
    for name in ["lean_clay_robot", "dry_sand_robot"] {
        let soil = lib.get(name).unwrap().clone();
        let direct = WongReece::new(soil.clone(), R, B);
        let mut best = (f64::NEG_INFINITY, 0.0);
        for k in 1..90 {
            let s = 0.01 * k as f64;
            let z = direct.sinkage_for_load(W, s).unwrap();
            let f = direct.forces_at(z, s, 0.0);
            let eta = f.drawbar_pull * R * (1.0 - s) / f.torque;
            if eta > best.0 {
                best = (eta, s);
            }
        }
        let (s, t) = SoilWheel::new(soil, R, B).efficiency_point(W, R).unwrap();
        assert!(
            (s - best.1).abs() <= 0.0101,
            "{name}: table {s} vs direct {}",
            best.1
        );
        assert!(
            t > 0.0 && best.0 > 0.0 && best.0 < 1.0,
            "{name}: efficiency {}",
            best.0
        );
        eprintln!(
            "{name}: max efficiency {:.3} at slip {:.2} (table {s:.2}, T {t:.3} N m)",
            best.0, best.1
        );
    }
}
