//! Terrain: the rapier heightfield agrees with terrasim's own sampler, and
//! every heightmap format loads with the documented orientation.

mod common;

use std::path::{Path, PathBuf};

use rapier3d::parry::query::Ray;
use rapier3d::prelude::*;
use terrasim::terrain::{HeightFormat, HeightGrid, HeightSource, heightfield_collider};

fn tmp(name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join("terrain");
    std::fs::create_dir_all(&d).unwrap();
    d.join(name)
}

/// Height where a vertical ray from above hits the collider.
fn collider_height(c: &Collider, x: f64, y: f64) -> f64 {
    // Start just above the terrain: a time of impact from high up loses digits.
    let ray = Ray::new(Vector::new(x, y, 1.0), Vector::new(0.0, 0.0, -1.0));
    let toi = c
        .shape()
        .cast_ray(c.position(), &ray, 2.0, true)
        .unwrap_or_else(|| panic!("ray at ({x}, {y}) misses the terrain"));
    1.0 - toi
}

#[test]
fn heightfield_collider_agrees_with_the_sampler_on_an_asymmetric_grid() {
    // No symmetry in x, y or between rows and columns, off-centre origin:
    // a flipped row order or a transposed layout would be caught.
    let (rows, cols) = (7, 11);
    let heights: Vec<f64> = (0..rows * cols)
        .map(|k| {
            let (i, j) = ((k / cols) as f64, (k % cols) as f64);
            0.05 * i + 0.01 * j * j / 10.0 + 0.02 * ((i * 1.7 + j * 0.3).sin())
        })
        .collect();
    let mut g = HeightGrid::centred(rows, cols, 5.0, 3.0, heights);
    g.x0 += 2.0;
    g.y0 -= 1.0;
    let c = heightfield_collider(&g).build();
    // At every sample the two agree exactly (to 1e-5 m). Samples
    // are probed 1e-4 cells off the node, into the grid: a vertical ray exactly
    // on a triangle edge can slip between parry's two triangles (the slope
    // moves the height there by < 2e-5 m).
    for i in 0..rows {
        for j in 0..cols {
            let inset = |k: usize, n: usize| if k == n - 1 { -1e-4 } else { 1e-4 };
            let x = g.x0 + (j as f64 + inset(j, cols)) * g.dx;
            let y = g.y0 + (i as f64 + inset(i, rows)) * g.dy;
            let h = collider_height(&c, x, y);
            assert!((g.height(x, y) - g.at(i, j)).abs() < 2e-5);
            assert!(
                (h - g.height(x, y)).abs() < 1e-5,
                "node ({i},{j}): collider {h} vs grid {}",
                g.at(i, j)
            );
        }
    }
    // Inside a cell rapier uses two triangles, terrasim the bilinear patch:
    // they differ by at most |h00 + h11 - h01 - h10| / 4 (the bilinear twist).
    for i in 0..rows - 1 {
        for j in 0..cols - 1 {
            for (fx, fy) in [(0.3, 0.6), (0.7, 0.2), (0.5, 0.5)] {
                let (x, y) = (g.x0 + (j as f64 + fx) * g.dx, g.y0 + (i as f64 + fy) * g.dy);
                let twist =
                    (g.at(i, j) + g.at(i + 1, j + 1) - g.at(i, j + 1) - g.at(i + 1, j)).abs() / 4.0;
                let d = (collider_height(&c, x, y) - g.height(x, y)).abs();
                assert!(
                    d <= twist + 1e-5,
                    "cell ({i},{j}) at ({fx},{fy}): {d} > {twist}"
                );
            }
        }
    }
}

fn load(
    format: HeightFormat,
    file: &Path,
    shape: Option<[usize; 2]>,
    range: Option<[f64; 2]>,
) -> Result<HeightGrid, String> {
    common::load_heightmap(format, file, shape, range, &tmp("scenario.toml"))
}

#[test]
fn raw_f32_csv_png_and_pgm_load_with_the_documented_orientation() {
    // A 3 x 4 grid whose value encodes (row, col): h = row + col / 10, row 0 at lowest y.
    let (rows, cols) = (3usize, 4usize);
    let want = |i: usize, j: usize| i as f64 + j as f64 / 10.0;
    let raw: Vec<u8> = (0..rows * cols)
        .flat_map(|k| (want(k / cols, k % cols) as f32).to_le_bytes())
        .collect();
    std::fs::write(tmp("g.f32"), &raw).unwrap();
    let csv: String = (0..rows)
        .map(|i| {
            (0..cols)
                .map(|j| format!("{}", want(i, j)))
                .collect::<Vec<_>>()
                .join(",")
                + "\n"
        })
        .collect();
    std::fs::write(tmp("g.csv"), csv).unwrap();
    // Images are north up: image row 0 holds grid row rows-1. Grey 0..65535 -> 0..3.1.
    let max = want(rows - 1, cols - 1);
    let grey = |i: usize, j: usize| ((want(i, j) / max) * 65535.0).round() as u16;
    let mut px = Vec::new();
    for r in 0..rows {
        for j in 0..cols {
            px.extend_from_slice(&grey(rows - 1 - r, j).to_be_bytes());
        }
    }
    {
        let f = std::fs::File::create(tmp("g.png")).unwrap();
        let mut e = png::Encoder::new(f, cols as u32, rows as u32);
        e.set_color(png::ColorType::Grayscale);
        e.set_depth(png::BitDepth::Sixteen);
        e.write_header().unwrap().write_image_data(&px).unwrap();
    }
    let mut pgm = format!("P5\n# test\n{cols} {rows}\n65535\n").into_bytes();
    pgm.extend_from_slice(&px);
    std::fs::write(tmp("g.pgm"), pgm).unwrap();
    let tol_img = max / 65535.0;
    for (fmt, file, shape, range, tol) in [
        (
            HeightFormat::RawF32,
            "g.f32",
            Some([rows, cols]),
            None,
            1e-6,
        ),
        (HeightFormat::Csv, "g.csv", None, None, 1e-12),
        (HeightFormat::Png, "g.png", None, Some([0.0, max]), tol_img),
        (HeightFormat::Pgm, "g.pgm", None, Some([0.0, max]), tol_img),
    ] {
        let g = load(fmt, &tmp(file), shape, range).unwrap();
        assert_eq!((g.rows, g.cols), (rows, cols), "{file}");
        for i in 0..rows {
            for j in 0..cols {
                assert!(
                    (g.at(i, j) - want(i, j)).abs() <= tol,
                    "{file} ({i},{j}): {} vs {}",
                    g.at(i, j),
                    want(i, j)
                );
            }
        }
        // Row 0 lies at the lowest y of the 4 x 2 m extent.
        assert!((g.y0 + 1.0).abs() < 1e-12 && (g.x0 + 2.0).abs() < 1e-12);
    }
}

#[test]
fn heightmap_errors_name_the_file_and_what_was_expected() {
    std::fs::write(tmp("short.f32"), [0u8; 40]).unwrap();
    let e = load(HeightFormat::RawF32, &tmp("short.f32"), Some([3, 4]), None).unwrap_err();
    assert!(
        e.contains("short.f32") && e.contains("48 bytes") && e.contains("found 40"),
        "{e}"
    );
    let e = load(HeightFormat::RawF32, &tmp("short.f32"), None, None).unwrap_err();
    assert!(
        e.contains("scenario.toml") && e.contains("terrain.shape"),
        "{e}"
    );
    std::fs::write(tmp("ragged.csv"), "1,2,3\n4,5\n").unwrap();
    let e = load(HeightFormat::Csv, &tmp("ragged.csv"), None, None).unwrap_err();
    assert!(
        e.contains("ragged.csv") && e.contains("line 2") && e.contains("3 values"),
        "{e}"
    );
    std::fs::write(tmp("nan.csv"), "1,2\nNaN,3\n").unwrap();
    let e = load(HeightFormat::Csv, &tmp("nan.csv"), None, None).unwrap_err();
    assert!(e.contains("nan.csv") && e.contains("row 1, col 0"), "{e}");
    std::fs::write(tmp("bad.png"), b"not a png").unwrap();
    let e = load(HeightFormat::Png, &tmp("bad.png"), None, Some([0.0, 1.0])).unwrap_err();
    assert!(e.contains("bad.png") && e.contains("PNG"), "{e}");
    let e = load(HeightFormat::Csv, &tmp("missing.csv"), None, None).unwrap_err();
    assert!(
        e.contains("missing.csv") && e.contains("cannot read"),
        "{e}"
    );
}

#[test]
fn peer_bench_heightfield_loads_as_published() {
    // The peer bench's grid (terrain/terrain_256.f32 is its copy): 256 x 256,
    // 50 x 50 m, heights 0..0.18 m.
    let g = HeightSource::File {
        path: "terrain_256.f32".into(),
        format: HeightFormat::RawF32,
        size: [50.0, 50.0],
        shape: Some([256, 256]),
        height_range: None,
    }
    .build(&common::repo("terrain/x.toml"))
    .unwrap();
    let (lo, hi) = g.range();
    assert!(lo.abs() < 1e-6 && (hi - 0.18).abs() < 1e-6, "{lo} {hi}");
    assert!((g.dx - 50.0 / 255.0).abs() < 1e-12 && (g.x0 + 25.0).abs() < 1e-12);
}

#[test]
fn generated_terrains_match_their_formulas() {
    let base = tmp("gen.toml");
    let plane = HeightSource::Plane {
        size: [10.0, 10.0],
        grade: [0.1, -0.2],
    }
    .build(&base)
    .unwrap();
    assert!((plane.height(1.0, 2.0) - (0.1 - 0.4)).abs() < 1e-12);
    let bumps = HeightSource::Bumps {
        size: [10.0, 10.0],
        resolution: 201,
        amplitude: 0.1,
        wavelength: [2.0, 4.0],
    }
    .build(&base)
    .unwrap();
    // On a node: a/2 (sin(2 pi x / lx) sin(2 pi y / ly) + 1) at x = 0.5, y = 1.0 -> 0.1.
    assert!((bumps.height(0.5, 1.0) - 0.1).abs() < 1e-9);
    let step = HeightSource::Step {
        size: [10.0, 10.0],
        resolution: 101,
        x: 1.0,
        height: 0.05,
    }
    .build(&base)
    .unwrap();
    assert_eq!(step.height(0.5, 0.0), 0.0);
    assert_eq!(step.height(1.5, 0.0), 0.05);
    let f = |seed| {
        HeightSource::Fractal {
            size: [20.0, 20.0],
            resolution: 65,
            amplitude: 0.08,
            wavelength: 4.0,
            octaves: 4,
            seed,
        }
        .build(&base)
        .unwrap()
    };
    let (a, b, c) = (f(3), f(3), f(4));
    assert_eq!(a, b, "same seed, same terrain");
    assert_ne!(a, c);
    let (lo, hi) = a.range();
    assert!(lo.abs() < 1e-12 && (hi - 0.08).abs() < 1e-12);
    let e = HeightSource::Bumps {
        size: [10.0, f64::NAN],
        resolution: 3,
        amplitude: 0.1,
        wavelength: [1.0, 1.0],
    }
    .build(&base)
    .unwrap_err()
    .to_string();
    assert!(e.contains("gen.toml") && e.contains("terrain.size"), "{e}");
}

#[test]
fn surface_map_from_regions_and_a_label_image() {
    use terrasim::terrain::{LabelImageSpec, RegionShape, RegionSpec, SurfaceMap, SurfaceMapSpec};
    // 4 x 2 label image over a 4 x 2 m terrain at (-2, -1): north up, so the
    // top image row covers y in [0, 1]. Grey 10 = wet, 20 = snow.
    let px: [u8; 8] = [10, 10, 20, 20, 20, 20, 10, 10];
    {
        let f = std::fs::File::create(tmp("labels.png")).unwrap();
        let mut e = png::Encoder::new(f, 4, 2);
        e.set_color(png::ColorType::Grayscale);
        e.set_depth(png::BitDepth::Eight);
        e.write_header().unwrap().write_image_data(&px).unwrap();
    }
    let labels = [
        ("10".to_string(), "robot_wet".to_string()),
        ("20".to_string(), "snow".to_string()),
    ]
    .into_iter()
    .collect();
    let spec = SurfaceMapSpec {
        default: "robot_dry".into(),
        label_image: Some(LabelImageSpec {
            path: "labels.png".into(),
            labels,
        }),
        region: vec![RegionSpec {
            shape: RegionShape::Circle {
                centre: [1.5, 0.5],
                radius: 0.2,
            },
            surface: "ice".into(),
        }],
    };
    let m =
        SurfaceMap::with_labels(&spec, &tmp("scenario.toml"), [-2.0, -1.0], [4.0, 2.0]).unwrap();
    let name = |x, y| m.names[m.surface_at(x, y) as usize].as_str();
    assert_eq!(name(-1.5, 0.5), "robot_wet"); // top-left pixel
    assert_eq!(name(0.5, 0.5), "snow"); // top row, third pixel
    assert_eq!(name(-1.5, -0.5), "snow"); // bottom-left pixel
    assert_eq!(name(1.5, -0.5), "robot_wet");
    assert_eq!(name(1.5, 0.5), "ice", "regions lie over the label image");
    // A grey level the table does not name is an error naming the pixel.
    let spec2 = SurfaceMapSpec {
        label_image: Some(LabelImageSpec {
            path: "labels.png".into(),
            labels: [("10".to_string(), "robot_wet".to_string())]
                .into_iter()
                .collect(),
        }),
        ..spec
    };
    let e = SurfaceMap::with_labels(&spec2, &tmp("scenario.toml"), [-2.0, -1.0], [4.0, 2.0])
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("labels.png") && e.contains("row 0, col 2") && e.contains("found 20"),
        "{e}"
    );
}
