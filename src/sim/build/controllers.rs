//! Each robot's drive: the open-loop drives as the scenario writes them, or
//! the controller stack its `[formation]` table describes.

use crate::control::{
    Controller, Dissipation, FormationController, LogWell, Obstacle, Pid, PotentialField,
    SlipController, Steering,
};
use crate::robot::RobotDesc;
use crate::scenario::{DriveSpec, FormationSpec, ObstacleSpec, Scenario, WellSpec};

use super::super::command::Drive;

/// The drive of a robot with drive table `spec`. A formation drive in a
/// scenario without `[formation]` (only a scenario built in code can have
/// one; files are refused) drives with zero torque.
pub(super) fn drive(s: &Scenario, spec: &DriveSpec, desc: &RobotDesc) -> Drive {
    let n_driven = desc.wheels.iter().filter(|w| w.driven).count();
    if let Some(d) = Drive::open_loop(&spec.for_wheels(n_driven)) {
        return d;
    }
    match &s.formation {
        Some(f) => {
            Drive::controller(Box::new(formation_controller(f, &s.obstacle, n_driven))
                as Box<dyn Controller + Send>)
        }
        None => Drive::Torque(vec![0.0; n_driven]),
    }
}

/// The controller stack a `[formation]` table describes, for a robot with
/// `n_driven` driven wheels among the scenario's obstacles.
fn formation_controller(
    f: &FormationSpec,
    obstacles: &[ObstacleSpec],
    n_driven: usize,
) -> FormationController {
    FormationController {
        field: potential_field(f, obstacles),
        steering: Steering {
            torque_per_force: f.torque_per_force,
            max_torque: f.max_side_torque,
            pid: Pid::new(f.steering.kp, f.steering.ki, f.steering.kd, [-1.0, 1.0]),
            reverse_angle: f.reverse_angle_deg.to_radians(),
            reversing: false,
            trace: Default::default(),
        },
        slip: if f.slip_control {
            (0..n_driven).map(|_| slip_controller(f)).collect()
        } else {
            vec![]
        },
        trace: Default::default(),
    }
}

/// The potential field: leader and pair wells, obstacle repulsion (with an
/// `obstacle_potential`), nonlinear dissipation.
fn potential_field(f: &FormationSpec, obstacles: &[ObstacleSpec]) -> PotentialField {
    let well = |w: &WellSpec| LogWell {
        gain: w.gain,
        rest: w.rest,
        range: w.range,
    };
    let repulsion = |p: crate::scenario::ObstaclePotentialSpec| {
        obstacles
            .iter()
            .map(|o| Obstacle {
                shape: o.footprint(),
                gain: p.gain,
                influence: p.influence,
            })
            .collect()
    };
    PotentialField {
        leaders: f.leaders(),
        leader_well: well(&f.leader_well),
        pair_well: well(&f.pair_well),
        obstacles: f.obstacle_potential.map(repulsion).unwrap_or_default(),
        dissipation: Dissipation {
            gain: f.dissipation_gain,
            n: f.dissipation_n,
            m: f.dissipation_m,
        },
    }
}

/// One driven wheel's slip controller, idle until slip mode engages.
fn slip_controller(f: &FormationSpec) -> SlipController {
    SlipController {
        set_point: 0.0,
        pid: Pid::new(
            f.slip_pid.kp,
            f.slip_pid.ki,
            f.slip_pid.kd,
            [0.0, f.max_side_torque],
        ),
        active: false,
        direction: 1.0,
    }
}
