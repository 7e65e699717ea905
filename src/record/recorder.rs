//! The recorder: one run's channels and messages, logged into a foxglove
//! `Context` whose sinks are the MCAP file and, with `--live`, the
//! WebSocket server ([`super::live`]). Frames and shapes use Foxglove's
//! well-known schemas (`foxglove.FrameTransforms`, `foxglove.SceneUpdate`,
//! through the official `foxglove` crate); per-wheel and body state go out
//! as JSON with a JSON schema, which Foxglove's plot panel reads directly.
//!
//! Every timestamp is simulation time (ns from t = 0), each run has its own
//! `Context`, and nothing wall-clock goes in: the same scenario and seed give
//! a byte-identical file, served live or not.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use foxglove::messages::{FrameTransform, FrameTransforms, SceneUpdate};
use foxglove::{Context, PartialMetadata, RawChannel, Schema};
use rapier3d::glamx::{DQuat, DVec3};
use serde::Serialize;

use super::live::{LiveOptions, LiveSink};
use super::mcap_file::McapFile;
use super::proto_channel::ProtoChannel;
use super::scene::{quat, scene_update, stamp, v3};
use super::schemas;
use crate::control::Leader;
use crate::metrics::BodyState;
use crate::sim::World;

use super::error::{RecordError, describe, record_err};

/// Per-wheel message, in double precision as every other state.
#[derive(Serialize)]
struct WheelMsg<'a> {
    slip: f64,
    slip_angle: f64,
    fx: f64,
    fy: f64,
    fz: f64,
    sinkage: f64,
    torque: f64,
    omega: f64,
    surface: &'a str,
}

struct RobotChannels {
    state: Arc<RawChannel>,
    wheels: Vec<Arc<RawChannel>>,
    /// (estimate, truth) of the filtered quantities, robots with an estimator.
    estimate: Option<(Arc<RawChannel>, Arc<RawChannel>)>,
    /// The controller's trace, robots whose controller gives one.
    control: Option<Arc<RawChannel>>,
    /// (sensor samples, GPS fixes), robots with an estimator (and so sensors).
    sensors: Option<(Arc<RawChannel>, Arc<RawChannel>)>,
    /// Time of the last GPS fix recorded, s.
    last_fix: f64,
}

/// `/NAME/sensors`: the last sample.
#[derive(Serialize)]
struct SensorsMsg<'a> {
    yaw_rate: f64,
    wheel_speed: &'a [f64],
    accel: [f64; 2],
}

/// `/NAME/gps`: a fix.
#[derive(Serialize)]
struct GpsMsg {
    position: [f64; 2],
    speed: f64,
    course: f64,
}

/// Records one run: into its MCAP file, to live clients, or both.
pub(crate) struct Recorder {
    /// The MCAP file, or what errors name when there is none.
    file: PathBuf,
    ctx: Arc<Context>,
    /// The MCAP file's sink; None without a file, or once finished.
    mcap: Option<Arc<McapFile>>,
    live: Option<LiveSink>,
    tf: ProtoChannel<FrameTransforms>,
    /// The /tf message, built once and updated in place (frame ids are fixed).
    tf_msg: FrameTransforms,
    /// Per robot and body, the body its frame hangs off (None: the world).
    parents: Vec<Vec<Option<usize>>>,
    /// The formation's leaders, each a frame of /tf.
    leaders: Vec<Leader>,
    scene: ProtoChannel<SceneUpdate>,
    /// The static scene, kept for live clients that subscribe after t = 0.
    scene_msg: Option<SceneUpdate>,
    /// `/ruts` with, per tile, the version last sent (deformable runs).
    ruts: Option<(ProtoChannel<SceneUpdate>, super::ruts::Sent)>,
    robots: Vec<RobotChannels>,
    buf: Vec<u8>,
}

/// The world's simulation time as a timestamp, ns from t = 0.
fn sim_ns(w: &World) -> u64 {
    w.state.tick * (w.model.dt * 1e9).round() as u64
}

/// Recordings with more channels than this are written without per-chunk
/// message indexes. The writer keeps, for the file's summary, one chunk
/// index per chunk (1 MiB of messages) with an entry per channel in it:
/// with 100 robots (600 channels) that grew by ~200 MB per 10 simulated
/// minutes. Without message indexes a chunk index is a few dozen bytes and
/// memory stays flat; readers still seek by time through the chunk
/// indexes and read a chunk's messages in order (the MCAP format makes
/// message indexes optional). 64 channels is 10 robots with 4 wheels.
pub(super) const MESSAGE_INDEX_CHANNELS: usize = 64;

/// Uncompressed bytes per chunk: 256 KiB, times channels / 16 for
/// recordings of many channels (at most 16 MiB; 1 MiB, the mcap crate's
/// default, at 64 channels). The last chunk is compressed while the run
/// waits to close its file: at 1 MiB that was 3.7 ms of a 0.2 s bench case
/// b run, at 256 KiB it is 0.9 ms. The writer keeps one chunk index
/// (~130-260 B) per chunk for the summary:
/// with 100 robots at 1 MiB that grew 7.9 MB over an hour (49.7 -> 57.6
/// MB); chunks 7x larger grow 7x slower, at the cost of a 7 MiB chunk
/// buffer and of up to that much lost to a SIGKILL (0.6 s of such a run).
pub(super) fn chunk_size(channels: usize) -> u64 {
    (256 << 10) * (channels / (MESSAGE_INDEX_CHANNELS / 4)).clamp(1, 64) as u64
}

/// Channels a world's recording writes at every record: /tf, and per
/// robot its state, one per wheel, four with an estimator (estimate,
/// truth, sensors, GPS) and one for a controller's trace; plus /scene.
/// The once-only `/NAME/robot_description` channels are not counted: they
/// appear in one chunk only, so they cost the chunk indexes nothing.
pub(super) fn channel_count(w: &World) -> usize {
    2 + w
        .model
        .robots
        .iter()
        .zip(&w.state.robots)
        .map(|(m, r)| {
            1 + m.desc.wheels.len()
                + 4 * usize::from(r.estimator.is_some())
                + usize::from(r.drive.trace().is_some())
        })
        .sum::<usize>()
}

/// Makes a JSON channel of a topic and schema.
type RawMaker<'a> = dyn Fn(String, &schemas::Message) -> Result<Arc<RawChannel>, RecordError> + 'a;

/// The MCAP writer's options for recording `w`. zstd level 1: ~2x faster
/// than the default level for a few % more bytes. Compressed on this
/// thread: the writer's default (a zstd worker per physical CPU) added a
/// thread per run (a study already runs one per core) and ~1 MB, for no
/// gain measurable on bench case b (rec 109 vs 109x real time, +-15 %
/// noise).
fn mcap_options(w: &World) -> foxglove::McapWriteOptions {
    let channels = channel_count(w);
    foxglove::McapWriteOptions::new()
        .compression_level(1)
        .compression_threads(0)
        .chunk_size(Some(chunk_size(channels)))
        .emit_message_indexes(channels <= MESSAGE_INDEX_CHANNELS)
        .library(format!(
            "terrasim/{} {}",
            env!("CARGO_PKG_VERSION"),
            mcap::LIBRARY_IDENTIFIER
        ))
}

/// Each robot's channels, robot by robot: estimate and its truth (with an
/// estimator), state, one per wheel, the controller's trace (when it
/// gives one), sensors and GPS (with an estimator).
fn robot_channels(w: &World, raw: &RawMaker) -> Result<Vec<RobotChannels>, RecordError> {
    let mut robots = Vec::new();
    for (m, r) in w.model.robots.iter().zip(&w.state.robots) {
        let n = &m.name;
        let estimated = r.estimator.is_some();
        let estimate = if estimated {
            Some((
                raw(format!("/{n}/estimate"), &schemas::ESTIMATE)?,
                raw(format!("/{n}/estimate_truth"), &schemas::ESTIMATE)?,
            ))
        } else {
            None
        };
        let state = raw(format!("/{n}/state"), &schemas::STATE)?;
        let wheels = m
            .desc
            .wheels
            .iter()
            .map(|wd| raw(format!("/{n}/wheel/{}", wd.link), &schemas::WHEEL))
            .collect::<Result<Vec<_>, _>>()?;
        let control = match r.drive.trace() {
            Some(_) => Some(raw(format!("/{n}/control"), &schemas::CONTROL)?),
            None => None,
        };
        let sensors = if estimated {
            Some((
                raw(format!("/{n}/sensors"), &schemas::SENSORS)?,
                raw(format!("/{n}/gps"), &schemas::GPS)?,
            ))
        } else {
            None
        };
        robots.push(RobotChannels {
            state,
            wheels,
            estimate,
            control,
            sensors,
            last_fix: f64::NEG_INFINITY,
        });
    }
    Ok(robots)
}

/// `/NAME/robot_description`: each robot's URDF as it is on disk, at t = 0.
fn log_descriptions(
    w: &World,
    raw: &RawMaker,
    err: &dyn Fn(String) -> RecordError,
) -> Result<(), RecordError> {
    for r in &w.model.robots {
        let path = &r.desc.file;
        let urdf = crate::input::read_text(path, "URDF").map_err(|e| {
            err(format!(
                "{}: cannot read the URDF for /robot_description: {}",
                path.display(),
                e.reason()
            ))
        })?;
        let ch = raw(
            format!("/{}/robot_description", r.name),
            &schemas::ROBOT_DESCRIPTION,
        )?;
        let msg = serde_json::json!({ "data": urdf }).to_string();
        ch.log_with_meta(msg.as_bytes(), PartialMetadata { log_time: Some(0) });
    }
    Ok(())
}

/// The frames of /tf: per robot and body the body its frame hangs off
/// (None: the world: a body hangs off the body its joint, the pivot,
/// attaches it to), the transforms (bodies, then wheels, per robot; then
/// the leaders) and the formation's leaders.
fn tf_tree(w: &World) -> (Vec<Vec<Option<usize>>>, Vec<FrameTransform>, Vec<Leader>) {
    let parents: Vec<Vec<Option<usize>>> = w
        .model
        .robots
        .iter()
        .map(|r| {
            (0..r.desc.bodies.len())
                .map(|b| {
                    r.desc
                        .pivots
                        .iter()
                        .find(|p| p.child == b)
                        .map(|p| p.parent)
                })
                .collect()
        })
        .collect();
    let mut transforms = Vec::new();
    for (r, parents) in w.model.robots.iter().zip(&parents) {
        for (bd, parent) in r.desc.bodies.iter().zip(parents) {
            transforms.push(FrameTransform {
                parent_frame_id: match parent {
                    Some(p) => format!("{}/{}", r.name, r.desc.bodies[*p].name),
                    None => "world".into(),
                },
                child_frame_id: format!("{}/{}", r.name, bd.name),
                ..Default::default()
            });
        }
        for wd in &r.desc.wheels {
            transforms.push(FrameTransform {
                parent_frame_id: format!("{}/{}", r.name, r.desc.bodies[wd.body].name),
                child_frame_id: format!("{}/{}", r.name, wd.link),
                translation: Some(v3(wd.centre)),
                ..Default::default()
            });
        }
    }
    let leaders = w
        .model
        .formation
        .as_ref()
        .map(|f| f.leaders())
        .unwrap_or_default();
    for k in 0..leaders.len() {
        transforms.push(FrameTransform {
            parent_frame_id: "world".into(),
            child_frame_id: super::scene::leader_frame(k),
            rotation: Some(quat(DQuat::IDENTITY)),
            ..Default::default()
        });
    }
    (parents, transforms, leaders)
}

impl Recorder {
    /// Start recording `w`: into `mcap` (a file that must not exist yet)
    /// and/or served live; the static scene goes out first.
    pub(crate) fn create(
        mcap: Option<&Path>,
        live: Option<&LiveOptions>,
        w: &World,
    ) -> Result<Self, RecordError> {
        let file = mcap.map_or_else(|| PathBuf::from("(live view)"), Path::to_path_buf);
        let err = |message: String| RecordError::Write {
            file: file.clone(),
            message,
        };
        let ctx = Context::new();
        let mcap = match mcap {
            Some(path) => {
                let sink = McapFile::create(path, mcap_options(w)).map_err(err)?;
                ctx.add_sink(sink.clone());
                Some(sink)
            }
            None => None,
        };
        // Channels are numbered in the order they are made: /tf, /scene,
        // each robot's, the descriptions', /ruts.
        let tf = ProtoChannel::new(&ctx, "/tf");
        let mut scene = ProtoChannel::new(&ctx, super::scene::TOPIC);
        let raw = |topic: String, m: &schemas::Message| {
            ctx.channel_builder(topic)
                .message_encoding("json")
                .schema(Schema::new(m.name, "jsonschema", m.schema().into_bytes()))
                .build_raw()
                .map_err(|e| err(e.to_string()))
        };
        let robots = robot_channels(w, &raw)?;
        let scene_msg = scene_update(w);
        scene
            .log(&scene_msg, 0, None)
            .map_err(|e| err(describe(&e)))?;
        log_descriptions(w, &raw, &err)?;
        let (parents, transforms, leaders) = tf_tree(w);
        let ruts = w.state.ruts.as_ref().map(|_| {
            (
                ProtoChannel::new(&ctx, super::ruts::TOPIC),
                std::collections::HashMap::new(),
            )
        });
        // Started last, so that no client can miss a channel or the scene.
        let live = live.map(|o| LiveSink::start(&ctx, o)).transpose()?;
        Ok(Self {
            file,
            ctx,
            mcap,
            scene_msg: live.is_some().then_some(scene_msg),
            live,
            tf,
            tf_msg: FrameTransforms { transforms },
            parents,
            leaders,
            scene,
            ruts,
            robots,
            buf: Vec::with_capacity(512),
        })
    }

    /// The live server, when serving.
    pub(crate) fn live(&mut self) -> Option<&mut LiveSink> {
        self.live.as_mut()
    }

    /// Record the world's current state.
    pub(crate) fn record(&mut self, w: &World) -> Result<(), RecordError> {
        if self.mcap.as_ref().is_some_and(|m| m.failure()) {
            return self.close();
        }
        let ns = sim_ns(w);
        let ts = Some(stamp(ns));
        if let (Some(live), Some(scene)) = (&self.live, &self.scene_msg) {
            for sink in live.take_scene_requests() {
                self.scene
                    .log(scene, ns, Some(sink))
                    .map_err(|e| record_err(&self.file, e))?;
            }
        }
        let mut tf = self.tf_msg.transforms.iter_mut();
        for (k, (m, r)) in w.model.robots.iter().zip(&w.state.robots).enumerate() {
            for (b, parent) in self.parents[k].iter().enumerate() {
                let (mut p, mut q) = w.body_pose(k, b);
                if let Some(pb) = parent {
                    let (pp, pq) = w.body_pose(k, *pb);
                    let inv = pq.inverse();
                    (p, q) = (inv * (p - pp), inv * q);
                }
                let t = tf.next().expect("one transform per body");
                t.timestamp = ts;
                t.translation = Some(v3(p));
                t.rotation = Some(quat(q));
            }
            for (wd, ws) in m.desc.wheels.iter().zip(&r.wheels) {
                let t = tf.next().expect("one transform per wheel");
                t.timestamp = ts;
                t.rotation = Some(quat(DQuat::from_axis_angle(wd.axis, ws.spin.angle)));
            }
            let meta = PartialMetadata { log_time: Some(ns) };
            self.buf.clear();
            serde_json::to_writer(&mut self.buf, &BodyState::of(w, k))
                .map_err(|e| record_err(&self.file, e))?;
            self.robots[k].state.log_with_meta(&self.buf, meta);
            if let (Some((est, tru)), Some((t, e))) = (&self.robots[k].estimate, w.estimate_pair(k))
            {
                for (ch, v) in [(est, &e), (tru, &t)] {
                    self.buf.clear();
                    serde_json::to_writer(&mut self.buf, v)
                        .map_err(|e| record_err(&self.file, e))?;
                    ch.log_with_meta(&self.buf, meta);
                }
            }
            for (ch, ws) in self.robots[k].wheels.iter().zip(&r.wheels) {
                let o = &ws.out;
                let m = WheelMsg {
                    slip: o.slip,
                    slip_angle: o.slip_angle,
                    fx: o.fx,
                    fy: o.fy,
                    fz: o.fz,
                    sinkage: o.sinkage,
                    torque: o.torque,
                    omega: o.omega,
                    surface: &w.model.terrain.surfaces.names[o.surface as usize],
                };
                self.buf.clear();
                serde_json::to_writer(&mut self.buf, &m).map_err(|e| record_err(&self.file, e))?;
                ch.log_with_meta(&self.buf, meta);
            }
            let rc = &mut self.robots[k];
            // Nothing before the controller's first tick.
            let trace = r.drive.trace().filter(|t| !t.torque.is_empty());
            if let (Some(ch), Some(trace)) = (&rc.control, trace) {
                self.buf.clear();
                serde_json::to_writer(&mut self.buf, trace)
                    .map_err(|e| record_err(&self.file, e))?;
                ch.log_with_meta(&self.buf, meta);
            }
            let last = r.estimator.as_ref().and_then(|e| e.last.as_ref());
            if let (Some((sensors, gps)), Some(m)) = (&rc.sensors, last) {
                let msg = SensorsMsg {
                    yaw_rate: m.yaw_rate,
                    wheel_speed: &m.wheel_speed,
                    accel: m.accel,
                };
                self.buf.clear();
                serde_json::to_writer(&mut self.buf, &msg)
                    .map_err(|e| record_err(&self.file, e))?;
                sensors.log_with_meta(&self.buf, meta);
                if let Some(fix) = m.gps.filter(|_| m.time > rc.last_fix) {
                    rc.last_fix = m.time;
                    let msg = GpsMsg {
                        position: fix.position,
                        speed: fix.speed,
                        course: fix.course,
                    };
                    self.buf.clear();
                    serde_json::to_writer(&mut self.buf, &msg)
                        .map_err(|e| record_err(&self.file, e))?;
                    gps.log_with_meta(&self.buf, meta);
                }
            }
        }
        let t = w.time();
        for (l, tr) in self.leaders.iter().zip(tf) {
            let [x, y] = l.position(t);
            tr.timestamp = ts;
            tr.translation = Some(v3(DVec3::new(x, y, w.model.terrain.grid.height(x, y))));
        }
        self.tf
            .log(&self.tf_msg, ns, None)
            .map_err(|e| record_err(&self.file, e))?;
        if ns.is_multiple_of(super::ruts::PERIOD_NS) {
            self.send_ruts(w, ns)?;
        }
        if let Some(live) = &mut self.live {
            live.tick(ns);
        }
        Ok(())
    }

    /// At the run's end (finished, interrupted or diverged): what the
    /// periodic channels still owe. `/ruts` goes out once per simulated
    /// second, so without this the ruts pressed in a run's last partial
    /// second would be missing from the file.
    pub(crate) fn record_end(&mut self, w: &World) -> Result<(), RecordError> {
        self.send_ruts(w, sim_ns(w))
    }

    /// `/ruts` at `ns`: the tiles changed since the last update, if any.
    fn send_ruts(&mut self, w: &World, ns: u64) -> Result<(), RecordError> {
        if let Some((ch, seen)) = &mut self.ruts
            && let Some(u) = super::ruts::update(&w.model.terrain, w.state.ruts.as_ref(), seen)
        {
            ch.log(&u, ns, None)
                .map_err(|e| record_err(&self.file, e))?;
        }
        Ok(())
    }

    fn err<E: std::error::Error + 'static>(&self, e: E) -> RecordError {
        record_err(&self.file, e)
    }

    /// Write what made this run into the file: the `terrasim` metadata
    /// record and the scenario and its inputs as attachments
    /// ([`super::provenance`]). Nothing without a file.
    pub(crate) fn describe_run(&self, w: &World) -> Result<(), RecordError> {
        let Some(m) = self.mcap.as_ref() else {
            return Ok(());
        };
        let (meta, inputs) =
            super::provenance::describe(&w.model.source, w.state.seed).map_err(|e| self.err(e))?;
        m.write_metadata(super::provenance::METADATA, meta);
        for i in inputs {
            m.attach(i.name, i.media_type.into(), i.data);
        }
        Ok(())
    }

    /// Stop serving, finish the file (index, footer) and return its size
    /// in bytes (0 without a file).
    pub(crate) fn finish(mut self) -> Result<u64, RecordError> {
        // The file first: what clients do can never keep it unfinished.
        let had_file = self.mcap.is_some();
        let closed = self.close();
        if let Some(mut live) = self.live.take() {
            live.stop();
        }
        if !had_file {
            return Ok(0);
        }
        closed?;
        std::fs::metadata(&self.file)
            .map(|m| m.len())
            .map_err(|e| self.err(e))
    }

    /// Detach the file from the context and close it; Ok(()) or its first
    /// failure.
    fn close(&mut self) -> Result<(), RecordError> {
        let Some(m) = self.mcap.take() else {
            return Ok(());
        };
        self.ctx.remove_sink(foxglove::Sink::id(&*m));
        m.finish().map_err(|message| RecordError::Write {
            file: self.file.clone(),
            message,
        })
    }
}

impl Drop for Recorder {
    fn drop(&mut self) {
        // A run that stops on an error still leaves a readable file.
        let _ = self.close();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn chunks_grow_with_the_channels() {
        assert_eq!(chunk_size(7), 256 << 10);
        assert_eq!(chunk_size(23), 256 << 10);
        assert_eq!(chunk_size(64), 1 << 20);
        assert_eq!(chunk_size(502), 31 * (256 << 10));
        assert_eq!(chunk_size(100_000), 16 << 20);
    }

    #[test]
    fn a_full_disk_is_said_in_words_with_the_file() {
        // What the MCAP writer returns when a write fails with ENOSPC.
        let e = mcap::McapError::Io(std::io::Error::from(std::io::ErrorKind::StorageFull));
        let r = record_err(Path::new("out/run.mcap.part"), e).to_string();
        assert!(
            r.starts_with("out/run.mcap.part: cannot write MCAP: the disk is full (I/O error"),
            "{r}"
        );
        // Other failures keep their own words and causes.
        let e = mcap::McapError::Io(std::io::Error::from(std::io::ErrorKind::PermissionDenied));
        let r = record_err(Path::new("x.mcap"), e).to_string();
        assert!(
            !r.contains("disk is full") && r.contains("ermission denied"),
            "{r}"
        );
    }
}
