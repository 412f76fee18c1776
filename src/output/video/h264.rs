//! The built-in video encoder: H.264 by Cisco's OpenH264 (compiled from its
//! BSD-2-Clause source by the `openh264` crate), in an MP4 container written
//! by the `mp4` crate. Nothing to install.
//!
//! Frames go over a bounded channel to an encoding thread of their own, as
//! PNG frames go to the PNG pool; the renderer never waits on the encoder
//! unless it is [`QUEUE`] frames ahead. Each RGBA frame is converted to
//! 4:2:0 YCbCr with OpenH264's BT.601 limited-range coefficients (the
//! stream's VUI says so, so players convert back with the same matrix),
//! cropped to even sizes (4:2:0 needs them), encoded in the Constrained
//! Baseline profile every player decodes, one IDR frame every
//! [`KEYFRAME_S`] seconds for seeking, with the quantiser in [`QP_RANGE`]
//! (no frame skipped: a sample per rendered frame), and
//! muxed as an `avc1` track (AVCC samples, SPS/PPS in `avcC`) with a
//! 90 kHz timescale: frame k starts at round(k · 90000 / fps).
//!
//! The file appears under its final name only when the last frame is
//! written and the container closed; an error or an abandoned writer
//! leaves nothing.

use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};
use std::sync::mpsc::{Receiver, SyncSender, sync_channel};
use std::thread::JoinHandle;

use openh264::OpenH264API;
use openh264::encoder::{
    Complexity, Encoder, EncoderConfig, FrameRate, IntraFramePeriod, Profile, QpRange, RateControlMode, UsageType,
    VuiConfig,
};
use openh264::formats::{RgbaSliceU8, YUVBuffer};

use crate::output::OutputError;

/// Frames queued for the encoding thread before `push` waits.
pub const QUEUE: usize = 4;
/// Seconds between IDR (key) frames.
pub const KEYFRAME_S: f64 = 2.0;
/// The MP4 track's timescale (ticks per second).
pub const TIMESCALE: u32 = 90_000;
/// The quantiser range (H.264 QP, 0–51, lower is finer). The encoder's
/// buffer-based rate control picks each frame's QP in it: at 31 the HUD's
/// 13 px text stays sharp in a decoded frame, and a rendered cell at
/// 1280×720 and 30 frames/s takes about 3.7 MB a minute (BENCHMARKS.md). The
/// bit-rate modes would not hold a rate without dropping frames, which a
/// video of a simulation must not.
pub const QP_RANGE: (u8, u8) = (31, 42);

/// One video being encoded by the built-in encoder.
#[derive(Debug)]
pub struct H264Writer {
    frames: Option<SyncSender<Vec<u8>>>,
    /// Buffers the encoder is done with, for the next frames.
    spare: Receiver<Vec<u8>>,
    worker: Option<JoinHandle<Result<(), OutputError>>>,
    partial: PathBuf,
    target: PathBuf,
    width: u32,
    height: u32,
}

impl H264Writer {
    /// Start encoding `width × height` RGBA frames at `fps` into `target`.
    pub fn start(target: &Path, width: u32, height: u32, fps: f64) -> Result<Self, OutputError> {
        let partial = super::partial_path(target);
        let file = File::create(&partial).map_err(|source| OutputError::Io { path: target.to_path_buf(), source })?;
        let (frames, incoming) = sync_channel::<Vec<u8>>(QUEUE);
        let (give_back, spare) = sync_channel::<Vec<u8>>(QUEUE + 2);
        let job = Job { target: target.to_path_buf(), width, height, fps };
        let worker = std::thread::Builder::new()
            .name("h264-encoder".into())
            .spawn(move || job.run(BufWriter::new(file), incoming, give_back))
            .map_err(|source| OutputError::Io { path: target.to_path_buf(), source })?;
        Ok(Self {
            frames: Some(frames),
            spare,
            worker: Some(worker),
            partial,
            target: target.to_path_buf(),
            width,
            height,
        })
    }

    /// Queue one frame (tightly packed RGBA8 rows of the size given to
    /// [`H264Writer::start`]), copied into a buffer of its own.
    pub fn push(&mut self, rgba: &[u8]) -> Result<(), OutputError> {
        let mut buffer = self.spare().unwrap_or_default();
        buffer.clear();
        buffer.extend_from_slice(rgba);
        self.push_owned(buffer)
    }

    /// Queue one frame as [`H264Writer::push`] does, handing the encoder
    /// its buffer rather than a copy; [`H264Writer::spare`] gives buffers
    /// back once encoded.
    pub fn push_owned(&mut self, rgba: Vec<u8>) -> Result<(), OutputError> {
        self.check(rgba.len())?;
        let sent = self.frames.as_ref().is_some_and(|tx| tx.send(rgba).is_ok());
        if sent {
            return Ok(());
        }
        // The encoder stopped: it failed; say why.
        Err(self.stop().err().unwrap_or_else(|| self.encode_error("the encoder stopped".into())))
    }

    /// A buffer of a frame already encoded, to fill with another.
    pub fn spare(&mut self) -> Option<Vec<u8>> {
        self.spare.try_recv().ok()
    }

    fn check(&self, len: usize) -> Result<(), OutputError> {
        let expected = self.width as usize * self.height as usize * 4;
        match len == expected {
            true => Ok(()),
            false => Err(self.encode_error(format!("a frame of {len} bytes, not {expected}"))),
        }
    }

    /// Encode what is queued, close the container and publish the file.
    pub fn finish(mut self) -> Result<PathBuf, OutputError> {
        self.stop()?;
        std::fs::rename(&self.partial, &self.target)
            .map_err(|source| OutputError::Io { path: self.target.clone(), source })?;
        Ok(self.target.clone())
    }

    fn stop(&mut self) -> Result<(), OutputError> {
        drop(self.frames.take());
        let result = match self.worker.take() {
            Some(worker) => worker.join().unwrap_or_else(|_| Err(self.encode_error("the encoder panicked".into()))),
            None => Err(self.encode_error("already finished".into())),
        };
        if result.is_err() {
            let _ = std::fs::remove_file(&self.partial);
        }
        result
    }

    fn encode_error(&self, message: String) -> OutputError {
        OutputError::Encode { path: self.target.clone(), message }
    }
}

impl Drop for H264Writer {
    fn drop(&mut self) {
        // An abandoned video (an error elsewhere): stop, leave no file.
        if self.worker.is_some() {
            let _ = self.stop();
            let _ = std::fs::remove_file(&self.partial);
        }
    }
}

/// What the encoding thread needs.
struct Job {
    target: PathBuf,
    width: u32,
    height: u32,
    fps: f64,
}

impl Job {
    fn error(&self, message: impl std::fmt::Display) -> OutputError {
        OutputError::Encode { path: self.target.clone(), message: message.to_string() }
    }

    fn run(
        self,
        out: BufWriter<File>,
        incoming: Receiver<Vec<u8>>,
        give_back: SyncSender<Vec<u8>>,
    ) -> Result<(), OutputError> {
        let (w, h) = (self.width & !1, self.height & !1);
        if w < 16 || h < 16 {
            return Err(self.error(format!("{}x{} is too small for a video (16x16 at least)", self.width, self.height)));
        }
        let keyframes = (KEYFRAME_S * self.fps).round().max(1.0) as u32;
        let config = EncoderConfig::new()
            .usage_type(UsageType::ScreenContentRealTime)
            .profile(Profile::Baseline)
            .rate_control_mode(RateControlMode::Bufferbased)
            .max_frame_rate(FrameRate::from_hz(self.fps as f32))
            .skip_frames(false)
            .complexity(Complexity::Low)
            .qp(QpRange::new(QP_RANGE.0, QP_RANGE.1))
            .adaptive_quantization(false)
            .background_detection(false)
            .intra_frame_period(IntraFramePeriod::from_num_frames(keyframes))
            .num_threads(1)
            .vui(VuiConfig::bt601());
        let mut encoder = Encoder::with_api_config(OpenH264API::from_source(), config).map_err(|e| self.error(e))?;
        let mut mux = Mux::new(out, w as u16, h as u16, self.fps);
        let mut yuv = YUVBuffer::new(w as usize, h as usize);
        let mut cropped = Vec::new();
        let mut sample = Vec::new();
        for frame in incoming {
            let rgba = if (w, h) == (self.width, self.height) {
                &frame[..]
            } else {
                crop(&frame, self.width as usize, w as usize, h as usize, &mut cropped);
                &cropped[..]
            };
            yuv.read_rgba8(RgbaSliceU8::new(rgba, (w as usize, h as usize)));
            let stream = encoder.encode(&yuv).map_err(|e| self.error(e))?;
            sample.clear();
            let mut sync = false;
            for l in 0..stream.num_layers() {
                let Some(layer) = stream.layer(l) else { continue };
                for n in 0..layer.nal_count() {
                    let Some(nal) = layer.nal_unit(n) else { continue };
                    let nal = strip_start_code(nal);
                    match nal.first().map(|b| b & 0x1f) {
                        Some(7) => mux.sps.get_or_insert_with(|| nal.to_vec()),
                        Some(8) => mux.pps.get_or_insert_with(|| nal.to_vec()),
                        Some(t) => {
                            sync |= t == 5;
                            sample.extend_from_slice(&(nal.len() as u32).to_be_bytes());
                            sample.extend_from_slice(nal);
                            continue;
                        }
                        None => continue,
                    };
                }
            }
            let _ = give_back.try_send(frame);
            mux.write(&sample, sync).map_err(|e| self.error(e))?;
        }
        mux.finish().map_err(|e| self.error(e))
    }
}

/// The top-left `w × h` of RGBA rows `stride` pixels wide.
fn crop(rgba: &[u8], stride: usize, w: usize, h: usize, out: &mut Vec<u8>) {
    out.clear();
    for row in rgba.chunks_exact(stride * 4).take(h) {
        out.extend_from_slice(&row[..w * 4]);
    }
}

/// A NAL unit without its Annex B start code (00 00 01 or 00 00 00 01).
fn strip_start_code(nal: &[u8]) -> &[u8] {
    match nal {
        [0, 0, 0, 1, rest @ ..] | [0, 0, 1, rest @ ..] => rest,
        _ => nal,
    }
}

/// The MP4 container: its track is added with the first frame, when the
/// encoder has given the SPS and PPS that `avcC` carries.
struct Mux {
    writer: Option<mp4::Mp4Writer<BufWriter<File>>>,
    out: Option<BufWriter<File>>,
    width: u16,
    height: u16,
    fps: f64,
    sps: Option<Vec<u8>>,
    pps: Option<Vec<u8>>,
    frames: u64,
}

impl Mux {
    fn new(out: BufWriter<File>, width: u16, height: u16, fps: f64) -> Self {
        Self { writer: None, out: Some(out), width, height, fps, sps: None, pps: None, frames: 0 }
    }

    /// Frame k's start on the track's clock.
    fn tick(&self, k: u64) -> u64 {
        (k as f64 * f64::from(TIMESCALE) / self.fps).round() as u64
    }

    fn write(&mut self, sample: &[u8], sync: bool) -> Result<(), String> {
        if sample.is_empty() {
            return Err("the encoder returned an empty frame".into());
        }
        if self.writer.is_none() {
            let (Some(sps), Some(pps)) = (self.sps.clone(), self.pps.clone()) else {
                return Err("the first frame carried no SPS/PPS".into());
            };
            let out = self.out.take().ok_or("the container is already closed")?;
            let brands = ["isom", "iso2", "avc1", "mp41"];
            let config = mp4::Mp4Config {
                major_brand: "isom".parse().map_err(|e| format!("{e}"))?,
                minor_version: 512,
                compatible_brands: brands.iter().filter_map(|b| b.parse().ok()).collect(),
                // The movie's clock is the track's: the mp4 crate adds each
                // sample's duration to the track header in the movie's units,
                // rounded down (at 1000 a 30 frames/s second would read 0.99 s).
                timescale: TIMESCALE,
            };
            let mut writer = mp4::Mp4Writer::write_start(out, &config).map_err(|e| e.to_string())?;
            let track = mp4::TrackConfig {
                track_type: mp4::TrackType::Video,
                timescale: TIMESCALE,
                language: "und".into(),
                media_conf: mp4::MediaConfig::AvcConfig(mp4::AvcConfig {
                    width: self.width,
                    height: self.height,
                    seq_param_set: sps,
                    pic_param_set: pps,
                }),
            };
            writer.add_track(&track).map_err(|e| e.to_string())?;
            self.writer = Some(writer);
        }
        let k = self.frames;
        let (start, end) = (self.tick(k), self.tick(k + 1));
        let sample = mp4::Mp4Sample {
            start_time: start,
            duration: (end - start) as u32,
            rendering_offset: 0,
            is_sync: sync,
            bytes: bytes::Bytes::copy_from_slice(sample),
        };
        let writer = self.writer.as_mut().ok_or("the container is not open")?;
        writer.write_sample(1, &sample).map_err(|e| e.to_string())?;
        self.frames += 1;
        Ok(())
    }

    fn finish(self) -> Result<(), String> {
        let Some(mut writer) = self.writer else {
            return Err("no frame was written".into());
        };
        writer.write_end().map_err(|e| e.to_string())?;
        let mut out = writer.into_writer();
        std::io::Write::flush(&mut out).map_err(|e| e.to_string())?;
        out.into_inner().map_err(|e| e.to_string())?.sync_all().map_err(|e| e.to_string())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Frames of a moving gradient, 48×32.
    fn frames() -> Vec<Vec<u8>> {
        (0..12u32)
            .map(|k| {
                (0..48 * 32u32).flat_map(|i| [((i % 48) * 5 + k * 7) as u8, (i / 48 * 8) as u8, 90, 255]).collect()
            })
            .collect()
    }

    #[test]
    fn a_frame_handed_over_encodes_as_a_copied_one_and_its_buffer_comes_back() {
        let dir = tempfile::tempdir().expect("a temporary folder");
        let (copied, owned) = (dir.path().join("copied.mp4"), dir.path().join("owned.mp4"));
        let mut a = H264Writer::start(&copied, 48, 32, 10.0).expect("start");
        let mut b = H264Writer::start(&owned, 48, 32, 10.0).expect("start");
        let mut returned = 0;
        for f in frames() {
            a.push(&f).expect("push");
            returned += usize::from(b.spare().is_some());
            b.push_owned(f).expect("push_owned");
        }
        a.finish().expect("finish");
        b.finish().expect("finish");
        let read = |p: &Path| std::fs::read(p).expect("the video");
        assert_eq!(read(&copied), read(&owned));
        // Twelve frames through a queue of QUEUE: some buffers came back.
        assert!(returned > 0, "no buffer came back");
    }

    #[test]
    fn a_frame_of_the_wrong_size_is_refused_and_leaves_no_file() {
        let dir = tempfile::tempdir().expect("a temporary folder");
        let target = dir.path().join("v.mp4");
        let mut w = H264Writer::start(&target, 48, 32, 10.0).expect("start");
        let e = w.push_owned(vec![0; 10]).expect_err("10 bytes");
        assert!(e.to_string().contains("a frame of 10 bytes, not 6144"), "{e}");
        drop(w);
        assert_eq!(std::fs::read_dir(dir.path()).expect("the folder").count(), 0);
    }
}
