//! The estimator's planar robot model (eqs. 1-7 with the tyre forces as
//! random-walk states) and its measurement function, for the hard-surface
//! and the deformable formulation, first- or second-order random walks.

use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};

/// Which force states the filter carries.
#[derive(Clone, Copy, Debug, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum Formulation {
    /// Hard surface: per-wheel longitudinal force Fx_k (resistive torque
    /// Fx_k R) and per-axle lateral force.
    Hard,
    /// Deformable ground: per-wheel resistive torque, per-side longitudinal
    /// (net tractive) force and per-axle lateral force.
    Deformable,
}

/// Geometry and inertia the model needs (from the robot description).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub(crate) struct PlanarParams {
    /// Mass, kg.
    pub mass: f64,
    /// Yaw inertia about the CoM, kg m^2.
    pub izz: f64,
    /// Yaw damping Mres, N m s/rad.
    pub yaw_damping: f64,
    /// Wheel positions relative to the CoM [x forward, y left], m (driven wheels).
    pub wheels: Vec<[f64; 2]>,
    /// Wheel radius, m.
    pub radius: f64,
    /// Wheel spin inertia, kg m^2.
    pub spin_inertia: f64,
    /// Viscous drivetrain damping b, N m s/rad.
    pub viscous_damping: f64,
}

/// The model: state layout, dynamics f(x, T) and measurements h(x).
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Model {
    /// Parameters.
    pub p: PlanarParams,
    /// Formulation.
    pub formulation: Formulation,
    /// Random-walk order (1 or 2).
    pub order: usize,
}

impl Model {
    /// Number of wheels.
    pub(crate) fn wheels(&self) -> usize {
        self.p.wheels.len()
    }

    /// Number of force states (per random-walk level).
    pub(crate) fn forces(&self) -> usize {
        match self.formulation {
            // Fx per wheel, Fy front, Fy rear.
            Formulation::Hard => self.wheels() + 2,
            // Tr per wheel, Fx left, Fx right, Fy front, Fy rear.
            Formulation::Deformable => self.wheels() + 4,
        }
    }

    /// State size: u, v, r, one spin per wheel, the forces, and their rates
    /// for a second-order walk.
    pub(crate) fn n(&self) -> usize {
        3 + self.wheels() + self.order * self.forces()
    }

    /// Measurement size with (`gps`) or without the GPS speed:
    /// r, the wheel speeds, ax, ay (and the GPS velocity along the heading).
    pub(crate) fn m(&self, gps: bool) -> usize {
        3 + self.wheels() + usize::from(gps)
    }

    /// Index of the first force state.
    pub(crate) fn force0(&self) -> usize {
        3 + self.wheels()
    }

    /// State names, for files and plots.
    pub(crate) fn state_names(&self) -> Vec<String> {
        let nw = self.wheels();
        let mut v: Vec<String> = ["u", "v", "r"].iter().map(|s| s.to_string()).collect();
        v.extend((0..nw).map(|k| format!("omega{k}")));
        let forces: Vec<String> = match self.formulation {
            Formulation::Hard => (0..nw)
                .map(|k| format!("fx{k}"))
                .chain(["fy_front".into(), "fy_rear".into()])
                .collect(),
            Formulation::Deformable => (0..nw)
                .map(|k| format!("tr{k}"))
                .chain([
                    "fx_left".into(),
                    "fx_right".into(),
                    "fy_front".into(),
                    "fy_rear".into(),
                ])
                .collect(),
        };
        v.extend(forces.iter().cloned());
        if self.order == 2 {
            v.extend(forces.iter().map(|f| format!("d_{f}")));
        }
        v
    }

    /// (front, rear) lever arms: mean x of the wheels ahead of / behind the CoM, m.
    fn axles(&self) -> (f64, f64) {
        let mean = |f: &dyn Fn(f64) -> bool| {
            let xs: Vec<f64> = self
                .p
                .wheels
                .iter()
                .map(|w| w[0])
                .filter(|&x| f(x))
                .collect();
            if xs.is_empty() {
                0.0
            } else {
                xs.iter().sum::<f64>() / xs.len() as f64
            }
        };
        (mean(&|x| x >= 0.0), mean(&|x| x < 0.0))
    }

    /// Net longitudinal force, net lateral force and yaw moment of the force
    /// states, and each wheel's resistive torque.
    fn loads(&self, x: &DVector<f64>) -> (f64, f64, f64, Vec<f64>) {
        let nw = self.wheels();
        let f0 = self.force0();
        let (xf, xr) = self.axles();
        let p = &self.p;
        match self.formulation {
            Formulation::Hard => {
                let fx: Vec<f64> = (0..nw).map(|k| x[f0 + k]).collect();
                let (fyf, fyr) = (x[f0 + nw], x[f0 + nw + 1]);
                let mz: f64 =
                    (0..nw).map(|k| -p.wheels[k][1] * fx[k]).sum::<f64>() + xf * fyf + xr * fyr;
                let tr = fx.iter().map(|f| f * p.radius).collect();
                (fx.iter().sum(), fyf + fyr, mz, tr)
            }
            Formulation::Deformable => {
                let tr: Vec<f64> = (0..nw).map(|k| x[f0 + k]).collect();
                let (fl, fr) = (x[f0 + nw], x[f0 + nw + 1]);
                let (fyf, fyr) = (x[f0 + nw + 2], x[f0 + nw + 3]);
                // Side forces act at the mean lateral position of each side.
                let side = |left: bool| {
                    let ys: Vec<f64> = p
                        .wheels
                        .iter()
                        .map(|w| w[1])
                        .filter(|&y| (y > 0.0) == left)
                        .collect();
                    ys.iter().sum::<f64>() / ys.len().max(1) as f64
                };
                let mz = -side(true) * fl - side(false) * fr + xf * fyf + xr * fyr;
                (fl + fr, fyf + fyr, mz, tr)
            }
        }
    }

    /// dx/dt for wheel torques `t` (N m, one per wheel).
    pub(crate) fn f(&self, x: &DVector<f64>, t: &[f64]) -> DVector<f64> {
        let p = &self.p;
        let nw = self.wheels();
        let (u, v, r) = (x[0], x[1], x[2]);
        let (fx, fy, mz, tr) = self.loads(x);
        let mut d = DVector::zeros(self.n());
        d[0] = v * r + fx / p.mass;
        d[1] = -u * r + fy / p.mass;
        d[2] = (mz - p.yaw_damping * r) / p.izz;
        for k in 0..nw {
            d[3 + k] = (t[k] - tr[k] - p.viscous_damping * x[3 + k]) / p.spin_inertia;
        }
        if self.order == 2 {
            let (a, nf) = (self.force0(), self.forces());
            for i in 0..nf {
                d[a + i] = x[a + nf + i];
            }
        }
        d
    }

    /// Predicted measurements [r, omega_k..., ax, ay (, u)].
    pub(crate) fn h(&self, x: &DVector<f64>, gps: bool) -> DVector<f64> {
        let nw = self.wheels();
        let (fx, fy, _, _) = self.loads(x);
        let mut z = DVector::zeros(self.m(gps));
        z[0] = x[2];
        for k in 0..nw {
            z[1 + k] = x[3 + k];
        }
        z[1 + nw] = fx / self.p.mass;
        z[2 + nw] = fy / self.p.mass;
        if gps {
            // The GPS velocity along the heading: linear in u, unbiased at
            // any speed, forwards or backwards. (The paper's ground speed
            // |V| is not: signed by the course it still reads
            // sqrt(u^2 + noise^2), and at walking pace, where the noise
            // (0.9 m/s per axis) is the speed, it biased u.)
            z[3 + nw] = x[0];
        }
        z
    }

    /// One RK4 step of length `dt` with torques held.
    pub(crate) fn step(&self, x: &DVector<f64>, t: &[f64], dt: f64) -> DVector<f64> {
        let k1 = self.f(x, t);
        let k2 = self.f(&(x + &k1 * (0.5 * dt)), t);
        let k3 = self.f(&(x + &k2 * (0.5 * dt)), t);
        let k4 = self.f(&(x + &k3 * dt), t);
        x + (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (dt / 6.0)
    }

    /// Jacobians A = df/dx and H = dh/dx at x by central differences.
    pub(crate) fn jacobians(
        &self,
        x: &DVector<f64>,
        t: &[f64],
        gps: bool,
    ) -> (DMatrix<f64>, DMatrix<f64>) {
        let n = self.n();
        let mut a = DMatrix::zeros(n, n);
        let mut hm = DMatrix::zeros(self.m(gps), n);
        for j in 0..n {
            let e = 1e-6 * x[j].abs().max(1.0);
            let (mut xp, mut xm) = (x.clone(), x.clone());
            xp[j] += e;
            xm[j] -= e;
            a.set_column(j, &((self.f(&xp, t) - self.f(&xm, t)) / (2.0 * e)));
            hm.set_column(j, &((self.h(&xp, gps) - self.h(&xm, gps)) / (2.0 * e)));
        }
        (a, hm)
    }

    /// Slip ratio (docs/ARCHITECTURE.md §4 convention (w R - u_k) / max(|w R|, |u_k|)) and
    /// slip angle of each wheel from the state's u, v, r and spins. Both
    /// speeds are estimates with noise of a few cm/s: near standstill the
    /// ratio is noise over noise, which is why the controller may not enter
    /// slip mode below `[formation].slip_min_speed`.
    pub(crate) fn slips(&self, x: &DVector<f64>) -> Vec<(f64, f64)> {
        let (u, v, r) = (x[0], x[1], x[2]);
        self.p
            .wheels
            .iter()
            .enumerate()
            .map(|(k, w)| {
                let uk = u - w[1] * r;
                let vk = v + w[0] * r;
                let rim = x[3 + k] * self.p.radius;
                let den = rim.abs().max(uk.abs());
                let s = if den < 1e-6 {
                    0.0
                } else {
                    ((rim - uk) / den).clamp(-2.0, 2.0)
                };
                (s, vk.atan2(uk.abs().max(1e-6)))
            })
            .collect()
    }
}
