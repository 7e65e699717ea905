//! A scenario's `[terrain]` table: where the heights come from
//! ([`HeightSource`]) and where the grid lies in the world (`origin`).

use std::path::Path;

use serde::Deserialize;

use super::HeightGrid;
use super::error::{TerrainError, field_err};
use super::source::HeightSource;

/// The `[terrain]` table.
#[derive(Clone, Debug, PartialEq)]
pub struct TerrainSpec {
    /// The heights: generated or read from a file (`kind = ...`).
    pub heights: HeightSource,
    /// World [x, y] of the grid's centre, m (`origin`; absent: [0, 0]).
    ///
    /// A DEM in map coordinates (UTM eastings ~5e5 m, northings ~5e6 m)
    /// is used where it lies, with the robots' starts, regions, obstacles
    /// and paths written in the same coordinates. A GeoTIFF carries its own
    /// georeferencing, so `origin` is refused with one.
    pub origin: Option<[f64; 2]>,
}

impl From<HeightSource> for TerrainSpec {
    fn from(heights: HeightSource) -> Self {
        Self {
            heights,
            origin: None,
        }
    }
}

impl<'de> Deserialize<'de> for TerrainSpec {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        use serde::de::Error as _;
        let mut table = toml::Table::deserialize(d)?;
        let origin = match table.remove("origin") {
            None => None,
            Some(v) => Some(<[f64; 2]>::deserialize(v).map_err(|e| {
                D::Error::custom(format!(
                    "field `origin`: expected [x, y] in m, {}",
                    e.message().trim_end()
                ))
            })?),
        };
        // The trait's deserialize (by `kind`), not the derived inherent one.
        let heights = <HeightSource as Deserialize>::deserialize(toml::Value::Table(table))
            .map_err(|e| D::Error::custom(e.message().trim_end()))?;
        Ok(Self { heights, origin })
    }
}

impl TerrainSpec {
    /// Build the grid and place it. `base` is the scenario file (relative
    /// paths resolve against its folder; errors name it).
    pub fn build(&self, base: &Path) -> Result<HeightGrid, TerrainError> {
        let mut grid = self.heights.build(base)?;
        if let Some(o) = self.origin {
            let field = |expected: String| field_err(base, "terrain.origin", expected);
            if self.heights.georeferenced() {
                return Err(field(
                    "no origin with kind = \"geotiff\": the file's georeferencing places it".into(),
                ));
            }
            // 1e9 m: past any planet's map coordinates, and where even a
            // double's spacing (1.2e-7 m) starts to cost a step's digits.
            if !o.iter().all(|v| v.is_finite() && v.abs() <= 1e9) {
                return Err(field(format!(
                    "[x, y] of the grid's centre in m, finite and within 1e9, got {o:?}"
                )));
            }
            // The generators and files give a grid centred on 0; the same
            // heights then sit around the origin.
            grid.x0 += o[0];
            grid.y0 += o[1];
        }
        Ok(grid)
    }
}
