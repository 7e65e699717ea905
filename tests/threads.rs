//! Threads within a run change who computes, never what: a run's MCAP and
//! CSVs are byte-identical for 1, 2 and 3 simulation threads, on the runs
//! whose per-robot work goes side by side on threads: formation control
//! (controllers and the neighbour search), the estimator feed (sensors and
//! filters), soil that keeps its ruts (robots pressing the same soil), and
//! a team of 100 (every stage split across the threads).

use std::path::{Path, PathBuf};

use terrasim::run::{self, RunOptions};
use terrasim::scenario::{Override, Scenario};

fn scenario(name: &str, duration: f64) -> Scenario {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("scenarios/{name}.toml"));
    let set = Override::parse(&format!("duration={duration}")).expect("override");
    Scenario::load_with(&path, &[set]).expect("bundled scenario")
}

/// The files of a run on `threads` threads, by name.
fn outputs(s: &Scenario, threads: usize) -> Vec<(String, Vec<u8>)> {
    let out: PathBuf =
        Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("threads_{}_{threads}", s.name));
    let _ = std::fs::remove_dir_all(&out);
    let summary = run::run(
        s,
        &RunOptions {
            out: out.clone(),
            mcap: true,
            csv: true,
            threads: Some(threads),
            ..Default::default()
        },
    )
    .unwrap_or_else(|e| panic!("{} on {threads} threads: {e}", s.name));
    assert!(summary.diverged.is_none());
    ["run.mcap", "timeseries.csv", "wheels.csv"]
        .iter()
        .map(|f| {
            let bytes = std::fs::read(out.join(f)).unwrap_or_else(|e| panic!("{f}: {e}"));
            (f.to_string(), bytes)
        })
        .collect()
}

fn same_bytes_for_1_2_and_3_threads(name: &str, duration: f64) {
    let s = scenario(name, duration);
    let one = outputs(&s, 1);
    assert!(
        one.iter().all(|(_, b)| b.len() > 1000),
        "{name}: outputs written"
    );
    for threads in [2, 3] {
        for ((file, a), (_, b)) in one.iter().zip(outputs(&s, threads)) {
            let first = a.iter().zip(&b).position(|(x, y)| x != y);
            assert!(
                a.len() == b.len() && first.is_none(),
                "{name}: {file} on {threads} threads differs from 1 thread \
                 ({} against {} bytes, first difference at byte {first:?})",
                b.len(),
                a.len()
            );
        }
    }
}

#[test]
fn formation_with_estimates_is_the_same_on_every_thread_count() {
    same_bytes_for_1_2_and_3_threads("fig10_on_ekbf", 3.0);
}

#[test]
fn ruts_pressed_by_a_team_are_the_same_on_every_thread_count() {
    same_bytes_for_1_2_and_3_threads("ruts_formation", 3.0);
}

#[test]
fn a_team_of_100_is_the_same_on_every_thread_count() {
    same_bytes_for_1_2_and_3_threads("formation_100", 1.0);
}

#[test]
fn zero_threads_is_refused_by_name() {
    let s = scenario("straight_dry", 0.01);
    let mut w = terrasim::sim::Sim::build(&s).expect("world");
    let e = w.set_threads(0).expect_err("zero threads").to_string();
    assert!(
        e.contains("0 simulation thread") && e.contains("at least one"),
        "{e}"
    );
    // The world still steps, on the one thread it had.
    assert_eq!(w.threads(), 1);
    w.step().expect("steps");
    w.set_threads(3).expect("three threads");
    assert_eq!(w.threads(), 3);
    w.step().expect("steps on three");
}
