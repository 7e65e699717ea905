//! GeoTIFF DEMs: one band of heights in metres with its georeferencing
//! (pixel size and tie point, or an axis-aligned transformation matrix;
//! PixelIsArea or PixelIsPoint; GDAL's nodata value), read through the
//! `tiff` crate (image-rs) and placed in the map coordinates it gives.

use std::io::Cursor;
use std::path::Path;

use tiff::decoder::{Decoder, DecodingResult, Limits};
use tiff::tags::Tag;

use super::HeightGrid;
use super::error::{TerrainError, field_err, read_err};

/// GeoKey 1025 (GTRasterTypeGeoKey): where a pixel's value lies.
const RASTER_TYPE_KEY: u16 = 1025;
/// RasterPixelIsPoint: the value is at the pixel's tie point itself (the
/// default, RasterPixelIsArea = 1, puts it at the pixel's centre).
const PIXEL_IS_POINT: u16 = 2;

/// Where a raster's samples lie: the map position of sample (row 0, col 0)
/// and the step per column and per row (the row step negative for the
/// usual north-up image), m.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Placement {
    x: f64,
    y: f64,
    dx: f64,
    dy: f64,
}

/// Read the georeferencing tags of the current image.
fn placement<R: std::io::Read + std::io::Seek>(
    d: &mut Decoder<R>,
    file: &Path,
) -> Result<Placement, TerrainError> {
    let tag = |d: &mut Decoder<R>, t: Tag| -> Result<Option<Vec<f64>>, TerrainError> {
        match d.find_tag(t) {
            Ok(None) => Ok(None),
            Ok(Some(v)) => v
                .into_f64_vec()
                .map(Some)
                .map_err(|e| field_err(file, &format!("{t:?}"), format!("numbers: {e}"))),
            Err(e) => Err(read_err(file, format!("{t:?}: {e}"))),
        }
    };
    // Pixel offset of the tie point to the sample: PixelIsArea (the
    // default) ties the pixel's corner, its value lies half a pixel in.
    let point = match d.find_tag(Tag::GeoKeyDirectoryTag) {
        Ok(Some(v)) => {
            let keys = v.into_u16_vec().map_err(|e| {
                field_err(file, "GeoKeyDirectoryTag", format!("short integers: {e}"))
            })?;
            // Header of 4 shorts, then entries of (key, location, count, value).
            keys.get(4..)
                .unwrap_or(&[])
                .chunks_exact(4)
                .any(|k| k[0] == RASTER_TYPE_KEY && k[1] == 0 && k[3] == PIXEL_IS_POINT)
        }
        Ok(None) => false,
        Err(e) => return Err(read_err(file, format!("GeoKeyDirectoryTag: {e}"))),
    };
    let half = if point { 0.0 } else { 0.5 };
    if let Some(m) = tag(d, Tag::ModelTransformationTag)? {
        if m.len() != 16 || !m.iter().all(|v| v.is_finite()) {
            return Err(field_err(
                file,
                "ModelTransformationTag",
                format!("16 finite numbers (a 4 x 4 matrix), found {}", m.len()),
            ));
        }
        // x = m0 i + m1 j + m3, y = m4 i + m5 j + m7 (i column, j row).
        if m[1] != 0.0 || m[4] != 0.0 {
            return Err(field_err(
                file,
                "ModelTransformationTag",
                format!(
                    "an axis-aligned raster (no rotation or shear: terms [0][1] and [1][0] zero), \
                     found {} and {}: resample it north-up first (gdalwarp)",
                    m[1], m[4]
                ),
            ));
        }
        return checked(
            file,
            "ModelTransformationTag",
            Placement {
                x: m[3] + half * m[0],
                y: m[7] + half * m[5],
                dx: m[0],
                dy: m[5],
            },
        );
    }
    let (Some(scale), Some(tie)) = (
        tag(d, Tag::ModelPixelScaleTag)?,
        tag(d, Tag::ModelTiepointTag)?,
    ) else {
        return Err(field_err(
            file,
            "georeferencing",
            "ModelPixelScaleTag and ModelTiepointTag, or ModelTransformationTag \
             (a GeoTIFF; a plain TIFF has no place on the map)",
        ));
    };
    if scale.len() < 2 || tie.len() < 6 {
        return Err(field_err(
            file,
            "ModelPixelScaleTag",
            format!(
                "3 scales and 6 tie-point numbers, found {} and {}",
                scale.len(),
                tie.len()
            ),
        ));
    }
    if tie.len() > 6 {
        return Err(field_err(
            file,
            "ModelTiepointTag",
            format!(
                "one tie point with a pixel scale, found {}: a raster warped by many \
                 tie points is not a grid; resample it (gdalwarp)",
                tie.len() / 6
            ),
        ));
    }
    // The tie point (i, j) maps to (x, y); rows run south (-y) by the
    // scale's convention.
    let (i, j, x, y) = (tie[0], tie[1], tie[3], tie[4]);
    checked(
        file,
        "ModelPixelScaleTag",
        Placement {
            x: x + (half - i) * scale[0],
            y: y - (half - j) * scale[1],
            dx: scale[0],
            dy: -scale[1],
        },
    )
}

fn checked(file: &Path, field: &str, p: Placement) -> Result<Placement, TerrainError> {
    let ok = [p.x, p.y, p.dx, p.dy].iter().all(|v| v.is_finite()) && p.dx > 0.0 && p.dy != 0.0;
    if ok {
        Ok(p)
    } else {
        Err(field_err(
            file,
            field,
            format!(
                "a finite placement with a positive pixel size and a nonzero row step, \
                 found origin ({}, {}), steps ({}, {})",
                p.x, p.y, p.dx, p.dy
            ),
        ))
    }
}

/// The heights of a one-band raster of a DEM's sample types, as f64.
fn heights(file: &Path, image: DecodingResult) -> Result<Vec<f64>, TerrainError> {
    Ok(match image {
        DecodingResult::F32(v) => v.into_iter().map(f64::from).collect(),
        DecodingResult::F64(v) => v,
        DecodingResult::I16(v) => v.into_iter().map(f64::from).collect(),
        DecodingResult::U16(v) => v.into_iter().map(f64::from).collect(),
        DecodingResult::I32(v) => v.into_iter().map(f64::from).collect(),
        other => {
            let kind = format!("{other:?}");
            let kind = kind.split('(').next().unwrap_or("?").to_string();
            return Err(field_err(
                file,
                "SampleFormat",
                format!(
                    "heights as 32/64-bit floats or 16/32-bit integers (the sample types of \
                     DEMs), found {kind} samples: an 8-bit image is grey levels, not metres \
                     (use kind = \"file\", format = \"png\" with height_range)"
                ),
            ));
        }
    })
}

/// GDAL's nodata value (the `GdalNodata` tag, text), if the file has one.
fn nodata<R: std::io::Read + std::io::Seek>(
    d: &mut Decoder<R>,
    file: &Path,
) -> Result<Option<f64>, TerrainError> {
    Ok(match d.find_tag(Tag::GdalNodata) {
        Ok(None) => None,
        Ok(Some(v)) => {
            let text = v
                .into_string()
                .map_err(|e| field_err(file, "GdalNodata", format!("text: {e}")))?;
            let t = text.trim_matches(|c: char| c == '\0' || c.is_whitespace());
            Some(t.parse::<f64>().map_err(|_| {
                field_err(
                    file,
                    "GdalNodata",
                    format!("a number, found {}", crate::echo::shown(t)),
                )
            })?)
        }
        Err(e) => return Err(read_err(file, format!("GdalNodata: {e}"))),
    })
}

/// The columns [c0, c1) and image rows [r0, r1) of a `rows` x `cols` image
/// placed at `place` inside `window` (all of it without one): at least 2 x 2.
fn span(
    window: Option<[f64; 4]>,
    place: &Placement,
    rows: usize,
    cols: usize,
    scenario: &Path,
) -> Result<(usize, usize, usize, usize), TerrainError> {
    let (mut c0, mut c1, mut r0, mut r1) = (0, cols, 0, rows);
    if let Some([x_min, y_min, x_max, y_max]) = window {
        let inside = |v: f64, lo: f64, hi: f64| v >= lo && v <= hi;
        let cs: Vec<usize> = (0..cols)
            .filter(|&c| inside(place.x + c as f64 * place.dx, x_min, x_max))
            .collect();
        let rs: Vec<usize> = (0..rows)
            .filter(|&r| inside(place.y + r as f64 * place.dy, y_min, y_max))
            .collect();
        if cs.len() < 2 || rs.len() < 2 {
            let (xa, xb) = (place.x, place.x + (cols - 1) as f64 * place.dx);
            let (ya, yb) = (place.y, place.y + (rows - 1) as f64 * place.dy);
            return Err(field_err(
                scenario,
                "terrain.window",
                format!(
                    "[x_min, y_min, x_max, y_max] holding at least 2 x 2 of the file's samples \
                     (x {}..{}, y {}..{} m), found {} x {}",
                    xa.min(xb),
                    xa.max(xb),
                    ya.min(yb),
                    ya.max(yb),
                    rs.len(),
                    cs.len()
                ),
            ));
        }
        (c0, c1) = (cs[0], cs[cs.len() - 1] + 1);
        (r0, r1) = (rs[0], rs[rs.len() - 1] + 1);
    }
    Ok((c0, c1, r0, r1))
}

/// Load a GeoTIFF DEM as a grid in its own map coordinates, cut to
/// `window` ([x_min, y_min, x_max, y_max], m: the samples inside it) if
/// given. Nodata samples (GDAL's nodata value, or NaN) inside the grid
/// are refused: they would be holes under the robots.
pub(super) fn load(
    file: &Path,
    window: Option<[f64; 4]>,
    scenario: &Path,
) -> Result<HeightGrid, TerrainError> {
    let budget = crate::budget::limit();
    let bytes = crate::input::read_bytes(file, "heightmap", budget)
        .map_err(|e| read_err(file, e.reason()))?;
    let mut limits = Limits::default();
    limits.decoding_buffer_size = usize::try_from(budget).unwrap_or(usize::MAX);
    limits.intermediate_buffer_size = limits.decoding_buffer_size;
    let mut d = Decoder::new(Cursor::new(bytes))
        .map_err(|e| read_err(file, format!("not a TIFF: {e}")))?
        .with_limits(limits);
    let (cols, rows) = d
        .dimensions()
        .map_err(|e| read_err(file, format!("image size: {e}")))?;
    let (rows, cols) = (rows as usize, cols as usize);
    crate::budget::check_grid(file, "ImageWidth x ImageLength", rows, cols)?;
    let samples = d
        .find_tag_unsigned::<u16>(Tag::SamplesPerPixel)
        .map_err(|e| read_err(file, format!("SamplesPerPixel: {e}")))?
        .unwrap_or(1);
    if samples != 1 {
        return Err(field_err(
            file,
            "SamplesPerPixel",
            format!("one band of heights, found {samples} bands"),
        ));
    }
    let place = placement(&mut d, file)?;
    let nodata = nodata(&mut d, file)?;
    let image = d
        .read_image()
        .map_err(|e| read_err(file, format!("image data: {e}")))?;
    let h = heights(file, image)?;
    if h.len() != rows * cols {
        return Err(read_err(
            file,
            format!("{} samples for {rows} x {cols}", h.len()),
        ));
    }
    // Columns [c0, c1) and image rows [r0, r1) inside the window.
    let (c0, c1, r0, r1) = span(window, &place, rows, cols, scenario)?;
    let (nr, nc) = (r1 - r0, c1 - c0);
    // Grid row 0 is the lowest y: a north-up image (row step < 0) is read
    // from its last row up.
    let north_up = place.dy < 0.0;
    let mut grid = Vec::with_capacity(nr * nc);
    for gi in 0..nr {
        let r = if north_up { r1 - 1 - gi } else { r0 + gi };
        for c in c0..c1 {
            let v = h[r * cols + c];
            if !v.is_finite() || nodata.is_some_and(|n| v == n) {
                let (x, y) = (place.x + c as f64 * place.dx, place.y + r as f64 * place.dy);
                return Err(field_err(
                    file,
                    &format!("sample (row {r}, col {c})"),
                    format!(
                        "a height inside the driven area, found nodata ({v}) at ({x}, {y}) m: \
                         cut the terrain to where the robots drive with terrain.window"
                    ),
                ));
            }
            grid.push(v);
        }
    }
    let (sx, sy) = (place.dx, place.dy.abs());
    let x0 = place.x + c0 as f64 * place.dx;
    let y0 = if north_up {
        place.y + (r1 - 1) as f64 * place.dy
    } else {
        place.y + r0 as f64 * place.dy
    };
    Ok(HeightGrid {
        rows: nr,
        cols: nc,
        x0,
        y0,
        dx: sx,
        dy: sy,
        heights: grid,
    })
}
