//! PNG and SVG figures of a run: X-Y trajectories and time histories.
//! Text uses the DejaVu Sans font shipped in `assets/` (no system fonts needed).

use std::path::{Path, PathBuf};
use std::sync::Once;

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::metrics::History;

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

pub(crate) fn font() {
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

pub(crate) fn colour(k: usize) -> RGBColor {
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

/// What a trajectory plot draws besides the robots' paths: circles (centre,
/// radius, palette index or `None` for grey) and polylines (leader paths).
#[derive(Clone, Debug, Default)]
struct Overlay {
    circles: Vec<([f64; 2], f64, Option<usize>)>,
    paths: Vec<Vec<(f64, f64)>>,
    /// Obstacle outlines (closed polylines), drawn grey and thick.
    outlines: Vec<Vec<(f64, f64)>>,
}

/// A closed 96-segment polyline round a circle (first point repeated).
fn ring(c: [f64; 2], radius: f64) -> impl Iterator<Item = (f64, f64)> {
    (0..=96).map(move |i| {
        let a = std::f64::consts::TAU * i as f64 / 96.0;
        (c[0] + radius * a.cos(), c[1] + radius * a.sin())
    })
}

fn trajectories<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    h: &History,
    caption: &str,
    overlay: &Overlay,
) -> DrawResult<DB> {
    root.fill(&WHITE)?;
    let cx: Vec<f64> = overlay
        .circles
        .iter()
        .flat_map(|c| [c.0[0] - c.1, c.0[0] + c.1])
        .collect();
    let cy: Vec<f64> = overlay
        .circles
        .iter()
        .flat_map(|c| [c.0[1] - c.1, c.0[1] + c.1])
        .collect();
    let (x0, x1) = bounds(h.robots.iter().flat_map(|r| r.x.iter()).chain(&cx));
    let (y0, y1) = bounds(h.robots.iter().flat_map(|r| r.y.iter()).chain(&cy));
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
        .caption(caption, ("sans-serif", 22))
        .margin(12)
        .x_label_area_size(36)
        .y_label_area_size(50)
        .build_cartesian_2d(x0..x1, y0..y1)?;
    chart
        .configure_mesh()
        .x_desc("x (m)")
        .y_desc("y (m)")
        .draw()?;
    for &(c, radius, k) in &overlay.circles {
        let style = k.map_or(RGBColor(110, 110, 110), colour);
        chart.draw_series(LineSeries::new(ring(c, radius), style.stroke_width(1)))?;
    }
    for o in &overlay.outlines {
        chart.draw_series(LineSeries::new(
            o.iter().copied(),
            RGBColor(90, 90, 90).stroke_width(3),
        ))?;
    }
    for p in &overlay.paths {
        chart.draw_series(LineSeries::new(p.iter().copied(), BLACK.stroke_width(1)))?;
        chart.draw_series(p.iter().map(|&q| Cross::new(q, 6, BLACK.stroke_width(2))))?;
    }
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
            // The runs start on the left and end round the leader on the
            // right: the upper left is the emptiest corner.
            .position(SeriesLabelPosition::UpperLeft)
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
    let many = h.robots.len() > 1;
    let per_robot =
        |f: &dyn Fn(&crate::metrics::RobotHistory) -> Vec<f64>| -> Vec<(String, Vec<f64>)> {
            h.robots.iter().map(|r| (r.name.clone(), f(r))).collect()
        };
    let speed = per_robot(&|r| r.speed.clone());
    let yaw = per_robot(&|r| r.yaw_rate.clone());
    let pivot = per_robot(&|r| r.pivot.iter().map(|a| a.to_degrees()).collect());
    // One robot: each of its wheels. Several (a team, the variants of a
    // comparison): each robot's first wheel, the same link in every
    // variant; all their wheels would be unreadable.
    let slip: Vec<(String, Vec<f64>)> = if many {
        h.robots
            .iter()
            .filter_map(|r| {
                let w = r.wheels.first()?;
                Some((format!("{} {}", r.name, w.name), w.slip.clone()))
            })
            .collect()
    } else {
        h.robots
            .iter()
            .flat_map(|r| r.wheels.iter().map(|w| (w.name.clone(), w.slip.clone())))
            .collect()
    };
    let curves = |v: &[(String, Vec<f64>)]| -> Vec<Curve> {
        v.iter()
            .map(|(n, s)| Curve::new(n, h.t.iter().copied().zip(s.iter().copied()).collect()))
            .collect()
    };
    // 2WD robots have no pivot: no panel for it when none has one.
    let pivot: Vec<_> = pivot
        .into_iter()
        .zip(&h.robots)
        .filter(|(_, r)| r.has_pivot)
        .map(|(p, _)| p)
        .collect();
    let panels = root.split_evenly((if pivot.is_empty() { 3 } else { 4 }, 1));
    curve_panel(&panels[0], "", "", "speed (m/s)", &curves(&speed))?;
    curve_panel(&panels[1], "", "", "yaw rate (rad/s)", &curves(&yaw))?;
    if !pivot.is_empty() {
        curve_panel(&panels[2], "", "", "pivot (deg)", &curves(&pivot))?;
    }
    let last = panels.last().expect("three panels at least");
    curve_panel(last, "", "t (s)", "wheel slip (-)", &curves(&slip))?;
    root.present()
}

pub(crate) fn write_png(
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

pub(crate) fn write_svg(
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
pub(crate) fn run_plots(h: &History, title: &str, dir: &Path) -> Result<Vec<PathBuf>, PlotError> {
    run_plots_named(h, title, dir, "")
}

/// [`run_plots`] with `prefix` in front of the file stems.
pub(crate) fn run_plots_named(
    h: &History,
    title: &str,
    dir: &Path,
    prefix: &str,
) -> Result<Vec<PathBuf>, PlotError> {
    font();
    let mut out = Vec::new();
    let none = Overlay::default();
    png_and_svg!(dir, format!("{prefix}trajectory"), (900, 800), out, |r| {
        trajectories(r, h, &format!("{title}: trajectories"), &none)
    });
    png_and_svg!(dir, format!("{prefix}timeseries"), (1000, 1100), out, |r| {
        time_histories(r, h, title)
    });
    Ok(out)
}

/// The look of the paper's Figs 9/10 and 4/5 for a formation run:
/// `formation.{png,svg}` (X-Y paths, each leader's path and its well circle
/// h0 at the end, each robot's final repulsion circle of radius d0 / 2, so
/// neighbours at rest distance just touch) and `formation_time.{png,svg}`
/// (distance to the leader with the h0 +- band lines, and speed, vs time).
/// Obstacle footprints are drawn as grey outlines.
pub(crate) fn formation_plots(
    h: &History,
    f: &crate::scenario::FormationSpec,
    m: &crate::metrics::FormationMetrics,
    obstacles: &[crate::control::ObstacleShape],
    title: &str,
    dir: &Path,
) -> Result<Vec<PathBuf>, PlotError> {
    use crate::control::ObstacleShape;
    font();
    let t_end = h.t.last().copied().unwrap_or(0.0);
    let mut overlay = Overlay::default();
    for o in obstacles {
        let mut line: Vec<(f64, f64)> = match o {
            ObstacleShape::Circle { centre, radius } => ring(*centre, *radius).collect(),
            ObstacleShape::Polygon { points } => points.iter().map(|v| (v[0], v[1])).collect(),
            ObstacleShape::Rect { min, max } => {
                vec![
                    (min[0], min[1]),
                    (max[0], min[1]),
                    (max[0], max[1]),
                    (min[0], max[1]),
                ]
            }
        };
        if let Some(&first) = line.first() {
            line.push(first);
        }
        overlay.outlines.push(line);
    }
    for l in f.leaders() {
        overlay
            .circles
            .push((l.position(t_end), f.leader_well.rest, None));
        overlay
            .paths
            .push(l.path.iter().map(|p| (p[0], p[1])).collect());
    }
    let team: Vec<usize> = m
        .robots
        .iter()
        .filter_map(|r| h.robots.iter().position(|x| x.name == r.name))
        .collect();
    for &k in &team {
        let r = &h.robots[k];
        if let (Some(&x), Some(&y)) = (r.x.last(), r.y.last()) {
            overlay
                .circles
                .push(([x, y], 0.5 * f.pair_well.rest, Some(k)));
        }
    }
    let mut out = Vec::new();
    png_and_svg!(dir, "formation", (900, 800), out, |r| trajectories(
        r,
        h,
        &format!("{title}: formation (leader ring h0, rest rings d0/2)"),
        &overlay
    ));
    let series =
        |v: &[f64]| -> Vec<(f64, f64)> { h.t.iter().copied().zip(v.iter().copied()).collect() };
    let mut dist: Vec<Curve> = team
        .iter()
        .map(|&k| {
            let d = crate::metrics::leader_distances(h, f, k);
            Curve::new(&h.robots[k].name, series(&d))
        })
        .collect();
    for (name, v) in [
        ("h0 - band", m.h0_m - m.settle_band_m),
        ("h0 + band", m.h0_m + m.settle_band_m),
    ] {
        dist.push(Curve::reference(name, vec![(0.0, v), (t_end, v)]));
    }
    let speed: Vec<Curve> = team
        .iter()
        .map(|&k| Curve::new(&h.robots[k].name, series(&h.robots[k].speed)))
        .collect();
    let panels = [
        (
            "distance to the leader".to_string(),
            "t (s)".to_string(),
            "h (m)".to_string(),
            dist,
        ),
        (
            "speed".to_string(),
            "t (s)".to_string(),
            "speed (m/s)".to_string(),
            speed,
        ),
    ];
    out.extend(curve_plots(dir, "formation_time", title, &panels)?);
    Ok(out)
}

/// For every robot with an estimator: `estimation_NAME.{png,svg}` (speed,
/// yaw rate, front-left slip, slip angle and force, front lateral force:
/// estimate against truth over time) and `force_slip_NAME.{png,svg}` (each
/// driven wheel's force against its slip, estimated and true traces).
pub(crate) fn estimation_plots(
    h: &History,
    title: &str,
    dir: &Path,
) -> Result<Vec<PathBuf>, PlotError> {
    let mut out = Vec::new();
    for r in h.robots.iter().filter(|r| !r.estimate.is_empty()) {
        let t = &r.estimate_t;
        let pair = |name: &str, f: &dyn Fn(&crate::estimate::PlanarSample) -> f64| -> Vec<Curve> {
            vec![
                Curve::new(
                    format!("{name} true"),
                    t.iter()
                        .zip(&r.estimate)
                        .map(|(&t, s)| (t, f(&s.0)))
                        .collect(),
                ),
                Curve::new(
                    format!("{name} estimated"),
                    t.iter()
                        .zip(&r.estimate)
                        .map(|(&t, s)| (t, f(&s.1)))
                        .collect(),
                ),
            ]
        };
        let p = |a: &str, b: &str, c: Vec<Curve>| {
            (a.to_string(), "t (s)".to_string(), b.to_string(), c)
        };
        let w0 = r.wheels.first().map_or("wheel 0", |w| w.name.as_str());
        let panels = vec![
            p("forward speed", "u (m/s)", pair("u", &|s| s.u)),
            p("yaw rate", "r (rad/s)", pair("r", &|s| s.r)),
            p(
                &format!("{w0} slip"),
                "slip (-)",
                pair("slip", &|s| s.slip[0]),
            ),
            p(
                &format!("{w0} slip angle"),
                "slip angle (deg)",
                pair("alpha", &|s| s.slip_angle[0].to_degrees()),
            ),
            p(
                &format!("{w0} force"),
                "Fx (N) / Tr (N m)",
                pair("force", &|s| s.force[0]),
            ),
            p(
                "front axle lateral force",
                "Fy (N)",
                pair("Fy front", &|s| s.lateral[0]),
            ),
        ];
        out.extend(curve_plots(
            dir,
            &format!("estimation_{}", r.name),
            &format!("{title}: {} estimated vs true", r.name),
            &panels,
        )?);
        let nw = r.estimate[0].0.slip.len();
        let traces: Vec<_> = (0..nw)
            .map(|k| {
                let name = r
                    .wheels
                    .get(k)
                    .map_or(format!("wheel {k}"), |w| w.name.clone());
                let trace = |est: bool| -> Vec<(f64, f64)> {
                    r.estimate
                        .iter()
                        .map(|s| {
                            let v = if est { &s.1 } else { &s.0 };
                            (v.slip[k], v.force[k])
                        })
                        .collect()
                };
                (
                    name.clone(),
                    "slip (-)".to_string(),
                    "Fx (N) / Tr (N m)".to_string(),
                    vec![
                        Curve::new("true", trace(false)),
                        Curve::new("estimated", trace(true)),
                    ],
                )
            })
            .collect();
        out.extend(curve_plots(
            dir,
            &format!("force_slip_{}", r.name),
            &format!("{title}: {} force-slip traces", r.name),
            &traces,
        )?);
    }
    Ok(out)
}

/// One line of a panel.
#[derive(Clone, Debug, PartialEq)]
pub struct Curve {
    /// Legend name.
    pub name: String,
    /// (x, y) points, in the panel's units; a non-finite point is a gap.
    pub points: Vec<(f64, f64)>,
    /// A reference level (a band edge, a target) rather than data: drawn
    /// grey and dashed, and takes no colour from the series beside it.
    pub reference: bool,
}

impl Curve {
    /// A data series.
    pub fn new(name: impl Into<String>, points: Vec<(f64, f64)>) -> Self {
        Self {
            name: name.into(),
            points,
            reference: false,
        }
    }

    /// A reference level.
    pub fn reference(name: impl Into<String>, points: Vec<(f64, f64)>) -> Self {
        Self {
            reference: true,
            ..Self::new(name, points)
        }
    }
}

/// Grey of reference lines.
const REFERENCE_GREY: RGBColor = RGBColor(110, 110, 110);

fn curve_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    title: &str,
    x_desc: &str,
    y_desc: &str,
    curves: &[Curve],
) -> DrawResult<DB> {
    let (x0, x1) = bounds(curves.iter().flat_map(|c| c.points.iter().map(|p| &p.0)));
    let (y0, y1) = bounds(curves.iter().flat_map(|c| c.points.iter().map(|p| &p.1)));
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
    let mut series = 0;
    for curve in curves {
        // A non-finite point (an estimate before its filter has data, say)
        // is a gap. Lines are one pixel wide: plotters joins wider ones
        // with unlimited miters, and a noisy trace that turns sharply
        // throws spikes across the panel and out of it.
        let mut runs = curve
            .points
            .split(|p| !(p.0.is_finite() && p.1.is_finite()))
            .filter(|r| !r.is_empty());
        let first = runs.next().unwrap_or(&[]);
        if curve.reference {
            let c = REFERENCE_GREY;
            fn dashed(
                run: &[(f64, f64)],
            ) -> DashedLineSeries<std::iter::Copied<std::slice::Iter<'_, (f64, f64)>>, i32>
            {
                DashedLineSeries::new(run.iter().copied(), 8, 5, REFERENCE_GREY.stroke_width(1))
            }
            chart
                .draw_series(dashed(first))?
                .label(curve.name.clone())
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 18, y)], c.stroke_width(1))
                });
            for run in runs {
                chart.draw_series(dashed(run))?;
            }
            continue;
        }
        let c = colour(series);
        series += 1;
        chart
            .draw_series(LineSeries::new(first.iter().copied(), c.stroke_width(1)))?
            .label(curve.name.clone())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], c.stroke_width(2)));
        for run in runs {
            chart.draw_series(LineSeries::new(run.iter().copied(), c.stroke_width(1)))?;
        }
    }
    // A legend for more than a handful of curves only hides the plot.
    if curves.len() <= 8 {
        chart
            .configure_series_labels()
            .position(emptiest_corner(curves, (x0, x1), (y0, y1)))
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .draw()?;
    }
    Ok(())
}

/// Where the legend hides least: of the plot's corners and edge middles
/// (boxes a third of its width and a quarter of its height), the one
/// holding the fewest points; ties keep the first of upper right, upper
/// left, lower right, lower left, middle right, middle left, upper middle,
/// lower middle.
fn emptiest_corner(curves: &[Curve], x: (f64, f64), y: (f64, f64)) -> SeriesLabelPosition {
    use SeriesLabelPosition as P;
    let (wx, wy) = ((x.1 - x.0) / 3.0, (y.1 - y.0) / 4.0);
    let (xl, xm, xr) = (x.0, x.0 + wx, x.1 - wx);
    let (yb, ym, yt) = (y.0, 0.5 * (y.0 + y.1) - 0.5 * wy, y.1 - wy);
    let boxes = [
        (P::UpperRight, xr, yt),
        (P::UpperLeft, xl, yt),
        (P::LowerRight, xr, yb),
        (P::LowerLeft, xl, yb),
        (P::MiddleRight, xr, ym),
        (P::MiddleLeft, xl, ym),
        (P::UpperMiddle, xm, yt),
        (P::LowerMiddle, xm, yb),
    ];
    let count = |xa: f64, ya: f64| {
        curves
            .iter()
            .flat_map(|c| c.points.iter())
            .filter(|p| (xa..=xa + wx).contains(&p.0) && (ya..=ya + wy).contains(&p.1))
            .count()
    };
    let mut best = (usize::MAX, P::UpperRight);
    for (pos, xa, ya) in boxes {
        let n = count(xa, ya);
        if n < best.0 {
            best = (n, pos);
        }
    }
    best.1
}

/// Rows and columns for `n` panels: two columns, but three panels side by
/// side (a 2 x 2 grid would leave one empty).
fn grid(n: usize) -> (usize, usize) {
    match n {
        0 | 1 => (1, 1),
        3 => (1, 3),
        _ => (n.div_ceil(2), 2),
    }
}

/// A figure of several curve panels side by side or stacked: (title, x label, y label, curves).
pub(crate) type Panels = [(String, String, String, Vec<Curve>)];

fn curve_figure<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
    panels: &Panels,
) -> DrawResult<DB> {
    root.fill(&WHITE)?;
    let root = root.titled(title, ("sans-serif", 22))?;
    let (rows, cols) = grid(panels.len());
    let areas = root.split_evenly((rows, cols));
    for (a, (t, xd, yd, c)) in areas.iter().zip(panels) {
        curve_panel(a, t, xd, yd, c)?;
    }
    root.present()
}

/// Write a curve figure as `STEM.png` and `STEM.svg` in `dir`.
pub(crate) fn curve_plots(
    dir: &Path,
    stem: &str,
    title: &str,
    panels: &Panels,
) -> Result<Vec<PathBuf>, PlotError> {
    font();
    let (rows, cols) = grid(panels.len());
    let width = if cols == 3 { 1500 } else { 1200 };
    let mut out = Vec::new();
    png_and_svg!(
        dir,
        stem,
        (width, 480 * rows as u32),
        out,
        |r| curve_figure(r, title, panels)
    );
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn panels_fill_their_grid() {
        assert_eq!(grid(1), (1, 1));
        assert_eq!(grid(2), (1, 2));
        // Three side by side, not a 2 x 2 with one empty.
        assert_eq!(grid(3), (1, 3));
        assert_eq!(grid(4), (2, 2));
        assert_eq!(grid(5), (3, 2));
    }

    #[test]
    fn the_legend_goes_where_the_data_is_not() {
        let line = |y: f64| Curve::new("c", (0..=100).map(|i| (i as f64 / 100.0, y)).collect());
        // Flat lines along the top and bottom: only the middle is free.
        let c = [line(0.95), line(0.05)];
        let p = emptiest_corner(&c, (0.0, 1.0), (0.0, 1.0));
        assert!(matches!(p, SeriesLabelPosition::MiddleRight), "{p:?}");
        // A rising line leaves the upper left and lower right empty; the
        // upper left is checked first.
        let rising = Curve::new(
            "r",
            (0..=100)
                .map(|i| (i as f64 / 100.0, i as f64 / 100.0))
                .collect(),
        );
        let p = emptiest_corner(&[rising], (0.0, 1.0), (0.0, 1.0));
        assert!(matches!(p, SeriesLabelPosition::UpperLeft), "{p:?}");
    }

    #[test]
    fn reference_lines_are_grey_and_take_no_series_colour() {
        font();
        let (w, h) = (400u32, 300u32);
        let mut buf = vec![255u8; (w * h * 3) as usize];
        {
            let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
            let curves = [
                Curve::reference("h0 - band", vec![(0.0, 1.0), (10.0, 1.0)]),
                Curve::new("robot", (0..=10).map(|i| (i as f64, i as f64)).collect()),
                Curve::reference("h0 + band", vec![(0.0, 9.0), (10.0, 9.0)]),
            ];
            curve_panel(&root, "", "t", "h", &curves).unwrap();
            root.present().unwrap();
        }
        let has = |c: RGBColor| buf.chunks(3).any(|p| p == [c.0, c.1, c.2]);
        // The one series is drawn in the first colour, as if alone ...
        assert!(has(colour(0)), "the series lost its colour");
        // ... and no line takes the second or third series colour.
        assert!(
            !has(colour(1)) && !has(colour(2)),
            "a reference took a colour"
        );
        assert!(has(REFERENCE_GREY), "no grey reference line");
    }
}
