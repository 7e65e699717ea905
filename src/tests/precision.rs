//! Positions that hold at any distance and any time step (issue 31): the
//! rigid bodies are double precision, a terrain can sit anywhere (its
//! `origin`, a GeoTIFF's georeferencing), and a run knows when its
//! numbers can no longer hold its steps.
//!
//! References: a run is the same run wherever it is placed (translation
//! invariance of the equations: only the numbers' spacing differs); the
//! position is the time integral of the velocity; a consistent integrator's
//! answers converge as the step halves.

use super::common;

use std::path::Path;

use terrasim::scenario::Scenario;
use terrasim::sim::World;

/// The ground of a run: flat hard, flat soil, or the fractal field of
/// `bumps_4wd`.
#[derive(Clone, Copy, Debug)]
enum Ground {
    Dry,
    Sand,
    Fractal,
}

/// A one-robot run on `ground`, the terrain's centre at `origin` and the
/// robot's start moved with it; the peer benchmark's drive (every wheel
/// tracks 10 rad/s, capped at 0.5 N m).
fn scenario(ground: Ground, origin: [f64; 2], dt: f64, duration: f64) -> Scenario {
    let terrain = match ground {
        Ground::Dry | Ground::Sand => "kind = \"flat\"\nsize = [60.0, 20.0]".to_string(),
        Ground::Fractal => "kind = \"fractal\"\nsize = [40.0, 40.0]\nresolution = 401\n\
             amplitude = 0.08\nwavelength = 2.0\noctaves = 4\nseed = 7"
            .to_string(),
    };
    let surface = match ground {
        Ground::Sand => "dry_sand_robot",
        _ => "robot_dry",
    };
    let (x, y) = (origin[0] - 12.0, origin[1] + 0.5);
    let text = format!(
        r#"
name = "precision"
duration = {duration}
dt = {dt}
control_rate_hz = {control}
surface_library = "../terrain/surfaces.toml"
soil_library = "../terrain/soils.toml"
[terrain]
{terrain}
origin = [{ox:?}, {oy:?}]
[surface]
default = "{surface}"
[[robot]]
name = "r0"
urdf = "../robot.urdf"
position = [{x:?}, {y:?}]
yaw_deg = 3.0
drive = {{ mode = "speed", target = [10.0, 10.0, 10.0, 10.0], kp = 10.0, ki = 0.0, cap = 0.5 }}
"#,
        control = 1.0 / dt,
        ox = origin[0],
        oy = origin[1],
    );
    common::scenario("precision", &text)
}

/// What a run did: its path length (m), its final pose relative to its
/// start ([dx, dy, dz] m, yaw rad), and the trapezoidal integral of the
/// root's recorded horizontal speed (m).
#[derive(Clone, Copy, Debug)]
struct Outcome {
    distance: f64,
    moved: [f64; 3],
    yaw: f64,
    speed_integral: f64,
}

fn root_speed(w: &World) -> f64 {
    let rb = &w.state.physics.bodies[w.state.robots[0].bodies[0]];
    // The root frame's own velocity (rapier's linvel is the centre of mass's).
    rb.velocity_at_point(rb.translation()).truncate().length()
}

fn drive(s: &Scenario) -> Outcome {
    let mut w = World::build(s).unwrap();
    let start = w.root_pose(0).0;
    let mut last = start;
    let (mut distance, mut integral) = (0.0, 0.0);
    let mut v_last = root_speed(&w);
    let ticks = (s.duration / s.dt).round() as usize;
    for _ in 0..ticks {
        w.step().unwrap();
        let p = w.root_pose(0).0;
        distance += (p - last).truncate().length();
        last = p;
        let v = root_speed(&w);
        integral += 0.5 * (v + v_last) * s.dt;
        v_last = v;
    }
    let (p, q) = w.root_pose(0);
    let d = p - start;
    Outcome {
        distance,
        moved: [d.x, d.y, d.z],
        yaw: (2.0 * (q.w * q.z + q.x * q.y)).atan2(1.0 - 2.0 * (q.y * q.y + q.z * q.z)),
        speed_integral: integral,
    }
}

#[test]
fn the_same_run_at_any_offset() {
    // Terrain origin and start moved together by up to 100 km: the run
    // must not notice. f64 holds a position 100 km out to 1.5e-11 m, so
    // 10^4 steps' roundings stay far below the 1e-6 bounds; in f32 the
    // robot 10 km out stood still.
    for ground in [Ground::Dry, Ground::Sand, Ground::Fractal] {
        let at = |d: f64| drive(&scenario(ground, [d, 0.6 * d], 1e-3, 4.0));
        let home = at(0.0);
        assert!(home.distance > 1.0, "{ground:?}: {home:?}");
        for d in [1e3, 1e4, 1e5] {
            let o = at(d);
            let rel = (o.distance - home.distance).abs() / home.distance;
            let pose = (0..3)
                .map(|k| (o.moved[k] - home.moved[k]).abs())
                .fold(0.0, f64::max);
            eprintln!(
                "{ground:?} at {d:e} m: distance {:.9} m (rel. change {rel:.1e}), pose change {pose:.1e} m",
                o.distance
            );
            assert!(rel < 1e-6, "{ground:?} at {d} m: {o:?} against {home:?}");
            assert!(pose < 1e-6, "{ground:?} at {d} m: {o:?} against {home:?}");
            assert!((o.yaw - home.yaw).abs() < 1e-6, "{ground:?} at {d} m");
        }
    }
}

#[test]
fn halving_the_step_converges_and_the_path_is_the_speed_integrated() {
    // dt = 1, 0.5, 0.25, 0.125 ms: the differences between successive
    // halvings must shrink (a consistent integrator; in f32 they grew), and
    // at every step the path equals the integral of the recorded speed
    // within 1e-4 (in f32 the sand run's path moved by 4 % while the
    // speed's integral did not). The two differ by the position
    // integration's own first-order error, v dt / 4 or so (a constant
    // 0.2 mm at 1 ms once at speed): hence 10 s runs, as in the issue.
    let grounds = [
        (Ground::Dry, [0.0, 0.0]),
        (Ground::Sand, [0.0, 0.0]),
        (Ground::Fractal, [0.0, 0.0]),
    ];
    for (ground, origin) in grounds {
        let runs: Vec<Outcome> = [1e-3, 0.5e-3, 0.25e-3, 0.125e-3]
            .iter()
            .map(|&dt| drive(&scenario(ground, origin, dt, 10.0)))
            .collect();
        for (o, dt) in runs.iter().zip([1.0, 0.5, 0.25, 0.125]) {
            let rel = (o.distance - o.speed_integral).abs() / o.distance;
            eprintln!(
                "{ground:?} dt {dt} ms: path {:.6} m, speed integral {:.6} m ({rel:.1e})",
                o.distance, o.speed_integral
            );
            assert!(rel < 1e-4, "{ground:?} at dt {dt} ms: {o:?}");
        }
        let diffs: Vec<f64> = runs
            .windows(2)
            .map(|p| (p[1].distance - p[0].distance).abs())
            .collect();
        let order: Vec<f64> = diffs.windows(2).map(|d| (d[0] / d[1]).log2()).collect();
        let shown: Vec<String> = diffs.iter().map(|d| format!("{d:.2e}")).collect();
        eprintln!("{ground:?}: successive differences {shown:?} m, observed order {order:.2?}");
        for d in diffs.windows(2) {
            assert!(
                d[1] < d[0],
                "{ground:?}: differences {diffs:?} do not shrink"
            );
        }
    }
}

#[test]
fn every_body_weighs_what_the_urdf_says() {
    // The colliders carry no mass (density 0): each rigid body's mass and
    // inertia are the description's, so gating colliders later changes no
    // bit of the dynamics.
    for urdf in ["robot.urdf", "robot_2wd.urdf"] {
        let text = common::flat_text(
            "masses",
            "robot_dry",
            20.0,
            0.01,
            1e-3,
            2,
            &common::robot_entry("r0", 0.0, 0.0, 0.0, "{ mode = \"torque\", torque = 0.0 }")
                .replace("../robot.urdf", &format!("../{urdf}")),
        );
        let s = common::scenario("masses", &text);
        let mut w = World::build(&s).unwrap();
        w.step().unwrap();
        let desc = &w.model.robots[0].desc;
        let r = &w.state.robots[0];
        for (&h, b) in r.bodies.iter().zip(&desc.bodies) {
            let rb = &w.state.physics.bodies[h];
            assert_eq!(rb.mass(), b.mass, "{urdf}: a body's mass");
            let inertia = rb
                .mass_properties()
                .local_mprops
                .reconstruct_inertia_matrix();
            let want = b.inertia;
            // Rapier keeps the inertia as principal moments and a rotation:
            // rebuilt, it holds the URDF's to rounding of the largest term.
            let scale = (0..3)
                .flat_map(|j| want.col(j).to_array())
                .fold(0.0f64, |m, v| m.max(v.abs()));
            for i in 0..3 {
                for j in 0..3 {
                    let (got, want) = (inertia.col(j)[i], want.col(j)[i]);
                    assert!(
                        (got - want).abs() <= 1e-12 * scale,
                        "{urdf}: inertia [{i}][{j}] {got} against the URDF's {want}"
                    );
                }
            }
        }
    }
}

#[test]
fn a_run_far_beyond_any_map_says_its_precision_is_gone() {
    // At 1e9 m a double holds 1.2e-7 m, 1e-3 of a step's motion at 0.5 m/s
    // and the default 0.25 ms / 2 iterations: the summary must say so. At
    // UTM northings (5e6 m) it holds 9.3e-10 m: nothing to say.
    let text_at = |d: f64| {
        let s = scenario(Ground::Dry, [d, 0.0], 1e-3, 1.0);
        let mut w = World::build(&s).unwrap();
        for _ in 0..1000 {
            w.step().unwrap();
        }
        w.state
            .monitor
            .warnings
            .iter()
            .filter(|x| x.kind == "precision")
            .map(|x| x.detail.clone())
            .collect::<Vec<_>>()
    };
    assert!(text_at(5e6).is_empty(), "{:?}", text_at(5e6));
    let far = text_at(1e9);
    assert_eq!(far.len(), 1, "{far:?}");
    assert!(far[0].contains("origin"), "{}", far[0]);
}

#[test]
fn no_single_precision_on_the_state_path() {
    // Every position, velocity, pose and force from the scenario to the
    // outputs is f64: no f32 in the simulation, its metrics, its records or
    // its run loop. The only f32 left are file formats (raw_f32 heightmaps,
    // the bundled grid's name) and the deformation layer's stored rut
    // depths (soil memory, kept as f32 to halve its tiles: 1e-9 m at a
    // centimetre's depth). The tests in src/tests/ write f32 files to read.
    let allowed = [
        "src/terrain/load.rs",
        "src/terrain/ruts.rs",
        "src/bundled.rs",
    ];
    let mut seen = Vec::new();
    let mut stack = vec![common::repo("src")];
    while let Some(dir) = stack.pop() {
        for e in std::fs::read_dir(&dir).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                if p != common::repo("src/tests") {
                    stack.push(p);
                }
                continue;
            }
            let rel = p
                .strip_prefix(common::repo(""))
                .unwrap()
                .to_string_lossy()
                .to_string();
            if p.extension().is_none_or(|x| x != "rs") || allowed.contains(&rel.as_str()) {
                continue;
            }
            for (n, line) in std::fs::read_to_string(&p).unwrap().lines().enumerate() {
                let code = line.split("//").next().unwrap_or("");
                if code.contains("f32") && !code.contains("terrain_256.f32") {
                    seen.push(format!("{rel}:{}: {}", n + 1, line.trim()));
                }
            }
        }
    }
    assert!(
        seen.is_empty(),
        "f32 on the state path:\n{}",
        seen.join("\n")
    );
}

/// Write a GeoTIFF DEM of `rows` x `cols` f32 heights `h` (row 0 north),
/// pixel `px` m, its north-west corner at (`west`, `north`), PixelIsArea,
/// with GDAL's nodata value `nodata` if given.
fn write_geotiff(
    path: &Path,
    (rows, cols): (u32, u32),
    h: &[f32],
    px: f64,
    (west, north): (f64, f64),
    nodata: Option<&str>,
) {
    use tiff::encoder::{TiffEncoder, colortype::Gray32Float};
    use tiff::tags::Tag;
    let f = std::fs::File::create(path).unwrap();
    let mut enc = TiffEncoder::new(f).unwrap();
    let mut img = enc.new_image::<Gray32Float>(cols, rows).unwrap();
    let e = img.encoder();
    e.write_tag(Tag::ModelPixelScaleTag, &[px, px, 0.0][..])
        .unwrap();
    e.write_tag(
        Tag::ModelTiepointTag,
        &[0.0, 0.0, 0.0, west, north, 0.0][..],
    )
    .unwrap();
    // GeoKey directory: version 1.1.0, 2 keys: model type projected (1024
    // = 1), raster type PixelIsArea (1025 = 1).
    e.write_tag(
        Tag::GeoKeyDirectoryTag,
        &[1u16, 1, 0, 2, 1024, 0, 1, 1, 1025, 0, 1, 1][..],
    )
    .unwrap();
    if let Some(n) = nodata {
        e.write_tag(Tag::GdalNodata, n).unwrap();
    }
    img.write_data(h).unwrap();
}

/// The test DEM's heights: smooth hills, 0.1 m high, 2.4 m apart.
fn hills(rows: usize, cols: usize, px: f64) -> Vec<f32> {
    let mut h = Vec::with_capacity(rows * cols);
    for i in 0..rows {
        for j in 0..cols {
            let (x, y) = (j as f64 * px, i as f64 * px);
            let tau = std::f64::consts::TAU;
            h.push((0.05 * ((tau * x / 2.4).sin() * (tau * y / 3.1).cos() + 1.0)) as f32);
        }
    }
    h
}

#[test]
fn a_geotiff_in_utm_runs_as_the_same_heights_placed_by_hand() {
    // A 41 x 121 DEM at 0.25 m in UTM coordinates (easting ~5e5, northing
    // ~5e6 m) against the same heights as a raw f32 grid whose `origin`
    // puts it where the GeoTIFF's tie point does: the same run within
    // 1e-9 relative (both grids' sample positions agree to the last bits).
    let dir = common::sandbox("precision", "geotiff");
    let (rows, cols, px) = (41usize, 121usize, 0.25);
    let (west, north) = (512_340.0, 5_123_450.0);
    let h = hills(rows, cols, px);
    write_geotiff(
        &dir.join("dem.tif"),
        (rows as u32, cols as u32),
        &h,
        px,
        (west, north),
        None,
    );
    // raw_f32 is row 0 south: the GeoTIFF's rows reversed.
    let raw: Vec<u8> = (0..rows)
        .rev()
        .flat_map(|i| h[i * cols..(i + 1) * cols].to_vec())
        .flat_map(f32::to_le_bytes)
        .collect();
    std::fs::write(dir.join("dem.f32"), raw).unwrap();
    let (w, hgt) = ((cols - 1) as f64 * px, (rows - 1) as f64 * px);
    // PixelIsArea: the first sample is half a pixel inside the corner.
    let (cx, cy) = (west + 0.5 * px + w / 2.0, north - 0.5 * px - hgt / 2.0);
    let run = |terrain: &str| {
        let text = format!(
            r#"
name = "dem"
duration = 3.0
dt = 0.001
surface_library = "{lib}"
[terrain]
{terrain}
[surface]
default = "robot_dry"
[[robot]]
name = "r0"
urdf = "{urdf}"
position = [{x:?}, {y:?}]
drive = {{ mode = "speed", target = [10.0, 10.0, 10.0, 10.0], kp = 10.0, ki = 0.0, cap = 0.5 }}
"#,
            lib = common::repo("terrain/surfaces.toml").display(),
            urdf = common::repo("robot.urdf").display(),
            x = cx - 12.0,
            y = cy,
        );
        let s = Scenario::parse(&text, &dir.join("dem.toml")).unwrap();
        let g = s.terrain.build(&s.file).unwrap();
        (drive(&s), g)
    };
    let (tif, gt) = run("kind = \"geotiff\"\npath = \"dem.tif\"");
    let (raw, gr) = run(&format!(
        "kind = \"file\"\npath = \"dem.f32\"\nformat = \"raw_f32\"\nshape = [{rows}, {cols}]\n\
         size = [{w:?}, {hgt:?}]\norigin = [{cx:?}, {cy:?}]"
    ));
    assert_eq!(gt.heights, gr.heights, "the same heights in the same order");
    assert!((gt.x0 - gr.x0).abs() < 1e-9 && (gt.y0 - gr.y0).abs() < 1e-9);
    assert!(tif.distance > 1.0, "{tif:?}");
    let rel = (tif.distance - raw.distance).abs() / raw.distance;
    assert!(rel < 1e-9, "{tif:?} against {raw:?}");
    for k in 0..3 {
        assert!((tif.moved[k] - raw.moved[k]).abs() < 1e-9 * raw.distance);
    }
}

/// The bundled DEM `terrain/dem_utm.tif` (scenario `dem_utm`): 161 x 161
/// samples at 0.25 m in UTM zone 33N map coordinates (its north-west
/// corner at E 412 000, N 5 312 040), 1520 m above sea level, a 1.25 %
/// grade up to the east with 6 cm hills on it, and a 5-column nodata strip
/// (-9999) along its west edge, as a DEM tile's edge has; the scenario cuts
/// it off with `terrain.window`.
fn bundled_dem(path: &Path) {
    let (n, px) = (161usize, 0.25);
    let tau = std::f64::consts::TAU;
    let mut h = Vec::with_capacity(n * n);
    for i in 0..n {
        for j in 0..n {
            let (x, y) = (j as f64 * px, (n - 1 - i) as f64 * px);
            let z = if j < 5 {
                -9999.0
            } else {
                1520.0 + 0.0125 * x + 0.03 * ((tau * x / 3.3).sin() * (tau * y / 2.7).sin() + 1.0)
            };
            h.push(z as f32);
        }
    }
    write_geotiff(
        path,
        (n as u32, n as u32),
        &h,
        px,
        (412_000.0, 5_312_040.0),
        Some("-9999"),
    );
}

#[test]
fn the_bundled_dem_is_what_its_generator_writes() {
    // TERRASIM_WRITE_DEM=1 rewrites terrain/dem_utm.tif from the generator.
    let bundled = common::repo("terrain/dem_utm.tif");
    if std::env::var_os("TERRASIM_WRITE_DEM").is_some() {
        bundled_dem(&bundled);
    }
    let dir = common::sandbox("precision", "bundled_dem");
    let fresh = dir.join("dem_utm.tif");
    bundled_dem(&fresh);
    assert!(
        std::fs::read(&fresh).unwrap() == std::fs::read(&bundled).unwrap(),
        "terrain/dem_utm.tif differs from what bundled_dem() writes"
    );
    // Read back: the window cuts the nodata strip off, and the grid sits
    // where the georeferencing says (the first kept sample's centre half a
    // pixel inside the corner, 5 columns east).
    let s = Scenario::load(&common::repo("scenarios/dem_utm.toml")).unwrap();
    let g = s.terrain.build(&s.file).unwrap();
    assert!((g.x0 - (412_000.0 + 5.5 * 0.25)).abs() < 1e-9, "{}", g.x0);
    assert!(
        (g.y0 - (5_312_040.0 - 160.5 * 0.25)).abs() < 1e-9,
        "{}",
        g.y0
    );
    let (lo, hi) = g.range();
    assert!(lo > 1519.0 && hi < 1521.0, "{lo}..{hi}");
}

#[test]
fn geotiffs_that_cannot_be_placed_or_hold_holes_are_refused() {
    let dir = common::sandbox("precision", "bad_geotiff");
    let h = hills(8, 8, 1.0);
    // The [terrain] table alone, read as a scenario reads it.
    let build = |name: &str, extra: &str| {
        let text = format!("kind = \"geotiff\"\npath = \"{name}\"\n{extra}\n");
        let spec: terrasim::terrain::TerrainSpec =
            toml::from_str(&text).map_err(|e| e.to_string())?;
        spec.build(&dir.join("s.toml"))
            .map(|_| ())
            .map_err(|e| e.to_string())
    };
    // No georeferencing at all: a plain TIFF.
    {
        use tiff::encoder::{TiffEncoder, colortype::Gray32Float};
        let f = std::fs::File::create(dir.join("plain.tif")).unwrap();
        TiffEncoder::new(f)
            .unwrap()
            .write_image::<Gray32Float>(8, 8, &h)
            .unwrap();
    }
    let e = build("plain.tif", "").unwrap_err();
    assert!(
        e.contains("plain.tif") && e.contains("ModelTiepointTag"),
        "{e}"
    );
    // A rotated raster.
    {
        use tiff::encoder::{TiffEncoder, colortype::Gray32Float};
        use tiff::tags::Tag;
        let f = std::fs::File::create(dir.join("rotated.tif")).unwrap();
        let mut enc = TiffEncoder::new(f).unwrap();
        let mut img = enc.new_image::<Gray32Float>(8, 8).unwrap();
        let m = [
            0.9, 0.1, 0.0, 5e5, 0.1, -0.9, 0.0, 5e6, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0,
        ];
        img.encoder()
            .write_tag(Tag::ModelTransformationTag, &m[..])
            .unwrap();
        img.write_data(&h).unwrap();
    }
    let e = build("rotated.tif", "").unwrap_err();
    assert!(
        e.contains("ModelTransformationTag") && e.contains("rotation"),
        "{e}"
    );
    // Nodata inside the area used, and the same file cut clear of it.
    let mut holed = h.clone();
    holed[8 * 3 + 4] = -32768.0;
    write_geotiff(
        &dir.join("holed.tif"),
        (8, 8),
        &holed,
        1.0,
        (5e5, 5e6),
        Some("-32768"),
    );
    let e = build("holed.tif", "").unwrap_err();
    assert!(e.contains("nodata") && e.contains("row 3, col 4"), "{e}");
    build(
        "holed.tif",
        "window = [500000.0, 4999990.0, 500004.0, 5000000.0]",
    )
    .unwrap();
    // 8-bit grey levels are an image, not heights.
    {
        use tiff::encoder::{TiffEncoder, colortype::Gray8};
        use tiff::tags::Tag;
        let f = std::fs::File::create(dir.join("grey.tif")).unwrap();
        let mut enc = TiffEncoder::new(f).unwrap();
        let mut img = enc.new_image::<Gray8>(8, 8).unwrap();
        let e = img.encoder();
        e.write_tag(Tag::ModelPixelScaleTag, &[1.0, 1.0, 0.0][..])
            .unwrap();
        e.write_tag(Tag::ModelTiepointTag, &[0.0, 0.0, 0.0, 5e5, 5e6, 0.0][..])
            .unwrap();
        img.write_data(&[7u8; 64]).unwrap();
    }
    let e = build("grey.tif", "").unwrap_err();
    assert!(e.contains("grey.tif") && e.contains("SampleFormat"), "{e}");
    // An origin with a file that places itself; a window holding nothing.
    write_geotiff(&dir.join("ok.tif"), (8, 8), &h, 1.0, (5e5, 5e6), None);
    let e = build("ok.tif", "origin = [0.0, 0.0]").unwrap_err();
    assert!(
        e.contains("terrain.origin") && e.contains("georeferencing"),
        "{e}"
    );
    let e = build("ok.tif", "window = [0.0, 0.0, 10.0, 10.0]").unwrap_err();
    assert!(e.contains("terrain.window") && e.contains("500000"), "{e}");
    let e = build("missing.tif", "").unwrap_err();
    assert!(e.contains("missing.tif"), "{e}");
}
