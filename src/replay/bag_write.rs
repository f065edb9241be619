//! Writing a rosbag2 directory: one MCAP file (profile `ros2`, `cdr` channels, `ros2msg`
//! schemas, chunks uncompressed or lz4/zstd-compressed: [`ChunkCompression`]) and a
//! version-9 `metadata.yaml`.
//!
//! The directory is built under a temporary name next to the output
//! (`<OUTPUT>.partial-<pid>`) and renamed to OUTPUT only once the MCAP file is finished and
//! metadata.yaml written; on any error, or if the writer is dropped unfinished, the
//! temporary directory is removed. Nothing in the output depends on the wall clock, the
//! host or the number of threads: the same messages give byte-identical files.
//!
//! Once the topics are added, messages are handed in batches (in order, a few batches
//! in flight: bounded memory) to a writing thread that owns the MCAP writer, so chunk
//! compression runs beside the replay instead of inside it; the file is the same as
//! written on one thread.

use super::error::ReplayError;
use std::collections::BTreeMap;
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::mpsc::{sync_channel, Receiver, SyncSender};
use std::thread::JoinHandle;
use yaml_rust2::{Yaml, YamlEmitter, YamlLoader};

/// The `library` string of the MCAP header (no date, no host: deterministic).
pub fn library_string() -> String {
    format!("flipper_lift {}", env!("CARGO_PKG_VERSION"))
}

/// The QoS flipper_lift offers on `lift_prediction` (reliable, volatile, keep last 10), in
/// rosbag2's version-9 form.
pub const PREDICTION_QOS: &str = "- history: keep_last
  depth: 10
  reliability: reliable
  durability: volatile
  deadline:
    sec: 9223372036
    nsec: 854775807
  lifespan:
    sec: 9223372036
    nsec: 854775807
  liveliness: automatic
  liveliness_lease_duration:
    sec: 9223372036
    nsec: 854775807
  avoid_ros_namespace_conventions: false
";

/// A topic of the output bag.
#[derive(Debug, Clone)]
pub struct OutputTopic {
    pub name: String,
    pub type_name: String,
    /// Schema encoding (`ros2msg`) and text.
    pub schema_encoding: String,
    pub schema: Vec<u8>,
    /// `offered_qos_profiles` as YAML list text ("" for none).
    pub offered_qos_profiles: String,
    /// `type_description_hash` (RIHS01_...) or "".
    pub type_description_hash: String,
}

/// Compression of the output MCAP's chunks (`--compression`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, clap::ValueEnum)]
pub enum ChunkCompression {
    /// Uncompressed chunks, as `ros2 bag record` writes by default: the fastest.
    #[default]
    None,
    /// lz4 frames: a smaller file at some cost in time.
    Lz4,
    /// zstd (default level): the smallest file, the slowest.
    Zstd,
}

impl ChunkCompression {
    fn mcap(self) -> Option<mcap::Compression> {
        match self {
            ChunkCompression::None => None,
            ChunkCompression::Lz4 => Some(mcap::Compression::Lz4),
            ChunkCompression::Zstd => Some(mcap::Compression::Zstd),
        }
    }
}

type McapWriter = mcap::Writer<BufWriter<Writeback>>;

/// Bytes written between two early-writeback requests.
const WRITEBACK_EVERY: u64 = 8 << 20;

/// The output file, asking the kernel to start writing back every [`WRITEBACK_EVERY`]
/// bytes as they are written (`sync_file_range(SYNC_FILE_RANGE_WRITE)`, which does not
/// wait), and a thread of its own to make what is written so far durable (`fdatasync` on a
/// second descriptor of the file, at most one request pending), so that the `fsync` before
/// the output is renamed into place finds little left to write: the durability is the same
/// (that `fsync` still runs and is still checked), the wait at the end is not. On a virtual
/// disk whose host writes its cache back only on a flush, the early writeback alone does
/// not shorten that `fsync` (0.21 s of a 1.2 s replay of 241 MB here), the flushes while
/// the replay runs do (0.01 s). Elsewhere than on Linux there is no early writeback; the
/// flushing thread is the same.
struct Writeback {
    file: File,
    /// Where the next write goes.
    pos: u64,
    /// The end of the range last handed to writeback.
    started: u64,
    /// Requests to the flushing thread (`None` if it could not be started: then the final
    /// `fsync` writes everything).
    flush: Option<(SyncSender<()>, JoinHandle<()>)>,
}

impl Writeback {
    fn new(file: File) -> Self {
        let flush = file.try_clone().ok().and_then(|clone| {
            let (tx, rx) = sync_channel::<()>(1);
            std::thread::Builder::new()
                .name("bag-flush".into())
                .spawn(move || {
                    // a failure is the final fsync's to report
                    while rx.recv().is_ok() {
                        let _ = clone.sync_data();
                    }
                })
                .ok()
                .map(|th| (tx, th))
        });
        Writeback {
            file,
            pos: 0,
            started: 0,
            flush,
        }
    }

    fn start_writeback(&mut self) {
        if self.pos < self.started + WRITEBACK_EVERY {
            return;
        }
        #[cfg(target_os = "linux")]
        {
            use std::os::fd::AsRawFd;
            let (from, len) = (self.started, self.pos - self.started);
            if let (Ok(from), Ok(len)) = (i64::try_from(from), i64::try_from(len)) {
                // SAFETY: sync_file_range only reads its integer arguments; a failure (an
                // unsupported file system) leaves the final fsync to do all the writing.
                unsafe {
                    libc::sync_file_range(self.file.as_raw_fd(), from, len, libc::SYNC_FILE_RANGE_WRITE);
                }
            }
        }
        if let Some((tx, _)) = &self.flush {
            // full: a flush is pending already and will take these bytes too
            let _ = tx.try_send(());
        }
        self.started = self.pos;
    }

    /// The file, once the flushing thread has finished its last flush.
    fn into_file(mut self) -> File {
        if let Some((tx, th)) = self.flush.take() {
            drop(tx);
            let _ = th.join();
        }
        self.file
    }
}

impl Write for Writeback {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        let n = self.file.write(buf)?;
        self.pos += n as u64;
        self.start_writeback();
        Ok(n)
    }

    fn flush(&mut self) -> std::io::Result<()> {
        self.file.flush()
    }
}

impl std::io::Seek for Writeback {
    fn seek(&mut self, to: std::io::SeekFrom) -> std::io::Result<u64> {
        self.pos = self.file.seek(to)?;
        Ok(self.pos)
    }
}

/// Messages on their way to the writing thread: (channel, log time, publish time, sequence,
/// start, length) into `data`.
#[derive(Default)]
struct Batch {
    messages: Vec<(u16, u64, u64, u32, usize, usize)>,
    data: Vec<u8>,
}

/// Messages per batch, and batches in flight: 8 (about 4 MiB) so that the writing thread,
/// the longest stage on a cruise, is rarely kept waiting by a burst of the others (4 gave
/// a cruise replay 0.45–0.51 s, 8 0.41–0.44 s, 16 and 32 no more and 5–12 MB more).
const BATCH: usize = 4096;
const IN_FLIGHT: usize = 8;

/// The writing thread: its queue, the written batches it hands back for reuse, and the
/// writer it gives back when the queue closes.
struct WriterThread {
    tx: Option<SyncSender<Batch>>,
    spent: Receiver<Batch>,
    handle: Option<JoinHandle<Result<McapWriter, ReplayError>>>,
}

impl WriterThread {
    fn start(mut w: McapWriter, path: PathBuf) -> Result<Self, ReplayError> {
        let (tx, rx) = sync_channel::<Batch>(IN_FLIGHT);
        // written batches come back emptied, their buffers kept: a fresh buffer per batch
        // (about half a MiB) was mapped and zeroed by the kernel page by page, about 60 000
        // page faults for a 240 MB output
        let (spent_tx, spent) = sync_channel::<Batch>(IN_FLIGHT + 1);
        let handle = std::thread::Builder::new()
            .name("mcap writer".into())
            .spawn(move || {
                for mut b in rx {
                    for &(channel_id, log_time, publish_time, sequence, start, len) in &b.messages {
                        let header = mcap::records::MessageHeader {
                            channel_id,
                            sequence,
                            log_time,
                            publish_time,
                        };
                        w.write_to_known_channel(&header, &b.data[start..start + len])
                            .map_err(|e| ReplayError::output(&path, e))?;
                    }
                    b.messages.clear();
                    b.data.clear();
                    // full or closed: the batch is dropped, and the next one allocated
                    let _ = spent_tx.try_send(b);
                }
                Ok(w)
            })
            .map_err(|e| ReplayError::output(Path::new("."), format!("cannot start the writing thread: {e}")))?;
        Ok(WriterThread {
            tx: Some(tx),
            spent,
            handle: Some(handle),
        })
    }

    /// Queues a batch; false if the thread has stopped (its error comes from [`Self::join`]).
    fn send(&mut self, b: Batch) -> bool {
        self.tx.as_ref().is_some_and(|tx| tx.send(b).is_ok())
    }

    /// An empty batch: a written one handed back, or a new one of `data` bytes' capacity.
    fn empty_batch(&self, data: usize) -> Batch {
        self.spent.try_recv().unwrap_or_else(|_| Batch {
            messages: Vec::with_capacity(BATCH),
            data: Vec::with_capacity(data),
        })
    }

    /// Closes the queue and waits for the thread: the writer, or why it stopped.
    fn join(&mut self, path: &Path) -> Result<McapWriter, ReplayError> {
        drop(self.tx.take());
        match self.handle.take().map(JoinHandle::join) {
            Some(Ok(r)) => r,
            Some(Err(_)) => Err(ReplayError::output(path, "the writing thread panicked")),
            None => Err(ReplayError::output(path, "bag already finished")),
        }
    }
}

struct TopicState {
    topic: OutputTopic,
    channel: u16,
    count: u64,
}

/// A rosbag2 bag being written.
pub struct BagWriter {
    final_dir: PathBuf,
    tmp_dir: PathBuf,
    file_name: String,
    mcap_path: PathBuf,
    force: bool,
    mcap: Option<McapWriter>,
    thread: Option<WriterThread>,
    batch: Batch,
    topics: Vec<TopicState>,
    count: u64,
    bounds: Option<(u64, u64)>,
    finished: bool,
}

impl BagWriter {
    /// Starts a bag that will become `dir`, its chunks compressed as `compression`. Refuses
    /// an existing `dir` unless `force`.
    pub fn create(dir: &Path, force: bool, compression: ChunkCompression) -> Result<Self, ReplayError> {
        if dir.exists() && !force {
            return Err(ReplayError::output(dir, "already exists (use --force to replace it)"));
        }
        let name = dir
            .file_name()
            .and_then(|n| n.to_str())
            .filter(|n| !n.is_empty() && *n != "..")
            .ok_or_else(|| ReplayError::output(dir, "not a usable directory name"))?
            .to_string();
        let tmp_dir = partial_path(dir);
        if tmp_dir.exists() {
            std::fs::remove_dir_all(&tmp_dir).map_err(|e| ReplayError::output(&tmp_dir, e))?;
        }
        std::fs::create_dir_all(&tmp_dir).map_err(|e| ReplayError::output(&tmp_dir, e))?;
        let file_name = format!("{name}_0.mcap");
        let mut w = BagWriter {
            final_dir: dir.to_path_buf(),
            mcap_path: tmp_dir.join(&file_name),
            tmp_dir,
            file_name,
            force,
            mcap: None,
            thread: None,
            batch: Batch::default(),
            topics: Vec::new(),
            count: 0,
            bounds: None,
            finished: false,
        };
        let path = w.tmp_dir.join(&w.file_name);
        let f = File::create(&path).map_err(|e| ReplayError::output(&path, e))?;
        let opts = mcap::WriteOptions::new()
            .profile("ros2")
            .library(library_string())
            // none, lz4 and zstd are read by Foxglove, PlotJuggler, rosbag2_storage_mcap
            // and rosbags alike; the choice is recorded only in the chunks themselves
            .compression(compression.mcap())
            // no compression threads: the same bytes on every machine
            .compression_threads(0)
            .chunk_size(Some(1 << 20));
        let m = opts
            .create(BufWriter::with_capacity(1 << 20, Writeback::new(f)))
            .map_err(|e| ReplayError::output(&path, e))?;
        w.mcap = Some(m);
        Ok(w)
    }

    /// The directory the bag will be renamed to.
    pub fn final_dir(&self) -> &Path {
        &self.final_dir
    }

    /// The temporary directory being written.
    pub fn partial_dir(&self) -> &Path {
        &self.tmp_dir
    }

    fn mcap_path(&self) -> PathBuf {
        self.mcap_path.clone()
    }

    fn writer(&mut self) -> Result<&mut McapWriter, ReplayError> {
        let p = self.mcap_path();
        self.mcap
            .as_mut()
            .ok_or_else(|| ReplayError::output(&p, "bag already finished"))
    }

    /// Adds a topic; returns its index for [`BagWriter::write`].
    pub fn add_topic(&mut self, topic: OutputTopic) -> Result<usize, ReplayError> {
        let p = self.mcap_path();
        let qos = topic.offered_qos_profiles.clone();
        let w = self.writer()?;
        let schema = w
            .add_schema(&topic.type_name, &topic.schema_encoding, &topic.schema)
            .map_err(|e| ReplayError::output(&p, e))?;
        let mut meta = BTreeMap::new();
        meta.insert("offered_qos_profiles".to_string(), qos);
        let channel = w
            .add_channel(schema, &topic.name, "cdr", &meta)
            .map_err(|e| ReplayError::output(&p, e))?;
        self.topics.push(TopicState {
            topic,
            channel,
            count: 0,
        });
        Ok(self.topics.len() - 1)
    }

    /// Writes one message (CDR payload with its encapsulation header).
    pub fn write(
        &mut self,
        topic: usize,
        log_time: u64,
        publish_time: u64,
        sequence: u32,
        data: &[u8],
    ) -> Result<(), ReplayError> {
        let channel = self
            .topics
            .get(topic)
            .map(|t| t.channel)
            .ok_or_else(|| ReplayError::output(&self.mcap_path, format!("no topic {topic}")))?;
        if self.thread.is_none() {
            let Some(w) = self.mcap.take() else {
                return Err(ReplayError::output(&self.mcap_path, "bag already finished"));
            };
            self.thread = Some(WriterThread::start(w, self.mcap_path.clone())?);
        }
        let start = self.batch.data.len();
        self.batch.data.extend_from_slice(data);
        self.batch
            .messages
            .push((channel, log_time, publish_time, sequence, start, data.len()));
        if self.batch.messages.len() >= BATCH {
            self.send_batch()?;
        }
        self.topics[topic].count += 1;
        self.count += 1;
        self.bounds = Some(match self.bounds {
            None => (log_time, log_time),
            Some((a, b)) => (a.min(log_time), b.max(log_time)),
        });
        Ok(())
    }

    /// Hands the current batch to the writing thread.
    fn send_batch(&mut self) -> Result<(), ReplayError> {
        let Some(th) = self.thread.as_mut() else {
            return Err(ReplayError::output(&self.mcap_path, "bag already finished"));
        };
        let next = th.empty_batch(self.batch.data.capacity());
        let b = std::mem::replace(&mut self.batch, next);
        if !th.send(b) {
            // the thread stopped on an error: that error
            let p = self.mcap_path.clone();
            return Err(th
                .join(&p)
                .err()
                .unwrap_or_else(|| ReplayError::output(&p, "the writing thread stopped")));
        }
        Ok(())
    }

    /// Messages written so far.
    pub fn message_count(&self) -> u64 {
        self.count
    }

    /// Finishes the MCAP file, writes metadata.yaml, and renames the temporary directory to
    /// the output (replacing an existing one only when forced).
    pub fn finish(mut self) -> Result<PathBuf, ReplayError> {
        let p = self.mcap_path();
        if self.thread.is_some() {
            if !self.batch.messages.is_empty() {
                self.send_batch()?;
            }
            if let Some(mut th) = self.thread.take() {
                self.mcap = Some(th.join(&p)?);
            }
        }
        let mut w = self
            .mcap
            .take()
            .ok_or_else(|| ReplayError::output(&p, "bag already finished"))?;
        w.finish().map_err(|e| ReplayError::output(&p, e))?;
        let mut inner = w.into_inner();
        inner.flush().map_err(|e| ReplayError::output(&p, e))?;
        let f = inner
            .into_inner()
            .map_err(|e| ReplayError::output(&p, e.error()))?
            .into_file();
        f.sync_all().map_err(|e| ReplayError::output(&p, e))?;
        drop(f);
        let meta_path = self.tmp_dir.join("metadata.yaml");
        std::fs::write(&meta_path, self.metadata_yaml()).map_err(|e| ReplayError::output(&meta_path, e))?;
        if self.final_dir.exists() {
            if !self.force {
                return Err(ReplayError::output(
                    &self.final_dir,
                    "appeared while replaying (use --force to replace it)",
                ));
            }
            let old = self
                .final_dir
                .with_file_name(format!("{}.old-{}", self.dir_name(), std::process::id()));
            std::fs::rename(&self.final_dir, &old).map_err(|e| ReplayError::output(&self.final_dir, e))?;
            std::fs::rename(&self.tmp_dir, &self.final_dir).map_err(|e| ReplayError::output(&self.final_dir, e))?;
            let removed = if old.is_dir() {
                std::fs::remove_dir_all(&old)
            } else {
                std::fs::remove_file(&old)
            };
            removed.map_err(|e| ReplayError::output(&old, e))?;
        } else {
            std::fs::rename(&self.tmp_dir, &self.final_dir).map_err(|e| ReplayError::output(&self.final_dir, e))?;
        }
        self.finished = true;
        Ok(self.final_dir.clone())
    }

    fn dir_name(&self) -> String {
        self.final_dir
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default()
    }

    /// metadata.yaml in rosbag2's version-9 layout.
    fn metadata_yaml(&self) -> String {
        let (start, end) = self.bounds.unwrap_or((0, 0));
        let duration = end - start;
        let mut s = String::new();
        s.push_str("rosbag2_bagfile_information:\n");
        s.push_str("  version: 9\n");
        s.push_str("  storage_identifier: mcap\n");
        s.push_str("  duration:\n");
        s.push_str(&format!("    nanoseconds: {duration}\n"));
        s.push_str("  starting_time:\n");
        s.push_str(&format!("    nanoseconds_since_epoch: {start}\n"));
        s.push_str(&format!("  message_count: {}\n", self.count));
        s.push_str("  topics_with_message_count:\n");
        for t in &self.topics {
            s.push_str("    - topic_metadata:\n");
            s.push_str(&format!("        name: {}\n", quote(&t.topic.name)));
            s.push_str(&format!("        type: {}\n", quote(&t.topic.type_name)));
            s.push_str("        serialization_format: cdr\n");
            let qos = qos_block(&t.topic.offered_qos_profiles, "          ");
            if qos.is_empty() {
                s.push_str("        offered_qos_profiles: []\n");
            } else {
                s.push_str("        offered_qos_profiles:\n");
                s.push_str(&qos);
            }
            s.push_str(&format!(
                "        type_description_hash: {}\n",
                quote(&t.topic.type_description_hash)
            ));
            s.push_str(&format!("      message_count: {}\n", t.count));
        }
        s.push_str("  compression_format: \"\"\n");
        s.push_str("  compression_mode: \"\"\n");
        s.push_str("  relative_file_paths:\n");
        s.push_str(&format!("    - {}\n", quote(&self.file_name)));
        s.push_str("  files:\n");
        s.push_str(&format!("    - path: {}\n", quote(&self.file_name)));
        s.push_str("      starting_time:\n");
        s.push_str(&format!("        nanoseconds_since_epoch: {start}\n"));
        s.push_str("      duration:\n");
        s.push_str(&format!("        nanoseconds: {duration}\n"));
        s.push_str(&format!("      message_count: {}\n", self.count));
        s.push_str("  custom_data: ~\n");
        s.push_str("  ros_distro: \"\"\n");
        s
    }
}

impl Drop for BagWriter {
    fn drop(&mut self) {
        if !self.finished {
            if let Some(mut th) = self.thread.take() {
                let _ = th.join(&self.mcap_path);
            }
            drop(self.mcap.take());
            let _ = std::fs::remove_dir_all(&self.tmp_dir);
        }
    }
}

/// The temporary name of an output being written: `<OUTPUT>.partial-<pid>`.
pub fn partial_path(out: &Path) -> PathBuf {
    let name = out
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    out.with_file_name(format!("{name}.partial-{}", std::process::id()))
}

/// A YAML double-quoted scalar.
fn quote(s: &str) -> String {
    let mut out = String::with_capacity(s.len() + 2);
    out.push('"');
    for c in s.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            '\n' => out.push_str("\\n"),
            c if (c as u32) < 0x20 => out.push_str(&format!("\\x{:02x}", c as u32)),
            c => out.push(c),
        }
    }
    out.push('"');
    out
}

/// A QoS list (YAML text of a list) as a block indented by `indent`, or "" if empty or not
/// a list.
fn qos_block(text: &str, indent: &str) -> String {
    let Ok(docs) = YamlLoader::load_from_str(text) else {
        return String::new();
    };
    let Some(y @ Yaml::Array(a)) = docs.first() else {
        return String::new();
    };
    if a.is_empty() {
        return String::new();
    }
    let mut out = String::new();
    if YamlEmitter::new(&mut out).dump(y).is_err() {
        return String::new();
    }
    let body = out.strip_prefix("---").unwrap_or(&out).trim_start_matches('\n');
    let mut s = String::new();
    for line in body.lines() {
        s.push_str(indent);
        s.push_str(line);
        s.push('\n');
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn qos_lists_are_reindented_and_empty_ones_dropped() {
        let b = qos_block(PREDICTION_QOS, "  ");
        assert!(b.starts_with("  - history: keep_last\n"), "{b}");
        let parsed = YamlLoader::load_from_str(&b).unwrap();
        assert_eq!(parsed[0][0]["depth"].as_i64(), Some(10));
        assert_eq!(qos_block("[]", "  "), "");
        assert_eq!(qos_block("", "  "), "");
        assert_eq!(qos_block("{a: 1}", "  "), "");
    }

    fn topic() -> OutputTopic {
        OutputTopic {
            name: "/x".into(),
            type_name: "std_msgs/msg/Float64".into(),
            schema_encoding: "ros2msg".into(),
            schema: b"float64 data\n".to_vec(),
            offered_qos_profiles: String::new(),
            type_description_hash: String::new(),
        }
    }

    #[test]
    fn messages_through_the_writing_thread_arrive_complete_and_in_order() {
        let d = std::env::temp_dir().join(format!("flipper-bagwrite-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        for (compression, name) in [
            (ChunkCompression::None, ""),
            (ChunkCompression::Lz4, "lz4"),
            (ChunkCompression::Zstd, "zstd"),
        ] {
            let out = d.join("out");
            let mut w = BagWriter::create(&out, true, compression).unwrap();
            let a = w.add_topic(topic()).unwrap();
            let n = 3 * BATCH as u64 + 17;
            for i in 0..n {
                let data = (i as u32).to_le_bytes();
                w.write(a, 1000 + i, 1000 + i, i as u32, &data).unwrap();
            }
            assert_eq!(w.message_count(), n);
            w.finish().unwrap();
            let bytes = std::fs::read(out.join("out_0.mcap")).unwrap();
            let got: Vec<(u64, u32)> = mcap::MessageStream::new(&bytes)
                .unwrap()
                .map(|m| {
                    let m = m.unwrap();
                    (m.log_time, u32::from_le_bytes(m.data[..4].try_into().unwrap()))
                })
                .collect();
            let want: Vec<(u64, u32)> = (0..n).map(|i| (1000 + i, i as u32)).collect();
            assert_eq!(got, want, "{compression:?}");
            // every chunk compressed as asked
            let chunks: Vec<String> = mcap::read::LinearReader::new(&bytes)
                .unwrap()
                .filter_map(|r| match r.unwrap() {
                    mcap::records::Record::Chunk { header, .. } => Some(header.compression),
                    _ => None,
                })
                .collect();
            assert!(
                !chunks.is_empty() && chunks.iter().all(|c| c == name),
                "{compression:?}: {chunks:?}"
            );
        }
        // dropped unfinished after the thread started: nothing is left
        let out2 = d.join("out2");
        let mut w = BagWriter::create(&out2, false, ChunkCompression::default()).unwrap();
        let a = w.add_topic(topic()).unwrap();
        for i in 0..(BATCH as u64 + 5) {
            w.write(a, i, i, 0, &[1, 2, 3]).unwrap();
        }
        let partial = w.partial_dir().to_path_buf();
        assert!(partial.is_dir());
        drop(w);
        assert!(!partial.exists() && !out2.exists());
        std::fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn quoting() {
        assert_eq!(quote("/a b"), "\"/a b\"");
        assert_eq!(quote("x\"y\\"), "\"x\\\"y\\\\\"");
    }
}
