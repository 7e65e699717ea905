//! `ruts.png/.svg` for runs with deformable soil: the deepest rut across
//! each robot's path against the distance along it, and the ground's
//! cross-section at the middle of each path (depth against the offset to
//! the path's left), where the tracks show their width and depth.

use std::path::{Path, PathBuf};

use crate::metrics::History;
use crate::plot::{Curve, PlotError, curve_plots};
use crate::terrain::ruts::RutMap;

/// How far either side of a path the ruts are looked for, m (the robot's
/// track is 0.36 m).
const REACH: f64 = 0.3;

/// A path's points with the distance along it and the unit normal to its
/// left (from the heading between neighbouring points).
fn along(x: &[f64], y: &[f64]) -> Vec<(f64, [f64; 2], [f64; 2])> {
    let mut out = Vec::new();
    let mut s = 0.0;
    for k in 1..x.len().min(y.len()) {
        let (dx, dy) = (x[k] - x[k - 1], y[k] - y[k - 1]);
        let l = dx.hypot(dy);
        if l < 1e-6 {
            continue;
        }
        s += l;
        out.push((s, [x[k], y[k]], [-dy / l, dx / l]));
    }
    out
}

/// Draw the figure into `dir`; nothing for an empty map.
pub(crate) fn ruts_plot(
    ruts: &RutMap,
    h: &History,
    title: &str,
    dir: &Path,
) -> Result<Vec<PathBuf>, PlotError> {
    let step = 0.5 * ruts.spacing();
    let offsets: Vec<f64> = (0..=(2.0 * REACH / step) as usize)
        .map(|i| -REACH + i as f64 * step)
        .collect();
    let depth_mm =
        |p: [f64; 2], n: [f64; 2], o: f64| 1e3 * ruts.at(p[0] + n[0] * o, p[1] + n[1] * o).plastic;
    let (mut deepest, mut section) = (Vec::new(), Vec::new());
    for r in &h.robots {
        let path = along(&r.x, &r.y);
        let Some(mid) = path.get(path.len() / 2) else {
            continue;
        };
        deepest.push(Curve::new(
            &r.name,
            path.iter()
                .map(|(s, p, n)| {
                    let d = offsets
                        .iter()
                        .map(|&o| depth_mm(*p, *n, o))
                        .fold(0.0, f64::max);
                    (*s, d)
                })
                .collect(),
        ));
        section.push(Curve::new(
            format!("{} at {:.1} m", r.name, mid.0),
            offsets
                .iter()
                .map(|&o| (o, -depth_mm(mid.1, mid.2, o)))
                .collect(),
        ));
    }
    if deepest.is_empty() {
        return Ok(Vec::new());
    }
    let panels = [
        (
            "deepest rut across the path".to_string(),
            "distance along the path (m)".to_string(),
            "rut depth (mm)".to_string(),
            deepest,
        ),
        (
            "cross-section at mid-path".to_string(),
            "offset to the path's left (m)".to_string(),
            "ground (mm)".to_string(),
            section,
        ),
    ];
    curve_plots(dir, "ruts", &format!("{title}: ruts"), &panels)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::terrain::ruts::Imprint;
    use crate::tyre::memory::Rut;

    #[test]
    fn the_cross_section_shows_a_track_the_wheel_wide_where_it_ran() {
        let mut m = RutMap::new(0.01);
        // A track 0.18 m to the left of a path along +x.
        m.press(&Imprint {
            from: [0.0, 0.18],
            to: [2.0, 0.18],
            half_width: 0.038,
            lateral: [0.0, 1.0],
            rut: Rut {
                reached: 0.008,
                plastic: 0.0075,
            },
        });
        let p = along(&[0.0, 1.0, 2.0], &[0.0, 0.0, 0.0]);
        assert_eq!(p.len(), 2);
        assert!((p[0].2[1] - 1.0).abs() < 1e-12, "left is +y");
        let step = 0.005;
        let deep: Vec<f64> = (0..=120)
            .map(|i| -0.3 + i as f64 * step)
            .filter(|o| m.at(1.0, o * 1.0).plastic > 0.0)
            .collect();
        let (lo, hi) = (deep[0], deep[deep.len() - 1]);
        // Nearest-node lookups: the track spans 0.18 -+ 0.04 m.
        assert!(
            (lo - 0.14).abs() < 0.011 && (hi - 0.22).abs() < 0.011,
            "{lo} {hi}"
        );
    }
}
