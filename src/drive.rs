//! Drivetrain: the motor's torque-speed envelope, viscous losses and the
//! wheel-speed loop, integrated together with the wheel's spin.
//!
//! Pure maths: a wheel's spin is terrasim's own state (see `robot::desc`).

/// DC-motor torque envelope at the wheel.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Motor {
    /// Torque at zero speed on the full-voltage line, N m.
    pub stall_torque: f64,
    /// Speed where the full-voltage line reaches zero torque, rad/s.
    pub no_load_speed: f64,
    /// Current limit, N m.
    pub torque_limit: f64,
}

impl Motor {
    /// Range [min, max] of torque the motor can apply at wheel speed `omega`
    /// (rad/s): the full-voltage lines T = +-Ts (1 -+ w / w0), cut at the current limit.
    pub(crate) fn range(&self, omega: f64) -> (f64, f64) {
        let k = self.stall_torque / self.no_load_speed;
        let hi = (self.stall_torque - k * omega).min(self.torque_limit);
        let lo = (-self.stall_torque - k * omega).max(-self.torque_limit);
        (lo.min(hi), hi.max(lo))
    }
}

/// What a wheel's motor is asked to do.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum DriveCommand {
    /// Apply this torque (N m), within the motor's envelope.
    Torque(f64),
    /// Track a wheel speed (rad/s) with a PI loop, torque capped at `cap` (N m).
    Speed {
        /// Target wheel speed, rad/s.
        target: f64,
        /// Proportional gain, N m s/rad.
        kp: f64,
        /// Integral gain, N m/rad.
        ki: f64,
        /// Torque cap, N m.
        cap: f64,
    },
}

/// Spin state of one wheel.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct Spin {
    /// Spin rate relative to the carrier, rad/s.
    pub omega: f64,
    /// Spin angle (for display), rad, wrapped to (-pi, pi].
    pub angle: f64,
    /// Integral state of the speed loop, N m.
    pub integral: f64,
}

/// Result of one spin step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct SpinStep {
    /// Motor torque applied over the step, N m.
    pub torque: f64,
    /// Viscous drivetrain torque over the step (reaction on the carrier), N m.
    pub damping_torque: f64,
    /// Rolling-resistance torque over the step, N m (opposing positive
    /// spin; at rest the static reaction that held the wheel).
    pub rolling_torque: f64,
}

/// Backward-Euler spin update with a Coulomb torque of limit `limit` (N m):
/// `a` = I w0 + dt (T - T_ground) is the momentum the step would reach
/// without it, `denom` = I + dt (b + k) its implicit divisor. A wheel whose
/// step momentum stays within dt x limit ends at rest, held by a static
/// reaction; otherwise the full limit opposes the new spin. Returns the spin
/// (rad/s) and the Coulomb torque (N m). Stable and dissipative for any step,
/// and no creep: the rolling resistance holds a wheel that a small torque
/// (a gentle slope) acts on.
fn coulomb(a: f64, denom: f64, limit: f64, dt: f64) -> (f64, f64) {
    let reach = dt * limit;
    if a.abs() <= reach {
        (0.0, a / dt)
    } else {
        let t = limit.copysign(a);
        ((a - dt * t) / denom, t)
    }
}

impl Spin {
    /// Advance the spin by `dt` under a command, given the ground's
    /// resistive torque `t_ground` (N m, opposing positive spin) and the
    /// limit of the tyre's rolling resistance `rolling` (N m, a Coulomb
    /// torque against the spin, static at rest). Viscous damping `b`, the
    /// speed loop's proportional part and the rolling resistance are
    /// implicit, so the loop is stable for any gain at the physics step.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn step(
        &mut self,
        cmd: DriveCommand,
        motor: &Motor,
        inertia: f64,
        b: f64,
        t_ground: f64,
        rolling: f64,
        dt: f64,
    ) -> SpinStep {
        let (lo, hi) = motor.range(self.omega);
        let w0 = self.omega;
        let solve = |t: f64| {
            coulomb(
                inertia * w0 + dt * (t - t_ground),
                inertia + dt * b,
                rolling,
                dt,
            )
        };
        let (torque, (omega, rolling_torque)) = match cmd {
            DriveCommand::Torque(t) => {
                let t = t.clamp(lo, hi);
                (t, solve(t))
            }
            DriveCommand::Speed {
                target,
                kp,
                ki,
                cap,
            } => {
                let (w, r) = coulomb(
                    inertia * w0 + dt * (kp * target + self.integral - t_ground),
                    inertia + dt * (kp + b),
                    rolling,
                    dt,
                );
                let t = kp * (target - w) + self.integral;
                let (lo, hi) = (lo.max(-cap), hi.min(cap));
                if t < lo || t > hi {
                    let t = t.clamp(lo, hi);
                    (t, solve(t))
                } else {
                    // Anti-windup: integrate only while unsaturated.
                    self.integral += ki * (target - w) * dt;
                    (t, (w, r))
                }
            }
        };
        self.omega = omega;
        let a = self.angle + omega * dt;
        self.angle =
            (a + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU) - std::f64::consts::PI;
        SpinStep {
            torque,
            damping_torque: b * omega,
            rolling_torque,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const M: Motor = Motor {
        stall_torque: 1.946,
        no_load_speed: 155.0,
        torque_limit: 1.946,
    };

    #[test]
    fn envelope_passes_the_papers_points() {
        // The paper (docs/PAPER.md): 0.27 N m at 1275 rpm; >= 1.75 N m at low speed; > 11 m/s possible.
        let w = 1275.0 * std::f64::consts::TAU / 60.0;
        assert!((M.range(w).1 - 0.27).abs() < 0.005);
        assert!(M.range(0.0).1 >= 1.75);
        assert!(M.range(11.2 / 0.075).1 > 0.0);
    }

    #[test]
    fn free_wheel_with_damping_decays_exponentially() {
        // I w' = -b w: w(t) = w0 exp(-b t / I); backward Euler converges to it.
        let mut s = Spin {
            omega: 100.0,
            ..Default::default()
        };
        let (i, b, dt) = (0.005, 0.01, 1e-4);
        for _ in 0..10000 {
            s.step(DriveCommand::Torque(0.0), &M, i, b, 0.0, 0.0, dt);
        }
        let exact = 100.0 * (-b * 1.0 / i).exp();
        assert!(
            (s.omega - exact).abs() / exact < 0.01,
            "{} vs {exact}",
            s.omega
        );
    }

    #[test]
    fn rolling_resistance_holds_below_its_limit_and_decelerates_above() {
        let (i, dt, limit) = (0.005, 1e-3, 0.02);
        // Below the limit: a wheel at rest stays at rest, with the static
        // reaction equal to the applied torque.
        let mut s = Spin::default();
        for _ in 0..1000 {
            let st = s.step(DriveCommand::Torque(0.015), &M, i, 0.0, 0.0, limit, dt);
            assert_eq!(s.omega, 0.0);
            assert!((st.rolling_torque - 0.015).abs() < 1e-12);
        }
        // Above it: I w' = T - limit, the analytic ramp (exact for Euler).
        let mut s = Spin::default();
        for _ in 0..1000 {
            s.step(DriveCommand::Torque(0.05), &M, i, 0.0, 0.0, limit, dt);
        }
        let want = (0.05 - limit) / i * 1.0;
        assert!((s.omega - want).abs() < 1e-9, "{} vs {want}", s.omega);
        // Coasting: decelerates at limit / I, stops at w0 I / limit and stays.
        let mut s = Spin {
            omega: 4.0,
            ..Default::default()
        };
        let stop = 4.0 * i / limit;
        let mut t = 0.0;
        while t < stop - 2.0 * dt {
            s.step(DriveCommand::Torque(0.0), &M, i, 0.0, 0.0, limit, dt);
            t += dt;
            assert!(s.omega > 0.0);
        }
        for _ in 0..1000 {
            s.step(DriveCommand::Torque(0.0), &M, i, 0.0, 0.0, limit, dt);
        }
        assert_eq!(s.omega, 0.0);
    }

    #[test]
    fn speed_loop_is_stable_for_a_stiff_gain_at_1ms() {
        // kv = 10 with Iw = 0.005 at dt = 1 ms is at the edge of explicit
        // stability (kv dt / Iw = 2, forward Euler needs < 2): the spin is
        // integrated implicitly for this reason.
        let mut s = Spin::default();
        let cmd = DriveCommand::Speed {
            target: 10.0,
            kp: 10.0,
            ki: 0.0,
            cap: 0.5,
        };
        let mut last = 0.0;
        for _ in 0..2000 {
            s.step(cmd, &M, 0.005, 0.0, 0.0, 0.0, 1e-3);
            assert!(s.omega <= 10.0 + 1e-9, "overshoot {}", s.omega);
            assert!(s.omega >= last - 1e-12);
            last = s.omega;
        }
        assert!((s.omega - 10.0).abs() < 1e-6);
    }
}
