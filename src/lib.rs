//! terrasim: co-simulation of teams of wheeled robots on rough, deformable
//! terrain. rapier3d integrates the rigid bodies and joints; terrasim's own
//! terrain and tyre models produce the wheel forces.
//!
//! Conventions: SI units, world z-up (x east, y north), body frame REP-103
//! (x forward, y left, z up). See `DESIGN.md` of the project for the data flow.

#![warn(missing_docs)]

/// Standard gravity, m/s^2, along the world's -z. The one value every model
/// (body weight, static wheel loads, the accelerometer, energy) uses.
pub const GRAVITY: f64 = 9.81;

pub mod bench;
pub mod calibrate;
pub mod cli;
pub mod compare;
pub mod contact;
pub mod control;
pub mod curves;
pub mod drive;
pub mod estimate;
pub mod geom;
pub mod metrics;
pub mod plot;
pub mod record;
pub mod rig;
pub mod robot;
pub mod scenario;
pub mod sensors;
pub mod sim;
pub mod sweep;
pub mod table3;
pub mod table_cache;
pub mod terrain;
pub mod tyre;
