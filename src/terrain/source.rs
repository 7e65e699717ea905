//! Where a height grid comes from: generated (flat, plane, bumps, fractal,
//! step) or loaded from a file (raw little-endian f32, 16/8-bit PNG, PGM,
//! CSV, GeoTIFF).

use std::path::{Path, PathBuf};

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::Deserialize;

use super::HeightGrid;
use super::error::{TerrainError, field_err};
use super::load::HeightFormat;

/// Description of a terrain's height grid, as written in a scenario's `[terrain]` table.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(remote = "Self", rename_all = "snake_case", deny_unknown_fields)]
pub enum HeightSource {
    /// Level ground at z = 0.
    Flat {
        /// Extent [x, y], m.
        size: [f64; 2],
    },
    /// An inclined plane z = gx x + gy y.
    Plane {
        /// Extent [x, y], m.
        size: [f64; 2],
        /// Grade [dz/dx, dz/dy] (-).
        grade: [f64; 2],
    },
    /// Sinusoidal bumps z = a/2 (sin(2 pi x / lx) sin(2 pi y / ly) + 1).
    Bumps {
        /// Extent [x, y], m.
        size: [f64; 2],
        /// Samples per side.
        resolution: usize,
        /// Peak-to-trough height, m.
        amplitude: f64,
        /// Wavelengths [lx, ly], m.
        wavelength: [f64; 2],
    },
    /// Seeded fractal (fBm value) noise, rescaled to [0, amplitude].
    Fractal {
        /// Extent [x, y], m.
        size: [f64; 2],
        /// Samples per side.
        resolution: usize,
        /// Peak-to-trough height over the whole grid, m.
        amplitude: f64,
        /// Wavelength of the coarsest octave, m.
        wavelength: f64,
        /// Number of octaves (each half the wavelength and amplitude).
        octaves: u32,
        /// Noise seed.
        seed: u64,
    },
    /// Flat ground with a step up of `height` along x >= `x`.
    Step {
        /// Extent [x, y], m.
        size: [f64; 2],
        /// Samples per side.
        resolution: usize,
        /// x of the step, m.
        x: f64,
        /// Step height, m.
        height: f64,
    },
    /// Level up to `x`, then a ramp whose grade grows linearly with distance:
    /// z = rate (x' - x)^2 / 2 for x' > x, so the grade at x' is rate (x' - x).
    Ramp {
        /// Extent [x, y], m.
        size: [f64; 2],
        /// Samples per side.
        resolution: usize,
        /// Foot of the ramp, m.
        x: f64,
        /// Grade increase per metre, 1/m.
        rate: f64,
    },
    /// A heightmap file.
    File {
        /// Path, relative to the scenario file.
        path: PathBuf,
        /// File format.
        format: HeightFormat,
        /// Extent [x, y], m.
        size: [f64; 2],
        /// Grid dimensions [rows, cols] (required for `raw_f32`, checked for the others).
        #[serde(default)]
        shape: Option<[usize; 2]>,
        /// Heights [lowest, highest] the grey range maps to (PNG, PGM), m.
        #[serde(default)]
        height_range: Option<[f64; 2]>,
    },
    /// A GeoTIFF DEM (one band of heights in metres: 32/64-bit float or
    /// 16/32-bit integer samples), placed where its georeferencing says, in
    /// the map's coordinates (x easting, y northing, m).
    Geotiff {
        /// Path, relative to the scenario file.
        path: PathBuf,
        /// The part to use, [x_min, y_min, x_max, y_max] in map
        /// coordinates, m (default: the whole file). Nodata samples inside it
        /// are refused.
        #[serde(default)]
        window: Option<[f64; 4]>,
    },
}

crate::input::deserialize_by_tag!(HeightSource, "kind");

fn check_size(size: [f64; 2], file: &Path) -> Result<(), TerrainError> {
    if size.iter().all(|s| s.is_finite() && *s > 0.0) {
        Ok(())
    } else {
        Err(field_err(
            file,
            "terrain.size",
            format!("two positive, finite extents in m, got {size:?}"),
        ))
    }
}

/// `resolution` counts the grid's samples along each side (the grid has
/// resolution^2 samples, spaced size / (resolution - 1)).
fn check_resolution(n: usize, file: &Path) -> Result<(), TerrainError> {
    if (2..=8193).contains(&n) {
        Ok(crate::budget::check_grid(file, "terrain.resolution", n, n)?)
    } else {
        Err(field_err(
            file,
            "terrain.resolution",
            format!("2..=8193 samples per side, got {n}"),
        ))
    }
}

fn check_finite(name: &str, v: f64, file: &Path) -> Result<(), TerrainError> {
    if v.is_finite() {
        Ok(())
    } else {
        Err(field_err(file, name, format!("a finite number, got {v}")))
    }
}

fn sample(size: [f64; 2], n: usize, f: impl Fn(f64, f64) -> f64) -> HeightGrid {
    let mut h = Vec::with_capacity(n * n);
    for i in 0..n {
        for j in 0..n {
            let x = -size[0] / 2.0 + size[0] * j as f64 / (n - 1) as f64;
            let y = -size[1] / 2.0 + size[1] * i as f64 / (n - 1) as f64;
            h.push(f(x, y));
        }
    }
    HeightGrid::centred(n, n, size[0], size[1], h)
}

/// Smooth value noise on an integer lattice, one octave.
fn value_noise(
    rng: &mut ChaCha8Rng,
    size: [f64; 2],
    wavelength: f64,
) -> impl Fn(f64, f64) -> f64 + use<> {
    let nx = (size[0] / wavelength).ceil() as usize + 2;
    let ny = (size[1] / wavelength).ceil() as usize + 2;
    let lattice: Vec<f64> = (0..nx * ny).map(|_| rng.random::<f64>()).collect();
    let (x0, y0) = (-size[0] / 2.0, -size[1] / 2.0);
    move |x: f64, y: f64| {
        let fx = (x - x0) / wavelength;
        let fy = (y - y0) / wavelength;
        let (j, i) = (fx.floor() as usize, fy.floor() as usize);
        let s = |t: f64| t * t * (3.0 - 2.0 * t);
        let (tx, ty) = (s(fx - j as f64), s(fy - i as f64));
        let v = |i: usize, j: usize| lattice[i.min(ny - 1) * nx + j.min(nx - 1)];
        let a = v(i, j) + (v(i, j + 1) - v(i, j)) * tx;
        let b = v(i + 1, j) + (v(i + 1, j + 1) - v(i + 1, j)) * tx;
        a + (b - a) * ty
    }
}

fn rescale(grid: &mut HeightGrid, amplitude: f64) {
    let (lo, hi) = grid.range();
    let k = if hi > lo { amplitude / (hi - lo) } else { 0.0 };
    for h in &mut grid.heights {
        *h = (*h - lo) * k;
    }
}

impl HeightSource {
    /// Build the grid. `base` is the file the source was written in (relative
    /// paths resolve against its folder; errors name it).
    pub fn build(&self, base: &Path) -> Result<HeightGrid, TerrainError> {
        match self {
            Self::Flat { size } => {
                check_size(*size, base)?;
                Ok(sample(*size, 2, |_, _| 0.0))
            }
            Self::Plane { size, grade } => {
                check_size(*size, base)?;
                check_finite("terrain.grade[0]", grade[0], base)?;
                check_finite("terrain.grade[1]", grade[1], base)?;
                let g = *grade;
                Ok(sample(*size, 2, move |x, y| g[0] * x + g[1] * y))
            }
            Self::Bumps {
                size,
                resolution,
                amplitude,
                wavelength,
            } => {
                check_size(*size, base)?;
                check_resolution(*resolution, base)?;
                check_finite("terrain.amplitude", *amplitude, base)?;
                if !wavelength.iter().all(|w| w.is_finite() && *w > 0.0) {
                    return Err(field_err(
                        base,
                        "terrain.wavelength",
                        format!("two positive wavelengths in m, got {wavelength:?}"),
                    ));
                }
                let (a, l) = (*amplitude, *wavelength);
                let tau = std::f64::consts::TAU;
                Ok(sample(*size, *resolution, move |x, y| {
                    0.5 * a * ((tau * x / l[0]).sin() * (tau * y / l[1]).sin() + 1.0)
                }))
            }
            Self::Fractal {
                size,
                resolution,
                amplitude,
                wavelength,
                octaves,
                seed,
            } => fractal(
                *size,
                *resolution,
                *amplitude,
                *wavelength,
                *octaves,
                *seed,
                base,
            ),
            Self::Step {
                size,
                resolution,
                x,
                height,
            } => {
                check_size(*size, base)?;
                check_resolution(*resolution, base)?;
                check_finite("terrain.x", *x, base)?;
                check_finite("terrain.height", *height, base)?;
                let (xs, hs) = (*x, *height);
                Ok(sample(
                    *size,
                    *resolution,
                    move |px, _| {
                        if px >= xs { hs } else { 0.0 }
                    },
                ))
            }
            Self::Ramp {
                size,
                resolution,
                x,
                rate,
            } => {
                check_size(*size, base)?;
                check_resolution(*resolution, base)?;
                check_finite("terrain.x", *x, base)?;
                check_finite("terrain.rate", *rate, base)?;
                let (x0, k) = (*x, *rate);
                Ok(sample(*size, *resolution, move |px, _| {
                    let d = (px - x0).max(0.0);
                    0.5 * k * d * d
                }))
            }
            Self::File {
                path,
                format,
                size,
                shape,
                height_range,
            } => {
                check_size(*size, base)?;
                let file = base.parent().unwrap_or(Path::new(".")).join(path);
                super::load::load(&file, *format, *size, *shape, *height_range, base)
            }
            Self::Geotiff { path, window } => {
                if let Some(w) = window
                    && !(w.iter().all(|v| v.is_finite()) && w[0] < w[2] && w[1] < w[3])
                {
                    return Err(field_err(
                        base,
                        "terrain.window",
                        format!("[x_min, y_min, x_max, y_max] in m with min < max, got {w:?}"),
                    ));
                }
                let file = base.parent().unwrap_or(Path::new(".")).join(path);
                super::geotiff::load(&file, *window, base)
            }
        }
    }

    /// Whether the source places itself (a GeoTIFF's georeferencing), so
    /// that `terrain.origin` has no say.
    pub fn georeferenced(&self) -> bool {
        matches!(self, Self::Geotiff { .. })
    }
}

/// A fractal (value-noise) grid: `octaves` octaves from `wavelength` (m),
/// each half the last's wavelength and amplitude, seeded `seed`, rescaled
/// to `amplitude` (m) peak to peak; `resolution` samples per side.
fn fractal(
    size: [f64; 2],
    resolution: usize,
    amplitude: f64,
    wavelength: f64,
    octaves: u32,
    seed: u64,
    base: &Path,
) -> Result<HeightGrid, TerrainError> {
    check_size(size, base)?;
    check_resolution(resolution, base)?;
    check_finite("terrain.amplitude", amplitude, base)?;
    if !(wavelength.is_finite() && wavelength > 0.0) {
        return Err(field_err(
            base,
            "terrain.wavelength",
            format!("a positive wavelength in m, got {wavelength}"),
        ));
    }
    if !(1..=12).contains(&octaves) {
        return Err(field_err(
            base,
            "terrain.octaves",
            format!("1..=12, got {octaves}"),
        ));
    }
    // Each octave's value-noise lattice: (size / w + 2)^2 values,
    // 4x the last; an octave far below the grid spacing is what
    // asks for gigabytes.
    let lattice: f64 = (0..octaves)
        .map(|k| {
            let w = wavelength / 2f64.powi(k as i32);
            ((size[0] / w).ceil() + 2.0) * ((size[1] / w).ceil() + 2.0)
        })
        .sum();
    crate::budget::check(
        base,
        "terrain.octaves",
        &format!("the value-noise lattices of {octaves} octaves from a {wavelength} m wavelength"),
        (lattice < 1.8e19).then_some(lattice as u64),
        8,
    )?;
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut layers = Vec::new();
    for k in 0..octaves {
        let w = wavelength / 2f64.powi(k as i32);
        layers.push((0.5f64.powi(k as i32), value_noise(&mut rng, size, w)));
    }
    let mut g = sample(size, resolution, |x, y| {
        layers.iter().map(|(a, f)| a * f(x, y)).sum()
    });
    rescale(&mut g, amplitude);
    Ok(g)
}
