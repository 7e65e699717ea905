//! The number types of the simulation, in one place.
//!
//! The 3D vector and matrix types of every pure model are glam's f64 types,
//! as rapier re-exports them (so the models and rapier share one glam),
//! named here so that no pure model imports rapier itself.
//!
//! [`Real`] is the floating-point type of the rigid bodies: every position,
//! velocity, pose and force that rapier integrates. rapier3d is built as its
//! f64 crate (`rapier3d-f64`, with `parry3d-f64`): a position at 10 km then
//! holds 1.8e-12 m, so a robot's per-step motion (0.1 mm at 0.75 m/s and a
//! 0.125 ms solver step) keeps its digits at any distance a map gives (UTM
//! northings are ~5e6 m: 9.3e-10 m). In f32 the same position held 0.98 mm
//! and a robot 10 km out stood still while its wheels turned.

pub(crate) use rapier3d::glamx::{DMat3, DVec2, DVec3};

/// The rigid bodies' number type (rapier's own `Real`).
pub(crate) type Real = rapier3d::math::Real;

// The state path is double precision: this only compiles while the rigid
// bodies' type is f64 itself (built against rapier3d's f32 crate it fails at
// compile time, not at run time).
const _: fn(Real) -> f64 = |x| x;
