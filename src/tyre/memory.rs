//! Soil with memory: Wong's repetitive-loading law (Wong, Theory of Ground
//! Vehicles, 4th ed. 2008, §2.4.2, after Wong 1985): loading beyond the
//! soil's history follows the Bekker curve p = (kc / b + kphi) z^n; from
//! the largest sinkage reached z_u (pressure p_u) the soil unloads and
//! reloads along the elastic line
//!
//! ```text
//!   p = p_u - k_u (z_u - z),   k_u = k0 + A_u z_u,
//! ```
//!
//! so it springs back only by p_u / k_u and keeps a plastic rut of depth
//! z_p = z_u - p_u / k_u. Chrono's SCM uses the special case A_u = 0 (its
//! "elastic stiffness" K_e = k0).
//!
//! On the wheel the law acts through the load: a wheel over ground that
//! has been pressed to z_u meets no soil above the rut bottom z_p, rides
//! up the reload line (load W_v(z_u) (z - z_p) / (z_u - z_p), the
//! Wong-Reece load at z_u scaled as the plate pressure is) and, below z_u,
//! the virgin soil again. Only new plastic sinkage costs compaction work:
//! the compaction resistance beyond the history is Rc(z) - Rc(z_u) (the
//! multi-pass form of Bekker's Rc = b int_0^z p dz), none on the reload
//! line, where the shear's thrust and torque scale with the load carried.

use super::TyreForces;

/// What the ground under a wheel remembers (0, 0: virgin soil).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Rut {
    /// Largest sinkage the soil has been pressed to, m below the pristine surface.
    pub reached: f64,
    /// Depth of the rut it kept after unloading, m (0 <= plastic <= reached).
    pub plastic: f64,
}

/// Unloading-reloading stiffness k_u = k0 + A_u z_u of a soil.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rebound {
    /// k0, Pa/m.
    pub k0: f64,
    /// A_u, Pa/m^2.
    pub a_u: f64,
}

impl Rebound {
    /// k_u after loading to `reached` (m), Pa/m.
    pub fn stiffness(&self, reached: f64) -> f64 {
        self.k0 + self.a_u * reached
    }

    /// The rut left by loading to `reached` (m) at pressure `pressure` (Pa).
    pub fn rut(&self, reached: f64, pressure: f64) -> Rut {
        let k = self.stiffness(reached);
        let back = if k > 0.0 { pressure / k } else { reached };
        Rut {
            reached,
            plastic: (reached - back).clamp(0.0, reached),
        }
    }

    /// Plate pressure (Pa) at sinkage `z` (m) over ground with history
    /// `rut`, for the virgin (Bekker) curve `virgin`: the repetitive-loading
    /// law itself.
    pub fn plate_pressure(&self, virgin: impl Fn(f64) -> f64, z: f64, rut: Rut) -> f64 {
        if z >= rut.reached {
            return virgin(z);
        }
        (virgin(rut.reached) - self.stiffness(rut.reached) * (rut.reached - z)).max(0.0)
    }
}

/// Soil load on a wheel at sinkage `z` (m) over ground with history `rut`:
/// `virgin(z)` beyond the history, the reload line below it, nothing above
/// the rut bottom.
pub fn support(virgin: impl Fn(f64) -> f64, z: f64, rut: Rut) -> f64 {
    if z >= rut.reached {
        return virgin(z);
    }
    if z <= rut.plastic {
        return 0.0;
    }
    let span = rut.reached - rut.plastic;
    virgin(rut.reached) * ((z - rut.plastic) / span).min(1.0)
}

/// The forces of a wheel at sinkage `z` over ground with history `rut`,
/// from `virgin`, the same wheel's forces over virgin soil at `z`, and
/// `at_history`, its forces at the history's sinkage (same slip, angle and
/// travel): see the module text.
pub fn remembered(virgin: TyreForces, at_history: TyreForces, z: f64, rut: Rut) -> TyreForces {
    if rut.reached <= 0.0 {
        return virgin;
    }
    if z >= rut.reached {
        return TyreForces {
            compaction: (virgin.compaction - at_history.compaction).max(0.0),
            ..virgin
        };
    }
    // Below the history the support only asks for the load at it.
    let load = support(|_| at_history.fz, z, rut);
    let scale = if virgin.fz > 0.0 {
        load / virgin.fz
    } else {
        0.0
    };
    TyreForces {
        fx: virgin.fx * scale,
        fy: virgin.fy * scale,
        fz: load,
        resistive_torque: virgin.resistive_torque * scale,
        compaction: 0.0,
    }
}

/// The series split of a rim penetration `d` (m) between a tyre of radial
/// stiffness `k` (N/m) and soil of load `w(z)` (N, non-decreasing in z):
/// the sinkage z in [0, d] with k (d - z) = w(z), by Illinois regula falsi
/// (bracketed, superlinear; ~6-10 evaluations).
pub fn series_split(d: f64, k: f64, w: impl Fn(f64) -> f64) -> f64 {
    if d <= 0.0 {
        return 0.0;
    }
    let f = |z: f64| k * (d - z) - w(z);
    let (mut a, mut fa) = (0.0, k * d - w(0.0));
    if fa <= 0.0 {
        return 0.0;
    }
    let (mut b, mut fb) = (d, f(d));
    if fb >= 0.0 {
        return d;
    }
    let tol = 1e-9 * k * d;
    let mut side = 0;
    for _ in 0..60 {
        let c = (a * fb - b * fa) / (fb - fa);
        let fc = f(c);
        if fc.abs() <= tol || (b - a).abs() < 1e-13 {
            return c;
        }
        if fc > 0.0 {
            a = c;
            fa = fc;
            if side == 1 {
                fb *= 0.5;
            }
            side = 1;
        } else {
            b = c;
            fb = fc;
            if side == -1 {
                fa *= 0.5;
            }
            side = -1;
        }
    }
    0.5 * (a + b)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Lean clay's plate (Wong Table 2.3 figures, b = 0.076 m) and a
    /// rebound in the range Wong tabulates (k0 = 0, A_u ~ 1e11 Pa/m^2).
    fn plate() -> (impl Fn(f64) -> f64, Rebound) {
        let (n, kc, kphi, b) = (0.5, 13.19e3, 692.15e3, 0.076);
        let k = kc / b + kphi;
        (
            move |z: f64| k * z.max(0.0).powf(n),
            Rebound {
                k0: 0.0,
                a_u: 1.0e11,
            },
        )
    }

    #[test]
    fn a_plate_cycle_follows_the_repetitive_loading_curves() {
        let (p, r) = plate();
        // Load to 2 cm: the Bekker curve, written out: k z^n.
        let zu: f64 = 0.02;
        let pu = (13.19e3 / 0.076 + 692.15e3) * zu.sqrt();
        assert!((p(zu) - pu).abs() < 1e-6 * pu);
        let rut = r.rut(zu, pu);
        // Unloaded, it keeps z_u - p_u / (A_u z_u): with these numbers
        // 0.02 - 1.22428e5 / 2e9 = 0.01993879 m.
        let ku = 1.0e11 * zu;
        assert!((rut.plastic - (zu - pu / ku)).abs() < 1e-12);
        assert!((rut.plastic - 0.019_938_79).abs() < 1e-8, "{}", rut.plastic);
        // Unloading and reloading go along the same straight line of
        // slope k_u: half way down the line, half the pressure.
        let mid = 0.5 * (rut.plastic + zu);
        assert!((r.plate_pressure(&p, mid, rut) - 0.5 * pu).abs() < 1e-6 * pu);
        assert_eq!(r.plate_pressure(&p, rut.plastic - 1e-4, rut), 0.0);
        // Beyond the history, the virgin curve again, continuous at z_u.
        assert!((r.plate_pressure(&p, zu, rut) - pu).abs() < 1e-9 * pu);
        assert_eq!(r.plate_pressure(&p, 0.03, rut), p(0.03));
        // A closed unload-reload cycle does no net work (it is elastic):
        // the energy is the triangle 0.5 p_u (z_u - z_p), both ways.
        let steps = 1000;
        let dz = (zu - rut.plastic) / steps as f64;
        let work: f64 = (0..steps)
            .map(|i| r.plate_pressure(&p, rut.plastic + (i as f64 + 0.5) * dz, rut) * dz)
            .sum();
        assert!((work - 0.5 * pu * (zu - rut.plastic)).abs() < 1e-6 * work);
    }

    #[test]
    fn stiffer_rebound_keeps_more_of_the_rut_and_none_keeps_it_all() {
        let (p, _) = plate();
        let zu = 0.01;
        let soft = Rebound { k0: 1e6, a_u: 0.0 }.rut(zu, p(zu));
        let stiff = Rebound { k0: 1e9, a_u: 0.0 }.rut(zu, p(zu));
        assert!(stiff.plastic > soft.plastic);
        // A spring so soft the soil springs all the way back: no rut.
        let none = Rebound { k0: 1.0, a_u: 0.0 }.rut(zu, p(zu));
        assert_eq!(none.plastic, 0.0);
    }

    #[test]
    fn the_wheel_support_rises_from_the_rut_bottom_and_rejoins_the_virgin_load() {
        let w = |z: f64| 1000.0 * z.max(0.0).sqrt();
        let rut = Rut {
            reached: 0.01,
            plastic: 0.009,
        };
        assert_eq!(support(w, 0.005, rut), 0.0);
        assert!((support(w, 0.0095, rut) - 0.5 * w(0.01)).abs() < 1e-12);
        assert_eq!(support(w, 0.02, rut), w(0.02));
        // Virgin ground: the virgin load.
        assert_eq!(support(w, 0.004, Rut::default()), w(0.004));
        // The split over the rut: a tyre of 30 kN/m carrying ~20 N sits
        // on the reload line, between the rut bottom and the history.
        let d = 0.0097;
        let z = series_split(d, 30e3, |z| support(w, z, rut));
        assert!(z > rut.plastic && z < rut.reached, "{z}");
        assert!((30e3 * (d - z) - support(w, z, rut)).abs() < 1e-6);
    }

    #[test]
    fn only_new_plastic_sinkage_costs_compaction() {
        let f = |fz: f64, rc: f64| TyreForces {
            fx: 2.0,
            fy: -1.0,
            fz,
            resistive_torque: 0.3,
            compaction: rc,
        };
        let rut = Rut {
            reached: 0.01,
            plastic: 0.009,
        };
        // Deeper than the history: Rc(z) - Rc(z_u).
        let deeper = remembered(f(30.0, 5.0), f(20.0, 3.0), 0.012, rut);
        assert_eq!(deeper.compaction, 2.0);
        assert_eq!(deeper.fz, 30.0);
        // On the reload line: no compaction, the thrust scaled with the load.
        let on_line = remembered(f(10.0, 1.5), f(20.0, 3.0), 0.0095, rut);
        assert_eq!(on_line.compaction, 0.0);
        assert!((on_line.fz - 10.0).abs() < 1e-12);
        assert!((on_line.fx - 2.0).abs() < 1e-12);
        // Above the rut bottom nothing touches.
        let above = remembered(f(10.0, 1.5), f(20.0, 3.0), 0.005, rut);
        assert_eq!((above.fz, above.fx, above.compaction), (0.0, 0.0, 0.0));
        // Virgin ground: unchanged.
        assert_eq!(
            remembered(f(10.0, 1.5), f(20.0, 3.0), 0.005, Rut::default()),
            f(10.0, 1.5)
        );
    }
}
