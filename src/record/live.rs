//! The live view: a run served over the Foxglove WebSocket protocol while
//! it runs, with the same channels and messages as its MCAP, paced to a
//! multiple of real time.
//!
//! The server is one more sink on the recorder's `Context`, so every
//! message logged goes to the MCAP and to each subscribed client alike;
//! what only a live client needs (the static `/scene`, logged once at t = 0,
//! for a client that subscribes later) is sent to that client's sink alone,
//! so the MCAP stays byte-identical to a run without `--live`.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use foxglove::websocket::{Capability, ChannelView, Client, ServerListener};
use foxglove::{Context, SinkId, WebSocketServer, WebSocketServerHandle};

/// The longest a finished run waits for the live server to wind down.
pub(crate) const STOP_WAIT: Duration = Duration::from_secs(2);

/// Where and how fast to serve a run live.
#[derive(Clone, Debug, PartialEq)]
pub struct LiveOptions {
    /// Interface to listen on (`127.0.0.1`: this machine only; `0.0.0.0`:
    /// every interface).
    pub host: String,
    /// TCP port (0: any free port; the one chosen is printed).
    pub port: u16,
    /// Simulated seconds per wall-clock second (1: real time); `None`: as
    /// fast as the simulation runs (clients may then miss messages: the
    /// server keeps at most 1024 queued per client and drops the oldest).
    pub realtime: Option<f64>,
    /// Hold the simulation at t = 0 until a client subscribes to a channel.
    pub wait: bool,
}

impl Default for LiveOptions {
    fn default() -> Self {
        Self {
            host: "127.0.0.1".into(),
            port: 8765,
            realtime: Some(1.0),
            wait: false,
        }
    }
}

/// Parse a `--realtime` value: a positive factor, or `max` (or 0) for
/// unpaced.
pub(crate) fn parse_realtime(s: &str) -> Result<Option<f64>, String> {
    if s.eq_ignore_ascii_case("max") {
        return Ok(None);
    }
    match s.parse::<f64>() {
        Ok(0.0) => Ok(None),
        Ok(x) if x.is_finite() && x > 0.0 => Ok(Some(x)),
        _ => Err(format!(
            "expected a positive factor of real time (1: real time) or `max`, got `{s}`"
        )),
    }
}

/// What the server's listener learns from clients.
#[derive(Default)]
struct Joined {
    /// Sinks of clients that subscribed to `/scene` and have not been sent it.
    scene: Mutex<Vec<SinkId>>,
    /// Some client subscribed to some channel.
    any: AtomicBool,
}

struct Listener(Arc<Joined>);

impl ServerListener for Listener {
    fn on_subscribe(&self, client: Client, channel: ChannelView) {
        if channel.topic() == super::scene::TOPIC
            && let Some(id) = client.sink_id()
        {
            self.0.scene.lock().expect("not poisoned").push(id);
        }
        self.0.any.store(true, Ordering::Release);
    }
}

/// A running live server.
pub(crate) struct LiveSink {
    handle: Option<WebSocketServerHandle>,
    /// Where clients connect: the gate in front of the server.
    gate: super::live_gate::Gate,
    joined: Arc<Joined>,
    realtime: Option<f64>,
    /// Wall-clock time of simulated t = 0: the first tick's.
    start: Option<Instant>,
    url: String,
}

/// The server could not start (the port is taken, say).
#[derive(Debug, thiserror::Error)]
#[error("cannot serve live on {host}:{port}: {message}")]
pub struct LiveError {
    /// Interface.
    pub host: String,
    /// Port.
    pub port: u16,
    /// Why.
    pub message: String,
}

impl LiveSink {
    /// Start serving `ctx`'s channels.
    pub(super) fn start(ctx: &Arc<Context>, o: &LiveOptions) -> Result<Self, LiveError> {
        let joined = Arc::new(Joined::default());
        let fail = |message: String| LiveError {
            host: o.host.clone(),
            port: o.port,
            message,
        };
        // The server itself on a loopback port of its own; clients reach it
        // through the gate only (see [`super::live_gate`]).
        let handle = WebSocketServer::new()
            .name(format!("terrasim {}", env!("CARGO_PKG_VERSION")))
            .bind("127.0.0.1", 0)
            .capabilities([Capability::Time])
            .listener(Arc::new(Listener(joined.clone())))
            .context(ctx)
            .start_blocking()
            .map_err(|e| fail(e.to_string()))?;
        let inner = std::net::SocketAddr::from(([127, 0, 0, 1], handle.port()));
        let gate = match super::live_gate::Gate::start(&o.host, o.port, inner) {
            Ok(g) => g,
            Err(e) => {
                let _ = handle.stop();
                return Err(fail(e.to_string()));
            }
        };
        let url = format!("ws://{}:{}", o.host, gate.port());
        Ok(Self {
            handle: Some(handle),
            gate,
            joined,
            realtime: o.realtime,
            start: None,
            url,
        })
    }

    /// The address clients connect to (`ws://host:port`).
    pub(crate) fn url(&self) -> &str {
        &self.url
    }

    /// Block until a client subscribes, or `stop()` says so. Returns false
    /// if stopped.
    pub(crate) fn wait_for_client(&self, stop: &dyn Fn() -> bool) -> bool {
        while !self.joined.any.load(Ordering::Acquire) {
            if stop() {
                return false;
            }
            std::thread::sleep(Duration::from_millis(20));
        }
        true
    }

    /// Clients that asked for the scene since the last call.
    pub(super) fn take_scene_requests(&self) -> Vec<SinkId> {
        std::mem::take(&mut *self.joined.scene.lock().expect("not poisoned"))
    }

    /// Tell clients the simulated time and sleep until the wall clock has
    /// caught up with `t_ns` at the chosen pace (the first call sets the
    /// clock).
    pub(super) fn tick(&mut self, t_ns: u64) {
        if let Some(h) = &self.handle {
            h.broadcast_time(t_ns);
        }
        let start = *self.start.get_or_insert_with(Instant::now);
        if let Some(x) = self.realtime {
            let due = start + Duration::from_secs_f64(t_ns as f64 * 1e-9 / x);
            let now = Instant::now();
            if due > now {
                std::thread::sleep(due - now);
            }
        }
    }

    /// Stop serving: every client connection is shut, then the server is
    /// given [`STOP_WAIT`] to wind down and left to finish in the
    /// background, so no client can hold the run.
    pub(super) fn stop(&mut self) {
        self.gate.stop();
        if let Some(h) = self.handle.take() {
            let shutdown = h.stop();
            let (tx, rx) = std::sync::mpsc::channel();
            let waiter = std::thread::Builder::new()
                .name("live-stop".into())
                .spawn(move || {
                    shutdown.wait_blocking();
                    let _ = tx.send(());
                });
            if waiter.is_ok() {
                let _ = rx.recv_timeout(STOP_WAIT);
            }
        }
    }
}

impl Drop for LiveSink {
    fn drop(&mut self) {
        self.stop();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn realtime_values() {
        assert_eq!(parse_realtime("1"), Ok(Some(1.0)));
        assert_eq!(parse_realtime("2.5"), Ok(Some(2.5)));
        assert_eq!(parse_realtime("max"), Ok(None));
        assert_eq!(parse_realtime("MAX"), Ok(None));
        assert_eq!(parse_realtime("0"), Ok(None));
        for bad in ["-1", "nan", "inf", "fast", ""] {
            let e = parse_realtime(bad).unwrap_err();
            assert!(e.contains("positive factor") && e.contains(bad), "{e}");
        }
    }
}
