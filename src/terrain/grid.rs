//! The height grid and its bilinear height / normal queries.

/// A regular height grid over a rectangle of the world's x-y plane.
///
/// Sample `(i, j)` (row i, column j) is the height at
/// x = x0 + j dx, y = y0 + i dy: rows advance along +y, columns along +x
/// (the layout of `terrain/terrain_256.f32`).
#[derive(Clone, Debug, PartialEq)]
pub struct HeightGrid {
    /// Number of rows (samples along y), >= 2.
    pub rows: usize,
    /// Number of columns (samples along x), >= 2.
    pub cols: usize,
    /// World x of column 0, m.
    pub x0: f64,
    /// World y of row 0, m.
    pub y0: f64,
    /// Column spacing, m.
    pub dx: f64,
    /// Row spacing, m.
    pub dy: f64,
    /// Heights, row-major (`rows * cols`), m.
    pub heights: Vec<f64>,
}

impl HeightGrid {
    /// A grid centred on the origin spanning `size_x` x `size_y` metres.
    pub fn centred(rows: usize, cols: usize, size_x: f64, size_y: f64, heights: Vec<f64>) -> Self {
        debug_assert_eq!(heights.len(), rows * cols);
        Self {
            rows,
            cols,
            x0: -size_x / 2.0,
            y0: -size_y / 2.0,
            dx: size_x / (cols - 1) as f64,
            dy: size_y / (rows - 1) as f64,
            heights,
        }
    }

    /// Extent along x, m.
    pub fn size_x(&self) -> f64 {
        self.dx * (self.cols - 1) as f64
    }

    /// Extent along y, m.
    pub fn size_y(&self) -> f64 {
        self.dy * (self.rows - 1) as f64
    }

    /// Height of sample (row, col), m.
    #[inline]
    pub fn at(&self, row: usize, col: usize) -> f64 {
        self.heights[row * self.cols + col]
    }

    /// Lowest and highest sample, m.
    pub fn range(&self) -> (f64, f64) {
        self.heights
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &h| {
                (lo.min(h), hi.max(h))
            })
    }

    /// Cell indices and fractional position for a world point, clamped to
    /// the grid (outside it the edge cells extend flat).
    #[inline]
    fn locate(&self, x: f64, y: f64) -> (usize, usize, f64, f64) {
        let fx = ((x - self.x0) / self.dx).clamp(0.0, (self.cols - 1) as f64);
        let fy = ((y - self.y0) / self.dy).clamp(0.0, (self.rows - 1) as f64);
        let j = (fx as usize).min(self.cols - 2);
        let i = (fy as usize).min(self.rows - 2);
        (i, j, fx - j as f64, fy - i as f64)
    }

    /// Bilinear height at world (x, y), m.
    #[inline]
    pub fn height(&self, x: f64, y: f64) -> f64 {
        self.height_and_gradient(x, y).0
    }

    /// Bilinear height (m) and its gradient (dh/dx, dh/dy) at world (x, y).
    #[inline]
    pub fn height_and_gradient(&self, x: f64, y: f64) -> (f64, f64, f64) {
        let (i, j, tx, ty) = self.locate(x, y);
        let h00 = self.at(i, j);
        let h01 = self.at(i, j + 1);
        let h10 = self.at(i + 1, j);
        let h11 = self.at(i + 1, j + 1);
        let a = h00 + (h01 - h00) * tx;
        let b = h10 + (h11 - h10) * tx;
        let h = a + (b - a) * ty;
        let dhdx = ((h01 - h00) * (1.0 - ty) + (h11 - h10) * ty) / self.dx;
        let dhdy = (b - a) / self.dy;
        (h, dhdx, dhdy)
    }

    /// Unit upward surface normal at world (x, y).
    #[inline]
    pub fn normal(&self, x: f64, y: f64) -> [f64; 3] {
        let (_, gx, gy) = self.height_and_gradient(x, y);
        let n = (gx * gx + gy * gy + 1.0).sqrt();
        [-gx / n, -gy / n, 1.0 / n]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bilinear_reproduces_a_plane_exactly() {
        // Bilinear interpolation is exact for h = a + b x + c y.
        let (rows, cols) = (5, 7);
        let mut h = Vec::new();
        for i in 0..rows {
            for j in 0..cols {
                let x = -3.0 + j as f64;
                let y = -2.0 + i as f64;
                h.push(0.3 + 0.1 * x - 0.05 * y);
            }
        }
        let g = HeightGrid::centred(rows, cols, 6.0, 4.0, h);
        for (x, y) in [(0.0, 0.0), (1.3, -0.7), (-2.9, 1.9)] {
            assert!((g.height(x, y) - (0.3 + 0.1 * x - 0.05 * y)).abs() < 1e-12);
            let n = g.normal(x, y);
            let k = (0.1f64 * 0.1 + 0.05 * 0.05 + 1.0).sqrt();
            assert!((n[0] + 0.1 / k).abs() < 1e-12 && (n[1] - 0.05 / k).abs() < 1e-12);
        }
    }
}

/// Highest terrain sample over blocks of the grid, for a cheap "could this
/// box touch the ground?" test.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct BlockMax {
    x0: f64,
    y0: f64,
    bx: f64,
    by: f64,
    nbx: usize,
    nby: usize,
    max: Vec<f64>,
}

/// Samples per block side.
const BLOCK: usize = 8;

impl BlockMax {
    /// Block maxima of a grid (blocks overlap by one sample so a cell is
    /// always inside one block).
    pub fn new(g: &HeightGrid) -> Self {
        let nbx = (g.cols - 1).div_ceil(BLOCK);
        let nby = (g.rows - 1).div_ceil(BLOCK);
        let mut max = vec![f64::NEG_INFINITY; nbx * nby];
        for i in 0..g.rows {
            for j in 0..g.cols {
                let h = g.at(i, j);
                // Sample (i, j) belongs to the blocks whose closed range holds it.
                for bi in (i.saturating_sub(1) / BLOCK)..=((i / BLOCK).min(nby - 1)) {
                    for bj in (j.saturating_sub(1) / BLOCK)..=((j / BLOCK).min(nbx - 1)) {
                        let m = &mut max[bi * nbx + bj];
                        *m = m.max(h);
                    }
                }
            }
        }
        Self {
            x0: g.x0,
            y0: g.y0,
            bx: g.dx * BLOCK as f64,
            by: g.dy * BLOCK as f64,
            nbx,
            nby,
            max,
        }
    }

    /// Highest terrain height over the rectangle [x0, x1] x [y0, y1] (clamped
    /// to the grid, where the edge extends flat), m.
    pub fn max_over(&self, x0: f64, x1: f64, y0: f64, y1: f64) -> f64 {
        let cx = |x: f64| (((x - self.x0) / self.bx).floor().max(0.0) as usize).min(self.nbx - 1);
        let cy = |y: f64| (((y - self.y0) / self.by).floor().max(0.0) as usize).min(self.nby - 1);
        let mut m = f64::NEG_INFINITY;
        for bi in cy(y0)..=cy(y1) {
            for bj in cx(x0)..=cx(x1) {
                m = m.max(self.max[bi * self.nbx + bj]);
            }
        }
        m
    }
}

#[cfg(test)]
mod block_tests {
    use super::*;

    #[test]
    fn block_max_bounds_every_bilinear_height() {
        let (rows, cols) = (37, 29);
        let h: Vec<f64> = (0..rows * cols)
            .map(|k| ((k * 7919) % 101) as f64 / 100.0)
            .collect();
        let g = HeightGrid::centred(rows, cols, 7.0, 9.0, h);
        let b = BlockMax::new(&g);
        for k in 0..2000 {
            let x = -3.6 + 7.2 * ((k * 37) % 1000) as f64 / 1000.0;
            let y = -4.6 + 9.2 * ((k * 91) % 1000) as f64 / 1000.0;
            let m = b.max_over(x - 0.1, x + 0.1, y - 0.1, y + 0.1);
            assert!(m >= g.height(x, y) - 1e-12, "({x}, {y})");
        }
        // and is tight: the global max is found over the whole extent
        assert_eq!(b.max_over(-10.0, 10.0, -10.0, 10.0), g.range().1);
    }
}
