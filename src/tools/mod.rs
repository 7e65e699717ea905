//! Tools around the simulator: the speed and memory benchmarks (`bench`,
//! `memory`), the
//! single-wheel test rig (`rig`), force-slip curves (`curves`) and the
//! estimator's gain computation (`gain`).

pub(crate) mod bench;
pub(crate) mod curves;
pub(crate) mod deformation_bench;
pub(crate) mod gain;
pub(crate) mod memory;
pub(crate) mod rig;
pub(crate) mod study_bench;
