//! Reading rosbag2 bags: a directory (metadata.yaml naming `.mcap` or `.db3` files, or, with
//! no metadata.yaml, every `.mcap`/`.db3` file in it by name), or a bare `.mcap`/`.db3`.
//!
//! Only the messages of the topics asked for are kept (payload bytes in one arena), sorted
//! by log time across all files (ties keep file order, then the order within the file).
//! Every topic seen is listed, with its type and the file it was found in, so a missing or
//! mistyped topic can be reported.

use super::error::ReplayError;
use std::collections::HashMap;
use std::path::{Path, PathBuf};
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

    /// Index of the topic called `name`, if seen.
    pub fn topic_index(&self, name: &str) -> Option<usize> {
        self.topics.iter().position(|t| t.name == name)
    }

    /// "name (type), ..." of every topic seen, or "none".
    pub fn topic_list(&self) -> String {
        if self.topics.is_empty() {
            return "none".into();
        }
        self.topics
            .iter()
            .map(|t| format!("{} ({})", t.name, t.type_name))
            .collect::<Vec<_>>()
            .join(", ")
    }

    fn topic_slot(&mut self, t: TopicInfo) -> Result<usize, ReplayError> {
        if let Some(i) = self.topic_index(&t.name) {
            let old = &self.topics[i];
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
                self.topics[i].schema = t.schema;
            }
            return Ok(i);
        }
        self.topics.push(t);
        Ok(self.topics.len() - 1)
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

/// What metadata.yaml says about one topic.
#[derive(Debug, Clone, Default)]
struct MetaTopic {
    qos: String,
    hash: String,
}

/// Opens a bag and keeps the messages of `wanted` topics.
pub fn read_bag(input: &Path, wanted: &[&str]) -> Result<Bag, ReplayError> {
    let meta = std::fs::metadata(input).map_err(|e| ReplayError::Io {
        path: input.to_path_buf(),
        source: e,
    })?;
    let mut bag = Bag {
        path: input.to_path_buf(),
        ..Default::default()
    };
    let mut meta_topics = HashMap::new();
    let files = if meta.is_dir() {
        let (files, mt) = bag_files(input)?;
        meta_topics = mt;
        files
    } else {
        vec![input.to_path_buf()]
    };
    for (i, f) in files.iter().enumerate() {
        bag.files.push(f.clone());
        match storage_of(f) {
            Some(Storage::Mcap) => read_mcap(&mut bag, i, f, wanted, &meta_topics)?,
            Some(Storage::Sqlite) => read_db3(&mut bag, i, f, wanted, &meta_topics)?,
            None => {
                return Err(ReplayError::input(
                    f,
                    "not a rosbag2 storage file (expected .mcap or .db3)",
                ))
            }
        }
    }
    // log-time order across files; the stable sort keeps file order, then file order of
    // messages with equal log times
    bag.messages.sort_by_key(|m| m.log_time);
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
                source: e,
            })?;
            let mut files = Vec::new();
            for entry in rd {
                let entry = entry.map_err(|e| ReplayError::Io {
                    path: dir.to_path_buf(),
                    source: e,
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
            source: e,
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

/// Reads a whole MCAP file record by record with the mcap crate's sans-io linear reader,
/// so a truncated or corrupt file is an error (never a panic, never a huge allocation).
fn read_mcap(
    bag: &mut Bag,
    file_index: usize,
    path: &Path,
    wanted: &[&str],
    meta: &HashMap<String, MetaTopic>,
) -> Result<(), ReplayError> {
    use mcap::records::Record;
    use mcap::sans_io::linear_reader::{LinearReadEvent, LinearReader, LinearReaderOptions};

    let buf = std::fs::read(path).map_err(|e| ReplayError::Io {
        path: path.to_path_buf(),
        source: e,
    })?;
    let merr = |e: mcap::McapError| ReplayError::Mcap {
        path: path.to_path_buf(),
        source: e,
    };
    let limit = buf.len().max(1 << 20);
    let mut reader = LinearReader::new_with_options(
        LinearReaderOptions::default()
            .with_record_length_limit(limit)
            .with_validate_chunk_crcs(true)
            .with_emit_chunks(false),
    );
    let mut rest: &[u8] = &buf;
    let mut schemas: HashMap<u16, SchemaDef> = HashMap::new();
    // channel id -> (topic index, kept?)
    let mut channels: HashMap<u16, (usize, bool)> = HashMap::new();
    let mut saw_footer = false;
    while let Some(event) = reader.next_event() {
        match event.map_err(merr)? {
            LinearReadEvent::ReadRequest(need) => {
                let n = need.min(rest.len());
                reader.insert(n).copy_from_slice(&rest[..n]);
                reader.notify_read(n);
                rest = &rest[n..];
            }
            LinearReadEvent::Record { data, opcode } => {
                match mcap::read::parse_record(opcode, data).map_err(merr)? {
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
                            continue; // repeated in the summary section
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
                        let keep = wanted.contains(&info.name.as_str());
                        let idx = bag.topic_slot(info)?;
                        channels.insert(c.id, (idx, keep));
                    }
                    Record::Message { header, data } => {
                        let Some(&(idx, keep)) = channels.get(&header.channel_id) else {
                            return Err(ReplayError::input(
                                path,
                                format!(
                                    "message at {} ns on channel {} which is not defined before it",
                                    header.log_time, header.channel_id
                                ),
                            ));
                        };
                        if keep {
                            bag.push(
                                idx,
                                file_index,
                                header.log_time,
                                header.publish_time,
                                header.sequence,
                                &data,
                            );
                        }
                    }
                    Record::Footer(_) => saw_footer = true,
                    _ => {}
                }
            }
        }
    }
    if !saw_footer {
        return Err(ReplayError::input(
            path,
            "MCAP file ends without its footer (truncated?)",
        ));
    }
    Ok(())
}

/// Reads a rosbag2 SQLite file: the topics table, then the messages ordered by timestamp.
fn read_db3(
    bag: &mut Bag,
    file_index: usize,
    path: &Path,
    wanted: &[&str],
    meta: &HashMap<String, MetaTopic>,
) -> Result<(), ReplayError> {
    use rusqlite::{Connection, OpenFlags};
    let serr = |e: rusqlite::Error| ReplayError::Sqlite {
        path: path.to_path_buf(),
        source: e,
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
    let mut st = conn.prepare("SELECT * FROM topics ORDER BY id").map_err(serr)?;
    let cols: Vec<String> = st.column_names().iter().map(|s| s.to_string()).collect();
    let col = |n: &str| cols.iter().position(|c| c == n);
    let (Some(c_id), Some(c_name), Some(c_type)) = (col("id"), col("name"), col("type")) else {
        return Err(ReplayError::input(path, "topics table without id, name, type"));
    };
    let c_fmt = col("serialization_format");
    let c_qos = col("offered_qos_profiles");
    let c_hash = col("type_description_hash");
    let mut topic_ids: HashMap<i64, (usize, bool)> = HashMap::new();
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
        let keep = wanted.contains(&info.name.as_str());
        let idx = bag.topic_slot(info)?;
        topic_ids.insert(id, (idx, keep));
    }
    drop(rows);
    let kept: Vec<i64> = topic_ids.iter().filter(|(_, (_, k))| *k).map(|(id, _)| *id).collect();
    if kept.is_empty() {
        return Ok(());
    }
    let list = kept.iter().map(|i| i.to_string()).collect::<Vec<_>>().join(",");
    let sql =
        format!("SELECT topic_id, timestamp, data FROM messages WHERE topic_id IN ({list}) ORDER BY timestamp, id");
    let mut st = conn.prepare(&sql).map_err(serr)?;
    let mut rows = st.query([]).map_err(serr)?;
    while let Some(r) = rows.next().map_err(serr)? {
        let tid: i64 = r.get(0).map_err(serr)?;
        let ts: i64 = r.get(1).map_err(serr)?;
        let data = r.get_ref(2).map_err(serr)?;
        let bytes = data.as_blob().map_err(|e| serr(e.into()))?;
        let Some(&(idx, _)) = topic_ids.get(&tid) else {
            continue;
        };
        let t =
            u64::try_from(ts).map_err(|_| ReplayError::input(path, format!("message with negative timestamp {ts}")))?;
        bag.push(idx, file_index, t, t, 0, bytes);
    }
    Ok(())
}
