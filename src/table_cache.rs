//! The on-disk cache of built model tables (today the soil tables: ~270k
//! integrations per soil and wheel size, 1-2 s on one core). Kept apart from
//! the physics so the models stay pure maths: this module alone reads the
//! environment and touches the disk.
//!
//! Where: `$TERRASIM_CACHE`, else `$XDG_CACHE_HOME/terrasim`, else
//! `~/.cache/terrasim`; `TERRASIM_CACHE=off` turns it off.
//!
//! A cache can change how long a run takes, never what it computes. Every
//! entry is keyed by all of its inputs *and* by the code that computes it
//! ([`CODE_FINGERPRINT`], a hash of the crate's sources made at build time),
//! so two builds never share an entry; and it is written with a header
//! (magic, format version, code fingerprint, the key's words, the value
//! count) and a SHA-256 of everything before it. An entry that does not
//! verify on read (stale, corrupted, truncated) is rebuilt and named once
//! in a warning.

use std::path::{Path, PathBuf};

use sha2::{Digest as _, Sha256};

/// A hash of every source file of this build of terrasim (and Cargo.lock),
/// made by build.rs.
pub(crate) const CODE_FINGERPRINT: &str = env!("TERRASIM_CODE_FINGERPRINT");

/// The first bytes of an entry.
const MAGIC: &[u8; 8] = b"TSCACHE\0";
/// The layout of an entry; bumped when it changes.
const FORMAT: u32 = 1;

/// The cache folder (None with `TERRASIM_CACHE=off`).
pub(crate) fn cache_dir() -> Option<PathBuf> {
    match std::env::var_os("TERRASIM_CACHE") {
        Some(v) if v == "off" => None,
        Some(v) => Some(v.into()),
        None => std::env::var_os("XDG_CACHE_HOME")
            .map(PathBuf::from)
            .or_else(|| std::env::var_os("HOME").map(|h| PathBuf::from(h).join(".cache")))
            .map(|d| d.join("terrasim")),
    }
}

/// FNV-1a over bytes, continuing from `h`.
fn fnv1a(bytes: impl IntoIterator<Item = u8>, mut h: u64) -> u64 {
    for b in bytes {
        h ^= b as u64;
        h = h.wrapping_mul(0x100000001b3);
    }
    h
}

/// Why an entry was not used.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) enum Miss {
    /// There is no entry (or the cache is off): build, quietly.
    Absent,
    /// There is a file, and it does not verify: build, and say so once.
    Invalid(String),
}

/// One cached table: a file named by a kind, the code fingerprint and the
/// hash of every input the table depends on.
#[derive(Clone, Debug)]
pub(crate) struct Key {
    path: Option<PathBuf>,
    code: String,
    words: Vec<f64>,
}

impl Key {
    /// The cache entry of a `kind` ("soil") built from `words` (all inputs
    /// and grid sizes) by this build's code, in the cache folder.
    pub(crate) fn new(kind: &str, words: &[f64]) -> Self {
        Self::at(cache_dir().as_deref(), kind, words, CODE_FINGERPRINT)
    }

    /// The same in folder `dir` (None: no cache) for the code fingerprint
    /// `code`: what [`Key::new`] does, with the folder and fingerprint given
    /// (for tests and tools).
    pub(crate) fn at(dir: Option<&Path>, kind: &str, words: &[f64], code: &str) -> Self {
        let h = fnv1a(
            code.bytes()
                .chain([0])
                .chain(words.iter().flat_map(|w| w.to_bits().to_le_bytes())),
            0xcbf29ce484222325,
        );
        Self {
            path: dir.map(|d| d.join(format!("{kind}-{h:016x}.bin"))),
            code: code.to_string(),
            words: words.to_vec(),
        }
    }

    /// The entry's file (None with the cache off).
    #[cfg(test)]
    pub(crate) fn path(&self) -> Option<&Path> {
        self.path.as_deref()
    }

    /// The header an entry of `n` values starts with.
    fn header(&self, n: usize) -> Vec<u8> {
        let mut h = Vec::with_capacity(48 + 8 * self.words.len());
        h.extend_from_slice(MAGIC);
        h.extend_from_slice(&FORMAT.to_le_bytes());
        h.extend_from_slice(&(self.code.len() as u32).to_le_bytes());
        h.extend_from_slice(self.code.as_bytes());
        h.extend_from_slice(&(self.words.len() as u64).to_le_bytes());
        for w in &self.words {
            h.extend_from_slice(&w.to_bits().to_le_bytes());
        }
        h.extend_from_slice(&(n as u64).to_le_bytes());
        h
    }

    /// The entry's `n` values if it exists and verifies: its header is this
    /// key's (format, code, inputs, count) and its checksum matches.
    pub(crate) fn check(&self, n: usize) -> Result<Vec<f64>, Miss> {
        let Some(path) = &self.path else {
            return Err(Miss::Absent);
        };
        let header = self.header(n);
        let want = header.len() + 8 * n + 32;
        let bytes = match crate::input::read_bytes(path, "cache entry", want as u64) {
            Ok(b) => b,
            Err(crate::input::ReadError::Io { source, .. })
                if source.kind() == std::io::ErrorKind::NotFound =>
            {
                return Err(Miss::Absent);
            }
            Err(e) => return Err(Miss::Invalid(e.reason())),
        };
        if bytes.len() != want {
            return Err(Miss::Invalid(format!(
                "{} bytes, expected {want} (truncated or of another layout)",
                bytes.len()
            )));
        }
        if !bytes.starts_with(&header) {
            return Err(Miss::Invalid(
                "its header is not this key's (another format, code or input)".into(),
            ));
        }
        let (body, sum) = bytes.split_at(want - 32);
        if Sha256::digest(body).as_slice() != sum {
            return Err(Miss::Invalid(
                "its checksum does not match (corrupted)".into(),
            ));
        }
        Ok(body[header.len()..]
            .chunks_exact(8)
            .map(|c| f64::from_le_bytes(c.try_into().expect("8 bytes")))
            .collect())
    }

    /// The cached values, if the entry holds exactly `n` that verify; an
    /// entry that exists and does not verify is named in a warning (once
    /// per entry and process) and will be rebuilt by the caller.
    pub(crate) fn read(&self, n: usize) -> Option<Vec<f64>> {
        match self.check(n) {
            Ok(v) => Some(v),
            Err(Miss::Absent) => None,
            Err(Miss::Invalid(why)) => {
                warn_once(self.path.as_deref().expect("a file was read"), &why);
                None
            }
        }
    }

    /// Store the concatenated tables (best effort: a failure only costs the
    /// next run the rebuild).
    pub(crate) fn write(&self, tables: &[&[f64]]) {
        let Some(p) = &self.path else { return };
        let n: usize = tables.iter().map(|t| t.len()).sum();
        let mut bytes = self.header(n);
        for x in tables.iter().flat_map(|t| t.iter()) {
            bytes.extend_from_slice(&x.to_le_bytes());
        }
        let sum = Sha256::digest(&bytes);
        bytes.extend_from_slice(&sum);
        // Written under a private name then renamed, so a concurrent reader
        // never sees half a file (and a planted link is never written through).
        let Some(dir) = p.parent() else { return };
        let Ok(within) = crate::contain::Within::new(dir) else {
            return;
        };
        let name = p.file_name().expect("an entry has a name");
        let tmp = format!("{}.tmp{}", name.to_string_lossy(), std::process::id());
        if within.write(Path::new(&tmp), &bytes).is_ok() {
            let _ = std::fs::rename(dir.join(&tmp), p);
        }
    }
}

/// Say once per process and entry that it did not verify.
fn warn_once(path: &Path, why: &str) {
    static SEEN: std::sync::Mutex<Vec<PathBuf>> = std::sync::Mutex::new(Vec::new());
    let mut seen = SEEN.lock().unwrap_or_else(|p| p.into_inner());
    if !seen.iter().any(|p| p == path) {
        seen.push(path.to_path_buf());
        eprintln!(
            "warning: cache entry {} did not verify ({why}); rebuilt",
            path.display()
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dir(name: &str) -> PathBuf {
        let d =
            std::env::temp_dir().join(format!("terrasim_cache_unit_{name}_{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        d
    }

    #[test]
    fn an_entry_reads_back_and_every_change_to_it_is_caught() {
        let d = dir("verify");
        let k = Key::at(Some(&d), "soil", &[1.0, 2.5], "code-a");
        assert_eq!(k.check(3), Err(Miss::Absent));
        k.write(&[&[1.0, 2.0], &[3.0]]);
        assert_eq!(k.check(3), Ok(vec![1.0, 2.0, 3.0]));
        // Another count: refused, not reinterpreted.
        assert!(matches!(k.check(2), Err(Miss::Invalid(_))));
        let p = k.path().unwrap().to_path_buf();
        let good = std::fs::read(&p).unwrap();
        // One value changed, size kept.
        let mut bad = good.clone();
        let at = bad.len() - 32 - 8;
        bad[at] ^= 1;
        std::fs::write(&p, &bad).unwrap();
        assert!(matches!(k.check(3), Err(Miss::Invalid(w)) if w.contains("checksum")));
        // Truncated.
        std::fs::write(&p, &good[..good.len() - 1]).unwrap();
        assert!(matches!(k.check(3), Err(Miss::Invalid(w)) if w.contains("truncated")));
        // The file of another build under this build's name.
        let other = Key::at(Some(&d), "soil", &[1.0, 2.5], "code-b");
        assert_ne!(other.path(), k.path(), "two builds share an entry");
        other.write(&[&[1.0, 2.0], &[3.0]]);
        std::fs::copy(other.path().unwrap(), &p).unwrap();
        assert!(matches!(k.check(3), Err(Miss::Invalid(w)) if w.contains("header")));
        // Other inputs never share a name either.
        let inputs = Key::at(Some(&d), "soil", &[1.0, 2.6], "code-a");
        assert_ne!(inputs.path(), k.path());
        std::fs::remove_dir_all(&d).unwrap();
    }
}
