//! Sensors and the EKBF attached to one robot: true state ->
//! seeded sensor models -> constant-gain filter, at the sensor rate; plus
//! the dead reckoning (GPS-corrected) that gives a controller fed with
//! estimates its position and heading.

use nalgebra::{DMatrix, DVector};

use super::{Characteristic, Ekbf, Formulation, Model, PlanarParams, measurement_vector};
use crate::robot::RobotDesc;
use crate::sensors::{Measurement, Sensors, Truth};

/// The model parameters the filter assumes, from the robot description:
/// total mass, yaw inertia about the total CoM, the driven wheels' positions
/// relative to it, wheel radius, spin inertia and drivetrain damping.
pub(crate) fn planar_params(desc: &RobotDesc) -> PlanarParams {
    let com = desc.total_com();
    let driven: Vec<_> = desc.wheels.iter().filter(|w| w.driven).collect();
    PlanarParams {
        mass: desc.total_mass(),
        izz: desc.total_inertia().z_axis.z,
        yaw_damping: desc.drive.yaw_damping,
        wheels: driven
            .iter()
            .map(|w| {
                let b = &desc.bodies[w.body];
                let c = b.frame.pos + b.frame.rot * w.centre - com;
                [c.x, c.y]
            })
            .collect(),
        radius: driven.first().map_or(0.0, |w| w.radius),
        spin_inertia: driven.first().map_or(0.0, |w| w.spin_inertia),
        viscous_damping: desc.drive.viscous_damping,
    }
}

/// Sensors, filter and dead reckoning of one robot.
#[derive(Clone, Debug)]
pub(crate) struct RobotEstimator {
    /// Sensor set.
    pub sensors: Sensors,
    /// The filter (started at the first sample, from its measurements).
    pub filter: Option<Ekbf>,
    /// The model and gains the filter starts with.
    pub model: Model,
    /// Gains per GPS phase.
    pub gains: Vec<DMatrix<f64>>,
    /// Indices (in the robot's wheel order) of the model's wheels.
    pub wheels: Vec<usize>,
    /// Last sample.
    pub last: Option<Measurement>,
    /// Dead-reckoned position [x, y] (m) and heading (rad).
    pub pose: ([f64; 2], f64),
    /// Filter step, s.
    pub dt: f64,
    /// Online force-slip characteristic per model wheel.
    pub characteristics: Vec<Characteristic>,
    /// Slip set-point until a characteristic shows its peak.
    pub fallback_set_point: f64,
    /// Weight of a GPS fix in the dead-reckoned position (a complementary
    /// filter: a 1 m^2 fix against seconds of integrated speed error).
    pub gps_blend: f64,
    /// Odometry-aided forward speed, if on.
    pub odometry: Option<OdometrySpec>,
}

impl RobotEstimator {
    /// Take one sample of `truth` and update the filter with the motor
    /// torques `torques` (N m, robot wheel order) applied since the last one.
    pub(crate) fn update(&mut self, truth: &Truth, torques: &[f64]) {
        let m = self.sensors.measure(truth);
        // The heading that signs the GPS speed: dead-reckoned once running.
        let yaw = if self.filter.is_some() {
            self.pose.1 + m.yaw_rate * self.dt
        } else {
            heading(truth)
        };
        let z = measurement_vector(&m, &self.wheels, yaw);
        let t: Vec<f64> = self.wheels.iter().map(|&k| torques[k]).collect();
        match &mut self.filter {
            Some(f) => {
                f.update(&t, &z);
                if let Some(o) = self.odometry {
                    f.aid_with_odometry(&t, o.torque, o.gain);
                }
            }
            None => {
                let x0 = initial_state(&self.model, &z);
                self.pose = (
                    m.gps
                        .map_or([truth.position.x, truth.position.y], |g| g.position),
                    yaw,
                );
                self.filter = Some(Ekbf::new(
                    self.model.clone(),
                    self.gains.clone(),
                    x0,
                    self.dt,
                ));
            }
        }
        let x = &self.filter.as_ref().expect("started").x;
        // Dead reckoning from the estimated body velocity and the gyro.
        let (mut p, mut yaw) = self.pose;
        yaw += m.yaw_rate * self.dt;
        let (s, c) = yaw.sin_cos();
        p[0] += (c * x[0] - s * x[1]) * self.dt;
        p[1] += (s * x[0] + c * x[1]) * self.dt;
        if let Some(g) = m.gps {
            p[0] += self.gps_blend * (g.position[0] - p[0]);
            p[1] += self.gps_blend * (g.position[1] - p[1]);
        }
        self.pose = (p, yaw);
        self.last = Some(m);
        if let Some(e) = self.estimate() {
            let nw = e.slip.len();
            for k in 0..nw {
                // Hard ground: the wheel's Fx; soil: its share of its side's
                // net force, with its resistive torque.
                let (force, torque) = match self.model.formulation {
                    Formulation::Hard => (e.force[k], 0.0),
                    Formulation::Deformable => {
                        let x = &self.filter.as_ref().expect("started").x;
                        let f0 = self.model.force0();
                        let left = self.model.p.wheels[k][1] > 0.0;
                        let side = self
                            .model
                            .p
                            .wheels
                            .iter()
                            .filter(|w| (w[1] > 0.0) == left)
                            .count();
                        (
                            x[f0 + nw + usize::from(!left)] / side.max(1) as f64,
                            e.force[k],
                        )
                    }
                };
                self.characteristics[k].add(e.slip[k], force, torque);
            }
        }
    }

    /// Slip set-point and engagement torque (N m) of model wheel `k` for a
    /// controller fed with estimates: from the online characteristic's peak
    /// (`fraction` x its slip; the peak force x R), on soil from its slip of
    /// maximum tractive efficiency; before either exists, the fallback
    /// set-point, engaging as soon as the estimated slip passes it, driving
    /// or braking (the slip controller mirrors the set-point when braking).
    pub(crate) fn set_point(&self, k: usize, fraction: f64, slip: f64) -> (f64, f64) {
        let c = &self.characteristics[k];
        let r = self.model.p.radius;
        if self.model.formulation == Formulation::Hard
            && let Some((s, f)) = c.peak()
        {
            return (f * r, fraction * s);
        }
        if self.model.formulation == Formulation::Deformable
            && let Some(s) = c.efficiency_slip(r)
        {
            let engage = if slip.abs() > s { 0.0 } else { f64::INFINITY };
            return (engage, s);
        }
        let s = self.fallback_set_point;
        (if slip.abs() > s { 0.0 } else { f64::INFINITY }, s)
    }
}

/// The planar quantities the filter estimates, from the truth or from the
/// filter: what the MCAP, the plots and the tests compare.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize)]
pub struct PlanarSample {
    /// Forward speed (heading frame), m/s.
    pub u: f64,
    /// Lateral speed, m/s.
    pub v: f64,
    /// Yaw rate, rad/s.
    pub r: f64,
    /// Slip ratio per model wheel.
    pub slip: Vec<f64>,
    /// Slip angle per model wheel, rad.
    pub slip_angle: Vec<f64>,
    /// Per model wheel: longitudinal force (hard, N) or resistive torque
    /// (deformable, N m).
    pub force: Vec<f64>,
    /// Lateral force [front axle, rear axle], N.
    pub lateral: [f64; 2],
}

impl RobotEstimator {
    /// The filter's current estimate as a [`PlanarSample`].
    pub(crate) fn estimate(&self) -> Option<PlanarSample> {
        let f = self.filter.as_ref()?;
        let (x, m) = (&f.x, &self.model);
        let (nw, f0) = (m.wheels(), m.force0());
        let slips = m.slips(x);
        let lat0 = match m.formulation {
            crate::estimate::Formulation::Hard => f0 + nw,
            crate::estimate::Formulation::Deformable => f0 + nw + 2,
        };
        Some(PlanarSample {
            u: x[0],
            v: x[1],
            r: x[2],
            slip: slips.iter().map(|s| s.0).collect(),
            slip_angle: slips.iter().map(|s| s.1).collect(),
            force: (0..nw).map(|k| x[f0 + k]).collect(),
            lateral: [x[lat0], x[lat0 + 1]],
        })
    }
}

/// The filter's start from a first measurement vector: measured yaw rate
/// and wheel speeds, forces zero, and u = R x the mean wheel speed (the
/// wheels roll freely at the start: 0.02 m/s uncertainty from four encoders,
/// where the first GPS speed has 0.9 m/s).
pub(crate) fn initial_state(model: &Model, z: &DVector<f64>) -> DVector<f64> {
    let nw = model.wheels();
    let mut x0 = DVector::zeros(model.n());
    x0[2] = z[0];
    let mut mean = 0.0;
    for i in 0..nw {
        x0[3 + i] = z[1 + i];
        mean += z[1 + i] / nw.max(1) as f64;
    }
    x0[0] = model.p.radius * mean;
    x0
}

/// Heading (yaw about world z) of a truth sample's orientation.
pub(crate) fn heading(t: &Truth) -> f64 {
    // Body x in the world is the first column of the rotation.
    t.rotation.x_axis.y.atan2(t.rotation.x_axis.x)
}

/// `[estimator].odometry`: while every driven wheel's torque is small, its
/// tyre runs at a slip of a few per cent at most, so the wheels' mean rim
/// speed is a reading of the forward speed u, far better than the 1 Hz GPS
/// at walking pace. Each sample then pulls the filter's u towards it.
#[derive(Clone, Copy, Debug, serde::Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct OdometrySpec {
    /// Largest wheel torque (magnitude, every driven wheel) at which the
    /// wheels count as rolling, N m.
    pub torque: f64,
    /// Fraction of the gap (mean rim speed - u) closed per sample, in (0, 1].
    pub gain: f64,
}
