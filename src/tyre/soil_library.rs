//! The soil library: named Bekker-Wong parameter sets read from
//! `terrain/soils.toml` (published units in the field names, SI on load).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::Deserialize;

use super::SurfaceLibraryError as LibraryError;
use super::soil::Soil;

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
#[allow(non_snake_case)]
struct SoilSpec {
    n: f64,
    kc_kN: f64,
    kphi_kN: f64,
    c_kPa: f64,
    phi_deg: f64,
    K_m: f64,
    Ky_m: f64,
    c1: f64,
    c2: f64,
    /// Unloading-reloading stiffness k_u = k0 + A_u z_u: k0 in kN/m^3 ...
    #[serde(default)]
    k0_kN: Option<f64>,
    /// ... and A_u in kN/m^4 (Wong's units).
    #[serde(default)]
    Au_kN: Option<f64>,
    #[allow(dead_code)]
    source: String,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct SoilFile {
    soil: BTreeMap<String, SoilSpec>,
}

/// All soils of one library file.
#[derive(Clone, Debug)]
pub struct SoilLibrary {
    /// Where it came from.
    pub file: PathBuf,
    soils: BTreeMap<String, Soil>,
}

impl SoilLibrary {
    /// Read and validate a soil library.
    pub fn load(path: &Path) -> Result<Self, LibraryError> {
        Self::parse(&crate::input::read_text(path, "library")?, path)
    }

    /// Parse library text; `path` names it in errors.
    pub fn parse(text: &str, path: &Path) -> Result<Self, LibraryError> {
        let f: SoilFile = crate::input::parse_toml(text, path)?;
        let mut soils = BTreeMap::new();
        for (name, s) in f.soil {
            let check = super::library::entry_check(path, name.clone());
            check("n", s.n, s.n > 0.0, "a sinkage exponent > 0")?;
            check(
                "kc_kN",
                s.kc_kN,
                s.kc_kN >= 0.0,
                "a cohesive modulus >= 0 in kN/m^(n+1)",
            )?;
            check(
                "kphi_kN",
                s.kphi_kN,
                s.kphi_kN > 0.0,
                "a frictional modulus > 0 in kN/m^(n+2)",
            )?;
            check("c_kPa", s.c_kPa, s.c_kPa >= 0.0, "a cohesion >= 0 in kPa")?;
            check(
                "phi_deg",
                s.phi_deg,
                (0.0..=60.0).contains(&s.phi_deg),
                "a friction angle in 0-60 deg",
            )?;
            check(
                "K_m",
                s.K_m,
                s.K_m > 0.0,
                "a shear deformation modulus > 0 in m",
            )?;
            check(
                "Ky_m",
                s.Ky_m,
                s.Ky_m > 0.0,
                "a shear deformation modulus > 0 in m",
            )?;
            check(
                "c1",
                s.c1,
                (0.0..=1.0).contains(&s.c1),
                "a coefficient in 0-1",
            )?;
            check(
                "c2",
                s.c2,
                (0.0..=1.0).contains(&s.c2),
                "a coefficient in 0-1",
            )?;
            let rebound = match (s.k0_kN, s.Au_kN) {
                (None, None) => None,
                (k0, au) => {
                    let (k0, au) = (k0.unwrap_or(0.0), au.unwrap_or(0.0));
                    check("k0_kN", k0, k0 >= 0.0, "a stiffness >= 0 in kN/m^3")?;
                    check("Au_kN", au, au >= 0.0, "a stiffness rate >= 0 in kN/m^4")?;
                    check(
                        "k0_kN",
                        k0 + au,
                        k0 + au > 0.0,
                        "k0_kN or Au_kN > 0 (both 0: the soil never unloads)",
                    )?;
                    Some(crate::tyre::memory::Rebound {
                        k0: k0 * 1e3,
                        a_u: au * 1e3,
                    })
                }
            };
            soils.insert(
                name.clone(),
                Soil {
                    name,
                    n: s.n,
                    kc: s.kc_kN * 1e3,
                    kphi: s.kphi_kN * 1e3,
                    cohesion: s.c_kPa * 1e3,
                    phi: s.phi_deg.to_radians(),
                    k_shear: s.K_m,
                    k_lateral: s.Ky_m,
                    c1: s.c1,
                    c2: s.c2,
                    rebound,
                },
            );
        }
        Ok(Self {
            file: path.to_path_buf(),
            soils,
        })
    }

    /// Look a soil up by name.
    pub fn get(&self, name: &str) -> Result<&Soil, LibraryError> {
        self.soils.get(name).ok_or_else(|| LibraryError::Unknown {
            file: self.file.clone(),
            name: name.into(),
            known: self.names().collect::<Vec<_>>().join(", "),
        })
    }

    /// Names, sorted.
    pub fn names(&self) -> impl Iterator<Item = &str> {
        self.soils.keys().map(String::as_str)
    }
}
