//! The door in front of the live server. foxglove's WebSocket server waits
//! without end for a client's handshake, takes any number of clients, and
//! its stop waits for every connection to close, so one idle TCP connection
//! (or half an HTTP request) would keep a finished run alive, deaf to
//! SIGINT. The gate listens where the user asked instead, and for each
//! client: at most [`MAX_CLIENTS`] at once (the next is answered 503), the
//! complete HTTP upgrade request within [`HANDSHAKE`] (else dropped), then
//! spliced through to the server on a loopback port of its own. When the
//! run ends the gate shuts every connection, so the server stops at once
//! whatever the clients do.

use std::io::{Read as _, Write as _};
use std::net::{Shutdown, SocketAddr, TcpListener, TcpStream};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

/// The most clients served at once.
pub(super) const MAX_CLIENTS: usize = 16;
/// How long a client may take to send its HTTP upgrade request.
pub(super) const HANDSHAKE: Duration = Duration::from_secs(5);
/// The longest upgrade request accepted, bytes (a real one is ~500).
const REQUEST_MAX: usize = 16 << 10;

/// What the accepting thread and the client threads share.
#[derive(Default)]
struct Shared {
    stop: AtomicBool,
    active: AtomicUsize,
    /// A handle on every open socket (client and server sides), to shut.
    open: Mutex<Vec<(u64, TcpStream)>>,
    next_id: AtomicUsize,
}

impl Shared {
    fn track(&self, s: &TcpStream) -> Option<u64> {
        let id = self.next_id.fetch_add(1, Ordering::Relaxed) as u64;
        let clone = s.try_clone().ok()?;
        self.open
            .lock()
            .unwrap_or_else(|p| p.into_inner())
            .push((id, clone));
        // A stop that came between accept and here still shuts this one.
        if self.stop.load(Ordering::Acquire) {
            let _ = s.shutdown(Shutdown::Both);
        }
        Some(id)
    }

    fn forget(&self, ids: &[u64]) {
        self.open
            .lock()
            .unwrap_or_else(|p| p.into_inner())
            .retain(|(id, _)| !ids.contains(id));
    }
}

/// A listening gate.
pub(super) struct Gate {
    port: u16,
    shared: Arc<Shared>,
    accept: Option<JoinHandle<()>>,
}

impl Gate {
    /// Listen on `host:port` and pass clients on to `inner`.
    pub(super) fn start(host: &str, port: u16, inner: SocketAddr) -> std::io::Result<Self> {
        let listener = TcpListener::bind((host, port))?;
        listener.set_nonblocking(true)?;
        let port = listener.local_addr()?.port();
        let shared = Arc::new(Shared::default());
        let s = shared.clone();
        let accept = std::thread::Builder::new()
            .name("live-gate".into())
            .spawn(move || {
                while !s.stop.load(Ordering::Acquire) {
                    match listener.accept() {
                        Ok((client, _)) => admit(client, inner, &s),
                        Err(e) if e.kind() == std::io::ErrorKind::WouldBlock => {
                            std::thread::sleep(Duration::from_millis(10));
                        }
                        Err(_) => std::thread::sleep(Duration::from_millis(10)),
                    }
                }
            })?;
        Ok(Self {
            port,
            shared,
            accept: Some(accept),
        })
    }

    /// The port clients connect to.
    pub(super) fn port(&self) -> u16 {
        self.port
    }

    /// Stop accepting and shut every open connection.
    pub(super) fn stop(&mut self) {
        self.shared.stop.store(true, Ordering::Release);
        if let Some(t) = self.accept.take() {
            let _ = t.join();
        }
        for (_, s) in self
            .shared
            .open
            .lock()
            .unwrap_or_else(|p| p.into_inner())
            .drain(..)
        {
            let _ = s.shutdown(Shutdown::Both);
        }
    }
}

impl Drop for Gate {
    fn drop(&mut self) {
        self.stop();
    }
}

/// Take a new client: refused when full, else served on a thread of its own.
fn admit(mut client: TcpStream, inner: SocketAddr, s: &Arc<Shared>) {
    let _ = client.set_nonblocking(false);
    if s.active.fetch_add(1, Ordering::AcqRel) >= MAX_CLIENTS {
        s.active.fetch_sub(1, Ordering::AcqRel);
        let _ = client.set_write_timeout(Some(Duration::from_millis(200)));
        let _ = client.write_all(
            b"HTTP/1.1 503 Service Unavailable\r\nConnection: close\r\nContent-Length: 0\r\n\r\n",
        );
        return;
    }
    let s2 = s.clone();
    let started = std::thread::Builder::new()
        .name("live-client".into())
        .spawn(move || {
            serve(client, inner, &s2);
            s2.active.fetch_sub(1, Ordering::AcqRel);
        });
    if started.is_err() {
        s.active.fetch_sub(1, Ordering::AcqRel);
    }
}

/// Read the client's upgrade request (by the deadline), then splice it to
/// the server until either side closes or the gate stops.
fn serve(client: TcpStream, inner: SocketAddr, s: &Shared) {
    let Some(cid) = s.track(&client) else { return };
    let mut ids = vec![cid];
    if let Some(request) = request(&client)
        && let Ok(server) = TcpStream::connect_timeout(&inner, Duration::from_secs(2))
        && let Some(sid) = s.track(&server)
    {
        ids.push(sid);
        splice(client, server, &request);
    }
    s.forget(&ids);
}

/// The bytes of the client's HTTP request through its blank line, if they
/// come within [`HANDSHAKE`] and [`REQUEST_MAX`] bytes.
fn request(mut client: &TcpStream) -> Option<Vec<u8>> {
    let deadline = Instant::now() + HANDSHAKE;
    let mut buf = Vec::with_capacity(1024);
    let mut chunk = [0u8; 2048];
    while !buf.windows(4).any(|w| w == b"\r\n\r\n") {
        let left = deadline.checked_duration_since(Instant::now())?;
        client
            .set_read_timeout(Some(left.max(Duration::from_millis(1))))
            .ok()?;
        match client.read(&mut chunk) {
            Ok(0) | Err(_) => return None,
            Ok(n) => buf.extend_from_slice(&chunk[..n]),
        }
        if buf.len() > REQUEST_MAX {
            return None;
        }
    }
    client.set_read_timeout(None).ok()?;
    Some(buf)
}

/// Copy both ways until one side ends, then close both.
fn splice(client: TcpStream, mut server: TcpStream, request: &[u8]) {
    if server.write_all(request).is_err() {
        return;
    }
    let (Ok(mut c_read), Ok(mut s_write)) = (client.try_clone(), server.try_clone()) else {
        return;
    };
    let up = std::thread::Builder::new()
        .name("live-up".into())
        .spawn(move || {
            let _ = std::io::copy(&mut c_read, &mut s_write);
            let _ = s_write.shutdown(Shutdown::Both);
        });
    let mut c_write = &client;
    let _ = std::io::copy(&mut server, &mut c_write);
    let _ = client.shutdown(Shutdown::Both);
    let _ = server.shutdown(Shutdown::Both);
    if let Ok(t) = up {
        let _ = t.join();
    }
}
