//! `Scenario::validate`: every field of a scenario file checked on its own
//! (what needs another file, the URDF or a library, is checked when the
//! world is built). Each part of the schema checks its own table; this file
//! holds the run-wide fields and the order of the checks (the first problem
//! found is the one reported).

use crate::input::{Check, FieldError};

use super::{DriveSpec, Scenario, ScenarioError};

impl Scenario {
    /// Check every field (as [`Scenario::parse`] does); for scenarios
    /// changed in code after loading (a sweep's moved starts, say).
    pub fn validate(&self) -> Result<(), ScenarioError> {
        let c = Check::new(&self.file);
        self.check_run(&c)?;
        c.ensure(!self.robot.is_empty(), "robot", || {
            "at least one [[robot]]".into()
        })?;
        for (k, r) in self.robot.iter().enumerate() {
            r.check(&c, k, &self.robot[..k])?;
        }
        for (k, o) in self.obstacle.iter().enumerate() {
            o.check(&c, k)?;
        }
        if let Some(f) = &self.formation {
            f.check(&c, self)?;
        }
        self.check_sensors(&c)?;
        if let Some(e) = &self.estimator {
            e.check(&c, &self.sensors)?;
        }
        let band = self.metrics.settle_band;
        c.positive("metrics.settle_band", band, "distance, m")?;
        for (k, r) in self.robot.iter().enumerate() {
            c.ensure(
                !(matches!(r.drive, DriveSpec::Formation {}) && self.formation.is_none()),
                format!("robot[{k}].drive"),
                || "a [formation] table for mode = \"formation\"".into(),
            )?;
        }
        for (k, d) in self.disturbance.iter().enumerate() {
            d.check(&c, k, &self.robot)?;
        }
        for (k, r) in self.surface.region.iter().enumerate() {
            if let Some(p) = r.shape.problem() {
                return Err(c.err(format!("surface.region[{k}]"), p).into());
            }
        }
        Ok(())
    }

    /// Duration, step, rates, solver and monitor.
    fn check_run(&self, c: &Check) -> Result<(), FieldError> {
        // The name becomes a folder (out/NAME, out/rerun/NAME) and a golden's
        // file name, so it must be one safe path component.
        if let Err(e) = crate::contain::component(&self.name) {
            return Err(c.err(
                "name",
                format!(
                    "a name that can be a folder name (no `/`, `..` or control characters): {e}"
                ),
            ));
        }
        let d = c.finite("duration", self.duration)?;
        c.ensure(d > 0.0, "duration", || {
            format!("a positive duration in s, got {d}")
        })?;
        let dt = c.finite("dt", self.dt)?;
        c.in_range("dt", dt, 1e-5..=0.01, "a physics step in [1e-5, 0.01] s")?;
        self.monitor.check(c)?;
        self.deformation.check(c)?;
        let n = self.solver_iterations;
        c.ensure((1..=64).contains(&n), "solver_iterations", || {
            format!("1..=64, got {n}")
        })?;
        let mu = c.finite("contact_friction", self.contact_friction)?;
        c.in_range(
            "contact_friction",
            mu,
            0.0..=2.0,
            "a friction coefficient in [0, 2]",
        )?;
        let rate = c.finite("record.rate_hz", self.record.rate_hz)?;
        c.ensure(rate > 0.0 && rate <= 1.0 / dt, "record.rate_hz", || {
            format!("a rate in (0, {}] Hz, got {rate}", 1.0 / dt)
        })?;
        for (field, rate) in [
            ("control_rate_hz", self.control_rate_hz),
            ("record.rate_hz", self.record.rate_hz),
        ] {
            let ticks = 1.0 / (c.finite(field, rate)? * dt);
            let divides = ticks >= 1.0 - 1e-9 && (ticks - ticks.round()).abs() < 1e-6;
            c.ensure(rate > 0.0 && divides, field, || {
                format!(
                    "a rate that divides the physics rate {} Hz, got {rate}",
                    1.0 / dt
                )
            })?;
        }
        Ok(())
    }

    /// The sensor models and their rate.
    fn check_sensors(&self, c: &Check) -> Result<(), FieldError> {
        if let Some((field, expected)) = self.sensors.problem() {
            return Err(c.err(format!("sensors.{field}"), expected));
        }
        let ticks = 1.0 / (self.sensors.rate_hz * self.dt);
        c.ensure(
            !((ticks - ticks.round()).abs() > 1e-6 || ticks.round() < 1.0),
            "sensors.rate_hz",
            || {
                format!(
                    "a divisor of the physics rate {} Hz, got {}",
                    1.0 / self.dt,
                    self.sensors.rate_hz
                )
            },
        )
    }
}
