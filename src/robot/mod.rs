//! Robots: URDF reading, the robot description terrasim simulates, and its
//! insertion into a rapier world.

pub mod desc;
mod from_urdf_rs;
pub mod urdf;

pub use desc::{BodyDesc, CasterDesc, DriveData, Frame, PivotDesc, RobotDesc, TyreData, WheelDesc};
pub use urdf::UrdfError;
