//! Regression tests of the paper's claims (Ray et al. 2006, Figs 4, 5, 9,
//! 10 and Table III; the values each test states), on the bundled scenarios run
//! in the full 3D simulation. Each threshold says why it is what it is.

mod common;

use std::collections::HashMap;
use std::sync::OnceLock;

use terrasim::metrics::FormationMetrics;
use terrasim::run::{RunOptions, run};
use terrasim::scenario::Scenario;

const RUNS: [&str; 16] = [
    "fig4_high",
    "fig4_low",
    "fig5_high",
    "fig5_low",
    "fig9_off_robust",
    "fig9_on_robust",
    "fig10_off_robust",
    "fig10_on_robust",
    "formation_obstacles",
    "formation_bumps",
    "fig5_low_ekbf",
    "fig10_on_ekbf",
    "fig9_off",
    "fig9_on",
    "fig10_off",
    "fig10_on",
];

/// Bundled scenario `name` run with its flanking robots' start shifted by
/// `shift` (see [`SHIFTS`]; 0: as bundled).
fn run_shifted(name: &str, shift: f64) -> FormationMetrics {
    run_variant(name, shift, None)
}

/// `name` with its flanking robots shifted by `shift` and, if given, its
/// noise seed replaced.
fn run_variant(name: &str, shift: f64, seed: Option<u64>) -> FormationMetrics {
    let mut s = Scenario::load(&common::repo(&format!("scenarios/{name}.toml"))).unwrap();
    if let Some(seed) = seed {
        s.seed = seed;
    }
    for r in &mut s.robot {
        match r.name.as_str() {
            "left" => r.position[1] += shift,
            "right" => r.position[1] += shift / 2.0,
            _ => {}
        }
    }
    let opts = RunOptions {
        out: std::env::temp_dir().join(format!("terrasim_claims_{name}_{shift}_{seed:?}")),
        ..Default::default()
    };
    run(&s, &opts)
        .unwrap_or_else(|e| panic!("{name} shifted {shift}, seed {seed:?}: {e}"))
        .formation
        .expect("a formation run")
}

/// Every run once per test binary (the tests share them).
fn metrics(name: &str) -> &'static FormationMetrics {
    static ALL: OnceLock<HashMap<&'static str, FormationMetrics>> = OnceLock::new();
    let all = ALL.get_or_init(|| {
        std::thread::scope(|sc| {
            let jobs: Vec<_> = RUNS
                .iter()
                .map(|&n| sc.spawn(move || (n, run_shifted(n, 0.0))))
                .collect();
            jobs.into_iter().map(|j| j.join().unwrap()).collect()
        })
    });
    &all[name]
}

fn single(name: &str) -> &'static terrasim::metrics::RobotMetrics {
    &metrics(name).robots[0]
}

#[test]
fn fig4_low_adhesion_overshoots_far_more_than_high() {
    // Fig. 4: the gains tuned on high adhesion are well damped there and
    // overshoot by ~10 m on low adhesion. Measured: 0.0 m and 9.46 m. High
    // adhesion: at most 0.5 m (5 % of h0; the 100 Hz record at 10 m/s
    // resolves 0.1 m); fails if the dissipation is halved (the 13000 ->
    // 6000 sweep gave 12.8 m on dry). Low: 5-15 m, the paper's ~10 m within
    // a factor of 2 (robot_wet is a calibration, not the paper's unknown
    // tyre data), and at least 5 m more than on high adhesion.
    let (hi, lo) = (single("fig4_high"), single("fig4_low"));
    assert!(hi.overshoot_m <= 0.5, "high adhesion overshoot {hi:?}");
    assert!(
        lo.overshoot_m >= hi.overshoot_m + 5.0,
        "low {lo:?} vs high {hi:?}"
    );
    assert!((5.0..=15.0).contains(&lo.overshoot_m), "{lo:?}");
    assert!(
        lo.settling_s.unwrap() > hi.settling_s.unwrap(),
        "longer settling on low adhesion"
    );
}

#[test]
fn fig5_slip_control_cuts_the_low_adhesion_overshoot_and_leaves_high_alone() {
    // Fig. 5: slip control roughly halves the low-adhesion overshoot
    // (threshold 0.6x: "halved" with a margin for the reading of the figure)
    // and leaves the high-adhesion maneuver as it was: settling time and
    // peak speed within 10 %, overshoot within 0.1 h0 (a relative 10 % of a
    // sub-metre overshoot is below what the 50 Hz record resolves).
    let (off, on) = (single("fig4_low"), single("fig5_low"));
    assert!(
        on.overshoot_m <= 0.6 * off.overshoot_m,
        "on {on:?} vs off {off:?}"
    );
    let (a, b) = (single("fig4_high"), single("fig5_high"));
    let rel = |x: f64, y: f64| (x - y).abs() / x.abs().max(1e-9);
    assert!(
        rel(a.settling_s.unwrap(), b.settling_s.unwrap()) < 0.1,
        "{a:?} {b:?}"
    );
    assert!(rel(a.peak_speed_mps, b.peak_speed_mps) < 0.1, "{a:?} {b:?}");
    assert!(
        (a.overshoot_m - b.overshoot_m).abs() < 0.1 * metrics("fig4_high").h0_m,
        "{a:?} {b:?}"
    );
    // "The maneuver takes ~15 s on either surface": both settle within 20 s.
    for n in ["fig5_high", "fig5_low"] {
        assert!(single(n).settling_s.unwrap() < 20.0, "{n}: {:?}", single(n));
    }
}

#[test]
fn high_adhesion_peak_speeds_are_the_papers_10_to_11_m_s() {
    // Fig. 4 and Table III: 10-11.2 m/s peaks on high adhesion, every robot
    // of Fig. 9 (measured: 10.5 m/s single robot, 11.0 m/s Fig. 9). Band:
    // the paper's 10-11.2 m/s less 0.5 m/s below (the reading of its
    // figures), and above, the motor's no-load speed 155 rad/s x 0.075 m
    // = 11.625 m/s, which no robot may pass. Fails if the no-load speed is
    // 20 % low (a 9.3 m/s cap) or 20 % high (checked: the peaks pass the
    // bound).
    let band = 9.5..=11.625;
    for n in ["fig4_high", "fig5_high"] {
        let r = single(n);
        assert!(band.contains(&r.peak_speed_mps), "{n}: {r:?}");
    }
    for n in ["fig9_off_robust", "fig9_on_robust"] {
        for r in &metrics(n).robots {
            assert!(band.contains(&r.peak_speed_mps), "{n}: {r:?}");
        }
    }
}

#[test]
fn slip_control_cuts_the_centre_robots_low_adhesion_overshoot() {
    // Table III: slip control improves the centre robot's overshoot on low
    // adhesion (15.7 -> 12.5 m in the paper); at least a 20 % cut (ours:
    // 10.0 -> 3.2 m), so a change of a few samples cannot pass it by luck.
    let centre = |n: &str| {
        metrics(n)
            .robots
            .iter()
            .find(|r| r.name == "centre")
            .unwrap()
            .overshoot_m
    };
    assert!(centre("fig10_on_robust") < 0.8 * centre("fig10_off_robust"));
}

/// Two robots touch only if their roots come within twice the robot's
/// bounding radius (~0.38 m: half the 0.44 m track plus half a tyre width,
/// by half the wheelbase plus a wheel radius); 1 m leaves room for the
/// 50 Hz record missing the closest instant (0.2 m at 10 m/s).
fn assert_no_contact(names: &[&str]) {
    for &n in names {
        for r in &metrics(n).robots {
            // Every robot of these runs has neighbours: the metric must exist.
            let d = r
                .min_robot_distance_m
                .unwrap_or_else(|| panic!("{n}: no closest-approach metric for {}", r.name));
            assert!(d > 1.0, "{n}: {r:?}");
        }
    }
}

#[test]
fn no_two_robots_touch_in_the_formation_scenarios_that_keep_control() {
    assert_no_contact(&[
        "fig9_off_robust",
        "fig9_on_robust",
        "fig10_on_robust",
        "formation_obstacles",
        "formation_bumps",
    ]);
}

#[test]
fn with_slip_control_all_three_robots_settle_on_low_adhesion() {
    // Fig. 10 / Table III: with slip control every robot keeps directional
    // control and reaches the well.
    for r in &metrics("fig10_on_robust").robots {
        assert!(r.settling_s.is_some(), "{r:?}");
    }
}

/// Shifts of the flanking robots' start (m): the left robot moves by s in
/// y, the right one by s / 2, so the line-up is no longer symmetric about
/// the leader's axis. 0 is the bundled scenario.
const SHIFTS: [f64; 8] = [0.0, 0.3, -0.3, 0.6, -0.6, 1.0, -1.0, 2.0];

/// `names` run with each (shift, seed) of `variants`, in parallel, after
/// the bundled run (shared with [`metrics`]).
fn variant_runs(
    names: &[&'static str],
    variants: &[(f64, Option<u64>)],
) -> HashMap<&'static str, Vec<FormationMetrics>> {
    std::thread::scope(|sc| {
        let jobs: Vec<_> = names
            .iter()
            .flat_map(|&n| variants.iter().map(move |&(d, seed)| (n, d, seed)))
            .map(|(n, d, seed)| sc.spawn(move || (n, run_variant(n, d, seed))))
            .collect();
        let mut all: HashMap<&'static str, Vec<FormationMetrics>> = names
            .iter()
            .map(|&n| (n, vec![metrics(n).clone()]))
            .collect();
        for j in jobs {
            let (n, m) = j.join().unwrap();
            all.entry(n).or_default().push(m);
        }
        all
    })
}

/// `name` run from every start in [`SHIFTS`] (shared by the tests).
fn shifted(name: &'static str) -> &'static [FormationMetrics] {
    static ALL: OnceLock<HashMap<&'static str, Vec<FormationMetrics>>> = OnceLock::new();
    let all = ALL.get_or_init(|| {
        let shifts: Vec<_> = SHIFTS[1..].iter().map(|&d| (d, None)).collect();
        variant_runs(
            &[
                "fig9_on_robust",
                "fig10_off_robust",
                "fig10_on_robust",
                "fig9_off",
                "fig9_on",
                "fig10_off",
                "fig10_on",
            ],
            &shifts,
        )
    });
    &all[name]
}

#[test]
fn the_three_robot_runs_settle_from_shifted_starts_too() {
    // A claim that holds only from one start is a tuning accident (before
    // the steering fixes, which robot failed changed with a 0.3 m shift).
    // From the eight starts, all three robots settle on high adhesion, and
    // with slip control on low adhesion, in at least 7 (measured: 8 and 7).
    for n in ["fig9_on_robust", "fig10_on_robust"] {
        let ok = shifted(n)
            .iter()
            .filter(|m| m.robots.iter().all(|r| r.settling_s.is_some()))
            .count();
        eprintln!("{n}: all three settle from {ok} of {} starts", SHIFTS.len());
        assert!(
            ok >= 7,
            "{n}: all three settle from {ok} of {} starts",
            SHIFTS.len()
        );
    }
}

#[test]
fn slip_control_keeps_directional_control_on_low_adhesion() {
    // Fig. 10's point: without slip control on low adhesion the spinning
    // and locking wheels lose their side force, the robots slide past the
    // well and into each other's way; with it they keep control. Over the
    // eight starts (so one lucky start cannot decide it), slip control must
    // cut the mean overshoot by at least a quarter and raise the mean
    // closest approach between robots by at least 40 % (measured: 6.5 ->
    // 3.1 m and 4.0 -> 8.8 m).
    let mean = |n: &'static str, f: &dyn Fn(&FormationMetrics) -> f64| {
        let m = shifted(n);
        m.iter().map(f).sum::<f64>() / m.len() as f64
    };
    let overshoot = |m: &FormationMetrics| {
        m.robots.iter().map(|r| r.overshoot_m).sum::<f64>() / m.robots.len() as f64
    };
    let closest = |m: &FormationMetrics| {
        m.robots
            .iter()
            .filter_map(|r| r.min_robot_distance_m)
            .fold(f64::INFINITY, f64::min)
    };
    let (ov_off, ov_on) = (
        mean("fig10_off_robust", &overshoot),
        mean("fig10_on_robust", &overshoot),
    );
    let (cl_off, cl_on) = (
        mean("fig10_off_robust", &closest),
        mean("fig10_on_robust", &closest),
    );
    eprintln!(
        "low adhesion over the starts: mean overshoot {ov_off:.2} -> {ov_on:.2} m, \
         mean closest approach {cl_off:.2} -> {cl_on:.2} m"
    );
    assert!(
        ov_on <= 0.75 * ov_off,
        "mean overshoot {ov_off:.2} -> {ov_on:.2} m"
    );
    assert!(
        cl_on >= 1.4 * cl_off,
        "mean closest approach {cl_off:.2} -> {cl_on:.2} m"
    );
}

#[test]
fn no_two_robots_touch_without_slip_control_on_low_adhesion() {
    assert_no_contact(&["fig10_off_robust"]);
}

// The paper-faithful tuning (fig9_off/on, fig10_off/on): the paper's
// lightly damped loop, whose runs depend on the start as the paper's one
// run cannot show; so its claims are asserted over the eight starts.

/// Settling time of `robot` in `m`, s; a robot that never settles counts
/// as the run's 60 s (a lower bound on its settling time).
fn settle_or_end(m: &FormationMetrics, robot: &str) -> f64 {
    m.robots
        .iter()
        .find(|r| r.name == robot)
        .unwrap_or_else(|| panic!("no robot {robot}"))
        .settling_s
        .unwrap_or(60.0)
}

fn mean_over_starts(name: &'static str, f: impl Fn(&FormationMetrics) -> f64) -> f64 {
    let m = shifted(name);
    m.iter().map(f).sum::<f64>() / m.len() as f64
}

#[test]
fn paper_tuning_slip_control_shortens_high_adhesion_settling() {
    // Table III: "a decrease in settling time for each vehicle" (flanking
    // 32 -> 19 s, centre 18 -> 16 s). Over the eight starts: the formation's
    // settling (its last robot's) shortens by at least 15 % (measured on
    // the f64 plant 24.8 -> 20.5 s, 17 %), every robot settles from every
    // start with slip control (measured 8 of 8), and no robot's mean
    // lengthens (measured left 20.0 -> 17.4, centre 20.1 -> 17.4, right
    // 21.0 -> 19.2 s).
    let last = |m: &FormationMetrics| {
        ["left", "centre", "right"]
            .iter()
            .map(|r| settle_or_end(m, r))
            .fold(0.0, f64::max)
    };
    let (off, on) = (
        mean_over_starts("fig9_off", last),
        mean_over_starts("fig9_on", last),
    );
    eprintln!("high adhesion, last robot settled: {off:.1} -> {on:.1} s over the starts");
    assert!(on <= 0.85 * off, "{off:.1} -> {on:.1} s");
    for m in shifted("fig9_on") {
        assert!(m.robots.iter().all(|r| r.settling_s.is_some()), "{m:?}");
    }
    for robot in ["left", "centre", "right"] {
        let off = mean_over_starts("fig9_off", |m| settle_or_end(m, robot));
        let on = mean_over_starts("fig9_on", |m| settle_or_end(m, robot));
        eprintln!("high adhesion, {robot}: {off:.1} -> {on:.1} s");
        assert!(on <= off, "{robot}: {off:.1} -> {on:.1} s");
    }
}

#[test]
fn paper_tuning_slip_control_modestly_cuts_the_centre_overshoot_on_low_adhesion() {
    // Table III: a modest improvement in the centre robot's overshoot, 15.7
    // -> 12.5 m on low adhesion (20 %). Over the eight starts the mean cut
    // must be at least 5 % and at most 60 % ("modest"; measured on the
    // f64 plant 31.0 -> 26.2 m, 15 %). Over the 16-run sweep the same
    // tuning gives 31.5 -> 36.4 m: on this lightly damped loop the cut
    // depends on the starts (docs/formation.md). On high adhesion the paper's 8.8 -> 5.0 m
    // is reached only as 15.7 -> 9.7 m over the sweep (docs/formation.md).
    let centre = |m: &FormationMetrics| {
        m.robots
            .iter()
            .find(|r| r.name == "centre")
            .unwrap()
            .overshoot_along_m
    };
    let (off, on) = (
        mean_over_starts("fig10_off", centre),
        mean_over_starts("fig10_on", centre),
    );
    eprintln!("low adhesion, centre overshoot: {off:.1} -> {on:.1} m over the starts");
    assert!(on <= 0.95 * off && on >= 0.4 * off, "{off:.1} -> {on:.1} m");
}

#[test]
fn paper_tuning_flanking_robots_keep_directional_control_only_with_slip_control() {
    // Table III / Fig. 10: on low adhesion without slip control the
    // flanking robots never arrive; with it all three settle (flanking 22
    // s). Over the eight starts: without slip control a flanking robot
    // never settles from at least 7 (measured 8 of 8); with it all three
    // settle from at least 6 (measured 8 of 8).
    let failed = shifted("fig10_off")
        .iter()
        .filter(|m| {
            m.robots
                .iter()
                .any(|r| r.name != "centre" && r.settling_s.is_none())
        })
        .count();
    let settled = shifted("fig10_on")
        .iter()
        .filter(|m| m.robots.iter().all(|r| r.settling_s.is_some()))
        .count();
    eprintln!(
        "low adhesion: a flanking robot fails from {failed} of 8 starts without slip control; all settle from {settled} of 8 with it"
    );
    assert!(failed >= 7, "{failed} of 8");
    assert!(settled >= 6, "{settled} of 8");
}

/// `name` (an EKBF-fed scenario) run with sensor-noise seeds 1-6 (shared;
/// seed 1 is the bundled run).
fn seeded(name: &'static str) -> &'static [FormationMetrics] {
    static ALL: OnceLock<HashMap<&'static str, Vec<FormationMetrics>>> = OnceLock::new();
    let all = ALL.get_or_init(|| {
        let names = ["fig5_low_ekbf", "fig10_on_ekbf"];
        for n in names {
            let s = Scenario::load(&common::repo(&format!("scenarios/{n}.toml"))).unwrap();
            assert_eq!(s.seed, 1, "{n}");
        }
        let seeds: Vec<_> = (2..=6u64).map(|seed| (0.0, Some(seed))).collect();
        variant_runs(&names, &seeds)
    });
    &all[name]
}

#[test]
fn fig5_with_the_estimator_in_the_loop_holds_over_sensor_noise_seeds() {
    // One noise seed can pass by luck (seed 1 once passed while seeds 2, 5
    // and 6 overshot 11-20 m). Over seeds 1-6: the mean overshoot is at most
    // 0.6x fig4_low's, no seed overshoots as far as no slip control does,
    // and every seed settles (measured: 2.4-4.8 m, mean 3.75 m; 16-22 s).
    let off = single("fig4_low").overshoot_m;
    let runs = seeded("fig5_low_ekbf");
    let ov: Vec<f64> = runs.iter().map(|m| m.robots[0].overshoot_m).collect();
    let mean = ov.iter().sum::<f64>() / ov.len() as f64;
    eprintln!(
        "fig5_low_ekbf over seeds: overshoot {ov:.2?} m, mean {mean:.2} m vs fig4_low {off:.2} m; settling {:.1?} s",
        runs.iter()
            .map(|m| m.robots[0].settling_s.unwrap_or(f64::NAN))
            .collect::<Vec<_>>()
    );
    assert!(
        mean <= 0.6 * off,
        "mean {mean:.2} m over {ov:?} vs {off:.2} m"
    );
    assert!(ov.iter().all(|&o| o < off), "{ov:?} vs {off:.2} m");
    for m in runs {
        assert!(m.robots[0].settling_s.is_some(), "{:?}", m.robots[0]);
    }
}

#[test]
fn fig10_with_the_estimator_in_the_loop_puts_all_three_in_the_ring() {
    // The estimator issue's closed loop on Fig. 10 (as fig5_low's above):
    // velocities, yaw rates, slips and set-points from each robot's filter
    // (odometry-aided at low torque), positions dead-reckoned on them
    // between RTK-grade fixes. The bundled run settles all three; over
    // sensor-noise seeds 1-6 all three settle in at least 4 (measured 6
    // with slip mode from 4 m/s; from 4.5 or 5 m/s 3, the ring ending
    // 1.2-1.7 m wide of the well, pushed by the neighbours while it
    // spreads), where the truth-fed fig10_on settles from 8 of 8 starts.
    for r in &metrics("fig10_on_ekbf").robots {
        assert!(r.settling_s.is_some(), "{r:?}");
    }
    let ok = seeded("fig10_on_ekbf")
        .iter()
        .filter(|m| m.robots.iter().all(|r| r.settling_s.is_some()))
        .count();
    eprintln!("fig10_on_ekbf: all three settle with {ok} of 6 seeds");
    assert!(ok >= 4, "all three settle with {ok} of 6 seeds");
}
