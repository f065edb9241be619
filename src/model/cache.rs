//! An on-disk cache of the per-cycle speed table (the second of the model's build: the
//! lifting line and the sections take milliseconds and are always computed afresh).
//!
//! One file per geometry, `table-<key>.bin` in the cache directory, the key a SHA-256 of
//! everything the table depends on: the crate version, the file format version, the source
//! text of the model (every file of `src/model`, so that a changed build of the same
//! version never reads an old table) and every model parameter with the downwash choice
//! (their `Debug` text: every field, floats printed to round-trip exactly). A file is used
//! only if its magic, format version, key, length and payload CRC-32 all match and the
//! decoded table fits the freshly built wing (sizes and every stored index in range);
//! otherwise the table is rebuilt and the file rewritten, and the caller gets one warning
//! naming why. Files are written to a temporary name in the same directory and renamed
//! into place (atomic on POSIX), so a reader never sees half a file; the directory keeps
//! the [`KEEP`] newest tables. The payload is the table's `postcard` encoding (floats as
//! their 8 little-endian bytes: a cached model evaluates bit for bit as a fresh one).

use super::{Downwash, GeometryError, Model, ModelParams, SpeedTable, SpeedTableChoice, BINS, LINEAR, NEAR_BREAK, SUB};
use sha2::{Digest, Sha256};
use std::io::Write as _;
use std::path::{Path, PathBuf};

/// The first bytes of a table file.
const MAGIC: &[u8; 8] = b"FLTABLE\n";
/// Version of the file layout and of the table's encoding; part of the key too.
pub const FORMAT_VERSION: u32 = 1;
/// Tables kept in the directory (the oldest beyond are removed after a write).
pub const KEEP: usize = 8;
/// magic, format version, key, payload length, payload CRC-32.
const HEADER: usize = 8 + 4 + 32 + 8 + 4;

/// The model's source text, hashed into the key (a file added to src/model goes here too).
const SOURCES: &[&str] = &[
    include_str!("mod.rs"),
    include_str!("cache.rs"),
    include_str!("breaks.rs"),
    include_str!("error.rs"),
    include_str!("joukowski.rs"),
    include_str!("lift.rs"),
    include_str!("lifting_line.rs"),
    include_str!("params.rs"),
    include_str!("roots.rs"),
    include_str!("stall.rs"),
    include_str!("stratford.rs"),
    include_str!("wing.rs"),
];

/// What the cache did for one build.
#[derive(Debug, Clone, PartialEq)]
pub enum Outcome {
    /// The table was read from `path`.
    Hit,
    /// No file for this key: built and written.
    Miss,
    /// A file was there but not usable (why): rebuilt and rewritten.
    Rebuilt(String),
}

/// The cache's account of one build: the outcome, the file, and a failed write if any.
#[derive(Debug, Clone, PartialEq)]
pub struct Report {
    pub outcome: Outcome,
    pub path: PathBuf,
    /// The table could not be written (the model is fine, the next start builds again).
    pub write_error: Option<String>,
}

impl Report {
    /// One line for the log: where the table came from.
    pub fn summary(&self) -> String {
        let p = self.path.display();
        match (&self.outcome, &self.write_error) {
            (Outcome::Hit, _) => format!("speed table read from the model cache {p}"),
            (_, None) => format!("speed table built and written to the model cache {p}"),
            (_, Some(_)) => "speed table built (not cached)".into(),
        }
    }

    /// The warnings to log: an unusable file, a failed write.
    pub fn warnings(&self) -> Vec<String> {
        let mut w = Vec::new();
        if let Outcome::Rebuilt(why) = &self.outcome {
            w.push(format!(
                "model cache {}: {why}; the table was rebuilt",
                self.path.display()
            ));
        }
        if let Some(e) = &self.write_error {
            w.push(format!("model cache {}: cannot write: {e}", self.path.display()));
        }
        w
    }
}

/// A directory of cached speed tables.
#[derive(Debug, Clone, PartialEq)]
pub struct TableCache {
    dir: PathBuf,
}

impl TableCache {
    /// A cache in `dir` (created at the first write).
    pub fn new(dir: impl Into<PathBuf>) -> Self {
        TableCache { dir: dir.into() }
    }

    /// `$XDG_CACHE_HOME/flipper_lift`, else `$HOME/.cache/flipper_lift` (XDG Base Directory:
    /// a relative XDG_CACHE_HOME is ignored); `None` without either.
    pub fn default_dir() -> Option<PathBuf> {
        let abs = |k: &str| std::env::var_os(k).map(PathBuf::from).filter(|p| p.is_absolute());
        abs("XDG_CACHE_HOME")
            .or_else(|| abs("HOME").map(|h| h.join(".cache")))
            .map(|d| d.join("flipper_lift"))
    }

    /// The cache of the `model_cache.*` settings: `None` when disabled or when no
    /// directory is given and none can be derived (then the table is built every time).
    pub fn from_settings(enabled: bool, dir: &str) -> Option<Self> {
        if !enabled {
            return None;
        }
        if dir.is_empty() {
            Self::default_dir().map(Self::new)
        } else {
            Some(Self::new(dir))
        }
    }

    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// The file of `key`.
    pub fn path(&self, key: &[u8; 32]) -> PathBuf {
        let hex: String = key[..16].iter().map(|b| format!("{b:02x}")).collect();
        self.dir.join(format!("table-{hex}.bin"))
    }

    /// The model of `params`, its table read from the cache when a valid file is there,
    /// else built (and written).
    pub fn model(&self, params: &ModelParams, downwash: Downwash) -> Result<(Model, Report), GeometryError> {
        let key = key(params, downwash);
        let path = self.path(&key);
        let mut model = Model::build(params, downwash, SpeedTableChoice::Skip)?;
        let outcome = match std::fs::read(&path) {
            // no file, or no directory yet (or a file in its place: the write says so)
            Err(e)
                if matches!(
                    e.kind(),
                    std::io::ErrorKind::NotFound | std::io::ErrorKind::NotADirectory
                ) =>
            {
                Outcome::Miss
            }
            Err(e) => Outcome::Rebuilt(format!("cannot read: {e}")),
            Ok(bytes) => match decode(&bytes, &key).and_then(|t| t.check(model.wing.stations.len()).map(|_| t)) {
                Ok(table) => {
                    model.table = table;
                    return Ok((
                        model,
                        Report {
                            outcome: Outcome::Hit,
                            path,
                            write_error: None,
                        },
                    ));
                }
                Err(why) => Outcome::Rebuilt(why),
            },
        };
        model.table = model.build_table()?;
        let write_error = self.write(&path, &key, &model.table).err();
        Ok((
            model,
            Report {
                outcome,
                path,
                write_error,
            },
        ))
    }

    /// Writes `table` as the file of `key` (temporary file, then rename), then prunes.
    fn write(&self, path: &Path, key: &[u8; 32], table: &SpeedTable) -> Result<(), String> {
        let payload = postcard::to_stdvec(table).map_err(|e| format!("encoding the table: {e}"))?;
        let mut bytes = Vec::with_capacity(HEADER + payload.len());
        bytes.extend_from_slice(MAGIC);
        bytes.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
        bytes.extend_from_slice(key);
        bytes.extend_from_slice(&(payload.len() as u64).to_le_bytes());
        bytes.extend_from_slice(&crc32fast::hash(&payload).to_le_bytes());
        bytes.extend_from_slice(&payload);
        std::fs::create_dir_all(&self.dir).map_err(|e| format!("creating {}: {e}", self.dir.display()))?;
        let tmp = path.with_extension(format!("tmp.{}", std::process::id()));
        let written = (|| {
            let mut f = std::fs::File::create(&tmp)?;
            f.write_all(&bytes)?;
            f.sync_all()?;
            std::fs::rename(&tmp, path)
        })();
        if let Err(e) = written {
            let _ = std::fs::remove_file(&tmp);
            return Err(e.to_string());
        }
        self.prune(path);
        Ok(())
    }

    /// Removes the oldest table files beyond [`KEEP`] (never `keep`, the one just written).
    fn prune(&self, keep: &Path) {
        let Ok(dir) = std::fs::read_dir(&self.dir) else {
            return;
        };
        let mut files: Vec<(std::time::SystemTime, PathBuf)> = dir
            .filter_map(Result::ok)
            .map(|e| e.path())
            .filter(|p| {
                p.file_name()
                    .and_then(|n| n.to_str())
                    .is_some_and(|n| n.starts_with("table-") && n.ends_with(".bin"))
            })
            .filter_map(|p| Some((std::fs::metadata(&p).ok()?.modified().ok()?, p)))
            .collect();
        files.sort_by_key(|f| std::cmp::Reverse(f.0));
        for (_, p) in files.into_iter().skip(KEEP) {
            if p != keep {
                let _ = std::fs::remove_file(p);
            }
        }
    }
}

/// The model of `params` with the full downwash: through `cache` when there is one (with
/// its report), else built.
pub fn build(cache: Option<&TableCache>, params: &ModelParams) -> Result<(Model, Option<Report>), GeometryError> {
    match cache {
        Some(c) => c.model(params, Downwash::Full).map(|(m, r)| (m, Some(r))),
        None => Model::new(params).map(|m| (m, None)),
    }
}

/// The cache key of a table: crate version, format version, model source, parameters.
pub fn key(params: &ModelParams, downwash: Downwash) -> [u8; 32] {
    let mut h = Sha256::new();
    let mut field = |b: &[u8]| {
        h.update((b.len() as u64).to_le_bytes());
        h.update(b);
    };
    field(env!("CARGO_PKG_VERSION").as_bytes());
    field(&FORMAT_VERSION.to_le_bytes());
    for s in SOURCES {
        field(s.as_bytes());
    }
    field(format!("{params:?}").as_bytes());
    field(format!("{downwash:?}").as_bytes());
    h.finalize().into()
}

/// The table in `bytes` if the header matches `key` and the payload its length and CRC.
fn decode(bytes: &[u8], key: &[u8; 32]) -> Result<SpeedTable, String> {
    if bytes.len() < HEADER {
        return Err(format!("truncated ({} bytes, header {HEADER})", bytes.len()));
    }
    if &bytes[..8] != MAGIC {
        return Err("not a flipper_lift table file (magic)".into());
    }
    let u32_at = |i: usize| u32::from_le_bytes(bytes[i..i + 4].try_into().expect("4 bytes"));
    let format = u32_at(8);
    if format != FORMAT_VERSION {
        return Err(format!("format version {format}, this build reads {FORMAT_VERSION}"));
    }
    if &bytes[12..44] != key {
        return Err("stale: written for other parameters or another build".into());
    }
    let len = u64::from_le_bytes(bytes[44..52].try_into().expect("8 bytes"));
    let payload = &bytes[HEADER..];
    if payload.len() as u64 != len {
        return Err(format!(
            "truncated or padded: payload {} bytes, header says {len}",
            payload.len()
        ));
    }
    if crc32fast::hash(payload) != u32_at(52) {
        return Err("corrupt: payload checksum mismatch".into());
    }
    postcard::from_bytes(payload).map_err(|e| format!("corrupt: cannot decode the table: {e}"))
}

impl SpeedTable {
    /// Whether a decoded table fits a wing of `n_st` stations: every length as
    /// [`Model::build_table`] makes it, every stored index in range (so the query cannot
    /// index out of bounds even if a file with a valid checksum held nonsense).
    fn check(&self, n_st: usize) -> Result<(), String> {
        let fail = |what: &str| Err(format!("inconsistent table: {what}"));
        let n = self.nodes;
        if n < 4 || self.n_st != n_st || !(self.step.is_finite() && self.step > 0.0) || !self.ln_lo.is_finite() {
            return fail("node count, station count or spacing");
        }
        let intervals = (n - 1) * n_st;
        if self.edges.len() != n * n_st
            || self.bounds.len() != intervals
            || self.over_index.len() != intervals
            || self.bins.len() != (n - 1) * BINS
            || self.sub_nodes != (n - 1) * SUB + 1
            || self.sub_levels.len() != self.sub_nodes
            || self.sub_candidates.len() != self.n_candidates * self.sub_nodes
            || self.sub_stencil_candidates.len() != self.sub_nodes - 3
        {
            return fail("array lengths");
        }
        if self
            .bins
            .iter()
            .any(|b| b.start > b.end || b.end as usize > self.members.len())
        {
            return fail("bin ranges");
        }
        if self.members.iter().any(|&m| (m & !NEAR_BREAK) as usize >= n_st) {
            return fail("bin members");
        }
        if self
            .over_index
            .iter()
            .any(|&k| k != u32::MAX && k as usize >= self.overrides.len())
        {
            return fail("override indices");
        }
        if self
            .sub_stencil_candidates
            .iter()
            .flatten()
            .any(|&c| (c & !LINEAR) as usize >= self.n_candidates)
        {
            return fail("candidate indices");
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn key_changes_with_every_kind_of_input() {
        let p = ModelParams::default();
        let k = key(&p, Downwash::Full);
        assert_eq!(
            k,
            key(&p.clone(), Downwash::Full),
            "the key is a function of its inputs"
        );
        assert_ne!(k, key(&p, Downwash::Uniform));
        let mut q = p.clone();
        // the smallest change of a float: one ulp
        q.wing.semi_span = f64::from_bits(q.wing.semi_span.to_bits() + 1);
        assert_ne!(k, key(&q, Downwash::Full));
        let mut q = p.clone();
        q.numerics.stations += 1;
        assert_ne!(k, key(&q, Downwash::Full));
    }

    #[test]
    fn settings() {
        assert_eq!(TableCache::from_settings(false, "/x"), None);
        assert_eq!(TableCache::from_settings(true, "/x"), Some(TableCache::new("/x")));
    }
}
