//! An independent Wong-Reece wheel for the tests: the soil read straight
//! from `terrain/soils.toml` with the units converted here by hand (kN ->
//! N, kPa -> Pa, degrees -> rad), and the stress integrals done by plain
//! composite Simpson on theta, no substitution, no tables, none of
//! `terrasim::tyre::soil`'s code. The formulas (Bekker pressure-sinkage,
//! Mohr-Coulomb strength, Janosi-Hanamoto shear, Wong-Reece's maximum-stress
//! angle theta_m = (c1 + c2 |s|) theta1 and mirrored rear branch, Ishigami's
//! lateral shear j_y = r (1 - s)(theta1 - theta) tan(beta) for driving):
//! Wong, Theory of Ground Vehicles, ch. 2; Ishigami et al. 2007.
#![allow(dead_code)]

/// A soil in SI units, converted in this file.
#[derive(Clone, Copy, Debug)]
pub struct RawSoil {
    pub n: f64,
    /// N / m^(n+1).
    pub kc: f64,
    /// N / m^(n+2).
    pub kphi: f64,
    /// Pa.
    pub c: f64,
    /// rad.
    pub phi: f64,
    /// m.
    pub k: f64,
    /// m.
    pub ky: f64,
    pub c1: f64,
    pub c2: f64,
}

/// Soil `name` of `terrain/soils.toml`, units converted by hand: the table
/// gives kc in kN/m^(n+1), kphi in kN/m^(n+2), c in kPa, phi in degrees.
pub fn soil(name: &str) -> RawSoil {
    let text = std::fs::read_to_string(super::repo("terrain/soils.toml")).unwrap();
    let v: toml::Value = toml::from_str(&text).unwrap();
    let t = &v["soil"][name];
    let g = |k: &str| t[k].as_float().unwrap_or_else(|| panic!("{name}.{k}"));
    RawSoil {
        n: g("n"),
        kc: g("kc_kN") * 1000.0,
        kphi: g("kphi_kN") * 1000.0,
        c: g("c_kPa") * 1000.0,
        phi: g("phi_deg") * std::f64::consts::PI / 180.0,
        k: g("K_m"),
        ky: g("Ky_m"),
        c1: g("c1"),
        c2: g("c2"),
    }
}

/// Forces of a rigid wheel (radius `r`, width `b`, m) at sinkage `z` (m),
/// slip `slip` (terrasim's, driving > 0) and slip angle `beta` (rad), by
/// composite Simpson with `n` intervals: (load W, drawbar pull DP, torque T,
/// lateral force Fy, compaction resistance Rc), N and N m.
pub fn forces(s: &RawSoil, r: f64, b: f64, z: f64, slip: f64, beta: f64, n: usize) -> [f64; 5] {
    let t1 = (1.0 - z / r).acos();
    let tm = ((s.c1 + s.c2 * slip.abs()) * t1).clamp(0.0, t1);
    // v / (w r): driving 1 - i, braking 1 / (1 + skid).
    let q = if slip >= 0.0 {
        1.0 - slip
    } else {
        1.0 / (1.0 + slip)
    };
    let k_eq = (s.kc / b + s.kphi) * r.powf(s.n);
    let f = |t: f64| {
        let a = if t >= tm {
            t.cos() - t1.cos()
        } else {
            (t1 - t * (t1 - tm) / tm).cos() - t1.cos()
        };
        let sigma = k_eq * a.max(0.0).powf(s.n);
        let strength = s.c + sigma * s.phi.tan();
        let j = r * ((t1 - t) - q * (t1.sin() - t.sin()));
        let tau = strength * (1.0 - (-j.abs() / s.k).exp()) * j.signum();
        let jy = r * q.min(1.0) * (t1 - t) * beta.tan();
        let tau_y = strength * (1.0 - (-jy.abs() / s.ky).exp()) * jy.signum();
        [
            sigma * t.cos() + tau * t.sin(),
            tau * t.cos() - sigma * t.sin(),
            tau,
            -tau_y,
            sigma * t.sin(),
        ]
    };
    let n = n + n % 2;
    let h = t1 / n as f64;
    let mut acc = [0.0; 5];
    for k in 0..=n {
        let w = if k == 0 || k == n {
            1.0
        } else if k % 2 == 1 {
            4.0
        } else {
            2.0
        };
        for (a, v) in acc.iter_mut().zip(f(k as f64 * h)) {
            *a += w * v;
        }
    }
    let c = h / 3.0;
    [
        r * b * acc[0] * c,
        r * b * acc[1] * c,
        r * r * b * acc[2] * c,
        r * b * acc[3] * c,
        r * b * acc[4] * c,
    ]
}

/// Sinkage (m) at which the soil carries `load` (N) at `slip`: bisection
/// on z over (0, r / 2).
pub fn sinkage(s: &RawSoil, r: f64, b: f64, load: f64, slip: f64) -> f64 {
    let (mut lo, mut hi) = (0.0, 0.5 * r);
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if forces(s, r, b, mid, slip, 0.0, 20_000)[0] < load {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}
