//! The MCAP file, written on a thread of its own.
//!
//! Compressing and writing a recording cost a single-threaded run 16-19 %
//! of its time on bench case b (zstd alone ~7 % of the cycles, the rest its
//! tables evicting the physics' working set). This sink takes the messages
//! on the simulation thread with a copy into a batch and hands full
//! batches to a writer thread, which feeds them, in order, to the same
//! `mcap` writer foxglove's own MCAP sink uses, with the same channel and
//! sequence numbering: the file holds the same records it did when
//! written inline, and the same run gives the same bytes.
//!
//! A write that fails (a full disk) is kept by the writer thread and
//! reported by [`McapFile::failure`] at the next record and by
//! [`McapFile::finish`], so a run stops on it rather than simulating on
//! into a file that will not close.

use std::collections::{BTreeMap, HashMap, HashSet};
use std::fs::File;
use std::io::{BufWriter, Seek, Write};
use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{Receiver, SyncSender, sync_channel};
use std::sync::{Arc, Mutex, PoisonError};
use std::thread::JoinHandle;

use foxglove::{ChannelId, FoxgloveError, Metadata, RawChannel, Schema, Sink, SinkId};

/// Bytes of messages gathered before a batch goes to the writer thread:
/// large enough that handing over (a wake-up, ~every 45 records of one
/// robot) costs nothing per message, small enough to stay in cache and to
/// leave little for the writer when the run closes its file.
const BATCH_BYTES: usize = 64 << 10;

/// Batches in flight before the simulation waits for the writer: bounds
/// the memory held to ~4 batches when the disk is slower than the run.
const BATCHES_IN_FLIGHT: usize = 2;

/// One thing for the writer to do, in the order the run did it.
enum Op {
    /// A channel seen for the first time (foxglove's sink registers
    /// channels at their first message; so does this one, so the ids match).
    Channel {
        id: ChannelId,
        topic: String,
        encoding: String,
        schema: Option<Schema>,
        metadata: BTreeMap<String, String>,
    },
    /// A message of `len` bytes, next in the batch's data.
    Message {
        id: ChannelId,
        log_time: u64,
        len: usize,
    },
    /// A metadata record.
    Metadata {
        name: String,
        entries: BTreeMap<String, String>,
    },
    /// An attachment.
    Attachment {
        name: String,
        media_type: String,
        data: Vec<u8>,
    },
}

/// Operations and the message bytes they refer to.
#[derive(Default)]
struct Batch {
    ops: Vec<Op>,
    data: Vec<u8>,
}

/// What the simulation thread fills.
struct Filling {
    batch: Batch,
    /// Channels already announced to the writer.
    seen: HashSet<ChannelId>,
    /// None once finished.
    tx: Option<SyncSender<Batch>>,
    /// Batches the writer has emptied, filled again rather than allocated:
    /// a fresh buffer per batch is page-faulted in on the simulation thread.
    empty: Receiver<Batch>,
}

/// An MCAP file written on its own thread; a foxglove [`Sink`].
pub(super) struct McapFile {
    id: SinkId,
    filling: Mutex<Filling>,
    failed: Arc<AtomicBool>,
    thread: Mutex<Option<JoinHandle<Result<(), String>>>>,
}

impl McapFile {
    /// Create `path` (which must not exist) and start its writer thread.
    pub(super) fn create(path: &Path, options: mcap::WriteOptions) -> Result<Arc<Self>, String> {
        let out = File::create_new(path).map_err(|e| super::error::describe(&e))?;
        Self::with_writer(BufWriter::new(out), options)
    }

    /// Start writing an MCAP into `out` on a thread of its own.
    pub(super) fn with_writer<W: Write + Seek + Send + 'static>(
        out: W,
        options: mcap::WriteOptions,
    ) -> Result<Arc<Self>, String> {
        let writer = options
            .create(out)
            .map_err(|e| super::error::describe(&e))?;
        let (tx, rx) = sync_channel(BATCHES_IN_FLIGHT);
        // Room for every batch there can be (in flight, being written, being
        // filled), so that handing one back never waits.
        let (back, empty) = sync_channel(BATCHES_IN_FLIGHT + 2);
        let failed = Arc::new(AtomicBool::new(false));
        let flag = failed.clone();
        let thread = std::thread::Builder::new()
            .name("mcap-writer".into())
            .spawn(move || write_all(writer, rx, &back, &flag))
            .map_err(|e| e.to_string())?;
        Ok(Arc::new(Self {
            id: SinkId::next(),
            filling: Mutex::new(Filling {
                batch: Batch::default(),
                seen: HashSet::new(),
                tx: Some(tx),
                empty,
            }),
            failed,
            thread: Mutex::new(Some(thread)),
        }))
    }

    /// Whether a write has failed (the reason comes with [`Self::finish`]).
    pub(super) fn failure(&self) -> bool {
        self.failed.load(Ordering::Relaxed)
    }

    /// Queue a metadata record.
    pub(super) fn write_metadata(&self, name: &str, entries: BTreeMap<String, String>) {
        // As foxglove's sink: an empty record is not written.
        if entries.is_empty() {
            return;
        }
        self.push(Op::Metadata {
            name: name.into(),
            entries,
        });
    }

    /// Queue an attachment (log and create time 0: nothing wall-clock).
    pub(super) fn attach(&self, name: String, media_type: String, data: Vec<u8>) {
        self.push(Op::Attachment {
            name,
            media_type,
            data,
        });
    }

    fn push(&self, op: Op) {
        let mut f = self.lock();
        f.batch.ops.push(op);
        f.send_if_full();
    }

    fn lock(&self) -> std::sync::MutexGuard<'_, Filling> {
        self.filling.lock().unwrap_or_else(PoisonError::into_inner)
    }

    /// Hand over what is left, close the file (summary, footer) and wait
    /// for the writer; the first failure, in words. Later calls do nothing.
    pub(super) fn finish(&self) -> Result<(), String> {
        {
            let mut f = self.lock();
            f.send();
            f.tx = None;
        }
        let thread = self
            .thread
            .lock()
            .unwrap_or_else(PoisonError::into_inner)
            .take();
        match thread {
            Some(t) => t
                .join()
                .unwrap_or_else(|_| Err("the MCAP writer thread panicked".into())),
            None => Ok(()),
        }
    }
}

impl Filling {
    fn send_if_full(&mut self) {
        if self.batch.data.len() >= BATCH_BYTES || self.batch.ops.len() >= BATCH_BYTES / 64 {
            self.send();
        }
    }

    fn send(&mut self) {
        if self.batch.ops.is_empty() {
            return;
        }
        let next = self.empty.try_recv().unwrap_or_else(|_| Batch {
            ops: Vec::with_capacity(self.batch.ops.capacity()),
            data: Vec::with_capacity(self.batch.data.capacity()),
        });
        let full = std::mem::replace(&mut self.batch, next);
        if let Some(tx) = &self.tx {
            // A writer that has gone has failed; finish() says why.
            let _ = tx.send(full);
        }
    }
}

impl Drop for McapFile {
    fn drop(&mut self) {
        // A run that stops on an error still leaves a readable file.
        let _ = self.finish();
    }
}

impl Sink for McapFile {
    fn id(&self) -> SinkId {
        self.id
    }

    fn log(
        &self,
        channel: &RawChannel,
        msg: &[u8],
        metadata: &Metadata,
    ) -> Result<(), FoxgloveError> {
        let mut f = self.lock();
        if f.tx.is_none() {
            return Err(FoxgloveError::SinkClosed);
        }
        let id = channel.id();
        if f.seen.insert(id) {
            f.batch.ops.push(Op::Channel {
                id,
                topic: channel.topic().into(),
                encoding: channel.message_encoding().into(),
                schema: channel.schema().cloned(),
                metadata: channel.metadata().clone(),
            });
        }
        f.batch.data.extend_from_slice(msg);
        f.batch.ops.push(Op::Message {
            id,
            log_time: metadata.log_time,
            len: msg.len(),
        });
        f.send_if_full();
        Ok(())
    }
}

/// The writer thread: every batch in order, then the summary and footer.
/// After a failure it keeps receiving (so the run never blocks on it) and
/// writes nothing more.
fn write_all<W: Write + Seek>(
    mut writer: mcap::Writer<W>,
    rx: Receiver<Batch>,
    back: &SyncSender<Batch>,
    failed: &AtomicBool,
) -> Result<(), String> {
    let mut ids: HashMap<ChannelId, u16> = HashMap::new();
    let mut sequence: HashMap<u16, u32> = HashMap::new();
    let mut result = Ok(());
    for mut batch in rx {
        if result.is_ok() {
            result = write_batch(&mut writer, &batch, &mut ids, &mut sequence);
            if result.is_err() {
                failed.store(true, Ordering::Relaxed);
            }
        }
        batch.ops.clear();
        batch.data.clear();
        // Refused only once the run has finished: then it is dropped.
        let _ = back.try_send(batch);
    }
    result?;
    writer.finish().map_err(|e| super::error::describe(&e))?;
    writer
        .into_inner()
        .flush()
        .map_err(|e| super::error::describe(&e))
}

fn write_batch<W: Write + Seek>(
    writer: &mut mcap::Writer<W>,
    batch: &Batch,
    ids: &mut HashMap<ChannelId, u16>,
    sequence: &mut HashMap<u16, u32>,
) -> Result<(), String> {
    let err = |e: mcap::McapError| super::error::describe(&e);
    let mut at = 0;
    for op in &batch.ops {
        match op {
            Op::Channel {
                id,
                topic,
                encoding,
                schema,
                metadata,
            } => {
                let schema_id = match schema {
                    Some(s) => writer
                        .add_schema(&s.name, &s.encoding, &s.data)
                        .map_err(err)?,
                    // 0: a channel without a schema.
                    None => 0,
                };
                let mcap_id = writer
                    .add_channel(schema_id, topic, encoding, metadata)
                    .map_err(err)?;
                ids.insert(*id, mcap_id);
            }
            Op::Message { id, log_time, len } => {
                let channel_id = ids[id];
                let seq = sequence.entry(channel_id).or_insert(0);
                *seq += 1;
                writer
                    .write_to_known_channel(
                        &mcap::records::MessageHeader {
                            channel_id,
                            sequence: *seq,
                            log_time: *log_time,
                            publish_time: *log_time,
                        },
                        &batch.data[at..at + len],
                    )
                    .map_err(err)?;
                at += len;
            }
            Op::Metadata { name, entries } => writer
                .write_metadata(&mcap::records::Metadata {
                    name: name.clone(),
                    metadata: entries.clone(),
                })
                .map_err(err)?,
            Op::Attachment {
                name,
                media_type,
                data,
            } => writer
                .attach(&mcap::Attachment {
                    log_time: 0,
                    create_time: 0,
                    name: name.clone(),
                    media_type: media_type.clone(),
                    data: std::borrow::Cow::Borrowed(data),
                })
                .map_err(err)?,
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::io::Cursor;

    /// A writer that fails (as a full disk does) once `room` bytes are used.
    struct Full {
        inner: Cursor<Vec<u8>>,
        room: usize,
    }

    impl Write for Full {
        fn write(&mut self, b: &[u8]) -> std::io::Result<usize> {
            if self.inner.get_ref().len() + b.len() > self.room {
                return Err(std::io::ErrorKind::StorageFull.into());
            }
            self.inner.write(b)
        }
        fn flush(&mut self) -> std::io::Result<()> {
            Ok(())
        }
    }

    impl Seek for Full {
        fn seek(&mut self, p: std::io::SeekFrom) -> std::io::Result<u64> {
            self.inner.seek(p)
        }
    }

    /// A shared buffer, to read back what the writer thread wrote.
    #[derive(Clone, Default)]
    struct Shared(Arc<Mutex<Cursor<Vec<u8>>>>);

    impl Write for Shared {
        fn write(&mut self, b: &[u8]) -> std::io::Result<usize> {
            self.0.lock().unwrap().write(b)
        }
        fn flush(&mut self) -> std::io::Result<()> {
            Ok(())
        }
    }

    impl Seek for Shared {
        fn seek(&mut self, p: std::io::SeekFrom) -> std::io::Result<u64> {
            self.0.lock().unwrap().seek(p)
        }
    }

    /// Log the same traffic into `ctx`: two channels (one without a
    /// schema), interleaved, more than a batch's worth.
    fn traffic(ctx: &Arc<foxglove::Context>) {
        let a = ctx
            .channel_builder("/a")
            .message_encoding("json")
            .schema(Schema::new("A", "jsonschema", b"{}".to_vec()))
            .build_raw()
            .unwrap();
        let b = ctx
            .channel_builder("/b")
            .message_encoding("json")
            .build_raw()
            .unwrap();
        for k in 0..20_000u64 {
            let meta = foxglove::PartialMetadata { log_time: Some(k) };
            a.log_with_meta(format!("{{\"k\":{k}}}").as_bytes(), meta);
            if k % 3 == 0 {
                b.log_with_meta(format!("[{k},{}]", k * k).as_bytes(), meta);
            }
        }
    }

    /// Topic, schema name, sequence, log time and payload of a message.
    type Row = (String, Option<String>, u32, u64, Vec<u8>);

    fn messages(bytes: &[u8]) -> Vec<Row> {
        mcap::MessageStream::new(bytes)
            .unwrap()
            .map(|m| {
                let m = m.unwrap();
                (
                    m.channel.topic.clone(),
                    m.channel.schema.as_ref().map(|s| s.name.clone()),
                    m.sequence,
                    m.log_time,
                    m.data.to_vec(),
                )
            })
            .collect()
    }

    #[test]
    fn writes_what_foxgloves_own_sink_writes() {
        let options = || mcap::WriteOptions::new().chunk_size(Some(64 << 10));
        // The reference: foxglove's MCAP sink, inline.
        let ctx = foxglove::Context::new();
        let reference = Shared::default();
        let handle = ctx
            .mcap_writer_with_options(options())
            .create(reference.clone())
            .unwrap();
        traffic(&ctx);
        handle.close().unwrap();
        // This sink, on its thread.
        let ctx = foxglove::Context::new();
        let ours = Shared::default();
        let sink = McapFile::with_writer(ours.clone(), options()).unwrap();
        ctx.add_sink(sink.clone());
        traffic(&ctx);
        sink.finish().unwrap();
        let (r, o) = (
            reference.0.lock().unwrap().get_ref().clone(),
            ours.0.lock().unwrap().get_ref().clone(),
        );
        let (rm, om) = (messages(&r), messages(&o));
        assert_eq!(rm.len(), 20_000 + 6_667);
        assert!(rm == om, "the two files hold different messages");
        // Same chunks and summary: the same length once the header's
        // library strings (which name the writer) are set aside.
        let library = |bytes: &[u8]| {
            let mut r = mcap::read::LinearReader::new(bytes).unwrap();
            match r.next().unwrap().unwrap() {
                mcap::records::Record::Header(h) => h.library.len(),
                _ => panic!("no header first"),
            }
        };
        assert_eq!(r.len() - library(&r), o.len() - library(&o));
        // And the summary a seeking reader uses is intact.
        let summary = mcap::Summary::read(&o).unwrap().unwrap();
        assert_eq!(summary.stats.unwrap().message_count, 26_667);
    }

    #[test]
    fn a_full_disk_is_reported_and_the_run_never_blocks() {
        let ctx = foxglove::Context::new();
        let out = Full {
            inner: Cursor::new(Vec::new()),
            room: 100_000,
        };
        let options = mcap::WriteOptions::new().chunk_size(Some(16 << 10));
        let sink = McapFile::with_writer(out, options).unwrap();
        ctx.add_sink(sink.clone());
        // Far more than fits: the simulation side goes on without waiting
        // on a dead writer, and sees the failure. The first batch alone
        // overflows the room; four calls make > 4 batches, and a batch
        // is only taken once the one before it is written (2 in flight).
        for _ in 0..4 {
            traffic(&ctx);
        }
        assert!(sink.failure(), "the failure is flagged before finish");
        let e = sink.finish().unwrap_err();
        assert!(e.starts_with("the disk is full"), "{e}");
        // Finishing again does nothing more.
        assert_eq!(sink.finish(), Ok(()));
    }
}
