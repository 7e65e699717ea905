//! The ground a scenario stands on: the height grid, which surface lies
//! where, and what each surface is (a hard-surface tyre law or a soil), with
//! the soil laws built for each robot's wheel and caster sizes.

use std::sync::Arc;

use crate::robot::RobotDesc;
use crate::scenario::Scenario;
use crate::terrain::{SurfaceMap, Terrain};
use crate::tyre::{Soil, SoilLibrary, SoilWheel, SurfaceLibrary, TyreModel};

use super::super::{SimError, SurfaceKind};

/// The terrain of `s` and what each of its surfaces is: every surface name
/// must be in the surface library or, failing that, the soil library.
pub(super) fn ground(s: &Scenario) -> Result<(Terrain, Vec<SurfaceKind>), SimError> {
    let grid = s.terrain.build(&s.file)?;
    let surfaces = SurfaceMap::with_labels(
        &s.surface,
        &s.file,
        [grid.x0, grid.y0],
        [grid.size_x(), grid.size_y()],
    )?;
    let lib = SurfaceLibrary::load(&s.resolve(&s.surface_library))?;
    let soils = match &s.soil_library {
        Some(p) => Some(SoilLibrary::load(&s.resolve(p))?),
        None => None,
    };
    let kinds = surfaces
        .names
        .iter()
        .map(|n| match (lib.get(n), &soils) {
            (Ok(x), _) => Ok(SurfaceKind::Hard(x.model.clone())),
            (Err(_), Some(sl)) if sl.get(n).is_ok() => {
                Ok(SurfaceKind::Soil(sl.get(n).expect("checked").clone()))
            }
            (Err(e), None) => Err(SimError::from(e)),
            (Err(_), Some(sl)) => Err(SimError::Field(crate::input::Check::new(&s.file).err(
                "surface",
                format!(
                    "names from {} ({}) or {} ({}), got `{n}`",
                    lib.file.display(),
                    lib.names().collect::<Vec<_>>().join(", "),
                    sl.file.display(),
                    sl.names().collect::<Vec<_>>().join(", ")
                ),
            ))),
        })
        .collect::<Result<Vec<_>, _>>()?;
    Ok((Terrain { grid, surfaces }, kinds))
}

/// A soil model built for one wheel size: (soil name, radius, width, model).
pub(super) type SoilCache = Vec<(String, f64, f64, Arc<dyn TyreModel>)>;

/// The tyre model of every surface for one robot's wheels.
pub(super) fn models_for(
    kinds: &[SurfaceKind],
    desc: &RobotDesc,
    cache: &mut SoilCache,
) -> Result<Vec<Arc<dyn TyreModel>>, String> {
    let w0 = &desc.wheels[0];
    kinds
        .iter()
        .map(|k| match k {
            SurfaceKind::Hard(m) => Ok(m.clone()),
            SurfaceKind::Soil(soil) => {
                if desc
                    .wheels
                    .iter()
                    .any(|w| w.radius != w0.radius || w.width != w0.width)
                {
                    return Err(format!(
                        "{}: wheels of one size on soil (terrasim builds one soil table per robot)",
                        desc.file.display()
                    ));
                }
                Ok(soil_model(soil, w0.radius, w0.width, cache))
            }
        })
        .collect()
}

/// Per caster, per surface: the soil's law for the caster ball (`None` on
/// hard ground).
pub(crate) type CasterModels = Vec<Vec<Option<Arc<dyn TyreModel>>>>;

/// Per caster of `desc`, per surface: the soil's law for the caster ball,
/// `None` on hard ground. The ball is taken as a rigid wheel of its radius
/// whose width gives the same front contact area at the static sinkage: a
/// ball sunk z touches a half disc of area pi r z, a wheel of width b about
/// b sqrt(2 r z), so b = pi sqrt(r z / 2), found by iterating the sinkage
/// of the direct Wong-Reece solution at the mean static load per contact.
pub(super) fn caster_models_for(
    kinds: &[SurfaceKind],
    desc: &RobotDesc,
    cache: &mut SoilCache,
) -> CasterModels {
    let load = desc.static_contact_load();
    desc.casters
        .iter()
        .map(|c| {
            kinds
                .iter()
                .map(|k| match k {
                    SurfaceKind::Hard(_) => None,
                    SurfaceKind::Soil(soil) => {
                        let mut b = c.radius;
                        for _ in 0..6 {
                            let m = crate::tyre::WongReece::new(soil.clone(), c.radius, b);
                            match m.sinkage_for_load(load, 0.0) {
                                Some(z) => b = std::f64::consts::PI * (c.radius * z / 2.0).sqrt(),
                                None => break,
                            }
                        }
                        // Rounded so the table cache sees one width per soil.
                        let b = (b * 1e6).round() / 1e6;
                        Some(soil_model(soil, c.radius, b, cache))
                    }
                })
                .collect()
        })
        .collect()
}

/// The tabulated soil model of a wheel size, built once per run.
fn soil_model(soil: &Soil, radius: f64, width: f64, cache: &mut SoilCache) -> Arc<dyn TyreModel> {
    if let Some(m) = cache
        .iter()
        .find(|c| c.0 == soil.name && c.1 == radius && c.2 == width)
    {
        return m.3.clone();
    }
    let m: Arc<dyn TyreModel> = Arc::new(SoilWheel::new(soil.clone(), radius, width));
    cache.push((soil.name.clone(), radius, width, m.clone()));
    m
}
