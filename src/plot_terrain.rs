//! `terrain.png`: a top view of a run's ground, its height beside its
//! surfaces, with every robot's path, so a user sees where the bumps and
//! the sand are before reading any trace.

use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::metrics::History;
use crate::plot::{PlotError, colour, write_png};
use crate::terrain::Terrain;

/// Cells per side of the drawn grid at most (a finer grid is sampled).
pub(crate) const CELLS: usize = 120;

/// A surface's colour: the scene's palette, in 8 bits.
fn surface_colour(k: usize) -> RGBColor {
    use crate::record::SURFACE_PALETTE as P;
    let [r, g, b] = P[k % P.len()].map(|c| (c * 255.0).round() as u8);
    RGBColor(r, g, b)
}

/// Grey (low) to white (high), for a height `f` in 0..1 of the range.
fn shade(f: f64) -> RGBColor {
    let v = (40.0 + 215.0 * f.clamp(0.0, 1.0)) as u8;
    RGBColor(v, v, v)
}

/// The grid's extent (x0, x1, y0, y1), m.
fn extent(g: &crate::terrain::HeightGrid) -> (f64, f64, f64, f64) {
    (
        g.x0,
        g.x0 + (g.cols.max(2) - 1) as f64 * g.dx,
        g.y0,
        g.y0 + (g.rows.max(2) - 1) as f64 * g.dy,
    )
}

/// Centres of the drawn cells, row by row from y0.
fn cell_centres(g: &crate::terrain::HeightGrid) -> impl Iterator<Item = (f64, f64)> {
    let (x0, x1, y0, y1) = extent(g);
    let (cx, cy) = ((x1 - x0) / CELLS as f64, (y1 - y0) / CELLS as f64);
    (0..CELLS).flat_map(move |j| {
        (0..CELLS).map(move |i| (x0 + (i as f64 + 0.5) * cx, y0 + (j as f64 + 0.5) * cy))
    })
}

fn panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    t: &Terrain,
    h: &History,
    caption: &str,
    fill: &dyn Fn(f64, f64) -> RGBColor,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let (x0, x1, y0, y1) = extent(&t.grid);
    let mut chart = ChartBuilder::on(area)
        .caption(caption, ("sans-serif", 18))
        .margin(10)
        .x_label_area_size(34)
        .y_label_area_size(50)
        .build_cartesian_2d(x0..x1, y0..y1)?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc("x (m)")
        .y_desc("y (m)")
        .draw()?;
    let (hx, hy) = (
        0.5 * (x1 - x0) / CELLS as f64,
        0.5 * (y1 - y0) / CELLS as f64,
    );
    chart.draw_series(
        cell_centres(&t.grid).map(|(x, y)| {
            Rectangle::new([(x - hx, y - hy), (x + hx, y + hy)], fill(x, y).filled())
        }),
    )?;
    for (k, r) in h.robots.iter().enumerate() {
        let c = colour(k);
        chart.draw_series(LineSeries::new(
            r.x.iter().copied().zip(r.y.iter().copied()),
            c.stroke_width(1),
        ))?;
        if let (Some(&x), Some(&y)) = (r.x.first(), r.y.first()) {
            chart.draw_series(std::iter::once(Circle::new((x, y), 3, c.filled())))?;
        }
    }
    Ok(())
}

/// Write `terrain.png` into `dir`: height on the left (grey low, white
/// high, the range in the caption), surfaces on the right (a colour each,
/// named in the caption), robot paths from their start dots on both.
pub(crate) fn terrain_plot(
    t: &Terrain,
    h: &History,
    title: &str,
    dir: &Path,
) -> Result<Vec<PathBuf>, PlotError> {
    crate::plot::font();
    let g = &t.grid;
    let (lo, hi) = cell_centres(g)
        .map(|(x, y)| g.height(x, y))
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), z| {
            (a.min(z), b.max(z))
        });
    // Flat ground: one mid grey rather than black.
    let flat = hi - lo < 1e-9;
    let span = (hi - lo).max(1e-9);
    let names: Vec<String> = t
        .surfaces
        .names
        .iter()
        .enumerate()
        .map(|(k, n)| {
            format!(
                "{n}: {}",
                ["grey", "blue", "brown", "sand", "green", "white"][k % 6]
            )
        })
        .collect();
    let path = dir.join("terrain.png");
    write_png(&path, (1400, 700), |root| {
        let r = || -> Result<(), DrawingAreaErrorKind<_>> {
            root.fill(&WHITE)?;
            let root = root.titled(&format!("{title}: terrain (top view)"), ("sans-serif", 22))?;
            let (a, b) = root.split_horizontally(700);
            panel(
                &a,
                t,
                h,
                &format!("height {lo:.2} .. {hi:.2} m (grey low, white high)"),
                &|x, y| {
                    shade(if flat {
                        0.5
                    } else {
                        (g.height(x, y) - lo) / span
                    })
                },
            )?;
            panel(
                &b,
                t,
                h,
                &format!("surfaces: {}", names.join(", ")),
                &|x, y| surface_colour(t.surfaces.surface_at(x, y) as usize),
            )?;
            root.present()
        };
        r().map_err(|e| e.to_string())
    })?;
    Ok(vec![path])
}
