//! A fuzz driver on the stable toolchain: random bytes and structured
//! mutations of the bundled files (byte flips, truncations, dropped or
//! duplicated lines, numbers swapped for hostile ones) fed to the URDF
//! reader, the scenario loader, both ground libraries and every heightmap
//! and label decoder. Invariants: no panic, and every error names its file.
//! `cargo test` runs a bounded number of cases per target (seeded, so a
//! failure reproduces); `TERRASIM_FUZZ_CASES=100000 cargo test --release
//! --test fuzz` is the long mode.

mod common;

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::{Path, PathBuf};

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn cases() -> usize {
    std::env::var("TERRASIM_FUZZ_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(150)
}

fn dir() -> PathBuf {
    let d = std::env::temp_dir().join("terrasim_fuzz");
    std::fs::create_dir_all(&d).unwrap();
    d
}

const HOSTILE: [&str; 12] = [
    "0",
    "-1",
    "nan",
    "inf",
    "-inf",
    "1e308",
    "-1e308",
    "4294967296",
    "18446744073709551615",
    "1e-320",
    "\"\"",
    "[]",
];

/// One mutation of `text`.
fn mutate(rng: &mut ChaCha8Rng, text: &[u8]) -> Vec<u8> {
    let mut t = text.to_vec();
    match rng.random_range(0..7) {
        // Random bytes.
        0 => (0..rng.random_range(0..200))
            .map(|_| rng.random())
            .collect(),
        // Flip a few bytes.
        1 => {
            for _ in 0..rng.random_range(1..8) {
                if !t.is_empty() {
                    let i = rng.random_range(0..t.len());
                    t[i] = rng.random();
                }
            }
            t
        }
        // Truncate.
        2 => {
            let n = rng.random_range(0..=t.len());
            t.truncate(n);
            t
        }
        // Drop or duplicate a line.
        3 | 4 => {
            let s = String::from_utf8_lossy(&t).into_owned();
            let mut lines: Vec<&str> = s.lines().collect();
            if !lines.is_empty() {
                let i = rng.random_range(0..lines.len());
                if rng.random_bool(0.5) {
                    lines.remove(i);
                } else {
                    lines.insert(i, lines[i]);
                }
            }
            lines.join("\n").into_bytes()
        }
        // Replace a number by a hostile value.
        _ => {
            let s = String::from_utf8_lossy(&t).into_owned();
            let nums: Vec<(usize, usize)> = s
                .match_indices(|c: char| c.is_ascii_digit())
                .map(|(i, _)| {
                    let end = s[i..]
                        .find(|c: char| !(c.is_ascii_digit() || c == '.' || c == 'e' || c == '-'))
                        .map_or(s.len(), |e| i + e);
                    (i, end)
                })
                .collect();
            if nums.is_empty() {
                return t;
            }
            let (a, b) = nums[rng.random_range(0..nums.len())];
            let v = HOSTILE[rng.random_range(0..HOSTILE.len())];
            format!("{}{}{}", &s[..a], v, &s[b..]).into_bytes()
        }
    }
}

/// Run `target` on `cases()` mutations of `seed_file`, written to a file
/// named `name`; every outcome must be Ok or an error naming a file.
fn fuzz(name: &str, seed_file: &[u8], seed: u64, target: impl Fn(&Path) -> Result<(), String>) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let path = dir().join(name);
    let (mut ok, mut refused) = (0, 0);
    for case in 0..cases() {
        let bytes = mutate(&mut rng, seed_file);
        std::fs::write(&path, &bytes).unwrap();
        match catch_unwind(AssertUnwindSafe(|| target(&path))) {
            Err(_) => {
                let keep = dir().join(format!("panic_{name}_{case}"));
                std::fs::write(&keep, &bytes).unwrap();
                panic!(
                    "{name}: case {case} (seed {seed}) panicked; input kept in {}",
                    keep.display()
                );
            }
            Ok(Ok(())) => ok += 1,
            Ok(Err(e)) => {
                refused += 1;
                // The input itself, or the file it names that is at fault
                // (a URDF, a library, a gain file), leads the message.
                let lead = e.split(": ").next().unwrap_or("");
                let names_a_file = e.contains(&path.display().to_string())
                    || (lead.contains('/') && Path::new(lead).extension().is_some());
                assert!(
                    names_a_file,
                    "{name}: case {case}: the error does not name its file: {e}"
                );
            }
        }
    }
    // The mutations must reach both outcomes, or the driver tests nothing.
    assert!(refused > 0, "{name}: no mutation was refused");
    eprintln!("{name}: {ok} accepted, {refused} refused");
}

#[test]
fn urdf_reader() {
    let text = std::fs::read(common::repo("robot.urdf")).unwrap();
    fuzz("fuzz_robot.urdf", &text, 1, |p| {
        terrasim::robot::RobotDesc::load(p)
            .map(|_| ())
            .map_err(|e| e.to_string())
    });
}

#[test]
fn scenario_loader() {
    // The scenario's own paths made absolute so it loads from the scratch folder.
    let repo = common::repo("");
    let text = std::fs::read_to_string(common::repo("scenarios/fig10_on_ekbf.toml"))
        .unwrap()
        .replace("\"../", &format!("\"{}/", repo.display()))
        .replace(
            "\"gains/",
            &format!("\"{}/scenarios/gains/", repo.display()),
        );
    fuzz("fuzz_scenario.toml", text.as_bytes(), 2, |p| {
        terrasim::run::check(p)
            .map(|_| ())
            .map_err(|e| e.to_string())
    });
}

#[test]
fn ground_libraries() {
    let s = std::fs::read(common::repo("terrain/surfaces.toml")).unwrap();
    fuzz("fuzz_surfaces.toml", &s, 3, |p| {
        terrasim::tyre::SurfaceLibrary::load(p)
            .map(|_| ())
            .map_err(|e| e.to_string())
    });
    let s = std::fs::read(common::repo("terrain/soils.toml")).unwrap();
    fuzz("fuzz_soils.toml", &s, 4, |p| {
        terrasim::tyre::SoilLibrary::load(p)
            .map(|_| ())
            .map_err(|e| e.to_string())
    });
}

#[test]
fn heightmap_decoders() {
    use terrasim::terrain::{HeightFormat, HeightSource};
    let load = |format: HeightFormat, shape: Option<[usize; 2]>, range: Option<[f64; 2]>| {
        move |p: &Path| {
            HeightSource::File {
                path: p.to_path_buf(),
                format,
                size: [4.0, 4.0],
                shape,
                height_range: range,
            }
            .build(&dir().join("fuzz_scenario_terrain.toml"))
            .map(|_| ())
            .map_err(|e| e.to_string())
        }
    };
    let csv = "0,1,2\n3,4,5\n6,7,8\n";
    fuzz(
        "fuzz.csv",
        csv.as_bytes(),
        5,
        load(HeightFormat::Csv, None, None),
    );
    let mut p5 = b"P5\n# c\n3 3\n255\n".to_vec();
    p5.extend([0u8, 10, 20, 30, 40, 50, 60, 70, 80]);
    fuzz(
        "fuzz.pgm",
        &p5,
        6,
        load(HeightFormat::Pgm, None, Some([0.0, 1.0])),
    );
    let p2 = "P2 3 3 255\n0 1 2\n3 4 5\n6 7 8\n";
    fuzz(
        "fuzz2.pgm",
        p2.as_bytes(),
        7,
        load(HeightFormat::Pgm, None, Some([0.0, 1.0])),
    );
    let raw: Vec<u8> = (0..9u32).flat_map(|k| (k as f32).to_le_bytes()).collect();
    fuzz(
        "fuzz.f32",
        &raw,
        8,
        load(HeightFormat::RawF32, Some([3, 3]), None),
    );
    // A real PNG of the same grid.
    let mut png_bytes = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut png_bytes, 3, 3);
        enc.set_color(png::ColorType::Grayscale);
        enc.set_depth(png::BitDepth::Eight);
        let mut w = enc.write_header().unwrap();
        w.write_image_data(&[0, 10, 20, 30, 40, 50, 60, 70, 80])
            .unwrap();
    }
    fuzz(
        "fuzz.png",
        &png_bytes,
        9,
        load(HeightFormat::Png, None, Some([0.0, 1.0])),
    );
}

#[test]
fn label_image_decoder() {
    use terrasim::terrain::{LabelImageSpec, SurfaceMap, SurfaceMapSpec};
    let mut png_bytes = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut png_bytes, 2, 2);
        enc.set_color(png::ColorType::Grayscale);
        enc.set_depth(png::BitDepth::Eight);
        let mut w = enc.write_header().unwrap();
        w.write_image_data(&[0, 128, 128, 0]).unwrap();
    }
    fuzz("fuzz_labels.png", &png_bytes, 10, |p| {
        let spec = SurfaceMapSpec {
            default: "robot_dry".into(),
            label_image: Some(LabelImageSpec {
                path: p.to_path_buf(),
                labels: [
                    ("0".to_string(), "robot_dry".to_string()),
                    ("128".to_string(), "robot_wet".to_string()),
                ]
                .into_iter()
                .collect(),
            }),
            region: vec![],
        };
        SurfaceMap::with_labels(
            &spec,
            &dir().join("fuzz_scenario_labels.toml"),
            [-2.0, -2.0],
            [4.0, 4.0],
        )
        .map(|_| ())
        .map_err(|e| e.to_string())
    });
}
