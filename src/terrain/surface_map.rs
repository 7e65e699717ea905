//! Which surface lies under each point of the terrain: a default plus
//! regions (rectangles, circles, polygons), later regions over earlier ones.

use serde::Deserialize;

/// A region's outline in the world x-y plane (the planar shape type shared
/// with the obstacle footprints).
pub use crate::geom::Shape as RegionShape;

/// One surface region of a scenario: its outline's fields beside
/// `surface` in one table (`{ shape = "rect", min = .., max = .., surface = .. }`).
#[derive(Clone, Debug, PartialEq)]
pub struct RegionSpec {
    /// Outline.
    pub shape: RegionShape,
    /// Surface name from the surface library.
    pub surface: String,
}

impl<'de> Deserialize<'de> for RegionSpec {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        use serde::de::Error as _;
        // Not `#[serde(flatten)]`: that hands the shape every other key and
        // so cannot refuse a misspelt one.
        let mut table = toml::Table::deserialize(d)?;
        let surface = match table.remove("surface") {
            Some(toml::Value::String(s)) => s,
            Some(other) => {
                return Err(D::Error::custom(format!(
                    "field `surface`: expected a surface name (a string), got {}",
                    other.type_str()
                )));
            }
            None => return Err(D::Error::missing_field("surface")),
        };
        let shape = <RegionShape as Deserialize>::deserialize(table).map_err(D::Error::custom)?;
        Ok(Self { shape, surface })
    }
}

/// A label image: an 8-bit greyscale PNG over the terrain's extent (north
/// up) whose grey levels name surfaces.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct LabelImageSpec {
    /// PNG path, relative to the scenario file.
    pub path: std::path::PathBuf,
    /// Grey level (as a string key, "0".."255") to surface name.
    pub labels: std::collections::BTreeMap<String, String>,
}

/// The `[surface]` table of a scenario.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SurfaceMapSpec {
    /// Surface everywhere no region (or label) covers.
    pub default: String,
    /// Optional label image under the regions.
    #[serde(default)]
    pub label_image: Option<LabelImageSpec>,
    /// Regions, later ones over earlier ones (and over the label image).
    #[serde(default)]
    pub region: Vec<RegionSpec>,
}

/// A decoded label image: surface index per pixel.
#[derive(Clone, Debug, PartialEq)]
struct LabelImage {
    width: usize,
    height: usize,
    x0: f64,
    y0: f64,
    sx: f64,
    sy: f64,
    index: Vec<u16>,
}

/// Resolved surface map: surface indices into `names`.
#[derive(Clone, Debug, PartialEq)]
pub struct SurfaceMap {
    /// Surface names; an index into this list identifies a surface in the run.
    pub names: Vec<String>,
    default: u16,
    labels: Option<LabelImage>,
    regions: Vec<(RegionShape, u16)>,
}

impl SurfaceMap {
    /// Build from a scenario's spec with a label image over the rectangle
    /// `origin`..`origin + size` (names are checked against the library elsewhere).
    pub fn with_labels(
        spec: &SurfaceMapSpec,
        scenario: &std::path::Path,
        origin: [f64; 2],
        size: [f64; 2],
    ) -> Result<Self, super::TerrainError> {
        let mut m = Self::new(spec);
        if let Some(li) = &spec.label_image {
            let file = scenario
                .parent()
                .unwrap_or(std::path::Path::new("."))
                .join(&li.path);
            let err = |field: &str, expected: String| {
                super::TerrainError::Field(crate::input::FieldError {
                    file: file.clone(),
                    field: field.into(),
                    expected,
                })
            };
            let bytes = crate::input::read_bytes(&file, "label image", crate::budget::limit())
                .map_err(|e| super::TerrainError::Read {
                    file: file.clone(),
                    message: e.reason(),
                })?;
            let dec = png::Decoder::new(std::io::Cursor::new(&bytes[..]));
            let mut r = dec
                .read_info()
                .map_err(|e| err("image", format!("an 8-bit greyscale PNG: {e}")))?;
            let info = r.info();
            if info.color_type != png::ColorType::Grayscale
                || info.bit_depth != png::BitDepth::Eight
            {
                return Err(err(
                    "image",
                    format!(
                        "an 8-bit greyscale PNG, found {:?} {:?}",
                        info.color_type, info.bit_depth
                    ),
                ));
            }
            let (w, h) = (info.width as usize, info.height as usize);
            // A label per pixel, and the decoder's buffer beside it.
            let n = crate::budget::samples(h, w);
            crate::budget::check(&file, "image", &format!("a {w} x {h} label image"), n, 2)?;
            let mut buf = vec![0; r.output_buffer_size().unwrap_or(0)];
            r.next_frame(&mut buf)
                .map_err(|e| err("image", format!("a readable PNG: {e}")))?;
            let mut table = [None; 256];
            for (k, name) in &li.labels {
                let g: u8 = k.parse().map_err(|_| {
                    super::TerrainError::Field(crate::input::FieldError {
                        file: scenario.to_path_buf(),
                        field: format!("surface.label_image.labels.{k}"),
                        expected: "a grey level 0..255 as the key".into(),
                    })
                })?;
                table[g as usize] = Some(m.index_of(name));
            }
            let mut index = Vec::with_capacity(w * h);
            for (k, &g) in buf.iter().take(w * h).enumerate() {
                let s = table[g as usize].ok_or_else(|| {
                    err(
                        &format!("pixel (row {}, col {})", k / w, k % w),
                        format!("a grey level listed in surface.label_image.labels, found {g}"),
                    )
                })?;
                index.push(s);
            }
            m.labels = Some(LabelImage {
                width: w,
                height: h,
                x0: origin[0],
                y0: origin[1],
                sx: size[0],
                sy: size[1],
                index,
            });
        }
        Ok(m)
    }

    fn index_of(&mut self, n: &str) -> u16 {
        if let Some(k) = self.names.iter().position(|m| m == n) {
            k as u16
        } else {
            self.names.push(n.to_string());
            (self.names.len() - 1) as u16
        }
    }

    /// Build from a scenario's spec without a label image.
    pub fn new(spec: &SurfaceMapSpec) -> Self {
        let mut m = Self {
            names: Vec::new(),
            default: 0,
            labels: None,
            regions: Vec::new(),
        };
        m.default = m.index_of(&spec.default);
        let regions: Vec<_> = spec
            .region
            .iter()
            .map(|r| (r.shape.clone(), m.index_of(&r.surface)))
            .collect();
        m.regions = regions;
        m
    }

    /// Surface index at (x, y).
    pub fn surface_at(&self, x: f64, y: f64) -> u16 {
        if let Some((_, k)) = self.regions.iter().rev().find(|(s, _)| s.contains(x, y)) {
            return *k;
        }
        match &self.labels {
            Some(l) => {
                let c = (((x - l.x0) / l.sx * l.width as f64).floor().max(0.0) as usize)
                    .min(l.width - 1);
                let r = (((y - l.y0) / l.sy * l.height as f64).floor().max(0.0) as usize)
                    .min(l.height - 1);
                l.index[(l.height - 1 - r) * l.width + c]
            }
            None => self.default,
        }
    }
}
