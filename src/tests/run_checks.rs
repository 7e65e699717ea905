//! A run that knows when it has gone wrong, and starts that cannot be run:
//! the fall-through check against the ground under the robot, leaving the
//! terrain, the monitor's energy and joint watch, starts off the terrain or
//! inside an obstacle, and a `dt` beyond the force element's stable step.

use super::common;

use terrasim::scenario::Scenario;
use terrasim::sim::{SimError, World};

fn robot_at(x: f64, y: f64, torque: f64) -> String {
    common::robot_entry(
        "r0",
        x,
        y,
        0.0,
        &format!("{{ mode = \"torque\", torque = [{torque}, {torque}, {torque}, {torque}] }}"),
    )
}

fn text(terrain: &str, duration: f64, dt: f64, rest: &str) -> String {
    format!(
        r#"
name = "checks"
duration = {duration}
dt = {dt}
surface_library = "../terrain/surfaces.toml"
[terrain]
{terrain}
[surface]
default = "robot_dry"
{rest}
"#
    )
}

fn scenario(t: &str) -> Scenario {
    common::scenario("checks", t)
}

/// Step a world to the end; the first error, if any.
fn run(s: &Scenario) -> (World, Option<SimError>) {
    let mut w = World::build(s).unwrap();
    for _ in 0..s.ticks() {
        if let Err(e) = w.step() {
            return (w, Some(e));
        }
    }
    (w, None)
}

#[test]
fn a_terrain_far_below_zero_is_ground_not_a_fall() {
    // The whole field 200 m down (a step at x = -1000): before, a fixed
    // z < -100 m check called this a divergence at tick 1.
    let t = "kind = \"step\"\nsize = [100.0, 20.0]\nresolution = 11\nx = -1000.0\nheight = -200.0";
    let s = scenario(&text(t, 2.0, 1e-3, &robot_at(0.0, 0.0, 0.3)));
    let (w, e) = run(&s);
    assert!(e.is_none(), "{e:?}");
    // It drove (an analytic 0.3 N m per wheel start: well over 0.1 m in 2 s).
    assert!(w.root_pose(0).0.x > 0.5, "{:?}", w.root_pose(0).0);
}

#[test]
fn a_robot_rolling_down_a_45_degree_plane_has_not_fallen_through() {
    // Before: "fell through" at 2.37 s, 0.11 m above the ground.
    let t = "kind = \"plane\"\nsize = [400.0, 40.0]\ngrade = [1.0, 0.0]";
    let s = scenario(&text(t, 4.0, 1e-3, &robot_at(100.0, 0.0, 0.0)));
    let (w, e) = run(&s);
    assert!(e.is_none(), "{e:?}");
    let p = w.root_pose(0).0;
    // It rolled down: well below its start, and on the ground under it.
    assert!(p.x < 90.0, "{p:?}");
    assert!((p.z - p.x).abs() < 0.5, "{p:?} vs ground {}", p.x);
}

#[test]
fn leaving_the_terrain_stops_the_run_or_warns_as_the_scenario_says() {
    // A 20 m field, the robot 6 m from its edge at ~10 m/s.
    let t = "kind = \"flat\"\nsize = [20.0, 20.0]";
    let s = scenario(&text(t, 5.0, 1e-3, &robot_at(4.0, 0.0, 1.0)));
    let (w, e) = run(&s);
    match e {
        Some(SimError::Stopped { robot, what, .. }) => {
            assert_eq!(robot, "r0");
            assert!(what.contains("left the terrain"), "{what}");
            assert!(what.contains("x -10..10"), "{what}");
        }
        other => panic!("expected a stop, got {other:?}"),
    }
    assert!(w.root_pose(0).0.x > 10.0 && w.root_pose(0).0.x < 10.5);
    let warn = text(
        t,
        5.0,
        1e-3,
        &format!(
            "{}\n[monitor]\nleave_terrain = \"warn\"\n",
            robot_at(4.0, 0.0, 1.0)
        ),
    );
    let (w, e) = run(&scenario(&warn));
    assert!(e.is_none(), "{e:?}");
    let ws = &w.state.monitor.warnings;
    assert_eq!(ws.len(), 1, "{ws:?}");
    assert_eq!(ws[0].kind, "left_terrain");
    assert!(ws[0].worst > 1.0, "{ws:?}");
}

#[test]
fn starts_off_the_terrain_or_in_an_obstacle_are_errors_naming_the_robot() {
    let t = "kind = \"flat\"\nsize = [200.0, 40.0]";
    // x = 500 on a 200 m field (before: accepted and run).
    let e = World::build(&scenario(&text(t, 1.0, 1e-3, &robot_at(500.0, 0.0, 0.0))))
        .expect_err("an error");
    let msg = e.to_string();
    assert!(msg.contains("robot[0].position"), "{msg}");
    assert!(msg.contains("on the terrain"), "{msg}");
    // Half on: a wheel would stand beyond the edge at y = 20.
    let e = World::build(&scenario(&text(t, 1.0, 1e-3, &robot_at(0.0, 19.9, 0.0))))
        .expect_err("an error");
    assert!(e.to_string().contains("wheel"), "{e}");
    // An obstacle over the start (before: wheels carried ~4,400 N).
    let rest = format!(
        "{}\n[[obstacle]]\nshape = \"box\"\nposition = [0.3, 0.0]\nsize = [1.0, 1.0, 0.5]\n",
        robot_at(0.0, 0.0, 0.0)
    );
    let e = World::build(&scenario(&text(t, 1.0, 1e-3, &rest))).expect_err("an error");
    let msg = e.to_string();
    assert!(
        msg.contains("robot[0].position") && msg.contains("obstacle[0]"),
        "{msg}"
    );
    // Just clear of it: fine.
    let rest = format!(
        "{}\n[[obstacle]]\nshape = \"box\"\nposition = [1.5, 0.0]\nsize = [1.0, 1.0, 0.5]\n",
        robot_at(0.0, 0.0, 0.0)
    );
    World::build(&scenario(&text(t, 1.0, 1e-3, &rest))).unwrap();
}

#[test]
fn a_large_dt_is_substepped_to_the_stable_step_and_matches_the_1ms_run() {
    // straight_dry at 10 ms: before, thrown 6 m up, upside down, 12.6 m
    // instead of 52.2 m, with exit 0.
    let base = std::fs::read_to_string(common::repo("scenarios/straight_dry.toml")).unwrap();
    let at = |dt: f64| {
        let s = Scenario::parse(
            &base.replace("dt = 0.001", &format!("dt = {dt}")),
            &common::repo("scenarios/straight_dry.toml"),
        )
        .unwrap();
        let (w, e) = run(&s);
        assert!(e.is_none(), "dt {dt}: {e:?}");
        assert!(
            w.state.monitor.warnings.is_empty(),
            "{:?}",
            w.state.monitor.warnings
        );
        (
            w.root_pose(0).0,
            w.model.substeps,
            w.model.stable_step.clone(),
        )
    };
    let (p1, n1, stable) = at(0.001);
    let (p10, n10, _) = at(0.01);
    assert_eq!(n1, 1);
    assert_eq!(n10, (0.01 / stable.dt).ceil() as u32);
    // The issue's bound: within 1 % of the 1 ms run.
    let d1 = p1.x + 90.0;
    let d10 = p10.x + 90.0;
    assert!((d10 - d1).abs() < 0.01 * d1, "10 ms: {d10} m, 1 ms: {d1} m");
    assert!((p10.z - p1.z).abs() < 0.005, "z {} vs {}", p10.z, p1.z);
}

#[test]
fn the_stable_step_is_within_a_factor_three_of_the_real_limit() {
    // Forced to one substep: at 1.37x the stable step (within the
    // estimate's own 2x margin) the run agrees with the 1 ms run and no
    // wheel ever leaves the ground; at 2.75x (5 ms, where the plant was
    // measured to fail) the wheels bounce off the ground or the run stops.
    // So the estimate is safe and not needlessly small. (Both steps divide
    // the 100 Hz control period.)
    let base = std::fs::read_to_string(common::repo("scenarios/straight_dry.toml")).unwrap();
    let with = |dt: f64| {
        let text = base
            .replace("dt = 0.001", &format!("dt = {dt}"))
            .replace("duration = 10.0", "duration = 3.0");
        let s = Scenario::parse(&text, &common::repo("scenarios/straight_dry.toml")).unwrap();
        let mut w = unsplit(&s);
        assert_eq!(w.state.physics.integration_parameters.dt, dt);
        let (mut err, mut unloaded) = (None, 0usize);
        for _ in 0..s.ticks() {
            if let Err(e) = w.step() {
                err = Some(e);
                break;
            }
            unloaded += usize::from(w.state.robots[0].wheels.iter().any(|x| x.out.fz <= 0.0));
        }
        (
            w.root_pose(0).0,
            err,
            unloaded as f64 / s.ticks() as f64,
            w.model.stable_step.dt,
        )
    };
    let (p1, _, _, stable) = with(0.001);
    let (p, e, unloaded, _) = with(0.0025);
    assert!(
        0.0025 / stable < 2.0 && 0.005 / stable > 2.5,
        "stable step {stable}"
    );
    assert!(
        e.is_none() && unloaded == 0.0,
        "at 2.5 ms: {e:?}, unloaded {unloaded}"
    );
    assert!((p.x - p1.x).abs() < 0.01 * (p1.x + 90.0), "{p:?} vs {p1:?}");
    let (_, e, unloaded, _) = with(0.005);
    assert!(
        e.is_some() || unloaded > 0.1,
        "at 5 ms: stable, unloaded {unloaded}"
    );
}

#[test]
fn energy_from_nothing_stops_a_run_with_a_report() {
    // An unstable step forced past the substepping (10 ms on the tyre
    // springs): the monitor sees energy appear and stops the run.
    let base = std::fs::read_to_string(common::repo("scenarios/straight_dry.toml")).unwrap();
    let s = Scenario::parse(
        &base.replace("dt = 0.001", "dt = 0.01"),
        &common::repo("scenarios/straight_dry.toml"),
    )
    .unwrap();
    let mut w = unsplit(&s);
    let mut err = None;
    for _ in 0..s.ticks() {
        if let Err(e) = w.step() {
            err = Some(e);
            break;
        }
    }
    match err {
        Some(SimError::Stopped { what, time, .. }) => {
            assert!(what.contains("energy from nothing"), "{what}");
            assert!(time < 1.0, "{time}");
        }
        other => panic!("expected the monitor to stop it, got {other:?}"),
    }
    assert!(
        w.state
            .monitor
            .warnings
            .iter()
            .any(|x| x.kind == "energy_gain"),
        "{:?}",
        w.state.monitor.warnings
    );
}

#[test]
fn monitor_thresholds_are_validated() {
    let t = "kind = \"flat\"\nsize = [200.0, 40.0]";
    for (table, field) in [
        ("energy_warn = 0.0", "monitor.energy_warn"),
        (
            "energy_warn = 0.1\nenergy_stop = 0.05",
            "monitor.energy_stop",
        ),
        ("joint_warn_deg = nan", "monitor.joint_warn_deg"),
        ("joint_stop_deg = 0.5", "monitor.joint_stop_deg"),
        ("energy_floor_j = -1.0", "monitor.energy_floor_j"),
    ] {
        let text = text(
            t,
            1.0,
            1e-3,
            &format!("{}\n[monitor]\n{table}\n", robot_at(0.0, 0.0, 0.0)),
        );
        let e =
            Scenario::parse(&text, &common::repo("scenarios/checks.toml")).expect_err("an error");
        assert!(e.to_string().contains(field), "{table}: {e}");
    }
}

/// A run of `s` whose ticks are not split into substeps whatever the stable
/// step (to see what an unstable step does).
fn unsplit(s: &Scenario) -> World {
    let mut m = terrasim::sim::Model::compile(s).unwrap();
    m.substeps = 1;
    World::new(std::sync::Arc::new(m), None).unwrap()
}
