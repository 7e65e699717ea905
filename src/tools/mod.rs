//! Tools around the simulator: the speed and memory benchmarks (`bench`,
//! `memory`), the
//! single-wheel test rig (`rig`), force-slip curves (`curves`) and the
//! estimator's gain computation (`gain`).

pub mod bench;
pub mod curves;
pub mod deformation_bench;
pub mod gain;
pub mod memory;
pub mod rig;
pub mod study_bench;
