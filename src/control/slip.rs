//! Per-wheel slip set-point control: while the commanded torque exceeds what
//! the ground can transmit, a PID on (set-point - slip), started bumplessly
//! from the torque at switch-over, caps the wheel's torque; it lets go when
//! the command falls below the PID's torque. Braking is the mirror image
//! (negative torque, negative slip): the controller works on magnitudes in
//! the direction of the command it engaged on.

use super::Pid;

/// One wheel's slip controller.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SlipController {
    /// Slip set-point (just below the force peak of the surface), -.
    pub set_point: f64,
    /// PID from slip error to torque.
    pub pid: Pid,
    /// Whether the wheel is in slip mode.
    pub active: bool,
    /// Direction of the command slip mode engaged on (+1 driving, -1 braking).
    pub direction: f64,
}

impl SlipController {
    /// Torque to apply for a commanded torque `t_cmd` (N m), the wheel's
    /// `slip`, and the torque the ground can transmit at its load `t_max`.
    /// `t_max` is a magnitude and applies in both directions.
    pub fn torque(&mut self, t_cmd: f64, slip: f64, t_max: f64, dt: f64) -> f64 {
        if !self.active {
            if t_cmd.abs() <= t_max {
                return t_cmd;
            }
            self.active = true;
            self.direction = t_cmd.signum();
            self.pid
                .preset(t_cmd.abs(), self.set_point - self.direction * slip);
        }
        let (dir, cmd) = (self.direction, self.direction * t_cmd);
        let t_pid = self.pid.step(self.set_point - dir * slip, dt);
        if cmd < t_pid {
            self.active = false;
            return t_cmd;
        }
        dir * t_pid
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tyre::{Burckhardt, TyreContact, TyreModel};

    #[test]
    fn holds_a_quarter_car_wheel_at_its_set_point_under_excess_torque() {
        // One wheel (Iw 0.005, r 0.075) on a 2.5 kg quarter of the robot,
        // robot_dry-like Burckhardt law, commanded 1.5 N m (above the ~1.0 N m
        // the ground transmits): open loop the slip runs to ~0.27; with the
        // controller it must settle at the set-point 0.15 (within 0.01).
        let tyre = Burckhardt {
            c1: 0.6,
            c2: 12.0,
            c3: 0.1,
        };
        let (iw, r, m, fz) = (0.005, 0.075, 2.5, 24.5);
        let set = 0.15;
        let run = |control: bool, torque: f64, v0: f64, m: f64| {
            let mut c = SlipController {
                set_point: set,
                pid: Pid::new(2.0, 40.0, 0.0, [0.0, 2.0]),
                active: false,
                direction: 1.0,
            };
            let (mut v, mut w) = (v0, v0 / r);
            let dt = 1e-4;
            let mut slip = 0.0;
            let mut engaged = false;
            for k in 0..40_000 {
                slip = ((w * r - v) / (w * r).abs().max(v.abs()).max(1e-3)).clamp(-1.0, 1.0);
                let fx = tyre
                    .forces(&TyreContact {
                        slip,
                        normal_load: fz,
                        radius: r,
                        ..Default::default()
                    })
                    .fx;
                let t_max = tyre.peak().unwrap().1 * fz * r;
                // Control ticks every 10 ms, and every step while in slip mode.
                let t = if control && (k % 100 == 0 || c.active) {
                    c.torque(torque, slip, t_max, dt)
                } else {
                    torque
                };
                engaged |= c.active;
                w += dt * (t - fx * r) / iw;
                v += dt * fx / m;
            }
            (slip, engaged)
        };
        let (open, _) = run(false, 1.5, 1.0, m);
        assert!(open > 0.2, "open loop slip {open}");
        let (slip, engaged) = run(true, 1.5, 1.0, m);
        assert!(engaged, "slip mode engaged");
        assert!((slip - set).abs() < 0.01, "slip {slip} vs set-point {set}");
        // Braking with -1.5 N m (a heavy carriage, so the speed holds over
        // the run): open loop the wheel skids past the peak; slip control
        // holds the mirrored set-point -0.15.
        let (open, _) = run(false, -1.5, 5.0, 250.0);
        assert!(open < -0.2, "open loop braking slip {open}");
        let (slip, engaged) = run(true, -1.5, 5.0, 250.0);
        assert!(engaged, "slip mode engaged braking");
        assert!((slip + set).abs() < 0.01, "braking slip {slip} vs -{set}");
    }
}
