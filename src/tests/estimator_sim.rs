//! The EKBF in the full 3D simulation on the paper's estimator maneuvers,
//! against the simulation's own true state, over sensor-noise seeds 1-6
//! (one seed passes or fails by luck: fig6's slip RMS spreads 0.008-0.047
//! over them). Each bound is the measured worst seed plus a margin of a few
//! times the seed-to-seed spread, and stated at the assertion.

use super::common;

use terrasim::estimate::Characteristic;
use terrasim::metrics::RobotHistory;
use terrasim::run::{RunOptions, run_with_history};
use terrasim::scenario::Scenario;

fn run_seed(name: &str, seed: u64) -> RobotHistory {
    let mut s = Scenario::load(&common::repo(&format!("scenarios/{name}.toml"))).unwrap();
    s.seed = seed;
    let opts = RunOptions {
        out: std::env::temp_dir().join(format!("terrasim_est_{name}_{seed}")),
        ..Default::default()
    };
    let (_, h, diverged) = run_with_history(&s, &opts).unwrap();
    assert!(diverged.is_none());
    h.robots.into_iter().next().unwrap()
}

/// `name` with sensor-noise seeds 1-6 (1 is the bundled run), in parallel.
fn runs(name: &str) -> Vec<RobotHistory> {
    std::thread::scope(|sc| {
        let jobs: Vec<_> = (1..=6u64)
            .map(|seed| sc.spawn(move || run_seed(name, seed)))
            .collect();
        jobs.into_iter().map(|j| j.join().unwrap()).collect()
    })
}

fn rms(v: impl Iterator<Item = f64>) -> f64 {
    let (s, n) = v.fold((0.0, 0usize), |(s, n), x| (s + x * x, n + 1));
    (s / n.max(1) as f64).sqrt()
}

#[test]
fn fig6_front_left_slip_force_and_peak_are_estimated() {
    let mut slips = Vec::new();
    for (k, r) in runs("fig6_longitudinal").iter().enumerate() {
        let seed = k + 1;
        // Slip is defined only once the wheel rolls: samples above 0.5 m/s.
        let moving: Vec<_> = r.estimate.iter().filter(|(t, _)| t.u > 0.5).collect();
        assert!(moving.len() > 300, "{} samples", moving.len());
        let slip_err = rms(moving.iter().map(|(t, e)| e.slip[0] - t.slip[0]));
        slips.push(slip_err);
        // Measured 0.008-0.047 over the seeds (the GPS's 0.9 m/s noise
        // leaves u off by 0.1-0.3 m/s between fixes): each below 0.06.
        assert!(
            slip_err < 0.06,
            "seed {seed}: front-left slip RMS error {slip_err}"
        );
        let peak_force = moving.iter().map(|(t, _)| t.force[0]).fold(0.0, f64::max);
        let force_err = rms(moving.iter().map(|(t, e)| e.force[0] - t.force[0]));
        // Measured 3.3-3.8 % of the peak (spread 0.2 %): below 4.5 %. Fails
        // if the force states' process noise (q_force) is 4x too high (5.8 %,
        // checked); a 4x lower one still passes: it smooths the forces, which
        // on this ramp costs little.
        assert!(
            force_err < 0.045 * peak_force,
            "seed {seed}: front-left force RMS error {force_err} vs peak {peak_force}"
        );
        // The maneuver passes the peak of robot_dry (slip 0.356).
        let max_slip = moving.iter().map(|(t, _)| t.slip[0]).fold(0.0, f64::max);
        assert!(
            max_slip > 0.4,
            "true front-left slip reaches only {max_slip}"
        );
        // The estimated trace's peak against the true tyre curve's: robot_dry's
        // Burckhardt peak (slip 0.356, mu* 0.32989, closed form of the law in
        // terrain/surfaces.toml) at the wheel's mean load around the peak.
        let mut c = Characteristic::new(0.02, 5, 0.1);
        for (_, e) in &moving {
            c.add(e.slip[0], e.force[0], 0.0);
        }
        let (s_est, f_est) = c.peak().expect("the estimated trace shows a peak");
        let near: Vec<f64> = r.wheels[0]
            .fz
            .iter()
            .zip(r.wheels[0].slip.iter())
            .filter(|(_, s)| **s > 0.25)
            .map(|(f, _)| *f)
            .collect();
        let load = near.iter().sum::<f64>() / near.len() as f64;
        let f_true = 0.32989 * load;
        // Measured +1.7 to +2.6 % over the seeds: within 4 %.
        assert!(
            (f_est - f_true).abs() < 0.04 * f_true,
            "seed {seed}: estimated peak force {f_est} vs {f_true}"
        );
        // The peak is flat: robot_dry's curve stays within 1 % of mu* from slip
        // 0.276 to 0.475 (closed form of its Burckhardt law), so with a force
        // error of a few % no estimator can place it closer than that band (a
        // 1 % change of the estimated forces moved the parabola's vertex from
        // 0.370 to 0.291; measured 0.283-0.314 over the seeds).
        let mu = |s: f64| 0.356 * (1.0 - (-12.0 * s).exp()) - 0.0594 * s;
        assert!(
            mu(s_est) >= 0.99 * 0.32989,
            "seed {seed}: estimated peak slip {s_est}: the true curve is {:.3} of its peak there",
            mu(s_est) / 0.32989
        );
        eprintln!(
            "fig6 seed {seed}: slip RMS {slip_err:.4}, force RMS {force_err:.3} N (peak {peak_force:.2} N), max slip {max_slip:.3}, estimated peak {f_est:.2} N at {s_est:.3} vs {f_true:.2} N at 0.356"
        );
    }
    // The estimator issue's 0.03, on the mean over the seeds (measured 0.025).
    let mean = slips.iter().sum::<f64>() / slips.len() as f64;
    assert!(mean < 0.03, "mean slip RMS error {mean} over {slips:?}");
}

/// fig6_longitudinal with its gain file at `gain` (absolute).
fn fig6_with_gain(gain: &std::path::Path) -> Scenario {
    let p = common::repo("scenarios/fig6_longitudinal.toml");
    let text = std::fs::read_to_string(&p).unwrap().replace(
        "gain = \"gains/fig6_longitudinal.json\"",
        &format!("gain = {:?}", gain.display().to_string()),
    );
    Scenario::parse(&text, &p).unwrap()
}

#[test]
fn the_committed_fig6_gain_is_what_terrasim_gain_computes() {
    // Same scenario and seed -> the same maneuver, measurements and gain, bit
    // for bit (a stale committed file fails here).
    // `terrasim gain` writes only inside the scenario's folder: the
    // scenario as if it lay in a scratch folder, its other inputs the
    // repository's.
    let dir = std::env::temp_dir().join("terrasim_fig6_gain");
    std::fs::create_dir_all(&dir).unwrap();
    let text = std::fs::read_to_string(common::repo("scenarios/fig6_longitudinal.toml"))
        .unwrap()
        .replace("\"../", &format!("\"{}/", common::repo("").display()))
        .replace(
            "gain = \"gains/fig6_longitudinal.json\"",
            "gain = \"gain.json\"",
        );
    let s = Scenario::parse(&text, &dir.join("fig6.toml")).unwrap();
    let (g, path) = terrasim::tools::gain::calibrate(&s).unwrap();
    assert_eq!(path, dir.join("gain.json"));
    let committed: terrasim::estimate::GainFile = serde_json::from_str(
        &std::fs::read_to_string(common::repo("scenarios/gains/fig6_longitudinal.json")).unwrap(),
    )
    .unwrap();
    assert_eq!(g, committed);
}

#[test]
fn missing_or_mismatched_gain_files_are_clear_errors() {
    use terrasim::sim::World;
    let dir = std::env::temp_dir().join("terrasim_bad_gains");
    std::fs::create_dir_all(&dir).unwrap();
    let good =
        std::fs::read_to_string(common::repo("scenarios/gains/fig6_longitudinal.json")).unwrap();
    let err = |name: &str, text: Option<String>| {
        let p = dir.join(name);
        let _ = std::fs::remove_file(&p);
        if let Some(t) = text {
            std::fs::write(&p, t).unwrap();
        }
        match World::build(&fig6_with_gain(&p)) {
            Ok(_) => panic!("{name}: accepted"),
            Err(e) => e.to_string(),
        }
    };
    let e = err("missing.json", None);
    assert!(
        e.contains("missing.json") && e.contains("terrasim gain"),
        "{e}"
    );
    let e = err(
        "deformable.json",
        Some(good.replace("\"formulation\":\"hard\"", "\"formulation\":\"deformable\"")),
    );
    assert!(
        e.contains("deformable.json") && e.contains("`formulation`"),
        "{e}"
    );
    let mut g: serde_json::Value = serde_json::from_str(&good).unwrap();
    g["gains"][3][0].as_array_mut().unwrap().pop();
    let e = err("short.json", Some(g.to_string()));
    assert!(
        e.contains("short.json") && e.contains("`gains[3]`") && e.contains("13 x 7"),
        "{e}"
    );
    let e = err("garbage.json", Some("{ not json".into()));
    assert!(
        e.contains("garbage.json") && e.contains("not a gain file"),
        "{e}"
    );
}

#[test]
fn fig8_resistive_torque_on_clay_is_tracked() {
    // Deformable formulation on lean clay: every wheel's estimated resistive
    // torque over the run once the filter has started (after 0.5 s).
    // Measured: 4.97-5.29 % of its peak (worst wheel) over the seeds: each
    // below 6 % (the 15 % would pass a filter twice as bad).
    for (i, r) in runs("fig8_clay").iter().enumerate() {
        let settled = &r.estimate[50..];
        for k in 0..4 {
            let peak = settled.iter().map(|(t, _)| t.force[k]).fold(0.0, f64::max);
            let err = rms(settled.iter().map(|(t, e)| e.force[k] - t.force[k]));
            eprintln!(
                "fig8 seed {} wheel {k}: Tr RMS error {err:.4} N m, peak {peak:.3} N m",
                i + 1
            );
            assert!(
                err < 0.06 * peak,
                "seed {}: wheel {k}: {err} vs peak {peak}",
                i + 1
            );
        }
    }
}

#[test]
fn fig7_yaw_rate_and_slip_angles_follow_the_turns() {
    // Through the turns, over the seeds: the estimated yaw rate measured
    // within an RMS 1.51-1.60 % of its peak (the gyro alone: 1.2e-2 rad/s on
    // a 0.57 rad/s peak): each below 2 %; the front-left slip angle
    // measured 0.018-0.029 rad RMS while moving (the lateral speed is seen
    // only through the lateral acceleration and the GPS speed's magnitude):
    // each below 0.035 rad.
    for (i, r) in runs("fig7_turning").iter().enumerate() {
        let moving: Vec<_> = r.estimate.iter().filter(|(t, _)| t.u > 0.5).collect();
        let peak = moving.iter().map(|(t, _)| t.r.abs()).fold(0.0, f64::max);
        let err = rms(moving.iter().map(|(t, e)| e.r - t.r));
        let alpha = rms(moving
            .iter()
            .map(|(t, e)| e.slip_angle[0] - t.slip_angle[0]));
        eprintln!(
            "fig7 seed {}: yaw RMS error {err:.4} rad/s (peak {peak:.3}), slip angle RMS {alpha:.4} rad",
            i + 1
        );
        assert!(
            err < 0.02 * peak,
            "seed {}: yaw rate {err} vs peak {peak}",
            i + 1
        );
        assert!(alpha < 0.035, "seed {}: slip angle RMS {alpha}", i + 1);
    }
}
