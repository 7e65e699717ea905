//! `summary.json`: per-robot facts of a run, tracked every tick.

use serde::Serialize;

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
    pub warnings: Vec<super::Warning>,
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
    pub(crate) robots: Vec<RobotSummary>,
    pub(crate) last_xy: Vec<[f64; 2]>,
}
