//! A run's output folder: one run at a time (a lock file holding the
//! running process's id), and every output written under a temporary name
//! and renamed when complete, so a folder never holds a mix of two runs and
//! a reader never sees half a file.

use std::path::{Path, PathBuf};

/// The lock of an output folder, released when dropped.
#[derive(Debug)]
pub(crate) struct OutLock {
    path: PathBuf,
}

/// Why an output folder cannot be used.
#[derive(Debug, thiserror::Error)]
pub enum OutError {
    /// Another run holds the folder.
    #[error(
        "{out}: another run (process {pid}) is writing to this folder; wait for it or choose another --out"
    )]
    Busy {
        /// The folder.
        out: PathBuf,
        /// The other run's process id.
        pid: u32,
    },
    /// The folder or its lock could not be made.
    #[error("{path}: {source}")]
    Io {
        /// The path.
        path: PathBuf,
        /// Error.
        source: std::io::Error,
    },
}

const LOCK: &str = ".terrasim.lock";

/// Whether a process of this id is alive (Linux: /proc; elsewhere taken as
/// alive, so a stale lock is then removed by hand).
fn alive(pid: u32) -> bool {
    if cfg!(target_os = "linux") {
        Path::new(&format!("/proc/{pid}")).exists()
    } else {
        true
    }
}

impl OutLock {
    /// Create `out` if needed and take its lock: refused while a live
    /// process holds it; a lock left by a process that died is taken over.
    pub(crate) fn take(out: &Path) -> Result<Self, OutError> {
        let io = |path: &Path| {
            let path = path.to_path_buf();
            move |source| OutError::Io { path, source }
        };
        std::fs::create_dir_all(out).map_err(io(out))?;
        let path = out.join(LOCK);
        for _ in 0..2 {
            match std::fs::OpenOptions::new()
                .write(true)
                .create_new(true)
                .open(&path)
            {
                Ok(mut f) => {
                    use std::io::Write;
                    write!(f, "{}", std::process::id()).map_err(io(&path))?;
                    return Ok(Self { path });
                }
                Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {
                    // Bounded and regular files only: a FIFO planted as the
                    // lock must not block the run.
                    let pid = crate::input::read_bytes(&path, "lock file", 64)
                        .ok()
                        .and_then(|b| String::from_utf8(b).ok())
                        .and_then(|s| s.trim().parse::<u32>().ok());
                    match pid {
                        Some(pid) if pid != std::process::id() && alive(pid) => {
                            return Err(OutError::Busy {
                                out: out.to_path_buf(),
                                pid,
                            });
                        }
                        // Stale (its process is gone) or unreadable: take it over.
                        _ => std::fs::remove_file(&path).map_err(io(&path))?,
                    }
                }
                Err(e) => return Err(io(&path)(e)),
            }
        }
        Err(OutError::Busy {
            out: out.to_path_buf(),
            pid: 0,
        })
    }
}

impl Drop for OutLock {
    fn drop(&mut self) {
        let _ = std::fs::remove_file(&self.path);
    }
}

/// The temporary name an output is written under until it is complete.
pub(crate) fn partial(path: &Path) -> PathBuf {
    let mut name = path.file_name().unwrap_or_default().to_os_string();
    name.push(".part");
    path.with_file_name(name)
}

/// Move a completed output from its temporary name to its own.
pub(crate) fn publish(path: &Path) -> std::io::Result<()> {
    std::fs::rename(partial(path), path)
}

/// Remove what an earlier run left in `out` (its MCAP, layout, CSV,
/// summary and plots, and any partial file), so the folder holds this run's outputs
/// only. Other files are left alone.
pub(crate) fn clear_outputs(out: &Path) -> std::io::Result<()> {
    let Ok(entries) = std::fs::read_dir(out) else {
        return Ok(());
    };
    for e in entries {
        let e = e?;
        let name = e.file_name().to_string_lossy().into_owned();
        let stem = name
            .strip_suffix(".part")
            .unwrap_or(&name)
            .trim_end_matches(".png")
            .trim_end_matches(".svg");
        let ours = matches!(
            name.strip_suffix(".part").unwrap_or(&name),
            "run.mcap" | "timeseries.csv" | "wheels.csv" | "summary.json" | "layout.json"
        ) || ((name.ends_with(".png") || name.ends_with(".svg"))
            && (matches!(
                stem,
                "trajectory" | "timeseries" | "formation" | "formation_time" | "terrain"
            ) || stem.starts_with("estimation_")
                || stem.starts_with("force_slip_")));
        if ours && e.file_type()?.is_file() {
            std::fs::remove_file(e.path())?;
        }
    }
    Ok(())
}
