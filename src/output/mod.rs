//! What the program writes: atomic files and the trace.

pub mod atomic;
pub mod columns;
pub mod compare;
pub mod frames;
pub mod parquet;
pub mod trace;
pub mod video;

use std::path::{Path, PathBuf};

pub use atomic::{AtomicFile, remove_stale_partials, write_atomic};
pub use trace::TraceWriter;

/// The trace's file format.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum TraceFormat {
    /// `trace.csv`: text, one line a row (the default).
    #[default]
    Csv,
    /// `trace.parquet`: Apache Parquet, the same columns typed and
    /// compressed ([`parquet`]).
    Parquet,
}

impl TraceFormat {
    /// The other format.
    pub fn other(self) -> Self {
        match self {
            Self::Csv => Self::Parquet,
            Self::Parquet => Self::Csv,
        }
    }

    /// The trace's file name in a run's folder.
    pub fn file_name(self) -> &'static str {
        match self {
            Self::Csv => "trace.csv",
            Self::Parquet => "trace.parquet",
        }
    }
}

/// Output failures.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum OutputError {
    /// An output folder, or a folder above it, is a file.
    #[error("{path} is a file, not a folder: choose another output folder", path = path.display())]
    NotAFolder {
        /// The file in the way.
        path: PathBuf,
    },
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
    /// The built-in video encoder failed.
    #[error("{path}: video encoding failed: {message}", path = path.display())]
    Encode {
        /// The video file.
        path: PathBuf,
        /// Why.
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

impl crate::error::Kind for OutputError {
    fn kind(&self) -> crate::error::ErrorKind {
        crate::error::ErrorKind::Output
    }
}

/// Create `dir` and the folders above it; a file in the way is named as
/// such rather than reported as `File exists`.
pub fn create_dir(dir: &Path) -> Result<(), OutputError> {
    std::fs::create_dir_all(dir).map_err(|source| {
        match dir.ancestors().find(|a| !a.as_os_str().is_empty() && a.exists()) {
            Some(a) if !a.is_dir() => OutputError::NotAFolder { path: a.to_path_buf() },
            _ => OutputError::Io { path: dir.to_path_buf(), source },
        }
    })
}
