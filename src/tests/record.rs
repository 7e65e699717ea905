//! The MCAP recording read back with the mcap crate, and run reproducibility.

use super::common;

use std::collections::BTreeMap;

use terrasim::run::{self, RunOptions};

fn run_into(dir: &str, seed: Option<u64>) -> (std::path::PathBuf, terrasim::metrics::RunSummary) {
    let s = common::flat_one_robot(
        "rec",
        "robot_dry",
        "{ mode = \"torque\", torque = [0.4, 0.4, 0.4, 0.4] }",
        2.0,
        1e-3,
        2,
    );
    let out = common::tmp().join(dir);
    let _ = std::fs::remove_dir_all(&out);
    let summary = run::run(
        &s,
        &RunOptions {
            out: out.clone(),
            seed,
            mcap: true,
            csv: true,
            progress: false,
            plots: true,
            ..Default::default()
        },
    )
    .unwrap();
    (out, summary)
}

#[test]
fn mcap_channels_schemas_and_counts_match_the_run() {
    let (out, summary) = run_into("record_a", None);
    let bytes = std::fs::read(out.join("run.mcap")).unwrap();
    assert_eq!(bytes.len() as u64, summary.mcap_bytes);
    let mut counts: BTreeMap<String, (String, usize)> = BTreeMap::new();
    let mut last_time = BTreeMap::new();
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        let m = m.unwrap();
        let schema = m
            .channel
            .schema
            .as_ref()
            .map(|s| s.name.clone())
            .unwrap_or_default();
        let e = counts.entry(m.channel.topic.clone()).or_insert((schema, 0));
        e.1 += 1;
        last_time.insert(m.channel.topic.clone(), m.log_time);
    }
    // 2 s at 100 Hz from t = 0: 201 samples per recorded channel; the scene once.
    let wheels = [
        "front_left_wheel",
        "front_right_wheel",
        "rear_left_wheel",
        "rear_right_wheel",
    ];
    let mut want: BTreeMap<String, (String, usize)> = BTreeMap::new();
    want.insert("/tf".into(), ("foxglove.FrameTransforms".into(), 201));
    want.insert("/scene".into(), ("foxglove.SceneUpdate".into(), 1));
    want.insert(
        "/r0/robot_description".into(),
        ("std_msgs/msg/String".into(), 1),
    );
    want.insert("/r0/state".into(), ("terrasim.BodyState".into(), 201));
    for w in wheels {
        want.insert(
            format!("/r0/wheel/{w}"),
            ("terrasim.WheelState".into(), 201),
        );
    }
    assert_eq!(counts, want);
    assert_eq!(
        last_time["/tf"], 2_000_000_000,
        "simulation-time stamps in ns"
    );
    // The per-wheel JSON carries the documented fields.
    let m = mcap::MessageStream::new(&bytes)
        .unwrap()
        .map(|m| m.unwrap())
        .find(|m| m.channel.topic == "/r0/wheel/front_left_wheel" && m.log_time == 1_000_000_000)
        .unwrap();
    let v: serde_json::Value = serde_json::from_slice(&m.data).unwrap();
    for k in [
        "slip",
        "slip_angle",
        "fx",
        "fy",
        "fz",
        "sinkage",
        "torque",
        "omega",
        "surface",
    ] {
        assert!(v.get(k).is_some(), "field {k} in {v}");
    }
    assert_eq!(v["surface"], "robot_dry");
    assert!(v["fz"].as_f64().unwrap() > 10.0);
    // CSV: header plus one row per record tick.
    let csv = std::fs::read_to_string(out.join("timeseries.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + 201);
    let js: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(js["robots"][0]["name"], "r0");
    assert!(js["robots"][0]["distance_m"].as_f64().unwrap() > 1.0);
}

#[test]
fn same_scenario_and_seed_give_a_byte_identical_mcap() {
    let (a, _) = run_into("record_b", Some(7));
    let (b, _) = run_into("record_c", Some(7));
    let x = std::fs::read(a.join("run.mcap")).unwrap();
    let y = std::fs::read(b.join("run.mcap")).unwrap();
    assert!(x.len() > 1000);
    assert!(x == y, "MCAP files differ");
}

#[test]
fn estimator_runs_record_estimate_and_truth_on_parallel_channels() {
    // fig8_clay with an estimator: /r0/estimate and /r0/estimate_truth carry
    // the same fields at the same times, and the estimation plots exist.
    let s = terrasim::scenario::Scenario::load(&common::repo("scenarios/fig8_clay.toml")).unwrap();
    let mut s = s.clone();
    s.duration = 1.0;
    let out = common::tmp().join("record_est");
    let _ = std::fs::remove_dir_all(&out);
    run::run(
        &s,
        &RunOptions {
            out: out.clone(),
            mcap: true,
            plots: true,
            interrupt: None,
            ..Default::default()
        },
    )
    .unwrap();
    let bytes = std::fs::read(out.join("run.mcap")).unwrap();
    let mut est = Vec::new();
    let mut tru = Vec::new();
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        let m = m.unwrap();
        let v: serde_json::Value = match m.channel.topic.as_str() {
            "/r0/estimate" | "/r0/estimate_truth" => serde_json::from_slice(&m.data).unwrap(),
            _ => continue,
        };
        if m.channel.topic == "/r0/estimate" {
            est.push((m.log_time, v));
        } else {
            tru.push((m.log_time, v));
        }
    }
    assert!(
        est.len() > 90 && est.len() == tru.len(),
        "{} vs {}",
        est.len(),
        tru.len()
    );
    for ((ta, a), (tb, b)) in est.iter().zip(&tru) {
        assert_eq!(ta, tb);
        for f in ["u", "v", "r", "slip", "slip_angle", "force", "lateral"] {
            assert!(a.get(f).is_some() && b.get(f).is_some(), "{f}");
        }
    }
    // Late in the second the estimate is close to the truth (the filter
    // started at t = 0 from the first sample).
    let (a, b) = (&est.last().unwrap().1, &tru.last().unwrap().1);
    let du = (a["u"].as_f64().unwrap() - b["u"].as_f64().unwrap()).abs();
    assert!(du < 0.2, "u estimate off by {du}");
    for f in ["estimation_r0.png", "force_slip_r0.svg"] {
        assert!(out.join(f).exists(), "{f}");
    }
}

/// CRC-32 (IEEE 802.3, reflected, as MCAP uses), written out here so the
/// check does not lean on the writer's own library.
fn crc32(bytes: &[u8]) -> u32 {
    let mut crc = !0u32;
    for &b in bytes {
        crc ^= b as u32;
        for _ in 0..8 {
            crc = if crc & 1 != 0 {
                (crc >> 1) ^ 0xEDB8_8320
            } else {
                crc >> 1
            };
        }
    }
    !crc
}

#[test]
fn the_mcap_reads_back_through_its_summary_footer_and_crcs() {
    // What a viewer that seeks does (Foxglove reads the summary first):
    // footer -> summary section -> chunk indexes -> chunks, with every CRC
    // checked. Fails on broken summary offsets, a summary or data section
    // that does not match its CRC, a chunk whose CRC is wrong, statistics
    // that disagree with the messages, or chunk indexes that point at the
    // wrong bytes.
    let (out, _) = run_into("record_summary", None);
    let bytes = std::fs::read(out.join("run.mcap")).unwrap();
    assert_eq!(crc32(b"123456789"), 0xCBF4_3926, "the CRC-32 check value");
    let summary = read_back(&bytes);
    // A few channels: each chunk also indexes its messages per channel.
    assert!(
        summary
            .chunk_indexes
            .iter()
            .all(|ci| !ci.message_index_offsets.is_empty())
    );
}

#[test]
fn a_many_channel_recording_reads_back_without_message_indexes() {
    // 13 robots: 67 channels written at every record, past
    // terrasim::record::MESSAGE_INDEX_CHANNELS (and a robot_description
    // each, once). Written without per-chunk message indexes (whose
    // per-channel entries made memory grow with the run), it must read
    // back the same way.
    let s = terrasim::tools::memory::scenario(13, 0.5, &common::repo(".")).unwrap();
    let out = run_scenario(&s, "terrasim_record_many", true, false);
    let bytes = std::fs::read(out.join("run.mcap")).unwrap();
    let summary = read_back(&bytes);
    assert_eq!(summary.channels.len(), 2 + 13 * 5 + 13);
    assert!(
        summary
            .chunk_indexes
            .iter()
            .all(|ci| ci.message_index_offsets.is_empty())
    );
}

/// Read an MCAP as a viewer that seeks does, checking it on the way;
/// returns its summary.
fn read_back(bytes: &[u8]) -> mcap::Summary {
    // Streamed with chunk CRCs validated.
    let mut streamed: BTreeMap<String, u64> = BTreeMap::new();
    let opts = mcap::read::Options::ValidateChunkCrcs.into();
    for m in mcap::MessageStream::new_with_options(bytes, opts).unwrap() {
        *streamed
            .entry(m.unwrap().channel.topic.clone())
            .or_default() += 1;
    }
    let total: u64 = streamed.values().sum();
    // Footer: the summary starts inside the file, and the CRCs match.
    let footer = mcap::read::footer(bytes).unwrap();
    let start = footer.summary_start as usize;
    assert!(start > 0 && start < bytes.len(), "summary start {start}");
    let end = bytes.len() - 8 - 4; // magic, then the CRC field itself
    assert_eq!(footer.summary_crc, crc32(&bytes[start..end]), "summary CRC");
    // The data end record sits right before the summary: opcode 0x0F, length 4, CRC.
    let data_end = start - 13;
    assert_eq!(bytes[data_end], 0x0F, "data end record before the summary");
    let data_crc = u32::from_le_bytes(bytes[data_end + 9..data_end + 13].try_into().unwrap());
    assert_eq!(data_crc, crc32(&bytes[..data_end]), "data section CRC");
    // Summary: statistics and channels agree with the streamed messages.
    let summary = mcap::Summary::read(bytes)
        .unwrap()
        .expect("a summary section");
    let stats = summary.stats.as_ref().expect("statistics");
    assert_eq!(stats.message_count, total);
    for (id, n) in &stats.channel_message_counts {
        let topic = &summary.channels[id].topic;
        assert_eq!(streamed.get(topic), Some(n), "{topic}");
    }
    assert_eq!(summary.channels.len(), streamed.len());
    // Every chunk through its index: the messages it holds, within its
    // stated time range, add up to the whole.
    let mut via_index = 0u64;
    assert!(!summary.chunk_indexes.is_empty());
    for ci in &summary.chunk_indexes {
        for m in summary.stream_chunk(bytes, ci).unwrap() {
            let m = m.unwrap();
            assert!(
                (ci.message_start_time..=ci.message_end_time).contains(&m.log_time),
                "{} outside its chunk's time range",
                m.log_time
            );
            via_index += 1;
        }
    }
    assert_eq!(via_index, total);
    summary
}

/// Run bundled scenario `name` with overrides `sets` into a fresh temp
/// folder `dir` (MCAP and/or CSV); returns the folder.
fn run_bundled(name: &str, sets: &[&str], dir: &str, mcap: bool, csv: bool) -> std::path::PathBuf {
    let sets: Vec<_> = sets
        .iter()
        .map(|s| terrasim::scenario::Override::parse(s).unwrap())
        .collect();
    let s = terrasim::scenario::Scenario::load_with(
        &common::repo(&format!("scenarios/{name}.toml")),
        &sets,
    )
    .unwrap();
    run_scenario(&s, dir, mcap, csv)
}

/// Run `s` into a fresh temp folder `dir`; returns the folder.
fn run_scenario(
    s: &terrasim::scenario::Scenario,
    dir: &str,
    mcap: bool,
    csv: bool,
) -> std::path::PathBuf {
    let out = std::env::temp_dir().join(dir);
    let opts = terrasim::run::RunOptions {
        out: out.clone(),
        mcap,
        csv,
        ..Default::default()
    };
    terrasim::run::run(s, &opts).unwrap();
    out
}

/// The `/scene` message of a scenario run for 0.05 s: (its size in bytes,
/// the decoded update).
fn scene_of(name: &str) -> (usize, foxglove::messages::SceneUpdate) {
    use foxglove::Decode as _;
    let out = run_bundled(
        name,
        &["duration=0.05"],
        &format!("terrasim_scene_{name}"),
        true,
        false,
    );
    let bytes = std::fs::read(out.join("run.mcap")).unwrap();
    let m = mcap::MessageStream::new(&bytes)
        .unwrap()
        .map(Result::unwrap)
        .find(|m| m.channel.topic == "/scene")
        .expect("a /scene message");
    let n = m.data.len();
    (
        n,
        foxglove::messages::SceneUpdate::decode(m.data.as_ref()).unwrap(),
    )
}

#[test]
fn the_scene_terrain_is_capped_and_shows_its_surfaces() {
    // formation_bumps: a 481 x 481 grid (was a 231,361-vertex, 21 MB scene;
    // at the 128-per-side cap it is ~1.5 MB).
    let (bytes, scene) = scene_of("formation_bumps");
    let terrain = scene.entities.iter().find(|e| e.id == "terrain").unwrap();
    let n = terrain.triangles[0].points.len();
    assert!(n <= 256 * 256, "{n} vertices");
    assert!(bytes < 2_000_000, "/scene is {bytes} bytes");
    // sand_patch_4wd: flat ground (2 x 2 nodes) with a sand region: the
    // mesh is resampled so the region has its own colour.
    let (_, scene) = scene_of("sand_patch_4wd");
    let t = &scene
        .entities
        .iter()
        .find(|e| e.id == "terrain")
        .unwrap()
        .triangles[0];
    let distinct: std::collections::BTreeSet<String> = t
        .colors
        .iter()
        .map(|c| format!("{:.2} {:.2} {:.2}", c.r, c.g, c.b))
        .collect();
    assert!(distinct.len() >= 2, "one colour only: {distinct:?}");
    assert_eq!(t.colors.len(), t.points.len());
    assert_eq!(t.indices.len() % 3, 0);
    assert!(t.indices.iter().all(|&i| (i as usize) < t.points.len()));
}

#[test]
fn a_mixed_variant_run_writes_csv_with_fixed_columns() {
    // One 4WD and two 2WD robots in one run: every row of each file has
    // its header's fields (the old single file gave 49 header fields and
    // 31 in the 2WD rows), wheels named by their URDF links.
    let sets = [
        "duration=0.2",
        "robot[1].urdf=\"../robot_2wd.urdf\"",
        "robot[2].urdf=\"../robot_2wd.urdf\"",
    ];
    let out = run_bundled("fig9_on_robust", &sets, "terrasim_csv_mixed", false, true);
    let s =
        terrasim::scenario::Scenario::load(&common::repo("scenarios/fig9_on_robust.toml")).unwrap();
    for (file, header) in [
        ("timeseries.csv", terrasim::record::BODY_COLUMNS),
        ("wheels.csv", terrasim::record::WHEEL_COLUMNS),
    ] {
        let text = std::fs::read_to_string(out.join(file)).unwrap();
        let mut lines = text.lines();
        assert_eq!(lines.next(), Some(header), "{file}");
        let n = header.split(',').count();
        for (i, l) in lines.enumerate() {
            assert_eq!(l.split(',').count(), n, "{file} row {i}: {l}");
        }
    }
    let wheels = std::fs::read_to_string(out.join("wheels.csv")).unwrap();
    let at0: Vec<&str> = wheels
        .lines()
        .skip(1)
        .filter(|l| l.starts_with("0.0000,"))
        .collect();
    let per = |robot: &str| {
        at0.iter()
            .filter(|l| l.split(',').nth(1) == Some(robot))
            .count()
    };
    let names: Vec<&str> = s.robot.iter().map(|r| r.name.as_str()).collect();
    assert_eq!((per(names[0]), per(names[1]), per(names[2])), (4, 2, 2));
    assert!(
        at0.iter()
            .any(|l| l.split(',').nth(2) == Some("rear_left_wheel")),
        "{at0:?}"
    );
}

/// Every panel of `out/layout.json` names what `out/run.mcap` has: each
/// plot path (`/topic.field[index]`) resolves to a number in a message of
/// its topic, the 3D panel follows a frame of `/tf` and shows topics that
/// exist, and the layout tree holds each configured panel once. Returns
/// the plot paths.
fn check_layout(out: &std::path::Path) -> Vec<String> {
    use foxglove::Decode as _;
    let layout: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("layout.json")).unwrap()).unwrap();
    let bytes = std::fs::read(out.join("run.mcap")).unwrap();
    let mut last: BTreeMap<String, Vec<u8>> = BTreeMap::new();
    let mut frames = std::collections::BTreeSet::new();
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        let m = m.unwrap();
        if m.channel.topic == "/tf" {
            let tf = foxglove::messages::FrameTransforms::decode(&m.data[..]).unwrap();
            frames.extend(tf.transforms.into_iter().map(|t| t.child_frame_id));
        }
        last.insert(m.channel.topic.clone(), m.data.into_owned());
    }
    fn leaves(v: &serde_json::Value, into: &mut Vec<String>) {
        match v {
            serde_json::Value::String(s) => into.push(s.clone()),
            serde_json::Value::Object(o) => {
                leaves(&o["first"], into);
                leaves(&o["second"], into);
            }
            other => panic!("bad layout node {other}"),
        }
    }
    let mut in_tree = Vec::new();
    leaves(&layout["layout"], &mut in_tree);
    let config = layout["configById"].as_object().unwrap();
    let mut ids: Vec<&String> = config.keys().collect();
    in_tree.sort();
    ids.sort();
    assert_eq!(in_tree.iter().collect::<Vec<_>>(), ids);
    let mut paths = Vec::new();
    for (id, c) in config {
        if id.starts_with("3D!") {
            let follow = c["followTf"].as_str().unwrap();
            assert!(frames.contains(follow), "{follow} not in /tf: {frames:?}");
            for topic in c["topics"].as_object().unwrap().keys() {
                assert!(last.contains_key(topic), "{topic} not recorded");
            }
            continue;
        }
        assert!(id.starts_with("Plot!"), "{id}");
        for p in c["paths"].as_array().unwrap() {
            let path = p["value"].as_str().unwrap();
            let (topic, field) = path.split_once('.').unwrap();
            let msg: serde_json::Value =
                serde_json::from_slice(last.get(topic).unwrap_or_else(|| panic!("{path}")))
                    .unwrap();
            let (name, index) = match field.split_once('[') {
                Some((n, i)) => (n, Some(i.trim_end_matches(']').parse::<usize>().unwrap())),
                None => (field, None),
            };
            let v = &msg[name];
            let v = index.map_or(v, |i| &v[i]);
            assert!(v.is_number(), "{path}: {v} in {msg}");
            paths.push(path.to_string());
        }
    }
    paths
}

#[test]
fn the_layout_shows_what_the_recording_has() {
    // The 2WD robot first (no pivot, two wheels), then a 4WD one with an
    // estimator.
    let out = run_bundled(
        "fig9_on_robust",
        &["duration=0.05", "robot[0].urdf=\"../robot_2wd.urdf\""],
        "terrasim_layout_mixed",
        true,
        false,
    );
    let paths = check_layout(&out);
    for want in [
        "/left/state.speed",
        "/centre/state.speed",
        "/right/state.speed",
        "/left/wheel/front_right_wheel.fx",
        "/left/control.sides[1]",
        "/left/control.set_point[0]",
    ] {
        assert!(paths.iter().any(|p| p == want), "{want} not in {paths:?}");
    }
    assert!(!paths.iter().any(|p| p.contains("pivot")), "{paths:?}");
    let out = run_bundled(
        "fig8_clay",
        &["duration=0.05"],
        "terrasim_layout_est",
        true,
        false,
    );
    let paths = check_layout(&out);
    for want in ["/r0/estimate_truth.u", "/r0/state.pivot[0]"] {
        assert!(paths.iter().any(|p| p == want), "{want} not in {paths:?}");
    }
}

/// Every `/tf` message of a recording, decoded, with its log time.
fn transforms(out: &std::path::Path) -> Vec<(u64, foxglove::messages::FrameTransforms)> {
    use foxglove::Decode as _;
    let bytes = std::fs::read(out.join("run.mcap")).unwrap();
    mcap::MessageStream::new(&bytes)
        .unwrap()
        .map(Result::unwrap)
        .filter(|m| m.channel.topic == "/tf")
        .map(|m| {
            let tf = foxglove::messages::FrameTransforms::decode(&m.data[..]).unwrap();
            (m.log_time, tf)
        })
        .collect()
}

#[test]
fn the_tf_tree_follows_the_urdf_joints() {
    // rear_unit hangs off base_link through rear_pivot (robot.urdf: origin
    // -0.175 0 0, axis x): relative to base_link its frame sits at the
    // joint origin and turns about x by the pivot angle /NAME/state
    // reports. Tolerances: the joint constraint holds the origin to well
    // under a millimetre; the angle is the same number
    // through two routes.
    // A roll torque on the rear unit (the pivot's axis) turns it ~30 deg,
    // far past the tolerances.
    let out = run_bundled(
        "bumps_4wd",
        &[
            "duration=1.0",
            "disturbance=[{ robot = \"r0\", link = \"rear_unit\", torque = [15.0, 0.0, 0.0], window = [0.1, 0.4] }]",
        ],
        "terrasim_tf_tree",
        true,
        false,
    );
    let bytes = std::fs::read(out.join("run.mcap")).unwrap();
    let mut pivot = BTreeMap::new();
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        let m = m.unwrap();
        if m.channel.topic == "/r0/state" {
            let v: serde_json::Value = serde_json::from_slice(&m.data).unwrap();
            pivot.insert(m.log_time, v["pivot"][0].as_f64().unwrap());
        }
    }
    let mut largest: f64 = 0.0;
    for (t, tf) in transforms(&out) {
        let rear = tf
            .transforms
            .iter()
            .find(|x| x.child_frame_id == "r0/rear_unit")
            .unwrap();
        assert_eq!(rear.parent_frame_id, "r0/base_link");
        let p = rear.translation.unwrap();
        assert!(
            (p.x + 0.175).abs() < 1e-3 && p.y.abs() < 1e-3 && p.z.abs() < 1e-3,
            "{p:?}"
        );
        let q = rear.rotation.unwrap();
        let angle = 2.0 * q.x.atan2(q.w);
        let angle =
            (angle + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU) - std::f64::consts::PI;
        assert!(q.y.abs() < 1e-3 && q.z.abs() < 1e-3, "not about x: {q:?}");
        assert!((angle - pivot[&t]).abs() < 1e-3, "{angle} vs {}", pivot[&t]);
        largest = largest.max(angle.abs());
        let base = tf
            .transforms
            .iter()
            .find(|x| x.child_frame_id == "r0/base_link")
            .unwrap();
        assert_eq!(base.parent_frame_id, "world");
    }
    // The check saw a real angle.
    assert!(largest > 0.1, "{largest}");
}

#[test]
fn obstacles_and_leaders_are_in_the_scene_where_the_run_has_them() {
    let s = terrasim::scenario::Scenario::load(&common::repo("scenarios/formation_obstacles.toml"))
        .unwrap();
    let (_, scene) = scene_of("formation_obstacles");
    for (k, o) in s.obstacle.iter().enumerate() {
        let e = scene
            .entities
            .iter()
            .find(|e| e.id == format!("obstacle{k}"))
            .unwrap_or_else(|| panic!("obstacle{k} missing"));
        assert_eq!(e.frame_id, "world");
        let (pose, size) = match o {
            terrasim::scenario::ObstacleSpec::Box { size, .. } => {
                let c = &e.cubes[0];
                let sz = c.size.unwrap();
                assert_eq!([sz.x, sz.y, sz.z], *size);
                (c.pose.unwrap(), size[2])
            }
            terrasim::scenario::ObstacleSpec::Cylinder { radius, height, .. } => {
                let c = &e.cylinders[0];
                let sz = c.size.unwrap();
                assert_eq!([sz.x, sz.y, sz.z], [2.0 * radius, 2.0 * radius, *height]);
                (c.pose.unwrap(), *height)
            }
        };
        let p = pose.position.unwrap();
        let want = match o {
            terrasim::scenario::ObstacleSpec::Box { position, .. }
            | terrasim::scenario::ObstacleSpec::Cylinder { position, .. } => position,
        };
        assert_eq!([p.x, p.y], *want);
        // Standing on the (flat, z = 0) ground: centre at half its height.
        assert!((p.z - size / 2.0).abs() < 1e-9, "{p:?}");
    }
    // formation_follow's leader moves along [20,0] -> [100,0] -> [100,80]
    // at 3 m/s: at t its frame is at (20 + 3t, 0) until t = 26.7 s.
    let out = run_bundled(
        "formation_follow",
        &["duration=2.0"],
        "terrasim_scene_leader",
        true,
        false,
    );
    let tf = transforms(&out);
    assert_eq!(tf.len(), 201);
    for (t, m) in &tf {
        let l = m
            .transforms
            .iter()
            .find(|x| x.child_frame_id == "formation/leader0")
            .unwrap();
        assert_eq!(l.parent_frame_id, "world");
        let p = l.translation.unwrap();
        let ts = *t as f64 * 1e-9;
        assert!(
            (p.x - (20.0 + 3.0 * ts)).abs() < 1e-9 && p.y == 0.0,
            "{ts}: {p:?}"
        );
    }
    let (_, scene) = scene_of("formation_follow");
    let marker = scene
        .entities
        .iter()
        .find(|e| e.id == "formation/leader0")
        .unwrap();
    assert_eq!(marker.frame_id, "formation/leader0");
    assert_eq!(marker.spheres.len(), 1);
    let path = scene
        .entities
        .iter()
        .find(|e| e.id == "formation/leader0/path")
        .unwrap();
    // The rest ring (h0 = the leader well's rest distance) round the
    // path's end, then the path.
    let ring = &path.lines[0];
    let f = terrasim::scenario::Scenario::load(&common::repo("scenarios/formation_follow.toml"))
        .unwrap()
        .formation
        .unwrap();
    for p in &ring.points {
        let r = (p.x - 100.0).hypot(p.y - 80.0);
        assert!((r - f.leader_well.rest).abs() < 1e-9, "{r}");
    }
    let line: Vec<[f64; 2]> = path.lines[1].points.iter().map(|p| [p.x, p.y]).collect();
    assert_eq!(line, f.leader[0].path);
    // Every robot of the team carries its pair-well ring (radius d0 / 2)
    // in its root frame, so it moves with it.
    let robots =
        terrasim::scenario::Scenario::load(&common::repo("scenarios/formation_follow.toml"))
            .unwrap()
            .robot;
    assert!(robots.len() >= 2);
    for r in &robots {
        let e = scene
            .entities
            .iter()
            .find(|e| e.id == format!("{}/pair_well", r.name))
            .unwrap_or_else(|| panic!("{}: no pair-well ring", r.name));
        assert_eq!(e.frame_id, format!("{}/base_link", r.name));
        let pts = &e.lines[0].points;
        assert!(pts.len() > 16);
        for p in pts {
            let rr = p.x.hypot(p.y);
            assert!((rr - 0.5 * f.pair_well.rest).abs() < 1e-9, "{rr}");
        }
    }
}

#[test]
fn urdf_meshes_are_in_the_scene_embedded_or_by_url() {
    // robot.urdf with its chassis drawn by an STL mesh (embedded, scaled)
    // and its rear unit by a PLY (a type Foxglove cannot take inline: a
    // file:// URL instead).
    use foxglove::Decode as _;
    let d = common::tmp().join("mesh_urdf");
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    let stl = "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid t\n";
    std::fs::write(d.join("chassis.stl"), stl).unwrap();
    std::fs::write(d.join("rear.ply"), "ply\n").unwrap();
    let urdf = std::fs::read_to_string(common::repo("robot.urdf")).unwrap();
    let urdf = urdf
        .replacen(
            r#"<geometry><box size="0.5 0.36 0.1"/></geometry>"#,
            r#"<geometry><mesh filename="chassis.stl" scale="0.5 0.36 0.1"/></geometry>"#,
            1,
        )
        .replacen(
            r#"<geometry><cylinder radius="0.02" length="0.36"/></geometry>"#,
            r#"<geometry><mesh filename="rear.ply"/></geometry>"#,
            1,
        );
    std::fs::write(d.join("robot_mesh.urdf"), &urdf).unwrap();
    let robot = format!(
        "[[robot]]\nname = \"r0\"\nurdf = \"{}\"\nposition = [0.0, 0.0]\ndrive = {{ mode = \"torque\", torque = [0.0, 0.0, 0.0, 0.0] }}\n",
        d.join("robot_mesh.urdf").display()
    );
    let s = common::scenario(
        "mesh",
        &common::flat_text("mesh", "robot_dry", 20.0, 0.02, 1e-3, 4, &robot),
    );
    let out = run_scenario(&s, "terrasim_mesh_scene", true, false);
    let bytes = std::fs::read(out.join("run.mcap")).unwrap();
    let m = mcap::MessageStream::new(&bytes)
        .unwrap()
        .map(Result::unwrap)
        .find(|m| m.channel.topic == "/scene")
        .unwrap();
    let scene = foxglove::messages::SceneUpdate::decode(m.data.as_ref()).unwrap();
    let entity = |id: &str| scene.entities.iter().find(|e| e.id == id).unwrap();
    let chassis = &entity("r0/base_link").models;
    assert_eq!(chassis.len(), 1);
    assert_eq!(chassis[0].media_type, "model/stl");
    assert_eq!(&chassis[0].data[..], stl.as_bytes());
    let sc = chassis[0].scale.unwrap();
    assert_eq!([sc.x, sc.y, sc.z], [0.5, 0.36, 0.1]);
    let rear = &entity("r0/rear_unit").models;
    assert_eq!(rear.len(), 1);
    assert!(rear[0].data.is_empty() && rear[0].media_type.is_empty());
    assert!(
        rear[0].url.starts_with("file://") && rear[0].url.ends_with("rear.ply"),
        "{}",
        rear[0].url
    );
}

#[test]
fn every_json_message_matches_its_schema_and_the_debug_channels_add_up() {
    // fig10_on_ekbf: three robots under the formation stack with slip
    // control and an EKBF, so every JSON channel kind is there.
    let out = run_bundled(
        "fig10_on_ekbf",
        &["duration=2.5"],
        "terrasim_debug_channels",
        true,
        false,
    );
    let bytes = std::fs::read(out.join("run.mcap")).unwrap();
    let mut by_topic: BTreeMap<String, Vec<(u64, serde_json::Value)>> = BTreeMap::new();
    let mut checked = std::collections::BTreeSet::new();
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        let m = m.unwrap();
        if m.channel.message_encoding != "json" {
            continue;
        }
        let schema = m.channel.schema.as_ref().unwrap();
        assert_eq!(schema.encoding, "jsonschema");
        let schema: serde_json::Value = serde_json::from_slice(&schema.data).unwrap();
        let props = schema["properties"].as_object().unwrap();
        let msg: serde_json::Value = serde_json::from_slice(&m.data).unwrap();
        let fields = msg.as_object().unwrap();
        let mut a: Vec<&String> = fields.keys().collect();
        let mut b: Vec<&String> = props.keys().collect();
        a.sort();
        b.sort();
        assert_eq!(a, b, "{}", m.channel.topic);
        for (k, v) in fields {
            let want = props[k]["type"].as_str().unwrap();
            let ok = match want {
                "number" => v.is_number(),
                "boolean" => v.is_boolean(),
                "string" => v.is_string(),
                "array" => {
                    let item = props[k]["items"]["type"].as_str().unwrap();
                    v.as_array().unwrap().iter().all(|x| match item {
                        "number" => x.is_number(),
                        "boolean" => x.is_boolean(),
                        _ => false,
                    })
                }
                _ => false,
            };
            assert!(ok, "{} {k}: {v} is not {want}", m.channel.topic);
        }
        checked.insert(schema["title"].as_str().unwrap().to_string());
        by_topic
            .entry(m.channel.topic.clone())
            .or_default()
            .push((m.log_time, msg));
    }
    for t in [
        "terrasim.WheelState",
        "terrasim.BodyState",
        "terrasim.PlanarEstimate",
        "terrasim.ControlTrace",
        "terrasim.Sensors",
        "terrasim.GpsFix",
        "std_msgs/msg/String",
    ] {
        assert!(checked.contains(t), "{t} not recorded: {checked:?}");
    }
    let s =
        terrasim::scenario::Scenario::load(&common::repo("scenarios/fig10_on_ekbf.toml")).unwrap();
    // Each robot's URDF, once, at t = 0, as the file has it.
    for r in &s.robot {
        let d = &by_topic[&format!("/{}/robot_description", r.name)];
        assert_eq!(d.len(), 1);
        assert_eq!(d[0].0, 0);
        let urdf = std::fs::read_to_string(s.resolve(&r.urdf)).unwrap();
        assert_eq!(d[0].1["data"].as_str().unwrap(), urdf);
    }
    let cap = s.formation.as_ref().unwrap().max_side_torque;
    let left = [true, false, true, false]; // front_left, front_right, rear_left, rear_right
    for r in &s.robot {
        // From the first control tick on (not at t = 0).
        let control = &by_topic[&format!("/{}/control", r.name)];
        assert_eq!(control.len(), 250);
        for (_, c) in control {
            let sides = [
                c["sides"][0].as_f64().unwrap(),
                c["sides"][1].as_f64().unwrap(),
            ];
            assert!(sides.iter().all(|t| t.abs() <= cap + 1e-9), "{c}");
            // A wheel not held by slip control gets its side's torque,
            // shared among the side's two wheels.
            for k in 0..4 {
                let t = c["torque"][k].as_f64().unwrap();
                if !c["slip_mode"][k].as_bool().unwrap() {
                    let side = sides[usize::from(!left[k])];
                    assert!((t - side / 2.0).abs() < 1e-9, "{k}: {c}");
                }
            }
            let p = c["steer"].as_f64().unwrap();
            assert!((-1.0..=1.0).contains(&p));
        }
        // 1 Hz GPS over 2.5 s: fixes near t = 1 and 2 (and perhaps 0),
        // within a few metres of the robot.
        let gps = &by_topic[&format!("/{}/gps", r.name)];
        assert!((2..=3).contains(&gps.len()), "{gps:?}");
        let state = &by_topic[&format!("/{}/state", r.name)];
        for (t, g) in gps {
            let (_, st) = state.iter().find(|(ts, _)| ts == t).unwrap();
            let d = (g["position"][0].as_f64().unwrap() - st["position"][0].as_f64().unwrap())
                .hypot(g["position"][1].as_f64().unwrap() - st["position"][1].as_f64().unwrap());
            assert!(d < 5.0, "{d} m at {t}");
        }
        // A sample per record tick from the first sensor sample on.
        assert_eq!(by_topic[&format!("/{}/sensors", r.name)].len(), 250);
    }
}

#[test]
fn the_terrain_figure_shows_the_surfaces() {
    // sand_patch_4wd: robot_dry ground with a dry_sand_robot patch. The
    // right panel holds the patch's colour (surface index 1), the left
    // (height) panel none of it.
    let s = terrasim::scenario::Scenario::load_with(
        &common::repo("scenarios/sand_patch_4wd.toml"),
        &[terrasim::scenario::Override::parse("duration=0.05").unwrap()],
    )
    .unwrap();
    let out = std::env::temp_dir().join("terrasim_terrain_png");
    let _ = std::fs::remove_dir_all(&out);
    terrasim::run::run(
        &s,
        &RunOptions {
            out: out.clone(),
            plots: true,
            ..Default::default()
        },
    )
    .unwrap();
    let dec = png::Decoder::new(std::io::BufReader::new(
        std::fs::File::open(out.join("terrain.png")).unwrap(),
    ));
    let mut reader = dec.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut buf).unwrap();
    assert_eq!((info.width, info.height), (1400, 700));
    let blue = |x0: usize, x1: usize| {
        (0..700usize).any(|y| {
            (x0..x1).any(|x| {
                let i = 3 * (y * 1400 + x);
                buf[i..i + 3] == [89, 115, 191]
            })
        })
    };
    assert!(blue(700, 1400), "no sand patch in the surfaces panel");
    assert!(!blue(0, 700), "surface colour in the height panel");
}
