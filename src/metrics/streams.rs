//! Everything a run measures at its record ticks, in one place: the
//! bounded history for the plots and the streamed formation and estimation
//! scores for `summary.json`. Memory does not grow with run length.

use super::{EstimationSummary, EstimationTracker, FormationMetrics, FormationTracker, History};
use crate::scenario::{DriveSpec, Scenario};
use crate::sim::World;

/// The record-tick measurements of one run.
#[derive(Clone, Debug)]
pub struct RunMetrics {
    /// What the plots are drawn from (thinned as the run grows).
    pub history: History,
    formation: Option<FormationTracker>,
    /// Per world robot with an estimator: its scores and whether any
    /// sample had an estimate.
    estimation: Vec<Option<(EstimationTracker, bool)>>,
    xy: Vec<[f64; 2]>,
    speed: Vec<f64>,
}

impl RunMetrics {
    /// Measure scenario `s`'s run in world `w`.
    pub fn new(s: &Scenario, w: &World) -> Self {
        let names: Vec<String> = w.robots.iter().map(|r| r.name.clone()).collect();
        let formation = s.formation.as_ref().map(|f| {
            let team: Vec<usize> = (0..s.robot.len())
                .filter(|&k| matches!(s.robot[k].drive, DriveSpec::Formation {}))
                .collect();
            FormationTracker::new(f, &s.metrics, &team, &names)
        });
        let estimation = w
            .robots
            .iter()
            .map(|r| {
                r.estimator
                    .as_ref()
                    .map(|_| (EstimationTracker::new(&r.name), false))
            })
            .collect();
        Self {
            history: History::new(w),
            formation,
            estimation,
            xy: vec![[0.0; 2]; w.robots.len()],
            speed: vec![0.0; w.robots.len()],
        }
    }

    /// Take the world's current state as a record sample.
    pub fn record(&mut self, w: &World) {
        self.history.record(w);
        if let Some(f) = &mut self.formation {
            for k in 0..w.robots.len() {
                let p = w.root_pose(k).0;
                self.xy[k] = [p.x, p.y];
                self.speed[k] = w.robot_velocity(k).truncate().length();
            }
            f.sample(w.time(), &self.xy, &self.speed);
        }
        for (k, e) in self.estimation.iter_mut().enumerate() {
            if let (Some((tracker, seen)), Some((truth, est))) = (e, w.estimate_pair(k)) {
                tracker.sample(&truth, &est);
                *seen = true;
            }
        }
    }

    /// The formation scores (with a `[formation]` table).
    pub fn formation(&self) -> Option<FormationMetrics> {
        self.formation.as_ref().map(FormationTracker::finish)
    }

    /// The estimation scores of every robot whose filter gave an estimate.
    pub fn estimation(&self) -> Vec<EstimationSummary> {
        self.estimation
            .iter()
            .flatten()
            .filter(|(_, seen)| *seen)
            .map(|(t, _)| t.finish())
            .collect()
    }
}
