//! What a run measured: the body state of a robot at an instant, the
//! bounded in-memory time history a run's plots are drawn from, the per-run
//! facts of `summary.json`, and the formation and estimation scores, each
//! streamed sample by sample. Pure reads of the world;
//! [`crate::record`] writes them to files.

mod estimation;
mod formation;
mod history;
mod streams;
mod summary;

pub use estimation::{EstimationSummary, EstimationTracker};
pub use formation::{
    FormationMetrics, FormationTracker, RobotMetrics, describe, leader_distances, score,
};
pub use history::{
    History, MAX_SAMPLES, MIN_SAMPLES, ROBOT_SAMPLE_LIMIT, RobotHistory, WheelHistory,
};
pub use streams::Scores;
pub use summary::{Interrupted, RobotSummary, RunSummary, SummaryTracker};

use rapier3d::glamx::{DQuat, DVec3};

use crate::sim::World;

/// Body-level state of one robot at one instant (what `/NAME/state` carries,
/// in double precision: a position in map coordinates needs every digit).
#[derive(Clone, Debug, PartialEq)]
pub struct BodyState {
    /// Root position [x, y, z], m.
    pub position: [f64; 3],
    /// Roll, pitch, yaw (ZYX Euler) of the root body, rad.
    pub rpy: [f64; 3],
    /// CoM velocity in the root body's axes [vx, vy, vz], m/s.
    pub velocity_body: [f64; 3],
    /// Ground speed (horizontal), m/s.
    pub speed: f64,
    /// Yaw rate, rad/s.
    pub yaw_rate: f64,
    /// Pivot angles, rad.
    pub pivot: Vec<f64>,
}

impl BodyState {
    /// Sample robot `k` of a world.
    pub fn of(w: &World, k: usize) -> Self {
        let (p, q) = w.root_pose(k);
        let v = w.robot_velocity(k);
        let vb = q.inverse() * v;
        let (yaw, pitch, roll) = q.to_euler(rapier3d::glamx::EulerRot::ZYX);
        let rb = &w.state.physics.bodies[w.state.robots[k].bodies[0]];
        let om = rb.angvel();
        Self {
            position: p.to_array(),
            rpy: [roll, pitch, yaw],
            velocity_body: vb.to_array(),
            speed: v.truncate().length(),
            yaw_rate: om.dot(q * DVec3::Z),
            pivot: w.pivot_angles(k),
        }
    }
}

impl serde::Serialize for BodyState {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeStruct;
        let mut st = s.serialize_struct("BodyState", 6)?;
        st.serialize_field("position", &self.position)?;
        st.serialize_field("rpy", &self.rpy)?;
        st.serialize_field("velocity_body", &self.velocity_body)?;
        st.serialize_field("speed", &self.speed)?;
        st.serialize_field("yaw_rate", &self.yaw_rate)?;
        st.serialize_field("pivot", &self.pivot)?;
        st.end()
    }
}

/// Quaternion as [x, y, z, w].
pub fn quat_array(q: DQuat) -> [f64; 4] {
    [q.x, q.y, q.z, q.w]
}
