//! The memory benchmark of the streaming issue: peak resident memory of
//! whole `terrasim run`s (the same code path as the command) against
//! simulated time, robots and recording, each case in its own child process
//! so that its peak is its own.
//!
//! Cases: 1 and 3 robots are the bundled `fig10_on_ekbf` (formation
//! control, slip control and an EKBF per robot: every streamed metric is
//! exercised), cut to its first robot for 1; 100 robots are the speed
//! bench's case d layout on flat ground, each driving a tight circle (left
//! wheels 10 rad/s, right 5 rad/s) so that it stays on the ground for any
//! duration.

use std::path::Path;
use std::time::Instant;

use serde::{Deserialize, Serialize};

use super::bench::{BenchError, Case, child_json, peak_rss_mb};
use crate::run::{RunError, RunOptions};
use crate::scenario::{DriveSpec, Scenario, ScenarioError};

/// What one memory case measured.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub(crate) struct MemoryResult {
    /// Robots simulated.
    pub robots: usize,
    /// Simulated seconds asked for.
    pub seconds: f64,
    /// MCAP and plots written.
    pub recording: bool,
    /// Peak resident memory of the run's process, MB.
    pub peak_rss_mb: f64,
    /// Size of run.mcap, bytes (0 without recording).
    pub mcap_bytes: u64,
    /// Simulated seconds reached.
    pub simulated_s: f64,
    /// Wall time of the run, s.
    pub wall_s: f64,
}

/// The scenario of a memory case with `robots` robots (1, 3 or any other
/// number for the circling layout) run for `seconds`.
pub(crate) fn scenario(
    robots: usize,
    seconds: f64,
    repo: &Path,
) -> Result<Scenario, ScenarioError> {
    let mut s = if robots <= 3 {
        let mut s = Scenario::load(&repo.join("scenarios/fig10_on_ekbf.toml"))?;
        s.robot.truncate(robots);
        s
    } else {
        let mut s = super::bench::scenario(Case::D, true, seconds, repo);
        s.robot.truncate(robots);
        for r in &mut s.robot {
            r.drive = DriveSpec::Speed {
                target: vec![10.0, 5.0, 10.0, 5.0],
                kp: 10.0,
                ki: 0.0,
                cap: 0.5,
            };
        }
        s
    };
    s.name = format!("memory_{robots}");
    s.duration = seconds;
    Ok(s)
}

/// Run one memory case in this process, writing into `out`.
pub(crate) fn run_case(
    robots: usize,
    seconds: f64,
    recording: bool,
    repo: &Path,
    out: &Path,
) -> Result<MemoryResult, RunError> {
    let s = scenario(robots, seconds, repo)?;
    let opts = RunOptions {
        out: out.to_path_buf(),
        mcap: recording,
        plots: recording,
        ..Default::default()
    };
    let t0 = Instant::now();
    let summary = crate::run::run(&s, &opts)?;
    Ok(MemoryResult {
        robots: s.robot.len(),
        seconds,
        recording,
        peak_rss_mb: peak_rss_mb(),
        mcap_bytes: summary.mcap_bytes,
        simulated_s: summary.simulated_s,
        wall_s: t0.elapsed().as_secs_f64(),
    })
}

/// [`run_case`] in a child process (`exe bench --memory-one R:S[:rec]`).
pub(crate) fn run_in_child(
    exe: &Path,
    robots: usize,
    seconds: f64,
    recording: bool,
) -> Result<MemoryResult, BenchError> {
    let spec = format!("{robots}:{seconds}{}", if recording { ":rec" } else { "" });
    let args = ["bench".to_string(), "--memory-one".into(), spec.clone()];
    Ok(child_json(exe, &args, &spec)?.1)
}

/// Parse a `--memory-one` spec: `ROBOTS:SECONDS[:rec]`.
pub(crate) fn parse_spec(spec: &str) -> Option<(usize, f64, bool)> {
    let mut it = spec.split(':');
    let robots = it.next()?.parse().ok()?;
    let seconds: f64 = it.next()?.parse().ok()?;
    let recording = match it.next() {
        None => false,
        Some("rec") => true,
        Some(_) => return None,
    };
    (it.next().is_none() && robots > 0 && seconds.is_finite() && seconds > 0.0)
        .then_some((robots, seconds, recording))
}

/// The header of the memory table.
pub(crate) fn table_header() -> String {
    format!(
        "terrasim bench --memory: peak resident memory of whole runs\n{:>6} {:>9} {:>10} {:>9} {:>8} {:>11} {:>8}",
        "robots", "sim s", "recording", "peak MB", "vs first", "MCAP MB", "wall s"
    )
}

/// One row; `first` is the same robots' and recording's shortest run.
pub(crate) fn table_row(r: &MemoryResult, first: &MemoryResult) -> String {
    format!(
        "{:>6} {:>9.0} {:>10} {:>9.1} {:>+7.1}% {:>11.1} {:>8.1}",
        r.robots,
        r.simulated_s,
        if r.recording { "mcap+plots" } else { "off" },
        r.peak_rss_mb,
        100.0 * (r.peak_rss_mb / first.peak_rss_mb - 1.0),
        r.mcap_bytes as f64 / 1e6,
        r.wall_s
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn specs_parse_and_bad_ones_are_refused() {
        assert_eq!(parse_spec("3:600"), Some((3, 600.0, false)));
        assert_eq!(parse_spec("100:60:rec"), Some((100, 60.0, true)));
        for bad in ["", "3", "0:60", "3:-1", "3:nan", "3:60:x", "3:60:rec:1"] {
            assert_eq!(parse_spec(bad), None, "{bad}");
        }
    }
}
