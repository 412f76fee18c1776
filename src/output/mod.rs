//! What the program writes: atomic files and the trace.

pub mod atomic;
pub mod trace;

use std::path::PathBuf;

pub use atomic::{AtomicFile, write_atomic};
pub use trace::TraceWriter;

/// Output failures.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum OutputError {
    /// Reading or writing a file failed.
    #[error("{path}: {source}", path = path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// Cause.
        source: std::io::Error,
    },
    /// Serialising JSON failed.
    #[error("{path}: {source}", path = path.display())]
    Json {
        /// The file.
        path: PathBuf,
        /// Cause.
        source: serde_json::Error,
    },
}
