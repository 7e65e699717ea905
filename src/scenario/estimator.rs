//! `[estimator]`: the constant-gain extended Kalman-Bucy filter on every
//! robot, its calibration maneuver and its odometry aid.

use std::path::PathBuf;

use serde::Deserialize;

use super::DriveSpec;
pub use crate::estimate::OdometrySpec;
use crate::input::{Check, FieldError};

/// The calibration maneuver a gain is computed on.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct CalibrationSpec {
    /// Drive of every robot during calibration (e.g. constant torque).
    pub drive: DriveSpec,
    /// Length, s.
    pub duration: f64,
}

/// The `[estimator]` table: the constant-gain EKBF on every robot.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct EstimatorSpec {
    /// Force states: "hard" or "deformable".
    pub formulation: crate::estimate::Formulation,
    /// Random-walk order, 1 or 2.
    pub order: usize,
    /// Gain file, relative to the scenario (written by `terrasim gain`).
    pub gain: PathBuf,
    /// Process-noise densities of u, v, r and each wheel speed
    /// [(m/s)^2/s, (m/s)^2/s, (rad/s)^2/s, (rad/s)^2/s].
    pub q_motion: [f64; 4],
    /// Density of each force state's random walk, N^2/s (first order) or
    /// N^2/s^3 (second order).
    pub q_force: f64,
    /// Density of each resistive-torque state (deformable), (N m)^2/s or /s^3.
    #[serde(default)]
    pub q_torque: f64,
    /// Relative gain change per GPS period that counts as converged.
    pub tolerance: f64,
    /// The maneuver the gain is computed on.
    pub calibration: CalibrationSpec,
    /// Slip set-point a controller fed with estimates uses until the online
    /// force-slip characteristic shows a peak (-).
    #[serde(default)]
    pub fallback_set_point: Option<f64>,
    /// Slip bin width of the online force-slip characteristic (default 0.02).
    #[serde(default = "default_bin")]
    pub characteristic_bin: f64,
    /// Samples a bin needs before it counts (default 20: 0.2 s at 100 Hz).
    #[serde(default = "default_bin_samples")]
    pub characteristic_samples: usize,
    /// Half-width in slip of the parabola fitted round the characteristic's
    /// largest bin to place the peak (default 0.1: five 0.02 bins a side).
    #[serde(default = "default_span")]
    pub characteristic_span: f64,
    /// Weight of a GPS fix in the dead-reckoned position (default 0.3).
    #[serde(default = "default_gps_blend")]
    pub gps_blend: f64,
    /// Second order: density of each force's own random walk as a fraction
    /// of its rate's (default 1e-3: small, so the forces move through their
    /// rates, but not zero, which leaves the covariance ill-conditioned).
    #[serde(default = "default_level_fraction")]
    pub q_level_fraction: f64,
    /// Starting variances of the gain calibration [motion states (m/s)^2 or
    /// (rad/s)^2, force states N^2 or (N m)^2] (default [1, 100]: the start
    /// speed is known to ~1 m/s, the forces to ~10 N).
    #[serde(default = "default_initial_variance")]
    pub initial_variance: [f64; 2],
    /// Odometry-aided forward speed (absent: the paper's filter alone).
    #[serde(default)]
    pub odometry: Option<OdometrySpec>,
}

fn default_span() -> f64 {
    0.1
}

fn default_level_fraction() -> f64 {
    1e-3
}

fn default_initial_variance() -> [f64; 2] {
    [1.0, 100.0]
}

fn default_bin() -> f64 {
    0.02
}

fn default_bin_samples() -> usize {
    20
}

fn default_gps_blend() -> f64 {
    0.3
}

impl EstimatorSpec {
    /// Check the `[estimator]` table (its gain file is checked against the
    /// robot's filter model when the world is built).
    pub(super) fn check(
        &self,
        c: &Check,
        sensors: &crate::sensors::SensorSpec,
    ) -> Result<(), FieldError> {
        c.ensure(
            self.order == 1 || self.order == 2,
            "estimator.order",
            || format!("1 or 2, got {}", self.order),
        )?;
        for (i, v) in self.q_motion.iter().enumerate() {
            c.non_negative(&format!("estimator.q_motion[{i}]"), *v, "density")?;
        }
        for (name, v) in [
            ("q_force", self.q_force),
            ("q_torque", self.q_torque),
            ("tolerance", self.tolerance),
            ("calibration.duration", self.calibration.duration),
            ("characteristic_span", self.characteristic_span),
            ("q_level_fraction", self.q_level_fraction),
            ("initial_variance[0]", self.initial_variance[0]),
            ("initial_variance[1]", self.initial_variance[1]),
        ] {
            // q_torque may be 0 (no torque states); every other one must be > 0.
            let ok = v.is_finite()
                && if name == "q_torque" {
                    v >= 0.0
                } else {
                    v > 0.0
                };
            c.ensure(ok, format!("estimator.{name}"), || {
                format!("a positive number, got {v}")
            })?;
        }
        let bin = self.characteristic_bin;
        c.ensure(
            bin > 0.0 && bin <= 0.25,
            "estimator.characteristic_bin",
            || format!("a slip width in (0, 0.25], got {bin}"),
        )?;
        c.ensure(
            self.characteristic_samples != 0,
            "estimator.characteristic_samples",
            || "at least 1".into(),
        )?;
        if let Some(o) = self.odometry {
            c.positive("estimator.odometry.torque", o.torque, "torque in N m")?;
            c.ensure(
                o.gain > 0.0 && o.gain <= 1.0,
                "estimator.odometry.gain",
                || format!("a fraction in (0, 1], got {}", o.gain),
            )?;
        }
        let b = self.gps_blend;
        c.ensure(b > 0.0 && b <= 1.0, "estimator.gps_blend", || {
            format!("a weight in (0, 1], got {b}")
        })?;
        c.ensure(
            !(self.formulation == crate::estimate::Formulation::Deformable && self.q_torque <= 0.0),
            "estimator.q_torque",
            || "a positive density for the deformable formulation's torque states".into(),
        )?;
        c.ensure(
            sensors.rate_hz / sensors.gps_rate_hz >= 1.0,
            "sensors.gps_rate_hz",
            || "a GPS rate <= the sensor rate".into(),
        )
    }
}
