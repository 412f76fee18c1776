//! MP4 video through ffmpeg (`output.encoder = "ffmpeg"`): raw RGBA frames are streamed to ffmpeg's
//! standard input and encoded as H.264 (yuv420p, BT.709, even dimensions,
//! so every player accepts it). The file appears under its final name only
//! when ffmpeg has finished successfully. ffmpeg's error output is read on a
//! thread (so it can never fill its pipe) and reported when ffmpeg fails.

use std::io::{Read, Write};
use std::path::{Path, PathBuf};
use std::process::{Child, ChildStdin, Command, Stdio};
use std::thread::JoinHandle;

use crate::output::OutputError;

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
pub struct FfmpegWriter {
    child: Option<Child>,
    stdin: Option<ChildStdin>,
    stderr: Option<JoinHandle<String>>,
    partial: PathBuf,
    target: PathBuf,
}

impl FfmpegWriter {
    /// Start ffmpeg for `width × height` RGBA frames at `fps`.
    pub fn start(target: &Path, width: u32, height: u32, fps: f64) -> Result<Self, OutputError> {
        let partial = super::partial_path(target);
        let io = |source| OutputError::Io { path: target.to_path_buf(), source };
        let mut child = Command::new("ffmpeg")
            .args(["-y", "-hide_banner", "-loglevel", "error", "-f", "rawvideo", "-pix_fmt", "rgba", "-s"])
            .arg(format!("{width}x{height}"))
            .arg("-r")
            .arg(format!("{fps}"))
            .args(["-i", "-", "-vf", "crop=trunc(iw/2)*2:trunc(ih/2)*2,scale=out_color_matrix=bt709:out_range=tv"])
            .args(["-c:v", "libx264", "-preset", "veryfast", "-crf", "20", "-pix_fmt", "yuv420p"])
            .args(["-colorspace", "bt709", "-color_primaries", "bt709", "-color_trc", "bt709", "-color_range", "tv"])
            .args(["-movflags", "+faststart", "-f", "mp4"])
            .arg(&partial)
            .stdin(Stdio::piped())
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .map_err(io)?;
        let stdin = child.stdin.take();
        let stderr = child.stderr.take().map(|mut err| {
            std::thread::spawn(move || {
                let mut text = String::new();
                let _ = err.read_to_string(&mut text);
                text
            })
        });
        Ok(Self { child: Some(child), stdin, stderr, partial, target: target.to_path_buf() })
    }

    /// Append one frame (tightly packed RGBA8 rows).
    pub fn push(&mut self, rgba: &[u8]) -> Result<(), OutputError> {
        let Some(s) = self.stdin.as_mut() else { return Ok(()) };
        match s.write_all(rgba) {
            Ok(()) => Ok(()),
            // ffmpeg stopped reading: it has failed; say why.
            Err(source) => Err(self.failure().unwrap_or(OutputError::Io { path: self.target.clone(), source })),
        }
    }

    /// Wait for ffmpeg after it stopped early and return its complaint.
    fn failure(&mut self) -> Option<OutputError> {
        drop(self.stdin.take());
        let status = self.child.take()?.wait().ok()?;
        let message = self.stderr.take().and_then(|h| h.join().ok()).unwrap_or_default();
        let _ = std::fs::remove_file(&self.partial);
        Some(OutputError::Ffmpeg {
            path: self.target.clone(),
            message: if message.trim().is_empty() {
                format!("exited with {status}")
            } else {
                message.trim().to_string()
            },
        })
    }

    /// Close the stream, wait for ffmpeg and publish the file.
    pub fn finish(mut self) -> Result<PathBuf, OutputError> {
        drop(self.stdin.take());
        let io = |source| OutputError::Io { path: self.target.clone(), source };
        let mut child = self.child.take().ok_or_else(|| io(std::io::Error::other("ffmpeg already finished")))?;
        let status = child.wait().map_err(io)?;
        let message = self.stderr.take().and_then(|h| h.join().ok()).unwrap_or_default();
        if !status.success() {
            let _ = std::fs::remove_file(&self.partial);
            return Err(OutputError::Ffmpeg {
                path: self.target.clone(),
                message: if message.trim().is_empty() {
                    format!("exited with {status}")
                } else {
                    message.trim().to_string()
                },
            });
        }
        std::fs::rename(&self.partial, &self.target).map_err(io)?;
        Ok(self.target.clone())
    }
}

impl Drop for FfmpegWriter {
    fn drop(&mut self) {
        // An abandoned video (an error elsewhere): stop ffmpeg, leave no file.
        drop(self.stdin.take());
        if let Some(mut child) = self.child.take() {
            let _ = child.kill();
            let _ = child.wait();
            let _ = std::fs::remove_file(&self.partial);
        }
    }
}
