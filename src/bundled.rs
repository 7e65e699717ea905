//! The bundled data built into the binary: the robot URDFs, terrain and
//! soil libraries, every bundled scenario with its gain files, and the
//! regression suite with its goldens (~1.7 MB). A binary installed away
//! from its source tree (`cargo install`) finds them here: [`root`]
//! extracts them once into the cache, and `terrasim init DIR` writes them
//! where a user wants to edit them.
//!
//! Where the data is looked for, first hit wins: `$TERRASIM_DATA`; the
//! working folder if it holds `robot.urdf`; the source tree the binary was
//! built from, if it still exists; the built-in copy (also forced by
//! `TERRASIM_BUNDLED=embedded`).

use std::path::{Path, PathBuf};

/// Every bundled file: path relative to the data root, contents.
pub const FILES: &[(&str, &[u8])] = &[
    ("robot.urdf", include_bytes!("../robot.urdf")),
    ("robot_2wd.urdf", include_bytes!("../robot_2wd.urdf")),
    (
        "regress/bundled.toml",
        include_bytes!("../regress/bundled.toml"),
    ),
    (
        "regress/golden/asphalt_to_clay.json",
        include_bytes!("../regress/golden/asphalt_to_clay.json"),
    ),
    (
        "regress/golden/bumps_2wd.json",
        include_bytes!("../regress/golden/bumps_2wd.json"),
    ),
    (
        "regress/golden/bumps_4wd.json",
        include_bytes!("../regress/golden/bumps_4wd.json"),
    ),
    (
        "regress/golden/dem_utm.json",
        include_bytes!("../regress/golden/dem_utm.json"),
    ),
    (
        "regress/golden/fig10_off.json",
        include_bytes!("../regress/golden/fig10_off.json"),
    ),
    (
        "regress/golden/fig10_off_robust.json",
        include_bytes!("../regress/golden/fig10_off_robust.json"),
    ),
    (
        "regress/golden/fig10_on.json",
        include_bytes!("../regress/golden/fig10_on.json"),
    ),
    (
        "regress/golden/fig10_on_robust.json",
        include_bytes!("../regress/golden/fig10_on_robust.json"),
    ),
    (
        "regress/golden/fig10_on_ekbf.json",
        include_bytes!("../regress/golden/fig10_on_ekbf.json"),
    ),
    (
        "regress/golden/fig4_high.json",
        include_bytes!("../regress/golden/fig4_high.json"),
    ),
    (
        "regress/golden/fig4_low.json",
        include_bytes!("../regress/golden/fig4_low.json"),
    ),
    (
        "regress/golden/fig5_high.json",
        include_bytes!("../regress/golden/fig5_high.json"),
    ),
    (
        "regress/golden/fig5_low.json",
        include_bytes!("../regress/golden/fig5_low.json"),
    ),
    (
        "regress/golden/fig5_low_ekbf.json",
        include_bytes!("../regress/golden/fig5_low_ekbf.json"),
    ),
    (
        "regress/golden/fig6_longitudinal.json",
        include_bytes!("../regress/golden/fig6_longitudinal.json"),
    ),
    (
        "regress/golden/fig7_turning.json",
        include_bytes!("../regress/golden/fig7_turning.json"),
    ),
    (
        "regress/golden/fig8_clay.json",
        include_bytes!("../regress/golden/fig8_clay.json"),
    ),
    (
        "regress/golden/fig9_off.json",
        include_bytes!("../regress/golden/fig9_off.json"),
    ),
    (
        "regress/golden/fig9_off_robust.json",
        include_bytes!("../regress/golden/fig9_off_robust.json"),
    ),
    (
        "regress/golden/fig9_on.json",
        include_bytes!("../regress/golden/fig9_on.json"),
    ),
    (
        "regress/golden/fig9_on_robust.json",
        include_bytes!("../regress/golden/fig9_on_robust.json"),
    ),
    (
        "regress/golden/formation_100.json",
        include_bytes!("../regress/golden/formation_100.json"),
    ),
    (
        "regress/golden/formation_bumps.json",
        include_bytes!("../regress/golden/formation_bumps.json"),
    ),
    (
        "regress/golden/formation_follow.json",
        include_bytes!("../regress/golden/formation_follow.json"),
    ),
    (
        "regress/golden/formation_obstacles.json",
        include_bytes!("../regress/golden/formation_obstacles.json"),
    ),
    (
        "regress/golden/pivot_twist.json",
        include_bytes!("../regress/golden/pivot_twist.json"),
    ),
    (
        "regress/golden/ruts_4wd.json",
        include_bytes!("../regress/golden/ruts_4wd.json"),
    ),
    (
        "regress/golden/ruts_formation.json",
        include_bytes!("../regress/golden/ruts_formation.json"),
    ),
    (
        "regress/golden/sand_patch_2wd.json",
        include_bytes!("../regress/golden/sand_patch_2wd.json"),
    ),
    (
        "regress/golden/sand_patch_4wd.json",
        include_bytes!("../regress/golden/sand_patch_4wd.json"),
    ),
    (
        "regress/golden/sand_slope_2wd.json",
        include_bytes!("../regress/golden/sand_slope_2wd.json"),
    ),
    (
        "regress/golden/sand_slope_4wd.json",
        include_bytes!("../regress/golden/sand_slope_4wd.json"),
    ),
    (
        "regress/golden/stop_and_go_sand.json",
        include_bytes!("../regress/golden/stop_and_go_sand.json"),
    ),
    (
        "regress/golden/straight_dry.json",
        include_bytes!("../regress/golden/straight_dry.json"),
    ),
    (
        "regress/golden/straight_wet.json",
        include_bytes!("../regress/golden/straight_wet.json"),
    ),
    (
        "regress/golden/turn_dry.json",
        include_bytes!("../regress/golden/turn_dry.json"),
    ),
    (
        "scenarios/asphalt_to_clay.toml",
        include_bytes!("../scenarios/asphalt_to_clay.toml"),
    ),
    (
        "scenarios/bumps_2wd.toml",
        include_bytes!("../scenarios/bumps_2wd.toml"),
    ),
    (
        "scenarios/bumps_4wd.toml",
        include_bytes!("../scenarios/bumps_4wd.toml"),
    ),
    (
        "scenarios/dem_utm.toml",
        include_bytes!("../scenarios/dem_utm.toml"),
    ),
    (
        "scenarios/fig10_off.toml",
        include_bytes!("../scenarios/fig10_off.toml"),
    ),
    (
        "scenarios/fig10_off_robust.toml",
        include_bytes!("../scenarios/fig10_off_robust.toml"),
    ),
    (
        "scenarios/fig10_on.toml",
        include_bytes!("../scenarios/fig10_on.toml"),
    ),
    (
        "scenarios/fig10_on_robust.toml",
        include_bytes!("../scenarios/fig10_on_robust.toml"),
    ),
    (
        "scenarios/fig10_on_ekbf.toml",
        include_bytes!("../scenarios/fig10_on_ekbf.toml"),
    ),
    (
        "scenarios/fig4_high.toml",
        include_bytes!("../scenarios/fig4_high.toml"),
    ),
    (
        "scenarios/fig4_low.toml",
        include_bytes!("../scenarios/fig4_low.toml"),
    ),
    (
        "scenarios/fig5_high.toml",
        include_bytes!("../scenarios/fig5_high.toml"),
    ),
    (
        "scenarios/fig5_low.toml",
        include_bytes!("../scenarios/fig5_low.toml"),
    ),
    (
        "scenarios/fig5_low_ekbf.toml",
        include_bytes!("../scenarios/fig5_low_ekbf.toml"),
    ),
    (
        "scenarios/fig6_longitudinal.toml",
        include_bytes!("../scenarios/fig6_longitudinal.toml"),
    ),
    (
        "scenarios/fig7_turning.toml",
        include_bytes!("../scenarios/fig7_turning.toml"),
    ),
    (
        "scenarios/fig8_clay.toml",
        include_bytes!("../scenarios/fig8_clay.toml"),
    ),
    (
        "scenarios/fig9_off.toml",
        include_bytes!("../scenarios/fig9_off.toml"),
    ),
    (
        "scenarios/fig9_off_robust.toml",
        include_bytes!("../scenarios/fig9_off_robust.toml"),
    ),
    (
        "scenarios/fig9_on.toml",
        include_bytes!("../scenarios/fig9_on.toml"),
    ),
    (
        "scenarios/fig9_on_robust.toml",
        include_bytes!("../scenarios/fig9_on_robust.toml"),
    ),
    (
        "scenarios/formation_100.toml",
        include_bytes!("../scenarios/formation_100.toml"),
    ),
    (
        "scenarios/formation_bumps.toml",
        include_bytes!("../scenarios/formation_bumps.toml"),
    ),
    (
        "scenarios/formation_follow.toml",
        include_bytes!("../scenarios/formation_follow.toml"),
    ),
    (
        "scenarios/formation_obstacles.toml",
        include_bytes!("../scenarios/formation_obstacles.toml"),
    ),
    (
        "scenarios/gains/fig10_on_ekbf.json",
        include_bytes!("../scenarios/gains/fig10_on_ekbf.json"),
    ),
    (
        "scenarios/gains/fig5_low_ekbf.json",
        include_bytes!("../scenarios/gains/fig5_low_ekbf.json"),
    ),
    (
        "scenarios/gains/fig6_longitudinal.json",
        include_bytes!("../scenarios/gains/fig6_longitudinal.json"),
    ),
    (
        "scenarios/gains/fig7_turning.json",
        include_bytes!("../scenarios/gains/fig7_turning.json"),
    ),
    (
        "scenarios/gains/fig8_clay.json",
        include_bytes!("../scenarios/gains/fig8_clay.json"),
    ),
    (
        "scenarios/pivot_twist.toml",
        include_bytes!("../scenarios/pivot_twist.toml"),
    ),
    (
        "scenarios/ruts_4wd.toml",
        include_bytes!("../scenarios/ruts_4wd.toml"),
    ),
    (
        "scenarios/ruts_formation.toml",
        include_bytes!("../scenarios/ruts_formation.toml"),
    ),
    (
        "scenarios/sand_patch_2wd.toml",
        include_bytes!("../scenarios/sand_patch_2wd.toml"),
    ),
    (
        "scenarios/sand_patch_4wd.toml",
        include_bytes!("../scenarios/sand_patch_4wd.toml"),
    ),
    (
        "scenarios/sand_slope_2wd.toml",
        include_bytes!("../scenarios/sand_slope_2wd.toml"),
    ),
    (
        "scenarios/sand_slope_4wd.toml",
        include_bytes!("../scenarios/sand_slope_4wd.toml"),
    ),
    (
        "scenarios/stop_and_go_sand.toml",
        include_bytes!("../scenarios/stop_and_go_sand.toml"),
    ),
    (
        "scenarios/straight_dry.toml",
        include_bytes!("../scenarios/straight_dry.toml"),
    ),
    (
        "scenarios/straight_wet.toml",
        include_bytes!("../scenarios/straight_wet.toml"),
    ),
    (
        "scenarios/turn_dry.toml",
        include_bytes!("../scenarios/turn_dry.toml"),
    ),
    (
        "terrain/dem_utm.tif",
        include_bytes!("../terrain/dem_utm.tif"),
    ),
    (
        "terrain/soils.toml",
        include_bytes!("../terrain/soils.toml"),
    ),
    (
        "terrain/surfaces.toml",
        include_bytes!("../terrain/surfaces.toml"),
    ),
    (
        "terrain/terrain_256.f32",
        include_bytes!("../terrain/terrain_256.f32"),
    ),
];

/// A bundled-data failure.
#[derive(Debug, thiserror::Error)]
#[error("{path}: {source}")]
pub struct BundleError {
    /// The file or folder.
    pub path: PathBuf,
    /// Why.
    pub source: std::io::Error,
}

fn io_err(path: &Path) -> impl FnOnce(std::io::Error) -> BundleError + '_ {
    move |source| BundleError {
        path: path.to_path_buf(),
        source,
    }
}

/// FNV-1a of every file's name and bytes: the built-in copy's identity.
fn fingerprint() -> u64 {
    let mut h: u64 = 0xcbf29ce484222325;
    for (name, data) in FILES {
        for b in name.bytes().chain(data.iter().copied()) {
            h ^= b as u64;
            h = h.wrapping_mul(0x100000001b3);
        }
    }
    h
}

/// The folder holding the bundled data (see the module's search order).
pub fn root() -> Result<PathBuf, BundleError> {
    if let Some(d) = std::env::var_os("TERRASIM_DATA") {
        return Ok(PathBuf::from(d));
    }
    if std::env::var("TERRASIM_BUNDLED").as_deref() != Ok("embedded") {
        if Path::new("robot.urdf").exists() {
            return Ok(PathBuf::from("."));
        }
        let src = Path::new(env!("CARGO_MANIFEST_DIR"));
        if src.join("robot.urdf").exists() {
            return Ok(src.to_path_buf());
        }
    }
    extracted()
}

/// The built-in copy, extracted once per version and contents under the
/// cache folder (with the cache off, under a folder of this user's own in
/// the temporary folder, mode 0700), and checked against the bytes built
/// into the binary before every use in a process: a file changed or
/// planted there is found, named once in a warning, and extracted anew.
pub fn extracted() -> Result<PathBuf, BundleError> {
    static DONE: std::sync::OnceLock<PathBuf> = std::sync::OnceLock::new();
    if let Some(d) = DONE.get() {
        return Ok(d.clone());
    }
    let base = match crate::table_cache::cache_dir() {
        Some(d) => d,
        None => private_temp()?,
    };
    let dir = base.join(format!(
        "bundled-{}-{:016x}",
        env!("CARGO_PKG_VERSION"),
        fingerprint()
    ));
    match verify(&dir) {
        Ok(()) => return Ok(DONE.get_or_init(|| dir).clone()),
        Err(why) if std::fs::symlink_metadata(&dir).is_ok() => {
            eprintln!(
                "warning: the extracted built-in data in {} did not verify ({why}); extracted anew",
                dir.display()
            );
            // Ours (its name is this binary's), and wrong: replaced whole.
            std::fs::remove_dir_all(&dir)
                .or_else(|_| std::fs::remove_file(&dir))
                .map_err(io_err(&dir))?;
        }
        Err(_) => {}
    }
    // Written beside under a random name and renamed into place, so that
    // two runs starting at once never see half a copy.
    std::fs::create_dir_all(&base).map_err(io_err(&base))?;
    let part = tempfile::Builder::new()
        .prefix(".bundled-")
        .tempdir_in(&base)
        .map_err(io_err(&base))?;
    write_to(part.path(), false)?;
    let part = part.keep();
    match std::fs::rename(&part, &dir) {
        Ok(()) => {}
        // Another process got there first: its copy is checked below.
        Err(_) if dir.exists() => {
            let _ = std::fs::remove_dir_all(&part);
        }
        Err(e) => {
            let _ = std::fs::remove_dir_all(&part);
            return Err(io_err(&dir)(e));
        }
    }
    verify(&dir).map_err(|why| BundleError {
        path: dir.clone(),
        source: std::io::Error::new(std::io::ErrorKind::InvalidData, why),
    })?;
    Ok(DONE.get_or_init(|| dir).clone())
}

/// Whether `dir` holds every bundled file with exactly its built-in bytes.
pub fn verify(dir: &Path) -> Result<(), String> {
    for (name, data) in FILES {
        let p = dir.join(name);
        let meta = std::fs::symlink_metadata(&p).map_err(|e| format!("{name}: {e}"))?;
        if !meta.is_file() {
            return Err(format!("{name}: not a regular file"));
        }
        let got = crate::input::read_bytes(&p, "bundled file", data.len() as u64)
            .map_err(|e| format!("{name}: {}", e.reason()))?;
        if got != *data {
            return Err(format!("{name} differs from the built-in copy"));
        }
    }
    Ok(())
}

/// This user's own folder in the temporary folder (`terrasim-UID`, mode
/// 0700), made if missing; refused if it is a link, another user's, or
/// open to others.
fn private_temp() -> Result<PathBuf, BundleError> {
    use std::os::unix::fs::{DirBuilderExt as _, MetadataExt as _, PermissionsExt as _};
    // SAFETY: getuid has no preconditions and cannot fail.
    let uid = unsafe { libc::getuid() };
    let dir = std::env::temp_dir().join(format!("terrasim-{uid}"));
    match std::fs::DirBuilder::new().mode(0o700).create(&dir) {
        Ok(()) => {}
        Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {}
        Err(e) => return Err(io_err(&dir)(e)),
    }
    let m = std::fs::symlink_metadata(&dir).map_err(io_err(&dir))?;
    if !m.is_dir() || m.uid() != uid || m.permissions().mode() & 0o077 != 0 {
        return Err(BundleError {
            path: dir,
            source: std::io::Error::new(
                std::io::ErrorKind::PermissionDenied,
                "not a private folder of this user's (a link, another user's, or open to others); \
                 remove it, or set TERRASIM_CACHE to a folder of your own",
            ),
        });
    }
    Ok(dir)
}

/// Write every bundled file under `dir` (created if missing). An existing
/// file is an error unless `force`; a symbolic link is never written
/// through (nor counted as absent when dangling). Returns the files
/// written.
pub fn write_to(dir: &Path, force: bool) -> Result<Vec<PathBuf>, BundleError> {
    if let Some((name, _)) = FILES
        .iter()
        .find(|(n, _)| !force && std::fs::symlink_metadata(dir.join(n)).is_ok())
    {
        return Err(BundleError {
            path: dir.join(name),
            source: std::io::Error::new(
                std::io::ErrorKind::AlreadyExists,
                "exists already (--force overwrites the bundled files)",
            ),
        });
    }
    let within = crate::contain::Within::new(dir).map_err(|e| contained(dir, e))?;
    let mut out = Vec::with_capacity(FILES.len());
    for (name, data) in FILES {
        out.push(
            within
                .write(Path::new(name), data)
                .map_err(|e| contained(dir, e))?,
        );
    }
    Ok(out)
}

/// A contained write's error as a bundle error.
fn contained(dir: &Path, e: crate::contain::ContainError) -> BundleError {
    BundleError {
        path: dir.to_path_buf(),
        source: std::io::Error::other(e.to_string()),
    }
}
