//! The code fingerprint: FNV-1a over every source file of the crate (path
//! and bytes, in sorted order) and Cargo.lock, given to the crate as
//! `TERRASIM_CODE_FINGERPRINT`. The on-disk cache keys every entry by it, so
//! a table built by one version of the code is never used by another
//! (a branch, a bisect, an upgrade), whatever the version number says.

use std::path::{Path, PathBuf};

fn files(dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for e in entries.flatten() {
        let p = e.path();
        match e.file_type() {
            Ok(t) if t.is_dir() => files(&p, out),
            Ok(t) if t.is_file() => out.push(p),
            _ => {}
        }
    }
}

fn main() {
    let mut all = Vec::new();
    files(Path::new("src"), &mut all);
    all.push(PathBuf::from("Cargo.lock"));
    all.push(PathBuf::from("build.rs"));
    all.sort();
    let mut h: u64 = 0xcbf29ce484222325;
    for p in &all {
        let bytes = std::fs::read(p).unwrap_or_default();
        let name = p.to_string_lossy().replace('\\', "/");
        for b in name.bytes().chain([0]).chain(bytes).chain([0]) {
            h ^= b as u64;
            h = h.wrapping_mul(0x100000001b3);
        }
    }
    println!("cargo:rustc-env=TERRASIM_CODE_FINGERPRINT={h:016x}");
    println!("cargo:rerun-if-changed=src");
    println!("cargo:rerun-if-changed=Cargo.lock");
    println!("cargo:rerun-if-changed=build.rs");
}
