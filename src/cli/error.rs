//! Errors of the command-line shells (`curve`, `span`, `figures`, `params`): each says what
//! was being done and why it failed. The cause is part of each message (no `source` chain),
//! so that `main`'s `{:#}` prints it once, as the messages read before.

use crate::model::{GeometryError, QueryError};
use crate::node::args::ArgsError;
use crate::params::ParamError;
use std::path::PathBuf;
use thiserror::Error;

/// Why a command failed.
#[derive(Debug, Error)]
pub enum CliError {
    /// A command-line argument outside what the command takes (the message names it).
    #[error("{0}")]
    Arg(String),
    /// The params file or a `--set` (the message names the parameter).
    #[error(transparent)]
    Params(#[from] ParamError),
    /// The ROS arguments of `params`.
    #[error(transparent)]
    RosArgs(#[from] ArgsError),
    /// Building the model: `what` says which one.
    #[error("{what}: {err}")]
    Build { what: String, err: GeometryError },
    /// A model computation outside the build (a section, a local stall angle).
    #[error(transparent)]
    Geometry(#[from] GeometryError),
    /// A query the model refused.
    #[error(transparent)]
    Query(#[from] QueryError),
    /// A file or directory: `what` says which and what was done to it.
    #[error("{what}: {err}")]
    Io { what: String, err: std::io::Error },
    /// Drawing an SVG file.
    #[error("drawing {}: {problem}", path.display())]
    Draw { path: PathBuf, problem: String },
    /// Formatting the text output (into a `String`: does not happen).
    #[error("formatting the output: {0}")]
    Fmt(#[from] std::fmt::Error),
}

/// The result of a command-line shell.
pub type Result<T> = std::result::Result<T, CliError>;

/// A command-line argument error with this message.
pub fn arg(message: impl Into<String>) -> CliError {
    CliError::Arg(message.into())
}

/// "building the model": the model of the command's parameters could not be built.
pub fn build(err: GeometryError) -> CliError {
    CliError::Build {
        what: "building the model".into(),
        err,
    }
}
