//! One caster's step: a freely swivelling ball on the tyre's radial spring
//! and damper, which on soil sinks as a wheel does and bulldozes.

use crate::math::DVec3;

use crate::robot::{CasterDesc, TyreData};
use crate::terrain::Terrain;
use crate::tyre::{TyreContact, TyreModel};

/// The result of one caster step, world frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CasterStep {
    /// Normal load, N.
    pub load: f64,
    /// Soil sinkage, m (0 on hard ground).
    pub sinkage: f64,
    /// Force on the carrier body at its centre of mass, N.
    pub force: DVec3,
    /// Torque on the carrier body about its centre of mass, N m.
    pub torque: DVec3,
}

/// The ground's force on caster `c` whose ball centre is at `centre` (m)
/// moving at `velocity` (m/s), on a carrier with centre of mass `com` (m);
/// `soil` is the ball's soil law per surface index (`None` on hard ground).
pub fn step(
    c: &CasterDesc,
    tyre: &TyreData,
    centre: DVec3,
    velocity: DVec3,
    com: DVec3,
    terrain: &Terrain,
    soil: &[Option<std::sync::Arc<dyn TyreModel>>],
) -> CasterStep {
    let (hgt, gx, gy) = terrain.grid.height_and_gradient(centre.x, centre.y);
    let n = DVec3::new(-gx, -gy, 1.0).normalize();
    let depth = c.radius - (centre.z - hgt) * n.z;
    // On soil the ball sinks as a wheel does (the tyre spring and the
    // soil in series) and bulldozes: its compaction resistance at
    // zero slip (a swivelling ball rolls free) adds to its rolling
    // resistance.
    let soil = soil[terrain.surfaces.surface_at(centre.x, centre.y) as usize].as_ref();
    let sinkage = match soil {
        Some(m) if depth > 0.0 => m.sinkage(depth, tyre.radial_stiffness, 0.0, Default::default()),
        _ => 0.0,
    };
    let load = if depth > 0.0 {
        (tyre.radial_stiffness * (depth - sinkage) - tyre.radial_damping * velocity.dot(n)).max(0.0)
    } else {
        0.0
    };
    let compaction = match soil {
        Some(m) if load > 0.0 => {
            m.forces(&TyreContact {
                normal_load: load,
                sinkage,
                radius: c.radius,
                ..Default::default()
            })
            .compaction
        }
        _ => 0.0,
    };
    let vt = velocity - n * velocity.dot(n);
    let vs = vt.length();
    // A freely swivelling ball: its resistance opposes the ground
    // velocity, smoothed below the rolling speed (the driven wheels
    // hold the robot at rest).
    let drag = if vs > 1e-9 {
        -vt / vs * ((c.rolling_resistance * load + compaction) * (vs / tyre.rolling_speed).tanh())
    } else {
        DVec3::ZERO
    };
    let force = n * load + drag;
    let p = centre - n * c.radius;
    CasterStep {
        load,
        sinkage,
        force,
        torque: (p - com).cross(force),
    }
}
