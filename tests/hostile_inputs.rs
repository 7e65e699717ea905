//! Inputs a careless script or a hostile file gives: sizes that overflow,
//! headers that declare gigabytes, special files, values outside their
//! declared range. Each must be refused with an error naming the file and
//! the field (never a panic, an abort or a hang), and quickly: none of these
//! may allocate past the memory budget (2 GiB by default) before refusing.

mod common;

use std::path::{Path, PathBuf};

use terrasim::terrain::{HeightFormat, HeightSource};

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join("terrasim_hostile");
    std::fs::create_dir_all(&d).unwrap();
    d.join(name)
}

fn file_source(
    file: &Path,
    format: HeightFormat,
    shape: Option<[usize; 2]>,
    range: Option<[f64; 2]>,
) -> Result<(), String> {
    common::load_heightmap(format, file, shape, range, &tmp("scenario.toml")).map(|_| ())
}

fn assert_names(e: &str, words: &[&str]) {
    for w in words {
        assert!(e.contains(w), "{w:?} missing in: {e}");
    }
}

#[test]
fn grid_sizes_that_overflow_are_refused_not_panicked_on() {
    // rows x cols x 4 wraps to 0 and to 16 bytes in 64-bit arithmetic.
    let huge = [4611686018427387904usize, 4];
    std::fs::write(tmp("empty.f32"), b"").unwrap();
    let e = file_source(&tmp("empty.f32"), HeightFormat::RawF32, Some(huge), None).unwrap_err();
    assert_names(&e, &["scenario.toml", "terrain.shape", "memory budget"]);
    std::fs::write(tmp("sixteen.f32"), [0u8; 16]).unwrap();
    let e = file_source(&tmp("sixteen.f32"), HeightFormat::RawF32, Some(huge), None).unwrap_err();
    assert_names(&e, &["terrain.shape", "memory budget"]);
    // A PGM header of 2^32 x 2^32.
    std::fs::write(tmp("huge.pgm"), b"P5 4294967296 4294967296 255\n").unwrap();
    let e = file_source(&tmp("huge.pgm"), HeightFormat::Pgm, None, Some([0.0, 1.0])).unwrap_err();
    assert_names(&e, &["huge.pgm", "header", "memory budget"]);
}

#[test]
fn headers_and_generators_that_ask_for_gigabytes_are_refused() {
    // A PNG whose header declares 100000 x 100000 grey pixels, followed by a
    // few bytes of image data: a decoder that trusts the header allocates
    // 10 GB before it finds the data short.
    std::fs::write(tmp("huge.png"), png_declaring(100_000, 100_000)).unwrap();
    let e = file_source(&tmp("huge.png"), HeightFormat::Png, None, Some([0.0, 1.0])).unwrap_err();
    assert_names(
        &e,
        &["huge.png", "header", "100000 x 100000", "memory budget"],
    );
    // Fractal terrain: 12 octaves from a 2 m wavelength over 100 m is a
    // 0.5 mm lattice (10^10 values); a tiny wavelength the same.
    for (wavelength, octaves) in [(2.0, 12), (1e-4, 1)] {
        let e = HeightSource::Fractal {
            size: [100.0, 100.0],
            resolution: 65,
            amplitude: 0.1,
            wavelength,
            octaves,
            seed: 1,
        }
        .build(&tmp("fractal.toml"))
        .unwrap_err()
        .to_string();
        assert_names(&e, &["fractal.toml", "terrain.octaves", "memory budget"]);
    }
    // A generated grid at the largest resolution the schema allows: 8193^2
    // samples is ~3 GiB over a run.
    let e = HeightSource::Bumps {
        size: [100.0, 100.0],
        resolution: 8193,
        amplitude: 0.1,
        wavelength: [5.0, 5.0],
    }
    .build(&tmp("bumps.toml"))
    .unwrap_err()
    .to_string();
    assert_names(&e, &["bumps.toml", "terrain.resolution", "memory budget"]);
}

#[test]
fn special_files_are_refused_before_they_are_read() {
    // /dev/zero would be read until memory runs out; a FIFO would block.
    let e = file_source(Path::new("/dev/zero"), HeightFormat::Csv, None, None).unwrap_err();
    assert_names(&e, &["/dev/zero", "not a regular file"]);
    let e = terrasim::scenario::Scenario::load(Path::new("/dev/zero"))
        .unwrap_err()
        .to_string();
    assert_names(&e, &["/dev/zero", "scenario", "not a regular file"]);
    let e = terrasim::robot::RobotDesc::load(Path::new("/dev/zero"))
        .unwrap_err()
        .to_string();
    assert_names(&e, &["/dev/zero", "not a regular file"]);
    let fifo = tmp("heights.fifo");
    let _ = std::fs::remove_file(&fifo);
    let made = std::process::Command::new("mkfifo").arg(&fifo).status();
    if made.is_ok_and(|s| s.success()) {
        let e = file_source(&fifo, HeightFormat::Csv, None, None).unwrap_err();
        assert_names(&e, &["heights.fifo", "not a regular file"]);
        let _ = std::fs::remove_file(&fifo);
    }
    // A folder where a file is expected.
    let e = file_source(&std::env::temp_dir(), HeightFormat::Csv, None, None).unwrap_err();
    assert_names(&e, &["not a regular file"]);
}

#[test]
fn decoded_values_outside_their_declared_range_are_refused() {
    // P2 grey levels above maxval, negative, and P5 with trailing bytes.
    std::fs::write(tmp("over.pgm"), "P2 2 2 255\n0 10 300 4\n").unwrap();
    let e = file_source(&tmp("over.pgm"), HeightFormat::Pgm, None, Some([0.0, 1.0])).unwrap_err();
    assert_names(&e, &["over.pgm", "sample 2", "0..=255", "300"]);
    std::fs::write(tmp("negative.pgm"), "P2 2 2 255\n0 -1 3 4\n").unwrap();
    let e = file_source(
        &tmp("negative.pgm"),
        HeightFormat::Pgm,
        None,
        Some([0.0, 1.0]),
    )
    .unwrap_err();
    assert_names(&e, &["negative.pgm", "data", "integer grey levels"]);
    let mut p5 = b"P5 2 2 255\n".to_vec();
    p5.extend([1, 2, 3, 4, 5, 6]);
    std::fs::write(tmp("trailing.pgm"), &p5).unwrap();
    let e = file_source(
        &tmp("trailing.pgm"),
        HeightFormat::Pgm,
        None,
        Some([0.0, 1.0]),
    )
    .unwrap_err();
    assert_names(&e, &["trailing.pgm", "data", "trailing data"]);
    let mut p5 = b"P5 2 2 100\n".to_vec();
    p5.extend([1, 2, 101, 4]);
    std::fs::write(tmp("over5.pgm"), &p5).unwrap();
    let e = file_source(&tmp("over5.pgm"), HeightFormat::Pgm, None, Some([0.0, 1.0])).unwrap_err();
    assert_names(&e, &["over5.pgm", "sample 2", "0..=100"]);
    // A height_range for heights already in metres is not silently ignored,
    // and an inverted one is refused for the formats that use it.
    std::fs::write(tmp("ok.csv"), "0,1\n1,0\n").unwrap();
    assert!(file_source(&tmp("ok.csv"), HeightFormat::Csv, None, None).is_ok());
    let e = file_source(&tmp("ok.csv"), HeightFormat::Csv, None, Some([1.0, 0.0])).unwrap_err();
    assert_names(&e, &["scenario.toml", "terrain.height_range", "csv"]);
    std::fs::write(tmp("ok.pgm"), "P2 2 2 255\n0 10 20 30\n").unwrap();
    let e = file_source(&tmp("ok.pgm"), HeightFormat::Pgm, None, Some([1.0, 0.0])).unwrap_err();
    assert_names(&e, &["terrain.height_range", "lowest <= highest"]);
}

/// CRC-32 (IEEE), as PNG chunks carry it.
fn crc32(bytes: &[u8]) -> u32 {
    let mut c = 0xffff_ffffu32;
    for &b in bytes {
        c ^= b as u32;
        for _ in 0..8 {
            c = if c & 1 != 0 {
                0xedb8_8320 ^ (c >> 1)
            } else {
                c >> 1
            };
        }
    }
    !c
}

/// An 8-bit greyscale PNG whose header declares `w x h` pixels and whose
/// image data is one short stored zlib block.
fn png_declaring(w: u32, h: u32) -> Vec<u8> {
    let chunk = |kind: &[u8], data: &[u8]| {
        let mut c = (data.len() as u32).to_be_bytes().to_vec();
        let mut body = kind.to_vec();
        body.extend_from_slice(data);
        c.extend_from_slice(&body);
        c.extend_from_slice(&crc32(&body).to_be_bytes());
        c
    };
    let mut ihdr = w.to_be_bytes().to_vec();
    ihdr.extend_from_slice(&h.to_be_bytes());
    ihdr.extend_from_slice(&[8, 0, 0, 0, 0]);
    // zlib header, then a non-final stored block of 4 bytes.
    let idat = [0x78, 0x01, 0x00, 0x04, 0x00, 0xfb, 0xff, 0, 0, 0, 0];
    let mut png = b"\x89PNG\r\n\x1a\n".to_vec();
    png.extend(chunk(b"IHDR", &ihdr));
    png.extend(chunk(b"IDAT", &idat));
    png.extend(chunk(b"IEND", &[]));
    png
}

#[test]
fn a_deep_fixed_joint_chain_compiles_to_the_right_mass_and_frames() {
    // 20000 links of 1 g chained by fixed joints 1 mm apart under the
    // chassis: one body whose mass grows by 20 kg and whose CoM moves up
    // accordingly (reading this took 48 s before line numbers and body
    // frames were computed once per element; it is linear now: 0.16 s in a
    // release build, 100000 links 0.8 s).
    let text = std::fs::read_to_string(common::repo("robot.urdf")).unwrap();
    let n = 20_000;
    let mut chain = String::new();
    let mut prev = "base_link".to_string();
    for k in 0..n {
        chain += &format!(
            "<link name=\"c{k}\"><inertial><mass value=\"0.001\"/><inertia ixx=\"1e-9\" ixy=\"0\" ixz=\"0\" iyy=\"1e-9\" iyz=\"0\" izz=\"1e-9\"/></inertial></link>\n\
             <joint name=\"cj{k}\" type=\"fixed\"><parent link=\"{prev}\"/><child link=\"c{k}\"/><origin xyz=\"0 0 0.001\"/></joint>\n"
        );
        prev = format!("c{k}");
    }
    let at = text.find("<terrasim>").unwrap();
    let long = format!("{}{chain}{}", &text[..at], &text[at..]);
    let path = tmp("chain.urdf");
    std::fs::write(&path, long).unwrap();
    let d = terrasim::robot::RobotDesc::load(&path).unwrap();
    let base = terrasim::robot::RobotDesc::load(&common::repo("robot.urdf")).unwrap();
    assert_eq!(d.bodies.len(), base.bodies.len());
    let added = d.bodies[0].mass - base.bodies[0].mass;
    assert!((added - 20.0).abs() < 1e-9, "added mass {added}");
    // The chain's CoM sits at z = 1 mm x (n + 1) / 2 = 10.0005 m above the
    // chassis origin: the body CoM is the mass-weighted mean.
    let m0 = base.bodies[0].mass;
    let want = (m0 * base.bodies[0].com.z + 20.0 * 0.001 * (n as f64 + 1.0) / 2.0) / (m0 + 20.0);
    assert!(
        (d.bodies[0].com.z - want).abs() < 1e-9,
        "{} vs {want}",
        d.bodies[0].com.z
    );
}
