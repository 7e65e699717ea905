//! A run's history in memory, sampled at the record ticks and thinned as
//! the run grows: what the plots are drawn from. It holds at most a fixed
//! number of samples (so memory does not grow with run length); the
//! metrics that need every sample stream them instead
//! ([`super::FormationTracker`], [`super::EstimationTracker`]).

use super::BodyState;
use crate::estimate::PlanarSample;
use crate::sim::World;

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
    /// Empty history for a world's robots, thinned to stay within
    /// [`ROBOT_SAMPLE_LIMIT`].
    pub fn new(w: &World) -> Self {
        let n = w.robot_count().max(1);
        Self {
            t: Vec::new(),
            robots: w
                .model
                .robots
                .iter()
                .map(|r| RobotHistory {
                    name: r.name.clone(),
                    has_pivot: !r.desc.pivots.is_empty(),
                    wheels: r
                        .desc
                        .wheels
                        .iter()
                        .map(|wd| WheelHistory {
                            name: wd.link.clone(),
                            ..Default::default()
                        })
                        .collect(),
                    ..Default::default()
                })
                .collect(),
            stride: 1,
            // Even, so that the kept samples stay on the doubled stride.
            capacity: (ROBOT_SAMPLE_LIMIT / n).clamp(MIN_SAMPLES, MAX_SAMPLES) & !1,
            calls: 0,
        }
    }

    /// Empty history for a world's robots that keeps every sample (memory
    /// grows with the run: for tests and short studies).
    pub fn unbounded(w: &World) -> Self {
        Self {
            capacity: 0,
            ..Self::new(w)
        }
    }

    /// Offer the world's current state: kept every `stride`-th call; when
    /// the history is full, every other sample is dropped and the stride
    /// doubles, so the kept samples stay evenly spaced in time.
    pub fn record(&mut self, w: &World) {
        let call = self.calls;
        self.calls += 1;
        if !call.is_multiple_of(self.stride.max(1)) {
            return;
        }
        let now = w.time();
        self.t.push(now);
        for (k, h) in self.robots.iter_mut().enumerate() {
            let b = BodyState::of(w, k);
            h.x.push(b.position[0]);
            h.y.push(b.position[1]);
            h.speed.push(b.speed);
            h.yaw_rate.push(b.yaw_rate);
            h.pivot.push(b.pivot.first().copied().unwrap_or(0.0));
            if let Some(pair) = w.estimate_pair(k) {
                h.estimate.push(pair);
                h.estimate_t.push(now);
            }
            for (wh, ws) in h.wheels.iter_mut().zip(&w.state.robots[k].wheels) {
                wh.slip.push(ws.out.slip);
                wh.fx.push(ws.out.fx);
                wh.fz.push(ws.out.fz);
                wh.omega.push(ws.out.omega);
            }
        }
        if self.capacity > 0 && self.t.len() >= self.capacity {
            self.thin();
        }
    }

    /// Drop every other sample and double the stride.
    fn thin(&mut self) {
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
