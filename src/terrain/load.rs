//! Heightmap file readers. Every failure names the file and what was expected.

use std::path::Path;

use serde::Deserialize;

use super::HeightGrid;
use super::error::{TerrainError, field_err, read_err};

/// Heightmap file formats.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum HeightFormat {
    /// Raw little-endian f32 heights in metres, row-major, row 0 at the lowest y
    /// (the layout of `terrain/terrain_256.f32`).
    RawF32,
    /// Grey PNG (8 or 16 bit), north up: image row 0 is the highest y; grey
    /// levels map linearly onto `height_range`.
    Png,
    /// PGM (P2 or P5, 8 or 16 bit), north up, grey levels onto `height_range`.
    Pgm,
    /// Comma-separated heights in metres, one grid row per line, first line at the lowest y.
    Csv,
}

/// Load a heightmap file into a grid centred on the origin.
pub(super) fn load(
    file: &Path,
    format: HeightFormat,
    size: [f64; 2],
    shape: Option<[usize; 2]>,
    height_range: Option<[f64; 2]>,
    scenario: &Path,
) -> Result<HeightGrid, TerrainError> {
    // No heightmap needs more bytes than the memory budget holds.
    let bytes = crate::input::read_bytes(file, "heightmap", crate::budget::limit())
        .map_err(|e| read_err(file, e.reason()))?;
    if let (HeightFormat::RawF32 | HeightFormat::Csv, Some(r)) = (format, height_range) {
        return Err(field_err(
            scenario,
            "terrain.height_range",
            format!(
                "no height_range for a {} heightmap (its heights are in metres as they are), got {r:?}",
                if format == HeightFormat::Csv {
                    "csv"
                } else {
                    "raw_f32"
                }
            ),
        ));
    }
    let (rows, cols, heights) = match format {
        HeightFormat::RawF32 => raw_f32(file, scenario, &bytes, shape)?,
        HeightFormat::Csv => csv(file, bytes)?,
        HeightFormat::Png => {
            let (rows, cols, grey) = decode_png(file, &bytes)?;
            (
                rows,
                cols,
                map_grey(file, scenario, grey, height_range, rows, cols)?,
            )
        }
        HeightFormat::Pgm => {
            let (rows, cols, grey) = decode_pgm(file, &bytes)?;
            (
                rows,
                cols,
                map_grey(file, scenario, grey, height_range, rows, cols)?,
            )
        }
    };
    if rows < 2 || cols < 2 {
        return Err(field_err(
            file,
            "shape",
            format!("at least 2 x 2 samples, found {rows} x {cols}"),
        ));
    }
    if let Some([r, c]) = shape
        && (r != rows || c != cols)
    {
        return Err(field_err(
            file,
            "shape",
            format!("{r} x {c} samples (terrain.shape), found {rows} x {cols}"),
        ));
    }
    if let Some(k) = heights.iter().position(|h| !h.is_finite()) {
        return Err(field_err(
            file,
            &format!("sample {} (row {}, col {})", k, k / cols, k % cols),
            "a finite height",
        ));
    }
    Ok(HeightGrid::centred(rows, cols, size[0], size[1], heights))
}

/// A grid's (rows, cols, heights).
type Samples = (usize, usize, Vec<f64>);

/// The heights of a raw little-endian f32 file of `shape` (the scenario's
/// `terrain.shape`, required).
fn raw_f32(
    file: &Path,
    scenario: &Path,
    bytes: &[u8],
    shape: Option<[usize; 2]>,
) -> Result<Samples, TerrainError> {
    let [rows, cols] = shape.ok_or_else(|| {
        field_err(
            scenario,
            "terrain.shape",
            "[rows, cols] for a raw_f32 heightmap",
        )
    })?;
    crate::budget::check_grid(scenario, "terrain.shape", rows, cols)?;
    let want = crate::budget::samples(rows, cols).and_then(|n| n.checked_mul(4));
    if want != Some(bytes.len() as u64) {
        return Err(field_err(
            file,
            "size",
            format!(
                "{rows} x {cols} f32 = {} bytes (terrain.shape), found {} bytes",
                want.map_or("more than 2^64".into(), |w| w.to_string()),
                bytes.len()
            ),
        ));
    }
    let h = bytes
        .chunks_exact(4)
        .map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]]) as f64)
        .collect();
    Ok((rows, cols, h))
}

/// The heights of a CSV heightmap: comma-separated metres, one row per line.
fn csv(file: &Path, bytes: Vec<u8>) -> Result<Samples, TerrainError> {
    let text = String::from_utf8(bytes).map_err(|_| read_err(file, "not UTF-8 text"))?;
    // One sample per separator at most: the grid it can hold.
    let n = text.bytes().filter(|b| *b == b',' || *b == b'\n').count() as u64 + 1;
    crate::budget::check(
        file,
        "size",
        "the samples of a csv heightmap",
        Some(n),
        crate::budget::GRID_SAMPLE_BYTES,
    )?;
    let mut h = Vec::new();
    let mut rows = 0;
    let mut cols = 0;
    for (ln, line) in text.lines().enumerate() {
        if line.trim().is_empty() {
            continue;
        }
        let vals: Result<Vec<f64>, _> = line.split(',').map(|v| v.trim().parse::<f64>()).collect();
        let vals = vals
            .map_err(|_| field_err(file, &format!("line {}", ln + 1), "comma-separated numbers"))?;
        if rows == 0 {
            cols = vals.len();
        } else if vals.len() != cols {
            return Err(field_err(
                file,
                &format!("line {}", ln + 1),
                format!("{cols} values like line 1, found {}", vals.len()),
            ));
        }
        h.extend(vals);
        rows += 1;
    }
    Ok((rows, cols, h))
}

/// Grey levels in [0, 1] (image order: row 0 at the top) -> heights with
/// row 0 at the lowest y.
fn map_grey(
    file: &Path,
    scenario: &Path,
    grey: Vec<f64>,
    range: Option<[f64; 2]>,
    rows: usize,
    cols: usize,
) -> Result<Vec<f64>, TerrainError> {
    let [lo, hi] = range.ok_or_else(|| {
        field_err(
            scenario,
            "terrain.height_range",
            format!(
                "[lowest, highest] heights in m for the grey levels of {}",
                file.display()
            ),
        )
    })?;
    if !(lo.is_finite() && hi.is_finite() && hi >= lo) {
        return Err(field_err(
            scenario,
            "terrain.height_range",
            format!("finite [lowest, highest] with lowest <= highest, got [{lo}, {hi}]"),
        ));
    }
    let mut h = Vec::with_capacity(rows * cols);
    for i in (0..rows).rev() {
        h.extend(
            grey[i * cols..(i + 1) * cols]
                .iter()
                .map(|g| lo + g * (hi - lo)),
        );
    }
    Ok(h)
}

fn decode_png(file: &Path, bytes: &[u8]) -> Result<(usize, usize, Vec<f64>), TerrainError> {
    let mut dec = png::Decoder::new(std::io::Cursor::new(bytes));
    dec.set_transformations(png::Transformations::IDENTITY);
    let mut reader = dec
        .read_info()
        .map_err(|e| read_err(file, format!("not a PNG: {e}")))?;
    let info = reader.info();
    let (w, h) = (info.width as usize, info.height as usize);
    if info.color_type != png::ColorType::Grayscale {
        return Err(field_err(
            file,
            "colour type",
            format!("a greyscale PNG, found {:?}", info.color_type),
        ));
    }
    let depth = info.bit_depth;
    crate::budget::check_grid(file, "header", h, w)?;
    let mut buf = vec![0; reader.output_buffer_size().unwrap_or(0)];
    reader
        .next_frame(&mut buf)
        .map_err(|e| read_err(file, format!("corrupt PNG: {e}")))?;
    let grey = match depth {
        png::BitDepth::Sixteen => buf
            .chunks_exact(2)
            .take(w * h)
            .map(|c| u16::from_be_bytes([c[0], c[1]]) as f64 / 65535.0)
            .collect(),
        png::BitDepth::Eight => buf.iter().take(w * h).map(|&b| b as f64 / 255.0).collect(),
        d => {
            return Err(field_err(
                file,
                "bit depth",
                format!("8 or 16 bits, found {d:?}"),
            ));
        }
    };
    Ok((h, w, grey))
}

/// Grey levels 0..=`max` as fractions of `max`; a level above it is an error
/// naming its sample.
fn grey_levels(file: &Path, levels: Vec<u32>, max: usize) -> Result<Vec<f64>, TerrainError> {
    if let Some(k) = levels.iter().position(|&g| g as usize > max) {
        return Err(field_err(
            file,
            &format!("sample {k}"),
            format!(
                "a grey level 0..={max} (the header's maxval), found {}",
                levels[k]
            ),
        ));
    }
    Ok(levels.into_iter().map(|g| g as f64 / max as f64).collect())
}

fn decode_pgm(file: &Path, bytes: &[u8]) -> Result<(usize, usize, Vec<f64>), TerrainError> {
    // Header: magic, width, height, maxval, separated by whitespace; '#' starts a comment.
    let mut pos = 0;
    let mut tokens = Vec::new();
    while tokens.len() < 4 && pos < bytes.len() {
        while pos < bytes.len() && bytes[pos].is_ascii_whitespace() {
            pos += 1;
        }
        if pos < bytes.len() && bytes[pos] == b'#' {
            while pos < bytes.len() && bytes[pos] != b'\n' {
                pos += 1;
            }
            continue;
        }
        let start = pos;
        while pos < bytes.len() && !bytes[pos].is_ascii_whitespace() {
            pos += 1;
        }
        tokens.push(String::from_utf8_lossy(&bytes[start..pos]).to_string());
    }
    if tokens.len() < 4 || (tokens[0] != "P2" && tokens[0] != "P5") {
        return Err(field_err(
            file,
            "header",
            "a PGM header 'P2|P5 width height maxval'",
        ));
    }
    let num = |k: usize, what: &str| {
        tokens[k].parse::<usize>().map_err(|_| {
            field_err(
                file,
                "header",
                format!("an integer {what}, found `{}`", tokens[k]),
            )
        })
    };
    let (w, h, max) = (num(1, "width")?, num(2, "height")?, num(3, "maxval")?);
    if max == 0 || max > 65535 {
        return Err(field_err(file, "maxval", format!("1..=65535, found {max}")));
    }
    crate::budget::check_grid(file, "header", h, w)?;
    let n = w * h;
    let grey: Vec<f64> = if tokens[0] == "P5" {
        let data = &bytes[(pos + 1).min(bytes.len())..];
        let bpp = if max > 255 { 2 } else { 1 };
        if data.len() != n * bpp {
            return Err(field_err(
                file,
                "data",
                format!(
                    "{} bytes of samples ({w} x {h}, {} byte(s) each), found {}{}",
                    n * bpp,
                    bpp,
                    data.len(),
                    if data.len() > n * bpp {
                        " (trailing data)"
                    } else {
                        ""
                    }
                ),
            ));
        }
        let levels: Vec<u32> = if bpp == 2 {
            data.chunks_exact(2)
                .map(|c| u16::from_be_bytes([c[0], c[1]]) as u32)
                .collect()
        } else {
            data.iter().map(|&b| b as u32).collect()
        };
        grey_levels(file, levels, max)?
    } else {
        let text = String::from_utf8_lossy(&bytes[pos..]);
        let levels: Result<Vec<u32>, _> = text
            .split_ascii_whitespace()
            .map(|t| t.parse::<u32>())
            .collect();
        let levels = levels.map_err(|_| {
            field_err(
                file,
                "data",
                "integer grey levels 0..=maxval, whitespace-separated",
            )
        })?;
        let vals = grey_levels(file, levels, max)?;
        if vals.len() != n {
            return Err(field_err(
                file,
                "data",
                format!("{n} samples ({w} x {h}), found {}", vals.len()),
            ));
        }
        vals
    };
    Ok((h, w, grey))
}
