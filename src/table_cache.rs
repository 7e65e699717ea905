//! The on-disk cache of built model tables (today the soil tables: ~270k
//! integrations per soil and wheel size, 1-2 s on one core). Kept apart from
//! the physics so the models stay pure maths: this module alone reads the
//! environment and touches the disk.
//!
//! Where: `$TERRASIM_CACHE`, else `$XDG_CACHE_HOME/terrasim`, else
//! `~/.cache/terrasim`; `TERRASIM_CACHE=off` turns it off. A file that cannot
//! be read, has the wrong size or cannot be written is simply rebuilt: the
//! cache can change how long a run takes, never what it computes.

use std::path::PathBuf;

/// The cache folder (None with `TERRASIM_CACHE=off`).
pub fn cache_dir() -> Option<PathBuf> {
    match std::env::var_os("TERRASIM_CACHE") {
        Some(v) if v == "off" => None,
        Some(v) => Some(v.into()),
        None => std::env::var_os("XDG_CACHE_HOME")
            .map(PathBuf::from)
            .or_else(|| std::env::var_os("HOME").map(|h| PathBuf::from(h).join(".cache")))
            .map(|d| d.join("terrasim")),
    }
}

/// FNV-1a over the bits of the words.
fn fnv1a(words: &[f64]) -> u64 {
    let mut h: u64 = 0xcbf29ce484222325;
    for w in words {
        for b in w.to_bits().to_le_bytes() {
            h ^= b as u64;
            h = h.wrapping_mul(0x100000001b3);
        }
    }
    h
}

/// One cached table: a file named by a kind and the hash of every input the
/// table depends on.
#[derive(Clone, Debug)]
pub struct Key {
    path: Option<PathBuf>,
}

impl Key {
    /// The cache entry of a `kind` ("soil") built from `words` (all inputs,
    /// grid sizes and a formula version among them).
    pub fn new(kind: &str, words: &[f64]) -> Self {
        Self {
            path: cache_dir().map(|d| d.join(format!("{kind}-{:016x}.f64", fnv1a(words)))),
        }
    }

    /// The cached values, if the file exists and holds exactly `n` f64.
    pub fn read(&self, n: usize) -> Option<Vec<f64>> {
        let bytes = std::fs::read(self.path.as_deref()?).ok()?;
        (bytes.len() == n * 8).then(|| {
            bytes
                .chunks_exact(8)
                .map(|c| f64::from_le_bytes(c.try_into().expect("8 bytes")))
                .collect()
        })
    }

    /// Store the concatenated tables (best effort: a failure only costs the
    /// next run the rebuild).
    pub fn write(&self, tables: &[&[f64]]) {
        let Some(p) = &self.path else { return };
        let flat: Vec<u8> = tables
            .iter()
            .flat_map(|t| t.iter())
            .flat_map(|x| x.to_le_bytes())
            .collect();
        let tmp = p.with_extension(format!("tmp{}", std::process::id()));
        // Write then rename, so a concurrent reader never sees half a file.
        if p.parent()
            .is_some_and(|d| std::fs::create_dir_all(d).is_ok())
            && std::fs::write(&tmp, flat).is_ok()
        {
            let _ = std::fs::rename(&tmp, p);
        }
    }
}
