//! Steering torque proportioning: a base torque proportional to the
//! commanded force (up to a limit), split left (1 - p) T and right (1 + p) T
//! with p in [-1, 1] from a PID on the bearing error (p > 0 turns left).

use super::Pid;

/// Wrap an angle to (-pi, pi].
pub fn wrap_angle(a: f64) -> f64 {
    let tau = std::f64::consts::TAU;
    let w = a - tau * (a / tau).round();
    if w <= -std::f64::consts::PI {
        w + tau
    } else {
        w
    }
}

/// Steering proportioning state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Steering {
    /// Torque per newton of commanded force, N m / N.
    pub torque_per_force: f64,
    /// Largest base torque (the adhesion limit), N m.
    pub max_torque: f64,
    /// PID on bearing error giving p, limited to [-1, 1].
    pub pid: Pid,
}

impl Steering {
    /// Side torques (left, right) in N m for a commanded force `force` (N,
    /// world frame) and the robot's heading (rad), over `dt` (s).
    pub fn sides(&mut self, force: [f64; 2], heading: f64, dt: f64) -> (f64, f64) {
        let mag = force[0].hypot(force[1]);
        let t = (self.torque_per_force * mag).min(self.max_torque);
        if mag < 1e-12 {
            return (0.0, 0.0);
        }
        let err = wrap_angle(force[1].atan2(force[0]) - heading);
        let p = self.pid.step(err, dt).clamp(-1.0, 1.0);
        ((1.0 - p) * t, (1.0 + p) * t)
    }

    /// Share side torques equally among the driven wheels of each side.
    pub fn wheels(left: f64, right: f64, is_left: &[bool]) -> Vec<f64> {
        let nl = is_left.iter().filter(|&&l| l).count().max(1) as f64;
        let nr = is_left.iter().filter(|&&l| !l).count().max(1) as f64;
        is_left
            .iter()
            .map(|&l| if l { left / nl } else { right / nr })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wrap_angle_lands_in_minus_pi_to_pi() {
        let pi = std::f64::consts::PI;
        assert!((wrap_angle(1.5 * pi) + 0.5 * pi).abs() < 1e-12);
        assert!((wrap_angle(-pi) - pi).abs() < 1e-12);
        assert!((wrap_angle(7.0) - (7.0 - 2.0 * pi)).abs() < 1e-12);
    }

    #[test]
    fn a_force_to_the_left_gives_the_right_side_more_torque() {
        let mut s = Steering {
            torque_per_force: 0.05,
            max_torque: 2.0,
            pid: Pid::new(1.0, 0.0, 0.0, [-1.0, 1.0]),
        };
        // Heading +x, force towards +y: bearing error +90 deg -> p = 1 (saturated).
        let (l, r) = s.sides([0.0, 10.0], 0.0, 0.01);
        assert!(r > l && (l + r - 2.0 * 0.5).abs() < 1e-12, "{l} {r}");
        // Base torque capped at the adhesion limit.
        let (l, r) = s.sides([1000.0, 0.0], 0.0, 0.01);
        assert!((l + r - 4.0).abs() < 1e-12);
        assert_eq!(
            Steering::wheels(1.0, 3.0, &[true, false, true, false]),
            vec![0.5, 1.5, 0.5, 1.5]
        );
    }
}
