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

/// A built terrain: heights plus which surface lies where (what a run
/// presses into deformable soil is the run's, [`Ground::ruts`]).
#[derive(Clone, Debug)]
pub struct Terrain {
    /// Height grid.
    pub grid: HeightGrid,
    /// Surface map.
    pub surfaces: SurfaceMap,
}

/// The ground one tick's contacts read: the model's terrain and the run's
/// deformation layer (`[deformation] enabled = true`; else None).
#[derive(Clone, Copy, Debug)]
pub struct Ground<'a> {
    /// Heights and surfaces.
    pub terrain: &'a Terrain,
    /// What the run has pressed into the soil so far.
    pub ruts: Option<&'a ruts::RutMap>,
}
