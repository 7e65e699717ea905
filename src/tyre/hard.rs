//! Empirical hard-surface tyre laws normalised by load (adhesion coefficients).
//!
//! Both laws take slip in terrasim's convention and combine longitudinal and
//! lateral slip into one resultant (the practical slip vector of Pacejka, Tire and Vehicle Dynamics, ch. 4).

use super::{TyreContact, TyreForces, TyreModel};

/// Combined-slip split shared by both laws: given the longitudinal slip `sx`
/// and the lateral slip `sy` (same units), evaluate the pure-slip adhesion
/// functions at the resultant slip and share them by direction.
fn combine(sx: f64, sy: f64, mux0: impl Fn(f64) -> f64, muy0: impl Fn(f64) -> f64) -> (f64, f64) {
    let s = sx.hypot(sy);
    if s < 1e-12 {
        return (0.0, 0.0);
    }
    (sx / s * mux0(s), sy / s * muy0(s))
}

/// Burckhardt's adhesion law mu(l) = c1 (1 - exp(-c2 l)) - c3 l (Burckhardt 1993,
/// as tabulated in Kiencke & Nielsen), used for both directions with the
/// resultant slip l = sqrt(s^2 + sin^2 a).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Burckhardt {
    /// Saturation coefficient (-).
    pub c1: f64,
    /// Rise rate (-).
    pub c2: f64,
    /// Linear decay past the peak (-).
    pub c3: f64,
}

impl Burckhardt {
    /// Adhesion coefficient for a pure slip magnitude `l` in [0, 1] (sign restored).
    pub fn mu(&self, l: f64) -> f64 {
        let a = l.abs().min(1.0);
        (self.c1 * (1.0 - (-self.c2 * a).exp()) - self.c3 * a).copysign(l)
    }

    /// Closed-form peak (slip, adhesion), or `None` if the curve rises to slip 1.
    pub fn peak(&self) -> Option<(f64, f64)> {
        if self.c3 <= 0.0 {
            return None;
        }
        let l = (self.c1 * self.c2 / self.c3).ln() / self.c2;
        (l > 0.0 && l < 1.0).then(|| (l, self.mu(l)))
    }
}

impl TyreModel for Burckhardt {
    fn forces(&self, c: &TyreContact) -> TyreForces {
        let (mx, my) = combine(c.slip, -c.slip_angle.sin(), |s| self.mu(s), |s| self.mu(s));
        let fx = mx * c.normal_load;
        TyreForces {
            fx,
            fy: my * c.normal_load,
            fz: c.normal_load,
            resistive_torque: fx * c.radius,
            compaction: 0.0,
        }
    }

    fn peak_slip(&self, _normal_load: f64) -> Option<f64> {
        self.peak().map(|p| p.0)
    }
}

/// Pacejka Magic Formula with the Bakker-Nyborg-Pacejka (SAE 870421) passenger
/// tyre coefficients, evaluated at the wheel's own load (the low-load form of
/// Bakker, Nyborg and Pacejka 1987: the friction ratio scales D and divides B), scaled to other surfaces by the similarity
/// method F(k) = l_mu F0(k / l_mu) (Bakker, Pacejka & Lidner 1989).
///
/// Units at the boundary as published: Fz in kN, force in N, slip in %, slip angle in deg.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MagicFormulaBnp {
    /// Longitudinal a1..a8.
    pub long: [f64; 8],
    /// Lateral a1..a8.
    pub lat: [f64; 8],
    /// Longitudinal shape factor C.
    pub c_long: f64,
    /// Lateral shape factor C.
    pub c_lat: f64,
    /// Friction ratio l_mu of this surface against the tyre's reference surface (-).
    pub friction_ratio: f64,
    /// Smallest load the polynomials are evaluated at, kN (keeps mu finite as Fz -> 0).
    pub min_load_kn: f64,
}

/// One evaluated Magic Formula curve: y(x) = D sin(C atan(Bx - E(Bx - atan Bx))).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MfCurve {
    /// Stiffness factor B (per unit of x).
    pub b: f64,
    /// Shape factor C.
    pub c: f64,
    /// Peak value D.
    pub d: f64,
    /// Curvature factor E.
    pub e: f64,
}

impl MfCurve {
    /// Curve value at x.
    pub fn eval(&self, x: f64) -> f64 {
        let bx = self.b * x;
        self.d * (self.c * (bx - self.e * (bx - bx.atan())).atan()).sin()
    }
}

impl MagicFormulaBnp {
    /// The BNP 1987 coefficient set at reference friction (Bakker, Nyborg and Pacejka, SAE 870421, 1987).
    pub fn bnp1987(friction_ratio: f64) -> Self {
        Self {
            long: [-21.3, 1144.0, 49.6, 226.0, 0.069, -0.006, 0.056, 0.486],
            lat: [-22.1, 1011.0, 1078.0, 1.82, 0.208, 0.0, -0.354, 0.707],
            c_long: 1.65,
            c_lat: 1.30,
            friction_ratio,
            min_load_kn: 1e-3,
        }
    }

    /// Longitudinal curve (x = slip in %, y = force in N) at load `fz_kn`.
    pub fn long_curve(&self, fz_kn: f64) -> MfCurve {
        let a = &self.long;
        let z = fz_kn.max(self.min_load_kn);
        let d = a[0] * z * z + a[1] * z;
        let bcd = (a[2] * z * z + a[3] * z) / (a[4] * z).exp();
        MfCurve {
            b: bcd / (self.c_long * d),
            c: self.c_long,
            d,
            e: a[5] * z * z + a[6] * z + a[7],
        }
    }

    /// Lateral curve (x = slip angle in deg, y = force in N) at load `fz_kn`.
    pub fn lat_curve(&self, fz_kn: f64) -> MfCurve {
        let a = &self.lat;
        let z = fz_kn.max(self.min_load_kn);
        let d = a[0] * z * z + a[1] * z;
        let bcd = a[2] * (a[3] * (a[4] * z).atan()).sin();
        MfCurve {
            b: bcd / (self.c_lat * d),
            c: self.c_lat,
            d,
            e: a[5] * z * z + a[6] * z + a[7],
        }
    }

    /// Pure-slip adhesion coefficients (mu_x(kappa), mu_y(alpha)) at load `fz_n`
    /// (N), with SAE kappa (unit, not %) and alpha (rad), on this surface.
    pub fn pure_mu(&self, fz_n: f64, kappa: f64, alpha: f64) -> (f64, f64) {
        let z = (fz_n / 1000.0).max(self.min_load_kn);
        let l = self.friction_ratio;
        let lx = self.long_curve(z);
        let ly = self.lat_curve(z);
        let mux = l * lx.eval(100.0 * kappa / l) / (1000.0 * z);
        let muy = l * ly.eval(alpha.to_degrees() / l) / (1000.0 * z);
        (mux, muy)
    }
}

impl TyreModel for MagicFormulaBnp {
    fn forces(&self, c: &TyreContact) -> TyreForces {
        let fz = c.normal_load;
        // BNP is fitted to SAE practical slip kappa = (wR - v) / |v| (in %),
        // odd in kappa without shifts. In the direction of travel terrasim's
        // slip s maps to it as: driving (|wR| >= |v|) kappa = s / |1 - s|
        // (infinite at s = 1, a wheel spinning at rest; from 2 down as
        // s -> 2, spinning against the travel), braking kappa = s. Rolling
        // backward is the mirrored problem.
        let s = c.travel_slip().clamp(-2.0, 2.0);
        let kappa = if s > 0.0 {
            s / (1.0 - s).abs().max(1e-3)
        } else {
            s
        };
        // Combined slip: the practical slip vector (kappa, tan a), each pure
        // curve evaluated at its magnitude and shared by direction, so pure
        // slip gives the published curves exactly; the lateral force, odd
        // in the slip angle, is the same in either direction of travel.
        let (mx, my) = combine(
            kappa,
            -c.slip_angle.clamp(-1.4, 1.4).tan(),
            |k| self.pure_mu(fz, k, 0.0).0,
            |t| self.pure_mu(fz, 0.0, t.atan()).1,
        );
        let fx = c.direction() * mx * fz;
        TyreForces {
            fx,
            fy: my * fz,
            fz,
            resistive_torque: fx * c.radius,
            compaction: 0.0,
        }
    }

    fn peak_slip(&self, normal_load: f64) -> Option<f64> {
        // The Magic Formula peaks where C atan(...) = pi/2; find it by golden search
        // on kappa in (0, 1] and convert to terrasim's slip s = kappa / (1 + kappa).
        let f = |k: f64| self.pure_mu(normal_load, k, 0.0).0;
        let (mut a, mut b) = (0.0_f64, 1.0_f64);
        let g = 0.5 * (5f64.sqrt() - 1.0);
        for _ in 0..80 {
            let x1 = b - g * (b - a);
            let x2 = a + g * (b - a);
            if f(x1) < f(x2) {
                a = x1;
            } else {
                b = x2;
            }
        }
        let k = 0.5 * (a + b);
        (k < 0.999).then_some(k / (1.0 + k))
    }
}
