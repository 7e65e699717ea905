//! Tools around the simulator: the speed benchmark (`bench`), the
//! single-wheel test rig (`rig`), force-slip curves (`curves`) and the
//! estimator's gain computation (`gain`).

pub mod bench;
pub mod curves;
pub mod gain;
pub mod rig;
