//! Physics regression tests that read the engine's internals (rapier's
//! bodies, per-wheel states, the substep split, the deformation layer):
//! unit tests of the crate, so that what they reach stays `pub(crate)`.
//! The tests in `tests/` use the public API and the command line only.

#[path = "../../tests/common/mod.rs"]
mod common;

mod directional_stability;
mod engine;
mod passivity;
mod plant_planar;
mod precision;
mod run_checks;
mod ruts;
mod soil_in_sim;
