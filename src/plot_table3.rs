//! `table3.png/.svg`: every cell the paper's Table III fills as a row,
//! each tuning's sweep runs as dots at ours / paper, its bundled run as a
//! ring, the band of +-25 % shaded. One run's table is a draw from the
//! scatter of nearby starts; the figure shows where the paper's number lies
//! in that scatter.

use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::plot::{PlotError, colour, font, write_png, write_svg};
use crate::study::table3::{Cell, QUANTITIES, TOLERANCE};

/// Right edge of the ratio axis: larger ratios, and runs that never settle
/// where the paper's robots do, are drawn on it.
pub(crate) const RATIO_MAX: f64 = 3.0;

/// Where a value is drawn against the paper's, on the ratio axis: ours /
/// paper within [0, [`RATIO_MAX`]]; a run that never settles at the right
/// edge (it took "forever"); for the paper's "fails", a run that never
/// settles at 1 (it agrees) and one that settles at 0.
pub(crate) fn plotted_ratio(value: Option<f64>, paper: f64) -> f64 {
    match value {
        _ if paper.is_infinite() => {
            if value.is_none() {
                1.0
            } else {
                0.0
            }
        }
        None => RATIO_MAX,
        Some(v) => (v / paper).clamp(0.0, RATIO_MAX),
    }
}

/// A cell's row label, as "low centre overshoot on".
fn row_name(c: &Cell) -> String {
    let q = QUANTITIES[c.quantity].0.split('_').next().unwrap_or("");
    let slip = if c.slip { "on" } else { "off" };
    format!("{} {} {q} {slip}", c.adhesion, c.role)
}

/// Width of the row-label column, px.
const LABEL_WIDTH: i32 = 250;
/// Width of the key's column right of the plot, px.
const LEGEND_WIDTH: i32 = 170;

fn draw<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    rows: &[&Cell],
    labels: &[&str],
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    root.fill(&WHITE)?;
    let root = root.titled(
        "Table III: ours / paper per cell (dots: sweep runs; ring: bundled run; green: within 25 %)",
        ("sans-serif", 18),
    )?;
    let n = rows.len() as f64;
    let mut chart = ChartBuilder::on(&root)
        .margin(10)
        .margin_left(LABEL_WIDTH)
        .margin_right(LEGEND_WIDTH)
        .x_label_area_size(36)
        .y_label_area_size(0)
        .build_cartesian_2d(0.0..RATIO_MAX, -0.5..n - 0.5)?;
    chart
        .configure_mesh()
        .disable_y_mesh()
        .y_labels(0)
        .x_desc(
            "ours / paper (never settling: right edge; the paper's \"fails\": 1 if ours fails too)",
        )
        .draw()?;
    let band = RGBColor(200, 235, 200);
    chart.draw_series(std::iter::once(Rectangle::new(
        [(1.0 - TOLERANCE, -0.5), (1.0 + TOLERANCE, n - 0.5)],
        band.filled(),
    )))?;
    chart.draw_series(std::iter::once(PathElement::new(
        vec![(1.0, -0.5), (1.0, n - 0.5)],
        BLACK.stroke_width(1),
    )))?;
    // Row k from the top, tuning t a little above or below the row's line.
    let y = |k: usize, t: usize| {
        let spread = 0.36 / labels.len().max(1) as f64;
        (n - 1.0 - k as f64) + spread * (labels.len() as f64 - 1.0) / 2.0 - spread * t as f64
    };
    for t in 0..labels.len() {
        let c = colour(t);
        let dots: Vec<(f64, f64)> = rows
            .iter()
            .enumerate()
            .flat_map(|(k, cell)| {
                let p = cell.paper.unwrap_or(f64::NAN);
                cell.ours[t]
                    .runs
                    .iter()
                    .map(move |v| (plotted_ratio(*v, p), y(k, t)))
            })
            .collect();
        chart.draw_series(
            dots.iter()
                .map(|&p| Circle::new(p, 3, c.mix(0.55).filled())),
        )?;
        chart.draw_series(rows.iter().enumerate().map(|(k, cell)| {
            let p = cell.paper.unwrap_or(f64::NAN);
            Circle::new(
                (plotted_ratio(cell.ours[t].value, p), y(k, t)),
                6,
                c.stroke_width(2),
            )
        }))?;
    }
    let text = ("sans-serif", 14).into_text_style(&root);
    // The key goes in its own column right of the plot, where it cannot
    // hide a run at the right edge.
    let (w, _) = root.dim_in_pixel();
    let x0 = w as i32 - LEGEND_WIDTH + 16;
    for (t, label) in labels.iter().enumerate() {
        let c = colour(t);
        let y0 = 30 + 70 * t as i32;
        root.draw(&Text::new(label.to_string(), (x0, y0), text.clone()))?;
        root.draw(&Circle::new((x0 + 8, y0 + 26), 3, c.mix(0.55).filled()))?;
        root.draw(&Text::new("sweep runs", (x0 + 22, y0 + 19), text.clone()))?;
        root.draw(&Circle::new((x0 + 8, y0 + 48), 6, c.stroke_width(2)))?;
        root.draw(&Text::new("bundled run", (x0 + 22, y0 + 41), text.clone()))?;
    }
    for (k, cell) in rows.iter().enumerate() {
        let (_, py) = chart.backend_coord(&(0.0, n - 1.0 - k as f64));
        // The chart's pixels are the backend's; the text goes on the
        // titled area, whose origin lies below the title.
        let (_, oy) = root.get_base_pixel();
        root.draw(&Text::new(row_name(cell), (10, py - oy - 7), text.clone()))?;
    }
    root.present()
}

/// Write `table3.png` and `table3.svg` into `dir` for the cells the paper
/// fills, each tuning (in `labels` order) in its colour; returns the files.
pub(crate) fn table3_plot(
    cells: &[Cell],
    labels: &[&str],
    dir: &Path,
) -> Result<Vec<PathBuf>, PlotError> {
    font();
    let rows: Vec<&Cell> = cells.iter().filter(|c| c.paper.is_some()).collect();
    let size = (1250, 120 + 34 * rows.len() as u32);
    let png = dir.join("table3.png");
    write_png(&png, size, |r| {
        draw(r, &rows, labels).map_err(|e| e.to_string())
    })?;
    let svg = dir.join("table3.svg");
    write_svg(&svg, size, |r| {
        draw(r, &rows, labels).map_err(|e| e.to_string())
    })?;
    Ok(vec![png, svg])
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::study::table3::Ours;

    #[test]
    fn a_value_lands_at_its_ratio_and_never_settling_at_an_edge() {
        assert_eq!(plotted_ratio(Some(16.0), 32.0), 0.5);
        assert_eq!(plotted_ratio(Some(1000.0), 32.0), RATIO_MAX);
        // Never settling, where the paper's robots settle: as late as drawn.
        assert_eq!(plotted_ratio(None, 32.0), RATIO_MAX);
        // The paper's "fails": failing too agrees, settling does not.
        assert_eq!(plotted_ratio(None, f64::INFINITY), 1.0);
        assert_eq!(plotted_ratio(Some(20.0), f64::INFINITY), 0.0);
    }

    fn cell(paper: Option<f64>, value: Option<f64>, runs: Vec<Option<f64>>) -> Cell {
        Cell {
            adhesion: "low",
            role: "centre",
            quantity: 0,
            slip: true,
            paper,
            ours: vec![Ours {
                value,
                sweep: None,
                runs,
            }],
        }
    }

    #[test]
    fn a_table_without_sweep_runs_or_without_paper_cells_still_draws() {
        // `table3 --runs 0` gives bundled runs only (rings, no dots); a
        // table whose cells the paper leaves empty has no rows at all.
        // Neither may fail or panic, and each writes both files, the PNG
        // as tall as its rows (120 px plus 34 a row).
        let dir = std::env::temp_dir().join(format!("terrasim_plot_table3_{}", std::process::id()));
        for (name, cells, rows) in [
            (
                "rings",
                vec![
                    cell(Some(18.0), Some(20.0), vec![]),
                    cell(Some(f64::INFINITY), None, vec![]),
                    cell(None, Some(3.0), vec![]),
                ],
                2,
            ),
            ("empty", vec![cell(None, Some(3.0), vec![Some(1.0)])], 0),
        ] {
            let d = dir.join(name);
            std::fs::create_dir_all(&d).unwrap();
            let files = table3_plot(&cells, &["paper-faithful"], &d).unwrap();
            assert_eq!(files.len(), 2, "{name}");
            let png = std::fs::read(&files[0]).unwrap();
            // PNG: the IHDR's height, big-endian at bytes 20-23.
            let height = u32::from_be_bytes(png[20..24].try_into().unwrap());
            assert_eq!(height, 120 + 34 * rows, "{name}");
            assert!(std::fs::metadata(&files[1]).unwrap().len() > 0, "{name}");
        }
        std::fs::remove_dir_all(&dir).ok();
    }
}
