//! Where a name read from a file may lead: the one path policy of terrasim.
//!
//! Recordings, studies and suites are shared between people, so every name
//! they hold (a scenario's or robot's `name`, a suite's case names, an
//! attachment's name, a manifest's entries) is someone else's word. A name
//! that becomes part of a path must be one safe path component
//! ([`component`]), and every file written from such a name goes through
//! [`Within`], which refuses `..`, absolute paths, NUL and control
//! characters, and symbolic links on the way, so the write lands inside the
//! folder the user named or not at all.

use std::fs::File;
use std::path::{Component, Path, PathBuf};

use crate::echo::shown;

/// The longest name, bytes: well below every file system's 255 per
/// component, leaving room for the suffixes terrasim adds (`.json`, `.part`).
pub const NAME_MAX: usize = 200;

/// A name that cannot be a path component, and why.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("`{name}` {why}")]
pub struct NameError {
    /// The name as shown (cut short, control characters escaped).
    pub name: String,
    /// What is wrong with it.
    pub why: &'static str,
}

/// A write that would leave its folder, or failed.
#[derive(Debug, thiserror::Error)]
pub enum ContainError {
    /// The name is not a safe relative path.
    #[error("{root}: {source}")]
    Name {
        /// The folder it was to be written in.
        root: PathBuf,
        /// Why the name is refused.
        source: NameError,
    },
    /// A symbolic link, FIFO or other non-folder stands in the way.
    #[error("{path}: {why}; refusing to write through it")]
    InTheWay {
        /// What is in the way.
        path: PathBuf,
        /// What it is.
        why: &'static str,
    },
    /// The file system said no.
    #[error("{path}: {source}")]
    Io {
        /// The path.
        path: PathBuf,
        /// Error.
        source: std::io::Error,
    },
}

/// `name` if it is one safe path component: not empty, not `.` or `..`, no
/// `/` or `\`, no NUL or other control character, at most [`NAME_MAX`]
/// bytes.
pub fn component(name: &str) -> Result<&str, NameError> {
    let why = if name.is_empty() {
        Some("is empty; expected a name")
    } else if name == "." || name == ".." {
        Some("is `.` or `..`; expected a name")
    } else if name.contains(['/', '\\']) {
        Some("holds `/` or `\\`; expected one name, not a path")
    } else if name.chars().any(char::is_control) {
        Some("holds a control character; expected printable text")
    } else if name.len() > NAME_MAX {
        Some("is longer than 200 bytes; expected a shorter name")
    } else {
        None
    };
    match why {
        None => Ok(name),
        Some(why) => Err(NameError {
            name: shown(name),
            why,
        }),
    }
}

/// `rel` as a path of safe components under some folder: relative, no `..`,
/// every component passing [`component`].
pub fn relative(rel: &Path) -> Result<PathBuf, NameError> {
    let bad = |why| NameError {
        name: shown(&rel.to_string_lossy()),
        why,
    };
    let mut out = PathBuf::new();
    for c in rel.components() {
        match c {
            Component::Normal(n) => {
                let n = n.to_str().ok_or_else(|| bad("is not UTF-8"))?;
                component(n)?;
                out.push(n);
            }
            Component::CurDir => {}
            Component::ParentDir => return Err(bad("climbs with `..`; expected a path inside")),
            Component::RootDir | Component::Prefix(_) => {
                return Err(bad("is absolute; expected a path inside the folder"));
            }
        }
    }
    if out.as_os_str().is_empty() {
        return Err(bad("names no file"));
    }
    Ok(out)
}

/// A folder the user named, into which names from files may write.
#[derive(Clone, Debug)]
pub struct Within {
    root: PathBuf,
}

impl Within {
    /// The folder `root` (created if missing). `root` itself is the user's
    /// choice and may be anything, a symbolic link included; what is below
    /// it is checked.
    pub fn new(root: &Path) -> Result<Self, ContainError> {
        std::fs::create_dir_all(root).map_err(|source| ContainError::Io {
            path: root.to_path_buf(),
            source,
        })?;
        Ok(Self {
            root: root.to_path_buf(),
        })
    }

    /// The folder.
    pub fn root(&self) -> &Path {
        &self.root
    }

    fn name(&self, rel: &Path) -> Result<PathBuf, ContainError> {
        relative(rel).map_err(|source| ContainError::Name {
            root: self.root.clone(),
            source,
        })
    }

    /// Make the folders of `rel` (a checked relative path) below the root,
    /// one at a time, refusing any that is a symbolic link or not a folder.
    fn folders(&self, rel: &Path) -> Result<PathBuf, ContainError> {
        let mut p = self.root.clone();
        for c in rel.components() {
            p.push(c);
            loop {
                match std::fs::symlink_metadata(&p) {
                    Ok(m) if m.is_dir() => break,
                    Ok(m) => {
                        return Err(ContainError::InTheWay {
                            path: p,
                            why: kind(&m),
                        });
                    }
                    Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
                        match std::fs::create_dir(&p) {
                            // Made, or made by a racing writer: look again.
                            Ok(()) => break,
                            Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {}
                            Err(source) => return Err(ContainError::Io { path: p, source }),
                        }
                    }
                    Err(source) => return Err(ContainError::Io { path: p, source }),
                }
            }
        }
        Ok(p)
    }

    /// The folder `rel` below the root, made if missing (each level checked).
    pub fn dir(&self, rel: &Path) -> Result<PathBuf, ContainError> {
        let rel = self.name(rel)?;
        self.folders(&rel)
    }

    /// Create (or truncate) the file `rel` below the root for writing. The
    /// file itself is opened without following a symbolic link and refused
    /// unless it is a regular file (a FIFO would block a writer).
    pub fn create(&self, rel: &Path) -> Result<(PathBuf, File), ContainError> {
        use std::os::unix::fs::OpenOptionsExt as _;
        let rel = self.name(rel)?;
        let parent = match rel.parent() {
            Some(d) if !d.as_os_str().is_empty() => self.folders(d)?,
            _ => self.root.clone(),
        };
        let path = parent.join(rel.file_name().expect("a checked path names a file"));
        let io = |path: &Path| {
            let path = path.to_path_buf();
            move |source| ContainError::Io { path, source }
        };
        let f = std::fs::OpenOptions::new()
            .write(true)
            .create(true)
            .truncate(false)
            .custom_flags(libc::O_NOFOLLOW | libc::O_NONBLOCK)
            .open(&path)
            .map_err(|e| {
                if e.raw_os_error() == Some(libc::ELOOP) {
                    ContainError::InTheWay {
                        path: path.clone(),
                        why: "a symbolic link",
                    }
                } else {
                    io(&path)(e)
                }
            })?;
        let m = f.metadata().map_err(io(&path))?;
        if !m.is_file() {
            return Err(ContainError::InTheWay {
                path,
                why: kind(&m),
            });
        }
        // Truncated only once it is known to be a regular file of ours.
        f.set_len(0).map_err(io(&path))?;
        Ok((path, f))
    }

    /// Write `bytes` to `rel` below the root; returns the path written.
    pub fn write(&self, rel: &Path, bytes: &[u8]) -> Result<PathBuf, ContainError> {
        use std::io::Write as _;
        let (path, mut f) = self.create(rel)?;
        f.write_all(bytes).map_err(|source| ContainError::Io {
            path: path.clone(),
            source,
        })?;
        Ok(path)
    }

    /// Write `bytes` to `rel` under a temporary name (`rel.part`) and rename
    /// it into place, so a reader never sees half a file. (A rename replaces
    /// a symbolic link at `rel` itself, never its target.)
    pub fn write_atomic(&self, rel: &Path, bytes: &[u8]) -> Result<PathBuf, ContainError> {
        let rel = self.name(rel)?;
        let part = self.write(&crate::out_dir::partial(&rel), bytes)?;
        let path = self.root.join(&rel);
        std::fs::rename(&part, &path).map_err(|source| ContainError::Io {
            path: path.clone(),
            source,
        })?;
        Ok(path)
    }
}

/// What a non-folder, non-file entry is, for an error.
fn kind(m: &std::fs::Metadata) -> &'static str {
    use std::os::unix::fs::FileTypeExt as _;
    let t = m.file_type();
    if t.is_symlink() {
        "a symbolic link"
    } else if t.is_fifo() {
        "a FIFO"
    } else if t.is_dir() {
        "a folder"
    } else if t.is_file() {
        "a file where a folder was expected"
    } else {
        "a device or socket"
    }
}

/// A private scratch folder with a random name in the temporary folder,
/// readable by this user only, removed with everything in it when dropped
/// (on every exit path of the code that holds it).
pub fn scratch(prefix: &str) -> Result<tempfile::TempDir, ContainError> {
    tempfile::Builder::new()
        .prefix(prefix)
        .tempdir()
        .map_err(|source| ContainError::Io {
            path: std::env::temp_dir(),
            source,
        })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn components_refuse_every_way_out() {
        for ok in ["fig9_off", "a b", "ünï-cödé.v2", "x..y", ".hidden"] {
            assert_eq!(component(ok), Ok(ok));
        }
        for bad in [
            "", ".", "..", "a/b", "/etc", "..\\x", "a\0b", "a\nb", "\x1b[31m",
        ] {
            assert!(component(bad).is_err(), "{bad:?}");
        }
        assert!(component(&"x".repeat(NAME_MAX + 1)).is_err());
    }

    #[test]
    fn relative_paths_stay_below() {
        assert_eq!(
            relative(Path::new("runs/000001/result.json")).unwrap(),
            PathBuf::from("runs/000001/result.json")
        );
        assert_eq!(relative(Path::new("./a")).unwrap(), PathBuf::from("a"));
        for bad in ["../x", "a/../../x", "/tmp/x", "", ".", "a/\u{7}/b"] {
            assert!(relative(Path::new(bad)).is_err(), "{bad:?}");
        }
    }
}
