//! The deformation layer: what the soil remembers, node by node, on a fine
//! grid of its own over the height grid (a rut is a wheel wide, 76 mm on
//! the paper's robot, where the height grids are 0.1-0.2 m apart).
//!
//! Stored sparsely: square tiles of [`TILE`] x [`TILE`] nodes, made the
//! first time a wheel presses a node in them; untouched ground costs
//! nothing. A node keeps the largest sinkage reached and the plastic rut
//! depth that loading left (two f32: 8 bytes). Lookups take the nearest
//! node: one hash probe and an index, as cheap as a height query.

use std::collections::HashMap;

use crate::tyre::memory::Rut;

/// Nodes per tile side.
pub const TILE: usize = 32;

/// One pass of a wheel over the layer: the strip its lowest point swept
/// this tick (from `from` to `to`, `half_width` either side, m) pressed to
/// `rut`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Imprint {
    /// Start of the swept segment [x, y], m.
    pub from: [f64; 2],
    /// End of the swept segment [x, y], m.
    pub to: [f64; 2],
    /// Half the wheel's width, m.
    pub half_width: f64,
    /// Unit lateral direction [x, y] (the axle in the ground plane).
    pub lateral: [f64; 2],
    /// What the soil under the strip now remembers.
    pub rut: Rut,
}

type Tile = Box<[[f32; 2]; TILE * TILE]>;

/// A sparse grid of soil memory.
#[derive(Clone, Debug)]
pub struct RutMap {
    spacing: f64,
    tiles: HashMap<(i32, i32), Tile>,
    /// Per tile, how many presses changed it (for recorders that send only
    /// what changed).
    versions: HashMap<(i32, i32), u64>,
}

/// A tile's index (column, row of tiles).
pub type TileKey = (i32, i32);

/// Figures of a rut map.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct RutStats {
    /// Deepest plastic rut, m.
    pub max_depth_m: f64,
    /// Ground with a rut deeper than 0.1 mm, m^2.
    pub deformed_area_m2: f64,
    /// Nodes pressed at least once.
    pub touched_nodes: usize,
    /// Tiles made.
    pub tiles: usize,
    /// Memory the tiles hold, bytes.
    pub bytes: usize,
}

impl RutMap {
    /// An empty layer with nodes `spacing` (m) apart.
    pub fn new(spacing: f64) -> Self {
        Self {
            spacing,
            tiles: HashMap::new(),
            versions: HashMap::new(),
        }
    }

    /// Node spacing, m.
    pub fn spacing(&self) -> f64 {
        self.spacing
    }

    fn node(&self, x: f64, y: f64) -> (i64, i64) {
        (
            (x / self.spacing).round() as i64,
            (y / self.spacing).round() as i64,
        )
    }

    fn split(i: i64) -> (i32, usize) {
        let t = TILE as i64;
        (i.div_euclid(t) as i32, i.rem_euclid(t) as usize)
    }

    /// What the soil at (x, y) remembers (the nearest node; virgin soil
    /// where nothing pressed it).
    pub fn at(&self, x: f64, y: f64) -> Rut {
        let (i, j) = self.node(x, y);
        let ((ti, ii), (tj, jj)) = (Self::split(i), Self::split(j));
        match self.tiles.get(&(ti, tj)) {
            Some(t) => {
                let [reached, plastic] = t[jj * TILE + ii];
                Rut {
                    reached: reached as f64,
                    plastic: plastic as f64,
                }
            }
            None => Rut::default(),
        }
    }

    /// Press the strip of `m` into the layer: every node within the strip
    /// (lengthwise from half a spacing before `from` to half a spacing
    /// past `to`) keeps the deeper of its memory and the imprint's.
    pub fn press(&mut self, m: &Imprint) {
        if m.rut.reached <= 0.0 {
            return;
        }
        let h = self.spacing;
        let [lx, ly] = m.lateral;
        // Strip corners: the segment widened by half_width either side.
        let corners = [m.from, m.to].map(|p| {
            [
                [p[0] - lx * m.half_width, p[1] - ly * m.half_width],
                [p[0] + lx * m.half_width, p[1] + ly * m.half_width],
            ]
        });
        let xs = corners.iter().flatten().map(|c| c[0]);
        let ys = corners.iter().flatten().map(|c| c[1]);
        let (x0, x1) = xs.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
            (a.min(x), b.max(x))
        });
        let (y0, y1) = ys.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), y| {
            (a.min(y), b.max(y))
        });
        // Half a node's spacing beyond each end, so a wheel at rest (a
        // segment of no length) still presses the nodes under it.
        let (i0, i1) = (((x0 - h) / h).ceil() as i64, ((x1 + h) / h).floor() as i64);
        let (j0, j1) = (((y0 - h) / h).ceil() as i64, ((y1 + h) / h).floor() as i64);
        // Along the segment (unit d, length len) and across it.
        let (dx, dy) = (m.to[0] - m.from[0], m.to[1] - m.from[1]);
        let len = dx.hypot(dy);
        let (ux, uy) = if len > 1e-12 {
            (dx / len, dy / len)
        } else {
            (-ly, lx)
        };
        let value = [m.rut.reached as f32, m.rut.plastic as f32];
        for j in j0..=j1 {
            for i in i0..=i1 {
                let (px, py) = (i as f64 * h - m.from[0], j as f64 * h - m.from[1]);
                let along = px * ux + py * uy;
                let across = px * lx + py * ly;
                // A hair of tolerance so a node on the strip's edge counts
                // the same whichever way the floats fall.
                if along < -0.5 * h || along >= len + 0.5 * h || across.abs() > m.half_width + 1e-9
                {
                    continue;
                }
                let ((ti, ii), (tj, jj)) = (Self::split(i), Self::split(j));
                let tile = self
                    .tiles
                    .entry((ti, tj))
                    .or_insert_with(|| Box::new([[0.0; 2]; TILE * TILE]));
                let n = &mut tile[jj * TILE + ii];
                if value[0] > n[0] {
                    *n = value;
                    *self.versions.entry((ti, tj)).or_insert(0) += 1;
                }
            }
        }
    }

    /// The layer's figures.
    pub fn stats(&self) -> RutStats {
        let mut s = RutStats {
            tiles: self.tiles.len(),
            bytes: self.tiles.len() * std::mem::size_of::<[[f32; 2]; TILE * TILE]>(),
            ..Default::default()
        };
        let cell = self.spacing * self.spacing;
        for t in self.tiles.values() {
            for n in t.iter() {
                if n[0] > 0.0 {
                    s.touched_nodes += 1;
                }
                if n[1] > 1e-4 {
                    s.deformed_area_m2 += cell;
                }
                s.max_depth_m = s.max_depth_m.max(n[1] as f64);
            }
        }
        s
    }

    /// Every touched node as (x, y, plastic depth), m, in a fixed order
    /// (tiles by index, nodes row by row), for plots and recordings.
    pub fn nodes(&self) -> Vec<[f64; 3]> {
        let mut keys: Vec<_> = self.tiles.keys().copied().collect();
        keys.sort_unstable();
        keys.into_iter().flat_map(|k| self.tile_nodes(k)).collect()
    }

    /// A tile's touched nodes as (x, y, plastic depth), m, row by row.
    pub fn tile_nodes(&self, (ti, tj): TileKey) -> Vec<[f64; 3]> {
        let Some(t) = self.tiles.get(&(ti, tj)) else {
            return Vec::new();
        };
        let h = self.spacing;
        let mut out = Vec::new();
        for jj in 0..TILE {
            for ii in 0..TILE {
                let n = t[jj * TILE + ii];
                if n[0] > 0.0 {
                    let i = ti as i64 * TILE as i64 + ii as i64;
                    let j = tj as i64 * TILE as i64 + jj as i64;
                    out.push([i as f64 * h, j as f64 * h, n[1] as f64]);
                }
            }
        }
        out
    }

    /// The tiles changed since `seen` (each tile's version when last
    /// sent), in index order; `seen` is brought up to date.
    pub fn changed(&self, seen: &mut HashMap<TileKey, u64>) -> Vec<TileKey> {
        let mut out: Vec<TileKey> = self
            .versions
            .iter()
            .filter(|(k, v)| seen.get(k) != Some(v))
            .map(|(k, _)| *k)
            .collect();
        out.sort_unstable();
        for k in &out {
            seen.insert(*k, self.versions[k]);
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rut(reached: f64, plastic: f64) -> Rut {
        Rut { reached, plastic }
    }

    #[test]
    fn untouched_ground_is_virgin_and_costs_nothing() {
        let m = RutMap::new(0.01);
        assert_eq!(m.at(3.0, -7.0), Rut::default());
        assert_eq!(m.stats(), RutStats::default());
    }

    #[test]
    fn a_straight_pass_leaves_a_rut_the_wheel_wide() {
        let mut m = RutMap::new(0.01);
        // 1 m along +x at y = 0.5, a wheel 76 mm wide, 20 mm deep.
        for k in 0..100 {
            let x = k as f64 * 0.01;
            m.press(&Imprint {
                from: [x, 0.5],
                to: [x + 0.01, 0.5],
                half_width: 0.038,
                lateral: [0.0, 1.0],
                rut: rut(0.021, 0.02),
            });
        }
        // Across the rut: nodes within +-38 mm of y = 0.5 are pressed,
        // those beyond are not: 7 nodes (y = 0.47 ... 0.53) wide at 1 cm.
        let across: Vec<f64> = (-6..=6)
            .map(|j| m.at(0.5, 0.5 + j as f64 * 0.01).plastic)
            .collect();
        let pressed = across.iter().filter(|d| **d > 0.0).count();
        assert_eq!(pressed, 7, "{across:?}");
        assert!((m.at(0.5, 0.5).plastic - 0.02).abs() < 1e-7);
        let s = m.stats();
        // 101 columns x 7 rows, each 1 cm^2.
        assert_eq!(s.touched_nodes, 101 * 7);
        assert!((s.deformed_area_m2 - 101.0 * 7.0 * 1e-4).abs() < 1e-9);
        assert!((s.max_depth_m - 0.02).abs() < 1e-7);
        // Sparse: a 1 m x 8 cm strip needs a handful of 32 cm tiles.
        assert!(s.tiles <= 8, "{} tiles", s.tiles);
        assert_eq!(s.bytes, s.tiles * TILE * TILE * 8);
    }

    #[test]
    fn a_shallower_pass_leaves_the_deeper_memory() {
        let mut m = RutMap::new(0.01);
        let strip = |r| Imprint {
            from: [0.0, 0.0],
            to: [0.1, 0.0],
            half_width: 0.02,
            lateral: [0.0, 1.0],
            rut: r,
        };
        m.press(&strip(rut(0.02, 0.019)));
        m.press(&strip(rut(0.01, 0.009)));
        assert_eq!(m.at(0.05, 0.0), rut(0.02f32 as f64, 0.019f32 as f64));
        m.press(&strip(rut(0.03, 0.029)));
        assert_eq!(m.at(0.05, 0.0), rut(0.03f32 as f64, 0.029f32 as f64));
        // Negative coordinates land in their own tiles.
        m.press(&Imprint {
            from: [-1.0, -1.0],
            to: [-1.0, -1.0],
            ..strip(rut(0.01, 0.01))
        });
        assert!(m.at(-1.0, -1.0).plastic > 0.0);
        assert_eq!(m.at(-1.0, -1.05).plastic, 0.0);
        // What changed since a recorder last looked: every tile once,
        // then only tiles a later press deepened.
        let mut seen = HashMap::new();
        assert_eq!(m.changed(&mut seen).len(), m.stats().tiles);
        assert!(m.changed(&mut seen).is_empty());
        m.press(&strip(rut(0.01, 0.01)));
        assert!(
            m.changed(&mut seen).is_empty(),
            "a shallower press changes nothing"
        );
        m.press(&strip(rut(0.05, 0.04)));
        assert_eq!(m.changed(&mut seen), vec![(0, -1), (0, 0)]);
    }
}
