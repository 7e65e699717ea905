//! Wong-Reece rigid-wheel terramechanics (Bekker pressure-sinkage,
//! Mohr-Coulomb strength, Janosi-Hanamoto shear), with Ishigami-style lateral
//! shear: ../shared/reference/terramechanics.md §1.
//!
//! Angles are measured from the downward vertical, positive towards the
//! front; the contact runs from the exit angle theta2 = 0 to the entry angle
//! theta1 = acos(1 - z / r). Slip uses terrasim's convention s in [-1, 1];
//! the shear displacement is computed from q = v / (w r) directly
//! (driving: q = 1 - s, Wong's i = s; braking: q = 1 / (1 + s)), so braking
//! reverses the shear without a separate law.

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

/// Wong-Reece forces on one rigid wheel.
#[derive(Clone, Debug, PartialEq)]
pub struct WheelSoil {
    /// Normal load, N.
    pub load: f64,
    /// Drawbar pull (thrust minus compaction resistance), N.
    pub drawbar_pull: f64,
    /// Lateral force, N (opposes the slip angle).
    pub lateral: f64,
    /// Resistive torque about the axle, N m.
    pub torque: f64,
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
    pub fn forces_at(&self, z: f64, slip: f64, beta: f64) -> WheelSoil {
        let theta1 = self.entry_angle(z);
        if theta1 <= 0.0 {
            return WheelSoil {
                load: 0.0,
                drawbar_pull: 0.0,
                lateral: 0.0,
                torque: 0.0,
            };
        }
        let theta_m = self.theta_m(theta1, slip);
        let q = Self::q(slip);
        let tb = beta.clamp(-1.4, 1.4).tan();
        // Power substitution: theta1 - theta = L u^m on the front, theta = L u^m
        // on the rear, m = max(1, 1/n), so sigma ~ u^(m n) is smooth in u.
        let m = (1.0 / self.soil.n).max(1.0);
        let mut acc = [0.0; 4];
        let mut add = |theta: f64, wdt: f64| {
            let st = self.stress(theta, theta1, theta_m, q, tb);
            let (sn, cs) = theta.sin_cos();
            acc[0] += wdt * (st.sigma * cs + st.tau * sn);
            acc[1] += wdt * (st.tau * cs - st.sigma * sn);
            acc[2] += wdt * st.tau;
            acc[3] += wdt * st.tau_y;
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
        WheelSoil {
            load: r * b * acc[0],
            drawbar_pull: r * b * acc[1],
            lateral: -r * b * acc[3],
            torque: r * r * b * acc[2],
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

/// A Wong-Reece wheel with a precomputed load-sinkage table W(z, s), for
/// the series split of penetration into tyre deflection and soil sinkage
/// at every physics tick (DESIGN.md: the contact is never stiffer than the
/// tyre, and the sinkage is the soil's own).
#[derive(Clone, Debug, PartialEq)]
pub struct SoilWheel {
    /// The model.
    pub model: WongReece,
    ln_z: Vec<f64>,
    slips: Vec<f64>,
    load: Vec<f64>,
}

/// Sinkage grid: log-spaced from this fraction of the radius up to the radius.
const Z_MIN_FRACTION: f64 = 1e-7;
const NZ: usize = 64;
/// Slip grid over [-0.9, 1] (a locked wheel, s = -1, is outside the braking law).
const NS: usize = 20;

impl SoilWheel {
    /// Build the model and its load table.
    pub fn new(soil: Soil, radius: f64, width: f64) -> Self {
        let model = WongReece::new(soil, radius, width);
        let (a, b) = ((Z_MIN_FRACTION * radius).ln(), radius.ln());
        let ln_z: Vec<f64> = (0..NZ)
            .map(|k| a + (b - a) * k as f64 / (NZ - 1) as f64)
            .collect();
        let slips: Vec<f64> = (0..NS)
            .map(|k| -0.9 + 1.9 * k as f64 / (NS - 1) as f64)
            .collect();
        let mut load = Vec::with_capacity(NZ * NS);
        for &s in &slips {
            let mut last: f64 = 0.0;
            for &lz in &ln_z {
                // Keep the table monotone in z (the inversion relies on it).
                last = last.max(model.forces_at(lz.exp(), s, 0.0).load);
                load.push(last);
            }
        }
        Self {
            model,
            ln_z,
            slips,
            load,
        }
    }

    /// Tabulated soil load at sinkage `z` (m) and slip `slip`, N.
    pub fn load_at(&self, z: f64, slip: f64) -> f64 {
        if z <= 0.0 {
            return 0.0;
        }
        let lz0 = self.ln_z[0];
        let dz = self.ln_z[1] - lz0;
        let lz = z.max(lz0.exp()).ln();
        let fz = ((lz - lz0) / dz).clamp(0.0, (NZ - 1) as f64);
        let iz = (fz as usize).min(NZ - 2);
        let tz = fz - iz as f64;
        let ds = self.slips[1] - self.slips[0];
        let fs = ((slip.clamp(-0.9, 1.0) - self.slips[0]) / ds).clamp(0.0, (NS - 1) as f64);
        let is = (fs as usize).min(NS - 2);
        let ts = fs - is as f64;
        let at = |s: usize, k: usize| self.load[s * NZ + k];
        let a = at(is, iz) + (at(is, iz + 1) - at(is, iz)) * tz;
        let b = at(is + 1, iz) + (at(is + 1, iz + 1) - at(is + 1, iz)) * tz;
        // Below the first grid point the load scales like z^n towards 0.
        let scale = if z < lz0.exp() {
            (z / lz0.exp()).powf(self.model.soil.n)
        } else {
            1.0
        };
        (a + (b - a) * ts) * scale
    }
}

impl TyreModel for SoilWheel {
    fn forces(&self, c: &TyreContact) -> TyreForces {
        self.model.forces(c)
    }

    fn peak_slip(&self, _normal_load: f64) -> Option<f64> {
        None
    }

    fn sinkage(&self, penetration: f64, tyre_stiffness: f64, slip: f64) -> f64 {
        if penetration <= 0.0 {
            return 0.0;
        }
        // k (d - z) - W(z) falls monotonically in z on [0, d]: bisect.
        let (mut lo, mut hi) = (0.0, penetration);
        for _ in 0..40 {
            let z = 0.5 * (lo + hi);
            if tyre_stiffness * (penetration - z) > self.load_at(z, slip) {
                lo = z;
            } else {
                hi = z;
            }
        }
        0.5 * (lo + hi)
    }

    fn deformable(&self) -> bool {
        true
    }
}

impl TyreModel for WongReece {
    fn forces(&self, c: &TyreContact) -> TyreForces {
        let f = self.forces_at(c.sinkage, c.slip, c.slip_angle);
        TyreForces {
            fx: f.drawbar_pull,
            fy: f.lateral,
            fz: f.load,
            resistive_torque: f.torque,
        }
    }

    fn peak_slip(&self, _normal_load: f64) -> Option<f64> {
        // Drawbar pull rises monotonically with slip on soil: no peak.
        None
    }
}
