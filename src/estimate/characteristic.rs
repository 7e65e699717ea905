//! The online force-slip characteristic: running estimates of (slip, force)
//! binned by slip; the bin with the largest mean force gives the peak force
//! and the slip at the peak (the slip controller's set-point). On soil,
//! where the force keeps rising, the same bins of (slip, drawbar pull,
//! resistive torque) give the slip of maximum tractive efficiency.

/// Slip bins of a force-slip characteristic.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Characteristic {
    /// Bin width in slip.
    pub width: f64,
    /// Samples a bin needs before it counts.
    pub min_samples: usize,
    /// Half-width in slip of the parabola fitted round the largest bin
    /// (and the farthest its vertex may move from that bin).
    pub span: f64,
    /// Per bin over slip [0, 1): (sum of force, sum of torque, count).
    bins: Vec<(f64, f64, usize)>,
}

impl Characteristic {
    /// Bins of `width` over driving slips [0, 1), each counting once it has
    /// `min_samples` samples; the peak's parabola spans +-`span` in slip.
    pub(crate) fn new(width: f64, min_samples: usize, span: f64) -> Self {
        let n = (1.0 / width).ceil() as usize;
        Self {
            width,
            min_samples,
            span,
            bins: vec![(0.0, 0.0, 0); n],
        }
    }

    /// Add one estimate: slip, longitudinal force (N) and, on soil, the
    /// resistive torque (N m; 0 on hard ground). Braking slips are ignored.
    pub(crate) fn add(&mut self, slip: f64, force: f64, torque: f64) {
        if !(0.0..1.0).contains(&slip) || !force.is_finite() {
            return;
        }
        let i = ((slip / self.width) as usize).min(self.bins.len() - 1);
        let b = &mut self.bins[i];
        b.0 += force;
        b.1 += torque;
        b.2 += 1;
    }

    fn centre(&self, i: usize) -> f64 {
        (i as f64 + 0.5) * self.width
    }

    /// (slip, force) of the peak: a least-squares parabola through the
    /// filled bins within `PEAK_SPAN` of the bin with the largest mean force
    /// (a force-slip curve is flat near its peak, so the single largest bin
    /// is decided by noise; the parabola's vertex is not), once a filled bin
    /// lies beyond that bin (a peak, not just the edge of what has been seen).
    pub(crate) fn peak(&self) -> Option<(f64, f64)> {
        let mean = |i: usize| self.bins[i].0 / self.bins[i].2 as f64;
        let filled: Vec<usize> = (0..self.bins.len())
            .filter(|&i| self.bins[i].2 >= self.min_samples)
            .collect();
        let best = filled
            .iter()
            .copied()
            .max_by(|&a, &b| mean(a).total_cmp(&mean(b)))?;
        if !filled.iter().any(|&i| i > best) {
            return None;
        }
        let near: Vec<(f64, f64)> = filled
            .iter()
            .map(|&i| (self.centre(i), mean(i)))
            .filter(|(s, _)| (s - self.centre(best)).abs() <= self.span)
            .collect();
        let fallback = Some((self.centre(best), mean(best)));
        if near.len() < 3 {
            return fallback;
        }
        // Fit f = a + b d + c d^2 with d = s - s_best (normal equations).
        let s0 = self.centre(best);
        let mut m = [[0.0f64; 3]; 3];
        let mut y = [0.0f64; 3];
        for &(s, f) in &near {
            let d = s - s0;
            let p = [1.0, d, d * d];
            for i in 0..3 {
                for j in 0..3 {
                    m[i][j] += p[i] * p[j];
                }
                y[i] += p[i] * f;
            }
        }
        let det = |m: &[[f64; 3]; 3]| {
            m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
                - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
                + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
        };
        let d0 = det(&m);
        if d0.abs() < 1e-18 {
            return fallback;
        }
        let solve = |k: usize| {
            let mut mk = m;
            for i in 0..3 {
                mk[i][k] = y[i];
            }
            det(&mk) / d0
        };
        let (a, b, c) = (solve(0), solve(1), solve(2));
        if c >= 0.0 {
            return fallback;
        }
        let d = (-b / (2.0 * c)).clamp(-self.span, self.span);
        Some((s0 + d, a + b * d + c * d * d))
    }

    /// The slip of maximum tractive efficiency F R (1 - s) / T over the
    /// filled bins with positive force and torque (soil), for wheel radius `r`.
    pub(crate) fn efficiency_slip(&self, r: f64) -> Option<f64> {
        (0..self.bins.len())
            .filter(|&i| {
                self.bins[i].2 >= self.min_samples && self.bins[i].0 > 0.0 && self.bins[i].1 > 0.0
            })
            .map(|i| {
                let s = self.centre(i);
                (s, self.bins[i].0 * r * (1.0 - s) / self.bins[i].1)
            })
            .max_by(|a, b| a.1.total_cmp(&b.1))
            .map(|x| x.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_the_peak_of_a_burckhardt_curve_only_once_it_is_passed() {
        let mu = |s: f64| 0.356 * (1.0 - (-12.0 * s).exp()) - 0.0594 * s;
        let mut c = Characteristic::new(0.02, 3, 0.1);
        for k in 0..200 {
            let s = 0.3 * k as f64 / 200.0;
            c.add(s, 20.0 * mu(s), 0.0);
        }
        // Rising all the way to 0.3: no peak yet (the fallback applies).
        assert_eq!(c.peak(), None);
        for k in 0..200 {
            let s = 0.3 + 0.3 * k as f64 / 200.0;
            c.add(s, 20.0 * mu(s), 0.0);
        }
        let (s, f) = c.peak().unwrap();
        // Closed form: slip 0.356, force 20 x 0.330; bins 0.02 wide.
        assert!((s - 0.356).abs() <= 0.02, "{s}");
        assert!((f - 20.0 * 0.32989).abs() < 0.05, "{f}");
    }
}
