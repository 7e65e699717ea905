//! A run's history in memory, sampled at the record ticks: what the plots
//! and metrics are made from.

use super::BodyState;
use crate::sim::World;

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
    /// Wheels.
    pub wheels: Vec<WheelHistory>,
    /// With an estimator: (truth, estimate) of the filtered quantities per sample.
    pub estimate: Vec<(crate::estimate::PlanarSample, crate::estimate::PlanarSample)>,
}

/// All robots' series on a shared time base.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct History {
    /// Sample times, s.
    pub t: Vec<f64>,
    /// Robots.
    pub robots: Vec<RobotHistory>,
}

impl History {
    /// Empty history for a world's robots.
    pub fn new(w: &World) -> Self {
        Self {
            t: Vec::new(),
            robots: w
                .robots
                .iter()
                .map(|r| RobotHistory {
                    name: r.name.clone(),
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
        }
    }

    /// Append the world's current state.
    pub fn record(&mut self, w: &World) {
        self.t.push(w.time());
        for (k, h) in self.robots.iter_mut().enumerate() {
            let b = BodyState::of(w, k);
            h.x.push(b.position[0]);
            h.y.push(b.position[1]);
            h.speed.push(b.speed);
            h.yaw_rate.push(b.yaw_rate);
            h.pivot.push(b.pivot.first().copied().unwrap_or(0.0));
            if let (Some(t), Some(e)) = (
                w.true_planar(k),
                w.robots[k].estimator.as_ref().and_then(|e| e.estimate()),
            ) {
                h.estimate.push((t, e));
            }
            for (wh, ws) in h.wheels.iter_mut().zip(&w.robots[k].wheels) {
                wh.slip.push(ws.out.slip);
                wh.fx.push(ws.out.fx);
                wh.fz.push(ws.out.fz);
                wh.omega.push(ws.out.omega);
            }
        }
    }
}
