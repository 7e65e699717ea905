//! The world around the robots beyond terrain and surfaces: recording
//! (`[record]`), the run's own physics checks (`[monitor]`), static
//! obstacles (`[[obstacle]]`) and test disturbances (`[[disturbance]]`).

use serde::Deserialize;

use crate::input::{Check, FieldError};

/// The `[record]` table.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RecordSpec {
    /// Recording rate, Hz (a divisor of the physics rate).
    #[serde(default = "default_rate")]
    pub rate_hz: f64,
}

fn default_rate() -> f64 {
    100.0
}

impl Default for RecordSpec {
    fn default() -> Self {
        Self {
            rate_hz: default_rate(),
        }
    }
}

/// The `[deformation]` table: soil that keeps its ruts.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct DeformationSpec {
    /// Whether soil surfaces remember what wheels did to them (default
    /// false: every tick the soil is as new, the paper's model).
    #[serde(default)]
    pub enabled: bool,
    /// Node spacing of the deformation layer, m (default 0.01: a 76 mm
    /// wheel spans 7-8 nodes).
    #[serde(default = "default_spacing")]
    pub spacing: f64,
}

fn default_spacing() -> f64 {
    0.01
}

impl Default for DeformationSpec {
    fn default() -> Self {
        Self {
            enabled: false,
            spacing: default_spacing(),
        }
    }
}

impl DeformationSpec {
    /// Check the fields, naming them `deformation.*`.
    pub fn check(&self, c: &Check) -> Result<(), FieldError> {
        let h = c.finite("deformation.spacing", self.spacing)?;
        c.in_range(
            "deformation.spacing",
            h,
            0.001..=0.1,
            "a node spacing in [0.001, 0.1] m",
        )?;
        Ok(())
    }
}

/// What a run does when a robot leaves the terrain.
#[derive(Clone, Copy, Debug, Default, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum OnEvent {
    /// Stop the run with a report (outputs so far stay readable).
    #[default]
    Stop,
    /// Record a warning in summary.json and go on.
    Warn,
}

/// The `[monitor]` table: the run's own checks of its physics.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct MonitorSpec {
    /// A robot's root leaving the terrain's extent: `stop` (default) or `warn`.
    #[serde(default)]
    pub leave_terrain: OnEvent,
    /// Energy from nothing: a robot's mechanical energy above its initial
    /// energy plus the work of motors and disturbances, as a fraction of the
    /// energy in play (initial kinetic energy plus the motors' and
    /// disturbances' energy, at least `energy_floor_j`): a warning past
    /// `energy_warn` (default 0.02) ...
    #[serde(default = "default_energy_warn")]
    pub energy_warn: f64,
    /// ... and a stop past `energy_stop` (default 0.5).
    #[serde(default = "default_energy_stop")]
    pub energy_stop: f64,
    /// The least energy in play the gain is judged against, J (default 10:
    /// a robot at rest has next to none, so without a floor the solver's
    /// own residual motion would count as a large relative gain).
    #[serde(default = "default_energy_floor")]
    pub energy_floor_j: f64,
    /// A pivot past its limit by more than this, degrees: a warning (default 1) ...
    #[serde(default = "default_joint_warn")]
    pub joint_warn_deg: f64,
    /// ... and by more than this a stop (default 10).
    #[serde(default = "default_joint_stop")]
    pub joint_stop_deg: f64,
    /// Precision: a warning when the spacing of the floating-point numbers
    /// at a robot's position (its ulp, m) exceeds this fraction of the
    /// distance it moves in one physics step (default 1e-3: its position
    /// then keeps about three digits of each step's motion).
    #[serde(default = "default_precision_ratio")]
    pub precision_ratio: f64,
    /// The speed from which a robot counts as moving for the precision
    /// watch, m/s (default 0.05): slower than this its per-step motion is
    /// not judged (at rest there is none to keep).
    #[serde(default = "default_precision_speed")]
    pub precision_speed_mps: f64,
}

fn default_energy_warn() -> f64 {
    0.02
}

fn default_energy_stop() -> f64 {
    0.5
}

fn default_energy_floor() -> f64 {
    10.0
}

fn default_joint_warn() -> f64 {
    1.0
}

fn default_joint_stop() -> f64 {
    10.0
}

fn default_precision_ratio() -> f64 {
    1e-3
}

fn default_precision_speed() -> f64 {
    0.05
}

impl Default for MonitorSpec {
    fn default() -> Self {
        Self {
            leave_terrain: OnEvent::Stop,
            energy_warn: default_energy_warn(),
            energy_stop: default_energy_stop(),
            energy_floor_j: default_energy_floor(),
            joint_warn_deg: default_joint_warn(),
            joint_stop_deg: default_joint_stop(),
            precision_ratio: default_precision_ratio(),
            precision_speed_mps: default_precision_speed(),
        }
    }
}

/// A static obstacle (a fixed rapier body).
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(remote = "Self", rename_all = "snake_case", deny_unknown_fields)]
pub enum ObstacleSpec {
    /// Box standing on the terrain.
    Box {
        /// Centre [x, y] on the ground, m.
        position: [f64; 2],
        /// Side lengths [x, y, z], m.
        size: [f64; 3],
        /// Heading, degrees.
        #[serde(default)]
        yaw_deg: f64,
    },
    /// Upright cylinder standing on the terrain.
    Cylinder {
        /// Centre [x, y], m.
        position: [f64; 2],
        /// Radius, m.
        radius: f64,
        /// Height, m.
        height: f64,
    },
}

crate::input::deserialize_by_tag!(ObstacleSpec, "shape");

impl ObstacleSpec {
    /// Where it stands: its centre [x, y, z] (m, world; its base on the
    /// ground height `ground(x, y)` under the centre) and heading (rad).
    pub fn placement(&self, ground: impl Fn(f64, f64) -> f64) -> ([f64; 3], f64) {
        let (p, h, yaw) = match self {
            Self::Box {
                position,
                size,
                yaw_deg,
            } => (position, size[2], yaw_deg.to_radians()),
            Self::Cylinder {
                position, height, ..
            } => (position, *height, 0.0),
        };
        ([p[0], p[1], ground(p[0], p[1]) + h / 2.0], yaw)
    }

    /// Footprint on the ground plane (for the obstacle potential).
    pub fn footprint(&self) -> crate::control::ObstacleShape {
        match self {
            Self::Box {
                position,
                size,
                yaw_deg,
            } => {
                let (s, c) = yaw_deg.to_radians().sin_cos();
                let (hx, hy) = (0.5 * size[0], 0.5 * size[1]);
                let vertices = [[hx, hy], [-hx, hy], [-hx, -hy], [hx, -hy]]
                    .iter()
                    .map(|v| {
                        [
                            position[0] + c * v[0] - s * v[1],
                            position[1] + s * v[0] + c * v[1],
                        ]
                    })
                    .collect();
                crate::control::ObstacleShape::Polygon { points: vertices }
            }
            Self::Cylinder {
                position, radius, ..
            } => crate::control::ObstacleShape::Circle {
                centre: *position,
                radius: *radius,
            },
        }
    }
}

/// A constant external torque on one body of a robot over a time window.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct DisturbanceSpec {
    /// Robot name.
    pub robot: String,
    /// Link name of the body (the root link of one of its rigid bodies).
    pub link: String,
    /// Torque in the body's own axes, N m.
    pub torque: [f64; 3],
    /// Window [start, end], s.
    pub window: [f64; 2],
}

impl MonitorSpec {
    /// The thresholds: positive, each stop at or above its warning.
    pub(super) fn check(&self, c: &Check) -> Result<(), FieldError> {
        c.positive("monitor.energy_floor_j", self.energy_floor_j, "energy in J")?;
        c.positive("monitor.precision_ratio", self.precision_ratio, "number")?;
        c.positive(
            "monitor.precision_speed_mps",
            self.precision_speed_mps,
            "speed in m/s",
        )?;
        for (field, warn, stop) in [
            ("energy", self.energy_warn, self.energy_stop),
            ("joint", self.joint_warn_deg, self.joint_stop_deg),
        ] {
            let unit = if field == "joint" { "_deg" } else { "" };
            c.positive(&format!("monitor.{field}_warn{unit}"), warn, "number")?;
            c.ensure(
                stop.is_finite() && stop >= warn,
                format!("monitor.{field}_stop{unit}"),
                || format!("a number >= {field}_warn{unit} ({warn}), got {stop}"),
            )?;
        }
        Ok(())
    }
}

impl ObstacleSpec {
    /// Check obstacle `k`: finite placement, positive sizes.
    pub(super) fn check(&self, c: &Check, k: usize) -> Result<(), FieldError> {
        let f = |name: &str| format!("obstacle[{k}].{name}");
        let length = |v: f64, name: &str| c.positive(&f(name), v, "length in m").map(|_| ());
        match self {
            ObstacleSpec::Box {
                position,
                size,
                yaw_deg,
            } => {
                c.finite(&f("position[0]"), position[0])?;
                c.finite(&f("position[1]"), position[1])?;
                c.finite(&f("yaw_deg"), *yaw_deg)?;
                for s in size {
                    length(*s, "size")?;
                }
            }
            ObstacleSpec::Cylinder {
                position,
                radius,
                height,
            } => {
                c.finite(&f("position[0]"), position[0])?;
                c.finite(&f("position[1]"), position[1])?;
                length(*radius, "radius")?;
                length(*height, "height")?;
            }
        }
        Ok(())
    }
}

impl DisturbanceSpec {
    /// Check disturbance `k`: a robot of the scenario, finite values (its
    /// link is checked against the URDF when the world is built).
    pub(super) fn check(
        &self,
        c: &Check,
        k: usize,
        robots: &[super::RobotSpec],
    ) -> Result<(), FieldError> {
        c.ensure(
            robots.iter().any(|r| r.name == self.robot),
            format!("disturbance[{k}].robot"),
            || format!("the name of a robot, got `{}`", self.robot),
        )?;
        for (i, v) in self.torque.iter().chain(self.window.iter()).enumerate() {
            c.finite(&format!("disturbance[{k}] value {i}"), *v)?;
        }
        Ok(())
    }
}
