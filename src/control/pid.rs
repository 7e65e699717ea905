//! A PID controller with output limits and anti-windup (the integral is
//! frozen while the output saturates in the direction of the error).

/// PID gains, limits and state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pid {
    /// Proportional gain.
    pub kp: f64,
    /// Integral gain (per second).
    pub ki: f64,
    /// Derivative gain (seconds).
    pub kd: f64,
    /// Output limits [min, max].
    pub limits: [f64; 2],
    /// Integral term (already multiplied by ki).
    pub integral: f64,
    last_error: Option<f64>,
}

impl Pid {
    /// A fresh controller.
    pub fn new(kp: f64, ki: f64, kd: f64, limits: [f64; 2]) -> Self {
        Self {
            kp,
            ki,
            kd,
            limits,
            integral: 0.0,
            last_error: None,
        }
    }

    /// Start so that the next output for `error` equals `output` (bumpless transfer).
    pub fn preset(&mut self, output: f64, error: f64) {
        self.integral = output - self.kp * error;
        self.last_error = Some(error);
    }

    /// Forget the integral and the last error (a fresh start).
    pub fn reset(&mut self) {
        self.integral = 0.0;
        self.last_error = None;
    }

    /// One step with `error` over `dt` (s); returns the limited output. The
    /// derivative is the error's own difference quotient.
    pub fn step(&mut self, error: f64, dt: f64) -> f64 {
        let d = match self.last_error {
            Some(e) if dt > 0.0 => (error - e) / dt,
            _ => 0.0,
        };
        self.step_with_rate(error, d, dt)
    }

    /// One step with `error` and its rate `error_rate` (per s) supplied by
    /// the caller, e.g. minus a gyro's yaw rate for a heading error:
    /// derivative on measurement, so a jump of the target does not kick the
    /// output. Returns the limited output.
    pub fn step_with_rate(&mut self, error: f64, error_rate: f64, dt: f64) -> f64 {
        self.last_error = Some(error);
        let trial = self.integral + self.ki * error * dt;
        let raw = self.kp * error + trial + self.kd * error_rate;
        let [lo, hi] = self.limits;
        // Anti-windup: integrate only if that does not push further into saturation.
        if !((raw > hi && error > 0.0) || (raw < lo && error < 0.0)) {
            self.integral = trial;
        }
        (self.kp * error + self.integral + self.kd * error_rate).clamp(lo, hi)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn integral_does_not_wind_up_while_saturated() {
        let mut p = Pid::new(1.0, 10.0, 0.0, [-1.0, 1.0]);
        for _ in 0..1000 {
            assert_eq!(p.step(5.0, 0.01), 1.0);
        }
        // Wound up, the integral would be 500; frozen, it is below the limit.
        assert!(p.integral <= 1.0, "{}", p.integral);
        // So the output leaves saturation as soon as the error reverses.
        assert!(p.step(-0.5, 0.01) < 1.0);
    }

    #[test]
    fn preset_gives_a_bumpless_first_output() {
        let mut p = Pid::new(2.0, 5.0, 0.0, [-10.0, 10.0]);
        p.preset(3.0, 0.4);
        let out = p.step(0.4, 0.0);
        assert!((out - 3.0).abs() < 1e-12, "{out}");
    }
}
