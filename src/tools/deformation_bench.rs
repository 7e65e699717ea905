//! `terrasim bench --deformation`: what soil memory costs. The bundled
//! `ruts_4wd` run (4WD on dry sand) with `[deformation]` on and off,
//! alternated run by run in this process so the machine's drift falls on
//! both alike; one thread, no recording.

use std::path::Path;
use std::time::Instant;

use serde::Serialize;

use crate::scenario::{Override, Scenario};
use crate::sim::World;
use crate::tools::bench::median;

/// The figures of `bench --deformation`.
#[derive(Clone, Debug, Serialize)]
pub(crate) struct DeformationFigures {
    /// Simulated seconds per run.
    pub seconds: f64,
    /// Runs of each kind.
    pub runs: usize,
    /// Simulated s per wall s, deformation off (median).
    pub rtf_off: f64,
    /// Simulated s per wall s, deformation on (median).
    pub rtf_on: f64,
    /// Median over paired runs of wall time on / off.
    pub cost_ratio: f64,
    /// Nodes the last run with deformation touched.
    pub touched_nodes: usize,
    /// Bytes its tiles hold per touched node.
    pub bytes_per_node: f64,
    /// Node spacing, m.
    pub spacing_m: f64,
}

/// Run the case `runs` times each way, `seconds` simulated per run.
pub(crate) fn measure(
    repo: &Path,
    runs: usize,
    seconds: f64,
) -> Result<DeformationFigures, crate::run::RunError> {
    let file = repo.join("scenarios/ruts_4wd.toml");
    let load = |on: bool| -> Result<Scenario, crate::run::RunError> {
        let sets = [
            format!("duration={seconds}"),
            format!("deformation.enabled={on}"),
        ]
        .iter()
        .map(|s| Override::parse(s).expect("fixed override text"))
        .collect::<Vec<_>>();
        Ok(Scenario::load_with(&file, &sets)?)
    };
    let (on, off) = (load(true)?, load(false)?);
    let (mut rtf, mut ratio) = ([Vec::new(), Vec::new()], Vec::new());
    let mut last = None;
    for _ in 0..runs.max(1) {
        let mut wall = [0.0; 2];
        for (k, s) in [&off, &on].into_iter().enumerate() {
            let mut w = World::build(s)?;
            let t0 = Instant::now();
            for _ in 0..s.ticks() {
                w.step()?;
            }
            wall[k] = t0.elapsed().as_secs_f64();
            rtf[k].push(w.time() / wall[k]);
            if k == 1 {
                last = w.state.ruts.as_ref().map(|m| (m.stats(), m.spacing()));
            }
        }
        ratio.push(wall[1] / wall[0]);
    }
    let (stats, spacing) = last.expect("deformation on has a rut map");
    Ok(DeformationFigures {
        seconds,
        runs: runs.max(1),
        rtf_off: median(&rtf[0]),
        rtf_on: median(&rtf[1]),
        cost_ratio: median(&ratio),
        touched_nodes: stats.touched_nodes,
        bytes_per_node: stats.bytes as f64 / stats.touched_nodes.max(1) as f64,
        spacing_m: spacing,
    })
}
