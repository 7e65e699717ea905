//! Scenario files: the serde schema of one run and its validation, with
//! errors that name the file and the field. Plain data, no rapier types.

use std::path::{Path, PathBuf};

use serde::Deserialize;

use crate::terrain::{HeightSource, SurfaceMapSpec};

/// A scenario that cannot be run, with where and why.
#[derive(Debug, thiserror::Error)]
pub enum ScenarioError {
    /// The file could not be read.
    #[error("{file}: cannot read scenario: {source}")]
    Io {
        /// Scenario file.
        file: PathBuf,
        /// I/O error.
        source: std::io::Error,
    },
    /// TOML syntax or schema error (the message names key and line).
    #[error("{file}: {message}")]
    Parse {
        /// Scenario file.
        file: PathBuf,
        /// Parser message.
        message: String,
    },
    /// A field's value is not acceptable.
    #[error("{file}: field `{field}`: expected {expected}")]
    Field {
        /// Scenario file.
        file: PathBuf,
        /// Dotted field path, e.g. `robot[1].drive.torque`.
        field: String,
        /// What was expected and what was found.
        expected: String,
    },
}

/// One run.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    /// Short name (used in outputs).
    pub name: String,
    /// What the scenario shows.
    #[serde(default)]
    pub description: String,
    /// Simulated duration, s.
    pub duration: f64,
    /// Physics step, s.
    #[serde(default = "default_dt")]
    pub dt: f64,
    /// Seed of every random draw in the run (overridable with `--seed`).
    #[serde(default)]
    pub seed: u64,
    /// Surface library, relative to the scenario file.
    pub surface_library: PathBuf,
    /// Soil library, relative to the scenario file (needed when a surface names a soil).
    #[serde(default)]
    pub soil_library: Option<PathBuf>,
    /// Control rate, Hz: drive commands are sampled at this rate and held
    /// (a divisor of the physics rate; default 100 Hz).
    #[serde(default = "default_control_rate")]
    pub control_rate_hz: f64,
    /// Rapier solver iterations per step.
    #[serde(default = "default_iterations")]
    pub solver_iterations: usize,
    /// Terrain heights (`[terrain]`).
    pub terrain: HeightSource,
    /// Which surface lies where (`[surface]`).
    pub surface: SurfaceMapSpec,
    /// Recording.
    #[serde(default)]
    pub record: RecordSpec,
    /// Robots.
    pub robot: Vec<RobotSpec>,
    /// Static obstacles.
    #[serde(default)]
    pub obstacle: Vec<ObstacleSpec>,
    /// The potential-field controller stack for robots with `drive = { mode = "formation" }`.
    #[serde(default)]
    pub formation: Option<FormationSpec>,
    /// Test forces: external torques on a robot body (e.g. to drive a pivot to its limit).
    #[serde(default)]
    pub disturbance: Vec<DisturbanceSpec>,
    /// How formation runs are scored (`[metrics]`; defaults documented in the README).
    #[serde(default)]
    pub metrics: MetricsSpec,
    /// Sensor models (`[sensors]`; defaults: the paper's Table II).
    #[serde(default)]
    pub sensors: crate::sensors::SensorSpec,
    /// The constant-gain EKBF on every robot (`[estimator]`; none: no estimation).
    #[serde(default)]
    pub estimator: Option<EstimatorSpec>,
    /// What the run watches for and what it does then (`[monitor]`).
    #[serde(default)]
    pub monitor: MonitorSpec,
    /// File this was read from (not part of the TOML).
    #[serde(skip)]
    pub file: PathBuf,
}

fn default_dt() -> f64 {
    1e-3
}

fn default_control_rate() -> f64 {
    100.0
}

fn default_iterations() -> usize {
    2
}

/// The `[record]` table.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RecordSpec {
    /// Recording rate, Hz (a divisor of the physics rate).
    #[serde(default = "default_rate")]
    pub rate_hz: f64,
}

fn default_rate() -> f64 {
    100.0
}

impl Default for RecordSpec {
    fn default() -> Self {
        Self {
            rate_hz: default_rate(),
        }
    }
}

/// What a run does when a robot leaves the terrain.
#[derive(Clone, Copy, Debug, Default, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum OnEvent {
    /// Stop the run with a report (outputs so far stay readable).
    #[default]
    Stop,
    /// Record a warning in summary.json and go on.
    Warn,
}

/// The `[monitor]` table: the run's own checks of its physics.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct MonitorSpec {
    /// A robot's root leaving the terrain's extent: `stop` (default) or `warn`.
    #[serde(default)]
    pub leave_terrain: OnEvent,
    /// Energy from nothing: a robot's mechanical energy above its initial
    /// energy plus the work of motors and disturbances, as a fraction of the
    /// energy in play (initial kinetic energy plus the motors' and
    /// disturbances' energy, at least `energy_floor_j`): a warning past
    /// `energy_warn` (default 0.02) ...
    #[serde(default = "default_energy_warn")]
    pub energy_warn: f64,
    /// ... and a stop past `energy_stop` (default 0.5).
    #[serde(default = "default_energy_stop")]
    pub energy_stop: f64,
    /// The least energy in play the gain is judged against, J (default 10:
    /// a robot at rest has next to none, and f32 body state alone makes
    /// ~1e-3 J of noise in m g z).
    #[serde(default = "default_energy_floor")]
    pub energy_floor_j: f64,
    /// A pivot past its limit by more than this, degrees: a warning (default 1) ...
    #[serde(default = "default_joint_warn")]
    pub joint_warn_deg: f64,
    /// ... and by more than this a stop (default 10).
    #[serde(default = "default_joint_stop")]
    pub joint_stop_deg: f64,
}

fn default_energy_warn() -> f64 {
    0.02
}

fn default_energy_stop() -> f64 {
    0.5
}

fn default_energy_floor() -> f64 {
    10.0
}

fn default_joint_warn() -> f64 {
    1.0
}

fn default_joint_stop() -> f64 {
    10.0
}

impl Default for MonitorSpec {
    fn default() -> Self {
        Self {
            leave_terrain: OnEvent::Stop,
            energy_warn: default_energy_warn(),
            energy_stop: default_energy_stop(),
            energy_floor_j: default_energy_floor(),
            joint_warn_deg: default_joint_warn(),
            joint_stop_deg: default_joint_stop(),
        }
    }
}

/// One robot of the scenario.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RobotSpec {
    /// Name (prefix of its frames and topics).
    pub name: String,
    /// URDF, relative to the scenario file.
    pub urdf: PathBuf,
    /// Start position [x, y], m; placed on the terrain.
    pub position: [f64; 2],
    /// Start heading, degrees counter-clockwise from +x.
    #[serde(default)]
    pub yaw_deg: f64,
    /// Open-loop drive.
    pub drive: DriveSpec,
}

/// Open-loop drive of one robot's driven wheels (URDF wheel order).
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(tag = "mode", rename_all = "snake_case", deny_unknown_fields)]
pub enum DriveSpec {
    /// Constant torque per driven wheel, N m.
    Torque {
        /// One torque per driven wheel.
        torque: Vec<f64>,
    },
    /// Piecewise-linear torque schedule: rows [t, T_1, ..., T_n], times ascending
    /// (repeat a time for a step); held after the last row.
    Schedule {
        /// Rows [t (s), torques (N m)...].
        points: Vec<Vec<f64>>,
    },
    /// Torques from the scenario's `[formation]` controller stack.
    Formation {},
    /// Wheel-speed targets with a PI loop and a torque cap.
    Speed {
        /// One target per driven wheel, rad/s.
        target: Vec<f64>,
        /// Proportional gain, N m s/rad.
        kp: f64,
        /// Integral gain, N m/rad.
        #[serde(default)]
        ki: f64,
        /// Torque cap, N m.
        cap: f64,
    },
}

/// A log-well potential's parameters: V = gain (ln r + rest / r), flat beyond range.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct WellSpec {
    /// Gain a, N m.
    pub gain: f64,
    /// Distance of the minimum, m.
    pub rest: f64,
    /// Range beyond which the potential is flat, m.
    pub range: f64,
}

/// PID gains.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct PidSpec {
    /// Proportional gain.
    pub kp: f64,
    /// Integral gain, 1/s.
    pub ki: f64,
    /// Derivative gain, s.
    pub kd: f64,
}

/// The `[metrics]` table: how formation runs are scored.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct MetricsSpec {
    /// A robot has settled from the first time after which |h - h0| stays
    /// within this band to the end of the run, m (default 1).
    #[serde(default = "default_settle_band")]
    pub settle_band: f64,
}

fn default_slip_min_speed() -> f64 {
    1.0
}

fn default_settle_band() -> f64 {
    1.0
}

impl Default for MetricsSpec {
    fn default() -> Self {
        Self {
            settle_band: default_settle_band(),
        }
    }
}

/// What the controllers observe.
#[derive(Clone, Copy, Debug, Default, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum Feed {
    /// The true state.
    #[default]
    Truth,
    /// The EKBF's estimates (speed, yaw rate, slips) with GPS-corrected dead
    /// reckoning for position and heading.
    Ekbf,
}

/// The calibration maneuver a gain is computed on.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct CalibrationSpec {
    /// Drive of every robot during calibration (e.g. constant torque).
    pub drive: DriveSpec,
    /// Length, s.
    pub duration: f64,
}

/// The `[estimator]` table: the constant-gain EKBF on every robot.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct EstimatorSpec {
    /// Force states: "hard" or "deformable".
    pub formulation: crate::estimate::Formulation,
    /// Random-walk order, 1 or 2.
    pub order: usize,
    /// Gain file, relative to the scenario (written by `terrasim gain`).
    pub gain: PathBuf,
    /// Process-noise densities of u, v, r and each wheel speed
    /// [(m/s)^2/s, (m/s)^2/s, (rad/s)^2/s, (rad/s)^2/s].
    pub q_motion: [f64; 4],
    /// Density of each force state's random walk, N^2/s (first order) or
    /// N^2/s^3 (second order).
    pub q_force: f64,
    /// Density of each resistive-torque state (deformable), (N m)^2/s or /s^3.
    #[serde(default)]
    pub q_torque: f64,
    /// Relative gain change per GPS period that counts as converged.
    pub tolerance: f64,
    /// The maneuver the gain is computed on.
    pub calibration: CalibrationSpec,
    /// Slip set-point a controller fed with estimates uses until the online
    /// force-slip characteristic shows a peak (-).
    #[serde(default)]
    pub fallback_set_point: Option<f64>,
    /// Slip bin width of the online force-slip characteristic (default 0.02).
    #[serde(default = "default_bin")]
    pub characteristic_bin: f64,
    /// Samples a bin needs before it counts (default 20: 0.2 s at 100 Hz).
    #[serde(default = "default_bin_samples")]
    pub characteristic_samples: usize,
    /// Half-width in slip of the parabola fitted round the characteristic's
    /// largest bin to place the peak (default 0.1: five 0.02 bins a side).
    #[serde(default = "default_span")]
    pub characteristic_span: f64,
    /// Weight of a GPS fix in the dead-reckoned position (default 0.3).
    #[serde(default = "default_gps_blend")]
    pub gps_blend: f64,
    /// Second order: density of each force's own random walk as a fraction
    /// of its rate's (default 1e-3: small, so the forces move through their
    /// rates, but not zero, which leaves the covariance ill-conditioned).
    #[serde(default = "default_level_fraction")]
    pub q_level_fraction: f64,
    /// Starting variances of the gain calibration [motion states (m/s)^2 or
    /// (rad/s)^2, force states N^2 or (N m)^2] (default [1, 100]: the start
    /// speed is known to ~1 m/s, the forces to ~10 N).
    #[serde(default = "default_initial_variance")]
    pub initial_variance: [f64; 2],
    /// Odometry-aided forward speed (absent: the paper's filter alone).
    #[serde(default)]
    pub odometry: Option<OdometrySpec>,
}

/// `[estimator].odometry`: while every driven wheel's torque is small, its
/// tyre runs at a slip of a few per cent at most, so the wheels' mean rim
/// speed is a reading of the forward speed u, far better than the 1 Hz GPS
/// at walking pace. Each sample then pulls the filter's u towards it.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct OdometrySpec {
    /// Largest wheel torque (magnitude, every driven wheel) at which the
    /// wheels count as rolling, N m.
    pub torque: f64,
    /// Fraction of the gap (mean rim speed - u) closed per sample, in (0, 1].
    pub gain: f64,
}

fn default_span() -> f64 {
    0.1
}

fn default_level_fraction() -> f64 {
    1e-3
}

fn default_initial_variance() -> [f64; 2] {
    [1.0, 100.0]
}

fn default_bin() -> f64 {
    0.02
}

fn default_bin_samples() -> usize {
    20
}

fn default_gps_blend() -> f64 {
    0.3
}

/// A real or virtual leader (`[[formation.leader]]`).
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct LeaderSpec {
    /// Path vertices [x, y], m (one vertex: a fixed leader).
    pub path: Vec<[f64; 2]>,
    /// Speed along the path, m/s (it stops at the last vertex).
    #[serde(default)]
    pub speed: f64,
}

/// Obstacle potential parameters: every `[[obstacle]]` repels the robots
/// with V = gain (1/rho - 1/influence)^2 / 2 within `influence` of its edge.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ObstaclePotentialSpec {
    /// Gain k, N m^2.
    pub gain: f64,
    /// Influence distance from the edge, m.
    pub influence: f64,
}

/// The `[formation]` table: the paper's controller stack (eqs. 8-11, steering
/// proportioning, slip control). Every gain is required.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct FormationSpec {
    /// Leaders (`[[formation.leader]]`, at least one).
    pub leader: Vec<LeaderSpec>,
    /// Leader potential (h0 = rest, h1 = range, ah = gain).
    pub leader_well: WellSpec,
    /// Inter-robot potential (d0 = rest, d1 = range, ad = gain).
    pub pair_well: WellSpec,
    /// Dissipation gain f_dis.
    pub dissipation_gain: f64,
    /// Dissipation speed exponent n.
    pub dissipation_n: f64,
    /// Dissipation distance exponent m.
    pub dissipation_m: f64,
    /// Base torque per newton of commanded force, N m/N.
    pub torque_per_force: f64,
    /// Cap of the torque of one side, N m.
    pub max_side_torque: f64,
    /// Steering PID on bearing error (rad) -> p.
    pub steering: PidSpec,
    /// Bearing error beyond which a robot drives backwards towards the
    /// force rather than turning round, degrees, in (90, 180] (180: never);
    /// it drives forwards again below 180 minus this.
    pub reverse_angle_deg: f64,
    /// Obstacle potential for the scenario's `[[obstacle]]`s (none: the
    /// obstacles are only physical).
    #[serde(default)]
    pub obstacle_potential: Option<ObstaclePotentialSpec>,
    /// Slip control on or off.
    pub slip_control: bool,
    /// Slip PID on slip error -> wheel torque (N m).
    pub slip_pid: PidSpec,
    /// Set-point as a fraction of the surface's peak slip (just below the peak).
    pub set_point_fraction: f64,
    /// Ground speed below which slip mode may not engage, m/s (default 1):
    /// at rest a skid-steered robot turns by spinning its wheels.
    #[serde(default = "default_slip_min_speed")]
    pub slip_min_speed: f64,
    /// What the controllers observe: "truth" (default) or "ekbf" (the
    /// `[estimator]`'s estimates and online force-slip characteristic).
    #[serde(default)]
    pub estimator: Feed,
}

/// A static obstacle (a fixed rapier body).
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(tag = "shape", rename_all = "snake_case", deny_unknown_fields)]
pub enum ObstacleSpec {
    /// Box standing on the terrain.
    Box {
        /// Centre [x, y] on the ground, m.
        position: [f64; 2],
        /// Side lengths [x, y, z], m.
        size: [f64; 3],
        /// Heading, degrees.
        #[serde(default)]
        yaw_deg: f64,
    },
    /// Upright cylinder standing on the terrain.
    Cylinder {
        /// Centre [x, y], m.
        position: [f64; 2],
        /// Radius, m.
        radius: f64,
        /// Height, m.
        height: f64,
    },
}

impl FormationSpec {
    /// The leaders this table describes, as control-module leaders.
    pub fn leaders(&self) -> Vec<crate::control::Leader> {
        self.leader
            .iter()
            .map(|l| crate::control::Leader {
                path: l.path.clone(),
                speed: l.speed,
            })
            .collect()
    }
}

impl ObstacleSpec {
    /// Footprint on the ground plane (for the obstacle potential).
    pub fn footprint(&self) -> crate::control::ObstacleShape {
        match self {
            Self::Box {
                position,
                size,
                yaw_deg,
            } => {
                let (s, c) = yaw_deg.to_radians().sin_cos();
                let (hx, hy) = (0.5 * size[0], 0.5 * size[1]);
                let vertices = [[hx, hy], [-hx, hy], [-hx, -hy], [hx, -hy]]
                    .iter()
                    .map(|v| {
                        [
                            position[0] + c * v[0] - s * v[1],
                            position[1] + s * v[0] + c * v[1],
                        ]
                    })
                    .collect();
                crate::control::ObstacleShape::Polygon { points: vertices }
            }
            Self::Cylinder {
                position, radius, ..
            } => crate::control::ObstacleShape::Circle {
                centre: *position,
                radius: *radius,
            },
        }
    }
}

/// A constant external torque on one body of a robot over a time window.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct DisturbanceSpec {
    /// Robot name.
    pub robot: String,
    /// Link name of the body (the root link of one of its rigid bodies).
    pub link: String,
    /// Torque in the body's own axes, N m.
    pub torque: [f64; 3],
    /// Window [start, end], s.
    pub window: [f64; 2],
}

impl Scenario {
    /// A scenario built in code (benchmark, rig) with a scenario file's
    /// defaults for everything but what is given: no obstacles, formation,
    /// disturbances or estimator; default dt, rates, solver iterations,
    /// recording, metrics and sensors.
    pub fn built(
        name: &str,
        file: PathBuf,
        surface_library: PathBuf,
        terrain: HeightSource,
        default_surface: &str,
        robot: Vec<RobotSpec>,
        duration: f64,
    ) -> Self {
        Self {
            name: name.into(),
            description: String::new(),
            duration,
            dt: default_dt(),
            seed: 0,
            surface_library,
            soil_library: None,
            control_rate_hz: default_control_rate(),
            solver_iterations: default_iterations(),
            terrain,
            surface: SurfaceMapSpec {
                default: default_surface.into(),
                label_image: None,
                region: vec![],
            },
            record: RecordSpec::default(),
            robot,
            obstacle: vec![],
            formation: None,
            disturbance: vec![],
            metrics: Default::default(),
            sensors: Default::default(),
            estimator: None,
            monitor: Default::default(),
            file,
        }
    }

    /// Read and validate a scenario file.
    pub fn load(path: &Path) -> Result<Self, ScenarioError> {
        let text = std::fs::read_to_string(path).map_err(|source| ScenarioError::Io {
            file: path.to_path_buf(),
            source,
        })?;
        Self::parse(&text, path)
    }

    /// Parse and validate scenario text; `path` names it and anchors relative paths.
    pub fn parse(text: &str, path: &Path) -> Result<Self, ScenarioError> {
        let mut s: Scenario = toml::from_str(text).map_err(|e| ScenarioError::Parse {
            file: path.to_path_buf(),
            message: e.to_string(),
        })?;
        s.file = path.to_path_buf();
        s.validate()?;
        Ok(s)
    }

    /// Resolve a path written in the scenario against its folder.
    pub fn resolve(&self, p: &Path) -> PathBuf {
        self.file.parent().unwrap_or(Path::new(".")).join(p)
    }

    fn err(&self, field: impl Into<String>, expected: impl Into<String>) -> ScenarioError {
        ScenarioError::Field {
            file: self.file.clone(),
            field: field.into(),
            expected: expected.into(),
        }
    }

    fn finite(&self, field: &str, v: f64) -> Result<f64, ScenarioError> {
        if v.is_finite() {
            Ok(v)
        } else {
            Err(self.err(field, format!("a finite number, got {v}")))
        }
    }

    /// Number of physics ticks between records.
    pub fn record_every(&self) -> u64 {
        ((1.0 / self.record.rate_hz) / self.dt).round().max(1.0) as u64
    }

    /// Ticks between sensor samples.
    pub fn sensor_every(&self) -> u64 {
        (1.0 / (self.sensors.rate_hz * self.dt)).round().max(1.0) as u64
    }

    /// Sensor samples between GPS fixes.
    pub fn gps_every(&self) -> usize {
        (self.sensors.rate_hz / self.sensors.gps_rate_hz)
            .round()
            .max(1.0) as usize
    }

    /// Number of physics ticks between control ticks.
    pub fn control_every(&self) -> u64 {
        ((1.0 / self.control_rate_hz) / self.dt).round().max(1.0) as u64
    }

    /// Total physics ticks.
    pub fn ticks(&self) -> u64 {
        (self.duration / self.dt).round() as u64
    }

    /// Check every field (as [`Scenario::parse`] does); for scenarios
    /// changed in code after loading (a sweep's moved starts, say).
    pub fn validate(&self) -> Result<(), ScenarioError> {
        if self.finite("duration", self.duration)? <= 0.0 {
            return Err(self.err(
                "duration",
                format!("a positive duration in s, got {}", self.duration),
            ));
        }
        let dt = self.finite("dt", self.dt)?;
        if !(1e-5..=0.01).contains(&dt) {
            return Err(self.err("dt", format!("a physics step in [1e-5, 0.01] s, got {dt}")));
        }
        let m = &self.monitor;
        if !(m.energy_floor_j.is_finite() && m.energy_floor_j > 0.0) {
            return Err(self.err(
                "monitor.energy_floor_j",
                format!("a positive energy in J, got {}", m.energy_floor_j),
            ));
        }
        for (field, warn, stop) in [
            ("energy", m.energy_warn, m.energy_stop),
            ("joint", m.joint_warn_deg, m.joint_stop_deg),
        ] {
            let unit = if field == "joint" { "_deg" } else { "" };
            if !(warn.is_finite() && warn > 0.0) {
                return Err(self.err(
                    format!("monitor.{field}_warn{unit}"),
                    format!("a positive number, got {warn}"),
                ));
            }
            if !(stop.is_finite() && stop >= warn) {
                return Err(self.err(
                    format!("monitor.{field}_stop{unit}"),
                    format!("a number >= {field}_warn{unit} ({warn}), got {stop}"),
                ));
            }
        }
        if !(1..=64).contains(&self.solver_iterations) {
            return Err(self.err(
                "solver_iterations",
                format!("1..=64, got {}", self.solver_iterations),
            ));
        }
        let rate = self.finite("record.rate_hz", self.record.rate_hz)?;
        if !(rate > 0.0 && rate <= 1.0 / dt) {
            return Err(self.err(
                "record.rate_hz",
                format!("a rate in (0, {}] Hz, got {rate}", 1.0 / dt),
            ));
        }
        for (field, rate) in [
            ("control_rate_hz", self.control_rate_hz),
            ("record.rate_hz", self.record.rate_hz),
        ] {
            let ticks = 1.0 / (self.finite(field, rate)? * dt);
            if !(rate > 0.0 && ticks >= 1.0 - 1e-9 && (ticks - ticks.round()).abs() < 1e-6) {
                return Err(self.err(
                    field,
                    format!(
                        "a rate that divides the physics rate {} Hz, got {rate}",
                        1.0 / dt
                    ),
                ));
            }
        }
        if self.robot.is_empty() {
            return Err(self.err("robot", "at least one [[robot]]"));
        }
        for (k, r) in self.robot.iter().enumerate() {
            let f = |name: &str| format!("robot[{k}].{name}");
            if r.name.is_empty()
                || !r
                    .name
                    .chars()
                    .all(|c| c.is_ascii_alphanumeric() || c == '_')
            {
                return Err(self.err(
                    f("name"),
                    format!("a name of letters, digits and _, got `{}`", r.name),
                ));
            }
            if self.robot[..k].iter().any(|o| o.name == r.name) {
                return Err(self.err(
                    f("name"),
                    format!("a unique name, `{}` is used twice", r.name),
                ));
            }
            self.finite(&f("position[0]"), r.position[0])?;
            self.finite(&f("position[1]"), r.position[1])?;
            self.finite(&f("yaw_deg"), r.yaw_deg)?;
            for (o, other) in self.robot[..k].iter().enumerate() {
                let d =
                    (r.position[0] - other.position[0]).hypot(r.position[1] - other.position[1]);
                if d < 0.7 {
                    return Err(self.err(
                        f("position"),
                        format!(
                            "robots at least 0.7 m apart; robot[{o}] `{}` is {d:.3} m away",
                            other.name
                        ),
                    ));
                }
            }
            match &r.drive {
                DriveSpec::Formation {} => {}
                DriveSpec::Torque { torque } => {
                    for (i, t) in torque.iter().enumerate() {
                        self.finite(&f(&format!("drive.torque[{i}]")), *t)?;
                    }
                }
                DriveSpec::Schedule { points } => {
                    if points.is_empty() {
                        return Err(self.err(f("drive.points"), "at least one row [t, torques...]"));
                    }
                    let mut last = f64::NEG_INFINITY;
                    for (i, row) in points.iter().enumerate() {
                        if row.len() < 2 {
                            return Err(self.err(
                                f(&format!("drive.points[{i}]")),
                                "a row [t, torque per driven wheel...]",
                            ));
                        }
                        for (j, v) in row.iter().enumerate() {
                            self.finite(&f(&format!("drive.points[{i}][{j}]")), *v)?;
                        }
                        if row[0] < last {
                            return Err(self.err(
                                f(&format!("drive.points[{i}][0]")),
                                format!("times in ascending order, {} < {last}", row[0]),
                            ));
                        }
                        last = row[0];
                        if row.len() != points[0].len() {
                            return Err(self.err(
                                f(&format!("drive.points[{i}]")),
                                format!(
                                    "{} values like row 0, found {}",
                                    points[0].len(),
                                    row.len()
                                ),
                            ));
                        }
                    }
                }
                DriveSpec::Speed {
                    target,
                    kp,
                    ki,
                    cap,
                } => {
                    for (i, t) in target.iter().enumerate() {
                        self.finite(&f(&format!("drive.target[{i}]")), *t)?;
                    }
                    for (name, v) in [("kp", kp), ("ki", ki), ("cap", cap)] {
                        if self.finite(&f(&format!("drive.{name}")), *v)? < 0.0 {
                            return Err(self.err(
                                f(&format!("drive.{name}")),
                                format!("a value >= 0, got {v}"),
                            ));
                        }
                    }
                }
            }
        }
        for (k, o) in self.obstacle.iter().enumerate() {
            let f = |name: &str| format!("obstacle[{k}].{name}");
            let pos = |v: f64, name: &str| -> Result<(), ScenarioError> {
                if v.is_finite() && v > 0.0 {
                    Ok(())
                } else {
                    Err(self.err(f(name), format!("a positive length in m, got {v}")))
                }
            };
            match o {
                ObstacleSpec::Box {
                    position,
                    size,
                    yaw_deg,
                } => {
                    self.finite(&f("position[0]"), position[0])?;
                    self.finite(&f("position[1]"), position[1])?;
                    self.finite(&f("yaw_deg"), *yaw_deg)?;
                    for s in size {
                        pos(*s, "size")?;
                    }
                }
                ObstacleSpec::Cylinder {
                    position,
                    radius,
                    height,
                } => {
                    self.finite(&f("position[0]"), position[0])?;
                    self.finite(&f("position[1]"), position[1])?;
                    pos(*radius, "radius")?;
                    pos(*height, "height")?;
                }
            }
        }
        if let Some(f) = &self.formation {
            let pos = |field: &str, v: f64| -> Result<(), ScenarioError> {
                if v.is_finite() && v > 0.0 {
                    Ok(())
                } else {
                    Err(self.err(
                        format!("formation.{field}"),
                        format!("a positive number, got {v}"),
                    ))
                }
            };
            let nonneg = |field: &str, v: f64| -> Result<(), ScenarioError> {
                if v.is_finite() && v >= 0.0 {
                    Ok(())
                } else {
                    Err(self.err(
                        format!("formation.{field}"),
                        format!("a number >= 0, got {v}"),
                    ))
                }
            };
            if f.leader.is_empty() {
                return Err(self.err("formation.leader", "at least one [[formation.leader]]"));
            }
            for (k, l) in f.leader.iter().enumerate() {
                if l.path.is_empty() || l.path.iter().flatten().any(|v| !v.is_finite()) {
                    return Err(self.err(
                        format!("formation.leader[{k}].path"),
                        "at least one finite vertex [x, y]",
                    ));
                }
                nonneg(&format!("leader[{k}].speed"), l.speed)?;
                for (i, o) in self.obstacle.iter().enumerate() {
                    for (j, v) in l.path.iter().enumerate() {
                        if o.footprint().clearance(*v).0 <= 0.0 {
                            return Err(self.err(
                                format!("formation.leader[{k}].path[{j}]"),
                                format!(
                                    "a leader position outside every obstacle; ({}, {}) lies inside obstacle[{i}]",
                                    v[0], v[1]
                                ),
                            ));
                        }
                    }
                }
            }
            for (name, w) in [("leader_well", &f.leader_well), ("pair_well", &f.pair_well)] {
                pos(&format!("{name}.gain"), w.gain)?;
                pos(&format!("{name}.rest"), w.rest)?;
                pos(&format!("{name}.range"), w.range)?;
                if w.range < w.rest {
                    return Err(self.err(
                        format!("formation.{name}.range"),
                        format!("range >= rest ({}), got {}", w.rest, w.range),
                    ));
                }
            }
            for (name, v) in [
                ("dissipation_gain", f.dissipation_gain),
                ("dissipation_n", f.dissipation_n),
                ("dissipation_m", f.dissipation_m),
            ] {
                nonneg(name, v)?;
            }
            pos("torque_per_force", f.torque_per_force)?;
            pos("max_side_torque", f.max_side_torque)?;
            nonneg("slip_min_speed", f.slip_min_speed)?;
            for (name, p) in [("steering", &f.steering), ("slip_pid", &f.slip_pid)] {
                nonneg(&format!("{name}.kp"), p.kp)?;
                nonneg(&format!("{name}.ki"), p.ki)?;
                nonneg(&format!("{name}.kd"), p.kd)?;
            }
            if f.estimator == Feed::Ekbf {
                match &self.estimator {
                    None => {
                        return Err(self.err(
                            "formation.estimator",
                            "an [estimator] table for estimator = \"ekbf\"",
                        ));
                    }
                    Some(e) => match e.fallback_set_point {
                        Some(v) if v > 0.0 && v < 1.0 => {}
                        other => {
                            return Err(self.err(
                                "estimator.fallback_set_point",
                                format!("a slip in (0, 1) for estimator = \"ekbf\", got {other:?}"),
                            ));
                        }
                    },
                }
            }
            if !(f.reverse_angle_deg > 90.0 && f.reverse_angle_deg <= 180.0) {
                return Err(self.err(
                    "formation.reverse_angle_deg",
                    format!("an angle in (90, 180] degrees, got {}", f.reverse_angle_deg),
                ));
            }
            if let Some(o) = &f.obstacle_potential {
                pos("obstacle_potential.gain", o.gain)?;
                pos("obstacle_potential.influence", o.influence)?;
            }
            if !(f.set_point_fraction > 0.0 && f.set_point_fraction <= 1.0) {
                return Err(self.err(
                    "formation.set_point_fraction",
                    format!("a fraction in (0, 1], got {}", f.set_point_fraction),
                ));
            }
            // h1 must exceed every robot's start distance, or the leader exerts no force.
            for (k, r) in self.robot.iter().enumerate() {
                for (i, l) in f.leader.iter().enumerate() {
                    let l0 = l.path[0];
                    let h = (r.position[0] - l0[0]).hypot(r.position[1] - l0[1]);
                    if matches!(r.drive, DriveSpec::Formation {}) && h >= f.leader_well.range {
                        return Err(self.err(
                            "formation.leader_well.range",
                            format!("h1 above robot[{k}]'s start distance {h:.2} m from leader[{i}] (else the leader exerts no force), got {}", f.leader_well.range),
                        ));
                    }
                }
            }
        }
        if let Some((field, expected)) = self.sensors.problem() {
            return Err(self.err(format!("sensors.{field}"), expected));
        }
        let sensor_ticks = 1.0 / (self.sensors.rate_hz * self.dt);
        if (sensor_ticks - sensor_ticks.round()).abs() > 1e-6 || sensor_ticks.round() < 1.0 {
            return Err(self.err(
                "sensors.rate_hz",
                format!(
                    "a divisor of the physics rate {} Hz, got {}",
                    1.0 / self.dt,
                    self.sensors.rate_hz
                ),
            ));
        }
        if let Some(e) = &self.estimator {
            if !(e.order == 1 || e.order == 2) {
                return Err(self.err("estimator.order", format!("1 or 2, got {}", e.order)));
            }
            for (i, v) in e.q_motion.iter().enumerate() {
                if !(v.is_finite() && *v >= 0.0) {
                    return Err(self.err(
                        format!("estimator.q_motion[{i}]"),
                        format!("a density >= 0, got {v}"),
                    ));
                }
            }
            for (name, v) in [
                ("q_force", e.q_force),
                ("q_torque", e.q_torque),
                ("tolerance", e.tolerance),
                ("calibration.duration", e.calibration.duration),
                ("characteristic_span", e.characteristic_span),
                ("q_level_fraction", e.q_level_fraction),
                ("initial_variance[0]", e.initial_variance[0]),
                ("initial_variance[1]", e.initial_variance[1]),
            ] {
                let ok = v.is_finite()
                    && if name == "q_torque" {
                        v >= 0.0
                    } else {
                        v > 0.0
                    };
                if !ok {
                    return Err(self.err(
                        format!("estimator.{name}"),
                        format!("a positive number, got {v}"),
                    ));
                }
            }
            if !(e.characteristic_bin > 0.0 && e.characteristic_bin <= 0.25) {
                return Err(self.err(
                    "estimator.characteristic_bin",
                    format!("a slip width in (0, 0.25], got {}", e.characteristic_bin),
                ));
            }
            if e.characteristic_samples == 0 {
                return Err(self.err("estimator.characteristic_samples", "at least 1"));
            }
            if let Some(o) = e.odometry {
                if !(o.torque.is_finite() && o.torque > 0.0) {
                    return Err(self.err(
                        "estimator.odometry.torque",
                        format!("a positive torque in N m, got {}", o.torque),
                    ));
                }
                if !(o.gain > 0.0 && o.gain <= 1.0) {
                    return Err(self.err(
                        "estimator.odometry.gain",
                        format!("a fraction in (0, 1], got {}", o.gain),
                    ));
                }
            }
            if !(e.gps_blend > 0.0 && e.gps_blend <= 1.0) {
                return Err(self.err(
                    "estimator.gps_blend",
                    format!("a weight in (0, 1], got {}", e.gps_blend),
                ));
            }
            if e.formulation == crate::estimate::Formulation::Deformable && e.q_torque <= 0.0 {
                return Err(self.err(
                    "estimator.q_torque",
                    "a positive density for the deformable formulation's torque states",
                ));
            }
            if self.sensors.rate_hz / self.sensors.gps_rate_hz < 1.0 {
                return Err(self.err("sensors.gps_rate_hz", "a GPS rate <= the sensor rate"));
            }
        }
        if !(self.metrics.settle_band.is_finite() && self.metrics.settle_band > 0.0) {
            return Err(self.err(
                "metrics.settle_band",
                format!("a positive distance, m, got {}", self.metrics.settle_band),
            ));
        }
        for (k, r) in self.robot.iter().enumerate() {
            if matches!(r.drive, DriveSpec::Formation {}) && self.formation.is_none() {
                return Err(self.err(
                    format!("robot[{k}].drive"),
                    "a [formation] table for mode = \"formation\"",
                ));
            }
        }
        for (k, d) in self.disturbance.iter().enumerate() {
            if !self.robot.iter().any(|r| r.name == d.robot) {
                return Err(self.err(
                    format!("disturbance[{k}].robot"),
                    format!("the name of a robot, got `{}`", d.robot),
                ));
            }
            for (i, v) in d.torque.iter().chain(d.window.iter()).enumerate() {
                self.finite(&format!("disturbance[{k}] value {i}"), *v)?;
            }
        }
        for (k, r) in self.surface.region.iter().enumerate() {
            if let Some(p) = r.shape.problem() {
                return Err(self.err(format!("surface.region[{k}]"), p));
            }
        }
        Ok(())
    }
}
