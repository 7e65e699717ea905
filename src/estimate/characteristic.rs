//! The online force-slip characteristic: running estimates of (slip, force)
//! binned by slip; the bin with the largest mean force gives the peak force
//! and the slip at the peak (the slip controller's set-point). On soil,
//! where the force keeps rising, the same bins of (slip, drawbar pull,
//! resistive torque) give the slip of maximum tractive efficiency.

/// Slip bins of a force-slip characteristic.
#[derive(Clone, Debug, PartialEq)]
pub struct Characteristic {
    /// Bin width in slip.
    pub width: f64,
    /// Samples a bin needs before it counts.
    pub min_samples: usize,
    /// Per bin over slip [0, 1): (sum of force, sum of torque, count).
    bins: Vec<(f64, f64, usize)>,
}

impl Characteristic {
    /// Bins of `width` over driving slips [0, 1), each counting once it has
    /// `min_samples` samples.
    pub fn new(width: f64, min_samples: usize) -> Self {
        let n = (1.0 / width).ceil() as usize;
        Self {
            width,
            min_samples,
            bins: vec![(0.0, 0.0, 0); n],
        }
    }

    /// Add one estimate: slip, longitudinal force (N) and, on soil, the
    /// resistive torque (N m; 0 on hard ground). Braking slips are ignored.
    pub fn add(&mut self, slip: f64, force: f64, torque: f64) {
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

    /// (slip, mean force) of the bin with the largest mean force, if that
    /// bin has a filled bin at larger slip too (so it is a peak, not just
    /// the edge of what has been seen).
    pub fn peak(&self) -> Option<(f64, f64)> {
        let filled: Vec<usize> = (0..self.bins.len())
            .filter(|&i| self.bins[i].2 >= self.min_samples)
            .collect();
        let best = filled.iter().copied().max_by(|&a, &b| {
            let fa = self.bins[a].0 / self.bins[a].2 as f64;
            let fb = self.bins[b].0 / self.bins[b].2 as f64;
            fa.total_cmp(&fb)
        })?;
        filled.iter().any(|&i| i > best).then(|| {
            let b = self.bins[best];
            (self.centre(best), b.0 / b.2 as f64)
        })
    }

    /// The slip of maximum tractive efficiency F R (1 - s) / T over the
    /// filled bins with positive force and torque (soil), for wheel radius `r`.
    pub fn efficiency_slip(&self, r: f64) -> Option<f64> {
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
        let mut c = Characteristic::new(0.02, 3);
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
