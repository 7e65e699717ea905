//! Every bundled scenario and robot file is valid, and every scenario runs
//! its first simulated second without diverging.

mod common;

use terrasim::run::{Checked, check};
use terrasim::sim::World;

#[test]
fn every_bundled_scenario_validates_builds_and_runs_a_second() {
    let mut n = 0;
    for e in std::fs::read_dir(common::repo("scenarios")).unwrap() {
        let p = e.unwrap().path();
        if p.extension().is_none_or(|x| x != "toml") {
            continue;
        }
        let Checked::Scenario(s) = check(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
        else {
            panic!("{} is not a scenario", p.display());
        };
        let mut w = World::build(&s).unwrap();
        for _ in 0..(1.0 / s.dt) as u64 {
            w.step().unwrap_or_else(|e| panic!("{}: {e}", p.display()));
        }
        // The run's own monitor has nothing to say about a bundled run
        // (energy from nothing, pivots past their limits, off the terrain).
        assert!(
            w.monitor.warnings.is_empty(),
            "{}: {:?}",
            p.display(),
            w.monitor.warnings
        );
        n += 1;
    }
    // The 27 bundled scenarios (a missing one fails here).
    assert!(n >= 27, "found {n} scenarios");
    for u in ["robot.urdf", "robot_2wd.urdf"] {
        assert!(matches!(
            check(&common::repo(u)).unwrap(),
            Checked::Robot(_)
        ));
    }
}
