//! Potential-function formation control (Ray et al. eqs. 8-11): a log-well
//! potential around each leader (minimum at h0, flat beyond h1), the same
//! form between robots (minimum at d0, flat beyond d1), circular obstacle
//! potentials, and nonlinear dissipation opposite the robot's velocity.

/// V(r) = a (ln r + r0 / r) for 0 < r < r1, constant beyond: minimum at r0.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LogWell {
    /// Gain a (N m, since V is an energy-like potential).
    pub gain: f64,
    /// Distance of the minimum r0, m.
    pub rest: f64,
    /// Range r1 beyond which the potential is flat, m.
    pub range: f64,
}

impl LogWell {
    /// Potential at distance r (m).
    pub fn value(&self, r: f64) -> f64 {
        let r = r.min(self.range).max(1e-9);
        self.gain * (r.ln() + self.rest / r)
    }

    /// dV/dr at distance r: a (1/r - r0/r^2) inside the range, 0 beyond (N).
    pub fn slope(&self, r: f64) -> f64 {
        if r >= self.range {
            return 0.0;
        }
        let r = r.max(1e-9);
        self.gain * (1.0 / r - self.rest / (r * r))
    }

    /// Force on a point at `p` from the well centred at `c`: -grad V (N).
    pub fn force(&self, p: [f64; 2], c: [f64; 2]) -> [f64; 2] {
        let (dx, dy) = (p[0] - c[0], p[1] - c[1]);
        let r = dx.hypot(dy);
        if r < 1e-12 {
            return [0.0, 0.0];
        }
        let s = -self.slope(r) / r;
        [s * dx, s * dy]
    }
}

/// A real or virtual leader: fixed, or moving along a polyline at a speed.
#[derive(Clone, Debug, PartialEq)]
pub struct Leader {
    /// Path vertices [x, y], m (one vertex = fixed leader).
    pub path: Vec<[f64; 2]>,
    /// Speed along the path, m/s (it stops at the last vertex).
    pub speed: f64,
}

impl Leader {
    /// Position at time t (s).
    pub fn position(&self, t: f64) -> [f64; 2] {
        let mut left = (self.speed * t).max(0.0);
        for w in self.path.windows(2) {
            let (a, b) = (w[0], w[1]);
            let l = (b[0] - a[0]).hypot(b[1] - a[1]);
            if left <= l && l > 0.0 {
                let f = left / l;
                return [a[0] + f * (b[0] - a[0]), a[1] + f * (b[1] - a[1])];
            }
            left -= l;
        }
        *self.path.last().expect("a leader has a position")
    }
}

/// An obstacle's footprint on the ground plane.
pub use crate::geom::Shape as ObstacleShape;

/// An obstacle with a repulsive potential V = k (1/rho - 1/rho0)^2 / 2 for
/// a distance rho to its edge below rho0 (Khatib's form).
#[derive(Clone, Debug, PartialEq)]
pub struct Obstacle {
    /// Footprint.
    pub shape: ObstacleShape,
    /// Gain k, N m^2.
    pub gain: f64,
    /// Influence distance rho0 from the edge, m.
    pub influence: f64,
}

impl Obstacle {
    /// Force on a point at `p` (N), pushing it away from the obstacle.
    pub fn force(&self, p: [f64; 2]) -> [f64; 2] {
        let (d, dir) = self.shape.clearance(p);
        let rho = d.max(1e-3);
        if rho >= self.influence {
            return [0.0, 0.0];
        }
        let mag = self.gain * (1.0 / rho - 1.0 / self.influence) / (rho * rho);
        [mag * dir[0], mag * dir[1]]
    }
}

/// Nonlinear dissipation d = -sum_k f_dis |v|^n / h_k^m (v / |v|).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Dissipation {
    /// Gain f_dis.
    pub gain: f64,
    /// Speed exponent n.
    pub n: f64,
    /// Distance exponent m.
    pub m: f64,
}

impl Dissipation {
    /// Dissipative force for velocity `v` at distances `h` to the leaders (N).
    pub fn force(&self, v: [f64; 2], h: &[f64]) -> [f64; 2] {
        let speed = v[0].hypot(v[1]);
        if speed < 1e-12 {
            return [0.0, 0.0];
        }
        let k: f64 = h
            .iter()
            .map(|&hk| self.gain * speed.powf(self.n) / hk.max(1e-3).powf(self.m))
            .sum();
        [-k * v[0] / speed, -k * v[1] / speed]
    }
}

/// The whole field acting on a team.
#[derive(Clone, Debug, PartialEq)]
pub struct PotentialField {
    /// Leaders.
    pub leaders: Vec<Leader>,
    /// Leader well (h0, h1, ah).
    pub leader_well: LogWell,
    /// Inter-robot well (d0, d1, ad).
    pub pair_well: LogWell,
    /// Obstacles.
    pub obstacles: Vec<Obstacle>,
    /// Dissipation.
    pub dissipation: Dissipation,
}

impl PotentialField {
    /// Commanded planar force on a robot at `p` with velocity `v`, with the
    /// other robots at `others`, at time t (eq. 8: F = -grad V + d), N.
    pub fn force(&self, p: [f64; 2], v: [f64; 2], others: &[[f64; 2]], t: f64) -> [f64; 2] {
        let (g, d) = self.parts(p, v, others, t);
        [g[0] + d[0], g[1] + d[1]]
    }

    /// The two parts of [`PotentialField::force`]: the potential's pull
    /// -grad V and the dissipative force d, N.
    pub fn parts(
        &self,
        p: [f64; 2],
        v: [f64; 2],
        others: &[[f64; 2]],
        t: f64,
    ) -> ([f64; 2], [f64; 2]) {
        let mut f = [0.0, 0.0];
        let mut add = |g: [f64; 2]| {
            f[0] += g[0];
            f[1] += g[1];
        };
        let mut h = Vec::with_capacity(self.leaders.len());
        for l in &self.leaders {
            let c = l.position(t);
            h.push((p[0] - c[0]).hypot(p[1] - c[1]));
            add(self.leader_well.force(p, c));
        }
        for o in others {
            add(self.pair_well.force(p, *o));
        }
        for o in &self.obstacles {
            add(o.force(p));
        }
        (f, self.dissipation.force(v, &h))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn log_well_has_its_minimum_at_rest_and_force_is_minus_the_gradient() {
        let w = LogWell {
            gain: 3.0,
            rest: 10.0,
            range: 120.0,
        };
        // V'(r0) = 0, V'' > 0: a minimum.
        assert!(w.slope(10.0).abs() < 1e-12);
        assert!(w.value(9.0) > w.value(10.0) && w.value(11.0) > w.value(10.0));
        // Central differences of V against the analytic force.
        for (p, c) in [([30.0, 4.0], [0.0, 0.0]), ([2.0, -3.0], [1.0, 1.0])] {
            let e = 1e-6;
            let v = |q: [f64; 2]| w.value((q[0] - c[0]).hypot(q[1] - c[1]));
            let gx = (v([p[0] + e, p[1]]) - v([p[0] - e, p[1]])) / (2.0 * e);
            let gy = (v([p[0], p[1] + e]) - v([p[0], p[1] - e])) / (2.0 * e);
            let f = w.force(p, c);
            assert!(
                (f[0] + gx).abs() < 1e-6 && (f[1] + gy).abs() < 1e-6,
                "{f:?} vs {gx} {gy}"
            );
        }
        // Attractive beyond r0 (towards c), repulsive inside, none beyond r1.
        assert!(w.force([30.0, 0.0], [0.0, 0.0])[0] < 0.0);
        assert!(w.force([5.0, 0.0], [0.0, 0.0])[0] > 0.0);
        assert_eq!(w.force([130.0, 0.0], [0.0, 0.0]), [0.0, 0.0]);
    }

    #[test]
    fn leader_moves_along_its_path_at_its_speed() {
        let l = Leader {
            path: vec![[0.0, 0.0], [10.0, 0.0], [10.0, 10.0]],
            speed: 2.0,
        };
        assert_eq!(l.position(0.0), [0.0, 0.0]);
        assert_eq!(l.position(2.5), [5.0, 0.0]);
        let p = l.position(7.5);
        assert!((p[0] - 10.0).abs() < 1e-12 && (p[1] - 5.0).abs() < 1e-12);
        assert_eq!(l.position(100.0), [10.0, 10.0]);
    }

    #[test]
    fn dissipation_opposes_velocity_and_grows_near_the_leader() {
        let d = Dissipation {
            gain: 2.0,
            n: 1.5,
            m: 1.0,
        };
        let far = d.force([3.0, 4.0], &[50.0]);
        let near = d.force([3.0, 4.0], &[5.0]);
        // Opposite to v = (3, 4): along (-0.6, -0.8).
        assert!((far[0] / far[1] - 0.75).abs() < 1e-12 && far[0] < 0.0);
        // |d| = f |v|^n / h^m.
        assert!((far[0].hypot(far[1]) - 2.0 * 5f64.powf(1.5) / 50.0).abs() < 1e-12);
        assert!(near[0].hypot(near[1]) > 9.9 * far[0].hypot(far[1]));
    }

    #[test]
    fn obstacle_pushes_away_inside_its_influence_only() {
        let o = Obstacle {
            shape: ObstacleShape::Circle {
                centre: [0.0, 0.0],
                radius: 1.0,
            },
            gain: 2.0,
            influence: 3.0,
        };
        assert!(o.force([2.0, 0.0])[0] > 0.0);
        assert_eq!(o.force([5.0, 0.0]), [0.0, 0.0]);
        assert!(o.force([1.5, 0.0])[0] > o.force([2.5, 0.0])[0]);
        // Force = -grad V with V = k (1/rho - 1/rho0)^2 / 2: central differences.
        let v = |q: [f64; 2]| {
            let rho = q[0].hypot(q[1]) - 1.0;
            0.5 * 2.0 * (1.0 / rho - 1.0 / 3.0).powi(2)
        };
        let (p, e) = ([1.2, 1.1], 1e-6);
        let gx = (v([p[0] + e, p[1]]) - v([p[0] - e, p[1]])) / (2.0 * e);
        let gy = (v([p[0], p[1] + e]) - v([p[0], p[1] - e])) / (2.0 * e);
        let f = o.force(p);
        assert!((f[0] + gx).abs() < 1e-5 * gx.abs() && (f[1] + gy).abs() < 1e-5 * gy.abs());
    }

    #[test]
    fn polygon_clearance_is_the_distance_to_the_nearest_edge() {
        let sq = ObstacleShape::Polygon {
            points: vec![[0.0, 0.0], [2.0, 0.0], [2.0, 2.0], [0.0, 2.0]],
        };
        // The same square as a Rect gives the same clearances.
        let rect = ObstacleShape::Rect {
            min: [0.0, 0.0],
            max: [2.0, 2.0],
        };
        for q in [[3.0, 1.0], [3.0, 3.0], [1.0, 0.4], [-0.5, 1.7]] {
            assert_eq!(sq.clearance(q), rect.clearance(q));
        }
        let (d, dir) = sq.clearance([3.0, 1.0]);
        assert!((d - 1.0).abs() < 1e-12 && (dir[0] - 1.0).abs() < 1e-12);
        // Off a corner: the distance to the vertex.
        let (d, _) = sq.clearance([3.0, 3.0]);
        assert!((d - 2f64.sqrt()).abs() < 1e-12);
        // Inside: negative, pointing out through the nearest edge.
        let (d, dir) = sq.clearance([1.0, 0.4]);
        assert!(
            (d + 0.4).abs() < 1e-12 && (dir[1] + 1.0).abs() < 1e-12,
            "{d} {dir:?}"
        );
        // A polygon obstacle pushes away through its nearest edge.
        let o = Obstacle {
            shape: sq,
            gain: 1.0,
            influence: 2.0,
        };
        let f = o.force([1.0, 2.5]);
        assert!(f[0].abs() < 1e-12 && f[1] > 0.0);
    }
}
