//! The rapier heightfield collider built from a [`HeightGrid`].

use rapier3d::prelude::*;

use super::HeightGrid;

/// A fixed-body collider whose surface matches `grid` at every sample.
///
/// Rapier's heightfield is y-up with rows along its local z and columns along
/// x, centred on the collider. Rotating it +90 degrees about x makes it z-up
/// but sends local +z (rows) to world -y, so rows are fed in reverse order:
/// heightfield row k holds grid row (rows - 1 - k), putting grid row i at
/// world y = y0 + i dy as the sampler assumes.
pub fn heightfield_collider(grid: &HeightGrid) -> ColliderBuilder {
    let (rows, cols) = (grid.rows, grid.cols);
    // parry's Array2 is column-major: element (r, c) at c * rows + r.
    let mut data = vec![0.0; rows * cols];
    for r in 0..rows {
        for c in 0..cols {
            data[c * rows + r] = grid.at(rows - 1 - r, c);
        }
    }
    let heights = rapier3d::parry::utils::Array2::new(rows, cols, data);
    let scale = Vector::new(grid.size_x(), 1.0, grid.size_y());
    let centre = Vector::new(
        grid.x0 + grid.size_x() / 2.0,
        grid.y0 + grid.size_y() / 2.0,
        0.0,
    );
    ColliderBuilder::heightfield_with_flags(heights, scale, HeightFieldFlags::FIX_INTERNAL_EDGES)
        .translation(centre)
        .rotation(Vector::new(std::f64::consts::FRAC_PI_2, 0.0, 0.0))
}
