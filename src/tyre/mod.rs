//! Tyre-force models: the trait every wheel-ground model implements, the
//! hard-surface models (Magic Formula, Burckhardt), the slip state with a
//! relaxation length, and the surface library read from `terrain/surfaces.toml`.
//!
//! Pure maths on `f64`: nothing here knows rapier.

pub mod hard;
pub mod library;
pub mod memory;
pub mod slip;
pub mod soil;
pub mod soil_library;

pub use hard::{Burckhardt, MagicFormulaBnp};
pub use library::{SurfaceLibrary, SurfaceLibraryError};
pub use slip::SlipState;
pub use soil::{Soil, SoilForces, SoilWheel, WongReece};
pub use soil_library::SoilLibrary;

/// What a tyre model is told about one wheel's contact, in the contact frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TyreContact {
    /// Slip ratio s = (wR - v) / max(|wR|, |v|), in [-2, 2] (docs/ARCHITECTURE.md §4
    /// convention: |s| <= 1 while wR and v share a sign, up to 2 when the
    /// wheel spins against its travel).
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
    /// Direction of travel in [-1, 1]: +1 rolling forward, -1 rolling
    /// backward (the mirrored problem), in between at walking pace and 0 at
    /// rest, where a direction-dependent resistance has no direction to
    /// oppose. The force element sets it from the mean of the hub and rim
    /// speeds; the default is +1, the state tyre laws are published for.
    pub travel: f64,
    /// What the soil ahead of the wheel remembers (virgin by default; hard
    /// ground ignores it).
    pub rut: memory::Rut,
}

impl Default for TyreContact {
    fn default() -> Self {
        Self {
            slip: 0.0,
            slip_angle: 0.0,
            normal_load: 0.0,
            sinkage: 0.0,
            speed: 0.0,
            radius: 0.0,
            width: 0.0,
            travel: 1.0,
            rut: memory::Rut::default(),
        }
    }
}

impl TyreContact {
    /// Sign of the direction of travel (+1 at rest).
    pub fn direction(&self) -> f64 {
        if self.travel < 0.0 { -1.0 } else { 1.0 }
    }

    /// Slip seen in the direction of travel (the mirrored problem's slip
    /// when rolling backward): positive driving, negative braking.
    pub fn travel_slip(&self) -> f64 {
        self.direction() * self.slip
    }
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
    /// Deformable ground: the compaction resistance, N (>= 0), which `fx`
    /// does not include. It opposes travel, never pushes: the force element
    /// applies it against the hub's travel while rolling and, at walking
    /// pace and at rest, as a static resistance to rolling (a Coulomb
    /// torque R x this on the spin, like the tyre's rolling resistance), so a
    /// wheel at rest in its rut is held up to it. 0 on hard ground.
    pub compaction: f64,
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

    /// Deformable ground only: how a rim penetration `penetration` (m,
    /// into the pristine ground) splits between tyre deflection and soil
    /// sinkage, for a tyre of radial stiffness `tyre_stiffness` (N/m) at
    /// slip `slip` over ground with history `rut`: returns the sinkage z
    /// with k (penetration - z) = W_soil(z). Hard ground does not sink: 0.
    fn sinkage(
        &self,
        _penetration: f64,
        _tyre_stiffness: f64,
        _slip: f64,
        _rut: memory::Rut,
    ) -> f64 {
        0.0
    }

    /// Deformable ground that remembers: what a wheel of `width` (m) that
    /// pressed it to `reached` (m) leaves behind. None: the ground springs
    /// back fully (hard ground, soils without rebound parameters).
    fn rut(&self, _reached: f64, _width: f64) -> Option<memory::Rut> {
        None
    }

    /// Whether this is deformable ground (its compaction resistance replaces
    /// the tyre's hard-surface rolling resistance).
    fn deformable(&self) -> bool {
        false
    }
}
