//! The on-disk cache of the model's speed tables: files, directories and their
//! housekeeping, outside the pure model. What a file holds and how it is checked (the key,
//! the header, the CRC, the structural check) is [`crate::model::cache`], which does no
//! I/O.
//!
//! One file per geometry, `table-<key>.bin` in the cache directory. A file is used only if
//! [`Model::install_table_image`] accepts it; otherwise the table is rebuilt and the file
//! rewritten, and the caller gets one warning naming why. Files are written to a temporary
//! name in the same directory and renamed into place (atomic on POSIX), so a reader never
//! sees half a file; the directory keeps the [`KEEP`] newest tables.

use crate::model::cache::key as table_key;
use crate::model::{Downwash, GeometryError, Model, ModelParams};
use std::io::Write as _;
use std::path::{Path, PathBuf};

/// Tables kept in the directory (the oldest beyond are removed after a write).
pub const KEEP: usize = 8;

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

    /// [`Self::summary`] of a build's report, or what a build without a cache says.
    pub fn summary_of(report: Option<&Report>) -> String {
        report.map_or_else(
            || {
                "speed table built (model cache off: model_cache.enabled false, or neither \
                 XDG_CACHE_HOME nor HOME set)"
                    .into()
            },
            Report::summary,
        )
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
        let (m, r) = self.staged(params, downwash)?.finish()?;
        Ok((m, r.expect("a cache's build has a report")))
    }

    /// [`Self::model`] in two stages: the model with its table when a valid file is there,
    /// else the model without it (the direct computation, usable at once) and the rest of
    /// the build.
    pub fn staged(&self, params: &ModelParams, downwash: Downwash) -> Result<Staged, GeometryError> {
        let key = table_key(params, downwash);
        let path = self.path(&key);
        let mut model = Model::without_table(params, downwash)?;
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
            Ok(bytes) => match model.install_table_image(&bytes, &key) {
                Ok(()) => {
                    return Ok(Staged::Ready(
                        model,
                        Some(Report {
                            outcome: Outcome::Hit,
                            path,
                            write_error: None,
                        }),
                    ));
                }
                Err(why) => Outcome::Rebuilt(why),
            },
        };
        Ok(Staged::Interim(Rest {
            model,
            cache: Some((self.clone(), key, outcome)),
        }))
    }

    /// Writes `bytes` (a table image) as `path` (temporary file, then rename), then prunes.
    fn write(&self, path: &Path, bytes: &[u8]) -> Result<(), String> {
        std::fs::create_dir_all(&self.dir).map_err(|e| format!("creating {}: {e}", self.dir.display()))?;
        let tmp = path.with_extension(format!("tmp.{}", std::process::id()));
        let written = (|| {
            let mut f = std::fs::File::create(&tmp)?;
            f.write_all(bytes)?;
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

/// A model build in two stages ([`staged`]).
#[derive(Debug)]
pub enum Staged {
    /// The model with its speed table (read from the cache), and the cache's report.
    Ready(Model, Option<Report>),
    /// No usable table: the model is there without it ([`Rest::interim`]), the table is
    /// still to build ([`Rest::finish`]).
    Interim(Rest),
}

impl Staged {
    /// Both stages at once: the model with its speed table.
    pub fn finish(self) -> Result<(Model, Option<Report>), GeometryError> {
        match self {
            Staged::Ready(m, r) => Ok((m, r)),
            Staged::Interim(rest) => rest.finish(),
        }
    }
}

/// The rest of a build whose table is not cached: the model without its table, and where
/// the table goes once built.
#[derive(Debug)]
pub struct Rest {
    model: Model,
    cache: Option<(TableCache, [u8; 32], Outcome)>,
}

impl Rest {
    /// The model without its speed table: [`Model::evaluate`] is then the direct
    /// computation (milliseconds a query instead of a microsecond, the same model).
    pub fn interim(&self) -> Model {
        self.model.clone()
    }

    /// Builds the table (seconds on large geometries) and writes it to the cache, if any.
    pub fn finish(self) -> Result<(Model, Option<Report>), GeometryError> {
        let Rest { mut model, cache } = self;
        model.build_speed_table()?;
        let Some((c, key, outcome)) = cache else {
            return Ok((model, None));
        };
        let path = c.path(&key);
        let write_error = model.table_image(&key).and_then(|bytes| c.write(&path, &bytes)).err();
        Ok((
            model,
            Some(Report {
                outcome,
                path,
                write_error,
            }),
        ))
    }
}

/// The model of `params` with the full downwash in two stages: through `cache` when there
/// is one, else without one.
pub fn staged(cache: Option<&TableCache>, params: &ModelParams) -> Result<Staged, GeometryError> {
    match cache {
        Some(c) => c.staged(params, Downwash::Full),
        None => Ok(Staged::Interim(Rest {
            model: Model::without_table(params, Downwash::Full)?,
            cache: None,
        })),
    }
}

/// The model of `params` with the full downwash: through `cache` when there is one (with
/// its report), else built.
pub fn build(cache: Option<&TableCache>, params: &ModelParams) -> Result<(Model, Option<Report>), GeometryError> {
    staged(cache, params)?.finish()
}
