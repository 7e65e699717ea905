//! The constant-gain EKBF against independent references: a two-state
//! wheel whose steady-state gain is computed here by plain scalar Riccati
//! iteration, and convergence of the full planar filter with zero noise.

use nalgebra::{DMatrix, DVector};
use terrasim::estimate::gain::{FilterModel, Noise, compute};
use terrasim::estimate::{Ekbf, Formulation, Model, PlanarParams};

/// omega' = (T - R F) / Iw, F' = white noise; z = omega.
struct Wheel {
    r: f64,
    iw: f64,
}

impl FilterModel for Wheel {
    fn n(&self) -> usize {
        2
    }
    fn m(&self, _gps: bool) -> usize {
        1
    }
    fn predict(&self, x: &DVector<f64>, u: &[f64], dt: f64) -> DVector<f64> {
        DVector::from_vec(vec![x[0] + dt * (u[0] - self.r * x[1]) / self.iw, x[1]])
    }
    fn measure(&self, x: &DVector<f64>, _gps: bool) -> DVector<f64> {
        DVector::from_vec(vec![x[0]])
    }
    fn linearise(&self, _x: &DVector<f64>, _u: &[f64], _gps: bool) -> (DMatrix<f64>, DMatrix<f64>) {
        (
            DMatrix::from_row_slice(2, 2, &[0.0, -self.r / self.iw, 0.0, 0.0]),
            DMatrix::from_row_slice(1, 2, &[1.0, 0.0]),
        )
    }
}

#[test]
fn toy_wheel_gain_equals_an_independent_scalar_riccati_iteration() {
    let (r, iw, dt, q, sigma2): (f64, f64, f64, f64, f64) = (0.075, 0.005, 0.01, 50.0, 0.351);
    let c = r / iw;
    // Independent reference: A = [[0, -c], [0, 0]] is nilpotent, so
    // Phi = I + A dt exactly and Van Loan's integral has the closed form
    // Qd = q [[c^2 dt^3 / 3, -c dt^2 / 2], [-c dt^2 / 2, dt]].
    let phi = [[1.0, -c * dt], [0.0, 1.0]];
    let qd = [
        [q * c * c * dt.powi(3) / 3.0, -q * c * dt * dt / 2.0],
        [-q * c * dt * dt / 2.0, q * dt],
    ];
    let mut p = [[1.0, 0.0], [0.0, 100.0]];
    let mut k = [0.0, 0.0];
    for _ in 0..20_000 {
        // P- = Phi P Phi' + Qd
        let mut pm = [[0.0; 2]; 2];
        for i in 0..2 {
            for j in 0..2 {
                let mut s = qd[i][j];
                for a in 0..2 {
                    for b in 0..2 {
                        s += phi[i][a] * p[a][b] * phi[j][b];
                    }
                }
                pm[i][j] = s;
            }
        }
        // H = [1, 0]: K = P-[:, 0] / (P-[0][0] + sigma2), P+ = (I - K H) P-.
        let s = pm[0][0] + sigma2;
        k = [pm[0][0] / s, pm[1][0] / s];
        p = [
            [(1.0 - k[0]) * pm[0][0], (1.0 - k[0]) * pm[0][1]],
            [pm[1][0] - k[1] * pm[0][0], pm[1][1] - k[1] * pm[0][1]],
        ];
    }
    let data = (0..20_000).map(|_| (vec![0.5], DVector::from_vec(vec![0.0])));
    let res = compute(
        &Wheel { r, iw },
        &Noise {
            q: vec![0.0, q],
            r: vec![sigma2],
        },
        dt,
        1,
        DVector::zeros(2),
        DMatrix::from_diagonal(&DVector::from_vec(vec![1.0, 100.0])),
        data,
        1e-12,
    );
    let kk = &res.gains[0];
    // Same maths, different code (Joseph form, Van Loan via expm): agreement
    // to 1e-9 relative is rounding, not tuning.
    for (i, want) in k.iter().enumerate() {
        assert!(
            (kk[(i, 0)] - want).abs() <= 1e-9 * want.abs(),
            "K[{i}] = {} vs independent {want}",
            kk[(i, 0)]
        );
    }
    assert!(res.converged, "change {}", res.change);
}

fn robot_model(order: usize) -> Model {
    Model {
        p: PlanarParams {
            mass: 10.0,
            izz: 0.24,
            yaw_damping: 0.1,
            wheels: vec![
                [0.175, 0.22],
                [0.175, -0.22],
                [-0.175, 0.22],
                [-0.175, -0.22],
            ],
            radius: 0.075,
            spin_inertia: 0.005,
            viscous_damping: 1e-4,
        },
        formulation: Formulation::Hard,
        order,
    }
}

#[test]
fn with_zero_noise_and_the_right_model_the_filter_converges_from_a_wrong_start() {
    // Truth: the filter's own model with constant forces (a random walk with
    // no noise): front wheels pulling 0.5 N, rear 0.3 N, no lateral force, the
    // torques spinning each wheel up with the body (T = R Fx + Iw a / R),
    // measured exactly (GPS every 100 samples). The filter starts with u off
    // by 1 m/s and every force zero; 60 s (u is corrected only by the 1 Hz
    // GPS speed, variance 0.8: its error decays over ~10 s).
    for order in [1, 2] {
        let m = robot_model(order);
        let n = m.n();
        let f0 = m.force0();
        let mut truth = DVector::zeros(n);
        truth[0] = 2.0;
        for k in 0..4 {
            truth[3 + k] = 2.0 / 0.075 * 1.05;
        }
        let forces = [0.5, 0.5, 0.3, 0.3, 0.0, 0.0];
        for (i, f) in forces.iter().enumerate() {
            truth[f0 + i] = *f;
        }
        let a = 1.6 / 10.0;
        let t: Vec<f64> = forces[..4]
            .iter()
            .map(|f| 0.075 * f + 0.005 * a / 0.075)
            .collect();
        let dt = 0.01;
        let mut xs = Vec::new();
        let mut x = truth.clone();
        for i in 0..6000 {
            xs.push((t.to_vec(), m.h(&x, i % 100 == 0)));
            x = m.step(&x, &t, dt);
        }
        // Gain designed with nominal (non-zero) noise along the same run.
        let mut q = vec![0.1; n];
        for v in q.iter_mut().skip(f0) {
            *v = if order == 1 { 50.0 } else { 500.0 };
        }
        let noise = Noise {
            q,
            r: vec![1.35e-4, 0.351, 0.351, 0.351, 0.351, 6e-4, 6e-4, 0.8],
        };
        let res = compute(
            &m,
            &noise,
            dt,
            100,
            truth.clone(),
            DMatrix::identity(n, n),
            xs.clone().into_iter(),
            1e-6,
        );
        let mut x0 = truth.clone();
        x0[0] -= 1.0;
        for i in 0..6 {
            x0[f0 + i] = 0.0;
        }
        if order == 2 {
            for i in 0..6 {
                x0[f0 + 6 + i] = 0.0;
            }
        }
        let mut ekbf = Ekbf::new(m.clone(), res.gains.clone(), x0, dt);
        let mut x = truth.clone();
        for (i, (u, _)) in xs.iter().enumerate() {
            x = m.step(&x, u, dt);
            ekbf.update(u, &m.h(&x, (i + 1) % 100 == 0));
        }
        // Converged. With zero noise the error left after 60 s is the GPS
        // loop's decay: measured 7e-10 m/s in u and 1e-14 N in the forces
        // (both orders). The bounds are ~1000x that, so any bias a wrong
        // model term leaves in the steady state fails them.
        assert!(
            (ekbf.x[0] - x[0]).abs() < 1e-6,
            "order {order}: u {} vs {}",
            ekbf.x[0],
            x[0]
        );
        for i in 0..6 {
            assert!(
                (ekbf.x[f0 + i] - x[f0 + i]).abs() < 1e-9,
                "order {order}: force {i}: {} vs {}",
                ekbf.x[f0 + i],
                x[f0 + i]
            );
        }
    }
}

#[test]
fn odometry_pulls_u_to_the_rim_speed_only_while_the_wheels_roll() {
    // u = 1 m/s, every wheel at 2 m/s rim speed (26.67 rad/s at r 0.075):
    // with small torques and forces one aid step closes `gain` of the gap;
    // with a large torque, or a large estimated force (a wheel spinning up
    // or locked), it leaves u alone.
    let m = robot_model(1);
    let n = m.n();
    let f0 = m.force0();
    let mut x = DVector::zeros(n);
    x[0] = 1.0;
    for k in 0..4 {
        x[3 + k] = 2.0 / 0.075;
    }
    let filter =
        |x: &DVector<f64>| Ekbf::new(m.clone(), vec![DMatrix::zeros(n, 8)], x.clone(), 0.01);
    let mut f = filter(&x);
    f.aid_with_odometry(&[0.05; 4], 0.1, 0.25);
    assert!((f.x[0] - 1.25).abs() < 1e-12, "{}", f.x[0]);
    let mut f = filter(&x);
    f.aid_with_odometry(&[0.05, 0.05, 0.3, 0.05], 0.1, 0.25);
    assert_eq!(f.x[0], 1.0);
    x[f0 + 2] = 3.0; // 3 N x 0.075 m = 0.225 N m > 0.1
    let mut f = filter(&x);
    f.aid_with_odometry(&[0.05; 4], 0.1, 0.25);
    assert_eq!(f.x[0], 1.0);
}
