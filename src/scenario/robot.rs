//! `[[robot]]`: which robot, where it starts, and how its wheels are driven.

use std::path::PathBuf;

use serde::Deserialize;

use crate::input::{Check, FieldError};

/// One robot of the scenario.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RobotSpec {
    /// Name (prefix of its frames and topics).
    pub name: String,
    /// URDF, relative to the scenario file.
    pub urdf: PathBuf,
    /// Start position [x, y], m; placed on the terrain.
    pub position: [f64; 2],
    /// Start heading, degrees counter-clockwise from +x.
    #[serde(default)]
    pub yaw_deg: f64,
    /// Open-loop drive.
    pub drive: DriveSpec,
}

/// Open-loop drive of one robot's driven wheels (URDF wheel order). A
/// single value (`torque = 0.3`, `target = [10.0]`, schedule rows `[t, T]`)
/// is every driven wheel's, so one drive serves the 4WD and the 2WD robot.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(remote = "Self", rename_all = "snake_case", deny_unknown_fields)]
pub enum DriveSpec {
    /// Constant torque per driven wheel, N m.
    Torque {
        /// One torque per driven wheel, or one for all.
        #[serde(deserialize_with = "crate::input::one_or_many")]
        torque: Vec<f64>,
    },
    /// Piecewise-linear torque schedule: rows [t, T_1, ..., T_n], times ascending
    /// (repeat a time for a step); held after the last row.
    Schedule {
        /// Rows [t (s), torques (N m)...].
        points: Vec<Vec<f64>>,
    },
    /// Torques from the scenario's `[formation]` controller stack.
    Formation {},
    /// Wheel-speed targets with a PI loop and a torque cap.
    Speed {
        /// One target per driven wheel, or one for all, rad/s.
        #[serde(deserialize_with = "crate::input::one_or_many")]
        target: Vec<f64>,
        /// Proportional gain, N m s/rad.
        kp: f64,
        /// Integral gain, N m/rad.
        #[serde(default)]
        ki: f64,
        /// Torque cap, N m.
        cap: f64,
    },
}

crate::input::deserialize_by_tag!(DriveSpec, "mode");

impl DriveSpec {
    /// This drive for a robot with `n` driven wheels: a single value given
    /// for all wheels is repeated `n` times; anything else is as written.
    pub fn for_wheels(&self, n: usize) -> DriveSpec {
        let spread = |v: &[f64]| {
            if v.len() == 1 {
                vec![v[0]; n]
            } else {
                v.to_vec()
            }
        };
        match self {
            Self::Torque { torque } => Self::Torque {
                torque: spread(torque),
            },
            Self::Schedule { points } => Self::Schedule {
                points: points
                    .iter()
                    .map(|row| match row.split_first() {
                        Some((t, rest)) => std::iter::once(*t).chain(spread(rest)).collect(),
                        None => row.clone(),
                    })
                    .collect(),
            },
            Self::Speed {
                target,
                kp,
                ki,
                cap,
            } => Self::Speed {
                target: spread(target),
                kp: *kp,
                ki: *ki,
                cap: *cap,
            },
            Self::Formation {} => Self::Formation {},
        }
    }
}

impl RobotSpec {
    /// Check robot `k` (name, start, drive) against the robots before it.
    pub(super) fn check(
        &self,
        c: &Check,
        k: usize,
        earlier: &[RobotSpec],
    ) -> Result<(), FieldError> {
        let f = |name: &str| format!("robot[{k}].{name}");
        let name = &self.name;
        let well_formed =
            !name.is_empty() && name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_');
        c.ensure(well_formed, f("name"), || {
            format!(
                "a name of letters, digits and _, got `{}`",
                crate::echo::shown(name)
            )
        })?;
        c.ensure(!earlier.iter().any(|o| o.name == *name), f("name"), || {
            format!(
                "a unique name, `{}` is used twice",
                crate::echo::shown(name)
            )
        })?;
        c.finite(&f("position[0]"), self.position[0])?;
        c.finite(&f("position[1]"), self.position[1])?;
        c.finite(&f("yaw_deg"), self.yaw_deg)?;
        for (o, other) in earlier.iter().enumerate() {
            let d =
                (self.position[0] - other.position[0]).hypot(self.position[1] - other.position[1]);
            c.ensure(d >= 0.7, f("position"), || {
                format!(
                    "robots at least 0.7 m apart; robot[{o}] `{}` is {d:.3} m away",
                    other.name
                )
            })?;
        }
        self.drive.check(c, &f("drive"))
    }
}

impl DriveSpec {
    /// Check the drive's values; `at` is its field path (`robot[k].drive`).
    fn check(&self, c: &Check, at: &str) -> Result<(), FieldError> {
        let f = |name: &str| format!("{at}.{name}");
        match self {
            DriveSpec::Formation {} => {}
            DriveSpec::Torque { torque } => {
                for (i, t) in torque.iter().enumerate() {
                    c.finite(&f(&format!("torque[{i}]")), *t)?;
                }
            }
            DriveSpec::Schedule { points } => {
                c.ensure(!points.is_empty(), f("points"), || {
                    "at least one row [t, torques...]".into()
                })?;
                let mut last = f64::NEG_INFINITY;
                for (i, row) in points.iter().enumerate() {
                    let at = f(&format!("points[{i}]"));
                    c.ensure(row.len() >= 2, &at, || {
                        "a row [t, torque per driven wheel...]".into()
                    })?;
                    for (j, v) in row.iter().enumerate() {
                        c.finite(&format!("{at}[{j}]"), *v)?;
                    }
                    c.ensure(row[0] >= last, format!("{at}[0]"), || {
                        format!("times in ascending order, {} < {last}", row[0])
                    })?;
                    last = row[0];
                    c.ensure(row.len() == points[0].len(), &at, || {
                        format!("{} values like row 0, found {}", points[0].len(), row.len())
                    })?;
                }
            }
            DriveSpec::Speed {
                target,
                kp,
                ki,
                cap,
            } => {
                for (i, t) in target.iter().enumerate() {
                    c.finite(&f(&format!("target[{i}]")), *t)?;
                }
                for (name, v) in [("kp", kp), ("ki", ki), ("cap", cap)] {
                    let field = f(name);
                    c.finite(&field, *v)?;
                    c.non_negative(&field, *v, "value")?;
                }
            }
        }
        Ok(())
    }
}
