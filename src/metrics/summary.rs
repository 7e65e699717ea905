//! `summary.json`: per-robot facts of a run, tracked every tick.

use serde::Serialize;

use super::BodyState;
use crate::sim::World;

/// Facts about one robot's run.
#[derive(Clone, Debug, Default, Serialize, PartialEq)]
pub struct RobotSummary {
    /// Robot name.
    pub name: String,
    /// Horizontal path length of the root, m.
    pub distance_m: f64,
    /// Peak horizontal speed, m/s.
    pub peak_speed_mps: f64,
    /// Final root position [x, y, z], m.
    pub final_position_m: [f64; 3],
    /// Final heading, degrees.
    pub final_yaw_deg: f64,
    /// Largest |pivot angle| seen, degrees.
    pub max_abs_pivot_deg: f64,
    /// Time during which at least one wheel carried no load, s.
    pub wheel_unloaded_s: f64,
    /// Mechanical energy delivered by the motors, J.
    pub energy_j: f64,
}

/// Facts about a whole run.
#[derive(Clone, Debug, Default, Serialize, PartialEq)]
pub struct RunSummary {
    /// Scenario name.
    pub scenario: String,
    /// Seed used.
    pub seed: u64,
    /// The `--set` overrides the scenario was run with (absent when none).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub overrides: Vec<String>,
    /// Simulated time reached, s.
    pub simulated_s: f64,
    /// Physics ticks done.
    pub ticks: u64,
    /// Wall-clock time of the run, s (not reproducible; kept out of the MCAP).
    pub wall_s: f64,
    /// Simulated seconds per wall second.
    pub realtime_factor: f64,
    /// Size of run.mcap, bytes (0 if not recorded).
    pub mcap_bytes: u64,
    /// Why the run stopped early, if it did.
    pub diverged: Option<String>,
    /// Per-robot facts.
    pub robots: Vec<RobotSummary>,
    /// Scores of the robots under formation control (runs with a `[formation]` table).
    pub formation: Option<super::FormationMetrics>,
    /// Per robot with an estimator: RMS errors of its estimates against the truth.
    pub estimation: Vec<super::EstimationSummary>,
    /// Physics substeps per tick (1 unless `dt` exceeds the stable step).
    pub physics_substeps: u32,
    /// The stable physics step of the robots' force elements, s, and the
    /// element that sets it.
    pub stable_step_s: f64,
    /// See `stable_step_s`.
    pub stable_step_element: String,
    /// What the run's monitor saw (`[monitor]`): robots leaving the
    /// terrain, energy from nothing, pivots past their limits.
    pub warnings: Vec<crate::sim::Warning>,
    /// Set when a signal (SIGINT, SIGTERM) stopped the run early: the
    /// outputs cover the run up to then (absent from the file otherwise).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub interrupted: Option<Interrupted>,
    /// The deformation layer's figures at the end (runs with
    /// `[deformation] enabled = true`; absent otherwise).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub ruts: Option<crate::terrain::ruts::RutStats>,
}

/// When and by what a run was interrupted.
#[derive(Clone, Debug, Default, Serialize, PartialEq)]
pub struct Interrupted {
    /// Simulated time reached, s.
    pub time_s: f64,
    /// Ticks done.
    pub ticks: u64,
    /// The signal's number (2: SIGINT, 15: SIGTERM).
    pub signal: i32,
}

/// Accumulates [`RobotSummary`]s tick by tick.
#[derive(Clone, Debug, Default)]
pub struct SummaryTracker {
    robots: Vec<RobotSummary>,
    last_xy: Vec<[f64; 2]>,
}

impl SummaryTracker {
    /// Start tracking a world's robots.
    pub fn new(w: &World) -> Self {
        let robots = w
            .model()
            .robot_names()
            .map(|name| RobotSummary {
                name: name.to_string(),
                ..Default::default()
            })
            .collect();
        let last_xy = (0..w.robot_count())
            .map(|k| {
                let p = w.root_pose(k).0;
                [p.x, p.y]
            })
            .collect();
        Self { robots, last_xy }
    }

    /// Update after a tick.
    pub fn update(&mut self, w: &World) {
        for (k, s) in self.robots.iter_mut().enumerate() {
            let p = w.root_pose(k).0;
            let last = self.last_xy[k];
            s.distance_m += (p.x - last[0]).hypot(p.y - last[1]);
            self.last_xy[k] = [p.x, p.y];
            let v = w.robot_velocity(k);
            s.peak_speed_mps = s.peak_speed_mps.max(v.truncate().length());
            for a in w.pivot_angles(k) {
                s.max_abs_pivot_deg = s.max_abs_pivot_deg.max(a.abs().to_degrees());
            }
            if w.state.robots[k].wheels.iter().any(|x| x.out.fz <= 0.0) {
                s.wheel_unloaded_s += w.dt();
            }
        }
    }

    /// Final figures.
    pub fn finish(&self, w: &World) -> Vec<RobotSummary> {
        let mut robots = self.robots.clone();
        for (k, s) in robots.iter_mut().enumerate() {
            let b = BodyState::of(w, k);
            s.final_position_m = b.position;
            s.final_yaw_deg = b.rpy[2].to_degrees();
            s.energy_j = w.state.robots[k].energy;
        }
        robots
    }
}
