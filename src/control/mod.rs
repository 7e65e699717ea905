//! The controller stack of the paper, as pure models on plain f64 data (no
//! rapier types): potential-function formation control with nonlinear
//! dissipation, steering torque proportioning by a PID on bearing error,
//! and per-wheel slip set-point control. `sim` wires it to the scenario's
//! `[formation]` table; `metrics` scores the runs.

pub mod pid;
pub mod potential;
pub mod slip;
pub mod steering;

pub use pid::Pid;
pub use potential::{Dissipation, Leader, LogWell, Obstacle, ObstacleShape, PotentialField};
pub use slip::SlipController;
pub use steering::{SteerTrace, Steering, wrap_angle};

/// What a controller observes of one robot at a control tick.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Observation {
    /// Time, s.
    pub time: f64,
    /// Planar position [x, y], m.
    pub position: [f64; 2],
    /// Planar velocity [vx, vy] (world), m/s.
    pub velocity: [f64; 2],
    /// Heading, rad.
    pub heading: f64,
    /// Yaw rate about the body's up axis (a gyro's reading), rad/s,
    /// counter-clockwise positive.
    pub yaw_rate: f64,
    /// Per driven wheel: slip ratio (-).
    pub slip: Vec<f64>,
    /// Per driven wheel: normal load, N.
    pub load: Vec<f64>,
    /// Per driven wheel: whether it is on the robot's left side.
    pub left: Vec<bool>,
    /// Per driven wheel: torque the ground under it can transmit (peak
    /// adhesion x load x radius), N m; infinite where it has no peak (soil).
    pub transmittable: Vec<f64>,
    /// Per driven wheel: slip set-point from the ground under it (just
    /// below its force peak), -.
    pub slip_set_point: Vec<f64>,
    /// Positions [x, y] of the other robots within the world's
    /// `neighbour_range` (the pair potential's range in formation runs,
    /// every other robot otherwise), in the robots' order, m.
    pub others: Vec<[f64; 2]>,
}

/// A controller: observation in, one torque per driven wheel out (N m).
/// Implement it to plug your own controller into terrasim
/// (`Sim::set_controller`; see `examples/custom_controller.rs`). The
/// robots' controllers of a world stepped on several threads
/// (`Sim::set_threads`) run side by side, so a controller is `Send + Sync`;
/// a snapshot of a run copies its controllers, so a controller is `Clone`
/// (derive it: [`CloneController`] then comes for free).
pub trait Controller: Send + Sync + CloneController {
    /// Torques for this control tick of length `dt` (s).
    fn command(&mut self, obs: &Observation, dt: f64) -> Vec<f64>;

    /// What it did at its last tick, if it says (recorded on
    /// `/NAME/control`).
    fn trace(&self) -> Option<&ControlTrace> {
        None
    }
}

/// A boxed copy of a controller, for a run's snapshot: implemented for
/// every `Clone` controller.
pub trait CloneController {
    /// A copy of it, in its current state.
    fn clone_box(&self) -> Box<dyn Controller + Send>;
}

impl<T: Controller + Clone + 'static> CloneController for T {
    fn clone_box(&self) -> Box<dyn Controller + Send> {
        Box::new(self.clone())
    }
}

/// The formation controller's last tick, stage by stage (recorded for
/// debugging a controller).
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize)]
pub struct ControlTrace {
    /// The potential field's pull -grad V [x, y] (world), N.
    pub pull: [f64; 2],
    /// The dissipation force [x, y] (world), N.
    pub damping: [f64; 2],
    /// The steering law's bearing error and share.
    #[serde(flatten)]
    pub steering: SteerTrace,
    /// Whether it drives backwards.
    pub reversing: bool,
    /// Side torques [left, right] from steering proportioning, N m.
    pub sides: [f64; 2],
    /// Per driven wheel: slip set-point, -.
    pub set_point: Vec<f64>,
    /// Per driven wheel: whether slip control holds the wheel.
    pub slip_mode: Vec<bool>,
    /// Per driven wheel: the torque asked of the motor, N m.
    pub torque: Vec<f64>,
}

/// The paper's controller stack for one robot: potential field -> steering
/// proportioning -> per-wheel slip control.
#[derive(Clone, Debug, PartialEq)]
pub struct FormationController {
    /// The field.
    pub field: PotentialField,
    /// Steering proportioning.
    pub steering: Steering,
    /// One slip controller per driven wheel (empty: slip control off).
    pub slip: Vec<SlipController>,
    /// Its last tick.
    pub trace: ControlTrace,
}

impl Controller for FormationController {
    fn command(&mut self, obs: &Observation, dt: f64) -> Vec<f64> {
        let (pull, damping) = self
            .field
            .parts(obs.position, obs.velocity, &obs.others, obs.time);
        let (l, r) = self
            .steering
            .sides(pull, damping, obs.heading, obs.yaw_rate, dt);
        let mut t = Steering::wheels(l, r, &obs.left);
        let tr = &mut self.trace;
        tr.set_point.clear();
        tr.slip_mode.clear();
        for (k, c) in self.slip.iter_mut().enumerate().take(t.len()) {
            c.set_point = obs.slip_set_point[k];
            t[k] = c.torque(t[k], obs.slip[k], obs.transmittable[k], dt);
            tr.set_point.push(c.set_point);
            tr.slip_mode.push(c.active);
        }
        tr.pull = pull;
        tr.damping = damping;
        tr.steering = self.steering.trace;
        tr.reversing = self.steering.reversing;
        tr.sides = [l, r];
        tr.torque.clone_from(&t);
        t
    }

    fn trace(&self) -> Option<&ControlTrace> {
        Some(&self.trace)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn controller(slip_control: bool) -> FormationController {
        FormationController {
            field: PotentialField {
                leaders: vec![Leader {
                    path: vec![[0.0, 0.0]],
                    speed: 0.0,
                }],
                leader_well: LogWell {
                    gain: 5000.0,
                    rest: 10.0,
                    range: 200.0,
                },
                pair_well: LogWell {
                    gain: 20.0,
                    rest: 17.3,
                    range: 17.3,
                },
                obstacles: vec![],
                dissipation: Dissipation {
                    gain: 1.0,
                    n: 1.0,
                    m: 1.0,
                },
            },
            steering: Steering {
                torque_per_force: 0.1,
                max_torque: 3.0,
                pid: Pid::new(2.0, 0.0, 0.0, [-1.0, 1.0]),
                reverse_angle: std::f64::consts::PI,
                reversing: false,
                trace: SteerTrace::default(),
            },
            slip: if slip_control {
                (0..4)
                    .map(|_| SlipController {
                        set_point: 0.3,
                        pid: Pid::new(2.0, 40.0, 0.0, [0.0, 2.0]),
                        active: false,
                        direction: 1.0,
                    })
                    .collect()
            } else {
                vec![]
            },
            trace: ControlTrace::default(),
        }
    }

    fn obs(position: [f64; 2], heading: f64, slip: f64) -> Observation {
        Observation {
            time: 0.0,
            position,
            velocity: [0.0, 0.0],
            heading,
            yaw_rate: 0.0,
            slip: vec![slip; 4],
            load: vec![24.5; 4],
            left: vec![true, false, true, false],
            transmittable: vec![0.556 * 24.5 * 0.075; 4],
            slip_set_point: vec![0.3; 4],
            others: vec![],
        }
    }

    #[test]
    fn drives_towards_the_leader_and_turns_to_face_it() {
        let mut c = controller(false);
        // Facing the leader 100 m ahead: equal, positive torques.
        let t = c.command(&obs([100.0, 0.0], std::f64::consts::PI, 0.0), 0.01);
        assert!(
            t.iter().all(|&x| x > 0.0) && (t[0] - t[1]).abs() < 1e-9,
            "{t:?}"
        );
        // Leader to the robot's left (robot at (0, -100) heading +x): right side pushes harder.
        let t = c.command(&obs([0.0, -100.0], 0.0, 0.0), 0.01);
        assert!(t[1] > t[0] && t[3] > t[2], "{t:?}");
    }

    #[test]
    fn slip_control_caps_torque_on_spinning_wheels() {
        // Far from the leader the command saturates at 3 N m per side; the
        // wheels spin at slip 0.6 > 0.3: slip control must cut the torque.
        let mut off = controller(false);
        let mut on = controller(true);
        let o = obs([100.0, 0.0], std::f64::consts::PI, 0.6);
        let t_off = off.command(&o, 0.01);
        let t_on = on.command(&o, 0.01);
        for k in 0..4 {
            assert!(t_on[k] < t_off[k], "wheel {k}: {} vs {}", t_on[k], t_off[k]);
        }
    }
}
