//! Hard-surface tyre laws against published check cases (Burckhardt 1993's
//! dry/wet asphalt and snow sets as tabulated in Kiencke & Nielsen,
//! Automotive Control Systems, whose peaks follow in closed form; the
//! Bakker-Nyborg-Pacejka 1987 (SAE 870421) coefficients, evaluated here by a
//! separate formula) and the paper's constraints (Ray et al. 2006).

use std::path::Path;

use terrasim::tyre::{Burckhardt, MagicFormulaBnp, SurfaceLibrary, TyreContact, TyreModel};

fn library() -> SurfaceLibrary {
    SurfaceLibrary::load(Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/terrain/surfaces.toml"
    )))
    .unwrap()
}

/// Dense scan for the maximum of f on [a, b]: an independent peak finder.
fn scan_peak(f: impl Fn(f64) -> f64, a: f64, b: f64, n: usize) -> (f64, f64) {
    (0..=n)
        .map(|k| a + (b - a) * k as f64 / n as f64)
        .map(|x| (x, f(x)))
        .fold((a, f64::NEG_INFINITY), |m, p| if p.1 > m.1 { p } else { m })
}

fn pure(model: &dyn TyreModel, slip: f64) -> f64 {
    model
        .forces(&TyreContact {
            slip,
            normal_load: 100.0,
            radius: 0.3,
            ..Default::default()
        })
        .fx
        / 100.0
}

#[test]
fn burckhardt_peaks_match_closed_form_check_cases() {
    // §5.3: tolerance 1e-3 as stated there (table values are rounded).
    let lib = library();
    for (name, l_star, mu_star) in [
        ("asphalt_dry", 0.17001, 1.1700),
        ("asphalt_wet", 0.13084, 0.8013),
        ("snow", 0.05998, 0.1900),
    ] {
        let m = lib.get(name).unwrap().model.clone();
        let (l, mu) = scan_peak(|s| pure(m.as_ref(), s), 0.0, 1.0, 200_000);
        assert!(
            (l - l_star).abs() < 1e-3,
            "{name}: peak slip {l} vs {l_star}"
        );
        assert!(
            (mu - mu_star).abs() < 1e-3,
            "{name}: peak {mu} vs {mu_star}"
        );
        assert!((m.peak_slip(100.0).unwrap() - l_star).abs() < 1e-3);
    }
}

#[test]
fn bnp_magic_formula_at_4kn_matches_check_case() {
    // §5.4: mu_x,pk = 1.0588 at kappa = 10.35 %, mu_x(10 %) = 1.0586,
    // mu_y,pk = 0.9226 at alpha = 9.35 deg; tol 1e-3, location 0.05 %-pts / 0.05 deg.
    let mf = MagicFormulaBnp::bnp1987(1.0);
    let (k, mx) = scan_peak(|k| mf.pure_mu(4000.0, k, 0.0).0, 0.0, 0.5, 500_000);
    assert!((mx - 1.0588).abs() < 1e-3, "{mx}");
    assert!((k * 100.0 - 10.35).abs() < 0.05, "{k}");
    assert!((mf.pure_mu(4000.0, 0.10, 0.0).0 - 1.0586).abs() < 1e-3);
    let (a, my) = scan_peak(
        |a| mf.pure_mu(4000.0, 0.0, a.to_radians()).1,
        0.0,
        30.0,
        300_000,
    );
    assert!((my - 0.9226).abs() < 1e-3, "{my}");
    assert!((a - 9.35).abs() < 0.05, "{a}");
}

#[test]
fn bnp_low_load_form_matches_the_robot_scale_values() {
    // §3.3 item 1, evaluated at Fz = 0.0245 kN: mu_x,pk = 1.1435 at kappa = 14.5 %,
    // mu_y,pk = 1.0105 at alpha = 17.8 deg (values given to 3-4 digits).
    let mf = MagicFormulaBnp::bnp1987(1.0);
    let (k, mx) = scan_peak(|k| mf.pure_mu(24.5, k, 0.0).0, 0.0, 0.5, 500_000);
    assert!(
        (mx - 1.1435).abs() < 1e-3 && (k * 100.0 - 14.5).abs() < 0.1,
        "{mx} at {k}"
    );
    let (a, my) = scan_peak(
        |a| mf.pure_mu(24.5, 0.0, a.to_radians()).1,
        0.0,
        40.0,
        400_000,
    );
    assert!(
        (my - 1.0105).abs() < 1e-3 && (a - 17.8).abs() < 0.1,
        "{my} at {a}"
    );
}

#[test]
fn similarity_scaling_scales_peak_and_slip_by_the_friction_ratio() {
    // F(k) = l F0(k / l): peak scales by l and moves to l times the slip.
    let dry = MagicFormulaBnp::bnp1987(1.0);
    let wet = MagicFormulaBnp::bnp1987(0.65);
    let (k0, m0) = scan_peak(|k| dry.pure_mu(24.5, k, 0.0).0, 0.0, 0.5, 200_000);
    let (k1, m1) = scan_peak(|k| wet.pure_mu(24.5, k, 0.0).0, 0.0, 0.5, 200_000);
    assert!((m1 / m0 - 0.65).abs() < 1e-6);
    assert!((k1 / k0 - 0.65).abs() < 1e-3);
}

#[test]
fn combined_slip_shares_one_friction_budget() {
    // With the resultant-slip method the force vector never exceeds the pure peak.
    let b = Burckhardt {
        c1: 0.6,
        c2: 12.0,
        c3: 0.1,
    };
    let peak = b.peak().unwrap().1;
    for s in [0.05, 0.2, 0.5, 1.0] {
        for a in [0.05f64, 0.2, 0.5, 1.0] {
            let f = b.forces(&TyreContact {
                slip: s,
                slip_angle: a,
                normal_load: 1.0,
                radius: 0.075,
                ..Default::default()
            });
            assert!(f.fx.hypot(f.fy) <= peak + 1e-12);
            assert!(f.fy < 0.0, "lateral force opposes a positive slip angle");
        }
    }
}

#[test]
fn robot_surfaces_satisfy_the_papers_constraints() {
    // Ray et al. 2006, Fig. 6: with <= 0.85 N m per wheel the front wheel passes its
    // force peak. At the threshold the rear wheels deliver
    // F = (0.85 - Iw a / R) / R each with a = 4 F / m (the wheel's inertia
    // takes Iw a / R), and the acceleration moves m a h / (2 L) off each
    // front wheel; the front peak must lie below F.
    let (m, g, r, l, iw) = (10.0, 9.81, 0.075, 0.35, 0.005);
    let h = r + 0.02 * 7.5 / 10.0; // axle height + chassis CoM offset (robot.urdf)
    let lib = library();
    let dry = lib.get("robot_dry").unwrap().model.clone();
    let wet = lib.get("robot_wet").unwrap().model.clone();
    let (s_dry, mu_dry) = scan_peak(|s| pure(dry.as_ref(), s), 0.0, 1.0, 100_000);
    let (s_wet, mu_wet) = scan_peak(|s| pure(wet.as_ref(), s), 0.0, 1.0, 100_000);
    assert!(
        s_dry > 0.1 && s_dry < 0.45,
        "dry peak slip {s_dry} must lie inside the 40-60 % the maneuver reaches"
    );
    // F = (0.85 / R - Iw a / R^2) with a = 4 F / m, solved for F.
    let f_rear = (0.85 / r) / (1.0 + 4.0 * iw / (m * r * r));
    let a = 4.0 * f_rear / m;
    let front = m * g / 4.0 - m * a * h / (2.0 * l);
    assert!(
        mu_dry * front < f_rear,
        "front peak {} N must be below {f_rear} N",
        mu_dry * front
    );
    assert!(mu_wet < 0.7 * mu_dry && s_wet < s_dry, "wet below dry");
    // Past the peak a locked wheel keeps 65-75 % of the wet peak (Burckhardt's
    // wet sets: c3 / c1 = 0.3-0.4), so slip control has something to win.
    let locked = pure(wet.as_ref(), 1.0);
    assert!(
        (0.6..0.8).contains(&(locked / mu_wet)),
        "wet mu(1) / mu* = {}",
        locked / mu_wet
    );
}

#[test]
fn bad_library_values_name_file_surface_and_field() {
    let p = Path::new("bad_surfaces.toml");
    let e = SurfaceLibrary::parse(
        "[surface.x]\nmodel = \"burckhardt\"\nc1 = -1.0\nc2 = 1.0\nc3 = 0.1\nsource = \"t\"\n",
        p,
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("bad_surfaces.toml") && e.contains("`x`") && e.contains("c1"),
        "{e}"
    );
    let e = SurfaceLibrary::parse(
        "[surface.x]\nmodel = \"burckhardt\"\nc1 = nan\nc2 = 1.0\nc3 = 0.1\nsource = \"t\"\n",
        p,
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("c1") && e.contains("NaN"), "{e}");
    let e = SurfaceLibrary::parse(
        "[surface.x]\nmodel = \"burckhardt\"\nc1 = 1.0\nc3 = 0.1\nsource = \"t\"\n",
        p,
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("bad_surfaces.toml") && e.contains("c2"), "{e}");
    let e = library().get("no_such_surface").unwrap_err().to_string();
    assert!(
        e.contains("surfaces.toml") && e.contains("no_such_surface") && e.contains("robot_dry"),
        "{e}"
    );
}

/// The BNP 1987 longitudinal law written out from the published
/// coefficients (SAE 870421: a1..a8 longitudinal, C = 1.65; Fz in kN, slip
/// in %), independently of `MfCurve`:
/// force in N at load `fz_kn` kN and SAE slip `kappa_pct` %.
fn bnp_long_reference(fz_kn: f64, kappa_pct: f64) -> f64 {
    let a = [-21.3, 1144.0, 49.6, 226.0, 0.069, -0.006, 0.056, 0.486];
    let c = 1.65;
    let d = a[0] * fz_kn * fz_kn + a[1] * fz_kn;
    let bcd = (a[2] * fz_kn * fz_kn + a[3] * fz_kn) * (-a[4] * fz_kn).exp();
    let b = bcd / (c * d);
    let e = a[5] * fz_kn * fz_kn + a[6] * fz_kn + a[7];
    let phi = (1.0 - e) * b * kappa_pct + e * (b * kappa_pct).atan();
    d * (c * phi.atan()).sin()
}

fn mf_fx(m: &dyn TyreModel, fz: f64, slip: f64, travel: f64) -> f64 {
    m.forces(&TyreContact {
        slip,
        normal_load: fz,
        radius: 0.3,
        travel,
        ..Default::default()
    })
    .fx
}

#[test]
fn magic_formula_sees_sae_slip_and_is_odd_in_it() {
    // terrasim slip s -> SAE kappa: driving s / (1 - s), braking s
    // (docs/ARCHITECTURE.md §4). The published curve at 4 kN: mu_x(10 %) = 1.0586
    // (the BNP 1987 set's value there), reached at s = 0.1 / 1.1 driving and at
    // s = -0.1 braking, with opposite signs.
    let lib = library();
    let m = lib.get("asphalt_dry_mf").unwrap().model.clone();
    let fz = 4000.0;
    for kappa in [0.02, 0.05, 0.1, 0.3, 0.5, 0.9] {
        let want = bnp_long_reference(4.0, 100.0 * kappa);
        let drive = mf_fx(m.as_ref(), fz, kappa / (1.0 + kappa), 1.0);
        let brake = mf_fx(m.as_ref(), fz, -kappa, 1.0);
        // 1e-9 relative: the same formula, evaluated two ways.
        assert!(
            (drive - want).abs() < 1e-9 * want,
            "kappa {kappa}: {drive} vs {want}"
        );
        assert!(
            (brake + want).abs() < 1e-9 * want,
            "kappa -{kappa}: {brake} vs {}",
            -want
        );
    }
    assert!((mf_fx(m.as_ref(), fz, 0.1 / 1.1, 1.0) / fz - 1.0586).abs() < 1e-3);
    // The case at the robot's load: s = 0.5 is kappa = 100 %
    // (driving), s = -0.5 is kappa = -50 % (braking); past the peak the
    // published curve falls, so braking at 50 % pulls harder than driving
    // at 100 % (before the fix: 23.26 N driving vs 19.87 N braking).
    let w = 24.5;
    let (d, b) = (
        mf_fx(m.as_ref(), w, 0.5, 1.0),
        mf_fx(m.as_ref(), w, -0.5, 1.0),
    );
    let (rd, rb) = (
        bnp_long_reference(w / 1000.0, 100.0),
        bnp_long_reference(w / 1000.0, 50.0),
    );
    assert!(
        (d - rd).abs() < 1e-9 * rd && (b + rb).abs() < 1e-9 * rb,
        "{d} {b} vs {rd} {rb}"
    );
    assert!(-b > d, "braking {b} N vs driving {d} N");
    // Rolling backward is the mirrored problem: driving backward at slip
    // -s gives the negated forward force at s.
    for s in [0.05, 0.2, 0.6] {
        let f = mf_fx(m.as_ref(), w, s, 1.0);
        let r = mf_fx(m.as_ref(), w, -s, -1.0);
        assert!((f + r).abs() < 1e-12, "s {s}: {f} vs {r}");
    }
    // A wheel spinning against its travel (s in (1, 2]) is on the sliding
    // side: kappa = s / (s - 1) from infinity down to 200 %.
    let slide = mf_fx(m.as_ref(), w, 1.5, 1.0);
    let want = bnp_long_reference(w / 1000.0, 100.0 * 1.5 / 0.5);
    assert!((slide - want).abs() < 1e-9 * want, "{slide} vs {want}");
}

#[test]
fn magic_formula_peak_slip_is_the_argmax_of_its_own_curve() {
    // Independent: a dense scan of the force the model returns, against
    // peak_slip; and the low-load published peak, kappa = 14.5 % at
    // 24.5 N (the BNP 1987 set in its low-load limit), i.e. s = 0.145 / 1.145.
    let lib = library();
    for name in ["asphalt_dry_mf", "asphalt_wet_mf", "snow_mf", "ice_mf"] {
        let m = lib.get(name).unwrap().model.clone();
        for fz in [24.5, 100.0, 4000.0] {
            let (s, _) = scan_peak(|s| mf_fx(m.as_ref(), fz, s, 1.0), 0.0, 0.9, 900_000);
            let p = m.peak_slip(fz).unwrap();
            assert!(
                (p - s).abs() < 2e-5,
                "{name} at {fz} N: peak_slip {p}, curve peaks at {s}"
            );
        }
    }
    let m = lib.get("asphalt_dry_mf").unwrap().model.clone();
    let p = m.peak_slip(24.5).unwrap();
    assert!((p - 0.145 / 1.145).abs() < 1e-3, "{p}");
}

#[test]
fn burckhardt_is_odd_in_slip_and_saturates_past_one() {
    let lib = library();
    for name in ["robot_dry", "robot_wet", "asphalt_dry", "ice"] {
        let m = lib.get(name).unwrap().model.clone();
        for s in [0.01, 0.1, 0.3, 0.7, 1.0] {
            let (f, b) = (pure(m.as_ref(), s), pure(m.as_ref(), -s));
            assert!((f + b).abs() < 1e-12, "{name} s {s}: {f} vs {b}");
        }
        // Burckhardt's lambda is a magnitude in [0, 1]: beyond it the
        // locked/spinning value.
        assert!((pure(m.as_ref(), 1.7) - pure(m.as_ref(), 1.0)).abs() < 1e-12);
    }
}
