//! `terrasim run --live`, watched by a real WebSocket client speaking the
//! Foxglove protocol (tungstenite, not the SDK that serves it): the
//! channels are advertised with their schemas, a subscription receives
//! `/tf`, the scene (sent to a client that joins after t = 0) and wheel
//! messages equal to the ones recorded in the MCAP, paced at the asked
//! fraction of real time; and the MCAP is byte-identical to a run without
//! `--live`.

use std::collections::BTreeMap;
use std::io::{BufRead, BufReader};
use std::net::TcpStream;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use foxglove::Decode as _;
use tungstenite::Message;
use tungstenite::client::IntoClientRequest;

fn out(name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn terrasim() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_terrasim"));
    c.current_dir(env!("CARGO_MANIFEST_DIR"))
        .env("RUST_BACKTRACE", "0");
    c
}

/// Simulated seconds of the runs; --realtime 1 makes the live one last this long.
const DURATION: &str = "duration=1.5";

/// Every message of a recording: topic -> [(log time, payload)].
fn recorded(mcap: &Path) -> BTreeMap<String, Vec<(u64, Vec<u8>)>> {
    let bytes = std::fs::read(mcap).unwrap();
    let mut by_topic: BTreeMap<String, Vec<(u64, Vec<u8>)>> = BTreeMap::new();
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        let m = m.unwrap();
        by_topic
            .entry(m.channel.topic.clone())
            .or_default()
            .push((m.log_time, m.data.into_owned()));
    }
    by_topic
}

/// `terrasim run straight_dry --live --port 0 ARGS --out OUT`, read up to
/// the stderr line starting with `prefix`; its rest is returned (the
/// stderr reader with it, so that the pipe stays open).
#[allow(clippy::zombie_processes)] // the callers wait for the child
fn spawn_live(
    args: &[&str],
    out: &Path,
    prefix: &str,
) -> (
    std::process::Child,
    BufReader<std::process::ChildStderr>,
    String,
) {
    let mut child = terrasim()
        .args(["run", "scenarios/straight_dry.toml", "--no-plots"])
        .args(["--live", "--port", "0"])
        .args(args)
        .arg("--out")
        .arg(out)
        .stderr(Stdio::piped())
        .stdout(Stdio::null())
        .spawn()
        .unwrap();
    let mut err = BufReader::new(child.stderr.take().unwrap());
    let mut line = String::new();
    loop {
        line.clear();
        assert!(err.read_line(&mut line).unwrap() > 0, "no line {prefix}");
        if let Some(rest) = line.strip_prefix(prefix) {
            let rest = rest.to_string();
            return (child, err, rest);
        }
    }
}

#[test]
fn a_websocket_client_sees_the_run_as_the_mcap_records_it() {
    let live_out = out("live_on");
    let (mut child, _err, line) = spawn_live(
        &["--set", DURATION, "--wait", "--realtime", "1"],
        &live_out,
        "live: open ",
    );
    let url = line.split_whitespace().next().unwrap().to_string();
    let port: u16 = url.rsplit(':').next().unwrap().parse().unwrap();
    let stream = TcpStream::connect(("127.0.0.1", port)).unwrap();
    stream
        .set_read_timeout(Some(Duration::from_secs(20)))
        .unwrap();
    let mut req = url.as_str().into_client_request().unwrap();
    req.headers_mut()
        .insert("Sec-WebSocket-Protocol", "foxglove.sdk.v1".parse().unwrap());
    let (mut ws, _) = tungstenite::client(req, stream).unwrap();

    // serverInfo, then the channels' advertisements.
    let mut channels: BTreeMap<String, serde_json::Value> = BTreeMap::new();
    let mut info = None;
    while channels.len() < 7 {
        let Message::Text(t) = ws.read().unwrap() else {
            continue;
        };
        let v: serde_json::Value = serde_json::from_str(&t).unwrap();
        match v["op"].as_str() {
            Some("serverInfo") => info = Some(v),
            Some("advertise") => {
                for c in v["channels"].as_array().unwrap() {
                    channels.insert(c["topic"].as_str().unwrap().to_string(), c.clone());
                }
            }
            _ => {}
        }
    }
    let info = info.expect("serverInfo first");
    assert!(
        info["capabilities"]
            .as_array()
            .unwrap()
            .iter()
            .any(|c| c == "time"),
        "{info}"
    );
    let wheel = "/r0/wheel/front_left_wheel";
    for topic in ["/tf", "/scene", "/r0/state", wheel] {
        assert!(channels.contains_key(topic), "{topic} not advertised");
    }
    assert_eq!(channels["/tf"]["schemaName"], "foxglove.FrameTransforms");
    assert_eq!(channels["/tf"]["encoding"], "protobuf");
    assert_eq!(channels[wheel]["encoding"], "json");
    assert!(
        channels[wheel]["schema"]
            .as_str()
            .unwrap()
            .contains("\"fz\""),
        "{}",
        channels[wheel]
    );

    // Subscribe; --wait holds the run until now.
    let subs = [(1, "/tf"), (2, "/scene"), (3, wheel)];
    let list: Vec<_> = subs
        .iter()
        .map(|(id, t)| serde_json::json!({"id": id, "channelId": channels[*t]["id"]}))
        .collect();
    ws.send(Message::text(
        serde_json::json!({"op": "subscribe", "subscriptions": list}).to_string(),
    ))
    .unwrap();
    let t0 = Instant::now();
    let mut got: BTreeMap<u32, Vec<(u64, Vec<u8>)>> = BTreeMap::new();
    let mut times = Vec::new();
    let mut last_wall = t0;
    loop {
        let msg = match ws.read() {
            Ok(m) => m,
            // The server closes the connection when the run ends.
            // A signal (another test's child exiting) is no end.
            Err(tungstenite::Error::Io(e)) if e.kind() == std::io::ErrorKind::Interrupted => {
                continue;
            }
            Err(_) => break,
        };
        match msg {
            Message::Binary(b) if b[0] == 1 => {
                let sub = u32::from_le_bytes(b[1..5].try_into().unwrap());
                let ts = u64::from_le_bytes(b[5..13].try_into().unwrap());
                got.entry(sub).or_default().push((ts, b[13..].to_vec()));
                last_wall = Instant::now();
            }
            Message::Binary(b) if b[0] == 2 => {
                times.push(u64::from_le_bytes(b[1..9].try_into().unwrap()));
            }
            Message::Close(_) => break,
            _ => {}
        }
    }
    let status = child.wait().unwrap();
    assert!(status.success(), "{status}");
    let paced = (last_wall - t0).as_secs_f64();

    // The scene arrived though it was logged before the client came.
    let scene = &got[&2];
    assert_eq!(scene.len(), 1);
    let s = foxglove::messages::SceneUpdate::decode(&scene[0].1[..]).unwrap();
    assert!(s.entities.iter().any(|e| e.id == "terrain"), "{s:?}");

    // /tf: the robot's frames, at the simulated times.
    let tf = &got[&1];
    let first = foxglove::messages::FrameTransforms::decode(&tf[0].1[..]).unwrap();
    let base = first
        .transforms
        .iter()
        .find(|t| t.child_frame_id == "r0/base_link")
        .expect("r0/base_link in /tf");
    assert_eq!(base.parent_frame_id, "world");
    // Times go up by the scenario's record period (100 Hz).
    assert!(
        tf.windows(2).all(|w| w[1].0 - w[0].0 == 10_000_000),
        "{tf:?}"
    );
    // The time broadcasts follow the simulation too.
    assert!(times.windows(2).all(|w| w[1] >= w[0]) && times.len() > 100);

    // What the client saw is what the MCAP holds, message for message (a
    // client may miss the first messages of t = 0 if it subscribes late;
    // --wait rules that out).
    let rec = recorded(&live_out.join("run.mcap"));
    assert_eq!(&got[&1], &rec["/tf"]);
    assert_eq!(&got[&3], &rec[wheel]);
    let w: serde_json::Value = serde_json::from_slice(&got[&3][50].1).unwrap();
    // A wheel of a 10 kg robot on flat ground holds about a quarter of its
    // weight (the pivot and load transfer under acceleration move it).
    let fz = w["fz"].as_f64().unwrap();
    assert!((10.0..40.0).contains(&fz), "{w}");
    assert_eq!(tf.len(), 151);

    // Real time: 1.5 simulated seconds took at least 1.4 s of wall clock
    // (sleep-based pacing never runs early; the bound leaves the first
    // tick's slack).
    assert!(paced > 1.4, "{paced} s");

    // The MCAP does not know it was served.
    let plain = out("live_off");
    let st = terrasim()
        .args([
            "run",
            "scenarios/straight_dry.toml",
            "--no-plots",
            "--set",
            DURATION,
        ])
        .arg("--out")
        .arg(&plain)
        .stdout(Stdio::null())
        .status()
        .unwrap();
    assert!(st.success());
    assert!(
        std::fs::read(plain.join("run.mcap")).unwrap()
            == std::fs::read(live_out.join("run.mcap")).unwrap(),
        "MCAP differs with --live"
    );
}

#[test]
fn live_options_are_checked() {
    // A port in use is refused with the address, before anything runs.
    let taken = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
    let port = taken.local_addr().unwrap().port().to_string();
    let o = terrasim()
        .args(["run", "scenarios/straight_dry.toml", "--no-plots", "--live"])
        .args(["--port", &port, "--out"])
        .arg(out("live_taken"))
        .output()
        .unwrap();
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success());
    assert!(
        e.contains(&format!("cannot serve live on 127.0.0.1:{port}")),
        "{e}"
    );
    // Live-only options without --live, and a bad pace.
    for args in [
        &["--port", "9000"][..],
        &["--realtime", "2"],
        &["--wait"],
        &["--live", "--realtime", "fast"],
        &["--live", "--realtime=-1"],
    ] {
        let o = terrasim()
            .args(["run", "scenarios/straight_dry.toml"])
            .args(args)
            .output()
            .unwrap();
        assert!(!o.status.success(), "{args:?}");
        let e = String::from_utf8_lossy(&o.stderr);
        assert!(
            e.contains("--live") || e.contains("positive factor"),
            "{args:?}: {e}"
        );
    }
}

#[test]
fn ctrl_c_while_waiting_for_a_client_stops_with_the_outputs_of_t0() {
    let d = out("live_wait_int");
    let (mut child, _err, _) = spawn_live(&["--wait"], &d, "live: waiting");
    let st = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(st.success());
    let status = child.wait().unwrap();
    assert_eq!(status.code(), Some(130), "{status}");
    let s: serde_json::Value =
        serde_json::from_slice(&std::fs::read(d.join("summary.json")).unwrap()).unwrap();
    assert_eq!(s["interrupted"]["ticks"], 0, "{s}");
    assert!(recorded(&d.join("run.mcap")).contains_key("/tf"));
}

/// Wait for `child` at most `limit`; a child still running then is killed
/// and the test fails (the hang this guards against).
fn wait_at_most(child: &mut std::process::Child, limit: Duration) -> std::process::ExitStatus {
    let t0 = Instant::now();
    loop {
        if let Some(st) = child.try_wait().unwrap() {
            return st;
        }
        if t0.elapsed() > limit {
            let _ = child.kill();
            let _ = child.wait();
            panic!("still running {limit:?} after it should have ended");
        }
        std::thread::sleep(Duration::from_millis(50));
    }
}

/// The port of the `live: open ws://HOST:PORT in Foxglove` line's rest.
fn port_of(line: &str) -> u16 {
    let url = line.split_whitespace().next().unwrap();
    url.rsplit(':').next().unwrap().parse().unwrap()
}

/// Clients that connect and stall: a bare TCP connection, half an HTTP
/// request, and a WebSocket client that never reads.
fn stalled_clients(port: u16) -> Vec<TcpStream> {
    use std::io::Write as _;
    let idle = TcpStream::connect(("127.0.0.1", port)).unwrap();
    let mut half = TcpStream::connect(("127.0.0.1", port)).unwrap();
    half.write_all(b"GET / HTTP/1.1\r\nHost: 127.0.0.1\r\nUpgrade: websocket\r\n")
        .unwrap();
    let stream = TcpStream::connect(("127.0.0.1", port)).unwrap();
    let mut req = format!("ws://127.0.0.1:{port}")
        .into_client_request()
        .unwrap();
    req.headers_mut()
        .insert("Sec-WebSocket-Protocol", "foxglove.sdk.v1".parse().unwrap());
    let keep = stream.try_clone().unwrap();
    let (ws, _) = tungstenite::client(req, stream).unwrap();
    std::mem::forget(ws);
    vec![idle, half, keep]
}

#[test]
fn stalled_clients_cannot_keep_a_finished_run_alive() {
    let d = out("live_stalled");
    let (mut child, _err, line) = spawn_live(
        &["--set", "duration=1.5", "--realtime", "1"],
        &d,
        "live: open ",
    );
    let _clients = stalled_clients(port_of(&line));
    // The run lasts 1.5 s of wall time; it must end, finish its outputs and
    // exit whatever the clients do (before the gate it waited for ever).
    let st = wait_at_most(&mut child, Duration::from_secs(60));
    assert!(st.success(), "{st}");
    assert!(d.join("run.mcap").exists() && !d.join("run.mcap.part").exists());
    assert!(recorded(&d.join("run.mcap")).contains_key("/tf"));
}

#[test]
fn sigterm_stops_a_run_whose_clients_stall() {
    let d = out("live_stalled_term");
    let (mut child, _err, line) = spawn_live(&["--wait"], &d, "live: open ");
    let port = port_of(&line);
    let _clients = stalled_clients(port);
    let st = Command::new("kill")
        .args(["-TERM", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(st.success());
    let status = wait_at_most(&mut child, Duration::from_secs(60));
    assert_eq!(status.code(), Some(143), "{status}");
    assert!(d.join("summary.json").exists() && d.join("run.mcap").exists());
}

#[test]
fn idle_clients_time_out_and_the_clients_are_bounded() {
    use std::io::Read as _;
    let d = out("live_bounded");
    let (mut child, _err, line) = spawn_live(&["--wait"], &d, "live: open ");
    let port = port_of(&line);
    let idle: Vec<TcpStream> = (0..16)
        .map(|_| TcpStream::connect(("127.0.0.1", port)).unwrap())
        .collect();
    // The 17th at once is told the server is full.
    std::thread::sleep(Duration::from_millis(300));
    let mut extra = TcpStream::connect(("127.0.0.1", port)).unwrap();
    extra
        .set_read_timeout(Some(Duration::from_secs(20)))
        .unwrap();
    let mut answer = String::new();
    extra.read_to_string(&mut answer).unwrap();
    assert!(answer.starts_with("HTTP/1.1 503"), "{answer:?}");
    // An idle client is dropped after the handshake time (5 s), not held.
    let mut first = &idle[0];
    first
        .set_read_timeout(Some(Duration::from_secs(30)))
        .unwrap();
    let mut buf = [0u8; 16];
    assert_eq!(first.read(&mut buf).unwrap(), 0, "an idle client was kept");
    // Then there is room again.
    std::thread::sleep(Duration::from_millis(300));
    let _clients = stalled_clients(port);
    let st = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(st.success());
    assert_eq!(
        wait_at_most(&mut child, Duration::from_secs(60)).code(),
        Some(130)
    );
}
