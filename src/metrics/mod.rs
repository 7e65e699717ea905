//! What a run measured: the body state of a robot at an instant, the
//! bounded in-memory time history a run's plots are drawn from, the per-run
//! facts of `summary.json`, and the formation and estimation scores, each
//! streamed sample by sample. Pure reads of the world;
//! [`crate::record`] writes them to files.

mod body;
mod estimation;
mod formation;
mod history;
mod summary;
mod warning;

pub use body::BodyState;
pub use estimation::{EstimationSummary, EstimationTracker};
pub use formation::{
    FormationMetrics, FormationTracker, RobotMetrics, describe, leader_distances, score,
};
pub use history::{
    History, MAX_SAMPLES, MIN_SAMPLES, ROBOT_SAMPLE_LIMIT, RobotHistory, WheelHistory,
};
pub use summary::{Interrupted, RobotSummary, RunSummary, SummaryTracker};
pub use warning::Warning;

use rapier3d::glamx::DQuat;

/// Quaternion as [x, y, z, w].
pub fn quat_array(q: DQuat) -> [f64; 4] {
    [q.x, q.y, q.z, q.w]
}
