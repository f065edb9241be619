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
use std::sync::mpsc::{sync_channel, Receiver, SyncSender};
use std::thread::Scope;

/// Input messages per batch: large enough that starting the workers costs nothing
/// (~20 µs against ~5 ms of work), small enough to keep memory flat (three batches in turn,
/// a few MiB; 16384 made the replay's peak RSS 40 MB instead of 32, for no speed).
pub const MESSAGES: usize = 8192;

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
    /// A prediction made at time `t` (ns): its status and stall fraction (for the
    /// summary), the message when it was asked for (`--csv`), its CDR payload.
    Prediction {
        t: i64,
        status: u8,
        stall_fraction: f64,
        message: Option<&'a LiftPrediction>,
        bytes: &'a [u8],
    },
}

/// A prediction made and encoded by a worker.
struct Encoded {
    status: u8,
    stall_fraction: f64,
    /// The message, when [`Batch::keep_messages`] asks for it.
    message: Option<Box<LiftPrediction>>,
    /// Range of its CDR payload in the worker's buffer.
    range: (usize, usize),
}

/// The output of one batch, waiting for its predictions.
#[derive(Default)]
pub struct Batch {
    records: Vec<Record>,
    data: Vec<u8>,
    pending: Vec<Pending>,
    /// The evaluated predictions, in order, in contiguous parts.
    parts: Vec<Part>,
    /// Input messages in this batch.
    pub messages: usize,
    /// Whether the predictions' messages are built beside their payloads (for `--csv`);
    /// otherwise only the payload is written, field by field.
    pub keep_messages: bool,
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

    /// Where the driver's predictions go: `(t, pending)` into this batch, in order.
    pub fn predictions(&mut self) -> impl FnMut(i64, Pending) -> Result<(), std::convert::Infallible> + '_ {
        |t, p| {
            self.records.push(Record::Prediction {
                t,
                index: self.pending.len(),
            });
            self.pending.push(p);
            Ok(())
        }
    }

    /// Evaluates and encodes the batch's predictions on up to `threads` threads (the
    /// calling one included); [`Self::write_out`] then hands them on.
    pub fn evaluate(
        &mut self,
        (model, frame_id): (&Model, &str),
        threads: usize,
        output: &Path,
    ) -> Result<(), ReplayError> {
        self.parts = evaluate((model, frame_id), &self.pending, threads, self.keep_messages, output)?;
        self.pending.clear();
        Ok(())
    }

    /// Hands every record in order to `write` (after [`Self::evaluate`]), and leaves the
    /// batch empty for reuse.
    pub fn write_out(&mut self, mut write: impl FnMut(Out<'_>) -> Result<(), ReplayError>) -> Result<(), ReplayError> {
        // the predictions, in order, as (part, index in part)
        let mut at = Vec::with_capacity(self.parts.iter().map(|p| p.0.len()).sum());
        for (k, part) in self.parts.iter().enumerate() {
            at.extend((0..part.0.len()).map(|i| (k, i)));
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
                    let (k, i) = at[index];
                    let (encoded, buf) = &self.parts[k];
                    let e = &encoded[i];
                    write(Out::Prediction {
                        t,
                        status: e.status,
                        stall_fraction: e.stall_fraction,
                        message: e.message.as_deref(),
                        bytes: &buf[e.range.0..e.range.1],
                    })?;
                }
            }
        }
        self.records.clear();
        self.data.clear();
        self.parts.clear();
        self.messages = 0;
        Ok(())
    }
}

type Part = (Vec<Encoded>, Vec<u8>);

/// Completes and encodes `pending` in order, split into up to `threads` contiguous parts.
fn evaluate(
    (model, frame_id): (&Model, &str),
    pending: &[Pending],
    threads: usize,
    keep: bool,
    output: &Path,
) -> Result<Vec<Part>, ReplayError> {
    let threads = if pending.len() < PARALLEL_FROM {
        1
    } else {
        threads.max(1)
    };
    if threads == 1 {
        return Ok(vec![part((model, frame_id), pending, keep, output)?]);
    }
    let mut chunks = pending.chunks(pending.len().div_ceil(threads));
    std::thread::scope(|s| {
        let first = chunks.next().unwrap_or_default();
        let handles: Vec<_> = chunks
            .map(|c| s.spawn(move || part((model, frame_id), c, keep, output)))
            .collect();
        let mut out = vec![part((model, frame_id), first, keep, output)?];
        for h in handles {
            match h.join() {
                Ok(r) => out.push(r?),
                Err(_) => return Err(ReplayError::output(output, "a prediction worker panicked")),
            }
        }
        Ok(out)
    })
}

/// Completes and encodes `pending` in order: a prediction to evaluate is encoded from its
/// [`Outcome`](crate::cycle::Outcome) field by field, its message built only when `keep`.
fn part(
    (model, frame_id): (&Model, &str),
    pending: &[Pending],
    keep: bool,
    output: &Path,
) -> Result<Part, ReplayError> {
    let mut buf = Vec::with_capacity(pending.len() * 192);
    let mut encoded = Vec::with_capacity(pending.len());
    let mut reuse = crate::cycle::Reuse::default();
    let failed = |e: cdr::CdrError| ReplayError::output(output, format!("encoding a prediction: {e}"));
    for p in pending {
        let start = buf.len();
        let (status, stall_fraction, message) = match p {
            Pending::Done(m) => {
                cdr::encode_append(&**m, &mut buf).map_err(failed)?;
                (m.status, m.stall_fraction, keep.then(|| m.clone()))
            }
            Pending::Evaluate(r) => {
                let o = r.outcome_reusing(model, &mut reuse);
                let stamp = crate::msgs::Time::from_nanos(o.stamp);
                cdr::encode_lift_prediction(stamp, frame_id, &o.numbers(), o.status, &o.text, &mut buf)
                    .map_err(failed)?;
                let stall_fraction = o.prediction.map_or(0.0, |p| p.stall_fraction);
                (
                    o.status,
                    stall_fraction,
                    keep.then(|| Box::new(o.into_message(frame_id))),
                )
            }
        };
        encoded.push(Encoded {
            status,
            stall_fraction,
            message,
            range: (start, buf.len()),
        });
    }
    Ok((encoded, buf))
}

/// Batches through evaluation while the next one is read: with `threads` ≥ 2 one
/// evaluation thread (splitting each batch over `threads` threads) works on batch k
/// while the calling thread writes batch k − 1 and reads batch k + 1; with 1, everything
/// on the calling thread. At most one batch is being evaluated at a time, so the
/// evaluation thread never waits to hand its result back.
pub struct Pipeline<'scope> {
    model: &'scope Model,
    frame_id: &'scope str,
    output: &'scope Path,
    worker: Option<Worker>,
    /// An empty batch to fill next.
    spare: Batch,
}

struct Worker {
    tx: SyncSender<Batch>,
    rx: Receiver<Result<Batch, ReplayError>>,
    in_flight: bool,
}

impl<'scope> Pipeline<'scope> {
    pub fn new<'env>(
        scope: &'scope Scope<'scope, 'env>,
        (model, frame_id): (&'env Model, &'env str),
        threads: usize,
        output: &'env Path,
    ) -> Result<Self, ReplayError> {
        let worker = if threads >= 2 {
            let (tx, jobs) = sync_channel::<Batch>(1);
            let (done, rx) = sync_channel::<Result<Batch, ReplayError>>(1);
            std::thread::Builder::new()
                .name("predictions".into())
                .spawn_scoped(scope, move || {
                    for mut b in jobs {
                        let r = b.evaluate((model, frame_id), threads, output).map(|()| b);
                        if done.send(r).is_err() {
                            return;
                        }
                    }
                })
                .map_err(|e| ReplayError::output(output, format!("cannot start the prediction thread: {e}")))?;
            Some(Worker {
                tx,
                rx,
                in_flight: false,
            })
        } else {
            None
        };
        Ok(Pipeline {
            model,
            frame_id,
            output,
            worker,
            spare: Batch::default(),
        })
    }

    /// Takes the full `batch` (leaving an empty one in its place) and writes, through
    /// `write`, whatever batch has finished evaluating.
    pub fn submit(
        &mut self,
        batch: &mut Batch,
        write: impl FnMut(Out<'_>) -> Result<(), ReplayError>,
    ) -> Result<(), ReplayError> {
        let Some(w) = self.worker.as_mut() else {
            batch.evaluate((self.model, self.frame_id), 1, self.output)?;
            return batch.write_out(write);
        };
        let done = if w.in_flight {
            w.in_flight = false;
            Some(Self::receive(w, self.output)?)
        } else {
            None
        };
        // the full batch goes to the evaluation thread first, and the finished one is
        // written while it works (three batches in turn: filling, evaluating, writing)
        let mut next = std::mem::take(&mut self.spare);
        next.keep_messages = batch.keep_messages;
        let full = std::mem::replace(batch, next);
        w.tx.send(full)
            .map_err(|_| ReplayError::output(self.output, "the prediction thread stopped"))?;
        w.in_flight = true;
        if let Some(mut done) = done {
            done.write_out(write)?;
            self.spare = done;
        }
        Ok(())
    }

    /// Writes the last `batch` and the one still being evaluated, in order.
    pub fn finish(
        &mut self,
        batch: &mut Batch,
        mut write: impl FnMut(Out<'_>) -> Result<(), ReplayError>,
    ) -> Result<(), ReplayError> {
        if let Some(w) = self.worker.as_mut() {
            if w.in_flight {
                w.in_flight = false;
                Self::receive(w, self.output)?.write_out(&mut write)?;
            }
        }
        batch.evaluate((self.model, self.frame_id), 1, self.output)?;
        batch.write_out(write)
    }

    fn receive(w: &mut Worker, output: &Path) -> Result<Batch, ReplayError> {
        match w.rx.recv() {
            Ok(r) => r,
            Err(_) => Err(ReplayError::output(output, "the prediction thread panicked")),
        }
    }
}
