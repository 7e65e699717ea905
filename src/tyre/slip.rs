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
    fn converges_to_kinematic_slip_at_speed() {
        let p = SlipParams {
            sigma_long: 0.02,
            sigma_lat: 0.02,
            v_floor: 0.02,
        };
        let mut s = SlipState::default();
        for _ in 0..200 {
            s.update(&p, 2.0, 0.1, 2.5, 1e-3);
        }
        // Kinematic reference: s = (2.5 - 2.0) / 2.5, tan a = 0.1 / 2.0.
        assert!((s.slip - 0.2).abs() < 1e-9);
        assert!((s.tan_alpha - 0.05).abs() < 1e-9);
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
