//! A protobuf channel (`/tf`, `/scene`, `/ruts`) encoded through one reused
//! heap buffer.
//!
//! foxglove's typed `Channel<T>::log` encodes every message into a 256 kB
//! buffer on the stack (its `STACK_BUFFER_SIZE`), and a frame that large is
//! probed page by page on every call: logging `/tf` cost ~4.7 us a message,
//! 40 % of what recording cost bench case b (measured with timers around
//! each part of `Recorder::record`). Encoded here into a buffer that lives as
//! long as the channel; the bytes, the channel's schema and its encoding are
//! the ones `Channel<T>` gives (unit test below), so the file does not change.

use std::marker::PhantomData;
use std::sync::Arc;

use foxglove::{Context, Encode, PartialMetadata, RawChannel, SinkId};

/// A channel of `T`, encoded with `T`'s own [`Encode`] (its schema, its
/// message encoding), logged with simulation timestamps.
pub(super) struct ProtoChannel<T: Encode> {
    raw: Arc<RawChannel>,
    buf: Vec<u8>,
    kind: PhantomData<T>,
}

impl<T: Encode> ProtoChannel<T> {
    /// Open `topic` in `ctx`, as `ctx.channel_builder(topic).build::<T>()`.
    pub(super) fn new(ctx: &Arc<Context>, topic: &str) -> Self {
        Self {
            raw: ctx.channel_builder(topic).build::<T>().into_inner(),
            buf: Vec::new(),
            kind: PhantomData,
        }
    }

    /// Log `msg` at `ns` (simulation time, ns) to every sink, or only to
    /// `sink`. Encoding into a `Vec` cannot run out of room (the one error
    /// prost's encoder has); a message that still fails to encode is not
    /// logged and the error says why.
    pub(super) fn log(&mut self, msg: &T, ns: u64, sink: Option<SinkId>) -> Result<(), T::Error> {
        if !self.raw.has_sinks() {
            return Ok(());
        }
        self.buf.clear();
        msg.encode(&mut self.buf)?;
        let meta = PartialMetadata { log_time: Some(ns) };
        self.raw.log_with_meta_to_sink(&self.buf, meta, sink);
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use foxglove::messages::{FrameTransform, FrameTransforms, Vector3};
    use foxglove::{Metadata, Sink};
    use std::sync::Mutex;

    /// What a sink was given: topic, encoding, schema, bytes, log time.
    type Got = (String, String, Option<foxglove::Schema>, Vec<u8>, u64);

    /// A sink that keeps what it is given.
    struct Keep {
        id: SinkId,
        got: Mutex<Vec<Got>>,
    }

    impl Sink for Keep {
        fn id(&self) -> SinkId {
            self.id
        }
        fn log(
            &self,
            channel: &RawChannel,
            msg: &[u8],
            metadata: &Metadata,
        ) -> Result<(), foxglove::FoxgloveError> {
            self.got.lock().unwrap().push((
                channel.topic().into(),
                channel.message_encoding().into(),
                channel.schema().cloned(),
                msg.to_vec(),
                metadata.log_time,
            ));
            Ok(())
        }
    }

    fn keep() -> Arc<Keep> {
        Arc::new(Keep {
            id: SinkId::next(),
            got: Mutex::new(Vec::new()),
        })
    }

    fn sample(k: usize) -> FrameTransforms {
        FrameTransforms {
            transforms: (0..k)
                .map(|i| FrameTransform {
                    parent_frame_id: "world".into(),
                    child_frame_id: format!("r0/link{i}"),
                    // A zero, a negative zero and ordinary values: proto3
                    // leaves default fields out, which both must agree on.
                    translation: Some(Vector3 {
                        x: i as f64 * 0.25,
                        y: -0.0,
                        z: -1.5e-7,
                    }),
                    ..Default::default()
                })
                .collect(),
        }
    }

    #[test]
    fn same_channel_and_bytes_as_foxgloves_typed_channel() {
        let (a, b) = (Context::new(), Context::new());
        let (ka, kb) = (keep(), keep());
        a.add_sink(ka.clone());
        b.add_sink(kb.clone());
        let typed = a.channel_builder("/tf").build::<FrameTransforms>();
        let mut ours = ProtoChannel::<FrameTransforms>::new(&b, "/tf");
        for (k, ns) in [(0, 0), (1, 10_000_000), (7, 20_000_000), (3, 30_000_000)] {
            let msg = sample(k);
            typed.log_with_time(&msg, ns);
            ours.log(&msg, ns, None).unwrap();
        }
        let (ga, gb) = (ka.got.lock().unwrap(), kb.got.lock().unwrap());
        assert_eq!(ga.len(), 4);
        assert_eq!(*ga, *gb);
        assert_eq!(ga[0].1, "protobuf");
        assert_eq!(ga[0].2.as_ref().unwrap().name, "foxglove.FrameTransforms");
        // The buffer is reused: a shorter message after a longer one is
        // not padded with the longer one's tail.
        assert!(gb[3].3.len() < gb[2].3.len());
    }

    #[test]
    fn to_one_sink_only() {
        let ctx = Context::new();
        let (k1, k2) = (keep(), keep());
        ctx.add_sink(k1.clone());
        ctx.add_sink(k2.clone());
        let mut ch = ProtoChannel::<FrameTransforms>::new(&ctx, "/tf");
        ch.log(&sample(2), 5, Some(k2.id)).unwrap();
        assert!(k1.got.lock().unwrap().is_empty());
        assert_eq!(k2.got.lock().unwrap().len(), 1);
    }
}
