//! An output folder holds one run: a second run into a folder in use is
//! refused, what an earlier run left is cleared, outputs appear only when
//! complete, and an interrupted run still writes a summary saying so and a
//! readable MCAP.

mod common;

use std::sync::Arc;
use std::sync::atomic::AtomicUsize;

use terrasim::run::{self, RunOptions};

fn scenario() -> terrasim::scenario::Scenario {
    common::flat_one_robot(
        "outputs",
        "robot_dry",
        "{ mode = \"torque\", torque = [0.2, 0.2, 0.2, 0.2] }",
        0.5,
        1e-3,
        4,
    )
}

fn out(name: &str) -> std::path::PathBuf {
    let d = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn opts(out: &std::path::Path, csv: bool) -> RunOptions {
    RunOptions {
        out: out.to_path_buf(),
        mcap: true,
        csv,
        ..Default::default()
    }
}

#[test]
fn a_folder_in_use_is_refused_and_a_stale_lock_taken_over() {
    let d = out("locked");
    std::fs::create_dir_all(&d).unwrap();
    // Process 1 is always alive: its lock holds.
    std::fs::write(d.join(".terrasim.lock"), "1").unwrap();
    let e = run::run(&scenario(), &opts(&d, false))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("locked") && e.contains("another run (process 1)"),
        "{e}"
    );
    assert!(!d.join("summary.json").exists());
    // A lock whose process is gone is taken over, and released at the end.
    std::fs::write(d.join(".terrasim.lock"), "4000000000").unwrap();
    run::run(&scenario(), &opts(&d, false)).unwrap();
    assert!(d.join("summary.json").exists() && !d.join(".terrasim.lock").exists());
}

#[test]
fn a_second_run_leaves_none_of_the_first_runs_outputs() {
    let d = out("mixed");
    run::run(&scenario(), &opts(&d, true)).unwrap();
    assert!(d.join("timeseries.csv").exists());
    std::fs::write(d.join("notes.txt"), "mine").unwrap();
    // The second run writes no CSV: the first run's must not stay beside
    // its summary; a user's own file stays.
    let s = run::run(&scenario(), &opts(&d, false)).unwrap();
    assert!(!d.join("timeseries.csv").exists());
    assert!(d.join("notes.txt").exists());
    let size = std::fs::metadata(d.join("run.mcap")).unwrap().len();
    assert_eq!(s.mcap_bytes, size, "the summary quotes this run's MCAP");
    // No partial file is left once the run is done.
    let partial = std::fs::read_dir(&d)
        .unwrap()
        .filter(|e| {
            e.as_ref()
                .unwrap()
                .file_name()
                .to_string_lossy()
                .ends_with(".part")
        })
        .count();
    assert_eq!(partial, 0);
}

#[test]
fn an_interrupted_run_says_when_and_leaves_a_readable_mcap() {
    let d = out("interrupted");
    let flag = Arc::new(AtomicUsize::new(15));
    let s = run::run(
        &scenario(),
        &RunOptions {
            interrupt: Some(flag),
            ..opts(&d, false)
        },
    )
    .unwrap();
    let i = s.interrupted.expect("interrupted");
    assert_eq!((i.signal, i.ticks), (15, 0));
    let text = std::fs::read_to_string(d.join("summary.json")).unwrap();
    assert!(
        text.contains("\"interrupted\"") && text.contains("\"signal\": 15"),
        "{text}"
    );
    // The MCAP is closed properly: its summary section and footer read.
    let bytes = std::fs::read(d.join("run.mcap")).unwrap();
    let summary = mcap::Summary::read(&bytes)
        .unwrap()
        .expect("a summary section");
    assert!(!summary.channels.is_empty());
    // A run not interrupted says nothing of it.
    let d = out("whole");
    run::run(&scenario(), &opts(&d, false)).unwrap();
    let text = std::fs::read_to_string(d.join("summary.json")).unwrap();
    assert!(!text.contains("interrupted"), "{text}");
}

#[test]
fn torques_beyond_the_motor_are_reported_once_not_clamped_silently() {
    let s = common::flat_one_robot(
        "beyond",
        "robot_dry",
        "{ mode = \"torque\", torque = [1000.0, 1.0, 1.0, 1.0] }",
        0.2,
        1e-3,
        4,
    );
    let w = terrasim::sim::Sim::build(&s).unwrap();
    let beyond: Vec<_> = w
        .warnings()
        .iter()
        .filter(|x| x.kind == "drive_beyond_motor")
        .collect();
    assert_eq!(beyond.len(), 1, "{:?}", w.warnings());
    assert_eq!(beyond[0].worst, 1000.0);
    assert!(
        beyond[0].detail.contains("robot[0].drive.torque") && beyond[0].detail.contains("1.946"),
        "{}",
        beyond[0].detail
    );
    // Within the limit: no word.
    let s = scenario();
    let w = terrasim::sim::Sim::build(&s).unwrap();
    assert!(w.warnings().is_empty(), "{:?}", w.warnings());
}

#[test]
fn an_mcap_cut_short_as_by_sigkill_gives_back_every_complete_chunk() {
    // A run killed mid-way leaves run.mcap.part without its summary and
    // footer. Cut a finished recording at 60 %: the streaming reader (magic
    // at the end not required) returns messages up to the cut's last whole
    // chunk, in order, then stops with an error rather than garbage.
    let d = out("cut");
    let s = common::flat_one_robot(
        "cut",
        "robot_dry",
        "{ mode = \"torque\", torque = [0.2, 0.2, 0.2, 0.2] }",
        5.0,
        1e-3,
        4,
    );
    run::run(&s, &opts(&d, false)).unwrap();
    let bytes = std::fs::read(d.join("run.mcap")).unwrap();
    let all = mcap::MessageStream::new(&bytes).unwrap().count();
    let cut = &bytes[..bytes.len() * 6 / 10];
    let opts = mcap::read::Options::IgnoreEndMagic.into();
    let mut recovered = 0;
    let mut last_time = 0;
    for m in mcap::MessageStream::new_with_options(cut, opts).unwrap() {
        match m {
            Ok(m) => {
                assert!(m.log_time >= last_time, "in order");
                last_time = m.log_time;
                recovered += 1;
            }
            Err(_) => break,
        }
    }
    eprintln!("recovered {recovered} of {all} messages from 60 % of the file");
    // Most of the first 60 % of the file comes back (chunks are ~1 MB or
    // less), none of what lay beyond the cut.
    assert!(
        recovered > all / 3 && recovered < all,
        "{recovered} of {all}"
    );
}
