//! What a run's watch over its own physics saw.

use serde::Serialize;

/// One kind of trouble seen on one robot.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct Warning {
    /// Robot name.
    pub robot: String,
    /// `left_terrain`, `energy_gain`, `joint_limit`, `precision` or
    /// `drive_beyond_motor`.
    pub kind: &'static str,
    /// When it was first seen, s.
    pub first_s: f64,
    /// Ticks on which it was seen.
    pub ticks: u64,
    /// Its worst value: J of energy gained, degrees past the limit, or m
    /// outside the terrain.
    pub worst: f64,
    /// What was seen first, in words.
    pub detail: String,
}
