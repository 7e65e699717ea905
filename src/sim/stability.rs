//! The largest physics step at which a robot's force element stays stable:
//! rapier integrates each body explicitly (symplectic Euler) under terrasim's
//! tyre springs and dampers, and the wheel spin sees the ground torque of
//! the step before. A scenario's `dt` beyond it is substepped (see
//! `World::step`), so the answer stays that of a stable step.
//!
//! The elements, each a linear oscillator or damper taken on its own:
//! - the radial tyre spring and damper of every ground contact against the
//!   body carrying it, in heave (its mass), roll and pitch (its inertia about
//!   its centre of mass, the contacts' levers);
//! - the wheel spin against the tyre's longitudinal slip stiffness through
//!   the relaxation length (I w'' = -R^2 C N / sigma w);
//! - the low-speed damping of the tyre deflection, on the spin and on the body.
//!
//! The soil's series spring is never stiffer than the tyre (the series split:
//! the sinkage is the soil's own, so the contact is the softer of the two); the
//! slip states are exact exponentials; rolling resistance, the speed loop,
//! the hub hold and the pivot limits are implicit. A damped oscillator
//! x'' + 2 z w x' + w^2 x = 0 under explicit Euler is stable for
//! dt < (2 / w) (sqrt(1 + z^2) - z); the stable step is half the smallest of
//! these, for the coupling the elements taken one by one leave out
//! (measured on robot.urdf: runs agree to 0.01 % up to 4 ms and fail at
//! 5 ms; this gives 2.07 ms).

use std::sync::Arc;

use crate::robot::RobotDesc;
use crate::tyre::{TyreContact, TyreModel};

/// The stable step of one robot and the element that sets it.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct StableStep {
    /// Largest stable physics step, s (already halved for margin).
    pub dt: f64,
    /// Which element sets it, in words.
    pub element: String,
}

/// Explicit-Euler limit of a damped oscillator with natural frequency `w`
/// (rad/s) and damping ratio `z`, s.
fn oscillator_limit(w: f64, z: f64) -> f64 {
    if w <= 0.0 {
        return f64::INFINITY;
    }
    2.0 / w * ((1.0 + z * z).sqrt() - z)
}

/// Explicit limit of a pure damper of rate `rate` (1/s): dt < 2 / rate.
fn damper_limit(rate: f64) -> f64 {
    if rate <= 0.0 {
        f64::INFINITY
    } else {
        2.0 / rate
    }
}

/// Longitudinal slip stiffness of a ground law at `load`, (dFx/ds) / Fz at
/// zero slip in forward travel, by a central difference.
fn slip_stiffness(m: &dyn TyreModel, load: f64, radius: f64, width: f64, k_tyre: f64) -> f64 {
    let sinkage = m.sinkage(2.0 * load / k_tyre, k_tyre, 0.0, Default::default());
    let at = |s: f64| {
        m.forces(&TyreContact {
            slip: s,
            normal_load: load,
            sinkage,
            radius,
            width,
            ..Default::default()
        })
        .fx
    };
    let h = 1e-3;
    ((at(h) - at(-h)) / (2.0 * h * load)).abs()
}

/// The stable physics step of robot `desc` on the ground laws `models`.
pub(crate) fn stable_step(desc: &RobotDesc, models: &[Arc<dyn TyreModel>]) -> StableStep {
    let t = &desc.tyre;
    let static_load = desc.static_contact_load();
    // Load transfer, bumps: up to twice the static load on one contact.
    let peak_load = 2.0 * static_load;
    let mut best = (f64::INFINITY, String::from("nothing"));
    let mut consider = |dt: f64, what: String| {
        if dt < best.0 {
            best = (dt, what);
        }
    };
    for (b, body) in desc.bodies.iter().enumerate() {
        let levers: Vec<[f64; 2]> = desc
            .wheels
            .iter()
            .filter(|w| w.body == b)
            .map(|w| [w.centre.x - body.com.x, w.centre.y - body.com.y])
            .chain(
                desc.casters
                    .iter()
                    .filter(|c| c.body == b)
                    .map(|c| [c.centre.x - body.com.x, c.centre.y - body.com.y]),
            )
            .collect();
        if levers.is_empty() {
            continue;
        }
        let n = levers.len() as f64;
        let (k, c) = (t.radial_stiffness, t.radial_damping);
        let modes = [
            ("heave", body.mass, n, n),
            (
                "roll",
                body.inertia.x_axis.x,
                levers.iter().map(|l| l[1] * l[1]).sum::<f64>(),
                levers.iter().map(|l| l[1] * l[1]).sum::<f64>(),
            ),
            (
                "pitch",
                body.inertia.y_axis.y,
                levers.iter().map(|l| l[0] * l[0]).sum::<f64>(),
                levers.iter().map(|l| l[0] * l[0]).sum::<f64>(),
            ),
        ];
        for (mode, inertia, ks, cs) in modes {
            if inertia <= 0.0 || ks <= 0.0 {
                continue;
            }
            let (kk, cc) = (k * ks, c * cs);
            let w = (kk / inertia).sqrt();
            let z = cc / (2.0 * (kk * inertia).sqrt());
            consider(
                oscillator_limit(w, z),
                format!(
                    "the tyres' radial spring and damper of `{}` in {mode}",
                    body.name
                ),
            );
        }
        // The low-speed damper of the tyre deflection, on the body.
        let c_low = t.low_speed_damping * peak_load / static_load * n;
        consider(
            damper_limit(c_low / body.mass),
            format!("the low-speed tyre damping on `{}`", body.name),
        );
    }
    for w in &desc.wheels {
        let iw = w.spin_inertia;
        let r2 = w.radius * w.radius;
        let c = models
            .iter()
            .map(|m| {
                slip_stiffness(
                    m.as_ref(),
                    static_load,
                    w.radius,
                    w.width,
                    t.radial_stiffness,
                )
            })
            .fold(0.0, f64::max);
        let wn = (r2 * c * peak_load / (iw * t.relaxation_length)).sqrt();
        consider(
            oscillator_limit(wn, 0.0),
            format!("the spin of `{}` against the tyre's slip stiffness", w.link),
        );
        let c_low = t.low_speed_damping * peak_load / static_load;
        consider(
            damper_limit(r2 * c_low / iw),
            format!("the low-speed tyre damping on the spin of `{}`", w.link),
        );
    }
    StableStep {
        dt: 0.5 * best.0,
        element: best.1,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn oscillator_limit_matches_the_explicit_euler_root() {
        // Undamped: 2 / w. Critically damped: (2 / w)(sqrt 2 - 1).
        assert!((oscillator_limit(100.0, 0.0) - 0.02).abs() < 1e-15);
        assert!((oscillator_limit(100.0, 1.0) - 0.02 * (2f64.sqrt() - 1.0)).abs() < 1e-15);
        // Check the damped case against the eigenvalues of the step matrix
        // of symplectic Euler (v += (-w^2 x - 2 z w v) dt; x += v dt): at the
        // limit the largest |eigenvalue| is 1, just below it < 1.
        let (w, z) = (200.0, 1.0);
        let dt = oscillator_limit(w, z);
        let radius = |dt: f64| {
            // [v; x] -> [[1 - 2 z w dt, -w^2 dt], [dt (1 - 2 z w dt), 1 - w^2 dt^2]]
            let a = 1.0 - 2.0 * z * w * dt;
            let (m00, m01, m10, m11) = (a, -w * w * dt, dt * a, 1.0 - w * w * dt * dt);
            let tr = m00 + m11;
            let det = m00 * m11 - m01 * m10;
            let disc = tr * tr - 4.0 * det;
            if disc >= 0.0 {
                ((tr.abs() + disc.sqrt()) / 2.0).max(((tr - disc.sqrt()) / 2.0).abs())
            } else {
                det.sqrt()
            }
        };
        assert!(radius(0.99 * dt) < 1.0, "{}", radius(0.99 * dt));
        assert!(radius(1.01 * dt) > 1.0, "{}", radius(1.01 * dt));
    }
}
