//! `[formation]` (the paper's controller stack: potential wells, dissipation,
//! steering proportioning, slip control) and `[metrics]` (how formation runs
//! are scored).

use serde::Deserialize;

use crate::input::{Check, FieldError};

/// A log-well potential's parameters: V = gain (ln r + rest / r), flat beyond range.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct WellSpec {
    /// Gain a, N m.
    pub gain: f64,
    /// Distance of the minimum, m.
    pub rest: f64,
    /// Range beyond which the potential is flat, m.
    pub range: f64,
}

/// PID gains.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct PidSpec {
    /// Proportional gain.
    pub kp: f64,
    /// Integral gain, 1/s.
    pub ki: f64,
    /// Derivative gain, s.
    pub kd: f64,
}

/// The `[metrics]` table: how formation runs are scored.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct MetricsSpec {
    /// A robot has settled from the first time after which |h - h0| stays
    /// within this band to the end of the run, m (default 1).
    #[serde(default = "default_settle_band")]
    pub settle_band: f64,
}

fn default_slip_min_speed() -> f64 {
    1.0
}

fn default_settle_band() -> f64 {
    1.0
}

impl Default for MetricsSpec {
    fn default() -> Self {
        Self {
            settle_band: default_settle_band(),
        }
    }
}

/// What the controllers observe.
#[derive(Clone, Copy, Debug, Default, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum Feed {
    /// The true state.
    #[default]
    Truth,
    /// The EKBF's estimates (speed, yaw rate, slips) with GPS-corrected dead
    /// reckoning for position and heading.
    Ekbf,
}

/// A real or virtual leader (`[[formation.leader]]`).
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct LeaderSpec {
    /// Path vertices [x, y], m (one vertex: a fixed leader).
    pub path: Vec<[f64; 2]>,
    /// Speed along the path, m/s (it stops at the last vertex).
    #[serde(default)]
    pub speed: f64,
}

/// Obstacle potential parameters: every `[[obstacle]]` repels the robots
/// with V = gain (1/rho - 1/influence)^2 / 2 within `influence` of its edge.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ObstaclePotentialSpec {
    /// Gain k, N m^2.
    pub gain: f64,
    /// Influence distance from the edge, m.
    pub influence: f64,
}

/// The `[formation]` table: the paper's controller stack (eqs. 8-11, steering
/// proportioning, slip control). Every gain is required.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct FormationSpec {
    /// Leaders (`[[formation.leader]]`, at least one).
    pub leader: Vec<LeaderSpec>,
    /// Leader potential (h0 = rest, h1 = range, ah = gain).
    pub leader_well: WellSpec,
    /// Inter-robot potential (d0 = rest, d1 = range, ad = gain).
    pub pair_well: WellSpec,
    /// Dissipation gain f_dis.
    pub dissipation_gain: f64,
    /// Dissipation speed exponent n.
    pub dissipation_n: f64,
    /// Dissipation distance exponent m.
    pub dissipation_m: f64,
    /// Base torque per newton of commanded force, N m/N.
    pub torque_per_force: f64,
    /// Cap of the torque of one side, N m.
    pub max_side_torque: f64,
    /// Steering PID on bearing error (rad) -> p.
    pub steering: PidSpec,
    /// Bearing error beyond which a robot drives backwards towards the
    /// force rather than turning round, degrees, in (90, 180] (180: never);
    /// it drives forwards again below 180 minus this.
    pub reverse_angle_deg: f64,
    /// Obstacle potential for the scenario's `[[obstacle]]`s (none: the
    /// obstacles are only physical).
    #[serde(default)]
    pub obstacle_potential: Option<ObstaclePotentialSpec>,
    /// Slip control on or off.
    pub slip_control: bool,
    /// Slip PID on slip error -> wheel torque (N m).
    pub slip_pid: PidSpec,
    /// Set-point as a fraction of the surface's peak slip (just below the peak).
    pub set_point_fraction: f64,
    /// Ground speed below which slip mode may not engage, m/s (default 1):
    /// at rest a skid-steered robot turns by spinning its wheels.
    #[serde(default = "default_slip_min_speed")]
    pub slip_min_speed: f64,
    /// What the controllers observe: "truth" (default) or "ekbf" (the
    /// `[estimator]`'s estimates and online force-slip characteristic).
    #[serde(default)]
    pub estimator: Feed,
}

impl FormationSpec {
    /// The leaders this table describes, as control-module leaders.
    pub fn leaders(&self) -> Vec<crate::control::Leader> {
        self.leader
            .iter()
            .map(|l| crate::control::Leader {
                path: l.path.clone(),
                speed: l.speed,
            })
            .collect()
    }
}

impl FormationSpec {
    /// Check the `[formation]` table against the scenario it is in (leaders
    /// clear of the obstacles, wells reaching every robot, an `[estimator]`
    /// where the controllers are fed by it).
    pub(super) fn check(&self, c: &Check, s: &super::Scenario) -> Result<(), FieldError> {
        let pos = |field: &str, v: f64| c.positive(&format!("formation.{field}"), v, "number");
        let nonneg =
            |field: &str, v: f64| c.non_negative(&format!("formation.{field}"), v, "number");
        c.ensure(!self.leader.is_empty(), "formation.leader", || {
            "at least one [[formation.leader]]".into()
        })?;
        for (k, l) in self.leader.iter().enumerate() {
            c.ensure(
                !(l.path.is_empty() || l.path.iter().flatten().any(|v| !v.is_finite())),
                format!("formation.leader[{k}].path"),
                || "at least one finite vertex [x, y]".into(),
            )?;
            nonneg(&format!("leader[{k}].speed"), l.speed)?;
            for (i, o) in s.obstacle.iter().enumerate() {
                for (j, v) in l.path.iter().enumerate() {
                    c.ensure(
                        o.footprint().clearance(*v).0 > 0.0,
                        format!("formation.leader[{k}].path[{j}]"),
                        || format!(
                            "a leader position outside every obstacle; ({}, {}) lies inside obstacle[{i}]",
                            v[0], v[1]
                        ),
                    )?;
                }
            }
        }
        for (name, w) in [
            ("leader_well", &self.leader_well),
            ("pair_well", &self.pair_well),
        ] {
            pos(&format!("{name}.gain"), w.gain)?;
            pos(&format!("{name}.rest"), w.rest)?;
            pos(&format!("{name}.range"), w.range)?;
            c.ensure(w.range >= w.rest, format!("formation.{name}.range"), || {
                format!("range >= rest ({}), got {}", w.rest, w.range)
            })?;
        }
        for (name, v) in [
            ("dissipation_gain", self.dissipation_gain),
            ("dissipation_n", self.dissipation_n),
            ("dissipation_m", self.dissipation_m),
        ] {
            nonneg(name, v)?;
        }
        pos("torque_per_force", self.torque_per_force)?;
        pos("max_side_torque", self.max_side_torque)?;
        nonneg("slip_min_speed", self.slip_min_speed)?;
        for (name, p) in [("steering", &self.steering), ("slip_pid", &self.slip_pid)] {
            nonneg(&format!("{name}.kp"), p.kp)?;
            nonneg(&format!("{name}.ki"), p.ki)?;
            nonneg(&format!("{name}.kd"), p.kd)?;
        }
        if self.estimator == Feed::Ekbf {
            let Some(e) = &s.estimator else {
                return Err(c.err(
                    "formation.estimator",
                    "an [estimator] table for estimator = \"ekbf\"",
                ));
            };
            let v = e.fallback_set_point;
            c.ensure(
                matches!(v, Some(v) if v > 0.0 && v < 1.0),
                "estimator.fallback_set_point",
                || format!("a slip in (0, 1) for estimator = \"ekbf\", got {v:?}"),
            )?;
        }
        let a = self.reverse_angle_deg;
        c.ensure(
            a > 90.0 && a <= 180.0,
            "formation.reverse_angle_deg",
            || format!("an angle in (90, 180] degrees, got {a}"),
        )?;
        if let Some(o) = &self.obstacle_potential {
            pos("obstacle_potential.gain", o.gain)?;
            pos("obstacle_potential.influence", o.influence)?;
        }
        let fr = self.set_point_fraction;
        c.ensure(
            fr > 0.0 && fr <= 1.0,
            "formation.set_point_fraction",
            || format!("a fraction in (0, 1], got {fr}"),
        )?;
        // h1 must exceed every robot's start distance, or the leader exerts no force.
        for (k, r) in s.robot.iter().enumerate() {
            for (i, l) in self.leader.iter().enumerate() {
                let l0 = l.path[0];
                let h = (r.position[0] - l0[0]).hypot(r.position[1] - l0[1]);
                c.ensure(
                    !(matches!(r.drive, super::DriveSpec::Formation {})
                        && h >= self.leader_well.range),
                    "formation.leader_well.range",
                    || format!(
                        "h1 above robot[{k}]'s start distance {h:.2} m from leader[{i}] (else the leader exerts no force), got {}",
                        self.leader_well.range
                    ),
                )?;
            }
        }
        Ok(())
    }
}
