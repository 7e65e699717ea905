//! Steering torque proportioning: a base torque proportional to the
//! commanded force (up to a limit), split left (1 - p) T and right (1 + p) T
//! with p in [-1, 1] from a PID on the bearing error (p > 0 turns left).
//!
//! A skid-steered robot can push only along its own axis and moves along
//! its heading. Five changes to the paper's law follow from that; the first
//! and the last made the three-robot runs of Figs. 9/10 robust (docs/formation.md):
//! - It steers towards the potential's pull -grad V, not the whole force:
//!   the dissipation opposes the velocity, which lies along the heading, so
//!   as the robot sped up the whole force turned away from the heading, as
//!   strongly as the pull near the well, and the heading chased its own
//!   velocity (robots spun on the spot round the ring). The damping still
//!   acts: the driving part is the whole force's component along the way
//!   the robot drives.
//! - A pull more than `reverse_angle` behind the heading is answered by
//!   driving backwards (T < 0), steering the rear towards it, with a
//!   hysteresis band: this brakes a robot that overshoots the well (Fig. 4).
//! - The driving part is |F| cos(err): the paper's (1 -+ p) T near zero
//!   error, a turn on the spot for a pull abeam.
//! - Directional control first: the yaw share is kept and the driving part
//!   is cut so that neither side exceeds T_max ((1 + p) T could ask twice
//!   the limit of one side, spinning its wheels).
//! - The PID's derivative acts on the gyro's yaw rate (derivative on
//!   measurement), not on the bearing error, whose difference quotient
//!   kicked p from one limit to the other as the pull swung round near the
//!   other robots.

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

/// What the steering law found at its last tick.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct SteerTrace {
    /// Bearing error of the pull from the driving direction, rad.
    pub bearing_error: f64,
    /// Steering share p, -1..1 (> 0 turns left).
    pub steer: f64,
}

/// Steering proportioning state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Steering {
    /// Torque per newton of commanded force, N m / N.
    pub torque_per_force: f64,
    /// Largest torque of one side (the adhesion limit), N m.
    pub max_torque: f64,
    /// PID on bearing error giving p, limited to [-1, 1].
    pub pid: Pid,
    /// Bearing error (rad, in (pi/2, pi]) beyond which the robot drives
    /// backwards; it drives forwards again below pi - reverse_angle. pi: never.
    pub reverse_angle: f64,
    /// Whether it is driving backwards now.
    pub reversing: bool,
    /// Its last tick, for recording.
    pub trace: SteerTrace,
}

impl Steering {
    /// Side torques (left, right) in N m for a commanded force made of the
    /// potential's `pull` and the dissipative `damping` (N, world frame),
    /// the robot's heading (rad) and yaw rate (rad/s, counter-clockwise),
    /// over `dt` (s).
    ///
    /// The robot steers towards the pull; the driving part is the whole
    /// force's component along the way it drives. Steering on the whole
    /// force made the heading chase its own velocity: a skid-steered robot
    /// moves along its heading, so the damping (against the velocity) turns
    /// the force away from the heading as the robot speeds up, as strongly
    /// as the pull near the well.
    pub fn sides(
        &mut self,
        pull: [f64; 2],
        damping: [f64; 2],
        heading: f64,
        yaw_rate: f64,
        dt: f64,
    ) -> (f64, f64) {
        let mag = pull[0].hypot(pull[1]);
        if mag < 1e-12 {
            self.trace = SteerTrace::default();
            return (0.0, 0.0);
        }
        let t = (self.torque_per_force * mag).min(self.max_torque);
        let ahead = wrap_angle(pull[1].atan2(pull[0]) - heading);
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
        // Whether reversing or not, the error closes at minus the yaw rate.
        let p = self.pid.step_with_rate(err, -yaw_rate, dt).clamp(-1.0, 1.0);
        self.trace = SteerTrace {
            bearing_error: err,
            steer: p,
        };
        let yaw = p * t;
        // Force along the driving direction: |F| cos(err) for the pull alone
        // (the paper's (1 -+ p) T near zero error, a turn on the spot for a
        // force abeam), less the damping; it gives way to the yaw share where
        // the two together would pass a side's limit.
        let (s, c) = heading.sin_cos();
        let along = dir * ((pull[0] + damping[0]) * c + (pull[1] + damping[1]) * s);
        let room = self.max_torque - yaw.abs();
        let drive = dir * (self.torque_per_force * along).clamp(-room, room);
        (drive - yaw, drive + yaw)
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
            trace: SteerTrace::default(),
        };
        // Heading +x, force towards +y: bearing error +90 deg -> p = 1 (saturated).
        // Abeam: no driving part left, a pure turn (right forwards, left back).
        let (l, r) = s.sides([0.0, 10.0], [0.0; 2], 0.0, 0.0, 0.01);
        assert!(
            (r - 0.5).abs() < 1e-12 && (l + 0.5).abs() < 1e-12,
            "{l} {r}"
        );
        // 30 deg off: driving part cos 30 T, yaw share p T (p = 0.52, kp 1).
        let a = 30f64.to_radians();
        let (l, r) = s.sides([10.0 * a.cos(), 10.0 * a.sin()], [0.0; 2], 0.0, 0.0, 0.01);
        assert!(
            (l + r - 2.0 * 0.5 * a.cos()).abs() < 1e-12 && (r - l - 2.0 * 0.5 * a).abs() < 1e-9
        );
        // Base torque capped at the adhesion limit.
        let (l, r) = s.sides([1000.0, 0.0], [0.0; 2], 0.0, 0.0, 0.01);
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
            trace: SteerTrace::default(),
        };
        let at = |a: f64| [10.0 * (a * deg).cos(), 10.0 * (a * deg).sin()];
        // Straight behind: both sides backwards, no yaw share.
        let (l, r) = s.sides(at(180.0), [0.0; 2], 0.0, 0.0, 0.01);
        assert!(s.reversing && (l + 1.0).abs() < 1e-12 && (r + 1.0).abs() < 1e-12);
        // 150 deg: backwards at cos 30, turning the rear towards it (clockwise).
        let (l, r) = s.sides(at(150.0), [0.0; 2], 0.0, 0.0, 0.01);
        assert!(s.reversing && l + r < 0.0 && l > r, "{l} {r}");
        // 95 deg is inside the band: still backwards, and swinging the rear
        // (at 180 deg) towards the force at 95 deg means turning clockwise:
        // the left side pushes more than the right.
        let (l, r) = s.sides(at(95.0), [0.0; 2], 0.0, 0.0, 0.01);
        assert!(s.reversing && l + r < 0.0 && l > r, "{l} {r}");
        // Below 80 deg: forwards again, turning left towards it.
        let (l, r) = s.sides(at(70.0), [0.0; 2], 0.0, 0.0, 0.01);
        assert!(!s.reversing && l + r > 0.0 && r > l, "{l} {r}");
        // Between 80 and 100 deg going forwards: stays forwards.
        s.sides(at(95.0), [0.0; 2], 0.0, 0.0, 0.01);
        assert!(!s.reversing);
    }

    fn steering(kd: f64) -> Steering {
        Steering {
            torque_per_force: 0.05,
            max_torque: 2.0,
            pid: Pid::new(1.0, 0.0, kd, [-1.0, 1.0]),
            reverse_angle: 100f64.to_radians(),
            reversing: false,
            trace: SteerTrace::default(),
        }
    }

    #[test]
    fn it_steers_on_the_pull_and_the_damping_only_slows_it() {
        // Pull straight ahead, damping abeam (the robot sliding sideways)
        // and behind: no yaw share, and the drive is the whole force's
        // component along the heading, 0.05 x (20 - 8) per side.
        let mut s = steering(0.0);
        let (l, r) = s.sides([20.0, 0.0], [-8.0, -15.0], 0.0, 0.0, 0.01);
        assert!((l - r).abs() < 1e-12 && (l - 0.6).abs() < 1e-12, "{l} {r}");
        // Damping above the pull ahead: a braking torque, still no turn
        // and no reversal (the pull is ahead).
        let (l, r) = s.sides([20.0, 0.0], [-30.0, 0.0], 0.0, 0.0, 0.01);
        assert!(!s.reversing && (l + 0.5).abs() < 1e-12 && (r + 0.5).abs() < 1e-12);
    }

    #[test]
    fn the_yaw_share_has_priority_over_the_drive_at_the_side_limit() {
        // A large pull 30 deg to the left: T at its 2 N m cap, p = 0.52.
        // Neither side may pass 2 N m, and the yaw share p T stays whole.
        let mut s = steering(0.0);
        let a = 30f64.to_radians();
        let (l, r) = s.sides(
            [1000.0 * a.cos(), 1000.0 * a.sin()],
            [0.0; 2],
            0.0,
            0.0,
            0.01,
        );
        assert!(l.abs() <= 2.0 + 1e-12 && r.abs() <= 2.0 + 1e-12, "{l} {r}");
        assert!((r - l - 2.0 * 2.0 * a).abs() < 1e-9, "{l} {r}");
        assert!((r - 2.0).abs() < 1e-12, "the outer side at the limit: {r}");
    }

    #[test]
    fn the_derivative_acts_on_the_yaw_rate_not_on_a_jump_of_the_bearing() {
        // The pull's direction jumps from 0 to 0.3 rad between two ticks:
        // no derivative kick (kd x 0.3 / 0.01 = 15 would saturate p).
        let mut s = steering(0.5);
        s.sides([10.0, 0.0], [0.0; 2], 0.0, 0.0, 0.01);
        let (l, r) = s.sides(
            [10.0 * 0.3f64.cos(), 10.0 * 0.3f64.sin()],
            [0.0; 2],
            0.0,
            0.0,
            0.01,
        );
        assert!((r - l - 2.0 * 0.3 * 0.5).abs() < 1e-9, "{l} {r}");
        // Turning towards it at 0.4 rad/s already: p = 0.3 - 0.5 x 0.4 = 0.1.
        let (l, r) = s.sides(
            [10.0 * 0.3f64.cos(), 10.0 * 0.3f64.sin()],
            [0.0; 2],
            0.0,
            0.4,
            0.01,
        );
        assert!((r - l - 2.0 * 0.1 * 0.5).abs() < 1e-9, "{l} {r}");
    }
}
