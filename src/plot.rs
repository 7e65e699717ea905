//! PNG and SVG figures of a run: X-Y trajectories and time histories.
//! Text uses the DejaVu Sans font shipped in `assets/` (no system fonts needed).

use std::path::{Path, PathBuf};
use std::sync::Once;

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::record::History;

/// A figure that could not be written.
#[derive(Debug, thiserror::Error)]
#[error("{file}: cannot write plot: {message}")]
pub struct PlotError {
    /// Output file.
    pub file: PathBuf,
    /// What failed.
    pub message: String,
}

static FONT: Once = Once::new();

fn font() {
    FONT.call_once(|| {
        let _ = plotters::style::register_font(
            "sans-serif",
            FontStyle::Normal,
            include_bytes!("../assets/DejaVuSans.ttf"),
        );
    });
}

const PALETTE: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
];

fn colour(k: usize) -> RGBColor {
    PALETTE[k % PALETTE.len()]
}

fn bounds<'a>(series: impl Iterator<Item = &'a f64>) -> (f64, f64) {
    let (lo, hi) = series.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
        (a.min(v), b.max(v))
    });
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    let pad = ((hi - lo) * 0.05).max(1e-3);
    (lo - pad, hi + pad)
}

type DrawResult<DB> = Result<(), DrawingAreaErrorKind<<DB as DrawingBackend>::ErrorType>>;

fn trajectories<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    h: &History,
    title: &str,
) -> DrawResult<DB> {
    root.fill(&WHITE)?;
    let (x0, x1) = bounds(h.robots.iter().flat_map(|r| r.x.iter()));
    let (y0, y1) = bounds(h.robots.iter().flat_map(|r| r.y.iter()));
    // Equal axis scales: widen the shorter span.
    let (w, hgt) = root.dim_in_pixel();
    let aspect = w as f64 / hgt as f64;
    let (cx, cy) = ((x0 + x1) / 2.0, (y0 + y1) / 2.0);
    let span = (x1 - x0).max((y1 - y0) * aspect);
    let (x0, x1, y0, y1) = (
        cx - span / 2.0,
        cx + span / 2.0,
        cy - span / aspect / 2.0,
        cy + span / aspect / 2.0,
    );
    let mut chart = ChartBuilder::on(root)
        .caption(format!("{title}: trajectories"), ("sans-serif", 22))
        .margin(12)
        .x_label_area_size(36)
        .y_label_area_size(50)
        .build_cartesian_2d(x0..x1, y0..y1)?;
    chart
        .configure_mesh()
        .x_desc("x (m)")
        .y_desc("y (m)")
        .draw()?;
    for (k, r) in h.robots.iter().enumerate() {
        let c = colour(k);
        chart
            .draw_series(LineSeries::new(
                r.x.iter().copied().zip(r.y.iter().copied()),
                c.stroke_width(2),
            ))?
            .label(r.name.clone())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], c.stroke_width(2)));
        if let (Some(&x), Some(&y)) = (r.x.last(), r.y.last()) {
            chart.draw_series(std::iter::once(Circle::new((x, y), 4, c.filled())))?;
        }
    }
    if h.robots.len() <= 12 {
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .draw()?;
    }
    root.present()
}

fn time_histories<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    h: &History,
    title: &str,
) -> DrawResult<DB> {
    root.fill(&WHITE)?;
    let root = root.titled(&format!("{title}: time histories"), ("sans-serif", 22))?;
    let panels = root.split_evenly((4, 1));
    let many = h.robots.len() > 1;
    let per_robot =
        |f: &dyn Fn(&crate::record::RobotHistory) -> Vec<f64>| -> Vec<(String, Vec<f64>)> {
            h.robots.iter().map(|r| (r.name.clone(), f(r))).collect()
        };
    let speed = per_robot(&|r| r.speed.clone());
    let yaw = per_robot(&|r| r.yaw_rate.clone());
    let pivot = per_robot(&|r| r.pivot.iter().map(|a| a.to_degrees()).collect());
    // Per-wheel slip of the first robot (all robots would be unreadable).
    let slip: Vec<(String, Vec<f64>)> = h
        .robots
        .first()
        .map(|r| {
            r.wheels
                .iter()
                .map(|w| {
                    (
                        if many {
                            format!("{} {}", r.name, w.name)
                        } else {
                            w.name.clone()
                        },
                        w.slip.clone(),
                    )
                })
                .collect()
        })
        .unwrap_or_default();
    let curves = |v: &[(String, Vec<f64>)]| -> Vec<Curve> {
        v.iter()
            .map(|(n, s)| {
                (
                    n.clone(),
                    h.t.iter().copied().zip(s.iter().copied()).collect(),
                )
            })
            .collect()
    };
    curve_panel(&panels[0], "", "", "speed (m/s)", &curves(&speed))?;
    curve_panel(&panels[1], "", "", "yaw rate (rad/s)", &curves(&yaw))?;
    curve_panel(&panels[2], "", "", "pivot (deg)", &curves(&pivot))?;
    curve_panel(&panels[3], "", "t (s)", "wheel slip (-)", &curves(&slip))?;
    root.present()
}

fn write_png(
    path: &Path,
    size: (u32, u32),
    draw: impl Fn(&DrawingArea<BitMapBackend, Shift>) -> Result<(), String>,
) -> Result<(), PlotError> {
    let err = |m: String| PlotError {
        file: path.to_path_buf(),
        message: m,
    };
    let mut buf = vec![255u8; (size.0 * size.1 * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut buf, size).into_drawing_area();
        draw(&root).map_err(err)?;
    }
    let f = std::fs::File::create(path).map_err(|e| err(e.to_string()))?;
    let mut enc = png::Encoder::new(std::io::BufWriter::new(f), size.0, size.1);
    enc.set_color(png::ColorType::Rgb);
    enc.set_depth(png::BitDepth::Eight);
    enc.write_header()
        .and_then(|mut w| w.write_image_data(&buf))
        .map_err(|e| err(e.to_string()))
}

fn write_svg(
    path: &Path,
    size: (u32, u32),
    draw: impl Fn(&DrawingArea<SVGBackend, Shift>) -> Result<(), String>,
) -> Result<(), PlotError> {
    let root = SVGBackend::new(path, size).into_drawing_area();
    draw(&root).map_err(|m| PlotError {
        file: path.to_path_buf(),
        message: m,
    })
}

/// Draw one figure into `DIR/STEM.png` and `DIR/STEM.svg` (the drawing code
/// is generic over the backend, so it is written once and expanded twice).
macro_rules! png_and_svg {
    ($dir:expr, $stem:expr, $size:expr, $out:expr, |$r:ident| $body:expr) => {{
        let p = $dir.join(format!("{}.png", $stem));
        write_png(&p, $size, |$r| $body.map_err(|e| e.to_string()))?;
        $out.push(p);
        let p = $dir.join(format!("{}.svg", $stem));
        write_svg(&p, $size, |$r| $body.map_err(|e| e.to_string()))?;
        $out.push(p);
    }};
}

/// Write `trajectory.{png,svg}` and `timeseries.{png,svg}` into `dir`; returns the files written.
pub fn run_plots(h: &History, title: &str, dir: &Path) -> Result<Vec<PathBuf>, PlotError> {
    font();
    let mut out = Vec::new();
    png_and_svg!(dir, "trajectory", (900, 800), out, |r| trajectories(
        r, h, title
    ));
    png_and_svg!(dir, "timeseries", (1000, 1100), out, |r| time_histories(
        r, h, title
    ));
    Ok(out)
}

/// One curve: name and (x, y) points.
pub type Curve = (String, Vec<(f64, f64)>);

fn curve_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    title: &str,
    x_desc: &str,
    y_desc: &str,
    curves: &[Curve],
) -> DrawResult<DB> {
    let (x0, x1) = bounds(curves.iter().flat_map(|c| c.1.iter().map(|p| &p.0)));
    let (y0, y1) = bounds(curves.iter().flat_map(|c| c.1.iter().map(|p| &p.1)));
    let mut builder = ChartBuilder::on(area);
    if !title.is_empty() {
        builder.caption(title, ("sans-serif", 18));
    }
    let mut chart = builder
        .margin(10)
        .x_label_area_size(34)
        .y_label_area_size(56)
        .build_cartesian_2d(x0..x1, y0..y1)?;
    chart
        .configure_mesh()
        .x_desc(x_desc)
        .y_desc(y_desc)
        .draw()?;
    for (k, (name, pts)) in curves.iter().enumerate() {
        let c = colour(k);
        chart
            .draw_series(LineSeries::new(pts.iter().copied(), c.stroke_width(2)))?
            .label(name.clone())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], c.stroke_width(2)));
    }
    // A legend for more than a handful of curves only hides the plot.
    if curves.len() <= 8 {
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .draw()?;
    }
    Ok(())
}

/// A figure of several curve panels side by side or stacked: (title, x label, y label, curves).
pub type Panels = [(String, String, String, Vec<Curve>)];

fn curve_figure<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
    panels: &Panels,
) -> DrawResult<DB> {
    root.fill(&WHITE)?;
    let root = root.titled(title, ("sans-serif", 22))?;
    let cols = if panels.len() > 1 { 2 } else { 1 };
    let rows = panels.len().div_ceil(cols);
    let areas = root.split_evenly((rows, cols));
    for (a, (t, xd, yd, c)) in areas.iter().zip(panels) {
        curve_panel(a, t, xd, yd, c)?;
    }
    root.present()
}

/// Write a curve figure as `STEM.png` and `STEM.svg` in `dir`.
pub fn curve_plots(
    dir: &Path,
    stem: &str,
    title: &str,
    panels: &Panels,
) -> Result<Vec<PathBuf>, PlotError> {
    font();
    let rows = panels.len().div_ceil(2).max(1) as u32;
    let mut out = Vec::new();
    png_and_svg!(dir, stem, (1200, 480 * rows), out, |r| curve_figure(
        r, title, panels
    ));
    Ok(out)
}
