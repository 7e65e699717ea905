//! One tick of a run: sensors, estimators and controllers at their rates,
//! then per physics substep the wheel and caster forces (robots side by
//! side), the ruts they pressed, the disturbances and rapier's step; then
//! the run's watch over its physics and its scores.

use super::{Sim, SimError, each_robot, monitor};

impl Sim {
    pub(super) fn step_on_pool(&mut self) -> Result<(), SimError> {
        if let Some(why) = &self.state.halted {
            return Err(SimError::Halted(why.clone()));
        }
        let t = self.time();
        let t0 = std::time::Instant::now();
        let m = self.model.clone();
        if self.state.tick.is_multiple_of(m.sensor_every) {
            self.run_estimators();
        }
        let control = self.state.tick.is_multiple_of(m.control_every);
        if control {
            self.run_controllers();
        }
        if control {
            for (r, rm) in self.state.robots.iter_mut().zip(&m.robots) {
                r.control(rm, t);
            }
        }
        let h = m.dt / m.substeps as f64;
        let mut t0 = {
            let now = std::time::Instant::now();
            self.profile.control_s += (now - t0).as_secs_f64();
            now
        };
        for _ in 0..m.substeps {
            let parallel = self.side_by_side();
            let s = &mut self.state;
            let ground = crate::terrain::Ground {
                terrain: &m.terrain,
                ruts: s.ruts.as_ref(),
            };
            let bodies = &s.physics.bodies;
            let none = vec![(); s.robots.len()];
            each_robot(&m.robots, &mut s.robots, parallel, none, |rm, r, ()| {
                r.compute_forces(rm, bodies, ground, h)
            });
            let physics = &mut *s.physics;
            for r in &mut s.robots {
                r.write_forces(&mut physics.bodies, &mut physics.impulse_joints);
            }
            // Every wheel read the soil as the tick found it; now what
            // they pressed, in a fixed order.
            if let Some(ruts) = &mut s.ruts {
                for r in &mut s.robots {
                    let wheels = r.wheels.iter_mut().filter_map(|w| w.imprint.take());
                    for m in wheels {
                        ruts.press(&m);
                    }
                    for m in r.caster_imprints.iter_mut().filter_map(Option::take) {
                        ruts.press(&m);
                    }
                }
            }
            for d in &m.disturbances {
                if (d.on..d.off).contains(&s.tick) {
                    let rb = &mut s.physics.bodies[s.robots[d.robot].bodies[d.body]];
                    let w = rb.rotation() * d.torque;
                    rb.add_torque(w, false);
                    let work = w.dot(rb.angvel()) * h;
                    s.robots[d.robot].disturbance_work += work;
                }
            }
            let t1 = std::time::Instant::now();
            s.physics.step_with_events(&m.hooks, &());
            // Every body keeps rapier's default of no extra solver
            // iterations, so each solver substep is h / iterations.
            let solver = h / s.physics.integration_parameters.num_solver_iterations as f64;
            for r in &mut s.robots {
                r.read_holds(&s.physics.impulse_joints, solver);
            }
            let t2 = std::time::Instant::now();
            self.profile.terrasim_s += (t1 - t0).as_secs_f64();
            self.profile.rapier_s += (t2 - t1).as_secs_f64();
            t0 = t2;
        }
        self.state.tick += 1;
        let checked = self.check();
        if let Err(e) = &checked {
            self.state.halted = Some(e.to_string());
        } else {
            self.score();
        }
        self.profile.monitor_s += t0.elapsed().as_secs_f64();
        checked
    }

    /// The scores' update after a tick: every tick's summary figures, and
    /// at record ticks the formation and estimation scores.
    fn score(&mut self) {
        let mut scores = std::mem::take(&mut self.state.scores);
        scores.update(self);
        if self.state.tick.is_multiple_of(self.model.record_every) {
            scores.record(self);
        }
        self.state.scores = scores;
    }

    fn check(&mut self) -> Result<(), SimError> {
        let time = self.time();
        let (m, s) = (&self.model, &mut self.state);
        for (k, (r, rm)) in s.robots.iter().zip(&m.robots).enumerate() {
            for &h in &r.bodies {
                let rb = &s.physics.bodies[h];
                let p = rb.translation();
                let v = rb.linvel();
                // A body more than a metre below the ground under it has
                // fallen through (the contact is never that deep).
                let ground = if p.is_finite() {
                    m.terrain.grid.height(p.x, p.y)
                } else {
                    0.0
                };
                let bad = if !p.is_finite() || !v.is_finite() || !rb.angvel().is_finite() {
                    Some("non-finite body state".to_string())
                } else if v.length() > 100.0 {
                    Some(format!("body speed {:.1} m/s exceeds 100 m/s", v.length()))
                } else if p.z < ground - 1.0 {
                    Some(format!(
                        "fell through the terrain (z = {:.2} m, ground {ground:.2} m below it)",
                        p.z
                    ))
                } else {
                    None
                };
                if let Some(what) = bad {
                    return Err(SimError::Diverged {
                        tick: s.tick,
                        time,
                        robot: rm.name.clone(),
                        what,
                    });
                }
            }
            // Body masses are filled in by rapier's first step.
            if s.tick == 0 {
                continue;
            }
            let (energy, kinetic) = r.mechanical_energy(rm, &s.physics.bodies);
            let root = &s.physics.bodies[r.bodies[0]];
            let p = root.translation();
            let reach = r.bodies.iter().fold(0.0f64, |m, &h| {
                let q = s.physics.bodies[h].translation();
                m.max(q.x.abs()).max(q.y.abs()).max(q.z.abs())
            });
            let reading = monitor::Reading {
                energy,
                kinetic,
                motor_work: r.work,
                motor_energy: r.energy,
                disturbance_work: r.disturbance_work,
                position: [p.x, p.y],
                joint_excess: r.joint_excess(rm, &s.physics.bodies),
                reach,
                speed: root.linvel().length(),
            };
            if let Err(stop) = s.monitor.watch(k, &rm.name, time, &reading) {
                return Err(SimError::Stopped {
                    tick: s.tick,
                    time,
                    robot: stop.robot,
                    what: stop.what,
                });
            }
        }
        Ok(())
    }
}
