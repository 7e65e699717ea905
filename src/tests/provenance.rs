//! Runs that describe themselves: every MCAP carries the `terrasim`
//! metadata record and its inputs as attachments, and a rerun from the
//! MCAP alone gives a byte-identical MCAP.

use super::common;

use terrasim::record::provenance;
use terrasim::run::{RunOptions, run};
use terrasim::scenario::{Override, Scenario};

fn recorded(dir: &str) -> (std::path::PathBuf, Scenario) {
    let sets: Vec<Override> = ["duration=2", "formation.slip_pid.kp=1.5"]
        .iter()
        .map(|s| Override::parse(s).unwrap())
        .collect();
    let mut s = Scenario::load_with(&common::repo("scenarios/fig10_on_ekbf.toml"), &sets).unwrap();
    s.seed = 7;
    let out = std::env::temp_dir().join(dir);
    run(
        &s,
        &RunOptions {
            out: out.clone(),
            mcap: true,
            ..Default::default()
        },
    )
    .unwrap();
    (out.join("run.mcap"), s)
}

#[test]
fn the_mcap_names_its_inputs_and_reruns_byte_identically() {
    let (mcap_path, s) = recorded("terrasim_prov_a");
    let bytes = std::fs::read(&mcap_path).unwrap();
    let summary = mcap::Summary::read(&bytes).unwrap().unwrap();
    let meta = summary
        .metadata_indexes
        .iter()
        .find(|m| m.name == "terrasim")
        .expect("a terrasim metadata record");
    let meta = mcap::read::metadata(&bytes, meta).unwrap().metadata;
    assert_eq!(meta["scenario"], "fig10_on_ekbf");
    assert_eq!(meta["seed"], "7");
    assert_eq!(meta["dt"], "0.001");
    assert_eq!(meta["terrasim_version"], env!("CARGO_PKG_VERSION"));
    assert_eq!(
        meta["overrides"],
        r#"["duration=2","formation.slip_pid.kp=1.5"]"#
    );
    // Every input attached with its exact bytes, under the scenario's names.
    let mut names = Vec::new();
    for a in &summary.attachment_indexes {
        let at = mcap::read::attachment(&bytes, a).unwrap();
        let on_disk = if a.name == "scenario.toml" {
            std::fs::read(&s.file).unwrap()
        } else {
            std::fs::read(s.resolve(std::path::Path::new(&a.name))).unwrap()
        };
        assert_eq!(at.data.as_ref(), on_disk.as_slice(), "{}", a.name);
        names.push(a.name.clone());
    }
    for want in ["scenario.toml", "../robot.urdf", "../terrain/surfaces.toml"] {
        assert!(names.iter().any(|n| n == want), "{want} not in {names:?}");
    }
    assert!(
        names.iter().any(|n| n.ends_with(".json")),
        "the gain file: {names:?}"
    );

    // The rerun, from the MCAP alone.
    let scratch = std::env::temp_dir().join("terrasim_prov_scratch");
    let _ = std::fs::remove_dir_all(&scratch);
    let again = provenance::scenario_from(&mcap_path, &scratch).unwrap();
    assert_eq!(again.seed, 7);
    let out = std::env::temp_dir().join("terrasim_prov_b");
    run(
        &again,
        &RunOptions {
            out: out.clone(),
            mcap: true,
            ..Default::default()
        },
    )
    .unwrap();
    assert!(
        std::fs::read(out.join("run.mcap")).unwrap() == bytes,
        "rerun MCAP differs"
    );
}

#[test]
fn recordings_that_cannot_be_rerun_say_why() {
    let (mcap_path, _) = recorded("terrasim_prov_c");
    let bytes = std::fs::read(&mcap_path).unwrap();
    // Cut short, as a killed run leaves it: no summary section.
    let cut = std::env::temp_dir().join("terrasim_prov_cut.mcap");
    std::fs::write(&cut, &bytes[..bytes.len() * 6 / 10]).unwrap();
    let scratch = std::env::temp_dir().join("terrasim_prov_scratch_c");
    let e = provenance::scenario_from(&cut, &scratch)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("terrasim_prov_cut.mcap") && e.contains("cannot rerun"),
        "{e}"
    );
    // Not an MCAP at all.
    let junk = std::env::temp_dir().join("terrasim_prov_junk.mcap");
    std::fs::write(&junk, b"hello").unwrap();
    let e = provenance::scenario_from(&junk, &scratch)
        .unwrap_err()
        .to_string();
    assert!(e.contains("MCAP magic"), "{e}");
}
