//! Studies: a plan is a pure function of its study and inputs; shards
//! partition the runs (a retried shard redoes nothing); the merge of the
//! shards' folders is byte for byte the merge of one local run; any run
//! can be rerun on its own from the manifest; results made from other
//! inputs are named.

mod common;

use std::path::PathBuf;

use terrasim::study::batch::{self, Shard};
use terrasim::study::manifest::{self, Manifest};
use terrasim::study::merge;
use terrasim::study::spec::StudySpec;

/// A small study of straight_dry: a grid of 3 torques x 2 surfaces, plus
/// 2 Latin-hypercube samples of the yaw, 2 seeds: 24 short runs.
const STUDY: &str = r#"
name = "tiny"
scenario = "../scenarios/straight_dry.toml"
set = ["duration=0.3"]
seeds = [1, 2]
[[parameter]]
path = "robot[0].drive.torque"
values = [0.1, 0.2, 0.3]
[[parameter]]
path = "surface.default"
values = ["robot_dry", "robot_wet"]
[[parameter]]
path = "robot[0].yaw_deg"
range = [-10.0, 10.0]
[sampling]
method = "latin_hypercube"
samples = 2
seed = 3
"#;

fn study(text: &str, name: &str) -> StudySpec {
    // Study files name their scenario relative to themselves: keep it in
    // the repository's studies/ folder for the relative paths to hold.
    let path = common::repo(&format!("studies/_test_{name}.toml"));
    std::fs::write(&path, text).unwrap();
    let s = StudySpec::load(&path);
    std::fs::remove_file(&path).unwrap();
    s.unwrap()
}

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("terrasim_study_{name}"));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn plan(name: &str) -> Manifest {
    manifest::plan(&study(STUDY, name)).unwrap()
}

#[test]
fn the_plan_is_deterministic_and_explicit() {
    let (a, b) = (plan("det_a"), plan("det_b"));
    assert_eq!(a, b);
    assert_eq!(
        serde_json::to_string(&a).unwrap(),
        serde_json::to_string(&b).unwrap()
    );
    assert_eq!(a.runs.len(), 3 * 2 * 2 * 2);
    assert_eq!(
        a.varied,
        [
            "robot[0].drive.torque",
            "surface.default",
            "robot[0].yaw_deg",
            "seed"
        ]
    );
    // First parameter slowest, seeds fastest; every override spelled out.
    let r = &a.runs[5];
    assert_eq!(r.params["robot[0].drive.torque"], "0.1");
    assert_eq!(r.params["surface.default"], "robot_wet");
    assert_eq!(r.seed, 2);
    assert!(
        r.overrides.contains(&"seed=2".to_string()),
        "{:?}",
        r.overrides
    );
    // The inputs: scenario, URDF, surface library, each hashed.
    let names: Vec<String> = a
        .inputs
        .iter()
        .map(|i| i.file.file_name().unwrap().to_string_lossy().into_owned())
        .collect();
    assert_eq!(names, ["straight_dry.toml", "robot.urdf", "surfaces.toml"]);
    // A study with a different value plans differently.
    let c = manifest::plan(&study(&STUDY.replace("0.3]", "0.4]"), "det_c")).unwrap();
    assert_ne!(c.runs, a.runs);
}

#[test]
fn a_study_that_varies_nothing_says_so() {
    let text = "name = \"same\"\nscenario = \"../scenarios/straight_dry.toml\"\n";
    let path = common::repo("studies/_test_same.toml");
    std::fs::write(&path, text).unwrap();
    let e = manifest::plan(&StudySpec::load(&path).unwrap())
        .unwrap_err()
        .to_string();
    std::fs::remove_file(&path).unwrap();
    assert!(
        e.contains("_test_same.toml") && e.contains("every run would be the same run"),
        "{e}"
    );
    // A bad parameter path names the parameter.
    let bad = STUDY.replace("path = \"surface.default\"", "path = \"surface..default\"");
    let path = common::repo("studies/_test_badpath.toml");
    std::fs::write(&path, bad).unwrap();
    let e = StudySpec::load(&path).unwrap_err().to_string();
    std::fs::remove_file(&path).unwrap();
    assert!(e.contains("parameter[1].path"), "{e}");
}

fn csv_of(m: &Manifest, dirs: &[PathBuf]) -> merge::Merged {
    merge::merge(m, dirs)
}

#[test]
fn shards_merge_to_the_local_result_byte_for_byte() {
    let m = plan("shards");
    let local = scratch("local");
    let r = batch::run_batch(&m, &local, None, 2, false, None).unwrap();
    assert_eq!((r.selected, r.ran, r.skipped, r.not_ok), (24, 24, 0, 0));
    let whole = csv_of(&m, std::slice::from_ref(&local));
    assert!(whole.missing.is_empty() && whole.not_ok.is_empty());
    assert_eq!(whole.csv.lines().count(), 25);
    // A figure per varied parameter (seed aside), mean within min..max.
    assert_eq!(whole.figures.len(), 3);
    for (_, panels) in &whole.figures {
        for (_, _, _, curves) in panels {
            let [mean, min, max] = [&curves[0].points, &curves[1].points, &curves[2].points];
            for i in 0..mean.len() {
                assert!(min[i].1 <= mean[i].1 && mean[i].1 <= max[i].1);
            }
        }
    }

    // Three shards in three folders, as three machines would: shard k from
    // Kubernetes' JOB_COMPLETION_INDEX with the count given.
    let dirs: Vec<PathBuf> = (0..3).map(|k| scratch(&format!("shard{k}"))).collect();
    let mut ran = 0;
    for (k, d) in dirs.iter().enumerate() {
        let index = k.to_string();
        let shard = Shard::from_env(
            |v| (v == "JOB_COMPLETION_INDEX").then(|| index.clone()),
            Some(3),
        )
        .unwrap()
        .unwrap();
        assert_eq!(shard, Shard { k, n: 3 });
        ran += batch::run_batch(&m, d, Some(shard), 1, false, None)
            .unwrap()
            .ran;
        // Merging before all shards are in names the missing runs.
        if k == 0 {
            let part = csv_of(&m, &dirs[..1]);
            assert_eq!(part.missing.len(), 16);
        }
    }
    assert_eq!(ran, 24, "every run exactly once over the shards");
    // A retried shard redoes nothing.
    let again = batch::run_batch(&m, &dirs[1], Some(Shard { k: 1, n: 3 }), 1, false, None).unwrap();
    assert_eq!((again.ran, again.skipped), (0, 8));
    let sharded = csv_of(&m, &dirs);
    assert_eq!(sharded.csv, whole.csv);
    assert_eq!(sharded.report, whole.report);
}

#[test]
fn any_run_reruns_alone_from_the_manifest_and_stale_results_are_named() {
    let m = plan("rerun");
    let root = scratch("rerun");
    let res = batch::run_one(&m, 7, &root, false, None).unwrap().unwrap();
    // The same run from the manifest and its index, by hand.
    let s = m.scenario_of(7).unwrap();
    let sum = terrasim::run::run(
        &s,
        &terrasim::run::RunOptions {
            out: scratch("rerun_by_hand"),
            ..Default::default()
        },
    )
    .unwrap();
    assert_eq!(terrasim::study::flatten::columns(&sum), res.metrics);
    assert_eq!(s.seed, m.runs[7].seed);
    // A result made from other inputs is not taken: the merge names it and
    // a batch redoes it.
    let path = batch::result_path(&root, 7);
    let text = std::fs::read_to_string(&path).unwrap();
    std::fs::write(&path, text.replace(&m.inputs_hash, "0000000000000000")).unwrap();
    let merged = merge::merge(&m, std::slice::from_ref(&root));
    assert_eq!(merged.mismatched, [7]);
    assert!(batch::existing(&root, &m, 7).is_none());
    assert!(
        merged.report.contains("Made from other inputs"),
        "{}",
        merged.report
    );
}

#[test]
fn a_changed_input_stops_a_batch() {
    let mut m = plan("changed");
    m.inputs[0].hash = "0123456789abcdef".into();
    let e = batch::run_batch(&m, &scratch("changed"), None, 1, false, None)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("straight_dry.toml") && e.contains("plan it again"),
        "{e}"
    );
}

#[test]
fn pods_of_an_indexed_job_run_their_shards_through_the_command() {
    // What a Kubernetes Indexed Job's pods do: the same command in each,
    // told apart only by JOB_COMPLETION_INDEX.
    let m = plan("k8s");
    let root = scratch("k8s");
    let manifest = root.join("manifest.json");
    m.save(&manifest).unwrap();
    for k in 0..2 {
        let out = std::process::Command::new(env!("CARGO_BIN_EXE_terrasim"))
            .args([
                "run",
                manifest.to_str().unwrap(),
                "--shards",
                "2",
                "--threads",
                "1",
            ])
            .env("JOB_COMPLETION_INDEX", k.to_string())
            .env_remove("SLURM_ARRAY_TASK_ID")
            .output()
            .unwrap();
        let text = String::from_utf8_lossy(&out.stdout);
        assert!(
            out.status.success(),
            "{text}{}",
            String::from_utf8_lossy(&out.stderr)
        );
        assert!(
            text.contains(&format!("shard {k}/2: 12 runs, 12 done now")),
            "{text}"
        );
    }
    let merged = merge::merge(&m, std::slice::from_ref(&root));
    assert!(merged.missing.is_empty(), "{:?}", merged.missing);
    let local = scratch("k8s_local");
    batch::run_batch(&m, &local, None, 2, false, None).unwrap();
    assert_eq!(merged.csv, merge::merge(&m, &[local]).csv);
}

#[test]
fn the_kubernetes_job_is_an_indexed_job_with_as_many_shards_as_completions() {
    let text = std::fs::read_to_string(common::repo("deploy/k8s/study-job.yaml")).unwrap();
    let field = |key: &str| -> String {
        text.lines()
            .map(str::trim)
            .find_map(|l| l.strip_prefix(&format!("{key}: ")))
            .unwrap_or_else(|| panic!("no `{key}:` in study-job.yaml"))
            .to_string()
    };
    assert_eq!(field("kind"), "Job");
    assert_eq!(field("apiVersion"), "batch/v1");
    assert_eq!(field("completionMode"), "Indexed");
    let completions = field("completions");
    let command = field("command");
    assert!(
        command.contains(&format!("\"--shards\", \"{completions}\"")),
        "the pods' --shards must equal completions ({completions}): {command}"
    );
    assert!(
        command.contains("\"run\", \"/study/manifest.json\""),
        "{command}"
    );
}

#[test]
fn an_interrupted_batch_keeps_what_is_done_and_writes_nothing_half_done() {
    // Ctrl-C before the batch starts a run: nothing is run or written, and
    // the batch says it was interrupted; running again does everything.
    let m = plan("interrupt");
    let root = scratch("interrupt");
    let flag = std::sync::Arc::new(std::sync::atomic::AtomicUsize::new(2));
    let r = batch::run_batch(&m, &root, None, 2, false, Some(flag)).unwrap();
    assert!(r.interrupted);
    assert_eq!(r.ran, 0);
    assert!(merge::merge(&m, std::slice::from_ref(&root)).missing.len() == 24);
    let again = batch::run_batch(&m, &root, None, 2, false, None).unwrap();
    assert_eq!((again.ran, again.skipped), (24, 0));
}
