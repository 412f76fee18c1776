//! MP4 video through ffmpeg: raw RGBA frames are streamed to ffmpeg's
//! standard input and encoded as H.264 (yuv420p, even dimensions, so every
//! player accepts it). The file appears under its final name only when
//! ffmpeg has finished successfully.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Child, ChildStdin, Command, Stdio};

use super::OutputError;

/// Whether an `ffmpeg` executable answers on PATH.
pub fn ffmpeg_available() -> bool {
    Command::new("ffmpeg")
        .arg("-version")
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status()
        .is_ok_and(|s| s.success())
}

/// One video being encoded.
#[derive(Debug)]
pub struct VideoWriter {
    child: Option<Child>,
    stdin: Option<ChildStdin>,
    partial: PathBuf,
    target: PathBuf,
}

impl VideoWriter {
    /// Start ffmpeg for `width × height` RGBA frames at `fps`.
    pub fn start(target: &Path, width: u32, height: u32, fps: f64) -> Result<Self, OutputError> {
        let name = target.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
        let partial = target.with_file_name(format!(".{name}.partial.mp4"));
        let io = |source| OutputError::Io { path: target.to_path_buf(), source };
        let mut child = Command::new("ffmpeg")
            .args(["-y", "-hide_banner", "-loglevel", "error", "-f", "rawvideo", "-pix_fmt", "rgba", "-s"])
            .arg(format!("{width}x{height}"))
            .arg("-r")
            .arg(format!("{fps}"))
            .args(["-i", "-", "-vf", "crop=trunc(iw/2)*2:trunc(ih/2)*2", "-c:v", "libx264", "-preset", "veryfast"])
            .args(["-crf", "20", "-pix_fmt", "yuv420p", "-movflags", "+faststart", "-f", "mp4"])
            .arg(&partial)
            .stdin(Stdio::piped())
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .map_err(io)?;
        let stdin = child.stdin.take();
        Ok(Self { child: Some(child), stdin, partial, target: target.to_path_buf() })
    }

    /// Append one frame (tightly packed RGBA8 rows).
    pub fn push(&mut self, rgba: &[u8]) -> Result<(), OutputError> {
        match self.stdin.as_mut() {
            Some(s) => s.write_all(rgba).map_err(|source| OutputError::Io { path: self.target.clone(), source }),
            None => Ok(()),
        }
    }

    /// Close the stream, wait for ffmpeg and publish the file.
    pub fn finish(mut self) -> Result<PathBuf, OutputError> {
        drop(self.stdin.take());
        let io = |source| OutputError::Io { path: self.target.clone(), source };
        let child = self.child.take().ok_or_else(|| io(std::io::Error::other("ffmpeg already finished")))?;
        let output = child.wait_with_output().map_err(io)?;
        if !output.status.success() {
            let _ = std::fs::remove_file(&self.partial);
            return Err(OutputError::Ffmpeg {
                path: self.target.clone(),
                message: String::from_utf8_lossy(&output.stderr).trim().to_string(),
            });
        }
        std::fs::rename(&self.partial, &self.target)
            .map_err(|source| OutputError::Io { path: self.target.clone(), source })?;
        Ok(self.target.clone())
    }
}

impl Drop for VideoWriter {
    fn drop(&mut self) {
        // An abandoned video (error elsewhere): stop ffmpeg, leave no file.
        drop(self.stdin.take());
        if let Some(mut child) = self.child.take() {
            let _ = child.kill();
            let _ = child.wait();
            let _ = std::fs::remove_file(&self.partial);
        }
    }
}
