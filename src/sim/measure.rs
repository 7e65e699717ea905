//! How a run becomes measurements: a robot's body state, the plots'
//! history and the summary's per-robot figures, read from a [`Sim`] (the
//! types are [`crate::metrics`]', which know nothing of the engine).

use rapier3d::glamx::DVec3;

use super::Sim as World;
use crate::metrics::{
    BodyState, History, MAX_SAMPLES, MIN_SAMPLES, ROBOT_SAMPLE_LIMIT, RobotHistory, RobotSummary,
    SummaryTracker, WheelHistory,
};

impl BodyState {
    /// Sample robot `k` of a world.
    pub fn of(w: &World, k: usize) -> Self {
        let (p, q) = w.root_pose(k);
        let v = w.robot_velocity(k);
        let vb = q.inverse() * v;
        let (yaw, pitch, roll) = q.to_euler(rapier3d::glamx::EulerRot::ZYX);
        let rb = &w.state.physics.bodies[w.state.robots[k].bodies[0]];
        let om = rb.angvel();
        Self {
            position: p.to_array(),
            rpy: [roll, pitch, yaw],
            velocity_body: vb.to_array(),
            speed: v.truncate().length(),
            yaw_rate: om.dot(q * DVec3::Z),
            pivot: w.pivot_angles(k),
        }
    }
}

impl History {
    /// Empty history for a world's robots, thinned to stay within
    /// [`ROBOT_SAMPLE_LIMIT`].
    pub fn new(w: &World) -> Self {
        let n = w.robot_count().max(1);
        Self {
            t: Vec::new(),
            robots: w
                .model
                .robots
                .iter()
                .map(|r| RobotHistory {
                    name: r.name.clone(),
                    has_pivot: !r.desc.pivots.is_empty(),
                    wheels: r
                        .desc
                        .wheels
                        .iter()
                        .map(|wd| WheelHistory {
                            name: wd.link.clone(),
                            ..Default::default()
                        })
                        .collect(),
                    ..Default::default()
                })
                .collect(),
            stride: 1,
            // Even, so that the kept samples stay on the doubled stride.
            capacity: (ROBOT_SAMPLE_LIMIT / n).clamp(MIN_SAMPLES, MAX_SAMPLES) & !1,
            calls: 0,
        }
    }

    /// Empty history for a world's robots that keeps every sample (memory
    /// grows with the run: for tests and short studies).
    pub fn unbounded(w: &World) -> Self {
        Self {
            capacity: 0,
            ..Self::new(w)
        }
    }

    /// Offer the world's current state: kept every `stride`-th call; when
    /// the history is full, every other sample is dropped and the stride
    /// doubles, so the kept samples stay evenly spaced in time.
    pub fn record(&mut self, w: &World) {
        let call = self.calls;
        self.calls += 1;
        if !call.is_multiple_of(self.stride.max(1)) {
            return;
        }
        let now = w.time();
        self.t.push(now);
        for (k, h) in self.robots.iter_mut().enumerate() {
            let b = BodyState::of(w, k);
            h.x.push(b.position[0]);
            h.y.push(b.position[1]);
            h.speed.push(b.speed);
            h.yaw_rate.push(b.yaw_rate);
            h.pivot.push(b.pivot.first().copied().unwrap_or(0.0));
            if let Some(pair) = w.estimate_pair(k) {
                h.estimate.push(pair);
                h.estimate_t.push(now);
            }
            for (wh, ws) in h.wheels.iter_mut().zip(&w.state.robots[k].wheels) {
                wh.slip.push(ws.out.slip);
                wh.fx.push(ws.out.fx);
                wh.fz.push(ws.out.fz);
                wh.omega.push(ws.out.omega);
            }
        }
        if self.capacity > 0 && self.t.len() >= self.capacity {
            self.thin();
        }
    }
}

impl SummaryTracker {
    /// Start tracking a world's robots.
    pub fn new(w: &World) -> Self {
        let robots = w
            .model()
            .robot_names()
            .map(|name| RobotSummary {
                name: name.to_string(),
                ..Default::default()
            })
            .collect();
        let last_xy = (0..w.robot_count())
            .map(|k| {
                let p = w.root_pose(k).0;
                [p.x, p.y]
            })
            .collect();
        Self { robots, last_xy }
    }

    /// Update after a tick.
    pub fn update(&mut self, w: &World) {
        for (k, s) in self.robots.iter_mut().enumerate() {
            let p = w.root_pose(k).0;
            let last = self.last_xy[k];
            s.distance_m += (p.x - last[0]).hypot(p.y - last[1]);
            self.last_xy[k] = [p.x, p.y];
            let v = w.robot_velocity(k);
            s.peak_speed_mps = s.peak_speed_mps.max(v.truncate().length());
            for a in w.pivot_angles(k) {
                s.max_abs_pivot_deg = s.max_abs_pivot_deg.max(a.abs().to_degrees());
            }
            if w.state.robots[k].wheels.iter().any(|x| x.out.fz <= 0.0) {
                s.wheel_unloaded_s += w.dt();
            }
        }
    }

    /// Final figures.
    pub fn finish(&self, w: &World) -> Vec<RobotSummary> {
        let mut robots = self.robots.clone();
        for (k, s) in robots.iter_mut().enumerate() {
            let b = BodyState::of(w, k);
            s.final_position_m = b.position;
            s.final_yaw_deg = b.rpy[2].to_degrees();
            s.energy_j = w.state.robots[k].energy;
        }
        robots
    }
}
