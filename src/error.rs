//! The library's error type. Every variant carries the context a user needs (which input,
//! which file, which line); `main` prints it once and exits with status 2.

use std::path::{Path, PathBuf};

pub type Result<T, E = Error> = std::result::Result<T, E>;

#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A parameter, flag or input value that makes no sense.
    #[error("{0}")]
    Input(String),
    /// A file that cannot be read or written.
    #[error("{path}: {source}")]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// No GPU adapter or device could be had, or a GPU operation failed.
    #[error("GPU: {0}")]
    Gpu(String),
    /// Drawing a plot or encoding a PNG failed (not the user's input).
    #[error("rendering failed: {0}")]
    Render(String),
    /// A summary, shard or record could not be serialised (not the user's input).
    #[error("{what}: cannot serialise: {message}")]
    Serialize { what: String, message: String },
    /// Standard output was closed by its reader (`wsmap devices | head -1`). Not a failure of
    /// the command: `main` exits quietly with status 0, as ripgrep and the coreutils do.
    #[error("standard output closed")]
    StdoutClosed,
}

impl Error {
    pub fn input(msg: impl Into<String>) -> Self {
        Error::Input(msg.into())
    }

    /// A failed read or write of `path`, named as the user asked for it (a file being written
    /// into a staging folder is named by its place in the target, see
    /// [`crate::io::stage_name::as_target`]).
    pub fn io(path: &Path, source: std::io::Error) -> Self {
        Error::Io {
            path: crate::io::stage_name::as_target(path),
            source,
        }
    }

    pub fn gpu(msg: impl Into<String>) -> Self {
        Error::Gpu(msg.into())
    }

    pub fn render(msg: impl std::fmt::Display) -> Self {
        Error::Render(msg.to_string())
    }

    /// A summary or record that could not be serialised.
    pub fn json(what: &str, e: serde_json::Error) -> Self {
        Error::Serialize {
            what: what.to_string(),
            message: e.to_string(),
        }
    }
}
