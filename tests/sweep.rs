//! `terrasim sweep`: runs differ by seed and moved starts as specified,
//! are reproducible, and bad input is a clear error.

mod common;

use terrasim::scenario::Scenario;
use terrasim::study::sweep::{self, SweepError, SweepSpec};

fn short(name: &str, seconds: f64) -> Scenario {
    let mut s = Scenario::load(&common::repo(&format!("scenarios/{name}.toml"))).unwrap();
    s.duration = seconds;
    s
}

#[test]
fn runs_take_consecutive_seeds_and_starts_within_the_disc_reproducibly() {
    let s = short("fig9_on_robust", 2.0);
    let spec = SweepSpec {
        runs: 3,
        jitter: 0.8,
        threads: 2,
    };
    let out = std::env::temp_dir().join("terrasim_sweep_test");
    let a = sweep::run(&s, &spec, &out).unwrap();
    assert_eq!(a.len(), 3);
    for (k, r) in a.iter().enumerate() {
        assert_eq!((r.index, r.seed), (k, s.seed + k as u64));
        assert_eq!(r.offsets.len(), s.robot.len());
        assert!(
            r.offsets.iter().all(|d| d[0].hypot(d[1]) <= 0.8),
            "{:?}",
            r.offsets
        );
        assert_eq!(r.metrics.robots.len(), 3);
    }
    // Different runs, different starts; the same sweep again, the same
    // scores (one thread this time: the order of work must not matter).
    assert_ne!(a[0].offsets, a[1].offsets);
    let b = sweep::run(&s, &SweepSpec { threads: 1, ..spec }, &out).unwrap();
    assert_eq!(a, b);
    // Without jitter, run 0 is the plain run of the scenario.
    let c = sweep::run(
        &s,
        &SweepSpec {
            jitter: 0.0,
            runs: 1,
            ..spec
        },
        &out,
    )
    .unwrap();
    assert!(c[0].offsets.iter().all(|d| *d == [0.0, 0.0]));
    let plain = terrasim::run::run(
        &s,
        &terrasim::run::RunOptions {
            out: out.join("plain"),
            ..Default::default()
        },
    )
    .unwrap();
    assert_eq!(Some(c[0].metrics.clone()), plain.formation);
    // The text and the CSV carry every run and robot.
    assert_eq!(sweep::csv(&a).lines().count(), 1 + 3 * 3);
    assert!(sweep::describe(&a).contains("settled in"));
}

#[test]
fn bad_sweeps_are_clear_errors() {
    let out = std::env::temp_dir().join("terrasim_sweep_bad");
    let spec = SweepSpec {
        runs: 2,
        jitter: 0.0,
        threads: 1,
    };
    // No formation to score.
    let e = sweep::run(&short("straight_dry", 1.0), &spec, &out).unwrap_err();
    assert!(
        matches!(e, SweepError::NoFormation { .. }) && e.to_string().contains("straight_dry.toml"),
        "{e}"
    );
    // Moved starts that break the scenario (here: starts up to 160 m from
    // the leader, beyond its well's 150 m range) are caught before any
    // run, naming the run, its seed and the field.
    let e = match sweep::run(
        &short("fig9_on_robust", 1.0),
        &SweepSpec {
            jitter: 60.0,
            runs: 10,
            ..spec
        },
        &out,
    ) {
        Err(e) => e,
        Ok(r) => panic!("{} runs accepted", r.len()),
    };
    assert!(
        matches!(e, SweepError::Jitter { .. })
            && e.to_string().contains("leader_well.range")
            && e.to_string().contains("seed"),
        "{e}"
    );
    let e = sweep::run(
        &short("fig9_on_robust", 1.0),
        &SweepSpec {
            jitter: f64::NAN,
            ..spec
        },
        &out,
    )
    .unwrap_err();
    assert!(e.to_string().contains("jitter"), "{e}");
}
