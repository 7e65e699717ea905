//! Wong-Reece rigid-wheel terramechanics (Bekker pressure-sinkage,
//! Mohr-Coulomb strength, Janosi-Hanamoto shear), with Ishigami-style lateral
//! shear (Wong, Theory of Ground Vehicles, ch. 2 and 4; Ishigami et al. 2007;
//! docs/ARCHITECTURE.md §7).
//!
//! Angles are measured from the downward vertical, positive towards the
//! front; the contact runs from the exit angle theta2 = 0 to the entry angle
//! theta1 = acos(1 - z / r). Slip uses terrasim's convention s in [-1, 1];
//! the shear displacement is computed from q = v / (w r) directly
//! (driving: q = 1 - s, Wong's i = s; braking: q = 1 / (1 + s)), so braking
//! reverses the shear without a separate law.
//!
//! The integrals describe a wheel rolling forward into fresh soil. In the
//! simulation ([`SoilWheel`]'s [`TyreModel`] impl) a wheel rolling backward
//! sees the mirrored problem (F(s) = -F_fwd(-s)), and the drawbar pull is
//! split into the shear's thrust and the compaction resistance
//! Rc = r b int sigma sin(theta): the thrust and torque fade from the
//! travelling law to their part odd in slip as the wheel comes to rest, and
//! Rc is handed to the force element, which applies it against the hub's
//! travel while rolling and as a static resistance to rolling at rest, so a
//! wheel at rest is held by the soil and never driven by it.

use super::memory::{self, Rut};
use super::{TyreContact, TyreForces, TyreModel};

/// Soil parameters in SI units.
#[derive(Clone, Debug, PartialEq)]
pub struct Soil {
    /// Name in the library.
    pub name: String,
    /// Sinkage exponent n (-).
    pub n: f64,
    /// Cohesive modulus k_c, N/m^(n+1).
    pub kc: f64,
    /// Frictional modulus k_phi, N/m^(n+2).
    pub kphi: f64,
    /// Cohesion c, Pa.
    pub cohesion: f64,
    /// Internal friction angle phi, rad.
    pub phi: f64,
    /// Shear deformation modulus K (longitudinal), m.
    pub k_shear: f64,
    /// Shear deformation modulus K_y (lateral), m.
    pub k_lateral: f64,
    /// Maximum-stress angle coefficients: theta_m = (c1 + c2 |s|) theta1.
    pub c1: f64,
    /// See `c1`.
    pub c2: f64,
    /// Unloading-reloading stiffness (Wong's repetitive loading), where
    /// the library gives one: the soil then keeps ruts in scenarios with
    /// `[deformation] enabled = true`; None: it springs back fully.
    pub rebound: Option<super::memory::Rebound>,
}

/// Gauss-Legendre nodes and weights on [0, 1].
#[derive(Clone, Debug, PartialEq)]
pub struct Gauss {
    /// Nodes in (0, 1).
    pub x: Vec<f64>,
    /// Weights (sum 1).
    pub w: Vec<f64>,
}

impl Gauss {
    /// `n`-point rule (Newton iteration on the Legendre polynomial).
    pub fn new(n: usize) -> Self {
        let mut x = vec![0.0; n];
        let mut w = vec![0.0; n];
        for i in 0..n {
            let mut z = (std::f64::consts::PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
            let mut dp = 0.0;
            for _ in 0..100 {
                let (mut p0, mut p1) = (1.0, z);
                for k in 2..=n {
                    let p2 = ((2 * k - 1) as f64 * z * p1 - (k - 1) as f64 * p0) / k as f64;
                    p0 = p1;
                    p1 = p2;
                }
                let pn = if n == 1 { z } else { p1 };
                let pn1 = if n == 1 { 1.0 } else { p0 };
                dp = n as f64 * (z * pn - pn1) / (z * z - 1.0);
                let dz = pn / dp;
                z -= dz;
                if dz.abs() < 1e-15 {
                    break;
                }
            }
            x[i] = 0.5 * (1.0 - z);
            w[i] = 1.0 / ((1.0 - z * z) * dp * dp);
        }
        Self { x, w }
    }
}

/// Wong-Reece forces on one rigid wheel (default: no contact, all zero).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SoilForces {
    /// Normal load, N.
    pub load: f64,
    /// Drawbar pull (thrust minus compaction resistance), N.
    pub drawbar_pull: f64,
    /// Lateral force, N (opposes the slip angle).
    pub lateral: f64,
    /// Resistive torque about the axle, N m.
    pub torque: f64,
    /// Compaction resistance r b int sigma sin(theta), N (>= 0): the part of
    /// the drawbar pull's deficit the normal stress makes; the shear's thrust
    /// is `drawbar_pull + compaction`.
    pub compaction: f64,
}

/// The Wong-Reece model for one soil and wheel size.
#[derive(Clone, Debug, PartialEq)]
pub struct WongReece {
    /// Soil.
    pub soil: Soil,
    /// Wheel radius, m.
    pub radius: f64,
    /// Wheel width, m.
    pub width: f64,
    gauss: Gauss,
}

/// Integrand terms at one angle: (sigma, tau, tau_y).
struct Stress {
    sigma: f64,
    tau: f64,
    tau_y: f64,
}

impl WongReece {
    /// Model with the production quadrature (48 Gauss points on each side of
    /// the stress peak, after a power substitution that removes the
    /// (cos t - cos t1)^n endpoint singularity).
    pub fn new(soil: Soil, radius: f64, width: f64) -> Self {
        Self {
            soil,
            radius,
            width,
            gauss: Gauss::new(48),
        }
    }

    /// Janosi-Hanamoto shear mobilisation 1 - exp(-|j| / K), signed.
    pub fn janosi(j: f64, k: f64) -> f64 {
        (1.0 - (-j.abs() / k).exp()).copysign(j)
    }

    /// Entry angle for sinkage z, rad.
    pub fn entry_angle(&self, z: f64) -> f64 {
        (1.0 - (z / self.radius).clamp(0.0, 2.0)).acos()
    }

    /// v / (w r) from terrasim's slip.
    fn q(slip: f64) -> f64 {
        if slip >= 0.0 {
            1.0 - slip
        } else {
            1.0 / (1.0 + slip).max(1e-6)
        }
    }

    /// Maximum-stress angle, rad.
    pub fn theta_m(&self, theta1: f64, slip: f64) -> f64 {
        ((self.soil.c1 + self.soil.c2 * slip.abs()) * theta1).clamp(0.0, theta1)
    }

    fn stress(&self, theta: f64, theta1: f64, theta_m: f64, q: f64, tan_beta: f64) -> Stress {
        let s = &self.soil;
        let r = self.radius;
        let k_eq = (s.kc / self.width + s.kphi) * r.powf(s.n);
        let arg = if theta >= theta_m {
            theta.cos() - theta1.cos()
        } else {
            let t = theta1 - theta * (theta1 - theta_m) / theta_m.max(1e-300);
            t.cos() - theta1.cos()
        };
        let sigma = k_eq * arg.max(0.0).powf(s.n);
        let strength = s.cohesion + sigma * s.phi.tan();
        let j = r * ((theta1 - theta) - q * (theta1.sin() - theta.sin()));
        let tau = strength * Self::janosi(j, s.k_shear);
        let jy = r * q.min(1.0) * (theta1 - theta) * tan_beta;
        let tau_y = strength * Self::janosi(jy, s.k_lateral);
        Stress { sigma, tau, tau_y }
    }

    /// Forces at sinkage `z` (m), slip `slip` and slip angle `beta` (rad),
    /// with the production quadrature.
    pub fn forces_at(&self, z: f64, slip: f64, beta: f64) -> SoilForces {
        let theta1 = self.entry_angle(z);
        if theta1 <= 0.0 {
            return SoilForces::default();
        }
        let theta_m = self.theta_m(theta1, slip);
        let q = Self::q(slip);
        let tb = beta.clamp(-1.4, 1.4).tan();
        // Power substitution: theta1 - theta = L u^m on the front, theta = L u^m
        // on the rear, m = max(1, 1/n), so sigma ~ u^(m n) is smooth in u.
        let m = (1.0 / self.soil.n).max(1.0);
        let mut acc = [0.0; 5];
        let mut add = |theta: f64, wdt: f64| {
            let st = self.stress(theta, theta1, theta_m, q, tb);
            let (sn, cs) = theta.sin_cos();
            acc[0] += wdt * (st.sigma * cs + st.tau * sn);
            acc[1] += wdt * (st.tau * cs - st.sigma * sn);
            acc[2] += wdt * st.tau;
            acc[3] += wdt * st.tau_y;
            acc[4] += wdt * st.sigma * sn;
        };
        let front = theta1 - theta_m;
        let rear = theta_m;
        for (&u, &w) in self.gauss.x.iter().zip(&self.gauss.w) {
            let um = u.powf(m);
            let jac = m * um / u;
            if front > 0.0 {
                add(theta1 - front * um, w * front * jac);
            }
            if rear > 0.0 {
                add(rear * um, w * rear * jac);
            }
        }
        let (r, b) = (self.radius, self.width);
        SoilForces {
            load: r * b * acc[0],
            drawbar_pull: r * b * acc[1],
            lateral: -r * b * acc[3],
            torque: r * r * b * acc[2],
            compaction: r * b * acc[4],
        }
    }

    /// Largest load the soil carries before the wheel sinks to its axle
    /// (theta1 = 90 deg) at this slip, N.
    pub fn capacity(&self, slip: f64) -> f64 {
        self.forces_at(self.radius, slip, 0.0).load
    }

    /// Sinkage (m) at which the soil carries `load` (N) at this slip, by
    /// bisection on log(theta1) (the load rises monotonically with sinkage;
    /// Newton overshoots for small n). `None` if the wheel would sink past
    /// its axle (load above [`Self::capacity`]).
    pub fn sinkage_for_load(&self, load: f64, slip: f64) -> Option<f64> {
        let w = |t1: f64| {
            self.forces_at(self.radius * (1.0 - t1.cos()), slip, 0.0)
                .load
        };
        let (mut lo, mut hi) = (1e-7f64.ln(), (std::f64::consts::FRAC_PI_2).ln());
        if w(hi.exp()) < load {
            return None;
        }
        for _ in 0..80 {
            let mid = 0.5 * (lo + hi);
            if w(mid.exp()) < load {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        Some(self.radius * (1.0 - (0.5 * (lo + hi)).exp().cos()))
    }
}

/// A Wong-Reece wheel with precomputed force tables, for the physics tick:
/// load W, drawbar pull DP, resistive torque T and compaction resistance Rc
/// over (sinkage, slip), and
/// the lateral force over (sinkage, slip, slip angle) (the longitudinal
/// integrals do not depend on the slip angle in this model). The load table
/// also drives the series split of penetration into tyre deflection and soil
/// sinkage (the contact is never stiffer than the tyre, and the sinkage is
/// the soil's own).
///
/// Grids: sinkage through the entry angle, log-spaced in theta1 from
/// acos(1 - 1e-6) to 60 deg (a sinkage of half the radius, beyond which a
/// rigid-wheel model is no guide; larger sinkages are clamped to it), dense
/// at small sinkage, where clays sit; slip uniform over [-1, 1] (beyond, the
/// shear is fully mobilised: clamped); slip angle b = 1.4 v^2 (dense near 0,
/// where the lateral shear mobilises) over [0, 1.4] rad (odd symmetry for
/// negative angles).
#[derive(Clone, Debug, PartialEq)]
pub struct SoilWheel {
    /// The model.
    pub model: WongReece,
    ln_z: Vec<f64>,
    u: Vec<f64>,
    v: Vec<f64>,
    /// [s][z] tables.
    load: Vec<f64>,
    /// The load made monotone in sinkage (running maximum, >= 0), for the
    /// series split; derived from `load`, not cached.
    support: Vec<f64>,
    dp: Vec<f64>,
    torque: Vec<f64>,
    rc: Vec<f64>,
    /// [b][s][z] table.
    lateral: Vec<f64>,
}

/// Smallest tabulated sinkage, as a fraction of the radius.
const Z_MIN_FRACTION: f64 = 1e-6;
const NZ: usize = 128;
/// Largest tabulated entry angle (sinkage r / 2), rad.
const THETA1_MAX: f64 = std::f64::consts::FRAC_PI_3;
const NS: usize = 85;
const NB: usize = 25;
const S_MIN: f64 = -1.0;
const B_MAX: f64 = 1.4;

/// Slip from the grid coordinate (uniform: braking at large sinkage bends
/// the curves as much as the small-slip rise does).
fn slip_of(u: f64) -> f64 {
    u
}

fn u_of(s: f64) -> f64 {
    s
}

/// Index and fraction of `x` on a uniform grid `g`.
fn cell(g: &[f64], x: f64) -> (usize, f64) {
    let d = g[1] - g[0];
    let f = ((x - g[0]) / d).clamp(0.0, (g.len() - 1) as f64);
    let i = (f as usize).min(g.len() - 2);
    (i, f - i as f64)
}

/// Everything a table depends on (parameters, wheel size, grid layout,
/// quadrature, formula version), as the words of its cache key, so a changed
/// input never reads a stale file.
fn cache_words(model: &WongReece) -> [f64; 20] {
    let s = &model.soil;
    [
        s.n,
        s.kc,
        s.kphi,
        s.cohesion,
        s.phi,
        s.k_shear,
        s.k_lateral,
        s.c1,
        s.c2,
        model.radius,
        model.width,
        Z_MIN_FRACTION,
        THETA1_MAX,
        S_MIN,
        B_MAX,
        NZ as f64,
        NS as f64,
        NB as f64,
        model.gauss.x.len() as f64,
        TABLE_VERSION,
    ]
}

/// Bump when the table's formulas change.
const TABLE_VERSION: f64 = 3.0;

/// Running maximum along sinkage of each slip row, from 0: a load that never
/// falls as the wheel sinks deeper (the series split relies on it; the
/// shortcut braking law can dip below it near a locked wheel on weak soil).
fn monotone(load: &[f64]) -> Vec<f64> {
    let mut out = Vec::with_capacity(load.len());
    for row in load.chunks(NZ) {
        let mut last: f64 = 0.0;
        for &w in row {
            last = last.max(w);
            out.push(last);
        }
    }
    out
}

impl SoilWheel {
    /// Build the model and its tables: ~270k integrations (about 1-2 s on
    /// one core), so they are cached on disk (`table_cache.rs`), keyed
    /// by every input; a cache that cannot be read or written is rebuilt.
    pub fn new(soil: Soil, radius: f64, width: f64) -> Self {
        let model = WongReece::new(soil, radius, width);
        let n = NZ * NS * (4 + NB);
        let key = crate::table_cache::Key::new("soil", &cache_words(&model));
        if let Some(v) = key.read(n) {
            return Self::from_flat(model, &v);
        }
        let t = Self::new_uncached_from(model);
        key.write(&[&t.load, &t.dp, &t.torque, &t.rc, &t.lateral]);
        t
    }

    /// The (ln theta1, slip, slip-angle) grid coordinates.
    fn grids() -> (Vec<f64>, Vec<f64>, Vec<f64>) {
        let (a, b) = ((1.0 - Z_MIN_FRACTION).acos().ln(), THETA1_MAX.ln());
        let ln_z = (0..NZ)
            .map(|k| a + (b - a) * k as f64 / (NZ - 1) as f64)
            .collect();
        let u0 = u_of(S_MIN);
        let u = (0..NS)
            .map(|k| u0 + (1.0 - u0) * k as f64 / (NS - 1) as f64)
            .collect();
        let v = (0..NB).map(|k| k as f64 / (NB - 1) as f64).collect();
        (ln_z, u, v)
    }

    fn from_flat(model: WongReece, v: &[f64]) -> Self {
        let (ln_z, u, vv) = Self::grids();
        let m = NZ * NS;
        Self {
            model,
            ln_z,
            u,
            v: vv,
            support: monotone(&v[..m]),
            load: v[..m].to_vec(),
            dp: v[m..2 * m].to_vec(),
            torque: v[2 * m..3 * m].to_vec(),
            rc: v[3 * m..4 * m].to_vec(),
            lateral: v[4 * m..].to_vec(),
        }
    }

    /// Build the tables without touching the disk cache.
    pub fn new_uncached(soil: Soil, radius: f64, width: f64) -> Self {
        Self::new_uncached_from(WongReece::new(soil, radius, width))
    }

    fn new_uncached_from(model: WongReece) -> Self {
        let radius = model.radius;
        let (ln_z, u, v) = Self::grids();
        let mut load = Vec::with_capacity(NZ * NS);
        let mut dp = Vec::with_capacity(NZ * NS);
        let mut torque = Vec::with_capacity(NZ * NS);
        let mut rc = Vec::with_capacity(NZ * NS);
        let mut lateral = vec![0.0; NZ * NS * NB];
        for (is, &us) in u.iter().enumerate() {
            let s = slip_of(us);
            for (iz, &lt) in ln_z.iter().enumerate() {
                let z = radius * (1.0 - lt.exp().cos());
                let f = model.forces_at(z, s, 0.0);
                // Keep the load monotone in z (the series split relies on it).
                load.push(f.load);
                dp.push(f.drawbar_pull);
                torque.push(f.torque);
                rc.push(f.compaction);
                for (ib, &vb) in v.iter().enumerate().skip(1) {
                    lateral[(ib * NS + is) * NZ + iz] =
                        model.forces_at(z, s, B_MAX * vb * vb).lateral;
                }
            }
        }
        Self {
            model,
            ln_z,
            u,
            v,
            support: monotone(&load),
            load,
            dp,
            torque,
            rc,
            lateral,
        }
    }

    /// Grid position of (z, s): (z cell, z fraction, s cell, s fraction, scale below the grid).
    fn locate(&self, z: f64, slip: f64) -> (usize, f64, usize, f64, f64) {
        let r = self.model.radius;
        let z0 = r * Z_MIN_FRACTION;
        let (iz, tz) = cell(&self.ln_z, self.model.entry_angle(z.max(z0)).ln());
        let (is, ts) = cell(&self.u, u_of(slip.clamp(S_MIN, 1.0)));
        // Below the first sinkage point the stresses scale like z^n towards 0.
        let scale = if z < z0 {
            (z.max(0.0) / z0).powf(self.model.soil.n)
        } else {
            1.0
        };
        (iz, tz, is, ts, scale)
    }

    fn bilinear(t: &[f64], iz: usize, tz: f64, is: usize, ts: f64) -> f64 {
        let at = |s: usize, k: usize| t[s * NZ + k];
        let a = at(is, iz) + (at(is, iz + 1) - at(is, iz)) * tz;
        let b = at(is + 1, iz) + (at(is + 1, iz + 1) - at(is + 1, iz)) * tz;
        a + (b - a) * ts
    }

    /// Load the soil supports at sinkage `z` (m) and slip `slip` (the
    /// tabulated load, kept monotone in sinkage and >= 0), N.
    pub fn load_at(&self, z: f64, slip: f64) -> f64 {
        if z <= 0.0 {
            return 0.0;
        }
        let (iz, tz, is, ts, k) = self.locate(z, slip);
        Self::bilinear(&self.support, iz, tz, is, ts) * k
    }

    /// Sinkage (m) at which the tabulated support carries `load` (N) at
    /// `slip`, by bisection up to the deepest tabulated sinkage (r / 2); `None` if even
    /// the deepest tabulated sinkage does not carry it.
    pub fn sinkage_for_support(&self, load: f64, slip: f64) -> Option<f64> {
        let (mut a, mut b) = (0.0, 0.5 * self.model.radius);
        if self.load_at(b, slip) < load {
            return None;
        }
        for _ in 0..40 {
            let c = 0.5 * (a + b);
            if self.load_at(c, slip) < load {
                a = c;
            } else {
                b = c;
            }
        }
        Some(0.5 * (a + b))
    }

    /// Tabulated forces at sinkage `z` (m), slip and slip angle `beta` (rad).
    pub fn forces_at(&self, z: f64, slip: f64, beta: f64) -> SoilForces {
        if z <= 0.0 {
            return SoilForces::default();
        }
        let (iz, tz, is, ts, k) = self.locate(z, slip);
        let (ib, tb) = cell(&self.v, (beta.abs().min(B_MAX) / B_MAX).sqrt());
        let plane = |b: usize| {
            Self::bilinear(
                &self.lateral[b * NS * NZ..(b + 1) * NS * NZ],
                iz,
                tz,
                is,
                ts,
            )
        };
        let lat = plane(ib) + (plane(ib + 1) - plane(ib)) * tb;
        SoilForces {
            load: Self::bilinear(&self.load, iz, tz, is, ts) * k,
            drawbar_pull: Self::bilinear(&self.dp, iz, tz, is, ts) * k,
            // Tabulated for |b|; the lateral force is odd in the slip angle.
            lateral: lat * beta.signum() * k,
            torque: Self::bilinear(&self.torque, iz, tz, is, ts) * k,
            compaction: Self::bilinear(&self.rc, iz, tz, is, ts) * k,
        }
    }
}

/// The Wong-Reece wheel in the simulation, from the forward-travel law
/// `at(z, s, beta)`: rolling backward is the mirrored problem
/// (F(s) = -F_fwd(-s)); the thrust and resistive torque are split into
/// their parts odd and even in slip, the even part weighted by the travel
/// (so at rest only the odd part acts: zero at zero slip, a spring about
/// it, never a push); the compaction resistance is returned apart, for the
/// force element to apply against the hub's travel.
fn travelling(c: &TyreContact, at: impl Fn(f64, f64, f64) -> SoilForces) -> TyreForces {
    let s = c.slip.clamp(-1.0, 1.0);
    let fwd = at(c.sinkage, s, c.slip_angle);
    let mirror = at(c.sinkage, -s, c.slip_angle);
    let thrust = |f: &SoilForces| f.drawbar_pull + f.compaction;
    let travel = c.travel.clamp(-1.0, 1.0);
    let blend = |a: f64, b: f64| 0.5 * (a - b) + travel * 0.5 * (a + b);
    // Load, lateral force and compaction in the travel direction's frame
    // (the lateral force of the mirrored problem is odd twice over).
    let frame = if c.direction() > 0.0 { &fwd } else { &mirror };
    TyreForces {
        fx: blend(thrust(&fwd), thrust(&mirror)),
        fy: frame.lateral,
        fz: frame.load,
        resistive_torque: blend(fwd.torque, mirror.torque),
        compaction: frame.compaction,
    }
}

impl TyreModel for SoilWheel {
    fn forces(&self, c: &TyreContact) -> TyreForces {
        let at = |z, s, b| self.forces_at(z, s, b);
        let virgin = travelling(c, at);
        if c.rut.reached <= 0.0 {
            return virgin;
        }
        let history = TyreContact {
            sinkage: c.rut.reached,
            ..*c
        };
        memory::remembered(virgin, travelling(&history, at), c.sinkage, c.rut)
    }

    fn peak_slip(&self, _normal_load: f64) -> Option<f64> {
        None
    }

    fn efficiency_point(&self, normal_load: f64, radius: f64) -> Option<(f64, f64)> {
        if normal_load <= 0.0 {
            return None;
        }
        // Scan the driving slips (the efficiency curve is smooth and
        // single-peaked; 0.01 resolution is far finer than the controller
        // can hold), each at the sinkage that carries the load.
        let mut best: Option<(f64, f64, f64)> = None;
        for k in 1..90 {
            let s = 0.01 * k as f64;
            let z = self.sinkage_for_support(normal_load, s)?;
            let f = self.forces_at(z, s, 0.0);
            if f.torque <= 0.0 {
                continue;
            }
            let eta = f.drawbar_pull * radius * (1.0 - s) / f.torque;
            if best.is_none_or(|b| eta > b.0) {
                best = Some((eta, s, f.torque));
            }
        }
        best.map(|(_, s, t)| (s, t))
    }

    fn sinkage(&self, penetration: f64, tyre_stiffness: f64, slip: f64, rut: Rut) -> f64 {
        memory::series_split(penetration, tyre_stiffness, |z| {
            memory::support(|z| self.load_at(z, slip), z, rut)
        })
    }

    fn rut(&self, reached: f64, width: f64) -> Option<Rut> {
        let s = &self.model.soil;
        let pressure = (s.kc / width + s.kphi) * reached.max(0.0).powf(s.n);
        s.rebound.map(|r| r.rut(reached, pressure))
    }

    fn deformable(&self) -> bool {
        true
    }
}

impl TyreModel for WongReece {
    fn forces(&self, c: &TyreContact) -> TyreForces {
        travelling(c, |z, s, b| self.forces_at(z, s, b))
    }

    fn peak_slip(&self, _normal_load: f64) -> Option<f64> {
        // Drawbar pull rises monotonically with slip on soil: no peak.
        None
    }
}
