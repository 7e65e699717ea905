//! How a robot's driven wheels are commanded while it runs: the runtime
//! form of the scenario's `drive` table (a [`DriveSpec`] is what the file
//! says; a [`Drive`] is what the robot does with it, and may be a controller
//! the scenario's `[formation]` table or user code supplied).

use crate::control::Controller;
use crate::drive::DriveCommand;
use crate::scenario::DriveSpec;

/// The drive of one robot's driven wheels (in the URDF's wheel order).
#[derive(Clone)]
pub(crate) enum Drive {
    /// Constant torque per driven wheel, N m.
    Torque(Vec<f64>),
    /// Piecewise-linear torque schedule: rows [t (s), torque per driven
    /// wheel (N m)...], times ascending; held after the last row.
    Schedule(Vec<Vec<f64>>),
    /// Wheel-speed targets (rad/s) with a PI loop (kp N m s/rad, ki N m/rad)
    /// and a torque cap (N m).
    Speed {
        /// One target per driven wheel, rad/s.
        target: Vec<f64>,
        /// Proportional gain, N m s/rad.
        kp: f64,
        /// Integral gain, N m/rad.
        ki: f64,
        /// Torque cap, N m.
        cap: f64,
    },
    /// A controller asked for torques at every control tick.
    Controller {
        /// The controller (the `[formation]` stack, or one set in code).
        controller: BoxedController,
        /// Its last command, one torque per driven wheel, N m (empty before
        /// its first tick: zero torque).
        torque: Vec<f64>,
    },
}

/// A boxed controller whose clone is the controller's own copy (a
/// snapshot of a run copies its controllers in their current state).
pub(crate) struct BoxedController(pub Box<dyn Controller + Send>);

impl Clone for BoxedController {
    fn clone(&self) -> Self {
        Self(self.0.clone_box())
    }
}

impl std::ops::Deref for BoxedController {
    type Target = dyn Controller + Send;
    fn deref(&self) -> &Self::Target {
        &*self.0
    }
}

impl std::ops::DerefMut for BoxedController {
    fn deref_mut(&mut self) -> &mut Self::Target {
        &mut *self.0
    }
}

impl std::fmt::Debug for Drive {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Torque(t) => f.debug_tuple("Torque").field(t).finish(),
            Self::Schedule(p) => f.debug_tuple("Schedule").field(p).finish(),
            Self::Speed {
                target,
                kp,
                ki,
                cap,
            } => f
                .debug_struct("Speed")
                .field("target", target)
                .field("kp", kp)
                .field("ki", ki)
                .field("cap", cap)
                .finish(),
            Self::Controller { torque, .. } => f
                .debug_struct("Controller")
                .field("torque", torque)
                .finish_non_exhaustive(),
        }
    }
}

impl Drive {
    /// The controller's last tick, when a controller drives and says.
    pub(crate) fn trace(&self) -> Option<&crate::control::ControlTrace> {
        match self {
            Self::Controller { controller, .. } => controller.trace(),
            _ => None,
        }
    }

    /// The open-loop drives as written in a scenario; `None` for
    /// `mode = "formation"`, whose controller the world builds.
    pub(crate) fn open_loop(spec: &DriveSpec) -> Option<Self> {
        Some(match spec {
            DriveSpec::Torque { torque } => Self::Torque(torque.clone()),
            DriveSpec::Schedule { points } => Self::Schedule(points.clone()),
            DriveSpec::Speed {
                target,
                kp,
                ki,
                cap,
            } => Self::Speed {
                target: target.clone(),
                kp: *kp,
                ki: *ki,
                cap: *cap,
            },
            DriveSpec::Formation {} => return None,
        })
    }

    /// A controller's drive, with no command yet.
    pub(crate) fn controller(controller: Box<dyn Controller + Send>) -> Self {
        Self::Controller {
            controller: BoxedController(controller),
            torque: Vec::new(),
        }
    }

    /// Motor command of driven wheel `k` at time `t` (s).
    pub(crate) fn command(&self, k: usize, t: f64) -> DriveCommand {
        match self {
            Self::Controller { torque, .. } => torque
                .get(k)
                .map_or(DriveCommand::Torque(0.0), |&t| DriveCommand::Torque(t)),
            Self::Torque(torque) => DriveCommand::Torque(torque[k]),
            Self::Schedule(points) => DriveCommand::Torque(schedule(points, k, t)),
            Self::Speed {
                target,
                kp,
                ki,
                cap,
            } => DriveCommand::Speed {
                target: target[k],
                kp: *kp,
                ki: *ki,
                cap: *cap,
            },
        }
    }
}

/// Torque of wheel `k` of a schedule at time `t`: linear between rows,
/// held before the first and after the last; a repeated time is a step.
fn schedule(points: &[Vec<f64>], k: usize, t: f64) -> f64 {
    let i = points.partition_point(|r| r[0] <= t);
    if i == 0 {
        points[0][k + 1]
    } else if i == points.len() {
        points[i - 1][k + 1]
    } else {
        let (a, b) = (&points[i - 1], &points[i]);
        let s = if b[0] > a[0] {
            (t - a[0]) / (b[0] - a[0])
        } else {
            1.0
        };
        a[k + 1] + s * (b[k + 1] - a[k + 1])
    }
}
