//! What the program writes: atomic files and the trace.

pub mod atomic;
pub mod compare;
pub mod frames;
pub mod trace;
pub mod video;

use std::path::PathBuf;

pub use atomic::{AtomicFile, remove_stale_partials, write_atomic};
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
    /// Encoding an image failed.
    #[error("{path}: {message}", path = path.display())]
    Image {
        /// The file.
        path: PathBuf,
        /// Why.
        message: String,
    },
    /// ffmpeg failed.
    #[error("{path}: ffmpeg failed: {message}", path = path.display())]
    Ffmpeg {
        /// The video file.
        path: PathBuf,
        /// ffmpeg's error output.
        message: String,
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
