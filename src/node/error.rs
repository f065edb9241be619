//! The errors of the node adapters (DDS and Zenoh); `main.rs` turns them into text and an
//! exit code.

use crate::model::GeometryError;
use crate::params::ParamError;

/// Why the node could not start (or had to stop).
#[derive(Debug, thiserror::Error)]
pub enum NodeError {
    #[error(transparent)]
    Args(#[from] super::args::ArgsError),
    #[error(transparent)]
    Params(#[from] ParamError),
    #[error("{0}")]
    LogLevel(String),
    #[error("cannot build the model from the parameters: {0}")]
    Model(#[from] GeometryError),
    /// An environment variable with a value the node cannot use.
    #[error("{0}")]
    Env(String),
    /// The first model's build thread ended without sending a model or an error (it
    /// panicked outside the build's own panic guard).
    #[error("the model build thread ended without a model")]
    BuildThreadLost,
    #[error("{what}: {source}")]
    Io { what: &'static str, source: std::io::Error },
    /// The middleware refused an entity or a session (DDS or Zenoh), with its own words.
    #[error("{what}: {detail}")]
    Middleware { what: String, detail: String },
}

impl NodeError {
    /// A middleware error: `what` failed, `detail` is the middleware's text.
    pub fn middleware(what: impl Into<String>, detail: impl std::fmt::Debug) -> Self {
        NodeError::Middleware {
            what: what.into(),
            detail: format!("{detail:?}"),
        }
    }
}
