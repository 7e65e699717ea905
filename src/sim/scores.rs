//! The run's scores, kept in its state: the summary's figures tick by
//! tick, and at its record ticks the streamed formation and estimation
//! scores for `summary.json`. Memory does not grow with run length.

use super::Sim;
use crate::metrics::{
    EstimationSummary, EstimationTracker, FormationMetrics, FormationTracker, RobotSummary,
    SummaryTracker,
};

/// What a run has scored so far (part of its [`super::State`], so a
/// restored run scores on from where it was).
#[derive(Clone, Debug, Default)]
pub(crate) struct Scores {
    tracker: SummaryTracker,
    formation: Option<FormationTracker>,
    /// Per robot with an estimator: its scores and whether any sample had
    /// an estimate.
    estimation: Vec<Option<(EstimationTracker, bool)>>,
    xy: Vec<[f64; 2]>,
    speed: Vec<f64>,
}

impl Scores {
    /// Scores of run `w` from where it is.
    pub(crate) fn new(w: &Sim) -> Self {
        let m = w.model();
        let names: Vec<String> = m.robot_names().map(str::to_string).collect();
        let formation = m
            .formation
            .as_ref()
            .map(|f| FormationTracker::new(f, &m.metrics, &m.team, &names));
        let estimation = w
            .state
            .robots
            .iter()
            .zip(&names)
            .map(|(r, name)| {
                r.estimator
                    .as_ref()
                    .map(|_| (EstimationTracker::new(name), false))
            })
            .collect();
        Self {
            tracker: SummaryTracker::new(w),
            formation,
            estimation,
            xy: vec![[0.0; 2]; names.len()],
            speed: vec![0.0; names.len()],
        }
    }

    /// After a tick.
    pub(crate) fn update(&mut self, w: &Sim) {
        self.tracker.update(w);
    }

    /// Take the run's current state as a record sample.
    pub(crate) fn record(&mut self, w: &Sim) {
        if let Some(f) = &mut self.formation {
            for k in 0..self.xy.len() {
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

    /// Each robot's summary figures so far.
    pub(crate) fn robots(&self, w: &Sim) -> Vec<RobotSummary> {
        self.tracker.finish(w)
    }

    /// The formation scores (with a `[formation]` table).
    pub(crate) fn formation(&self) -> Option<FormationMetrics> {
        self.formation.as_ref().map(FormationTracker::finish)
    }

    /// The estimation scores of every robot whose filter gave an estimate.
    pub(crate) fn estimation(&self) -> Vec<EstimationSummary> {
        self.estimation
            .iter()
            .flatten()
            .filter(|(_, seen)| *seen)
            .map(|(t, _)| t.finish())
            .collect()
    }
}
