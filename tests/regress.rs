//! The project's physics regression test: every bundled scenario against
//! its golden result in regress/golden (`terrasim regress`), and a
//! deliberately perturbed parameter failing with a message that names the
//! figure, both values and the time the trace left its band.

mod common;

use terrasim::study::regress::{self, Case, Suite};

fn bundled() -> Suite {
    Suite::load(&common::repo("regress/bundled.toml")).unwrap()
}

#[test]
fn every_bundled_scenario_matches_its_golden() {
    let suite = bundled();
    let outcomes = regress::run(&suite, false, 2).unwrap();
    let scenarios = std::fs::read_dir(common::repo("scenarios"))
        .unwrap()
        .filter(|e| {
            e.as_ref()
                .unwrap()
                .path()
                .extension()
                .is_some_and(|x| x == "toml")
        })
        .count();
    assert!(scenarios >= 28);
    assert_eq!(outcomes.len(), scenarios, "one case per bundled scenario");
    let failed: Vec<String> = outcomes
        .iter()
        .filter(|o| !o.failures.is_empty())
        .map(|o| format!("{}:\n  {}", o.name, o.failures.join("\n  ")))
        .collect();
    assert!(
        failed.is_empty(),
        "regressions (if deliberate: cargo run --release -- regress --bless):\n{}",
        failed.join("\n")
    );
}

#[test]
fn a_perturbed_parameter_fails_readably() {
    // straight_dry with 20 % more torque, against straight_dry's golden.
    let mut suite = bundled();
    suite.scenarios.clear();
    suite.case = vec![Case {
        scenario: "../scenarios/straight_dry.toml".into(),
        name: Some("straight_dry".into()),
        set: vec!["robot[0].drive.torque=0.36".into()],
    }];
    let outcomes = regress::run(&suite, false, 1).unwrap();
    let f = &outcomes[0].failures;
    let text = f.join("\n");
    assert!(
        f.iter().any(|l| l.starts_with("r0.distance_m = ")
            && l.contains("against golden")
            && l.contains("%)")),
        "{text}"
    );
    assert!(
        f.iter()
            .any(|l| l.contains("robot r0: x leaves its band at t = 1 s")),
        "{text}"
    );
    let xml = regress::junit("perturbed", &outcomes);
    assert!(xml.contains("tests=\"1\" failures=\"1\""), "{xml}");
    assert!(xml.contains("<failure message=\""), "{xml}");
    assert!(!xml.contains("<failure message=\"\""), "{xml}");
}
