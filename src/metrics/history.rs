//! A run's history in memory, sampled at the record ticks and thinned as
//! the run grows: what the plots are drawn from. It holds at most a fixed
//! number of samples (so memory does not grow with run length); the
//! metrics that need every sample stream them instead
//! ([`super::FormationTracker`], [`super::EstimationTracker`]).

use crate::estimate::PlanarSample;

/// Robot-samples a history keeps at most over all its robots before it
/// thins itself (100-400 B each, the most with an estimator: at most ~50
/// MB); at least [`MIN_SAMPLES`] per robot are kept, and at most
/// [`MAX_SAMPLES`].
pub const ROBOT_SAMPLE_LIMIT: usize = 1 << 17;
/// Samples per robot kept at least, however many robots.
pub const MIN_SAMPLES: usize = 1024;
/// Samples per robot kept at most: a run of up to 41 s at the default 100
/// Hz is kept whole, a longer one at 2048-4096 evenly spaced samples (more
/// than a plot's width in pixels). Small enough that a one-minute run has
/// already reached its peak memory, so a day's run needs no more.
pub const MAX_SAMPLES: usize = 1 << 12;

/// One wheel's recorded series.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct WheelHistory {
    /// Link name.
    pub name: String,
    /// Slip ratio (-).
    pub slip: Vec<f64>,
    /// Longitudinal force, N.
    pub fx: Vec<f64>,
    /// Normal load, N.
    pub fz: Vec<f64>,
    /// Wheel speed, rad/s.
    pub omega: Vec<f64>,
}

/// One robot's recorded series.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct RobotHistory {
    /// Robot name.
    pub name: String,
    /// Root x, m.
    pub x: Vec<f64>,
    /// Root y, m.
    pub y: Vec<f64>,
    /// Ground speed, m/s.
    pub speed: Vec<f64>,
    /// Yaw rate, rad/s.
    pub yaw_rate: Vec<f64>,
    /// First pivot angle (0 without a pivot), rad.
    pub pivot: Vec<f64>,
    /// Whether the robot has a pivot (a 2WD robot has none).
    pub has_pivot: bool,
    /// Wheels.
    pub wheels: Vec<WheelHistory>,
    /// With an estimator: (truth, estimate) of the filtered quantities per
    /// sample at which the filter had an estimate.
    pub estimate: Vec<(PlanarSample, PlanarSample)>,
    /// Times of the `estimate` samples, s.
    pub estimate_t: Vec<f64>,
}

/// All robots' series on a shared time base.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct History {
    /// Sample times, s.
    pub t: Vec<f64>,
    /// Robots.
    pub robots: Vec<RobotHistory>,
    /// Record ticks between kept samples (1 until the history first thins).
    pub stride: usize,
    /// Samples kept at most before thinning (0: no limit).
    pub capacity: usize,
    /// Samples offered to [`History::record`] so far (kept or not).
    pub calls: usize,
}

/// Keep the even-indexed elements.
fn halve<T>(v: &mut Vec<T>) {
    let mut i = 0;
    v.retain(|_| {
        i += 1;
        i % 2 == 1
    });
}

impl History {
    /// Drop every other sample and double the stride.
    pub(crate) fn thin(&mut self) {
        halve(&mut self.t);
        for h in &mut self.robots {
            for v in [
                &mut h.x,
                &mut h.y,
                &mut h.speed,
                &mut h.yaw_rate,
                &mut h.pivot,
            ] {
                halve(v);
            }
            halve(&mut h.estimate);
            halve(&mut h.estimate_t);
            for wh in &mut h.wheels {
                for v in [&mut wh.slip, &mut wh.fx, &mut wh.fz, &mut wh.omega] {
                    halve(v);
                }
            }
        }
        self.stride *= 2;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn halve_keeps_the_even_indices() {
        let mut v: Vec<usize> = (0..7).collect();
        halve(&mut v);
        assert_eq!(v, [0, 2, 4, 6]);
    }
}
