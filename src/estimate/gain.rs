//! The constant gain, computed offline: discretise the model linearised at
//! the filter's current estimate (Van Loan), iterate the discrete Riccati
//! equation along a calibration maneuver, and keep the gains once they stop
//! changing. GPS arrives every `gps_every` samples, so the steady state is
//! periodic: one gain per phase of the GPS period (phase 0 has the GPS
//! column).

use nalgebra::{DMatrix, DVector};

/// What the gain computation needs of a model.
pub(crate) trait FilterModel {
    /// State size.
    fn n(&self) -> usize;
    /// Measurement size with or without GPS.
    fn m(&self, gps: bool) -> usize;
    /// One prediction step of length dt with inputs `u`.
    fn predict(&self, x: &DVector<f64>, u: &[f64], dt: f64) -> DVector<f64>;
    /// Predicted measurements.
    fn measure(&self, x: &DVector<f64>, gps: bool) -> DVector<f64>;
    /// (A = df/dx, H = dh/dx) at x.
    fn linearise(&self, x: &DVector<f64>, u: &[f64], gps: bool) -> (DMatrix<f64>, DMatrix<f64>);
}

impl FilterModel for super::Model {
    fn n(&self) -> usize {
        super::Model::n(self)
    }
    fn m(&self, gps: bool) -> usize {
        super::Model::m(self, gps)
    }
    fn predict(&self, x: &DVector<f64>, u: &[f64], dt: f64) -> DVector<f64> {
        self.step(x, u, dt)
    }
    fn measure(&self, x: &DVector<f64>, gps: bool) -> DVector<f64> {
        self.h(x, gps)
    }
    fn linearise(&self, x: &DVector<f64>, u: &[f64], gps: bool) -> (DMatrix<f64>, DMatrix<f64>) {
        self.jacobians(x, u, gps)
    }
}

/// Matrix exponential by scaling and squaring with a 14-term Taylor series
/// (the matrices here are small and ||A dt|| is modest; scaling brings the
/// norm below 0.5, where 14 terms are exact to rounding).
pub(crate) fn expm(a: &DMatrix<f64>) -> DMatrix<f64> {
    let norm = a.iter().map(|v| v.abs()).fold(0.0, f64::max) * a.nrows() as f64;
    let s = if norm > 0.5 {
        (norm / 0.5).log2().ceil() as i32
    } else {
        0
    };
    let a = a / 2f64.powi(s);
    let n = a.nrows();
    let mut term = DMatrix::identity(n, n);
    let mut sum = term.clone();
    for k in 1..=14 {
        term = &term * &a / k as f64;
        sum += &term;
    }
    for _ in 0..s {
        sum = &sum * &sum;
    }
    sum
}

/// Discrete transition and process noise of dx = A x dt + dw, E[dw dw'] =
/// Qc dt, over `dt` (Van Loan 1978).
pub(crate) fn discretise(
    a: &DMatrix<f64>,
    qc: &DMatrix<f64>,
    dt: f64,
) -> (DMatrix<f64>, DMatrix<f64>) {
    let n = a.nrows();
    let mut m = DMatrix::zeros(2 * n, 2 * n);
    m.view_mut((0, 0), (n, n)).copy_from(&(-a * dt));
    m.view_mut((0, n), (n, n)).copy_from(&(qc * dt));
    m.view_mut((n, n), (n, n)).copy_from(&(a.transpose() * dt));
    let e = expm(&m);
    let phi = e.view((n, n), (n, n)).transpose();
    let qd = &phi * e.view((0, n), (n, n));
    // Symmetrise against rounding.
    let qd = (&qd + qd.transpose()) * 0.5;
    (phi, qd)
}

/// One predict-and-correct step of the covariance; returns the gain.
pub(crate) fn riccati_step(
    p: &mut DMatrix<f64>,
    phi: &DMatrix<f64>,
    qd: &DMatrix<f64>,
    h: &DMatrix<f64>,
    r: &DMatrix<f64>,
) -> DMatrix<f64> {
    let pm = phi * &*p * phi.transpose() + qd;
    let s = h * &pm * h.transpose() + r;
    let s_inv = s.clone().try_inverse().unwrap_or_else(|| {
        // Only reachable with a zero measurement noise and a degenerate H.
        s.pseudo_inverse(1e-12).expect("pseudo-inverse")
    });
    let k = &pm * h.transpose() * s_inv;
    let n = p.nrows();
    let ikh = DMatrix::identity(n, n) - &k * h;
    // Joseph form: stays symmetric positive definite.
    *p = &ikh * pm * ikh.transpose() + &k * r * k.transpose();
    k
}

/// Noise model: continuous process-noise spectral densities (diagonal, one
/// per state) and per-sample measurement variances (with GPS; the GPS-less
/// set drops the last).
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Noise {
    /// Process noise densities, state unit^2 / s.
    pub q: Vec<f64>,
    /// Measurement variances, measurement unit^2.
    pub r: Vec<f64>,
}

/// A converged (or maneuver-limited) gain schedule.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct GainResult {
    /// One gain per phase of the GPS period; phase 0 (a GPS sample) has
    /// m(true) columns, the others m(false).
    pub gains: Vec<DMatrix<f64>>,
    /// Largest relative change of any phase's gain over the last period.
    pub change: f64,
    /// Samples processed.
    pub samples: usize,
    /// Whether `change` fell below the tolerance before the maneuver ended.
    pub converged: bool,
}

/// Run the extended Kalman filter along a maneuver (inputs `u` and
/// measurement vectors `z`, with GPS on every `gps_every`-th sample from
/// sample 0), linearised at its own estimate, until the gain schedule
/// changes by less than `tol` (relative, per GPS period) or the data end.
#[allow(clippy::too_many_arguments)]
pub(crate) fn compute<M: FilterModel + ?Sized>(
    model: &M,
    noise: &Noise,
    dt: f64,
    gps_every: usize,
    x0: DVector<f64>,
    p0: DMatrix<f64>,
    data: impl Iterator<Item = (Vec<f64>, DVector<f64>)>,
    tol: f64,
) -> GainResult {
    let n = model.n();
    let qc = DMatrix::from_diagonal(&DVector::from_vec(noise.q.clone()));
    let r_gps = DMatrix::from_diagonal(&DVector::from_vec(noise.r.clone()));
    let m0 = model.m(false);
    let r_no = r_gps.view((0, 0), (m0, m0)).into_owned();
    let (mut x, mut p) = (x0, p0);
    let mut gains: Vec<DMatrix<f64>> = Vec::new();
    let mut change = f64::INFINITY;
    let mut period_change: f64 = 0.0;
    let mut samples = 0;
    for (i, (u, z)) in data.enumerate() {
        let phase = i % gps_every.max(1);
        let gps = phase == 0;
        let (a, _) = model.linearise(&x, &u, gps);
        let (phi, qd) = discretise(&a, &qc, dt);
        let xm = model.predict(&x, &u, dt);
        let (_, h) = model.linearise(&xm, &u, gps);
        let r = if gps { &r_gps } else { &r_no };
        let k = riccati_step(&mut p, &phi, &qd, &h, r);
        x = &xm + &k * (z - model.measure(&xm, gps));
        if gains.len() < gps_every.max(1) {
            gains.push(k);
        } else {
            let old = &gains[phase];
            let scale = k.iter().map(|v| v.abs()).fold(0.0, f64::max).max(1e-300);
            let d = (&k - old).iter().map(|v| v.abs()).fold(0.0, f64::max) / scale;
            period_change = period_change.max(d);
            gains[phase] = k;
        }
        samples = i + 1;
        if phase + 1 == gps_every.max(1) && samples > gps_every.max(1) {
            change = period_change;
            period_change = 0.0;
            if change < tol {
                return GainResult {
                    gains,
                    change,
                    samples,
                    converged: true,
                };
            }
        }
    }
    debug_assert!(n > 0);
    GainResult {
        gains,
        change,
        samples,
        converged: false,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn expm_matches_the_rotation_and_the_nilpotent_closed_forms() {
        // exp([[0, -w], [w, 0]] t) is a rotation by w t.
        let w = 3.0;
        let e = expm(&DMatrix::from_row_slice(2, 2, &[0.0, -w, w, 0.0]));
        assert!((e[(0, 0)] - w.cos()).abs() < 1e-12 && (e[(1, 0)] - w.sin()).abs() < 1e-12);
        // A nilpotent A: exp(A) = I + A.
        let e = expm(&DMatrix::from_row_slice(2, 2, &[0.0, 7.0, 0.0, 0.0]));
        assert!((e[(0, 1)] - 7.0).abs() < 1e-12 && (e[(0, 0)] - 1.0).abs() < 1e-15);
    }
}
