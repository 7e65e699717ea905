//! A cache can change how long a run takes, never what it computes: a soil
//! table's entry made stale (another build's code), corrupted (values
//! changed, size kept) or truncated gives a run bit-identical to a cold run
//! with the cache off, and says once that it rebuilt the entry; the
//! extracted built-in data is checked against the binary's own copy before
//! it is used.

mod common;

use std::path::{Path, PathBuf};
use std::process::Output;

fn sandbox(name: &str) -> PathBuf {
    common::sandbox("cache", name)
}

/// `terrasim run stop_and_go_sand` (0.5 s) with cache `cache` into `out`;
/// the run's MCAP bytes and its stderr.
fn sand_run(cache: &str, out: &Path) -> (Vec<u8>, String) {
    let o = common::terrasim_in(
        Path::new(env!("CARGO_MANIFEST_DIR")),
        &[
            "run",
            "scenarios/stop_and_go_sand.toml",
            "--set",
            "duration=0.5",
            "--no-plots",
            "--out",
            out.to_str().unwrap(),
        ],
        &[("TERRASIM_CACHE", cache.as_ref())],
    );
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    assert!(o.status.success(), "{err}");
    (std::fs::read(out.join("run.mcap")).unwrap(), err)
}

/// The soil entries in a cache folder.
fn entries(cache: &Path) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(cache)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| {
            p.file_name()
                .unwrap()
                .to_string_lossy()
                .starts_with("soil-")
        })
        .collect();
    v.sort();
    v
}

/// Where an entry's values start: after magic, format, the code
/// fingerprint, the key's words and the count.
fn payload_start(bytes: &[u8]) -> usize {
    let code = u32::from_le_bytes(bytes[12..16].try_into().unwrap()) as usize;
    let words = u64::from_le_bytes(bytes[16 + code..24 + code].try_into().unwrap()) as usize;
    24 + code + 8 * words + 8
}

#[test]
fn a_bad_cache_entry_never_changes_a_run() {
    let d = sandbox("soil");
    let cache = d.join("cache");
    let (cold, _) = sand_run("off", &d.join("cold"));
    let (first, _) = sand_run(cache.to_str().unwrap(), &d.join("first"));
    assert!(first == cold, "a fresh cache changed the run");
    let files = entries(&cache);
    assert!(!files.is_empty(), "no soil entry written");
    let entry = &files[0];
    let good = std::fs::read(entry).unwrap();
    let start = payload_start(&good);
    let values = (good.len() - 32 - start) / 8;
    // Every 7th value scaled by 1.1, the size kept (the case).
    let mut scaled = good.clone();
    for k in (0..values).step_by(7) {
        let at = start + 8 * k;
        let x = f64::from_le_bytes(scaled[at..at + 8].try_into().unwrap()) * 1.1;
        scaled[at..at + 8].copy_from_slice(&x.to_le_bytes());
    }
    // Another build's code under this build's name: the fingerprint in the
    // header changed, every value kept.
    let mut stale = good.clone();
    stale[16] ^= 0x01;
    for (k, (what, bytes)) in [
        ("corrupted", scaled),
        ("truncated", good[..good.len() / 2].to_vec()),
        ("stale", stale),
        ("empty", vec![]),
    ]
    .into_iter()
    .enumerate()
    {
        std::fs::write(entry, &bytes).unwrap();
        let (now, err) = sand_run(cache.to_str().unwrap(), &d.join(format!("after{k}")));
        assert!(now == cold, "a {what} entry changed the run");
        assert_eq!(
            err.matches("did not verify").count(),
            1,
            "{what}: expected one warning naming the entry: {err}"
        );
        assert!(err.contains(&*entry.to_string_lossy()), "{err}");
        // Rebuilt: the entry verifies again and the next run is quiet.
        assert_eq!(std::fs::read(entry).unwrap(), good, "{what}: not rebuilt");
    }
    let (_, err) = sand_run(cache.to_str().unwrap(), &d.join("quiet"));
    assert!(!err.contains("did not verify"), "{err}");
}

/// The default run (1 s) of a binary away from its source tree, from the
/// built-in data, into `cwd/OUT`, with environment `env`.
fn embedded(cwd: &Path, out: &str, env: &[(&str, &Path)]) -> Output {
    let mut env: Vec<(&str, &std::ffi::OsStr)> =
        env.iter().map(|(k, v)| (*k, v.as_os_str())).collect();
    env.push(("TERRASIM_BUNDLED", "embedded".as_ref()));
    common::terrasim_in(
        cwd,
        &[
            "run",
            "--no-plots",
            "--no-mcap",
            "--set",
            "duration=1",
            "--out",
            out,
        ],
        &env,
    )
}

/// [`embedded`] into `o`: its robots' summary and stderr.
fn embedded_run(cwd: &Path, env: &[(&str, &Path)]) -> (serde_json::Value, String) {
    let o = embedded(cwd, "o", env);
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    assert!(o.status.success(), "{err}");
    let v: serde_json::Value =
        serde_json::from_slice(&std::fs::read(cwd.join("o/summary.json")).unwrap()).unwrap();
    (v["robots"].clone(), err)
}

fn extracted_in(base: &Path) -> PathBuf {
    common::entry_starting(base, "bundled-")
}

#[test]
fn a_file_changed_in_the_extracted_data_is_found_and_replaced() {
    let d = sandbox("bundled");
    let cwd = d.join("empty");
    std::fs::create_dir_all(&cwd).unwrap();
    let cache = d.join("cache");
    let (first, _) = embedded_run(&cwd, &[("TERRASIM_CACHE", &cache)]);
    // The case: the default scenario's torques edited in the copy.
    let copy = extracted_in(&cache).join("scenarios/straight_dry.toml");
    let text = std::fs::read_to_string(&copy).unwrap();
    std::fs::write(&copy, text.replace("torque", "torque_was")).unwrap();
    let (again, err) = embedded_run(&cwd, &[("TERRASIM_CACHE", &cache)]);
    assert!(
        err.contains("did not verify") && err.contains("straight_dry.toml"),
        "{err}"
    );
    assert_eq!(again, first, "the planted scenario was run");
    assert_eq!(
        std::fs::read_to_string(&copy).unwrap(),
        text,
        "not replaced"
    );

    // With the cache off: a private folder of this user's in the temporary
    // folder, never a predictable shared name; checked the same way.
    let tmp = d.join("tmp");
    std::fs::create_dir_all(&tmp).unwrap();
    let off = Path::new("off");
    let (cold, _) = embedded_run(&cwd, &[("TERRASIM_CACHE", off), ("TMPDIR", &tmp)]);
    assert_eq!(cold, first);
    let private = common::entry_starting(&tmp, "terrasim-");
    use std::os::unix::fs::PermissionsExt as _;
    let mode = std::fs::metadata(&private).unwrap().permissions().mode();
    assert_eq!(mode & 0o077, 0, "open to others: {mode:o}");
    let planted = extracted_in(&private).join("robot.urdf");
    std::fs::write(&planted, b"<robot name=\"planted\"/>").unwrap();
    let (again, err) = embedded_run(&cwd, &[("TERRASIM_CACHE", off), ("TMPDIR", &tmp)]);
    assert!(
        err.contains("did not verify") && err.contains("robot.urdf"),
        "{err}"
    );
    assert_eq!(again, first);
    // A folder of that name open to everyone is refused, not used.
    std::fs::set_permissions(&private, std::fs::Permissions::from_mode(0o777)).unwrap();
    let o = embedded(&cwd, "o2", &[("TERRASIM_CACHE", off), ("TMPDIR", &tmp)]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success() && err.contains("not a private folder"),
        "{err}"
    );
}
