//! Soil that keeps its ruts (`[deformation] enabled = true`): the rut a
//! straight pass leaves against Bekker's closed-form static sinkage, the
//! rut's width against the wheel's, a second pass in a rut against the
//! analytic multi-pass compaction resistance, and what deformation must
//! not change (soils without rebound parameters, determinism).

use super::common;

use terrasim::scenario::{Override, Scenario};
use terrasim::sim::World;
use terrasim::tyre::memory::Rut;
use terrasim::tyre::{SoilLibrary, SoilWheel, TyreContact, TyreModel};

const R: f64 = 0.075;
const B: f64 = 0.076;

fn ruts_4wd(sets: &[&str]) -> Scenario {
    let sets: Vec<_> = sets.iter().map(|s| Override::parse(s).unwrap()).collect();
    Scenario::load_with(&common::repo("scenarios/ruts_4wd.toml"), &sets).unwrap()
}

fn sand() -> terrasim::tyre::Soil {
    SoilLibrary::load(&common::repo("terrain/soils.toml"))
        .unwrap()
        .get("dry_sand_robot")
        .unwrap()
        .clone()
}

/// Run `s`, returning the world and, per wheel, its mean normal load and
/// resistive torque over the second half of the run.
fn drive(s: &Scenario) -> (World, Vec<(String, f64, f64)>) {
    let mut w = World::build(s).unwrap();
    let n = s.ticks();
    let wheels = w.state.robots[0].wheels.len();
    let mut acc = vec![(0.0, 0.0); wheels];
    let mut count = 0;
    for k in 0..n {
        w.step().unwrap();
        if k >= n / 2 {
            for (a, ws) in acc.iter_mut().zip(&w.state.robots[0].wheels) {
                a.0 += ws.out.fz;
                a.1 += ws.out.resistive_torque;
            }
            count += 1;
        }
    }
    let names: Vec<String> = w.model.robots[0]
        .desc
        .wheels
        .iter()
        .map(|d| d.link.clone())
        .collect();
    let means = names
        .into_iter()
        .zip(acc)
        .map(|(n, (fz, t))| (n, fz / count as f64, t / count as f64))
        .collect();
    (w, means)
}

#[test]
fn a_straight_pass_leaves_ruts_the_wheels_wide_and_as_deep_as_bekker_says() {
    let s = ruts_4wd(&["duration=3.0"]);
    let (w, means) = drive(&s);
    let ruts = w.state.ruts.as_ref().expect("deformation is on");
    let h = ruts.spacing();
    let soil = sand();
    let k0 = soil.rebound.expect("dry_sand_robot has a rebound").k0;
    // The robot started at x = -15 and has passed x = -14 well before the
    // end; each left wheel's track is at its contact's y.
    let x = -14.0;
    for (k, wd) in w.model.robots[0].desc.wheels.iter().enumerate() {
        let y = w.state.robots[0].wheels[k].out.point[1];
        // Across the track: the pressed nodes span the wheel's width, 7
        // or 8 nodes of 1 cm for 76 mm depending on where the edges fall.
        let pressed = (-15..=15)
            .filter(|j| ruts.at(x, y + *j as f64 * h).plastic > 0.0)
            .count();
        let nodes = B / h;
        assert!(
            pressed as f64 >= nodes.floor() && pressed as f64 <= nodes.ceil() + 1.0,
            "{}: {pressed} nodes across",
            wd.link
        );
    }
    // Depth: the rear wheels pass last and sink deepest (they carry more
    // of the robot); their rut is Bekker's rigid-wheel static sinkage
    //   z0 = (3 W / ((3 - n)(kc + b kphi) sqrt(D)))^(2 / (2n + 1))
    // (Wong 2008, eq. 2.56; an independent closed form, not the
    // Wong-Reece integral the simulation uses) under the rear wheel's
    // load, less the elastic rebound p_u / k0 of the repetitive-loading
    // law. Tolerance 10 %: the closed form assumes a Bekker plate pressure
    // along the arc with its peak at the bottom, where Wong-Reece shifts
    // the peak forward (c1, c2) and the wheel runs at a small slip.
    let (n, kc, kphi) = (soil.n, soil.kc, soil.kphi);
    for (name, fz, _) in means.iter().filter(|m| m.0.starts_with("rear")) {
        let k = w.model.robots[0]
            .desc
            .wheels
            .iter()
            .position(|d| &d.link == name)
            .unwrap();
        let y = w.state.robots[0].wheels[k].out.point[1];
        let z0 = (3.0 * fz / ((3.0 - n) * (kc + B * kphi) * (2.0 * R).sqrt()))
            .powf(2.0 / (2.0 * n + 1.0));
        let rebound = (kc / B + kphi) * z0.powf(n) / k0;
        let want = z0 - rebound;
        let got = ruts.at(x, y).plastic;
        eprintln!(
            "{name}: rut {:.3} mm, Bekker {:.3} mm less rebound {:.3} mm, load {fz:.2} N",
            got * 1e3,
            z0 * 1e3,
            rebound * 1e3
        );
        assert!(
            (got - want).abs() < 0.1 * want,
            "{name}: rut {:.3} mm against Bekker {:.3} mm (z0 {:.3}, load {fz:.1} N)",
            got * 1e3,
            want * 1e3,
            z0 * 1e3
        );
    }
    let st = ruts.stats();
    assert!(st.touched_nodes > 0 && st.max_depth_m > 0.005);
    // Sparse: a few tens of bytes per touched node, tiles included.
    assert!(
        st.bytes as f64 / (st.touched_nodes as f64) < 100.0,
        "{st:?}"
    );
}

#[test]
fn a_second_pass_in_a_rut_costs_the_analytic_multi_pass_compaction() {
    let wheel = SoilWheel::new(sand(), R, B);
    let (n, slip) = (wheel.model.soil.n, 0.05);
    let contact = |z: f64, rut: Rut| TyreContact {
        slip,
        sinkage: z,
        radius: R,
        width: B,
        rut,
        ..Default::default()
    };
    // First pass: a wheel at the robot's static load sinks to z1 and
    // leaves its rut.
    let z1 = wheel.sinkage_for_support(24.53, slip).unwrap();
    let rut = wheel.rut(z1, B).unwrap();
    assert!(rut.plastic > 0.9 * z1 && rut.plastic < z1, "{rut:?}");
    let rc1 = wheel.forces(&contact(z1, Rut::default())).compaction;
    // A heavier second wheel sinks 7 % deeper: only the new sinkage costs
    // compaction. Bekker's Rc = b k z^(n+1) / (n+1) per pass gives the
    // ratio (z2^(n+1) - z1^(n+1)) / z1^(n+1) independently of the
    // constants; 10 % for Wong-Reece's shifted stress peak.
    let z2 = 1.07 * z1;
    let rc2 = wheel.forces(&contact(z2, rut)).compaction;
    let want = (z2.powf(n + 1.0) - z1.powf(n + 1.0)) / z1.powf(n + 1.0);
    let got = rc2 / rc1;
    assert!(
        (got - want).abs() < 0.1 * want,
        "second pass Rc ratio {got:.4} against {want:.4}"
    );
    // The same wheel again at the same load: the reload line carries it
    // back to exactly the first pass's sinkage (elastic: p_u at z_u), no
    // new plastic sinkage, and it pays no compaction: it rolls easier.
    let k = 30e3;
    let d1 = z1 + wheel.load_at(z1, slip) / k;
    assert!((wheel.sinkage(d1, k, slip, Rut::default()) - z1).abs() < 1e-6);
    let z = wheel.sinkage(d1, k, slip, rut);
    assert!((z - z1).abs() < 1e-9, "{z} against {z1}");
    assert!(wheel.forces(&contact(z, rut)).compaction < 1e-6 * rc1);
    // A lighter wheel in the rut stays on the reload line, short of z_u.
    let light = wheel.sinkage(rut.plastic + 0.5 * (z1 - rut.plastic), k, slip, rut);
    assert!(light > rut.plastic && light < z1, "{light}");
    eprintln!(
        "z1 {:.3} mm, rut {:.3} mm, Rc1 {rc1:.3} N, Rc2 {rc2:.3} N, ratio {got:.4} vs {want:.4}",
        z1 * 1e3,
        rut.plastic * 1e3
    );
}

#[test]
fn rear_wheels_in_the_front_ruts_roll_easier_than_on_fresh_soil() {
    let on = drive(&ruts_4wd(&["duration=3.0"])).1;
    let off = drive(&ruts_4wd(&["duration=3.0", "deformation.enabled=false"])).1;
    for ((name, _, t_on), (_, _, t_off)) in on.iter().zip(&off) {
        if name.starts_with("rear") {
            assert!(
                *t_on < 0.8 * t_off,
                "{name}: resistive torque {t_on:.3} N m in the rut, {t_off:.3} on fresh soil"
            );
        }
    }
}

#[test]
fn soils_without_rebound_and_runs_without_deformation_are_unchanged() {
    // Lean clay has no rebound parameters: deformation on changes nothing.
    let clay = ["duration=1.0", "surface.default=\"lean_clay_robot\""];
    let (a, _) = drive(&ruts_4wd(&clay));
    let mut off = clay.to_vec();
    off.push("deformation.enabled=false");
    let (b, _) = drive(&ruts_4wd(&off));
    assert_eq!(a.root_pose(0).0, b.root_pose(0).0);
    assert_eq!(a.state.ruts.as_ref().unwrap().stats().touched_nodes, 0);
    assert!(b.state.ruts.is_none());
    // And deformation on is reproducible to the bit.
    let (c, _) = drive(&ruts_4wd(&["duration=1.0"]));
    let (d, _) = drive(&ruts_4wd(&["duration=1.0"]));
    assert_eq!(c.root_pose(0), d.root_pose(0));
    assert_eq!(
        c.state.ruts.as_ref().unwrap().nodes(),
        d.state.ruts.as_ref().unwrap().nodes()
    );
}

#[test]
fn the_recording_shows_the_ruts_growing_tile_by_tile() {
    use foxglove::Decode as _;
    let s = ruts_4wd(&["duration=2.5"]);
    let out = std::env::temp_dir().join("terrasim_ruts_mcap");
    let _ = std::fs::remove_dir_all(&out);
    let bytes = common::recorded_mcap(&s, &out);
    let mut times = Vec::new();
    let mut latest = std::collections::BTreeMap::new();
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        let m = m.unwrap();
        if m.channel.topic != "/ruts" {
            continue;
        }
        times.push(m.log_time);
        let u = foxglove::messages::SceneUpdate::decode(&m.data[..]).unwrap();
        for e in u.entities {
            latest.insert(e.id.clone(), e);
        }
    }
    // Once per simulated second, from t = 1 s (nothing pressed at t = 0),
    // and at the end what the last half second pressed.
    assert_eq!(times, vec![1_000_000_000, 2_000_000_000, 2_500_000_000]);
    // The latest version of every tile holds exactly the nodes the soil
    // remembers at the end (the same run, stepped here).
    let mut w = World::build(&s).unwrap();
    for _ in 0..s.ticks() {
        w.step().unwrap();
    }
    let nodes = w.state.ruts.as_ref().unwrap().nodes();
    let vertices: usize = latest.values().map(|e| e.triangles[0].points.len()).sum();
    assert_eq!(vertices, nodes.len());
    // Deeper is darker: the deepest node's colour against a shallow one's.
    let all: Vec<_> = latest
        .values()
        .flat_map(|e| e.triangles[0].colors.iter().map(|c| c.r))
        .collect();
    let (lo, hi) = all
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), r| {
            (a.min(*r), b.max(*r))
        });
    assert!(lo < hi, "one colour for every depth");
    // And the layout's 3D panel shows the topic.
    let layout = std::fs::read_to_string(out.join("layout.json")).unwrap();
    assert!(layout.contains("\"/ruts\""));
}

/// Robot 0 on flat deformable dry sand with drive `drive`.
fn sand_run(drive: &str, duration: f64) -> Scenario {
    let rest = format!(
        "[deformation]\nenabled = true\n{}",
        common::robot_entry("r0", 0.0, 0.0, 0.0, drive)
    );
    common::scenario(
        "ruts_passivity",
        &common::flat_text(
            "ruts_passivity",
            "dry_sand_robot",
            200.0,
            duration,
            0.001,
            2,
            &rest,
        ),
    )
}

#[test]
fn ruts_make_no_energy_from_nothing_coasting_or_driving_back_through_them() {
    // Coasting either way over fresh sand, then at rest in its ruts: the
    // speed only falls, and the run's own energy monitor (energy above
    // the initial plus the motors' work, [monitor]) has nothing to say.
    for v0 in [3.0f64, -3.0] {
        let s = sand_run("{ mode = \"torque\", torque = [0.0, 0.0, 0.0, 0.0] }", 6.0);
        let mut w = World::build(&s).unwrap();
        for &h in &w.state.robots[0].bodies {
            w.state.physics.bodies[h].set_linvel(rapier3d::math::Vector::new(v0, 0.0, 0.0), true);
        }
        let desc = &w.model.robots[0].desc;
        let r = &mut w.state.robots[0];
        for (ws, wd) in r.wheels.iter_mut().zip(&desc.wheels) {
            ws.spin.omega = v0 / wd.radius;
        }
        let (mut v, mut x) = (Vec::new(), Vec::new());
        for _ in 0..s.ticks() {
            w.step().unwrap();
            v.push(w.robot_velocity(0).x);
            x.push(w.root_pose(0).0.x);
        }
        // As src/tests/passivity.rs asks of fresh soil: until it stops the
        // speed never grows (1 mm/s for the first ring of the springs);
        // after, at most the elastic return of the deflections that
        // braked it (2 mm, 1 cm/s) and then nothing.
        let stop = v.iter().position(|v| v.abs() < 1e-3).expect("it stops");
        let mut lowest = v0.abs();
        for &s in &v[..stop] {
            assert!(s.abs() <= lowest + 1e-3, "from {v0}: speed grew to {s}");
            lowest = lowest.min(s.abs());
        }
        let back = x[stop..]
            .iter()
            .map(|p| (x[stop] - p) * v0.signum())
            .fold(0.0, f64::max);
        let n = x.len();
        assert!(back < 2e-3, "from {v0}: came back {back} m");
        assert!(
            (x[n - 1] - x[n - 1001]).abs() < 1e-4,
            "from {v0}: still moving"
        );
        assert!(
            w.state.monitor.warnings.is_empty(),
            "{:?}",
            w.state.monitor.warnings
        );
    }
    // Forward for 2 s, then full reverse back along its own ruts.
    let s = sand_run(
        "{ mode = \"schedule\", points = [[0.0, 0.4, 0.4, 0.4, 0.4], [2.0, 0.4, 0.4, 0.4, 0.4], [2.2, -0.4, -0.4, -0.4, -0.4]] }",
        6.0,
    );
    let mut w = World::build(&s).unwrap();
    let x0 = w.root_pose(0).0.x;
    let mut far = 0.0f64;
    for _ in 0..s.ticks() {
        w.step().unwrap();
        far = far.max(w.root_pose(0).0.x - x0);
    }
    assert!(far > 0.3, "went only {far} m forward");
    assert!(w.root_pose(0).0.x - x0 < 0.5 * far, "never came back");
    assert!(
        w.state.monitor.warnings.is_empty(),
        "{:?}",
        w.state.monitor.warnings
    );
    assert!(w.state.ruts.as_ref().unwrap().stats().max_depth_m > 0.005);
}

#[test]
fn the_2wd_caster_leaves_its_own_rut_on_the_centre_line() {
    // robot_2wd.urdf's ball caster runs on the centre line (y = 0), its
    // wheels at +-0.22 m: three tracks, the caster's as narrow as the
    // ball's chord at its sinkage (2 sqrt(2 r z), a few cm).
    let s = ruts_4wd(&[
        "duration=3.0",
        "robot[0].urdf=\"../robot_2wd.urdf\"",
        "robot[0].drive.target=[20.0, 20.0]",
    ]);
    let (w, _) = drive(&s);
    let ruts = w.state.ruts.as_ref().unwrap();
    let y = w.root_pose(0).0.y;
    let across: Vec<f64> = (-30..=30)
        .map(|j| ruts.at(-14.0, y + j as f64 * 0.01).plastic)
        .collect();
    let centre = across[25..=35].iter().filter(|d| **d > 0.0).count();
    assert!(
        (1..=8).contains(&centre),
        "caster track {centre} nodes wide: {across:?}"
    );
    assert!(w.state.robots[0].caster_sinkage[0] > 0.0);
}
