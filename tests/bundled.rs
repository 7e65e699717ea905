//! The data built into the binary: complete and identical to the source
//! tree's, found by a binary run away from the source tree, and written
//! out by `terrasim init`.

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;

fn walk(dir: &Path, out: &mut Vec<PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            walk(&p, out);
        } else {
            out.push(p);
        }
    }
}

#[test]
fn the_built_in_copy_is_every_bundled_file_as_in_the_tree() {
    let root = common::repo("");
    let mut files = vec![root.join("robot.urdf"), root.join("robot_2wd.urdf")];
    for d in ["terrain", "scenarios", "regress"] {
        walk(&root.join(d), &mut files);
    }
    let mut want: Vec<String> = files
        .iter()
        .map(|p| {
            p.strip_prefix(&root)
                .unwrap()
                .to_string_lossy()
                .into_owned()
        })
        .collect();
    want.sort();
    let mut have: Vec<String> = terrasim::bundled::FILES
        .iter()
        .map(|(n, _)| n.to_string())
        .collect();
    have.sort();
    assert_eq!(
        have, want,
        "src/bundled.rs lists other files than the tree has"
    );
    for (name, data) in terrasim::bundled::FILES {
        assert!(
            std::fs::read(root.join(name)).unwrap() == *data,
            "{name} differs from the tree"
        );
    }
}

fn terrasim(cwd: &Path, cache: &Path) -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_terrasim"));
    c.current_dir(cwd)
        .env("RUST_BACKTRACE", "0")
        .env("TERRASIM_CACHE", cache)
        .env_remove("TERRASIM_DATA");
    c
}

fn robots(summary: &Path) -> serde_json::Value {
    let v: serde_json::Value = serde_json::from_slice(&std::fs::read(summary).unwrap()).unwrap();
    v["robots"].clone()
}

#[test]
fn a_binary_away_from_its_tree_runs_its_default_from_the_built_in_copy() {
    let tmp = Path::new(env!("CARGO_TARGET_TMPDIR")).join("bundled_away");
    let _ = std::fs::remove_dir_all(&tmp);
    let (cwd, cache) = (tmp.join("empty"), tmp.join("cache"));
    std::fs::create_dir_all(&cwd).unwrap();
    let st = terrasim(&cwd, &cache)
        .env("TERRASIM_BUNDLED", "embedded")
        .args(["run", "--no-plots", "--no-mcap", "--out", "away"])
        .stdout(std::process::Stdio::null())
        .status()
        .unwrap();
    assert!(st.success());
    // Extracted once into the cache, and the same run as from the tree.
    let copies: Vec<_> = std::fs::read_dir(&cache)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with("bundled-"))
        .collect();
    assert_eq!(copies.len(), 1, "{copies:?}");
    let st = terrasim(&common::repo(""), &cache)
        .args(["run", "--no-plots", "--no-mcap", "--out"])
        .arg(tmp.join("tree"))
        .stdout(std::process::Stdio::null())
        .status()
        .unwrap();
    assert!(st.success());
    assert_eq!(
        robots(&cwd.join("away/summary.json")),
        robots(&tmp.join("tree/summary.json"))
    );
}

#[test]
fn init_writes_the_data_and_will_not_overwrite_it() {
    let tmp = Path::new(env!("CARGO_TARGET_TMPDIR")).join("bundled_init");
    let _ = std::fs::remove_dir_all(&tmp);
    std::fs::create_dir_all(&tmp).unwrap();
    let cache = tmp.join("cache");
    let o = terrasim(&tmp, &cache)
        .args(["init", "data"])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let n = terrasim::bundled::FILES.len();
    assert!(String::from_utf8_lossy(&o.stdout).contains(&format!("{n} files written")));
    let o = terrasim(&tmp, &cache)
        .args(["check", "data/scenarios/fig10_on_ekbf.toml"])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    // A second init stops at the first file there, naming it.
    let o = terrasim(&tmp, &cache)
        .args(["init", "data"])
        .output()
        .unwrap();
    assert!(!o.status.success());
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(e.contains("exists already") && e.contains("--force"), "{e}");
    let o = terrasim(&tmp, &cache)
        .args(["init", "data", "--force"])
        .output()
        .unwrap();
    assert!(o.status.success());
}
