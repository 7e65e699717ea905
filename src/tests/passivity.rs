//! Passivity, direction of travel, symmetry and holding over every ground:
//! every surface of `terrain/surfaces.toml` and every soil of
//! `terrain/soils.toml` that carries the robot (docs/ARCHITECTURE.md §6,
//! "Physical invariants"). References are analytic: rest is rest, energy never exceeds
//! what went in, forward and reverse are mirror images, and on a grade the
//! robot holds below its resistance limit and rolls away above it. Every
//! soil with rebound parameters is run a second time with `[deformation]`
//! on (its ruts kept), where each of these must hold as well.

use super::common;

use rapier3d::prelude::Vector;
use terrasim::GRAVITY;
use terrasim::scenario::Scenario;
use terrasim::sim::World;
use terrasim::tyre::{SoilLibrary, SoilWheel, SurfaceLibrary, TyreContact, TyreModel};

/// Robot wheel radius and width (robot.urdf), m.
const R: f64 = 0.075;
const B: f64 = 0.076;
/// Static wheel load, N.
const W: f64 = 10.0 * GRAVITY / 4.0;

#[derive(Clone, Copy, PartialEq)]
enum Ground<'a> {
    Hard(&'a str),
    Soil(&'a str),
    /// A soil with `[deformation]` on: it keeps its ruts.
    Ruts(&'a str),
}

impl Ground<'_> {
    /// The surface's name in the libraries.
    fn name(&self) -> &str {
        match self {
            Ground::Hard(n) | Ground::Soil(n) | Ground::Ruts(n) => n,
        }
    }

    /// How failures name it.
    fn label(&self) -> String {
        match self {
            Ground::Ruts(n) => format!("{n} (deformable)"),
            g => g.name().to_string(),
        }
    }
}

fn hard_surfaces() -> Vec<String> {
    let lib = SurfaceLibrary::load(&common::repo("terrain/surfaces.toml")).unwrap();
    lib.names().map(String::from).collect()
}

/// Soils whose static sinkage under the robot stays within the tables
/// (half the radius): the ones that carry it.
fn carrying_soils() -> Vec<(String, SoilWheel)> {
    let lib = SoilLibrary::load(&common::repo("terrain/soils.toml")).unwrap();
    lib.names()
        .map(|n| {
            (
                n.to_string(),
                SoilWheel::new(lib.get(n).unwrap().clone(), R, B),
            )
        })
        .filter(|(_, m)| m.sinkage_for_support(W, 0.0).is_some())
        .collect()
}

/// Whether `soil` keeps ruts with `[deformation]` on (it has rebound
/// parameters; soils without them behave as with deformation off).
fn keeps_ruts(m: &SoilWheel) -> bool {
    m.model.soil.rebound.is_some()
}

/// A one-robot scenario on `grade` (dz/dx; 0: flat) of `ground`, with a
/// constant torque on every wheel, 1 ms steps, control at the physics rate.
fn scenario(urdf: &str, ground: Ground, grade: f64, torque: f64, duration: f64) -> Scenario {
    // robot.urdf drives four wheels, robot_2wd.urdf two (and rolls a caster).
    let driven = if urdf.contains("2wd") { 2 } else { 4 };
    let torques = vec![torque.to_string(); driven].join(", ");
    let terrain = if grade == 0.0 {
        "kind = \"flat\"\nsize = [600.0, 40.0]".to_string()
    } else {
        format!("kind = \"plane\"\nsize = [600.0, 40.0]\ngrade = [{grade}, 0.0]")
    };
    let deformation = match ground {
        Ground::Ruts(_) => "[deformation]\nenabled = true\nspacing = 0.01",
        _ => "",
    };
    let text = format!(
        r#"
name = "passivity"
duration = {duration}
dt = 0.001
control_rate_hz = 1000
surface_library = "../terrain/surfaces.toml"
soil_library = "../terrain/soils.toml"
[terrain]
{terrain}
[surface]
default = "{}"
{deformation}
[[robot]]
name = "r0"
urdf = "../{urdf}"
position = [0.0, 0.0]
drive = {{ mode = "torque", torque = [{torques}] }}
"#,
        ground.name()
    );
    common::scenario("passivity", &text)
}

/// Mechanical energy of robot 0: bodies' kinetic and potential energy plus
/// the wheels' spin energy, J.
fn energy(w: &World) -> f64 {
    let r = &w.state.robots[0];
    let potential: f64 = r
        .bodies
        .iter()
        .map(|&h| {
            let rb = &w.state.physics.bodies[h];
            rb.mass() * GRAVITY * rb.center_of_mass().z
        })
        .sum();
    kinetic(w) + potential
}

/// Kinetic energy of robot 0: every body's translation and rotation, and
/// every wheel's spin, J.
fn kinetic(w: &World) -> f64 {
    let desc = &w.model.robots[0].desc;
    let r = &w.state.robots[0];
    let bodies: f64 = r
        .bodies
        .iter()
        .map(|&h| w.state.physics.bodies[h].kinetic_energy())
        .sum();
    let spin: f64 = r
        .wheels
        .iter()
        .zip(&desc.wheels)
        .map(|(ws, wd)| 0.5 * wd.spin_inertia * ws.spin.omega * ws.spin.omega)
        .sum();
    bodies + spin
}

/// [`Trace::speed`] of robot 0, m/s: the energy of its planar motion
/// (each body's horizontal translation and yaw, URDF inertias, and every
/// wheel's spin) as the speed of straight rolling with it, over the
/// rolling mass m + sum I / R^2 (so rolling straight it is the speed
/// itself). Pitch and heave (a caster bulldozing, the tyre springs) are
/// left out; the energy balance covers them.
fn planar_speed(w: &World) -> f64 {
    let desc = &w.model.robots[0].desc;
    let r = &w.state.robots[0];
    let (mut k, mut m) = (0.0, 0.0);
    for (&h, b) in r.bodies.iter().zip(&desc.bodies) {
        let rb = &w.state.physics.bodies[h];
        let (u, wz) = (rb.linvel(), rb.angvel().z);
        k += 0.5 * b.mass * (u.x * u.x + u.y * u.y) + 0.5 * b.inertia.z_axis.z * wz * wz;
        m += b.mass;
    }
    for (ws, wd) in r.wheels.iter().zip(&desc.wheels) {
        k += 0.5 * wd.spin_inertia * ws.spin.omega * ws.spin.omega;
        m += wd.spin_inertia / (wd.radius * wd.radius);
    }
    (2.0 * k / m).sqrt()
}

/// Give every body of robot 0 the forward speed `v` (m/s) along x, and
/// every wheel the matching spin.
fn launch(w: &mut World, v: f64) {
    let desc = &w.model.robots[0].desc;
    let r = &mut w.state.robots[0];
    for &h in &r.bodies {
        w.state.physics.bodies[h].set_linvel(Vector::new(v, 0.0, 0.0), true);
    }
    for (ws, wd) in r.wheels.iter_mut().zip(&desc.wheels) {
        ws.spin.omega = v / wd.radius;
    }
}

/// What a run showed: forward speed of the whole robot per tick, its x
/// position, and the energy balance's worst excess over the work put in.
struct Trace {
    /// World-x velocity of the robot's centre of mass, m/s.
    v: Vec<f64>,
    /// World x of the root body, m.
    x: Vec<f64>,
    /// Speed whatever the heading, m/s: the planar motion's energy, yaw
    /// and wheel spin included, as straight rolling (`planar_speed`).
    speed: Vec<f64>,
    /// Horizontal position of the root body, m.
    xy: Vec<[f64; 2]>,
    /// Largest heading change from the start, rad.
    turned: f64,
    /// Sum over ticks of every rise of the mechanical energy beyond the
    /// work put in that tick, J.
    made: f64,
    /// max over t of E(t) - E(0) - motor work(0..t), J.
    excess: f64,
    /// The scale the excess is judged against: initial kinetic energy plus
    /// the motors' delivered energy, J.
    scale: f64,
    /// What the run's own monitor reported.
    warnings: Vec<terrasim::sim::Warning>,
}

fn run(ground: Ground, grade: f64, torque: f64, v0: f64, duration: f64) -> Trace {
    run_robot("robot.urdf", ground, grade, torque, v0, duration)
}

fn run_robot(urdf: &str, ground: Ground, grade: f64, torque: f64, v0: f64, duration: f64) -> Trace {
    let s = scenario(urdf, ground, grade, torque, duration);
    let mut w = World::build(&s).unwrap();
    // Launch, then one step fills rapier's mass properties (and the run's
    // own monitor takes its initial energy there too); then measure.
    launch(&mut w, v0);
    w.step().unwrap();
    let e0 = energy(&w);
    let work0 = w.state.robots[0].work;
    let ke0 = 0.5 * 10.0 * v0 * v0;
    let mut last = (e0, 0.0);
    let ticks = (duration / w.model.dt).round() as usize;
    let mut t = Trace {
        v: Vec::with_capacity(ticks),
        x: Vec::with_capacity(ticks),
        speed: Vec::with_capacity(ticks),
        xy: Vec::with_capacity(ticks),
        turned: 0.0,
        made: 0.0,
        excess: f64::NEG_INFINITY,
        scale: ke0,
        warnings: Vec::new(),
    };
    for _ in 0..ticks {
        w.step().unwrap();
        let (v, p) = (w.robot_velocity(0), w.root_pose(0).0);
        t.v.push(v.x);
        t.x.push(p.x);
        t.speed.push(planar_speed(&w));
        t.xy.push([p.x, p.y]);
        let work = w.state.robots[0].work - work0;
        let e = energy(&w);
        t.excess = t.excess.max(e - e0 - work);
        t.made += (e - last.0 - (work - last.1)).max(0.0);
        last = (e, work);
        let yaw = w.root_pose(0).1.to_euler(rapier3d::glamx::EulerRot::ZYX).0;
        t.turned = t.turned.max(yaw.abs());
    }
    t.scale += w.state.robots[0].energy;
    t.warnings = w.state.monitor.warnings.clone();
    t
}

fn grounds<'a>(hard: &'a [String], soils: &'a [(String, SoilWheel)]) -> Vec<Ground<'a>> {
    hard.iter()
        .map(|n| Ground::Hard(n))
        .chain(soils.iter().map(|(n, _)| Ground::Soil(n)))
        .chain(
            soils
                .iter()
                .filter(|(_, m)| keeps_ruts(m))
                .map(|(n, _)| Ground::Ruts(n)),
        )
        .collect()
}

/// Energy from nothing: what the balance allows beyond the work put in.
/// 1 % of the energy in play (the issue's bound), plus 0.05 J for the
/// initial settling of the tyre springs (~0.01 J each).
fn assert_no_energy_from_nothing(g: Ground, what: &str, t: &Trace) {
    let allowed = 0.01 * t.scale + 0.05;
    assert!(
        t.excess <= allowed,
        "{} {what}: energy grew {:.3} J beyond the work put in (allowed {allowed:.3} J)",
        g.label(),
        t.excess
    );
    // The run's own monitor (`[monitor]`) agrees: nothing to report.
    assert!(
        t.warnings.is_empty(),
        "{} {what}: {:?}",
        g.label(),
        t.warnings
    );
}

#[test]
fn zero_torque_from_rest_stays_at_rest_on_every_ground() {
    let (hard, soils) = (hard_surfaces(), carrying_soils());
    let mut failures = Vec::new();
    // Both robots: the 2WD's caster has its own ground law.
    for urdf in ["robot.urdf", "robot_2wd.urdf"] {
        for g in grounds(&hard, &soils) {
            let t = run_robot(urdf, g, 0.0, 0.0, 0.0, 5.0);
            let moved = t.x.iter().map(|x| (x - t.x[0]).abs()).fold(0.0, f64::max);
            eprintln!(
                "{urdf} {}: at rest moved {:.4} mm, energy excess {:.4} J",
                g.label(),
                moved * 1e3,
                t.excess
            );
            // The issue's bound: < 1 cm in 5 s (before: sand -6.8 m/s after 5 s).
            if moved >= 0.01 {
                failures.push(format!("{urdf} {}: moved {moved:.4} m", g.label()));
            }
            assert_no_energy_from_nothing(g, &format!("{urdf} at rest"), &t);
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
}

#[test]
fn coasting_either_way_only_loses_speed_and_never_comes_back() {
    let (hard, soils) = (hard_surfaces(), carrying_soils());
    let mut failures = Vec::new();
    let cases = grounds(&hard, &soils)
        .into_iter()
        .flat_map(|g| ["robot.urdf", "robot_2wd.urdf"].map(|u| (u, g)));
    for (urdf, g) in cases {
        for v0 in [3.0, -3.0] {
            // Hard ground stops within ~26 s (rolling resistance 0.015 on
            // 13.6 kg of effective mass); soils sooner.
            let t = run_robot(urdf, g, 0.0, 0.0, v0, 30.0);
            let name = format!("{urdf} {}", g.label());
            // Measured whatever the heading: the 2WD robot coasting forward
            // is directionally unstable (its free caster trails the driven
            // axle; src/tests/directional_stability.rs predicts the 3.96 1/s
            // divergence and sees it), so it turns while it slows; a
            // world-x speed would count the turn as braking, and a turning
            // body trades its centre's speed for yaw and back. Speed here
            // counts both (`Trace::speed`), motion is horizontal distance.
            let Some(stop) = t.speed.iter().position(|&v| v < 1e-3) else {
                failures.push(format!(
                    "{name} from {v0}: still at {:.3} m/s after 30 s",
                    t.speed.last().unwrap()
                ));
                continue;
            };
            // Until it stops, the speed may not grow above the lowest it has
            // been (1 mm/s for the tyre springs' first ring).
            let mut lowest = v0.abs();
            let mut grew = 0.0f64;
            for &v in &t.speed[..stop] {
                grew = grew.max(v - lowest);
                lowest = lowest.min(v);
            }
            // A robot that turned may trade speed with its roll and pitch
            // and back, so there the rule is what makes it hold: it made
            // no energy, tick by tick (0.05 J in all, the tyre springs'
            // settling allowed in the balance).
            if t.turned > 10f64.to_radians() {
                if t.made > 0.05 {
                    failures.push(format!(
                        "{name} from {v0}: turned {:.0} deg and made {:.4} J",
                        t.turned.to_degrees(),
                        t.made
                    ));
                }
            } else if grew > 1e-3 {
                failures.push(format!("{name} from {v0}: speed grew by {grew:.4} m/s"));
            }
            // Once stopped it never comes back: the only motion left is the
            // elastic return of the deflections that braked it (the tyre's,
            // x = F sigma / (dF/ds): 0.07 mm for the rolling resistance on
            // robot_dry; the soil's shear: 1.3 mm for the 2WD on loose
            // dry_sand, K = 25 mm, whose free caster holds nothing),
            // bounded at 2 mm and 1 cm/s, and nothing after it.
            let apart = |a: [f64; 2], b: [f64; 2]| (a[0] - b[0]).hypot(a[1] - b[1]);
            let back = t.xy[stop..]
                .iter()
                .map(|&p| apart(p, t.xy[stop]))
                .fold(0.0, f64::max);
            let back_speed = t.speed[stop..].iter().copied().fold(0.0, f64::max);
            let n = t.xy.len();
            let last = apart(t.xy[n - 1], t.xy[n - 1001]);
            eprintln!(
                "{name} from {v0}: stopped at {:.2} s, back {:.2} mm at up to {:.2} mm/s, \
                 last second {:.3} mm, energy excess {:.4} J",
                stop as f64 * 1e-3,
                back * 1e3,
                back_speed * 1e3,
                last * 1e3,
                t.excess
            );
            if back > 2e-3 || back_speed > 1e-2 || last > 1e-4 {
                failures.push(format!(
                    "{name} from {v0}: came back {:.2} mm at up to {:.2} mm/s, {:.3} mm in the last second",
                    back * 1e3,
                    back_speed * 1e3,
                    last * 1e3
                ));
            }
            assert_no_energy_from_nothing(g, &format!("coasting from {v0}"), &t);
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
}

#[test]
fn a_robot_spinning_out_on_ice_makes_no_energy() {
    // The 2WD robot coasting forward turns away (directionally unstable,
    // src/tests/directional_stability.rs); on ice, nudged by a small yaw rate,
    // it spins out: its rear wheels slide sideways with almost no forward
    // speed. Nothing drives it, so its mechanical energy (bodies and wheel
    // spin) may only fall, tick by tick. Reference: passivity. Tolerance:
    // 0.05 J summed over every tick's rise, the tyre springs' settling
    // allowed in the energy balance above. The low-speed tyre damping once
    // counted only the forward speed and damped tan a's rate as v_long
    // crossed zero, pushing with the slide: 2.85 J made over the spin,
    // 0.026 J in one tick.
    let s = scenario("robot_2wd.urdf", Ground::Hard("ice"), 0.0, 0.0, 12.0);
    let mut w = World::build(&s).unwrap();
    launch(&mut w, 3.0);
    let root = w.state.robots[0].bodies[0];
    w.state.physics.bodies[root].set_angvel(Vector::new(0.0, 0.0, 0.05), true);
    w.step().unwrap();
    let (mut last, mut made) = (energy(&w), 0.0);
    let ticks = (12.0 / w.model.dt).round() as usize;
    for _ in 0..ticks {
        w.step().unwrap();
        let e = energy(&w);
        made += (e - last).max(0.0);
        last = e;
    }
    let (p, q) = w.root_pose(0);
    let heading = q.to_euler(rapier3d::glamx::EulerRot::ZYX).0;
    // It did spin out: far off its line and turned past a right angle.
    assert!(
        p.y.abs() > 0.5 && heading.abs() > std::f64::consts::FRAC_PI_2,
        "no spin-out: y {:.2} m, heading {:.2} rad",
        p.y,
        heading
    );
    eprintln!(
        "spin-out: y {:.2} m, heading {heading:.2} rad, made {made:.5} J",
        p.y
    );
    assert!(made <= 0.05, "the spin made {made:.4} J");
}

#[test]
fn reverse_mirrors_forward_and_never_passes_the_no_load_speed() {
    let (hard, soils) = (hard_surfaces(), carrying_soils());
    // No-load speed of the motor at the rim (robot.urdf: 155 rad/s).
    let no_load = 155.0 * R;
    let mut failures = Vec::new();
    for g in grounds(&hard, &soils) {
        let fwd = run(g, 0.0, 0.8, 0.0, 15.0);
        let rev = run(g, 0.0, -0.8, 0.0, 15.0);
        assert_no_energy_from_nothing(g, "driving forward", &fwd);
        assert_no_energy_from_nothing(g, "driving backward", &rev);
        let (vf, vr) = (*fwd.v.last().unwrap(), -*rev.v.last().unwrap());
        let name = g.label();
        eprintln!("{name}: forward {vf:.3} m/s, reverse {vr:.3} m/s");
        // Symmetric ground, mirrored problem: the same speed within 5 %
        // (the issue's bound; before: sand 7.9 forward, 13.4 backward).
        if (vf - vr).abs() > 0.05 * vf.abs().max(vr.abs()).max(0.1) {
            failures.push(format!("{name}: forward {vf:.3} m/s, reverse {vr:.3} m/s"));
        }
        for (dir, t) in [("forward", &fwd), ("reverse", &rev)] {
            let top = t.v.iter().map(|v| v.abs()).fold(0.0, f64::max);
            if top > no_load {
                failures.push(format!(
                    "{name} {dir}: {top:.3} m/s above no-load {no_load:.3}"
                ));
            }
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
}

/// Compaction resistance of one wheel at its static sinkage over the
/// static load, from the direct Wong-Reece integration, plus the tyre's
/// rolling resistance: the holding limit as a grade (dz/dx), four wheels
/// carrying the robot's weight.
fn compaction_grade(m: &SoilWheel) -> f64 {
    let z = m.model.sinkage_for_load(W, 0.0).unwrap();
    m.model.forces_at(z, 0.0, 0.0).compaction / W + rolling_resistance()
}

/// The tyre's own rolling resistance coefficient (robot.urdf), which acts
/// on soil too: the tyre flexes under the same load.
fn rolling_resistance() -> f64 {
    terrasim::robot::RobotDesc::load(&common::repo("robot.urdf"))
        .unwrap()
        .tyre
        .rolling_resistance
}

/// Creep speed over the last second (m/s) and distance moved (m) of a
/// zero-torque robot released at rest on `grade`.
fn release(g: Ground, grade: f64, duration: f64) -> (f64, f64) {
    let t = run(g, grade, 0.0, 0.0, duration);
    let n = t.x.len();
    let creep = (t.x[n - 1] - t.x[n - 1001]).abs();
    (creep, (t.x[n - 1] - t.x[0]).abs())
}

#[test]
fn holds_on_a_hard_grade_below_rolling_resistance_and_rolls_away_above() {
    // robot.urdf: rolling resistance 0.015; a 1 % grade is below it.
    let mut failures = Vec::new();
    for n in hard_surfaces() {
        let g = Ground::Hard(&n);
        let (creep, moved) = release(g, 0.01, 5.0);
        eprintln!(
            "{n}: 1 % grade creep {:.4} mm/s, moved {:.3} mm",
            creep * 1e3,
            moved * 1e3
        );
        // The issue's bound: creep < 1 mm/s (before: 0.04 m/s for ever).
        if creep >= 1e-3 {
            failures.push(format!("{n}: creeps at {creep:.5} m/s on a 1 % grade"));
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
    // Above it, a 10 % grade on dry ground: free rolling. Reference, the
    // planar energy balance: (m + 4 Iw / R^2) a = m g (sin t - Crr cos t)
    // - 4 b w / R, integrated in closed form (a linear ODE in v).
    let t = run(Ground::Hard("robot_dry"), 0.1, 0.0, 0.0, 4.0);
    let (m, iw, crr, b) = (10.0, 0.005, 0.015, 1e-4);
    let th = 0.1f64.atan();
    let me = m + 4.0 * iw / (R * R);
    let a0 = m * GRAVITY * (th.sin() - crr * th.cos()) / me;
    let k = 4.0 * b / (R * R) / me;
    let dist = |t: f64| a0 / k * (t - (1.0 - (-k * t).exp()) / k);
    let got = (t.x[3999] - t.x[0]).abs() * th.cos().recip();
    let want = dist(4.0);
    eprintln!("10 % grade: rolled {got:.4} m in 4 s, free rolling {want:.4} m");
    // 2 %: the tyre's slip and the pivot take a little; a 20 % error in
    // the rolling resistance moves it 3 %.
    assert!(
        (got - want).abs() / want < 0.02,
        "rolled {got:.4} m in 4 s, free rolling {want:.4} m"
    );
}

#[test]
fn holds_on_a_soil_grade_below_compaction_resistance_and_rolls_away_above() {
    let mut failures = Vec::new();
    for (n, m) in carrying_soils() {
        let limit = compaction_grade(&m);
        // Rest in a rut of its own making holds as well as on fresh soil,
        // and rolling out of it still takes the fresh soil's compaction.
        let ruts = keeps_ruts(&m).then_some(Ground::Ruts(&n));
        for g in std::iter::once(Ground::Soil(&n)).chain(ruts) {
            let l = g.label();
            let (creep, moved) = release(g, 0.5 * limit, 5.0);
            eprintln!(
                "{l}: resistance grade {limit:.4}; at half: creep {:.4} mm/s, moved {:.2} mm",
                creep * 1e3,
                moved * 1e3
            );
            // Held: no creep (the issue's bound, 1 mm/s), and no more travel
            // than the shear needs to mobilise the holding force: the at-rest
            // bound (1 cm) plus the soil's shear deformation modulus K (the
            // displacement at which Janosi's law mobilises 63 % of the strength).
            if creep >= 1e-3 || moved > 0.01 + m.model.soil.k_shear {
                failures.push(format!(
                    "{l}: at half its compaction grade {:.4}: creep {creep:.5} m/s, moved {moved:.4} m",
                    0.5 * limit
                ));
            }
            if limit < 0.3 {
                let (_, moved) = release(g, 1.5 * limit + 0.01, 5.0);
                eprintln!("{l}: at 1.5x + 0.01 moved {moved:.3} m in 5 s");
                if moved < 0.3 {
                    failures.push(format!(
                        "{l}: above its compaction grade {:.4}: moved only {moved:.4} m in 5 s",
                        limit
                    ));
                }
            }
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
}

#[test]
fn soil_forces_are_mirrored_in_reverse_and_vanish_at_rest() {
    // The model in isolation: at full travel, backward at slip -s gives
    // exactly the negated forward forces at s; at rest and zero slip the
    // thrust and torque are zero (nothing pushes a wheel at rest).
    for (n, m) in carrying_soils() {
        let z = m.model.sinkage_for_load(W, 0.2).unwrap();
        for s in [-0.6, -0.2, 0.0, 0.1, 0.3, 0.8] {
            let at = |slip: f64, travel: f64| {
                m.forces(&TyreContact {
                    slip,
                    slip_angle: 0.1,
                    sinkage: z,
                    normal_load: W,
                    radius: R,
                    width: B,
                    travel,
                    ..Default::default()
                })
            };
            let (f, b) = (at(s, 1.0), at(-s, -1.0));
            let tol = 1e-9 * (1.0 + f.fx.abs());
            assert!((f.fx + b.fx).abs() < tol, "{n} s {s}: {} vs {}", f.fx, b.fx);
            assert!((f.resistive_torque + b.resistive_torque).abs() < tol);
            assert!(
                (f.fy - b.fy).abs() < tol,
                "{n}: lateral {} vs {}",
                f.fy,
                b.fy
            );
            assert!((f.compaction - b.compaction).abs() < tol);
            // Full forward travel: the thrust less the compaction is the
            // drawbar pull of the direct integration at that slip.
            if s >= 0.0 {
                let d = m.model.forces_at(z, s, 0.0);
                let dp = f.fx - f.compaction;
                assert!(
                    (dp - d.drawbar_pull).abs() < 0.02 * W,
                    "{n} s {s}: {dp} vs {}",
                    d.drawbar_pull
                );
            }
        }
        let rest = m.forces(&TyreContact {
            sinkage: z,
            normal_load: W,
            radius: R,
            width: B,
            travel: 0.0,
            ..Default::default()
        });
        assert!(
            rest.fx.abs() < 1e-12 && rest.resistive_torque.abs() < 1e-12,
            "{n}: {rest:?}"
        );
    }
}
