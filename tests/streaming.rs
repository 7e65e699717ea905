//! Memory flat in run length: a run keeps a bounded, evenly thinned history
//! for its plots, while the figures of summary.json are streamed over every
//! record sample. The reference here is the pre-streaming definition: the
//! same figures computed at the end from a history that kept every sample.

mod common;

use terrasim::metrics::{EstimationSummary, History, score};
use terrasim::run::{RunOptions, run_with_history};
use terrasim::scenario::{DriveSpec, Scenario};
use terrasim::sim::Sim;

/// Formation control, slip control and an EKBF on three robots: every
/// streamed figure is exercised; 60 s at 100 Hz is 6001 record samples,
/// more than a history keeps.
fn scenario() -> Scenario {
    Scenario::load(&common::repo("scenarios/fig10_on_ekbf.toml")).unwrap()
}

#[test]
fn streamed_scores_equal_the_scores_of_the_whole_history() {
    let s = scenario();
    let out = std::env::temp_dir().join("terrasim_streaming");
    let (summary, thinned, diverged) = run_with_history(
        &s,
        &RunOptions {
            out,
            ..Default::default()
        },
    )
    .unwrap();
    assert!(diverged.is_none());

    // The same run again, keeping every record sample.
    let mut w = Sim::build(&s).unwrap();
    let mut full = History::unbounded(&w);
    full.record(&w);
    for _ in 0..s.ticks() {
        w.step().unwrap();
        if w.tick().is_multiple_of(s.record_every()) {
            full.record(&w);
        }
    }
    assert_eq!(full.t.len(), 6001);
    let team: Vec<usize> = (0..s.robot.len())
        .filter(|&k| matches!(s.robot[k].drive, DriveSpec::Formation {}))
        .collect();
    let f = s.formation.as_ref().unwrap();
    // Bit-identical: the same samples in the same order.
    assert_eq!(summary.formation, Some(score(&full, f, &s.metrics, &team)));
    let est: Vec<_> = full
        .robots
        .iter()
        .map(|r| EstimationSummary::of(&r.name, &r.estimate))
        .collect();
    assert_eq!(est.len(), 3);
    assert_eq!(summary.estimation, est);

    // The plots' history: thinned to within its capacity, evenly spaced,
    // each kept sample one of the full history's.
    assert!(thinned.t.len() <= thinned.capacity && thinned.t.len() >= thinned.capacity / 2);
    assert!(thinned.stride >= 2, "stride {}", thinned.stride);
    for (i, &t) in thinned.t.iter().enumerate() {
        assert_eq!(t, full.t[i * thinned.stride]);
        assert_eq!(thinned.robots[1].x[i], full.robots[1].x[i * thinned.stride]);
    }
    for r in &thinned.robots {
        assert_eq!(r.estimate.len(), r.estimate_t.len());
        let k = full.t.iter().position(|&t| t == r.estimate_t[0]).unwrap();
        let full_r = full.robots.iter().find(|f| f.name == r.name).unwrap();
        let off = full.t.len() - full_r.estimate.len();
        assert_eq!(r.estimate[0], full_r.estimate[k - off]);
    }
}
