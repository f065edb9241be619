//! Errors of the replay: each names the file (or directory) and the problem.

use std::path::{Path, PathBuf};
use thiserror::Error;

/// Why a replay could not read its input or write its output. Causes (`err`) are part of the
/// messages and not `source`s, so that `main`'s `{:#}` prints each once.
#[derive(Debug, Error)]
pub enum ReplayError {
    #[error("{}: {problem}", path.display())]
    Input { path: PathBuf, problem: String },
    #[error("{}: cannot read: {err}", path.display())]
    Io { path: PathBuf, err: std::io::Error },
    #[error("{}: not a readable MCAP file (corrupt or truncated?): {err}", path.display())]
    Mcap { path: PathBuf, err: mcap::McapError },
    #[error("{}: not a readable rosbag2 SQLite file (corrupt or truncated?): {err}", path.display())]
    Sqlite { path: PathBuf, err: rusqlite::Error },
    #[error("topic '{topic}' is not in {}; topics present: {present}", path.display())]
    MissingTopic {
        topic: String,
        path: PathBuf,
        present: String,
    },
    #[error("topic '{topic}' in {} has type {found}, expected {expected}", path.display())]
    WrongType {
        topic: String,
        path: PathBuf,
        found: String,
        expected: String,
    },
    #[error("{}: message {index} on '{topic}' at {time} ns cannot be decoded: {problem}", path.display())]
    BadMessage {
        path: PathBuf,
        topic: String,
        index: u64,
        time: u64,
        problem: String,
    },
    #[error("{}: cannot write: {problem}", path.display())]
    Output { path: PathBuf, problem: String },
    /// An MCAP file whose messages are not in log-time order within the file: read it whole
    /// and sorted (see [`super::bag_read::BagReader::open`]).
    #[error("{}: messages are not in log-time order within the file", path.display())]
    Unordered { path: PathBuf },
    #[error("interrupted; no output was finished ({} removed)", path.display())]
    Interrupted { path: PathBuf },
    /// Command-line arguments that contradict each other (topics, output place).
    #[error("{0}")]
    Args(String),
    /// The params file or a `--set` (the message names the parameter).
    #[error(transparent)]
    Params(#[from] crate::params::ParamError),
    /// The geometry could not be built (the cause is part of the message, not a source, so
    /// that `{:#}` prints it once).
    #[error("building the model: {0}")]
    Build(crate::model::GeometryError),
    /// The input path could not be made absolute.
    #[error("{}: cannot resolve: {err}", path.display())]
    Resolve { path: PathBuf, err: std::io::Error },
}

impl ReplayError {
    pub(crate) fn input(path: &Path, problem: impl Into<String>) -> Self {
        ReplayError::Input {
            path: path.to_path_buf(),
            problem: problem.into(),
        }
    }
    pub(crate) fn output(path: &Path, problem: impl std::fmt::Display) -> Self {
        ReplayError::Output {
            path: path.to_path_buf(),
            problem: problem.to_string(),
        }
    }
}
