//! terrasim: co-simulation of teams of wheeled robots on rough, deformable
//! terrain. rapier3d integrates the rigid bodies and joints; terrasim's own
//! terrain and tyre models produce the wheel forces.
//!
//! Conventions: SI units, world z-up (x east, y north), body frame REP-103
//! (x forward, y left, z up). `docs/ARCHITECTURE.md` gives the data flow, the module map and the
//! conventions.

#![warn(missing_docs)]
#![warn(unreachable_pub)]

// The unit tests in `src/tests/` and the helpers they share with `tests/`
// name the crate as the integration tests do.
#[cfg(test)]
extern crate self as terrasim;
#[cfg(test)]
mod tests;

/// Standard gravity, m/s^2, along the world's -z. The one value every model
/// (body weight, static wheel loads, the accelerometer, energy) uses.
pub const GRAVITY: f64 = 9.81;

pub(crate) mod math;

// The models: pure maths on f64 (terrain also builds its rapier
// heightfield from the same grid).
pub mod control;
pub(crate) mod drive;
pub(crate) mod estimate;
pub(crate) mod force;
pub(crate) mod geom;
pub(crate) mod sensors;
pub mod terrain;
pub mod tyre;

// The robot description (URDF) and the scenario (TOML): what to simulate,
// read through one set of input checks within one memory budget.
pub(crate) mod budget;
pub mod contain;
pub(crate) mod echo;
pub(crate) mod input;
pub mod robot;
pub mod scenario;

// The simulation: rapier world, force element, controllers and estimators
// stepped together.
pub mod sim;

// A run and what comes out of it: the runner, what it measured, the files it
// writes, its plots, the cache of built model tables and the bundled data
// built into the binary.
pub mod bundled;
pub mod metrics;
pub(crate) mod out_dir;
pub(crate) mod plot;
pub(crate) mod plot_ruts;
pub(crate) mod plot_table3;
pub(crate) mod plot_terrain;
pub mod record;
pub mod run;
pub use run::sink;
pub(crate) mod table_cache;

// Many runs (studies) and the tools around the simulator (bench, rig,
// curves, gain).
pub mod study;
pub(crate) mod tools;

// The command line (`src/main.rs` only calls it).
pub mod cli;
