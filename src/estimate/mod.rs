//! The constant-gain extended Kalman-Bucy filter of the paper (eqs. 16-17):
//! prediction integrates the nonlinear planar model with the tyre forces as
//! random-walk states; correction adds a constant gain times the innovation.
//! The gain comes from `gain::compute` along a calibration maneuver and is
//! stored in a gain file ([`GainFile`]) that scenarios reference.

pub(crate) mod characteristic;
pub(crate) mod gain;
pub(crate) mod model;
pub(crate) mod robot;

use std::path::{Path, PathBuf};

use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};

pub(crate) use characteristic::Characteristic;
pub(crate) use gain::Noise;
pub(crate) use model::{Formulation, Model, PlanarParams};
pub use robot::OdometrySpec;
pub(crate) use robot::{PlanarSample, RobotEstimator};

use crate::sensors::Measurement;

/// The measurement vector [r, wheel speeds (of the model's wheels), ax, ay
/// (, V on GPS samples)] of a sensor sample; `wheels` picks the model's
/// wheels out of the robot's. V is the GPS velocity vector (speed and
/// course) projected on `heading` (rad): the forward speed u, negative
/// when the course points behind.
pub(crate) fn measurement_vector(m: &Measurement, wheels: &[usize], heading: f64) -> DVector<f64> {
    let mut z = vec![m.yaw_rate];
    z.extend(wheels.iter().map(|&k| m.wheel_speed[k]));
    z.extend(m.accel);
    if let Some(g) = m.gps {
        // The velocity vector projected on the (dead-reckoned) heading.
        z.push(g.speed * (g.course - heading).cos());
    }
    DVector::from_vec(z)
}

/// A gain file: the schedule and what it was computed for.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub(crate) struct GainFile {
    /// Formulation.
    pub formulation: Formulation,
    /// Random-walk order.
    pub order: usize,
    /// Filter step, s.
    pub dt: f64,
    /// Samples per GPS fix.
    pub gps_every: usize,
    /// State names, in order.
    pub states: Vec<String>,
    /// The maneuver it was computed on (scenario and drive).
    pub maneuver: String,
    /// Process noise densities, per state.
    pub q: Vec<f64>,
    /// Measurement variances [r, wheels..., ax, ay, V].
    pub r: Vec<f64>,
    /// Largest relative change of the gains over the last GPS period.
    pub final_change: f64,
    /// Whether the change fell below the tolerance.
    pub converged: bool,
    /// Tolerance used.
    pub tolerance: f64,
    /// Samples processed.
    pub samples: usize,
    /// Gains per GPS phase, each as rows (n x m).
    pub gains: Vec<Vec<Vec<f64>>>,
}

/// A gain file that cannot be used.
#[derive(Debug, thiserror::Error)]
pub enum GainError {
    /// Missing or unreadable.
    #[error("{file}: cannot read gain file: {reason} (make it with `terrasim gain SCENARIO`)")]
    Io {
        /// File.
        file: PathBuf,
        /// Cause.
        reason: String,
    },
    /// Not a gain file.
    #[error("{file}: not a gain file: {message}")]
    Parse {
        /// File.
        file: PathBuf,
        /// Parser message.
        message: String,
    },
    /// Made for another filter.
    #[error("{file}: field `{field}`: expected {expected} (the scenario's [estimator]), got {got}")]
    Mismatch {
        /// File.
        file: PathBuf,
        /// Field.
        field: String,
        /// What the scenario needs.
        expected: String,
        /// What the file has.
        got: String,
    },
}

impl GainFile {
    /// Read a gain file and check it fits `model` at step `dt` with a GPS
    /// fix every `gps_every` samples.
    pub(crate) fn load(
        path: &Path,
        model: &Model,
        dt: f64,
        gps_every: usize,
    ) -> Result<Self, GainError> {
        let text = crate::input::read_text(path, "gain file").map_err(|e| GainError::Io {
            file: path.to_path_buf(),
            reason: e.reason(),
        })?;
        let g: GainFile = serde_json::from_str(&text).map_err(|e| GainError::Parse {
            file: path.to_path_buf(),
            message: e.to_string(),
        })?;
        let bad = |field: &str, expected: String, got: String| GainError::Mismatch {
            file: path.to_path_buf(),
            field: field.into(),
            expected,
            got,
        };
        if g.formulation != model.formulation {
            return Err(bad(
                "formulation",
                format!("{:?}", model.formulation),
                format!("{:?}", g.formulation),
            ));
        }
        if g.order != model.order {
            return Err(bad("order", model.order.to_string(), g.order.to_string()));
        }
        if g.states != model.state_names() {
            return Err(bad(
                "states",
                format!("{} states {:?}", model.n(), model.state_names()),
                format!("{} states {:?}", g.states.len(), g.states),
            ));
        }
        if (g.dt - dt).abs() > 1e-12 || g.gps_every != gps_every {
            return Err(bad(
                "dt",
                format!("dt {dt} s with GPS every {gps_every} samples"),
                format!("dt {} s with GPS every {}", g.dt, g.gps_every),
            ));
        }
        if g.gains.len() != gps_every {
            return Err(bad(
                "gains",
                format!("{gps_every} gains (one per GPS phase)"),
                g.gains.len().to_string(),
            ));
        }
        for (j, k) in g.gains.iter().enumerate() {
            let m = model.m(j == 0);
            if k.len() != model.n() || k.iter().any(|row| row.len() != m) {
                return Err(bad(
                    &format!("gains[{j}]"),
                    format!("{} x {m}", model.n()),
                    format!("{} rows of {:?}", k.len(), k.first().map(|r| r.len())),
                ));
            }
        }
        Ok(g)
    }

    /// The gains as matrices.
    pub(crate) fn matrices(&self) -> Vec<DMatrix<f64>> {
        self.gains
            .iter()
            .map(|k| {
                let (n, m) = (k.len(), k.first().map_or(0, |r| r.len()));
                DMatrix::from_fn(n, m, |i, j| k[i][j])
            })
            .collect()
    }

    /// Rows of a matrix, for writing.
    pub(crate) fn rows(k: &DMatrix<f64>) -> Vec<Vec<f64>> {
        (0..k.nrows())
            .map(|i| (0..k.ncols()).map(|j| k[(i, j)]).collect())
            .collect()
    }
}

/// The running filter of one robot.
#[derive(Clone, Debug)]
pub(crate) struct Ekbf {
    /// Model.
    pub model: Model,
    /// Gains per GPS phase.
    pub gains: Vec<DMatrix<f64>>,
    /// Current estimate.
    pub x: DVector<f64>,
    /// Step, s.
    pub dt: f64,
    samples_since_gps: usize,
}

impl Ekbf {
    /// A filter starting from `x0`.
    pub(crate) fn new(model: Model, gains: Vec<DMatrix<f64>>, x0: DVector<f64>, dt: f64) -> Self {
        Self {
            model,
            gains,
            x: x0,
            dt,
            samples_since_gps: 0,
        }
    }

    /// Predict over one step with wheel torques `t` (N m), then correct with
    /// the measurement vector `z` (with GPS when it has m(true) entries).
    pub(crate) fn update(&mut self, t: &[f64], z: &DVector<f64>) {
        let gps = z.len() == self.model.m(true);
        let xm = self.model.step(&self.x, t, self.dt);
        self.samples_since_gps = if gps { 0 } else { self.samples_since_gps + 1 };
        let phase = if gps {
            0
        } else {
            self.samples_since_gps.clamp(1, self.gains.len().max(2) - 1)
        };
        let k = &self.gains[phase.min(self.gains.len() - 1)];
        self.x = &xm + k * (z - self.model.h(&xm, gps));
    }

    /// Odometry aid after [`Ekbf::update`] with torques `t` (N m): if every
    /// wheel's torque and (hard ground) estimated force x R are below
    /// `torque` (N m), the wheels are rolling at a slip of a few per cent,
    /// and u moves by `gain` of its gap to the wheels' mean rim speed.
    /// (A wheel still spinning up or locked after a torque drop has a small
    /// torque but not a small force.)
    pub(crate) fn aid_with_odometry(&mut self, t: &[f64], torque: f64, gain: f64) {
        let (f0, r) = (self.model.force0(), self.model.p.radius);
        let hard = self.model.formulation == Formulation::Hard;
        let rolling = (0..t.len())
            .all(|k| t[k].abs() < torque && (!hard || self.x[f0 + k].abs() * r < torque));
        if rolling && !t.is_empty() {
            // The model wheels sit symmetrically about the centre line:
            // their mean rim speed is u whatever the yaw rate.
            let rim = (0..t.len()).map(|k| self.x[3 + k]).sum::<f64>() / t.len() as f64 * r;
            self.x[0] += gain * (rim - self.x[0]);
        }
    }
}
