//! Which robots are near which: a uniform grid over the robots' planar
//! positions with cells as wide as the search range, so that finding a
//! robot's neighbours looks at the 3 x 3 cells around it whatever the
//! team's size (building every robot's list of all the others was O(N^2)
//! per control tick).
//!
//! The neighbours come in ascending index order, the order in which the
//! full list of others was summed: a controller that sums a force over
//! them (the pair potential, zero beyond its range) adds the same terms in
//! the same order as before, and so gives the same bits.

use std::collections::HashMap;

/// Robots' planar positions bucketed by cells of the search range.
#[derive(Clone, Debug)]
pub(crate) struct Neighbours<'a> {
    points: &'a [[f64; 2]],
    range: f64,
    /// Robots per cell; empty when the range covers everyone (infinite).
    cells: HashMap<(i64, i64), Vec<usize>>,
}

impl<'a> Neighbours<'a> {
    /// Bucket `points` (m) for searches within `range` (m, inclusive). An
    /// infinite range (or one so large that cells would overflow) makes
    /// every robot everyone's neighbour.
    pub(crate) fn new(points: &'a [[f64; 2]], range: f64) -> Self {
        let mut cells: HashMap<(i64, i64), Vec<usize>> = HashMap::new();
        let gridded = range.is_finite() && range > 0.0;
        if gridded {
            for (k, p) in points.iter().enumerate() {
                if let Some(c) = Self::cell(*p, range) {
                    cells.entry(c).or_default().push(k);
                }
            }
        }
        Self {
            points,
            range: if gridded { range } else { f64::INFINITY },
            cells,
        }
    }

    /// The cell of `p`; None for a position off any grid (not finite, or
    /// beyond i64's reach): such a robot is searched for by brute force.
    fn cell(p: [f64; 2], range: f64) -> Option<(i64, i64)> {
        let (i, j) = ((p[0] / range).floor(), (p[1] / range).floor());
        let lim = (i64::MAX / 4) as f64;
        (i.abs() < lim && j.abs() < lim).then_some((i as i64, j as i64))
    }

    /// Robot `k`'s position, m.
    pub(crate) fn position(&self, k: usize) -> [f64; 2] {
        self.points[k]
    }

    /// Into `out` (cleared first): the robots other than `k` within the
    /// range of robot `k` (distance <= range), in ascending index order.
    pub(crate) fn within(&self, k: usize, out: &mut Vec<usize>) {
        out.clear();
        let p = self.points[k];
        let near = |j: usize| {
            let q = self.points[j];
            j != k && (p[0] - q[0]).hypot(p[1] - q[1]) <= self.range
        };
        let Some((ci, cj)) = self
            .range
            .is_finite()
            .then(|| Self::cell(p, self.range))
            .flatten()
        else {
            // Everyone (or a robot off the grid): the whole list.
            out.extend(
                (0..self.points.len()).filter(|&j| j != k && (self.range.is_infinite() || near(j))),
            );
            return;
        };
        for di in -1..=1 {
            for dj in -1..=1 {
                if let Some(c) = self.cells.get(&(ci + di, cj + dj)) {
                    out.extend(c.iter().copied().filter(|&j| near(j)));
                }
            }
        }
        out.sort_unstable();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A small deterministic generator (xorshift), for layouts.
    fn layout(n: usize, size: f64, seed: u64) -> Vec<[f64; 2]> {
        let mut s = seed.max(1);
        let mut next = || {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            (s >> 11) as f64 / (1u64 << 53) as f64
        };
        (0..n)
            .map(|_| [size * (next() - 0.5), size * (next() - 0.5)])
            .collect()
    }

    fn brute(points: &[[f64; 2]], k: usize, range: f64) -> Vec<usize> {
        (0..points.len())
            .filter(|&j| {
                j != k && (points[k][0] - points[j][0]).hypot(points[k][1] - points[j][1]) <= range
            })
            .collect()
    }

    #[test]
    fn finds_exactly_the_pairs_brute_force_finds() {
        let mut out = Vec::new();
        for (seed, n, size, range) in [
            (1, 200, 100.0, 17.32),
            (2, 1000, 400.0, 17.32),
            (3, 50, 10.0, 17.32),  // everyone within range
            (4, 300, 1000.0, 2.0), // sparse: few pairs
            (5, 100, 60.0, 0.5),
        ] {
            let pts = layout(n, size, seed);
            let g = Neighbours::new(&pts, range);
            let mut pairs = 0;
            for k in 0..n {
                g.within(k, &mut out);
                assert_eq!(out, brute(&pts, k, range), "seed {seed}, robot {k}");
                pairs += out.len();
            }
            assert!(pairs > 0 || range < 1.0, "seed {seed}: no pairs at all");
        }
    }

    #[test]
    fn at_the_range_exactly_on_cell_borders_and_in_a_stack() {
        // Points on cell borders, one exactly at the range, two on top of
        // each other, negative coordinates.
        let r = 2.0;
        let pts = vec![
            [0.0, 0.0],
            [2.0, 0.0],
            [-2.0, 0.0],
            [0.0, -2.0000001],
            [4.0, 4.0],
            [4.0, 4.0],
            [-6.0, 5.999],
        ];
        let g = Neighbours::new(&pts, r);
        let mut out = Vec::new();
        for k in 0..pts.len() {
            g.within(k, &mut out);
            assert_eq!(out, brute(&pts, k, r), "robot {k}");
        }
        g.within(0, &mut out);
        assert_eq!(out, vec![1, 2]);
        g.within(4, &mut out);
        assert_eq!(out, vec![5]);
    }

    #[test]
    fn an_infinite_range_or_a_position_off_the_grid_is_everyone_or_brute_force() {
        let pts = layout(20, 1e3, 9);
        let mut out = Vec::new();
        let all = Neighbours::new(&pts, f64::INFINITY);
        all.within(3, &mut out);
        assert_eq!(out, (0..20).filter(|&j| j != 3).collect::<Vec<_>>());
        // A robot far beyond i64 cells (1e300 m) and one that is NaN: never
        // a neighbour of anyone within range, and no panic.
        let mut far = layout(10, 10.0, 4);
        far.push([1e300, 0.0]);
        far.push([f64::NAN, 0.0]);
        let g = Neighbours::new(&far, 5.0);
        for k in 0..far.len() {
            g.within(k, &mut out);
            assert_eq!(out, brute(&far, k, 5.0), "robot {k}");
        }
    }
}
