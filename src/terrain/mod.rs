//! Terrain: the height grid (loaded or generated), bilinear height and
//! normal queries, the surface map, and the rapier heightfield collider built
//! from the same grid for chassis-terrain contact.

mod collider;
mod error;
mod geotiff;
mod grid;
mod load;
pub mod ruts;
mod source;
mod spec;
mod surface_map;

pub use collider::heightfield_collider;
pub use error::TerrainError;
pub use grid::{BlockMax, HeightGrid};
pub use load::HeightFormat;
pub use source::HeightSource;
pub use spec::TerrainSpec;
pub use surface_map::{LabelImageSpec, RegionShape, RegionSpec, SurfaceMap, SurfaceMapSpec};

/// A built terrain: heights plus which surface lies where, and, where the
/// scenario makes the soil deformable, what it remembers.
#[derive(Clone, Debug)]
pub struct Terrain {
    /// Height grid.
    pub grid: HeightGrid,
    /// Surface map.
    pub surfaces: SurfaceMap,
    /// The deformation layer (`[deformation] enabled = true`), else None.
    pub ruts: Option<ruts::RutMap>,
}
