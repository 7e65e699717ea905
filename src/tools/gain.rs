//! `terrasim gain`: run a scenario's calibration maneuver in the full
//! simulation, feed the sensor samples of its first robot to the EKF
//! covariance iteration (linearised at the filter's own estimate), and store
//! the converged gain schedule where the scenario's `[estimator].gain` says.

use std::path::{Path, PathBuf};

use nalgebra::{DMatrix, DVector};

use crate::estimate::robot::planar_params;
use crate::estimate::{Formulation, GainFile, Model, Noise, gain, measurement_vector};
use crate::run::RunError;
use crate::scenario::{Scenario, ScenarioError};
use crate::sensors::Sensors;
use crate::sim::World;

/// Process-noise densities per state for a model and an `[estimator]` table:
/// q_motion on u, v, r and every spin; on the forces q_force (q_torque for
/// the deformable formulation's resistive torques), applied to the force
/// itself (first order) or to its rate (second order, the forces getting a
/// small fraction so the covariance stays well conditioned).
pub(crate) fn process_noise(model: &Model, e: &crate::scenario::EstimatorSpec) -> Vec<f64> {
    let nw = model.wheels();
    let mut q = vec![e.q_motion[0], e.q_motion[1], e.q_motion[2]];
    q.extend(std::iter::repeat_n(e.q_motion[3], nw));
    let forces: Vec<f64> = match model.formulation {
        Formulation::Hard => vec![e.q_force; nw + 2],
        Formulation::Deformable => std::iter::repeat_n(e.q_torque, nw)
            .chain(std::iter::repeat_n(e.q_force, 4))
            .collect(),
    };
    if model.order == 1 {
        q.extend(forces);
    } else {
        q.extend(forces.iter().map(|f| e.q_level_fraction * f));
        q.extend(forces);
    }
    q
}

/// Measurement variances [r, each wheel, ax, ay, V] from the sensor table.
pub(crate) fn measurement_noise(s: &crate::sensors::SensorSpec, wheels: usize) -> Vec<f64> {
    let mut r = vec![s.yaw_rate.variance];
    r.extend(std::iter::repeat_n(s.wheel_speed.variance, wheels));
    r.extend([s.accel.variance, s.accel.variance, s.ground_speed.variance]);
    // A zero variance would make the innovation covariance singular.
    r.iter().map(|v| v.max(1e-12)).collect()
}

/// Run the calibration and write the gain file; returns it and its path.
pub(crate) fn calibrate(s: &Scenario) -> Result<(GainFile, PathBuf), RunError> {
    let field = |f: &str, e: &str| {
        RunError::Scenario(ScenarioError::Field(
            crate::input::Check::new(&s.file).err(f, e),
        ))
    };
    let e = s.estimator.clone().ok_or_else(|| {
        field(
            "estimator",
            "an [estimator] table (its calibration maneuver and gain file)",
        )
    })?;
    // The scenario names where its gain goes, and a scenario from elsewhere
    // may name any path: the file is written only inside its folder.
    if let Err(why) = crate::contain::relative(&e.gain) {
        return Err(field(
            "estimator.gain",
            &format!(
                "a path inside the scenario's folder for `terrasim gain` to write (no `..`, not absolute): {why}"
            ),
        ));
    }
    let mut c = s.clone();
    c.estimator = None;
    c.duration = e.calibration.duration;
    for r in &mut c.robot {
        r.drive = e.calibration.drive.clone();
    }
    let mut world = World::build(&c)?;
    let desc = world.model.robots[0].desc.clone();
    let model = Model {
        p: planar_params(&desc),
        formulation: e.formulation,
        order: e.order,
    };
    let wheels: Vec<usize> = (0..desc.wheels.len())
        .filter(|&i| desc.wheels[i].driven)
        .collect();
    let mut sensors = Sensors::new(s.sensors, desc.wheels.len(), s.seed.wrapping_add(1000));
    let every = c.sensor_every();
    let mut data = Vec::new();
    for _ in 0..c.ticks() {
        if world.state.tick.is_multiple_of(every) {
            let truth = world.truth(0);
            let m = sensors.measure(&truth);
            // Calibration signs the GPS speed with the true heading.
            let heading = crate::estimate::robot::heading(&truth);
            let t: Vec<f64> = wheels
                .iter()
                .map(|&k| world.state.robots[0].wheels[k].out.torque)
                .collect();
            data.push((t, measurement_vector(&m, &wheels, heading)));
        }
        world.step()?;
    }
    let n = model.n();
    let x0 = data.first().map_or_else(
        || DVector::zeros(n),
        |(_, z)| crate::estimate::robot::initial_state(&model, z),
    );
    let [p_motion, p_force] = e.initial_variance;
    let p0 = DMatrix::from_fn(n, n, |i, j| {
        if i != j {
            0.0
        } else if i < model.force0() {
            p_motion
        } else {
            p_force
        }
    });
    let noise = Noise {
        q: process_noise(&model, &e),
        r: measurement_noise(&s.sensors, wheels.len()),
    };
    let dt = 1.0 / s.sensors.rate_hz;
    let res = gain::compute(
        &model,
        &noise,
        dt,
        s.gps_every(),
        x0,
        p0,
        data.into_iter(),
        e.tolerance,
    );
    let file = GainFile {
        formulation: e.formulation,
        order: e.order,
        dt,
        gps_every: s.gps_every(),
        states: model.state_names(),
        maneuver: format!(
            "{}: {:?} for {} s",
            s.name, e.calibration.drive, e.calibration.duration
        ),
        q: noise.q,
        r: noise.r,
        final_change: res.change,
        converged: res.converged,
        tolerance: e.tolerance,
        samples: res.samples,
        gains: res.gains.iter().map(GainFile::rows).collect(),
    };
    // The scenario names where its gain goes; a scenario from elsewhere may
    // name any path, so the file is written only inside its folder.
    let dir = s.file.parent().unwrap_or(Path::new("."));
    let text = serde_json::to_string(&file).expect("json");
    let path = crate::contain::Within::new(dir)
        .and_then(|w| w.write_atomic(&e.gain, text.as_bytes()))
        .map_err(|err| RunError::Io {
            file: s.file.clone(),
            source: std::io::Error::other(format!("estimator.gain: {err}")),
        })?;
    Ok((file, path))
}
