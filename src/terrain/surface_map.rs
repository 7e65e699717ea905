//! Which surface lies under each point of the terrain: a default plus
//! regions (rectangles, circles, polygons), later regions over earlier ones.

use serde::Deserialize;

/// A region's outline in the world x-y plane.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(tag = "shape", rename_all = "snake_case")]
pub enum RegionShape {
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

impl RegionShape {
    /// Whether (x, y) lies inside.
    pub fn contains(&self, x: f64, y: f64) -> bool {
        match self {
            Self::Rect { min, max } => x >= min[0] && x <= max[0] && y >= min[1] && y <= max[1],
            Self::Circle { centre, radius } => (x - centre[0]).hypot(y - centre[1]) <= *radius,
            Self::Polygon { points } => {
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

/// One surface region of a scenario.
#[derive(Clone, Debug, Deserialize, PartialEq)]
pub struct RegionSpec {
    /// Outline.
    #[serde(flatten)]
    pub shape: RegionShape,
    /// Surface name from the surface library.
    pub surface: String,
}

/// The `[terrain.surface]` table of a scenario.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SurfaceMapSpec {
    /// Surface everywhere no region covers.
    pub default: String,
    /// Regions, later ones over earlier ones.
    #[serde(default)]
    pub region: Vec<RegionSpec>,
}

/// Resolved surface map: surface indices into `names`.
#[derive(Clone, Debug, PartialEq)]
pub struct SurfaceMap {
    /// Surface names; an index into this list identifies a surface in the run.
    pub names: Vec<String>,
    default: u16,
    regions: Vec<(RegionShape, u16)>,
}

impl SurfaceMap {
    /// Build from a scenario's spec (names are checked against the library elsewhere).
    pub fn new(spec: &SurfaceMapSpec) -> Self {
        let mut names: Vec<String> = Vec::new();
        let mut index = |n: &str| -> u16 {
            if let Some(k) = names.iter().position(|m| m == n) {
                k as u16
            } else {
                names.push(n.to_string());
                (names.len() - 1) as u16
            }
        };
        let default = index(&spec.default);
        let regions = spec
            .region
            .iter()
            .map(|r| (r.shape.clone(), index(&r.surface)))
            .collect();
        Self {
            names,
            default,
            regions,
        }
    }

    /// Surface index at (x, y).
    pub fn surface_at(&self, x: f64, y: f64) -> u16 {
        self.regions
            .iter()
            .rev()
            .find(|(s, _)| s.contains(x, y))
            .map_or(self.default, |r| r.1)
    }
}
