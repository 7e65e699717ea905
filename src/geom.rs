//! Small planar geometry shared by the surface map and the obstacle potentials.

use serde::Deserialize;

/// Whether `p` lies inside the simple polygon `points` (even-odd rule).
pub(crate) fn inside_polygon(points: &[[f64; 2]], p: [f64; 2]) -> bool {
    let (x, y) = (p[0], p[1]);
    let mut inside = false;
    let n = points.len();
    for k in 0..n {
        let [xi, yi] = points[k];
        let [xj, yj] = points[(k + n - 1) % n];
        if (yi > y) != (yj > y) && x < (xj - xi) * (y - yi) / (yj - yi) + xi {
            inside = !inside;
        }
    }
    inside
}

/// A planar outline in the world x-y plane: surface regions and obstacle
/// footprints.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(remote = "Self", rename_all = "snake_case", deny_unknown_fields)]
pub enum Shape {
    /// Axis-aligned rectangle.
    Rect {
        /// Lower-left corner [x, y], m.
        min: [f64; 2],
        /// Upper-right corner [x, y], m.
        max: [f64; 2],
    },
    /// Disc.
    Circle {
        /// Centre [x, y], m.
        centre: [f64; 2],
        /// Radius, m.
        radius: f64,
    },
    /// Simple polygon (even-odd rule), vertices in order.
    Polygon {
        /// Vertices [x, y], m (at least 3).
        points: Vec<[f64; 2]>,
    },
}

crate::input::deserialize_by_tag!(Shape, "shape");

impl Shape {
    /// Whether (x, y) lies inside.
    pub fn contains(&self, x: f64, y: f64) -> bool {
        match self {
            Self::Rect { min, max } => x >= min[0] && x <= max[0] && y >= min[1] && y <= max[1],
            Self::Circle { centre, radius } => (x - centre[0]).hypot(y - centre[1]) <= *radius,
            Self::Polygon { points } => inside_polygon(points, [x, y]),
        }
    }

    /// Signed distance from `p` to the edge (m, negative inside) and the unit
    /// direction in which it grows (away from the shape).
    pub fn clearance(&self, p: [f64; 2]) -> (f64, [f64; 2]) {
        match self {
            Self::Rect { min, max } => Self::Polygon {
                points: vec![*min, [max[0], min[1]], *max, [min[0], max[1]]],
            }
            .clearance(p),
            Self::Circle { centre, radius } => {
                let (dx, dy) = (p[0] - centre[0], p[1] - centre[1]);
                let d = dx.hypot(dy);
                if d < 1e-12 {
                    return (-radius, [1.0, 0.0]);
                }
                (d - radius, [dx / d, dy / d])
            }
            Self::Polygon { points } => {
                let n = points.len();
                let (mut best, mut dir) = (f64::INFINITY, [1.0, 0.0]);
                for i in 0..n {
                    let (a, b) = (points[i], points[(i + 1) % n]);
                    let (ex, ey) = (b[0] - a[0], b[1] - a[1]);
                    let l2 = (ex * ex + ey * ey).max(1e-24);
                    let t = (((p[0] - a[0]) * ex + (p[1] - a[1]) * ey) / l2).clamp(0.0, 1.0);
                    let (dx, dy) = (p[0] - a[0] - t * ex, p[1] - a[1] - t * ey);
                    let d = dx.hypot(dy);
                    if d < best {
                        best = d;
                        dir = if d > 1e-12 {
                            [dx / d, dy / d]
                        } else {
                            [ey, -ex]
                        };
                    }
                }
                if inside_polygon(points, p) {
                    (-best, [-dir[0], -dir[1]])
                } else {
                    (best, dir)
                }
            }
        }
    }

    /// Why the shape is invalid, if it is.
    pub fn problem(&self) -> Option<String> {
        let finite = |v: &[f64]| v.iter().all(|x| x.is_finite());
        match self {
            Self::Rect { min, max } => {
                (!finite(min) || !finite(max) || min[0] > max[0] || min[1] > max[1])
                    .then(|| format!("finite corners with min <= max, got min {min:?} max {max:?}"))
            }
            Self::Circle { centre, radius } => (!(finite(centre)
                && radius.is_finite()
                && *radius > 0.0))
                .then(|| format!("a finite centre and positive radius, got {centre:?}, {radius}")),
            Self::Polygon { points } => (points.len() < 3 || !points.iter().all(|p| finite(p)))
                .then(|| format!("at least 3 finite vertices, got {}", points.len())),
        }
    }
}
