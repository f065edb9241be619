//! The replay's batches: input messages are read and run through the cycle in order, the
//! predictions they trigger are evaluated and CDR-encoded on all cores, and then everything
//! is written in the original order. The output is byte for byte what a one-thread replay
//! writes: the cycle runs on one thread in bag-time order, and each prediction is a pure
//! function of its [`Pending`] (tested by `tests/replay_offline.rs`, `--threads 1` against
//! the default).

use super::cdr;
use super::error::ReplayError;
use crate::cycle::Pending;
use crate::model::Model;
use crate::msgs::LiftPrediction;
use std::path::Path;

/// Input messages per batch: large enough that starting the workers costs nothing
/// (~20 µs against ~10 ms of work), small enough to keep memory flat (a few MiB).
pub const MESSAGES: usize = 16384;

/// Below this many predictions a batch is evaluated on the calling thread.
const PARALLEL_FROM: usize = 512;

/// One output record, in output order.
enum Record {
    /// An input message copied to the output: topic, log and publish time, sequence, and
    /// its bytes in [`Batch::data`].
    Input {
        topic: usize,
        log_time: u64,
        publish_time: u64,
        sequence: u32,
        range: (usize, usize),
    },
    /// The prediction at time `t`: index into the batch's pending predictions.
    Prediction { t: i64, index: usize },
}

/// What [`Batch::flush`] hands on, in output order.
pub enum Out<'a> {
    /// An input message to copy: output topic, log and publish time, sequence, bytes.
    Input {
        topic: usize,
        log_time: u64,
        publish_time: u64,
        sequence: u32,
        bytes: &'a [u8],
    },
    /// A prediction made at time `t` (ns), with its CDR payload.
    Prediction {
        t: i64,
        message: &'a LiftPrediction,
        bytes: &'a [u8],
    },
}

/// A prediction made and encoded by a worker.
struct Encoded {
    message: LiftPrediction,
    /// Range of its CDR payload in the worker's buffer.
    range: (usize, usize),
}

/// The output of one batch, waiting for its predictions.
#[derive(Default)]
pub struct Batch {
    records: Vec<Record>,
    data: Vec<u8>,
    pending: Vec<Pending>,
    /// Input messages in this batch.
    pub messages: usize,
}

impl Batch {
    /// An input message to copy to the output.
    pub fn input(&mut self, topic: usize, log_time: u64, publish_time: u64, sequence: u32, bytes: &[u8]) {
        let start = self.data.len();
        self.data.extend_from_slice(bytes);
        self.records.push(Record::Input {
            topic,
            log_time,
            publish_time,
            sequence,
            range: (start, self.data.len()),
        });
    }

    /// A prediction the cycle made at time `t`.
    pub fn prediction(&mut self, t: i64, p: Pending) {
        self.records.push(Record::Prediction {
            t,
            index: self.pending.len(),
        });
        self.pending.push(p);
    }

    /// Evaluates the batch's predictions on up to `threads` threads, then hands every
    /// record in order to `write`. Leaves the batch empty for reuse.
    pub fn flush(
        &mut self,
        (model, frame_id): (&Model, &str),
        threads: usize,
        output: &Path,
        mut write: impl FnMut(Out<'_>) -> Result<(), ReplayError>,
    ) -> Result<(), ReplayError> {
        let pending = std::mem::take(&mut self.pending);
        let parts = evaluate(model, frame_id, pending, threads, output)?;
        // the predictions, in order, as (part, index in part)
        let mut where_ = Vec::with_capacity(parts.iter().map(|p| p.0.len()).sum());
        for (k, part) in parts.iter().enumerate() {
            where_.extend((0..part.0.len()).map(|i| (k, i)));
        }
        for r in &self.records {
            match *r {
                Record::Input {
                    topic,
                    log_time,
                    publish_time,
                    sequence,
                    range: (a, b),
                } => write(Out::Input {
                    topic,
                    log_time,
                    publish_time,
                    sequence,
                    bytes: &self.data[a..b],
                })?,
                Record::Prediction { t, index } => {
                    let (k, i) = where_[index];
                    let (encoded, buf) = &parts[k];
                    let e = &encoded[i];
                    write(Out::Prediction {
                        t,
                        message: &e.message,
                        bytes: &buf[e.range.0..e.range.1],
                    })?;
                }
            }
        }
        self.records.clear();
        self.data.clear();
        self.messages = 0;
        Ok(())
    }
}

type Part = (Vec<Encoded>, Vec<u8>);

/// Completes and encodes `pending` in order, split into up to `threads` contiguous parts.
fn evaluate(
    model: &Model,
    frame_id: &str,
    mut pending: Vec<Pending>,
    threads: usize,
    output: &Path,
) -> Result<Vec<Part>, ReplayError> {
    let threads = if pending.len() < PARALLEL_FROM {
        1
    } else {
        threads.max(1)
    };
    if threads == 1 {
        return Ok(vec![part(model, frame_id, pending, output)?]);
    }
    let size = pending.len().div_ceil(threads);
    let mut chunks = Vec::with_capacity(threads);
    while pending.len() > size {
        let rest = pending.split_off(size);
        chunks.push(pending);
        pending = rest;
    }
    chunks.push(pending);
    std::thread::scope(|s| {
        let mut chunks = chunks.into_iter();
        let first = chunks.next().unwrap_or_default();
        let handles: Vec<_> = chunks
            .map(|c| s.spawn(move || part(model, frame_id, c, output)))
            .collect();
        let mut out = vec![part(model, frame_id, first, output)?];
        for h in handles {
            match h.join() {
                Ok(r) => out.push(r?),
                Err(_) => return Err(ReplayError::output(output, "a prediction worker panicked")),
            }
        }
        Ok(out)
    })
}

fn part(model: &Model, frame_id: &str, pending: Vec<Pending>, output: &Path) -> Result<Part, ReplayError> {
    let mut buf = Vec::with_capacity(pending.len() * 160);
    let mut scratch = Vec::with_capacity(256);
    let mut encoded = Vec::with_capacity(pending.len());
    for p in pending {
        let message = super::driver::complete(model, frame_id, p);
        cdr::encode_into(&message, &mut scratch)
            .map_err(|e| ReplayError::output(output, format!("encoding a prediction: {e}")))?;
        let start = buf.len();
        buf.extend_from_slice(&scratch);
        encoded.push(Encoded {
            message,
            range: (start, buf.len()),
        });
    }
    Ok((encoded, buf))
}
