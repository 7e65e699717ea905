//! The surface library: named hard-surface tyre laws read from
//! `terrain/surfaces.toml`, each with its published source.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use serde::Deserialize;

use super::{Burckhardt, MagicFormulaBnp, TyreModel};

/// Errors reading a surface or soil library.
#[derive(Debug, thiserror::Error)]
pub enum SurfaceLibraryError {
    /// The file could not be read, or its TOML did not parse or match the
    /// schema (the parser's message names the key and line).
    #[error(transparent)]
    Read(#[from] crate::input::ReadError),
    /// A value is outside its physical range.
    #[error("{file}: entry `{entry}`, field `{field}`: {expected}, got {value}")]
    Value {
        /// Path of the library file.
        file: PathBuf,
        /// Entry (surface or soil) name.
        entry: String,
        /// Field name.
        field: String,
        /// What was expected.
        expected: String,
        /// Value found.
        value: f64,
    },
    /// A scenario asked for an entry the library does not have.
    #[error("{file}: unknown name `{name}`; the library has: {known}")]
    Unknown {
        /// Path of the library file.
        file: PathBuf,
        /// Requested name.
        name: String,
        /// Comma-separated list of known names.
        known: String,
    },
}

#[derive(Debug, Deserialize)]
#[serde(remote = "Self", deny_unknown_fields)]
enum SurfaceSpec {
    #[serde(rename = "burckhardt")]
    Burckhardt {
        c1: f64,
        c2: f64,
        c3: f64,
        #[allow(dead_code)]
        source: String,
        #[serde(default)]
        #[allow(dead_code)]
        note: Option<String>,
    },
    #[serde(rename = "magic_formula_bnp")]
    MagicFormulaBnp {
        friction_ratio: f64,
        #[allow(dead_code)]
        source: String,
        #[serde(default)]
        #[allow(dead_code)]
        note: Option<String>,
    },
}

crate::input::deserialize_by_tag!(SurfaceSpec, "model");

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct LibraryFile {
    surface: BTreeMap<String, SurfaceSpec>,
}

/// The check of one library entry's values: `check(field, v, ok, expected)`
/// is `Ok` if `ok` holds and `v` is finite, else the error naming the file,
/// the entry and the field. Shared by the surface and soil libraries.
pub(crate) fn entry_check(
    path: &Path,
    entry: String,
) -> impl Fn(&str, f64, bool, &str) -> Result<(), SurfaceLibraryError> + '_ {
    move |field, v, ok, expected| {
        if ok && v.is_finite() {
            Ok(())
        } else {
            Err(SurfaceLibraryError::Value {
                file: path.to_path_buf(),
                entry: entry.clone(),
                field: field.into(),
                expected: expected.into(),
                value: v,
            })
        }
    }
}

/// One named surface of the library.
#[derive(Clone, Debug)]
pub struct Surface {
    /// Name in the library.
    pub name: String,
    /// Its tyre law.
    pub model: Arc<dyn TyreModel>,
}

/// All surfaces of one library file.
#[derive(Clone, Debug)]
pub struct SurfaceLibrary {
    /// Where the library came from (for error messages).
    pub file: PathBuf,
    surfaces: BTreeMap<String, Surface>,
}

impl SurfaceLibrary {
    /// Read and validate a library file.
    pub fn load(path: &Path) -> Result<Self, SurfaceLibraryError> {
        Self::parse(&crate::input::read_text(path, "library")?, path)
    }

    /// Parse library text; `path` names it in errors.
    pub fn parse(text: &str, path: &Path) -> Result<Self, SurfaceLibraryError> {
        let file: LibraryFile = crate::input::parse_toml(text, path)?;
        let mut surfaces = BTreeMap::new();
        for (name, spec) in file.surface {
            let check = entry_check(path, name.clone());
            let model: Arc<dyn TyreModel> = match spec {
                SurfaceSpec::Burckhardt { c1, c2, c3, .. } => {
                    check(
                        "c1",
                        c1,
                        c1 > 0.0 && c1 < 3.0,
                        "a saturation value in (0, 3)",
                    )?;
                    check("c2", c2, c2 > 0.0, "a positive rise rate")?;
                    check("c3", c3, c3 >= 0.0, "a non-negative decay")?;
                    Arc::new(Burckhardt { c1, c2, c3 })
                }
                SurfaceSpec::MagicFormulaBnp { friction_ratio, .. } => {
                    check(
                        "friction_ratio",
                        friction_ratio,
                        friction_ratio > 0.0 && friction_ratio <= 2.0,
                        "a friction ratio in (0, 2]",
                    )?;
                    Arc::new(MagicFormulaBnp::bnp1987(friction_ratio))
                }
            };
            surfaces.insert(name.clone(), Surface { name, model });
        }
        Ok(Self {
            file: path.to_path_buf(),
            surfaces,
        })
    }

    /// Look a surface up by name.
    pub fn get(&self, name: &str) -> Result<&Surface, SurfaceLibraryError> {
        self.surfaces
            .get(name)
            .ok_or_else(|| SurfaceLibraryError::Unknown {
                file: self.file.clone(),
                name: name.into(),
                known: self.names().collect::<Vec<_>>().join(", "),
            })
    }

    /// Names of all surfaces, sorted.
    pub fn names(&self) -> impl Iterator<Item = &str> {
        self.surfaces.keys().map(String::as_str)
    }
}
