//! The height grid and its bilinear height / normal queries.

/// A regular height grid over a rectangle of the world's x-y plane.
///
/// Sample `(i, j)` (row i, column j) is the height at
/// x = x0 + j dx, y = y0 + i dy: rows advance along +y, columns along +x
/// (the layout of `../shared/peer-bench/terrain_256.f32`).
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
