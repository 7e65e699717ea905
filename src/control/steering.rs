//! Steering torque proportioning: a base torque proportional to the
//! commanded force (up to a limit), split left (1 - p) T and right (1 + p) T
//! with p in [-1, 1] from a PID on the bearing error (p > 0 turns left).
//!
//! A skid-steered robot can push only along its own axis. When the commanded
//! force points well behind it (past `reverse_angle`), it drives backwards
//! (T < 0) and steers its rear towards the force instead of turning round:
//! this is what brakes a robot that overshoots the well (Fig. 4), and what
//! keeps one that sits in the well from spinning on the spot as the small
//! residual force swings round it. A hysteresis band keeps it from
//! chattering between the two. The driving part of the torque fades with
//! the cosine of the bearing error (the paper's law for a force nearly
//! ahead; a turn on the spot for a force abeam).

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
    /// Bearing error (rad, in (pi/2, pi]) beyond which the robot drives
    /// backwards; it drives forwards again below pi - reverse_angle. pi: never.
    pub reverse_angle: f64,
    /// Whether it is driving backwards now.
    pub reversing: bool,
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
        let ahead = wrap_angle(force[1].atan2(force[0]) - heading);
        let pi = std::f64::consts::PI;
        let flip = if self.reversing {
            ahead.abs() < pi - self.reverse_angle
        } else {
            ahead.abs() > self.reverse_angle
        };
        if flip {
            self.reversing = !self.reversing;
            // The bearing error jumps by pi: restart the PID rather than kick it.
            self.pid.reset();
        }
        let (dir, err) = if self.reversing {
            (-1.0, wrap_angle(ahead + pi))
        } else {
            (1.0, ahead)
        };
        let p = self.pid.step(err, dt).clamp(-1.0, 1.0);
        // The common (driving) part fades as cos(err): the paper's (1 -+ p) T
        // while the force is nearly ahead, a turn on the spot when it is
        // abeam, instead of driving off sideways; p t is the yaw share in
        // either direction (p > 0 turns left).
        let drive = dir * err.cos().max(0.0) * t;
        (drive - p * t, drive + p * t)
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
            reverse_angle: std::f64::consts::PI,
            reversing: false,
        };
        // Heading +x, force towards +y: bearing error +90 deg -> p = 1 (saturated).
        // Abeam: no driving part left, a pure turn (right forwards, left back).
        let (l, r) = s.sides([0.0, 10.0], 0.0, 0.01);
        assert!(
            (r - 0.5).abs() < 1e-12 && (l + 0.5).abs() < 1e-12,
            "{l} {r}"
        );
        // 30 deg off: driving part cos 30 T, yaw share p T (p = 0.52, kp 1).
        let a = 30f64.to_radians();
        let (l, r) = s.sides([10.0 * a.cos(), 10.0 * a.sin()], 0.0, 0.01);
        assert!(
            (l + r - 2.0 * 0.5 * a.cos()).abs() < 1e-12 && (r - l - 2.0 * 0.5 * a).abs() < 1e-9
        );
        // Base torque capped at the adhesion limit.
        let (l, r) = s.sides([1000.0, 0.0], 0.0, 0.01);
        assert!((l + r - 4.0).abs() < 1e-12);
        assert_eq!(
            Steering::wheels(1.0, 3.0, &[true, false, true, false]),
            vec![0.5, 1.5, 0.5, 1.5]
        );
    }

    #[test]
    fn a_force_behind_drives_backwards_with_hysteresis() {
        let deg = std::f64::consts::PI / 180.0;
        let mut s = Steering {
            torque_per_force: 0.1,
            max_torque: 2.0,
            pid: Pid::new(1.0, 0.0, 0.0, [-1.0, 1.0]),
            reverse_angle: 100.0 * deg,
            reversing: false,
        };
        let at = |a: f64| [10.0 * (a * deg).cos(), 10.0 * (a * deg).sin()];
        // Straight behind: both sides backwards, no yaw share.
        let (l, r) = s.sides(at(180.0), 0.0, 0.01);
        assert!(s.reversing && (l + 1.0).abs() < 1e-12 && (r + 1.0).abs() < 1e-12);
        // 150 deg: backwards at cos 30, turning the rear towards it (clockwise).
        let (l, r) = s.sides(at(150.0), 0.0, 0.01);
        assert!(s.reversing && l + r < 0.0 && l > r, "{l} {r}");
        // 95 deg is inside the band: still backwards, and swinging the rear
        // (at 180 deg) towards the force at 95 deg means turning clockwise:
        // the left side pushes more than the right.
        let (l, r) = s.sides(at(95.0), 0.0, 0.01);
        assert!(s.reversing && l + r < 0.0 && l > r, "{l} {r}");
        // Below 80 deg: forwards again, turning left towards it.
        let (l, r) = s.sides(at(70.0), 0.0, 0.01);
        assert!(!s.reversing && l + r > 0.0 && r > l, "{l} {r}");
        // Between 80 and 100 deg going forwards: stays forwards.
        s.sides(at(95.0), 0.0, 0.01);
        assert!(!s.reversing);
    }
}
