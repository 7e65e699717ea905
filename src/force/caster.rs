//! One caster's step: a freely swivelling ball on the tyre's radial spring
//! and damper, which on soil sinks as a wheel does and bulldozes.

use crate::math::DVec3;

use crate::robot::{CasterDesc, TyreData};
use crate::terrain::Ground;
use crate::tyre::{TyreContact, TyreModel};

/// The result of one caster step, world frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct CasterStep {
    /// Normal load, N.
    pub load: f64,
    /// Soil sinkage, m (0 on hard ground).
    pub sinkage: f64,
    /// Force on the carrier body at its centre of mass, N.
    pub force: DVec3,
    /// Torque on the carrier body about its centre of mass, N m.
    pub torque: DVec3,
    /// What the ball pressed into deformable soil this tick.
    pub imprint: Option<crate::terrain::ruts::Imprint>,
}

/// The ground's force on caster `c` whose ball centre is at `centre` (m)
/// moving at `velocity` (m/s), on a carrier with centre of mass `com` (m);
/// `soil` is the ball's soil law per surface index (`None` on hard ground).
/// On deformable soil the ball reads the ruts ahead of it and presses its
/// own (`last`: its lowest point's last position on soil).
#[allow(clippy::too_many_arguments)]
pub(crate) fn step(
    c: &CasterDesc,
    tyre: &TyreData,
    centre: DVec3,
    velocity: DVec3,
    com: DVec3,
    ground: Ground,
    soil: &[Option<std::sync::Arc<dyn TyreModel>>],
    last: &mut Option<[f64; 2]>,
) -> CasterStep {
    let (hgt, gx, gy) = ground.terrain.grid.height_and_gradient(centre.x, centre.y);
    let n = DVec3::new(-gx, -gy, 1.0).normalize();
    let depth = c.radius - (centre.z - hgt) * n.z;
    // On soil the ball sinks as a wheel does (the tyre spring and the
    // soil in series) and bulldozes: its compaction resistance at
    // zero slip (a swivelling ball rolls free) adds to its rolling
    // resistance.
    let soil = soil[ground.terrain.surfaces.surface_at(centre.x, centre.y) as usize].as_ref();
    let vt = velocity - n * velocity.dot(n);
    let vs = vt.length();
    // The ball's footprint is as wide as its chord at the penetration.
    let footprint = 2.0 * (2.0 * c.radius * depth.max(0.0)).sqrt();
    let bottom = centre - n * c.radius;
    let heading = if vs > 1e-9 { vt / vs } else { DVec3::X };
    let lateral = n.cross(heading);
    let ruts = ground.ruts.filter(|_| soil.is_some());
    let rut = match ruts {
        Some(m) => super::wheel::rut_ahead(m, bottom, heading, lateral, depth, c.radius, footprint),
        None => Default::default(),
    };
    let sinkage = match soil {
        Some(m) if depth > 0.0 => m.sinkage(depth, tyre.radial_stiffness, 0.0, rut),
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
                rut,
                ..Default::default()
            })
            .compaction
        }
        _ => 0.0,
    };
    let pressed = match (ruts, soil) {
        (Some(_), Some(m)) if load > 0.0 && sinkage > 0.0 => m.rut(sinkage, footprint),
        _ => None,
    };
    let imprint = match pressed {
        Some(r) => Some(super::wheel::sweep(last, bottom, lateral, footprint, r)),
        None => {
            *last = None;
            None
        }
    };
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
        imprint,
    }
}
