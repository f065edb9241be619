//! Reading rosbag2 bags: a directory (metadata.yaml naming `.mcap` or `.db3` files, or, with
//! no metadata.yaml, every `.mcap`/`.db3` file in it by name), or a bare `.mcap`/`.db3`.
//!
//! [`BagReader`] streams the messages of the topics asked for in log-time order across all
//! files (ties keep file order, then the order within the file), with bounded memory: one
//! message per file is held, merged across files. Every topic is known before the first
//! message (an MCAP file's summary section, or a first pass over a file without one; the
//! topics table of a `.db3`), with its type and the file it was found in, so a missing or
//! mistyped topic is reported before anything is written. [`read_bag`] reads a whole bag
//! into memory (tests and tools).
//!
//! A damaged file can still be found damaged partway through the stream (a chunk CRC, a
//! truncated record): the error then comes from [`BagReader::next_message`]. An MCAP file whose
//! messages are not in log-time order within the file is reported by the stream as
//! [`ReplayError::Unordered`]; open it again with that file in `sort_in_memory` to have it
//! read whole and sorted.

use super::error::ReplayError;
use std::collections::HashMap;
use std::fs::File;
use std::io::{BufReader, Read, Seek, SeekFrom};
use std::path::{Path, PathBuf};
use std::sync::mpsc::{sync_channel, Receiver};
use yaml_rust2::{Yaml, YamlLoader};

/// The message definition of a topic, as an MCAP schema record holds it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SchemaDef {
    pub name: String,
    pub encoding: String,
    pub data: Vec<u8>,
}

/// A topic seen in the input.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct TopicInfo {
    pub name: String,
    /// ROS type, e.g. `std_msgs/msg/Float64`.
    pub type_name: String,
    /// `cdr` for ROS 2.
    pub serialization_format: String,
    /// The embedded definition (MCAP schema or the db3 message_definitions table), if any.
    pub schema: Option<SchemaDef>,
    /// `offered_qos_profiles` as the file holds it (YAML text), or "".
    pub offered_qos_profiles: String,
    /// `type_description_hash` (RIHS01_...) from metadata.yaml or the db3, or "".
    pub type_description_hash: String,
    /// The first file it was seen in.
    pub file: PathBuf,
}

/// One kept message.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct InputMessage {
    pub log_time: u64,
    pub publish_time: u64,
    pub sequence: u32,
    /// Index into [`Bag::topics`].
    pub topic: usize,
    /// Index into [`Bag::files`].
    pub file: usize,
    start: usize,
    len: usize,
}

/// The messages of the wanted topics of a bag, in log-time order.
#[derive(Debug, Default)]
pub struct Bag {
    /// What was opened (the directory or the bare file).
    pub path: PathBuf,
    /// The storage files read, in order.
    pub files: Vec<PathBuf>,
    /// Every topic seen (wanted or not), in order of first appearance.
    pub topics: Vec<TopicInfo>,
    /// The kept messages, sorted by log time.
    pub messages: Vec<InputMessage>,
    arena: Vec<u8>,
}

impl Bag {
    /// The payload (CDR, with its encapsulation header) of a kept message.
    pub fn payload(&self, m: &InputMessage) -> &[u8] {
        &self.arena[m.start..m.start + m.len]
    }

    fn push(&mut self, topic: usize, file: usize, log: u64, publish: u64, seq: u32, data: &[u8]) {
        let start = self.arena.len();
        self.arena.extend_from_slice(data);
        self.messages.push(InputMessage {
            log_time: log,
            publish_time: publish,
            sequence: seq,
            topic,
            file,
            start,
            len: data.len(),
        });
    }
}

fn topic_index(topics: &[TopicInfo], name: &str) -> Option<usize> {
    topics.iter().position(|t| t.name == name)
}

fn topic_list(topics: &[TopicInfo]) -> String {
    if topics.is_empty() {
        return "none".into();
    }
    topics
        .iter()
        .map(|t| format!("{} ({})", t.name, t.type_name))
        .collect::<Vec<_>>()
        .join(", ")
}

/// The index of topic `t` in `topics`, adding it if new; a second type for a name is an error.
fn topic_slot(topics: &mut Vec<TopicInfo>, t: TopicInfo) -> Result<usize, ReplayError> {
    if let Some(i) = topic_index(topics, &t.name) {
        let old = &topics[i];
        if old.type_name != t.type_name {
            return Err(ReplayError::input(
                &t.file,
                format!(
                    "topic '{}' has type {} here but {} in {}",
                    t.name,
                    t.type_name,
                    old.type_name,
                    old.file.display()
                ),
            ));
        }
        if old.schema.is_none() && t.schema.is_some() {
            topics[i].schema = t.schema;
        }
        return Ok(i);
    }
    topics.push(t);
    Ok(topics.len() - 1)
}

/// One message of a wanted topic, as [`BagReader::next_message`] hands it out.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct MessageRef<'a> {
    pub log_time: u64,
    pub publish_time: u64,
    pub sequence: u32,
    /// Index into [`BagReader::topics`].
    pub topic: usize,
    /// Index into [`BagReader::files`].
    pub file: usize,
    /// The payload (CDR, with its encapsulation header).
    pub data: &'a [u8],
}

/// The message a source holds next (its payload buffer is reused).
#[derive(Debug, Default)]
struct Head {
    log_time: u64,
    publish_time: u64,
    sequence: u32,
    topic: usize,
    data: Vec<u8>,
}

impl Head {
    fn set(&mut self, topic: usize, log: u64, publish: u64, seq: u32, data: &[u8]) {
        self.topic = topic;
        self.log_time = log;
        self.publish_time = publish;
        self.sequence = seq;
        self.data.clear();
        self.data.extend_from_slice(data);
    }
}

/// The messages of one storage file, in order.
enum Source {
    Mcap(Box<McapStream>),
    Db3(Db3Stream),
    /// A whole file read and sorted by log time (stable).
    Sorted {
        bag: Bag,
        next: usize,
    },
}

/// Runs parsing by third-party code that can panic on a corrupt file and makes a panic an
/// error naming the file. Found by tests/prop_parsers.rs: mcap 0.26's linear reader
/// overflows a subtraction on a spliced chunk (a panic with overflow checks, a wrapped
/// count without), and rusqlite 0.37 panics on a column name that is not UTF-8.
fn guarded<T>(path: &Path, f: impl FnOnce() -> Result<T, ReplayError>) -> Result<T, ReplayError> {
    std::panic::catch_unwind(std::panic::AssertUnwindSafe(f)).unwrap_or_else(|p| {
        let what = p
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| p.downcast_ref::<String>().cloned())
            .unwrap_or_default();
        Err(ReplayError::input(
            path,
            format!("corrupt file: its parser gave up ({what})"),
        ))
    })
}

impl Source {
    /// Puts the next message into `head`; false at the end.
    fn next_into(&mut self, topics: &mut Vec<TopicInfo>, head: &mut Head) -> Result<bool, ReplayError> {
        match self {
            Source::Mcap(s) => s.next_into(topics, head),
            Source::Db3(s) => s.next_into(head),
            Source::Sorted { bag, next } => {
                let Some(m) = bag.messages.get(*next) else {
                    return Ok(false);
                };
                *next += 1;
                head.set(m.topic, m.log_time, m.publish_time, m.sequence, bag.payload(m));
                Ok(true)
            }
        }
    }
}

/// A bag being read: its files and topics, and its messages of the wanted topics streamed
/// in log-time order.
pub struct BagReader {
    /// What was opened (the directory or the bare file).
    pub path: PathBuf,
    /// The storage files, in order.
    pub files: Vec<PathBuf>,
    /// Every topic seen (wanted or not).
    pub topics: Vec<TopicInfo>,
    /// Messages of the wanted topics, when every file says how many it holds (MCAP
    /// statistics); for the progress bar only.
    pub expected_messages: Option<u64>,
    sources: Vec<Source>,
    heads: Vec<Head>,
    live: Vec<bool>,
    started: bool,
    taken: Option<usize>,
}

impl BagReader {
    /// Opens a bag for the messages of `wanted` topics. The MCAP files whose indices are in
    /// `sort_in_memory` are read whole and sorted instead of streamed.
    pub fn open(input: &Path, wanted: &[&str], sort_in_memory: &[usize]) -> Result<BagReader, ReplayError> {
        let meta = std::fs::metadata(input).map_err(|e| ReplayError::Io {
            path: input.to_path_buf(),
            err: e,
        })?;
        let mut meta_topics = HashMap::new();
        let files = if meta.is_dir() {
            let (files, mt) = bag_files(input)?;
            meta_topics = mt;
            files
        } else {
            vec![input.to_path_buf()]
        };
        let wanted: Vec<String> = wanted.iter().map(|s| s.to_string()).collect();
        let mut r = BagReader {
            path: input.to_path_buf(),
            files: files.clone(),
            topics: Vec::new(),
            expected_messages: Some(0),
            sources: Vec::new(),
            heads: Vec::new(),
            live: Vec::new(),
            started: false,
            taken: None,
        };
        for (i, f) in files.iter().enumerate() {
            let source = guarded(f, || match storage_of(f) {
                Some(Storage::Mcap) => {
                    let count = mcap_topics(f, &wanted, &meta_topics, &mut r.topics)?;
                    r.expected_messages = r.expected_messages.zip(count).map(|(a, b)| a + b);
                    let mut s = McapStream::open(f, &wanted, &meta_topics)?;
                    if sort_in_memory.contains(&i) {
                        Ok(Source::Sorted {
                            bag: s.read_sorted(i, &mut r.topics)?,
                            next: 0,
                        })
                    } else {
                        Ok(Source::Mcap(Box::new(s)))
                    }
                }
                Some(Storage::Sqlite) => {
                    r.expected_messages = None;
                    Ok(Source::Db3(Db3Stream::open(f, &wanted, &meta_topics, &mut r.topics)?))
                }
                None => Err(ReplayError::input(
                    f,
                    "not a rosbag2 storage file (expected .mcap or .db3)",
                )),
            })?;
            r.sources.push(source);
            r.heads.push(Head::default());
            r.live.push(false);
        }
        Ok(r)
    }

    /// Index of the topic called `name`, if seen.
    pub fn topic_index(&self, name: &str) -> Option<usize> {
        topic_index(&self.topics, name)
    }

    /// "name (type), ..." of every topic seen, or "none".
    pub fn topic_list(&self) -> String {
        topic_list(&self.topics)
    }

    /// Moves source `i` to its next message (false at its end); a parser panic is an error.
    fn advance(&mut self, i: usize) -> Result<bool, ReplayError> {
        let (source, head) = (&mut self.sources[i], &mut self.heads[i]);
        let topics = &mut self.topics;
        guarded(&self.files[i], || source.next_into(topics, head))
    }

    /// The next message in log-time order (the earliest file on equal times), or None at
    /// the end of every file.
    pub fn next_message(&mut self) -> Result<Option<MessageRef<'_>>, ReplayError> {
        if !self.started {
            self.started = true;
            for i in 0..self.sources.len() {
                self.live[i] = self.advance(i)?;
            }
        } else if let Some(i) = self.taken.take() {
            self.live[i] = self.advance(i)?;
        }
        let mut best: Option<usize> = None;
        for (i, h) in self.heads.iter().enumerate() {
            if self.live[i] && best.is_none_or(|b| h.log_time < self.heads[b].log_time) {
                best = Some(i);
            }
        }
        let Some(i) = best else {
            return Ok(None);
        };
        self.taken = Some(i);
        let h = &self.heads[i];
        Ok(Some(MessageRef {
            log_time: h.log_time,
            publish_time: h.publish_time,
            sequence: h.sequence,
            topic: h.topic,
            file: i,
            data: &h.data,
        }))
    }
}

/// What metadata.yaml says about one topic.
#[derive(Debug, Clone, Default)]
struct MetaTopic {
    qos: String,
    hash: String,
}

/// Reads a whole bag into memory: the messages of `wanted` topics in log-time order.
pub fn read_bag(input: &Path, wanted: &[&str]) -> Result<Bag, ReplayError> {
    let n = match std::fs::metadata(input) {
        Ok(m) if m.is_dir() => bag_files(input)?.0.len(),
        _ => 1,
    };
    let all: Vec<usize> = (0..n).collect();
    let mut r = BagReader::open(input, wanted, &all)?;
    let mut bag = Bag::default();
    while let Some(m) = r.next_message()? {
        bag.push(m.topic, m.file, m.log_time, m.publish_time, m.sequence, m.data);
    }
    bag.path = r.path;
    bag.files = r.files;
    bag.topics = r.topics;
    Ok(bag)
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Storage {
    Mcap,
    Sqlite,
}

fn storage_of(p: &Path) -> Option<Storage> {
    match p.extension().and_then(|e| e.to_str()) {
        Some("mcap") => Some(Storage::Mcap),
        Some("db3") => Some(Storage::Sqlite),
        _ => None,
    }
}

/// The storage files of a bag directory, and what metadata.yaml says of its topics.
fn bag_files(dir: &Path) -> Result<(Vec<PathBuf>, HashMap<String, MetaTopic>), ReplayError> {
    let meta_path = dir.join("metadata.yaml");
    match std::fs::read_to_string(&meta_path) {
        Ok(text) => parse_metadata(dir, &meta_path, &text),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            let rd = std::fs::read_dir(dir).map_err(|e| ReplayError::Io {
                path: dir.to_path_buf(),
                err: e,
            })?;
            let mut files = Vec::new();
            for entry in rd {
                let entry = entry.map_err(|e| ReplayError::Io {
                    path: dir.to_path_buf(),
                    err: e,
                })?;
                let p = entry.path();
                if p.is_file() && storage_of(&p).is_some() {
                    files.push(p);
                }
            }
            files.sort();
            if files.is_empty() {
                return Err(ReplayError::input(
                    dir,
                    "not a rosbag2 bag: no metadata.yaml and no .mcap or .db3 file",
                ));
            }
            Ok((files, HashMap::new()))
        }
        Err(e) => Err(ReplayError::Io {
            path: meta_path,
            err: e,
        }),
    }
}

fn parse_metadata(
    dir: &Path,
    meta_path: &Path,
    text: &str,
) -> Result<(Vec<PathBuf>, HashMap<String, MetaTopic>), ReplayError> {
    let bad = |p: String| ReplayError::input(meta_path, p);
    let docs = YamlLoader::load_from_str(text).map_err(|e| bad(format!("not valid YAML: {e}")))?;
    let info = docs
        .first()
        .map(|d| &d["rosbag2_bagfile_information"])
        .filter(|i| !i.is_badvalue())
        .ok_or_else(|| bad("no rosbag2_bagfile_information: not a rosbag2 metadata file".into()))?;
    let storage = info["storage_identifier"].as_str().unwrap_or("");
    if !matches!(storage, "mcap" | "sqlite3") {
        return Err(bad(format!(
            "storage_identifier '{storage}' is not supported (mcap or sqlite3)"
        )));
    }
    let comp = info["compression_mode"].as_str().unwrap_or("");
    if !comp.is_empty() && !comp.eq_ignore_ascii_case("none") {
        return Err(bad(format!(
            "compressed bags (compression_mode {comp}) are not supported; decompress first"
        )));
    }
    let paths = info["relative_file_paths"]
        .as_vec()
        .ok_or_else(|| bad("relative_file_paths is missing".into()))?;
    let mut files = Vec::new();
    for p in paths {
        let rel = p
            .as_str()
            .ok_or_else(|| bad("relative_file_paths holds a non-string".into()))?;
        let f = dir.join(rel);
        if !f.is_file() {
            return Err(ReplayError::input(
                &f,
                format!("listed in {} but missing", meta_path.display()),
            ));
        }
        files.push(f);
    }
    if files.is_empty() {
        return Err(bad("relative_file_paths is empty".into()));
    }
    let mut topics = HashMap::new();
    if let Some(list) = info["topics_with_message_count"].as_vec() {
        for t in list {
            let tm = &t["topic_metadata"];
            let Some(name) = tm["name"].as_str() else {
                continue;
            };
            let qos = match &tm["offered_qos_profiles"] {
                Yaml::String(s) => s.clone(),
                y @ Yaml::Array(_) => {
                    let mut out = String::new();
                    let mut em = yaml_rust2::YamlEmitter::new(&mut out);
                    if em.dump(y).is_ok() {
                        out.trim_start_matches("---").trim().to_string()
                    } else {
                        String::new()
                    }
                }
                _ => String::new(),
            };
            let hash = tm["type_description_hash"].as_str().unwrap_or("").to_string();
            topics.insert(name.to_string(), MetaTopic { qos, hash });
        }
    }
    Ok((files, topics))
}

/// The wanted-topic message counts of an MCAP file, if its statistics give them.
type Count = Option<u64>;

/// Registers the topics of an MCAP file: from its summary section when it has one (a few
/// reads at the end of the file), else from a first pass over the whole file (which also
/// finds a damaged or truncated file before anything is written).
fn mcap_topics(
    path: &Path,
    wanted: &[String],
    meta: &HashMap<String, MetaTopic>,
    topics: &mut Vec<TopicInfo>,
) -> Result<Count, ReplayError> {
    if let Some(records) = mcap_summary(path) {
        let mut schemas = HashMap::new();
        let mut channels = HashMap::new();
        let mut counts = None;
        for (opcode, body) in &records {
            let Ok(rec) = mcap::read::parse_record(*opcode, body) else {
                return mcap_topics_by_pass(path, meta, topics);
            };
            match rec {
                mcap::records::Record::Statistics(s) => counts = Some(s.channel_message_counts),
                rec => {
                    if on_definition(path, rec, wanted, meta, topics, &mut schemas, &mut channels).is_err() {
                        return mcap_topics_by_pass(path, meta, topics);
                    }
                }
            }
        }
        if !channels.is_empty() {
            let count = counts.map(|c| {
                channels
                    .iter()
                    .filter(|(_, (_, keep))| *keep)
                    .map(|(id, _)| c.get(id).copied().unwrap_or(0))
                    .sum()
            });
            return Ok(count);
        }
    }
    mcap_topics_by_pass(path, meta, topics)
}

/// The first pass: every record read (and checked), the topics registered, no message kept.
fn mcap_topics_by_pass(
    path: &Path,
    meta: &HashMap<String, MetaTopic>,
    topics: &mut Vec<TopicInfo>,
) -> Result<Count, ReplayError> {
    let mut s = McapStream::open(path, &[], meta)?;
    let mut head = Head::default();
    while s.next_into(topics, &mut head)? {}
    Ok(None)
}

/// The records (opcode, body) of an MCAP file's summary section, if the file ends in a
/// valid footer and magic, names a summary section and its CRC (when given) matches.
/// Anything unexpected gives None (the caller then reads the whole file).
fn mcap_summary(path: &Path) -> Option<Vec<(u8, Vec<u8>)>> {
    const FOOTER_LEN: u64 = 1 + 8 + 8 + 8 + 4;
    let magic = mcap::MAGIC;
    let mut f = File::open(path).ok()?;
    let len = f.metadata().ok()?.len();
    let tail_len = FOOTER_LEN + magic.len() as u64;
    if len < tail_len + magic.len() as u64 {
        return None;
    }
    let mut tail = vec![0u8; tail_len as usize];
    f.seek(SeekFrom::Start(len - tail_len)).ok()?;
    f.read_exact(&mut tail).ok()?;
    if &tail[FOOTER_LEN as usize..] != magic || tail[0] != mcap::records::op::FOOTER {
        return None;
    }
    let u64_at = |b: &[u8], i: usize| u64::from_le_bytes(b[i..i + 8].try_into().unwrap_or([0; 8]));
    if u64_at(&tail, 1) != 20 {
        return None;
    }
    let summary_start = u64_at(&tail, 9);
    let crc = u32::from_le_bytes(tail[25..29].try_into().ok()?);
    let footer_start = len - tail_len;
    if summary_start == 0 || summary_start < magic.len() as u64 || summary_start > footer_start {
        return None;
    }
    let mut summary = vec![0u8; (footer_start - summary_start) as usize];
    f.seek(SeekFrom::Start(summary_start)).ok()?;
    f.read_exact(&mut summary).ok()?;
    if crc != 0 {
        let mut h = crc32fast::Hasher::new();
        h.update(&summary);
        h.update(&tail[..25]);
        if h.finalize() != crc {
            return None;
        }
    }
    let mut out = Vec::new();
    let mut rest: &[u8] = &summary;
    while !rest.is_empty() {
        if rest.len() < 9 {
            return None;
        }
        let opcode = rest[0];
        let n = usize::try_from(u64_at(rest, 1)).ok()?;
        let body = rest.get(9..9usize.checked_add(n)?)?;
        out.push((opcode, body.to_vec()));
        rest = &rest[9 + n..];
    }
    Some(out)
}

/// A Schema or Channel record: remembered, and a channel's topic registered with whether it
/// is wanted. Other records are ignored.
fn on_definition(
    path: &Path,
    rec: mcap::records::Record<'_>,
    wanted: &[String],
    meta: &HashMap<String, MetaTopic>,
    topics: &mut Vec<TopicInfo>,
    schemas: &mut HashMap<u16, SchemaDef>,
    channels: &mut HashMap<u16, (usize, bool)>,
) -> Result<(), ReplayError> {
    use mcap::records::Record;
    match rec {
        Record::Schema { header, data } => {
            schemas.insert(
                header.id,
                SchemaDef {
                    name: header.name.clone(),
                    encoding: header.encoding.clone(),
                    data: data.into_owned(),
                },
            );
        }
        Record::Channel(c) => {
            if channels.contains_key(&c.id) {
                return Ok(()); // repeated in the summary section
            }
            let schema = if c.schema_id == 0 {
                None
            } else {
                Some(schemas.get(&c.schema_id).cloned().ok_or_else(|| {
                    ReplayError::input(
                        path,
                        format!(
                            "channel {} ('{}') refers to schema {} which is not defined before it",
                            c.id, c.topic, c.schema_id
                        ),
                    )
                })?)
            };
            let m = meta.get(&c.topic).cloned().unwrap_or_default();
            let qos = c.metadata.get("offered_qos_profiles").cloned().unwrap_or(m.qos);
            let info = TopicInfo {
                name: c.topic.clone(),
                type_name: schema.as_ref().map(|s| s.name.clone()).unwrap_or_default(),
                serialization_format: c.message_encoding.clone(),
                schema,
                offered_qos_profiles: qos,
                type_description_hash: m.hash,
                file: path.to_path_buf(),
            };
            let keep = wanted.contains(&info.name);
            let idx = topic_slot(topics, info)?;
            channels.insert(c.id, (idx, keep));
        }
        _ => {}
    }
    Ok(())
}

/// An MCAP file read record by record with the mcap crate's sans-io linear reader through a
/// buffered file, so a truncated or corrupt file is an error (never a panic, never a huge
/// allocation) and memory stays bounded (one chunk).
struct McapStream {
    path: PathBuf,
    file: BufReader<File>,
    reader: mcap::sans_io::linear_reader::LinearReader,
    wanted: Vec<String>,
    meta: HashMap<String, MetaTopic>,
    schemas: HashMap<u16, SchemaDef>,
    // channel id -> (topic index, kept?)
    channels: HashMap<u16, (usize, bool)>,
    saw_footer: bool,
    done: bool,
    /// Report a message earlier than the previous one as [`ReplayError::Unordered`].
    check_order: bool,
    last_time: u64,
}

impl McapStream {
    fn open(path: &Path, wanted: &[String], meta: &HashMap<String, MetaTopic>) -> Result<Self, ReplayError> {
        use mcap::sans_io::linear_reader::{LinearReader, LinearReaderOptions};
        let io = |e| ReplayError::Io {
            path: path.to_path_buf(),
            err: e,
        };
        let file = File::open(path).map_err(io)?;
        let len = file.metadata().map_err(io)?.len();
        let limit = usize::try_from(len).unwrap_or(usize::MAX).max(1 << 20);
        let reader = LinearReader::new_with_options(
            LinearReaderOptions::default()
                .with_record_length_limit(limit)
                .with_validate_chunk_crcs(true)
                // records between the chunks (message indexes) are covered only by the data
                // section CRC: one flipped opcode bit turns an index into a "message"
                // (found by tests/prop_parsers.rs); checked at the data end when written
                .with_validate_data_section_crc(true)
                .with_emit_chunks(false),
        );
        Ok(McapStream {
            path: path.to_path_buf(),
            file: BufReader::with_capacity(1 << 20, file),
            reader,
            wanted: wanted.to_vec(),
            meta: meta.clone(),
            schemas: HashMap::new(),
            channels: HashMap::new(),
            saw_footer: false,
            done: false,
            check_order: true,
            last_time: 0,
        })
    }

    /// The whole file, sorted by log time (stable).
    fn read_sorted(&mut self, file_index: usize, topics: &mut Vec<TopicInfo>) -> Result<Bag, ReplayError> {
        self.check_order = false;
        let mut bag = Bag::default();
        let mut head = Head::default();
        while self.next_into(topics, &mut head)? {
            bag.push(
                head.topic,
                file_index,
                head.log_time,
                head.publish_time,
                head.sequence,
                &head.data,
            );
        }
        bag.messages.sort_by_key(|m| m.log_time);
        Ok(bag)
    }

    fn next_into(&mut self, topics: &mut Vec<TopicInfo>, head: &mut Head) -> Result<bool, ReplayError> {
        use mcap::records::Record;
        use mcap::sans_io::linear_reader::LinearReadEvent;
        if self.done {
            return Ok(false);
        }
        // the path is copied into an error only, not once a message
        let merr = |e: mcap::McapError| ReplayError::Mcap {
            path: self.path.clone(),
            err: e,
        };
        while let Some(event) = self.reader.next_event() {
            match event.map_err(merr)? {
                LinearReadEvent::ReadRequest(need) => {
                    let buf = self.reader.insert(need);
                    let mut n = 0;
                    while n < buf.len() {
                        match self.file.read(&mut buf[n..]) {
                            Ok(0) => break,
                            Ok(k) => n += k,
                            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
                            Err(e) => {
                                return Err(ReplayError::Io {
                                    path: self.path.clone(),
                                    err: e,
                                })
                            }
                        }
                    }
                    self.reader.notify_read(n);
                }
                LinearReadEvent::Record { data, opcode } => {
                    match mcap::read::parse_record(opcode, data).map_err(merr)? {
                        Record::Message { header, data } => {
                            let Some(&(idx, keep)) = self.channels.get(&header.channel_id) else {
                                return Err(ReplayError::input(
                                    &self.path,
                                    format!(
                                        "message at {} ns on channel {} which is not defined before it",
                                        header.log_time, header.channel_id
                                    ),
                                ));
                            };
                            if keep {
                                if self.check_order && header.log_time < self.last_time {
                                    return Err(ReplayError::Unordered {
                                        path: self.path.clone(),
                                    });
                                }
                                self.last_time = header.log_time;
                                head.set(idx, header.log_time, header.publish_time, header.sequence, &data);
                                return Ok(true);
                            }
                        }
                        Record::Footer(_) => self.saw_footer = true,
                        rec => on_definition(
                            &self.path,
                            rec,
                            &self.wanted,
                            &self.meta,
                            topics,
                            &mut self.schemas,
                            &mut self.channels,
                        )?,
                    }
                }
            }
        }
        self.done = true;
        if !self.saw_footer {
            return Err(ReplayError::input(
                &self.path,
                "MCAP file ends without its footer (truncated?)",
            ));
        }
        Ok(false)
    }
}

/// Messages of a `.db3` in batches from a reading thread (the SQLite statement streams
/// `ORDER BY timestamp, id`), a few batches at a time.
struct Db3Stream {
    rx: Receiver<Result<Option<Db3Batch>, ReplayError>>,
    batch: Db3Batch,
    next: usize,
    done: bool,
    path: PathBuf,
}

#[derive(Default)]
struct Db3Batch {
    /// (topic index, timestamp, start, len)
    messages: Vec<(usize, u64, usize, usize)>,
    arena: Vec<u8>,
}

const DB3_BATCH: usize = 4096;

impl Db3Stream {
    /// Checks the file and registers its topics; the messages are then read by a thread.
    fn open(
        path: &Path,
        wanted: &[String],
        meta: &HashMap<String, MetaTopic>,
        topics: &mut Vec<TopicInfo>,
    ) -> Result<Self, ReplayError> {
        let (conn, topic_ids) = open_db3(path, wanted, meta, topics)?;
        let (tx, rx) = sync_channel(4);
        let p = path.to_path_buf();
        std::thread::Builder::new()
            .name("db3 reader".into())
            .spawn(move || {
                let r = db3_messages(&conn, &p, &topic_ids, &mut |b| tx.send(Ok(Some(b))).is_ok());
                let _ = tx.send(r.map(|()| None));
            })
            .map_err(|e| ReplayError::input(path, format!("cannot start the reading thread: {e}")))?;
        Ok(Db3Stream {
            rx,
            batch: Db3Batch::default(),
            next: 0,
            done: false,
            path: path.to_path_buf(),
        })
    }

    fn next_into(&mut self, head: &mut Head) -> Result<bool, ReplayError> {
        while self.next >= self.batch.messages.len() {
            if self.done {
                return Ok(false);
            }
            match self.rx.recv() {
                Ok(Ok(Some(b))) => {
                    self.batch = b;
                    self.next = 0;
                }
                Ok(Ok(None)) => self.done = true,
                Ok(Err(e)) => {
                    self.done = true;
                    return Err(e);
                }
                Err(_) => {
                    self.done = true;
                    return Err(ReplayError::input(&self.path, "the reading thread stopped"));
                }
            }
        }
        let (topic, t, start, len) = self.batch.messages[self.next];
        self.next += 1;
        head.set(topic, t, t, 0, &self.batch.arena[start..start + len]);
        Ok(true)
    }
}

/// Opens a rosbag2 SQLite file read-only, checks it, and registers its topics; returns the
/// connection and the kept topic ids (id -> topic index).
fn open_db3(
    path: &Path,
    wanted: &[String],
    meta: &HashMap<String, MetaTopic>,
    topics: &mut Vec<TopicInfo>,
) -> Result<(rusqlite::Connection, HashMap<i64, usize>), ReplayError> {
    use rusqlite::{Connection, OpenFlags};
    let serr = |e: rusqlite::Error| ReplayError::Sqlite {
        path: path.to_path_buf(),
        err: e,
    };
    if !path.is_file() {
        return Err(ReplayError::input(path, "no such file"));
    }
    let conn = Connection::open_with_flags(path, OpenFlags::SQLITE_OPEN_READ_ONLY | OpenFlags::SQLITE_OPEN_NO_MUTEX)
        .map_err(serr)?;
    // a damaged file is found here rather than halfway through the messages
    let check: String = conn.query_row("PRAGMA quick_check", [], |r| r.get(0)).map_err(serr)?;
    if check != "ok" {
        return Err(ReplayError::input(
            path,
            format!("SQLite integrity check failed: {check}"),
        ));
    }
    let has_table = |name: &str| -> Result<bool, ReplayError> {
        let n: i64 = conn
            .query_row(
                "SELECT count(*) FROM sqlite_master WHERE type = 'table' AND name = ?1",
                [name],
                |r| r.get(0),
            )
            .map_err(serr)?;
        Ok(n > 0)
    };
    if !has_table("topics")? || !has_table("messages")? {
        return Err(ReplayError::input(
            path,
            "SQLite file without the rosbag2 topics and messages tables",
        ));
    }
    // message definitions (rosbag2 Iron and later, and rosbags): type -> (encoding, text)
    let mut defs: HashMap<String, (String, String)> = HashMap::new();
    if has_table("message_definitions")? {
        let mut st = conn
            .prepare("SELECT topic_type, encoding, encoded_message_definition FROM message_definitions")
            .map_err(serr)?;
        let rows = st
            .query_map([], |r| {
                Ok((r.get::<_, String>(0)?, r.get::<_, String>(1)?, r.get::<_, String>(2)?))
            })
            .map_err(serr)?;
        for row in rows {
            let (t, enc, text) = row.map_err(serr)?;
            defs.insert(t, (enc, text));
        }
    }
    let mut topic_ids: HashMap<i64, usize> = HashMap::new();
    {
        let mut st = conn.prepare("SELECT * FROM topics ORDER BY id").map_err(serr)?;
        let cols: Vec<String> = st.column_names().iter().map(|s| s.to_string()).collect();
        let col = |n: &str| cols.iter().position(|c| c == n);
        let (Some(c_id), Some(c_name), Some(c_type)) = (col("id"), col("name"), col("type")) else {
            return Err(ReplayError::input(path, "topics table without id, name, type"));
        };
        let c_fmt = col("serialization_format");
        let c_qos = col("offered_qos_profiles");
        let c_hash = col("type_description_hash");
        let mut rows = st.query([]).map_err(serr)?;
        while let Some(r) = rows.next().map_err(serr)? {
            let id: i64 = r.get(c_id).map_err(serr)?;
            let name: String = r.get(c_name).map_err(serr)?;
            let type_name: String = r.get(c_type).map_err(serr)?;
            let opt = |c: Option<usize>| -> Result<String, ReplayError> {
                match c {
                    Some(c) => Ok(r.get::<_, Option<String>>(c).map_err(serr)?.unwrap_or_default()),
                    None => Ok(String::new()),
                }
            };
            let m = meta.get(&name).cloned().unwrap_or_default();
            let mut qos = opt(c_qos)?;
            if qos.is_empty() {
                qos = m.qos;
            }
            let mut hash = opt(c_hash)?;
            if hash.is_empty() {
                hash = m.hash;
            }
            let schema = defs
                .get(&type_name)
                .filter(|(enc, text)| !text.is_empty() && !enc.is_empty())
                .map(|(enc, text)| SchemaDef {
                    name: type_name.clone(),
                    encoding: enc.clone(),
                    data: text.clone().into_bytes(),
                });
            let info = TopicInfo {
                name,
                type_name,
                serialization_format: opt(c_fmt)?,
                schema,
                offered_qos_profiles: qos,
                type_description_hash: hash,
                file: path.to_path_buf(),
            };
            let keep = wanted.contains(&info.name);
            let idx = topic_slot(topics, info)?;
            if keep {
                topic_ids.insert(id, idx);
            }
        }
    }
    Ok((conn, topic_ids))
}

/// Streams the kept messages of a `.db3` ordered by timestamp, in batches to `send` (which
/// returns false when the receiver is gone).
fn db3_messages(
    conn: &rusqlite::Connection,
    path: &Path,
    topic_ids: &HashMap<i64, usize>,
    send: &mut dyn FnMut(Db3Batch) -> bool,
) -> Result<(), ReplayError> {
    let serr = |e: rusqlite::Error| ReplayError::Sqlite {
        path: path.to_path_buf(),
        err: e,
    };
    if topic_ids.is_empty() {
        return Ok(());
    }
    let mut kept: Vec<i64> = topic_ids.keys().copied().collect();
    kept.sort_unstable();
    let list = kept.iter().map(|i| i.to_string()).collect::<Vec<_>>().join(",");
    let sql =
        format!("SELECT topic_id, timestamp, data FROM messages WHERE topic_id IN ({list}) ORDER BY timestamp, id");
    let mut st = conn.prepare(&sql).map_err(serr)?;
    let mut rows = st.query([]).map_err(serr)?;
    let mut batch = Db3Batch::default();
    while let Some(r) = rows.next().map_err(serr)? {
        let tid: i64 = r.get(0).map_err(serr)?;
        let ts: i64 = r.get(1).map_err(serr)?;
        let data = r.get_ref(2).map_err(serr)?;
        let bytes = data.as_blob().map_err(|e| serr(e.into()))?;
        let Some(&idx) = topic_ids.get(&tid) else {
            continue;
        };
        let t =
            u64::try_from(ts).map_err(|_| ReplayError::input(path, format!("message with negative timestamp {ts}")))?;
        batch.messages.push((idx, t, batch.arena.len(), bytes.len()));
        batch.arena.extend_from_slice(bytes);
        if batch.messages.len() == DB3_BATCH && !send(std::mem::take(&mut batch)) {
            return Ok(());
        }
    }
    if !batch.messages.is_empty() {
        send(batch);
    }
    Ok(())
}
