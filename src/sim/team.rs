//! What the robots' controllers and estimators see of the team at a
//! control tick: each robot's observation (true, or its filter's view with
//! `feed = "ekbf"`), the neighbour searches over the team, the sensor
//! samples and filter updates, and the controllers' commands.

use rapier3d::glamx::DQuat;

use super::{Drive, PlanarSample, RobotEstimator, Sim, neighbours, robot};
use crate::GRAVITY;
use crate::control::Observation;

/// The team's positions at one control tick: true, and broadcast with
/// `feed = "ekbf"`.
struct TeamViews {
    truth: Vec<[f64; 2]>,
    broadcast: Option<Vec<[f64; 2]>>,
    range: f64,
}

/// The neighbour searches over [`TeamViews`].
struct TeamGrids<'a> {
    truth: neighbours::Neighbours<'a>,
    broadcast: Option<neighbours::Neighbours<'a>>,
}

impl TeamViews {
    fn grids(&self) -> TeamGrids<'_> {
        TeamGrids {
            truth: neighbours::Neighbours::new(&self.truth, self.range),
            broadcast: self
                .broadcast
                .as_ref()
                .map(|b| neighbours::Neighbours::new(b, self.range)),
        }
    }
}

impl Sim {
    /// The true values of what robot `k`'s filter estimates (None without a filter).
    pub(crate) fn true_planar(&self, k: usize) -> Option<PlanarSample> {
        let e = self.state.robots[k].estimator.as_ref()?;
        let r = &self.state.robots[k];
        let (_, q) = self.root_pose(k);
        let (yaw, _, _) = q.to_euler(rapier3d::glamx::EulerRot::ZYX);
        let v = DQuat::from_rotation_z(-yaw) * self.robot_velocity(k);
        let yaw_rate = self.yaw_rate(k);
        let deformable = e.model.formulation == crate::estimate::Formulation::Deformable;
        let mut lateral = [0.0; 2];
        for (i, &w) in e.wheels.iter().enumerate() {
            let axle = usize::from(e.model.p.wheels[i][0] < 0.0);
            lateral[axle] += r.wheels[w].out.fy;
        }
        let out = |f: &dyn Fn(&robot::WheelOutput) -> f64| -> Vec<f64> {
            e.wheels.iter().map(|&w| f(&r.wheels[w].out)).collect()
        };
        Some(PlanarSample {
            u: v.x,
            v: v.y,
            r: yaw_rate,
            slip: out(&|o| o.slip),
            slip_angle: out(&|o| o.slip_angle),
            force: out(&|o| if deformable { o.resistive_torque } else { o.fx }),
            lateral,
        })
    }

    /// Robot `k`'s (truth, estimate) of what its filter estimates, once
    /// the filter has an estimate (None without a filter or before).
    pub(crate) fn estimate_pair(&self, k: usize) -> Option<(PlanarSample, PlanarSample)> {
        let est = self.state.robots[k].estimator.as_ref()?.estimate()?;
        Some((self.true_planar(k)?, est))
    }

    pub(super) fn run_estimators(&mut self) {
        if self.state.robots.iter().all(|r| r.estimator.is_none()) {
            return;
        }
        self.for_robots(
            |w, k| w.state.robots[k].estimator.is_some().then(|| w.truth(k)),
            |_, r, truth| {
                if let (Some(truth), Some(e)) = (truth, r.estimator.as_mut()) {
                    let torques: Vec<f64> = r.wheels.iter().map(|w| w.out.torque).collect();
                    e.update(&truth, &torques);
                }
            },
        );
    }

    /// What robot `k`'s controller observes: the true state, or with
    /// `feed = "ekbf"` its estimator's view of it; the others within
    /// the model's neighbour range.
    pub fn observe(&self, k: usize, fraction: f64) -> Observation {
        let views = self.team_views();
        self.observe_among(k, fraction, &views.grids())
    }

    /// Every robot's true position and, with `feed = "ekbf"`, its broadcast
    /// one (its dead-reckoned position where it has a filter, its true one
    /// otherwise): what the neighbour searches of one control tick run over.
    fn team_views(&self) -> TeamViews {
        let truth: Vec<[f64; 2]> = (0..self.state.robots.len())
            .map(|j| {
                let p = self.root_pose(j).0;
                [p.x, p.y]
            })
            .collect();
        let broadcast = (self.model.feed == crate::scenario::Feed::Ekbf).then(|| {
            self.state
                .robots
                .iter()
                .zip(&truth)
                .map(|(r, &t)| match &r.estimator {
                    Some(e) if e.filter.is_some() => e.pose.0,
                    _ => t,
                })
                .collect()
        });
        TeamViews {
            truth,
            broadcast,
            range: self.model.neighbour_range,
        }
    }

    /// [`Sim::observe`] with the tick's neighbour searches done once for
    /// the whole team.
    fn observe_among(&self, k: usize, fraction: f64, grids: &TeamGrids) -> Observation {
        let (m, r) = (&self.model.robots[k], &self.state.robots[k]);
        let mut near = Vec::new();
        grids.truth.within(k, &mut near);
        let (p, q) = self.root_pose(k);
        let v = self.robot_velocity(k);
        let (yaw, _, _) = q.to_euler(rapier3d::glamx::EulerRot::ZYX);
        let mut o = Observation {
            time: self.time(),
            position: [p.x, p.y],
            velocity: [v.x, v.y],
            heading: yaw,
            yaw_rate: self.yaw_rate(k),
            others: near.iter().map(|&j| grids.truth.position(j)).collect(),
            ..Default::default()
        };
        for (i, wd) in m.desc.wheels.iter().enumerate().filter(|(_, w)| w.driven) {
            let b = &m.desc.bodies[wd.body];
            let (t_max, set_point) = m.ground_limits(&r.wheels[i], i, fraction);
            o.slip.push(r.wheels[i].out.slip);
            o.load.push(r.wheels[i].out.fz);
            o.left.push((b.frame.pos + b.frame.rot * wd.centre).y > 0.0);
            o.transmittable.push(t_max);
            o.slip_set_point.push(set_point);
        }
        if let Some(broadcast) = &grids.broadcast
            && let Some(e) = &r.estimator
            && let Some(est) = e.estimate()
        {
            self.estimated_view(&mut o, e, &est, fraction);
            broadcast.within(k, &mut near);
            o.others = near.iter().map(|&j| broadcast.position(j)).collect();
        }
        self.gate_slip_mode(&mut o);
        o
    }

    /// Replace an observation's true values by what robot `k`'s estimator
    /// knows: dead-reckoned position and heading, estimated velocity and
    /// slips, the online characteristic's set-points and the static load
    /// (the others' broadcast positions are the caller's).
    fn estimated_view(
        &self,
        o: &mut Observation,
        e: &RobotEstimator,
        est: &PlanarSample,
        fraction: f64,
    ) {
        let (p, yaw) = e.pose;
        let (s, c) = yaw.sin_cos();
        o.position = p;
        o.heading = yaw;
        o.velocity = [c * est.u - s * est.v, s * est.u + c * est.v];
        o.yaw_rate = est.r;
        let static_load = e.model.p.mass * GRAVITY / e.model.wheels().max(1) as f64;
        for i in 0..o.slip.len().min(est.slip.len()) {
            o.slip[i] = est.slip[i];
            o.load[i] = static_load;
            let (t_max, set) = e.set_point(i, fraction, est.slip[i]);
            o.transmittable[i] = t_max;
            o.slip_set_point[i] = set;
        }
    }

    /// Below `slip_min_speed` slip mode may not engage: a skid-steered robot
    /// at rest turns by spinning its wheels against the scrub, with a slip
    /// near 1 whatever the torque, and a slip controller there would hold
    /// it still; with estimates, the slip at walking pace is noise over
    /// noise (the GPS speed moves u by tenths of m/s).
    fn gate_slip_mode(&self, o: &mut Observation) {
        if o.velocity[0].hypot(o.velocity[1]) < self.model.slip_min_speed {
            o.transmittable.iter_mut().for_each(|t| *t = f64::INFINITY);
        }
    }

    pub(super) fn run_controllers(&mut self) {
        if !self
            .state
            .robots
            .iter()
            .any(|r| matches!(r.drive, Drive::Controller { .. }))
        {
            return;
        }
        let dt = self.model.control_every as f64 * self.model.dt;
        let views = self.team_views();
        let grids = views.grids();
        self.for_robots(
            |w, k| {
                matches!(w.state.robots[k].drive, Drive::Controller { .. })
                    .then(|| w.observe_among(k, w.model.set_point_fraction, &grids))
            },
            |_, r, obs| {
                if let (Some(obs), Drive::Controller { controller, torque }) = (obs, &mut r.drive) {
                    *torque = controller.command(&obs, dt);
                }
            },
        );
    }
}
