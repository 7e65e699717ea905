//! Sensor models (pure, seeded): yaw-rate gyro, wheel encoders, a two-axis
//! accelerometer (specific force at its mounting point, gravity on slopes
//! included), and GPS ground speed and position. Gaussian noise with the
//! paper's Table II variances by default, optional constant bias and bias
//! drift (a random walk); every rate and level from the scenario's
//! `[sensors]` table. The same seed gives the same measurements.

use crate::math::{DMat3, DVec3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::Deserialize;

use crate::GRAVITY as G;

/// Noise of one channel: variance, constant bias and bias drift.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Channel {
    /// White-noise variance per sample, in the channel's unit squared.
    pub variance: f64,
    /// Constant bias, channel unit (default 0).
    #[serde(default)]
    pub bias: f64,
    /// Bias drift: random-walk intensity, channel unit / sqrt(s) (default 0).
    #[serde(default)]
    pub drift: f64,
}

impl Channel {
    const fn white(variance: f64) -> Self {
        Self {
            variance,
            bias: 0.0,
            drift: 0.0,
        }
    }
}

/// The `[sensors]` table. Defaults: Table II of Ray et al. 2006 (yaw rate
/// 1.35e-4 (rad/s)^2, wheel speed 0.351 (rad/s)^2, acceleration 6e-4
/// (m/s^2)^2, ground speed 0.8 (m/s)^2) at 100 Hz, GPS at 1 Hz; GPS position
/// (not in the paper) 1 m^2 per axis.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct SensorSpec {
    /// Gyro, encoder and accelerometer rate, Hz.
    pub rate_hz: f64,
    /// GPS rate, Hz.
    pub gps_rate_hz: f64,
    /// Yaw-rate gyro, rad/s.
    pub yaw_rate: Channel,
    /// Each wheel encoder, rad/s.
    pub wheel_speed: Channel,
    /// Each accelerometer axis, m/s^2.
    pub accel: Channel,
    /// GPS velocity, each horizontal axis (so the ground speed's variance
    /// at speed), m/s.
    pub ground_speed: Channel,
    /// GPS position, each axis, m.
    pub position: Channel,
    /// Accelerometer position in the root body's frame, m.
    pub accel_mount: [f64; 3],
}

impl Default for SensorSpec {
    fn default() -> Self {
        Self {
            rate_hz: 100.0,
            gps_rate_hz: 1.0,
            yaw_rate: Channel::white(1.35e-4),
            wheel_speed: Channel::white(0.351),
            accel: Channel::white(6e-4),
            ground_speed: Channel::white(0.8),
            position: Channel::white(1.0),
            accel_mount: [0.0; 3],
        }
    }
}

impl SensorSpec {
    /// Why the table is invalid (field, expected), if it is.
    pub fn problem(&self) -> Option<(String, String)> {
        let rates = [("rate_hz", self.rate_hz), ("gps_rate_hz", self.gps_rate_hz)];
        for (name, v) in rates {
            if !(v.is_finite() && v > 0.0) {
                return Some((name.into(), format!("a positive rate, Hz, got {v}")));
            }
        }
        for (name, c) in [
            ("yaw_rate", self.yaw_rate),
            ("wheel_speed", self.wheel_speed),
            ("accel", self.accel),
            ("ground_speed", self.ground_speed),
            ("position", self.position),
        ] {
            for (f, v) in [("variance", c.variance), ("drift", c.drift)] {
                if !(v.is_finite() && v >= 0.0) {
                    return Some((format!("{name}.{f}"), format!("a number >= 0, got {v}")));
                }
            }
            if !c.bias.is_finite() {
                return Some((
                    format!("{name}.bias"),
                    format!("a finite number, got {}", c.bias),
                ));
            }
        }
        if self.accel_mount.iter().any(|v| !v.is_finite()) {
            return Some(("accel_mount".into(), "three finite numbers, m".into()));
        }
        None
    }
}

/// The true motion the sensors see at one sample, world frame unless said.
#[derive(Clone, Debug, Default, PartialEq)]
pub(crate) struct Truth {
    /// Time, s.
    pub time: f64,
    /// Root body centre-of-mass position, m.
    pub position: DVec3,
    /// Root body orientation as a rotation matrix (body -> world).
    pub rotation: DMat3,
    /// Root body centre-of-mass velocity, m/s.
    pub velocity: DVec3,
    /// Root body angular velocity, rad/s.
    pub angular_velocity: DVec3,
    /// Wheel spin rates, rad/s (every wheel, URDF order).
    pub wheel_speed: Vec<f64>,
}

/// A GPS fix.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct Gps {
    /// Ground speed, m/s.
    pub speed: f64,
    /// Course over ground (direction of the horizontal velocity, world), rad.
    pub course: f64,
    /// Horizontal position [x, y], m.
    pub position: [f64; 2],
}

/// One sample of every sensor.
#[derive(Clone, Debug, Default, PartialEq)]
pub(crate) struct Measurement {
    /// Time, s.
    pub time: f64,
    /// Yaw rate about the body z axis, rad/s.
    pub yaw_rate: f64,
    /// Wheel speeds, rad/s.
    pub wheel_speed: Vec<f64>,
    /// Specific force along body x and y at the mount, m/s^2.
    pub accel: [f64; 2],
    /// GPS, on the samples where a fix arrives.
    pub gps: Option<Gps>,
}

/// The sensor set of one robot.
#[derive(Clone, Debug)]
pub(crate) struct Sensors {
    /// Parameters.
    pub spec: SensorSpec,
    rng: ChaCha8Rng,
    /// Current drifting biases: yaw, wheels, ax, ay, speed, px, py.
    bias: Vec<f64>,
    last: Option<Truth>,
    samples: u64,
}

/// A standard normal draw (Box-Muller; rand 0.9 has no normal distribution
/// without rand_distr).
fn normal(rng: &mut ChaCha8Rng) -> f64 {
    let u1: f64 = rng.random::<f64>().max(f64::MIN_POSITIVE);
    let u2: f64 = rng.random();
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}

/// A world vector in body axes: R^T v, each component a column of R
/// dotted with v.
fn to_body(r: &DMat3, v: DVec3) -> DVec3 {
    DVec3::new(r.x_axis.dot(v), r.y_axis.dot(v), r.z_axis.dot(v))
}

impl Sensors {
    /// A sensor set for a robot with `wheels` wheels, seeded.
    pub(crate) fn new(spec: SensorSpec, wheels: usize, seed: u64) -> Self {
        let mut bias = vec![spec.yaw_rate.bias];
        bias.extend(std::iter::repeat_n(spec.wheel_speed.bias, wheels));
        bias.extend([
            spec.accel.bias,
            spec.accel.bias,
            spec.ground_speed.bias,
            spec.position.bias,
            spec.position.bias,
        ]);
        Self {
            spec,
            rng: ChaCha8Rng::seed_from_u64(seed),
            bias,
            last: None,
            samples: 0,
        }
    }

    /// Measure at one sample. The accelerometer reads the mean specific
    /// force since the previous sample (velocity difference over the
    /// sample period, as an IMU's anti-alias filter would), so the first
    /// sample reads gravity alone.
    pub(crate) fn measure(&mut self, t: &Truth) -> Measurement {
        let s = self.spec;
        let dt = self.last.as_ref().map_or(0.0, |l| t.time - l.time);
        // Bias drift over the step.
        let nw = t.wheel_speed.len();
        let drifts: Vec<f64> = std::iter::once(s.yaw_rate.drift)
            .chain(std::iter::repeat_n(s.wheel_speed.drift, nw))
            .chain([
                s.accel.drift,
                s.accel.drift,
                s.ground_speed.drift,
                s.position.drift,
                s.position.drift,
            ])
            .collect();
        if dt > 0.0 {
            for (b, d) in self.bias.iter_mut().zip(&drifts) {
                if *d > 0.0 {
                    *b += d * dt.sqrt() * normal(&mut self.rng);
                }
            }
        }
        let rng = &mut self.rng;
        let mut noisy = |v: f64, c: &Channel, bias: f64| v + bias + c.variance.sqrt() * normal(rng);
        let omega_b = to_body(&t.rotation, t.angular_velocity);
        let yaw_rate = noisy(omega_b[2], &s.yaw_rate, self.bias[0]);
        let wheel_speed = t
            .wheel_speed
            .iter()
            .enumerate()
            .map(|(i, &w)| noisy(w, &s.wheel_speed, self.bias[1 + i]))
            .collect();
        // Specific force at the mount: a_cm + alpha x r + w x (w x r) - g.
        let (a, alpha) = match &self.last {
            Some(l) if dt > 0.0 => (
                (t.velocity - l.velocity) / dt,
                (t.angular_velocity - l.angular_velocity) / dt,
            ),
            _ => (DVec3::ZERO, DVec3::ZERO),
        };
        let r = t.rotation * DVec3::from_array(s.accel_mount);
        let w = t.angular_velocity;
        let lever = alpha.cross(r);
        let centripetal = w.cross(w.cross(r));
        let f_world = a + lever + centripetal + DVec3::new(0.0, 0.0, G);
        let f_body = to_body(&t.rotation, f_world);
        let accel = [
            noisy(f_body[0], &s.accel, self.bias[1 + nw]),
            noisy(f_body[1], &s.accel, self.bias[2 + nw]),
        ];
        // GPS on the samples where a fix falls due (sample 0 included).
        let per_fix = (s.rate_hz / s.gps_rate_hz).round().max(1.0) as u64;
        // The receiver measures the horizontal velocity vector; speed and
        // course follow from it (noise `ground_speed` per axis, the bias
        // along the true direction of motion).
        let gps = self.samples.is_multiple_of(per_fix).then(|| {
            let (vx, vy) = (t.velocity.x, t.velocity.y);
            let sp = vx.hypot(vy);
            let (ux, uy) = if sp > 1e-9 {
                (vx / sp, vy / sp)
            } else {
                (1.0, 0.0)
            };
            let b = self.bias[3 + nw];
            let gx = noisy(vx + b * ux, &s.ground_speed, 0.0);
            let gy = noisy(vy + b * uy, &s.ground_speed, 0.0);
            (gx, gy)
        });
        let gps = gps.map(|(gx, gy)| Gps {
            speed: gx.hypot(gy),
            course: gy.atan2(gx),
            position: [
                noisy(t.position.x, &s.position, self.bias[4 + nw]),
                noisy(t.position.y, &s.position, self.bias[5 + nw]),
            ],
        });
        self.samples += 1;
        self.last = Some(t.clone());
        Measurement {
            time: t.time,
            yaw_rate,
            wheel_speed,
            accel,
            gps,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const I: DMat3 = DMat3::IDENTITY;

    fn truth(k: u64, accel: f64) -> Truth {
        let t = k as f64 * 0.01;
        Truth {
            time: t,
            rotation: I,
            velocity: DVec3::new(accel * t, 0.0, 0.0),
            angular_velocity: DVec3::new(0.0, 0.0, 0.3),
            wheel_speed: vec![10.0; 4],
            ..Default::default()
        }
    }

    #[test]
    fn same_seed_same_measurements_and_noise_has_the_set_variance() {
        let spec = SensorSpec::default();
        let run = |seed| {
            let mut s = Sensors::new(spec, 4, seed);
            (0..20_000)
                .map(|k| s.measure(&truth(k, 2.0)))
                .collect::<Vec<_>>()
        };
        let (a, b, c) = (run(7), run(7), run(8));
        assert_eq!(a, b);
        assert_ne!(a, c);
        // Sample variance of the gyro and an encoder within 5 % of the set
        // variance (20000 samples: the estimate's relative standard error is
        // sqrt(2 / 20000) = 1 %).
        let var = |v: Vec<f64>, mean: f64| {
            v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / v.len() as f64
        };
        let g = var(a.iter().map(|m| m.yaw_rate).collect(), 0.3);
        assert!((g / 1.35e-4 - 1.0).abs() < 0.05, "gyro variance {g}");
        let e = var(a.iter().map(|m| m.wheel_speed[2]).collect(), 10.0);
        assert!((e / 0.351 - 1.0).abs() < 0.05, "encoder variance {e}");
        // The accelerometer reads the 2 m/s^2 forward acceleration (after the first sample).
        let ax: f64 = a[1..].iter().map(|m| m.accel[0]).sum::<f64>() / (a.len() - 1) as f64;
        assert!((ax - 2.0).abs() < 0.01, "mean ax {ax}");
        // GPS once per 100 samples.
        assert_eq!(a.iter().filter(|m| m.gps.is_some()).count(), 200);
    }

    #[test]
    fn bias_shifts_the_mean_and_drift_makes_it_wander() {
        // A 0.05 rad/s gyro bias moves the mean reading by 0.05 (20000
        // samples: the mean's standard error is 0.0116 / 141 = 8e-5); a drift
        // of 0.01 rad/s/sqrt(s) over 200 s spreads the bias by ~0.14 rad/s:
        // two seeds end far further apart than white noise alone allows.
        let mean = |spec: SensorSpec, seed| {
            let mut s = Sensors::new(spec, 4, seed);
            let v: Vec<f64> = (0..20_000)
                .map(|k| s.measure(&truth(k, 0.0)).yaw_rate)
                .collect();
            (
                v.iter().sum::<f64>() / v.len() as f64,
                v[v.len() - 1000..].iter().sum::<f64>() / 1000.0,
            )
        };
        let biased = SensorSpec {
            yaw_rate: Channel {
                variance: 1.35e-4,
                bias: 0.05,
                drift: 0.0,
            },
            ..Default::default()
        };
        let (m, _) = mean(biased, 3);
        assert!((m - 0.35).abs() < 5e-4, "mean {m}");
        let drifting = SensorSpec {
            yaw_rate: Channel {
                variance: 1.35e-4,
                bias: 0.0,
                drift: 0.01,
            },
            ..Default::default()
        };
        let ends: Vec<f64> = (0..8).map(|seed| mean(drifting, seed).1 - 0.3).collect();
        let spread = ends.iter().map(|e| e.abs()).fold(0.0, f64::max);
        assert!(spread > 0.02, "drift spread {spread}: {ends:?}");
    }

    #[test]
    fn accelerometer_sees_gravity_on_a_slope_and_the_centripetal_term() {
        // At rest on a 10 deg nose-up slope: the specific force (the ground's
        // reaction per unit mass) along body x is +g sin(10 deg), the reading
        // a level robot accelerating forward at g sin(10 deg) would give.
        let th = 10f64.to_radians();
        let (c, s) = (th.cos(), th.sin());
        // Pitch nose up: body x = (cos, 0, sin) in the world.
        let rot = DMat3::from_cols(DVec3::new(c, 0.0, s), DVec3::Y, DVec3::new(-s, 0.0, c));
        let spec = SensorSpec {
            accel: Channel::white(0.0),
            accel_mount: [0.0, 0.5, 0.0],
            ..Default::default()
        };
        let mut sen = Sensors::new(spec, 0, 1);
        let at = |k: u64| Truth {
            time: k as f64 * 0.01,
            rotation: rot,
            ..Default::default()
        };
        sen.measure(&at(0));
        let m = sen.measure(&at(1));
        assert!((m.accel[0] - G * s).abs() < 1e-9, "{:?}", m.accel);
        // Spinning at 2 rad/s about world z with the sensor 0.5 m left of the
        // CoM on level ground: it reads the centripetal 2^2 x 0.5 = 2 m/s^2
        // towards the centre (body -y).
        let mut sen = Sensors::new(spec, 0, 1);
        let level = |k: u64| Truth {
            time: k as f64 * 0.01,
            rotation: I,
            angular_velocity: DVec3::new(0.0, 0.0, 2.0),
            ..Default::default()
        };
        sen.measure(&level(0));
        let m = sen.measure(&level(1));
        assert!((m.accel[1] + 2.0).abs() < 1e-9, "{:?}", m.accel);
    }
}
