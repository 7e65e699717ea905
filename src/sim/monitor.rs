//! The run's own watch over its physics, every tick: a robot leaving the
//! terrain, mechanical energy appearing from nothing, a pivot passing its
//! limit. What it sees goes into summary.json as warnings; past the
//! scenario's `[monitor]` thresholds (or on leaving the terrain, by default)
//! it stops the run with a report, as a divergence does.

use crate::scenario::{MonitorSpec, OnEvent};

pub use crate::metrics::Warning;

/// What one robot's watch needs to remember.
#[derive(Clone, Debug, Default)]
struct Watch {
    /// Mechanical energy at the first watched tick, J.
    e0: Option<f64>,
    /// Motors' net work at that tick, J.
    work0: f64,
    /// Disturbances' work at that tick, J.
    disturbance0: f64,
    /// Kinetic energy at that tick, J.
    kinetic0: f64,
    /// Motors' delivered energy at that tick, J.
    delivered0: f64,
}

/// What a robot's state is, for the watch, at one tick.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Reading {
    /// Mechanical energy (kinetic, potential, wheel spin), J.
    pub energy: f64,
    /// Kinetic energy, J.
    pub kinetic: f64,
    /// Net work of the motors so far, J.
    pub motor_work: f64,
    /// Energy the motors delivered so far, J.
    pub motor_energy: f64,
    /// Work of the scenario's disturbances so far, J.
    pub disturbance_work: f64,
    /// Root position [x, y], m.
    pub position: [f64; 2],
    /// Largest amount any pivot is past its limit, rad (<= 0 within them).
    pub joint_excess: f64,
    /// Largest |coordinate| of any of the robot's bodies, m.
    pub reach: f64,
    /// Speed of the root body, m/s.
    pub speed: f64,
}

/// The spacing of the rigid bodies' floating-point numbers at magnitude
/// `x` (one ulp of [`crate::math::Real`]), m.
pub(crate) fn spacing(x: f64) -> f64 {
    let x = x.abs() as crate::math::Real;
    x.next_up() - x
}

/// The watch over every robot of a run.
#[derive(Clone, Debug)]
pub(crate) struct Monitor {
    spec: MonitorSpec,
    /// The smallest step of the position integration (rapier's substep
    /// divided by its solver iterations, each of which moves the bodies), s.
    step_s: f64,
    /// The terrain's extent: [x0, y0, x1, y1], m.
    extent: [f64; 4],
    watches: Vec<Watch>,
    /// Everything seen so far.
    pub warnings: Vec<Warning>,
}

/// Why the watch stopped a run.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Stop {
    /// Robot.
    pub robot: String,
    /// What was seen.
    pub what: String,
}

impl Monitor {
    /// A watch over `robots` robots on a terrain of extent [x0, y0, x1, y1],
    /// whose positions advance in steps of `step_s` seconds.
    pub(crate) fn new(spec: MonitorSpec, extent: [f64; 4], robots: usize, step_s: f64) -> Self {
        Self {
            spec,
            step_s,
            extent,
            watches: vec![Watch::default(); robots],
            warnings: Vec::new(),
        }
    }

    fn note(&mut self, robot: &str, kind: &'static str, time: f64, worst: f64, detail: String) {
        match self
            .warnings
            .iter_mut()
            .find(|w| w.robot == robot && w.kind == kind)
        {
            Some(w) => {
                w.ticks += 1;
                w.worst = w.worst.max(worst);
            }
            None => self.warnings.push(Warning {
                robot: robot.to_string(),
                kind,
                first_s: time,
                ticks: 1,
                worst,
                detail,
            }),
        }
    }

    /// Watch robot `k` (named `robot`) at `time` (s).
    pub(crate) fn watch(
        &mut self,
        k: usize,
        robot: &str,
        time: f64,
        r: &Reading,
    ) -> Result<(), Stop> {
        let [x0, y0, x1, y1] = self.extent;
        let [x, y] = r.position;
        let out = (x0 - x).max(x - x1).max(y0 - y).max(y - y1);
        if out > 0.0 {
            let what = format!(
                "left the terrain at ({x:.2}, {y:.2}) m; it spans x {x0}..{x1}, y {y0}..{y1} m"
            );
            if self.spec.leave_terrain == OnEvent::Stop {
                return Err(Stop {
                    robot: robot.into(),
                    what,
                });
            }
            self.note(robot, "left_terrain", time, out, what);
        }
        let w = &mut self.watches[k];
        if w.e0.is_none() {
            *w = Watch {
                e0: Some(r.energy),
                work0: r.motor_work,
                disturbance0: r.disturbance_work,
                kinetic0: r.kinetic,
                delivered0: r.motor_energy,
            };
        }
        let e0 = w.e0.unwrap_or(r.energy);
        let disturbance = r.disturbance_work - w.disturbance0;
        let gain = r.energy - e0 - (r.motor_work - w.work0) - disturbance;
        let scale = (w.kinetic0 + (r.motor_energy - w.delivered0) + disturbance.abs())
            .max(self.spec.energy_floor_j);
        if gain > self.spec.energy_warn * scale {
            let what = format!(
                "mechanical energy {gain:.2} J above its initial value plus the work put in \
                 ({:.1} % of the {scale:.1} J in play)",
                100.0 * gain / scale
            );
            if gain > self.spec.energy_stop * scale {
                return Err(Stop {
                    robot: robot.into(),
                    what: format!("energy from nothing: {what}"),
                });
            }
            self.note(robot, "energy_gain", time, gain, what);
        }
        let past = r.joint_excess.to_degrees();
        if past > self.spec.joint_warn_deg {
            let what = format!("a pivot {past:.1} deg past its limit");
            if past > self.spec.joint_stop_deg {
                return Err(Stop {
                    robot: robot.into(),
                    what,
                });
            }
            self.note(robot, "joint_limit", time, past, what);
        }
        // A position far from the origin cannot hold a small step: each
        // step's v h is rounded to the spacing of the numbers there, so the
        // robot drifts or stands still while its velocity is right (what the
        // energy watch cannot see).
        if r.speed >= self.spec.precision_speed_mps {
            let moved = r.speed * self.step_s;
            let ulp = spacing(r.reach);
            let ratio = ulp / moved;
            if ratio > self.spec.precision_ratio {
                let what = format!(
                    "position {:.0} m from the origin holds {ulp:.3e} m, {:.2e} of the \
                     {moved:.3e} m it moves per integration step at {:.3} m/s \
                     (limit {:.0e}): its path is rounded; move the terrain's origin \
                     near the robots",
                    r.reach, ratio, r.speed, self.spec.precision_ratio
                );
                self.note(robot, "precision", time, ratio, what);
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn reading(energy: f64, work: f64, position: [f64; 2], joint: f64) -> Reading {
        Reading {
            energy,
            kinetic: 0.0,
            motor_work: work,
            motor_energy: work.max(0.0),
            disturbance_work: 0.0,
            position,
            joint_excess: joint,
            reach: position[0].abs().max(position[1].abs()),
            speed: 0.0,
        }
    }

    #[test]
    fn a_position_too_coarse_for_its_step_warns() {
        let spec = MonitorSpec::default();
        // 0.75 m/s in 0.25 ms / 2 iterations: 94 um per step.
        let step = 0.25e-3 / 2.0;
        let mut m = Monitor::new(spec, [-1e12, -1e12, 1e12, 1e12], 1, step);
        let at = |x: f64, speed: f64| Reading {
            reach: x,
            speed,
            ..reading(0.0, 0.0, [x, 0.0], 0.0)
        };
        // 1e6 m (UTM northings are 5e6): f64 spacing 1.2e-10 m, 1.2e-6 of the step.
        m.watch(0, "r", 0.0, &at(1e6, 0.75)).unwrap();
        assert!(m.warnings.is_empty(), "{:?}", m.warnings);
        // 1e11 m: spacing 1.5e-5 m, 0.16 of the step: rounded.
        m.watch(0, "r", 1.0, &at(1e11, 0.75)).unwrap();
        assert_eq!(m.warnings.len(), 1);
        let w = &m.warnings[0];
        assert_eq!(w.kind, "precision");
        let expected = spacing(1e11) / (0.75 * step);
        assert!((w.worst - expected).abs() < 1e-12 * expected, "{}", w.worst);
        assert!((0.1..0.3).contains(&w.worst), "{}", w.worst);
        // At rest (below precision_speed_mps) nothing is judged.
        let mut m = Monitor::new(spec, [-1e12, -1e12, 1e12, 1e12], 1, step);
        m.watch(0, "r", 0.0, &at(1e11, 0.01)).unwrap();
        assert!(m.warnings.is_empty());
    }

    #[test]
    fn spacing_is_one_ulp_of_the_bodies_numbers() {
        // The bodies are double precision: 2^-52 relative.
        assert_eq!(spacing(1.0), f64::EPSILON);
        assert_eq!(spacing(-1024.0), 1024.0 * f64::EPSILON);
        assert_eq!(spacing(1500.0), 1024.0 * f64::EPSILON);
    }

    #[test]
    fn energy_from_nothing_warns_then_stops() {
        let mut m = Monitor::new(MonitorSpec::default(), [-10.0, -10.0, 10.0, 10.0], 1, 1e-3);
        // Work in explains the energy: nothing to say.
        m.watch(0, "r", 0.0, &reading(100.0, 0.0, [0.0; 2], 0.0))
            .unwrap();
        m.watch(0, "r", 1.0, &reading(150.0, 50.0, [0.0; 2], 0.0))
            .unwrap();
        assert!(m.warnings.is_empty());
        // 2 J beyond 50 J of work on a 50 J scale: 4 % > 2 %: a warning.
        m.watch(0, "r", 2.0, &reading(152.0, 50.0, [0.0; 2], 0.0))
            .unwrap();
        assert_eq!(m.warnings.len(), 1);
        assert_eq!(m.warnings[0].kind, "energy_gain");
        // 30 J beyond it: 60 % > 50 %: stop.
        let e = m
            .watch(0, "r", 3.0, &reading(180.0, 50.0, [0.0; 2], 0.0))
            .unwrap_err();
        assert!(e.what.contains("energy from nothing"), "{}", e.what);
    }

    #[test]
    fn leaving_the_terrain_stops_or_warns_as_asked() {
        let mut m = Monitor::new(MonitorSpec::default(), [-10.0, -5.0, 10.0, 5.0], 1, 1e-3);
        m.watch(0, "r", 0.0, &reading(0.0, 0.0, [9.9, 4.9], 0.0))
            .unwrap();
        let e = m
            .watch(0, "r", 1.0, &reading(0.0, 0.0, [10.1, 0.0], 0.0))
            .unwrap_err();
        assert!(e.what.contains("left the terrain"), "{}", e.what);
        let spec = MonitorSpec {
            leave_terrain: OnEvent::Warn,
            ..Default::default()
        };
        let mut m = Monitor::new(spec, [-10.0, -5.0, 10.0, 5.0], 1, 1e-3);
        m.watch(0, "r", 1.0, &reading(0.0, 0.0, [0.0, -5.5], 0.0))
            .unwrap();
        m.watch(0, "r", 2.0, &reading(0.0, 0.0, [0.0, -6.0], 0.0))
            .unwrap();
        assert_eq!(m.warnings[0].ticks, 2);
        assert!((m.warnings[0].worst - 1.0).abs() < 1e-12);
    }

    #[test]
    fn a_pivot_past_its_limit_warns_then_stops() {
        let mut m = Monitor::new(MonitorSpec::default(), [-10.0, -10.0, 10.0, 10.0], 1, 1e-3);
        m.watch(
            0,
            "r",
            0.0,
            &reading(0.0, 0.0, [0.0; 2], 0.5f64.to_radians()),
        )
        .unwrap();
        assert!(m.warnings.is_empty());
        m.watch(0, "r", 0.1, &reading(0.0, 0.0, [0.0; 2], 2f64.to_radians()))
            .unwrap();
        assert_eq!(m.warnings[0].kind, "joint_limit");
        assert!(
            m.watch(
                0,
                "r",
                0.2,
                &reading(0.0, 0.0, [0.0; 2], 12f64.to_radians())
            )
            .is_err()
        );
    }
}
