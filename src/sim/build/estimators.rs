//! Each robot's sensors and constant-gain filter (scenarios with an
//! `[estimator]`): the filter model from the robot's description, its gain
//! file checked against it, and the sensors seeded per robot.

use crate::estimate::{Characteristic, GainError, GainFile, Model};
use crate::robot::RobotDesc;
use crate::scenario::{EstimatorSpec, Scenario};
use crate::sensors::Sensors;

use crate::estimate::robot::{RobotEstimator, planar_params};

/// The filter model of `desc` and its gain file (read and checked against
/// the model, the sensor rate and the GPS rate).
pub(super) fn gain(
    s: &Scenario,
    e: &EstimatorSpec,
    desc: &RobotDesc,
) -> Result<(Model, GainFile), GainError> {
    let model = Model {
        p: planar_params(desc),
        formulation: e.formulation,
        order: e.order,
    };
    let dt = 1.0 / s.sensors.rate_hz;
    let gain = GainFile::load(&s.resolve(&e.gain), &model, dt, s.gps_every())?;
    Ok((model, gain))
}

/// Robot `k`'s sensors and filter in a run seeded `seed`, not started (the
/// filter starts at the first sample, from its measurements).
pub(super) fn estimator(
    s: &super::Model,
    seed: u64,
    k: usize,
    desc: &RobotDesc,
    model: &Model,
    gain: &GainFile,
) -> RobotEstimator {
    let e = s.estimator.as_ref().expect("a gain implies an [estimator]");
    let driven: Vec<usize> = (0..desc.wheels.len())
        .filter(|&i| desc.wheels[i].driven)
        .collect();
    RobotEstimator {
        sensors: Sensors::new(
            s.sensors,
            desc.wheels.len(),
            seed.wrapping_add(1000 + k as u64),
        ),
        filter: None,
        gains: gain.matrices(),
        model: model.clone(),
        characteristics: vec![
            Characteristic::new(
                e.characteristic_bin,
                e.characteristic_samples,
                e.characteristic_span
            );
            driven.len()
        ],
        wheels: driven,
        last: None,
        pose: ([0.0; 2], 0.0),
        dt: 1.0 / s.sensors.rate_hz,
        // Only read with estimator = "ekbf", which requires it.
        fallback_set_point: e.fallback_set_point.unwrap_or(f64::NAN),
        gps_blend: e.gps_blend,
        odometry: e.odometry,
    }
}
