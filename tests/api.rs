//! The engine through its public API only, as code that embeds terrasim
//! sees it (this crate can name nothing `pub(crate)`): a compiled `Model`,
//! a `Sim` stepped from it, its views, drive commands, snapshots and sinks.
//! References are terrasim's own command line (the same summary) and the
//! run itself (a restored state must continue bit for bit as the run it was
//! taken from did).

mod common;

use std::path::Path;
use std::sync::Arc;

use terrasim::metrics::RunSummary;

use terrasim::sim::{Model, Sim, SimError};
use terrasim::sink::{RecordSink, Sink, run_sinks};

fn model(scenario: &str, overrides: &[&str]) -> Arc<Model> {
    let path = common::repo(&format!("scenarios/{scenario}.toml"));
    Arc::new(Model::load(&path, overrides).unwrap())
}

/// Every value the views give of every robot, as bits: equal lists mean
/// equal states to the last bit of everything a caller can read.
fn fingerprint(sim: &Sim) -> Vec<u64> {
    let mut v = vec![sim.tick(), sim.time().to_bits()];
    for r in sim.robots() {
        let f = r.position().into_iter().chain(r.orientation());
        let f = f.chain(r.velocity()).chain(r.angular_velocity());
        v.extend(f.map(f64::to_bits));
        v.extend(r.pivot_angles().into_iter().map(f64::to_bits));
        v.extend([r.motor_energy(), r.motor_work(), r.mechanical_energy()].map(f64::to_bits));
        for w in r.wheels() {
            let x = [w.slip(), w.slip_angle(), w.fx(), w.fy(), w.fz()];
            let y = [w.sinkage(), w.torque(), w.speed()];
            v.extend(x.into_iter().chain(y).map(f64::to_bits));
        }
    }
    v
}

/// `summary.json`'s content without the figures of the wall clock and the
/// recording.
fn comparable(mut v: serde_json::Value) -> serde_json::Value {
    let o = v.as_object_mut().unwrap();
    for k in ["wall_s", "realtime_factor", "mcap_bytes"] {
        o.remove(k);
    }
    v
}

/// Stepping a bundled scenario to its end through the API gives the summary
/// `terrasim run` writes, figure for figure: a formation run with
/// estimators (scores of every kind; cut to 6 s) and ruts_4wd whole (the
/// deformation layer's figures).
#[test]
fn stepping_to_the_end_gives_the_summary_terrasim_run_writes() {
    for (name, set) in [("fig10_on_ekbf", Some("duration=6.0")), ("ruts_4wd", None)] {
        let dir = common::sandbox("api", &format!("summary_{name}"));
        let scenario = common::repo(&format!("scenarios/{name}.toml"));
        let mut args = vec![
            "run",
            scenario.to_str().unwrap(),
            "--out",
            "out",
            "--no-plots",
        ];
        if let Some(s) = set {
            args.extend(["--set", s]);
        }
        let out = common::terrasim_in(&dir, &args, &[]);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let written: serde_json::Value =
            serde_json::from_slice(&std::fs::read(dir.join("out/summary.json")).unwrap()).unwrap();

        let m = model(name, set.as_slice());
        let mut sim = Sim::new(m.clone(), None).unwrap();
        sim.step_n(m.ticks()).unwrap();
        let summary = sim.summary();
        match name {
            "ruts_4wd" => assert!(summary.ruts.is_some_and(|r| r.max_depth_m > 0.0)),
            _ => assert!(summary.formation.is_some() && !summary.estimation.is_empty()),
        }
        let ours = serde_json::to_value(&summary).unwrap();
        assert_eq!(comparable(ours), comparable(written), "{name}");
    }
}

/// Snapshot at half of `scenario`'s run, run on to its end, restore, run to
/// the end again: the same state to the bit, the same as a run never
/// interrupted, the same scores, and the same MCAP bytes for the second
/// half (recorded through the public sink).
fn snapshot_round_trip(scenario: &str, overrides: &[&str]) {
    round_trip(scenario, model(scenario, overrides));
}

/// [`snapshot_round_trip`] of model `m`.
fn round_trip(scenario: &str, m: Arc<Model>) {
    let half = m.ticks() / 2;
    let mut straight = Sim::new(m.clone(), None).unwrap();
    straight.step_n(m.ticks()).unwrap();

    let mut sim = Sim::new(m.clone(), None).unwrap();
    sim.step_n(half).unwrap();
    let snap = sim.snapshot();
    let at_half = fingerprint(&sim);
    let dir = common::sandbox("api", &format!("snapshot_{scenario}"));
    let record = |sim: &mut Sim, name: &str| -> Vec<u8> {
        let out = dir.join(name);
        std::fs::create_dir_all(&out).unwrap();
        let mut rec = RecordSink::create(sim, &out, true, None, None).unwrap();
        let mut sinks: Vec<&mut dyn Sink> = vec![&mut rec];
        let end = run_sinks(sim, &mut sinks, m.ticks() - half, None, None).unwrap();
        assert!(end.diverged.is_none());
        std::fs::read(out.join("run.mcap")).unwrap()
    };
    let first = record(&mut sim, "first");
    let after_first = fingerprint(&sim);
    sim.restore(&snap).unwrap();
    assert_eq!(fingerprint(&sim), at_half, "{scenario}: restore goes back");
    let second = record(&mut sim, "second");
    assert_eq!(
        fingerprint(&sim),
        after_first,
        "{scenario}: the second half repeats"
    );
    assert_eq!(
        fingerprint(&sim),
        fingerprint(&straight),
        "{scenario}: as never interrupted"
    );
    assert!(first.len() > 1000);
    assert!(
        first == second,
        "{scenario}: the second half's MCAP bytes differ"
    );
    let a = serde_json::to_value(sim.summary()).unwrap();
    let b = serde_json::to_value(straight.summary()).unwrap();
    assert_eq!(comparable(a), comparable(b), "{scenario}: the scores");
}

/// Formation controllers with their integrators, estimators with their
/// random streams (5 s of 10).
#[test]
fn a_restored_snapshot_continues_bit_for_bit_with_controllers_and_estimators() {
    snapshot_round_trip("fig10_on_ekbf", &["duration=10.0"]);
}

/// Wheels against obstacles and chassis against terrain: rapier's contacts
/// and their warm starts are in the snapshot.
#[test]
fn a_restored_snapshot_continues_bit_for_bit_among_obstacles() {
    snapshot_round_trip("formation_obstacles", &[]);
}

/// A robot pushing against a wall from 2 s on (snapshot at 3 s): rapier's
/// contacts and their warm starts are in the snapshot (a snapshot that left
/// them out, so that rapier found the contact anew, failed this test).
#[test]
fn a_restored_snapshot_continues_bit_for_bit_against_a_wall() {
    let drive = "{ mode = \"torque\", torque = [0.3, 0.3, 0.3, 0.3] }";
    let rest = common::robot_entry("a", 0.0, 0.0, 0.0, drive)
        + "[[obstacle]]\nshape = \"box\"\nposition = [3.0, 0.0]\nsize = [0.4, 4.0, 0.5]\n";
    let text = common::flat_text("wall", "robot_dry", 40.0, 6.0, 1e-3, 2, &rest);
    let s = common::scenario("wall", &text);
    round_trip("wall", Arc::new(Model::compile(&s).unwrap()));
}

/// Soil: the hub holds' joint impulses and the deformation layer.
#[test]
fn a_restored_snapshot_continues_bit_for_bit_on_soil_with_ruts() {
    snapshot_round_trip("ruts_4wd", &[]);
}

/// A snapshot belongs to its model; a reset goes back to the start.
#[test]
fn a_snapshot_restores_only_into_its_model_and_reset_starts_over() {
    let m = model("straight_dry", &["duration=1.0"]);
    let mut a = Sim::new(m.clone(), None).unwrap();
    let start = fingerprint(&a);
    a.step_n(200).unwrap();
    let other = Sim::new(model("straight_dry", &["duration=1.0"]), None).unwrap();
    let err = a.restore(&other.snapshot()).unwrap_err();
    assert!(matches!(err, SimError::ForeignState), "{err}");
    a.reset(None);
    assert_eq!(fingerprint(&a), start);
    a.step_n(200).unwrap();
    let mut b = Sim::new(m, None).unwrap();
    b.step_n(200).unwrap();
    assert_eq!(fingerprint(&a), fingerprint(&b));
}

/// Torques set from code take over from the scenario's drive at the next
/// tick: braking a robot that drives forward slows it, and pushing it on
/// makes it faster than its scenario drive would.
#[test]
fn torques_set_mid_run_take_over_the_drive() {
    let m = model("straight_dry", &["duration=4.0"]);
    let speed_after = |torque: Option<f64>| {
        let mut sim = Sim::new(m.clone(), None).unwrap();
        sim.step_n(2000).unwrap();
        if let Some(t) = torque {
            sim.set_torques(0, &[t]).unwrap();
        }
        sim.step_n(500).unwrap();
        let r = sim.robot(0);
        for w in r.wheels().filter(|w| w.driven()) {
            if let Some(t) = torque {
                assert_eq!(w.torque().signum(), t.signum(), "wheel {}", w.name());
            }
        }
        r.velocity()[0]
    };
    let (scenario, braked, pushed) = (
        speed_after(None),
        speed_after(Some(-1.0)),
        speed_after(Some(1.9)),
    );
    assert!(
        scenario > 0.5,
        "the scenario drives forward: {scenario} m/s"
    );
    assert!(braked < scenario - 0.5, "braked {braked} vs {scenario} m/s");
    assert!(pushed > scenario, "pushed {pushed} vs {scenario} m/s");
}

/// Speed targets go through the robot's speed loop: a speed-driven robot
/// told to stop its wheels stops; commands that do not fit are errors.
#[test]
fn speed_targets_stop_a_robot_and_bad_commands_are_refused() {
    let m = model("bumps_4wd", &["duration=4.0"]);
    let mut sim = Sim::new(m, None).unwrap();
    sim.step_n(1500).unwrap();
    assert!(sim.robot(0).velocity()[0] > 0.3);
    sim.set_speed_targets(0, &[0.0]).unwrap();
    sim.step_n(1500).unwrap();
    let r = sim.robot(0);
    assert!(r.velocity()[0].abs() < 0.05, "{:?}", r.velocity());
    for w in r.wheels() {
        assert!(
            w.speed().abs() < 0.5,
            "wheel {} at {} rad/s",
            w.name(),
            w.speed()
        );
    }
    for (call, bad) in [
        ("three values for four wheels", vec![1.0, 1.0, 1.0]),
        ("NaN", vec![f64::NAN]),
    ] {
        let e = sim.set_torques(0, &bad).unwrap_err().to_string();
        assert!(e.contains("set_torques") && e.contains("r0"), "{call}: {e}");
    }
    assert!(sim.set_torques(7, &[0.0]).is_err());
    // A robot with a torque drive and no <speed_loop> in its URDF has no
    // loop to track speeds with: said, not guessed.
    let mut plain = Sim::new(model("straight_dry", &["duration=1.0"]), None).unwrap();
    let e = plain.set_speed_targets(0, &[5.0]).unwrap_err().to_string();
    assert!(e.contains("speed_loop"), "{e}");
}

/// Every view of a 4WD and a 2WD robot at rest on flat ground reads what
/// the robot is: its URDF's wheels, finite values, the weight on the
/// ground, no slip, no speed.
#[test]
fn every_view_of_a_4wd_and_a_2wd_robot() {
    let drive = "{ mode = \"torque\", torque = [0.0] }";
    let robot = common::robot_entry("r0", 0.0, 0.0, 0.0, drive);
    for (urdf, wheels, pivots, casters) in [("robot.urdf", 4, 1, 0), ("robot_2wd.urdf", 2, 0, 1)] {
        let robot = robot.replace("../robot.urdf", &format!("../{urdf}"));
        let text = common::flat_text("views", "robot_dry", 20.0, 1.0, 0.001, 4, &robot);
        let s = common::scenario("views", &text);
        let m = Arc::new(Model::compile(&s).unwrap());
        let mut sim = Sim::new(m.clone(), None).unwrap();
        sim.step_n(m.ticks()).unwrap();
        assert_eq!(sim.robot_count(), 1);
        let r = sim.robot(0);
        assert_eq!(r.name(), m.robot_names().next().unwrap());
        assert_eq!(r.wheel_count(), wheels, "{urdf}");
        assert_eq!(r.pivot_angles().len(), pivots, "{urdf}");
        assert_eq!(r.caster_loads().len(), casters, "{urdf}");
        let all = r
            .position()
            .into_iter()
            .chain(r.orientation())
            .chain(r.rpy());
        let all: Vec<f64> = all.chain(r.velocity()).chain(r.world_velocity()).collect();
        assert!(all.iter().all(|x| x.is_finite()), "{urdf}: {all:?}");
        assert!(
            r.velocity().iter().all(|v| v.abs() < 1e-3),
            "{urdf}: at rest"
        );
        assert!(
            r.rpy()[0].abs() < 1e-3 && r.rpy()[1].abs() < 0.05,
            "{urdf}: level"
        );
        let mut load = r.caster_loads().iter().sum::<f64>();
        for w in r.wheels() {
            assert!(
                !w.name().is_empty() && w.surface() == "robot_dry",
                "{urdf}: {}",
                w.surface()
            );
            assert!(w.fz() > 0.0 && w.sinkage() == 0.0, "{urdf} {}", w.name());
            assert!(
                w.slip().abs() < 1e-2 && w.speed().abs() < 0.05,
                "{urdf} {}",
                w.name()
            );
            assert!(w.contact_point().iter().all(|x| x.is_finite()));
            load += w.fz();
        }
        // The ground carries the robot's weight (10 kg).
        let weight = 10.0 * terrasim::GRAVITY;
        assert!(
            (load - weight).abs() < 0.01 * weight,
            "{urdf}: {load} N of {weight} N"
        );
        assert!(r.mechanical_energy().is_finite() && r.motor_energy() >= 0.0);
    }
}

/// An output of one's own is one `impl Sink`: begun once, told at the start
/// and at every record tick, ended once with the run's summary.
#[test]
fn an_output_of_ones_own_is_one_sink() {
    #[derive(Default)]
    struct Count {
        begun: u32,
        ticks: Vec<u64>,
        ended: Option<f64>,
    }
    impl Sink for Count {
        fn begin(&mut self, _: &Sim) -> Result<(), terrasim::run::RunError> {
            self.begun += 1;
            Ok(())
        }
        fn tick(&mut self, sim: &Sim) -> Result<(), terrasim::run::RunError> {
            self.ticks.push(sim.tick());
            Ok(())
        }
        fn end(&mut self, _: &Sim, s: &mut RunSummary) -> Result<(), terrasim::run::RunError> {
            self.ended = Some(s.simulated_s);
            Ok(())
        }
    }
    let m = model("straight_dry", &["duration=0.5"]);
    let mut sim = Sim::new(m.clone(), None).unwrap();
    let mut c = Count::default();
    let mut sinks: Vec<&mut dyn Sink> = vec![&mut c];
    run_sinks(&mut sim, &mut sinks, m.ticks(), None, None).unwrap();
    let every = m.record_every();
    let expected: Vec<u64> = (0..=m.ticks()).step_by(every as usize).collect();
    assert_eq!(c.begun, 1);
    assert_eq!(c.ticks, expected);
    assert_eq!(c.ended, Some(sim.time()));
    assert!(Path::new(&common::repo("scenarios")).is_dir());
}
