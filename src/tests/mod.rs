//! Physics regression tests that read the engine's internals (rapier's
//! bodies, per-wheel states, the substep split, the deformation layer):
//! unit tests of the crate, so that what they reach stays `pub(crate)`.
//! The tests in `tests/` use the public API and the command line only;
//! the filter, the tools and the recorder's own formats are tested here.

// Shared with the integration tests, whose helpers are `pub`.
#[allow(unreachable_pub)]
#[path = "../../tests/common/mod.rs"]
mod common;

mod curves;
mod directional_stability;
mod engine;
mod estimator;
mod estimator_sim;
mod passivity;
mod plant_planar;
mod precision;
mod provenance;
mod record;
mod rig;
mod run_checks;
mod ruts;
mod soil_in_sim;
mod tools;
