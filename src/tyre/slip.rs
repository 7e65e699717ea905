//! Slip as a first-order lag (relaxation-length) state, so standstill and
//! low speed do not chatter.
//!
//! The steady-state longitudinal slip s_ss = (wR - v) / max(|wR|, |v|) is
//! approached with the rate V/sigma, V = max(|wR|, |v|, v_floor): the tyre's
//! contact patch has to travel one relaxation length sigma before the slip is
//! built up. The update is the exact solution of that linear ODE over a step,
//! so it is stable for any dt and speed. At standstill the state integrates
//! the slip velocity like a tyre deflection, which holds the robot still.

/// Per-wheel slip state.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SlipState {
    /// Longitudinal slip (terrasim convention, [-2, 2]).
    pub slip: f64,
    /// Tangent of the lateral slip angle (-).
    pub tan_alpha: f64,
    /// Rate of change of the longitudinal state in the last update, 1/s.
    pub slip_rate: f64,
    /// Rate of change of the lateral state in the last update, 1/s.
    pub tan_alpha_rate: f64,
}

/// Parameters of the slip lag.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SlipParams {
    /// Longitudinal relaxation length, m.
    pub sigma_long: f64,
    /// Lateral relaxation length, m.
    pub sigma_lat: f64,
    /// Speed floor of the relaxation rate, m/s (keeps the lag finite at rest).
    pub v_floor: f64,
}

fn relax(x: f64, x_ss: f64, rate: f64, dt: f64) -> f64 {
    x_ss + (x - x_ss) * (-rate * dt).exp()
}

impl SlipState {
    /// Advance by `dt` (s) given the wheel's forward hub speed `v` (m/s), its
    /// lateral speed `v_lat` (m/s) and its rolling speed `wr` = w R (m/s).
    pub fn update(&mut self, p: &SlipParams, v: f64, v_lat: f64, wr: f64, dt: f64) {
        let vref = wr.abs().max(v.abs()).max(p.v_floor);
        let s_ss = ((wr - v) / vref).clamp(-2.0, 2.0);
        let s_new = relax(self.slip, s_ss, vref / p.sigma_long, dt);
        self.slip_rate = (s_new - self.slip) / dt;
        self.slip = s_new;
        let vl = v.abs().max(p.v_floor);
        let t_ss = (v_lat / vl).clamp(-20.0, 20.0);
        let t_new = relax(self.tan_alpha, t_ss, vl / p.sigma_lat, dt);
        self.tan_alpha_rate = (t_new - self.tan_alpha) / dt;
        self.tan_alpha = t_new;
    }

    /// Slip angle in rad.
    pub fn slip_angle(&self) -> f64 {
        self.tan_alpha.atan()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matches_the_relaxation_ode_integrated_by_rk4() {
        // Reference: sigma ds/dt = (wR - v) - V s, V = max(|wR|, |v|, floor)
        // (the relaxation-length law), integrated by RK4 at 1 us, against the
        // update at 1 ms and in one 50 ms step (exact for held inputs, so
        // both agree to RK4's own error). Fails if the rate is V / sigma
        // taken from another speed, or the steady state is not the
        // kinematic slip (wR - v) / V.
        let p = SlipParams {
            sigma_long: 0.02,
            sigma_lat: 0.03,
            v_floor: 0.01,
        };
        let (v, v_lat, wr): (f64, f64, f64) = (2.0, 0.1, 2.5);
        let rk4 = |sigma: f64, f: &dyn Fn(f64) -> f64, t_end: f64| {
            let h = 1e-6;
            let mut x = 0.0;
            let d = |x: f64| f(x) / sigma;
            for _ in 0..(t_end / h).round() as usize {
                let k1 = d(x);
                let k2 = d(x + 0.5 * h * k1);
                let k3 = d(x + 0.5 * h * k2);
                let k4 = d(x + h * k3);
                x += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
            }
            x
        };
        let vref = wr.max(v);
        let s_ref = rk4(p.sigma_long, &|s| (wr - v) - vref * s, 0.05);
        let t_ref = rk4(p.sigma_lat, &|t| v_lat - v * t, 0.05);
        let mut fine = SlipState::default();
        for _ in 0..50 {
            fine.update(&p, v, v_lat, wr, 1e-3);
        }
        let mut coarse = SlipState::default();
        coarse.update(&p, v, v_lat, wr, 0.05);
        for st in [fine, coarse] {
            assert!((st.slip - s_ref).abs() < 1e-9, "{} vs {s_ref}", st.slip);
            assert!(
                (st.tan_alpha - t_ref).abs() < 1e-9,
                "{} vs {t_ref}",
                st.tan_alpha
            );
        }
        // And it is still on its way: 0.05 s is 6 time constants sigma / V
        // for the slip but only 3.3 for the angle.
        assert!(s_ref > 0.199 && t_ref < 0.0499, "{s_ref} {t_ref}");
    }

    #[test]
    fn slip_keeps_its_range_when_spinning_against_the_travel() {
        // Hub 1 m/s backward, rim 1 m/s forward: s = (1 + 1) / 1 = 2.
        let p = SlipParams {
            sigma_long: 0.02,
            sigma_lat: 0.02,
            v_floor: 0.01,
        };
        let mut s = SlipState::default();
        for _ in 0..1000 {
            s.update(&p, -1.0, 0.0, 1.0, 1e-3);
        }
        assert!((s.slip - 2.0).abs() < 1e-9, "{}", s.slip);
    }

    #[test]
    fn bounded_at_standstill_for_any_step() {
        let p = SlipParams {
            sigma_long: 0.02,
            sigma_lat: 0.02,
            v_floor: 0.02,
        };
        for dt in [1e-4, 1e-3, 1e-2, 0.1] {
            let mut s = SlipState::default();
            for _ in 0..1000 {
                s.update(&p, 0.0, 0.0, 1e-3, dt);
                assert!(s.slip.abs() <= 2.0 && s.slip.is_finite());
            }
        }
    }
}
