//! Tyre-force models: the trait every wheel-ground model implements, the
//! hard-surface models (Magic Formula, Burckhardt), the slip state with a
//! relaxation length, and the surface library read from `terrain/surfaces.toml`.
//!
//! Pure maths on `f64`: nothing here knows rapier.

pub mod hard;
pub mod library;
pub mod slip;
pub mod soil;
pub mod soil_library;

pub use hard::{Burckhardt, MagicFormulaBnp};
pub use library::{SurfaceLibrary, SurfaceLibraryError};
pub use slip::SlipState;
pub use soil::{Soil, SoilWheel, WheelSoil, WongReece};
pub use soil_library::SoilLibrary;

/// What a tyre model is told about one wheel's contact, in the contact frame.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct TyreContact {
    /// Slip ratio s = (wR - v) / max(|wR|, |v|), in [-1, 1] (DESIGN.md convention).
    pub slip: f64,
    /// Slip angle a = atan2(v_lat, |v_long|) of the rim contact velocity, rad.
    pub slip_angle: f64,
    /// Normal load carried by the tyre, N (>= 0).
    pub normal_load: f64,
    /// Soil sinkage under the wheel, m (0 on hard ground).
    pub sinkage: f64,
    /// Forward speed of the wheel centre over ground, m/s.
    pub speed: f64,
    /// Wheel radius, m.
    pub radius: f64,
    /// Wheel width, m.
    pub width: f64,
}

/// Forces a tyre model returns, in the contact frame.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct TyreForces {
    /// Longitudinal force along the wheel heading, N (positive forward).
    pub fx: f64,
    /// Lateral force, N (positive to the wheel's left; opposes the slip angle).
    pub fy: f64,
    /// Normal load the ground carries, N (hard ground: the tyre's own load).
    pub fz: f64,
    /// Torque the ground exerts against the wheel's spin, N m (hard ground: fx R).
    pub resistive_torque: f64,
}

/// A wheel-ground force law: slip, slip angle, load (and, on soil, sinkage) in;
/// forces and the resistive torque about the axle out.
pub trait TyreModel: std::fmt::Debug + Send + Sync {
    /// Evaluate the forces for one contact.
    fn forces(&self, c: &TyreContact) -> TyreForces;

    /// Longitudinal slip of the force peak at the given load (the slip
    /// controller's natural set-point), or `None` if the curve has no peak.
    fn peak_slip(&self, normal_load: f64) -> Option<f64>;

    /// Deformable ground only: the slip of maximum tractive efficiency
    /// eta = DP v / (T w) = DP R (1 - s) / T at the given load, and the
    /// resistive torque there (N m): the slip controller's set-point and
    /// engagement torque where the force has no peak. `None` on hard ground.
    fn efficiency_point(&self, _normal_load: f64, _radius: f64) -> Option<(f64, f64)> {
        None
    }

    /// Deformable ground only: how a rim penetration `penetration` (m) splits
    /// between tyre deflection and soil sinkage, for a tyre of radial
    /// stiffness `tyre_stiffness` (N/m) at slip `slip`: returns the sinkage z
    /// with k (penetration - z) = W_soil(z). Hard ground does not sink: 0.
    fn sinkage(&self, _penetration: f64, _tyre_stiffness: f64, _slip: f64) -> f64 {
        0.0
    }

    /// Whether this is deformable ground (its compaction resistance replaces
    /// the tyre's hard-surface rolling resistance).
    fn deformable(&self) -> bool {
        false
    }
}
