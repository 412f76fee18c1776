//! MP4 videos of rendered frames, by one of two encoders:
//!
//! * [`h264`]: built in (OpenH264 and an MP4 muxer, nothing to install),
//!   the default;
//! * [`ffmpeg`]: ffmpeg's libx264 on PATH (`output.encoder = "ffmpeg"`).
//!
//! Both write H.264 in 4:2:0 at even sizes (an odd width or height loses
//! its last column or row), which Chromium, Firefox, VLC and the common
//! players open, and both publish the file only when it is complete.

pub mod ffmpeg;
pub mod h264;

use std::path::{Path, PathBuf};

pub use ffmpeg::{FfmpegWriter, ffmpeg_available};
pub use h264::H264Writer;

use super::OutputError;

/// Where a video is written until it is complete: `.NAME.PID.partial.mp4`
/// beside `target` (what `output::remove_stale_partials` clears after a
/// killed run).
pub(crate) fn partial_path(target: &Path) -> PathBuf {
    let name = target.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    target.with_file_name(format!(".{name}.{}.partial.mp4", std::process::id()))
}

/// Which encoder writes the videos.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Encoder {
    /// The built-in OpenH264 encoder.
    #[default]
    Builtin,
    /// ffmpeg on PATH.
    Ffmpeg,
}

/// One video being encoded.
#[derive(Debug)]
pub enum VideoWriter {
    /// By the built-in encoder.
    Builtin(H264Writer),
    /// By ffmpeg.
    Ffmpeg(FfmpegWriter),
}

impl VideoWriter {
    /// Start a video of `width × height` RGBA frames at `fps` frames/s.
    pub fn start(encoder: Encoder, target: &Path, width: u32, height: u32, fps: f64) -> Result<Self, OutputError> {
        Ok(match encoder {
            Encoder::Builtin => Self::Builtin(H264Writer::start(target, width, height, fps)?),
            Encoder::Ffmpeg => Self::Ffmpeg(FfmpegWriter::start(target, width, height, fps)?),
        })
    }

    /// Append one frame (tightly packed RGBA8 rows).
    pub fn push(&mut self, rgba: &[u8]) -> Result<(), OutputError> {
        match self {
            Self::Builtin(w) => w.push(rgba),
            Self::Ffmpeg(w) => w.push(rgba),
        }
    }

    /// Append one frame as [`VideoWriter::push`] does, giving up its
    /// buffer: the built-in encoder keeps it until the frame is encoded and
    /// then offers it again through [`VideoWriter::spare`] (no copy); ffmpeg
    /// is written from it and drops it.
    pub fn push_owned(&mut self, rgba: Vec<u8>) -> Result<(), OutputError> {
        match self {
            Self::Builtin(w) => w.push_owned(rgba),
            Self::Ffmpeg(w) => w.push(&rgba),
        }
    }

    /// A buffer the encoder is done with, for another frame (built-in
    /// encoder only).
    pub fn spare(&mut self) -> Option<Vec<u8>> {
        match self {
            Self::Builtin(w) => w.spare(),
            Self::Ffmpeg(_) => None,
        }
    }

    /// Finish the video and publish the file.
    pub fn finish(self) -> Result<PathBuf, OutputError> {
        match self {
            Self::Builtin(w) => w.finish(),
            Self::Ffmpeg(w) => w.finish(),
        }
    }
}
