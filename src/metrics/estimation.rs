//! How well a robot's estimator did over a run: RMS errors of its estimates
//! against the simulation's truth, accumulated sample by sample.

use serde::Serialize;

use crate::estimate::PlanarSample;

/// Below this ground speed (m/s) slip is undefined: such samples are left
/// out of the scores.
const MIN_SPEED: f64 = 0.5;

/// How well one robot's filter did over a run (record samples where the
/// robot moved faster than 0.5 m/s, below which slip is undefined).
#[derive(Clone, Debug, Default, Serialize, PartialEq)]
pub struct EstimationSummary {
    /// Robot name.
    pub name: String,
    /// Samples used.
    pub samples: usize,
    /// RMS error of the forward speed, m/s.
    pub u_rms: f64,
    /// RMS error of the yaw rate, rad/s.
    pub r_rms: f64,
    /// RMS error of the slip ratio over all model wheels (-).
    pub slip_rms: f64,
    /// RMS error of the per-wheel force states (N, or N m on soil).
    pub force_rms: f64,
}

impl EstimationSummary {
    /// Scores of a robot's recorded (truth, estimate) pairs.
    pub fn of(name: &str, pairs: &[(PlanarSample, PlanarSample)]) -> Self {
        let mut t = EstimationTracker::new(name);
        for (truth, est) in pairs {
            t.sample(truth, est);
        }
        t.finish()
    }
}

/// A sum of squares and its count.
#[derive(Clone, Copy, Debug, Default)]
struct SquareSum {
    sum: f64,
    n: usize,
}

impl SquareSum {
    fn add(&mut self, x: f64) {
        self.sum += x * x;
        self.n += 1;
    }

    fn rms(self) -> f64 {
        if self.n == 0 {
            0.0
        } else {
            (self.sum / self.n as f64).sqrt()
        }
    }
}

/// One robot's [`EstimationSummary`], accumulated a sample at a time (the
/// same sums in the same order as over a stored history, so the figures
/// are identical; memory does not grow with the run).
#[derive(Clone, Debug)]
pub struct EstimationTracker {
    name: String,
    samples: usize,
    u: SquareSum,
    r: SquareSum,
    slip: SquareSum,
    force: SquareSum,
}

impl EstimationTracker {
    /// Start scoring robot `name`.
    pub fn new(name: &str) -> Self {
        Self {
            name: name.to_string(),
            samples: 0,
            u: SquareSum::default(),
            r: SquareSum::default(),
            slip: SquareSum::default(),
            force: SquareSum::default(),
        }
    }

    /// Take one (truth, estimate) pair.
    pub fn sample(&mut self, truth: &PlanarSample, est: &PlanarSample) {
        // A NaN speed counts as too slow.
        let moving = truth.u.hypot(truth.v) > MIN_SPEED;
        if !moving {
            return;
        }
        self.samples += 1;
        self.u.add(est.u - truth.u);
        self.r.add(est.r - truth.r);
        for (a, b) in truth.slip.iter().zip(&est.slip) {
            self.slip.add(b - a);
        }
        for (a, b) in truth.force.iter().zip(&est.force) {
            self.force.add(b - a);
        }
    }

    /// The scores so far.
    pub fn finish(&self) -> EstimationSummary {
        EstimationSummary {
            name: self.name.clone(),
            samples: self.samples,
            u_rms: self.u.rms(),
            r_rms: self.r.rms(),
            slip_rms: self.slip.rms(),
            force_rms: self.force.rms(),
        }
    }
}
