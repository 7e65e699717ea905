//! One robot's body-level state at an instant (read from a run by
//! [`crate::sim::Sim`]'s measurements).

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
