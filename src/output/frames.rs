//! PNG frames written by worker threads while the next frame renders.
//!
//! Frames travel through a bounded channel (memory stays flat however long
//! the run) and their pixel buffers come back for reuse. Each PNG appears
//! under its final name only when complete.

use std::path::{Path, PathBuf};
use std::sync::mpsc::{Receiver, SyncSender, sync_channel};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;

use super::OutputError;
use super::atomic::AtomicFile;

struct Job {
    path: PathBuf,
    width: u32,
    height: u32,
    rgba: Vec<u8>,
}

/// A pool of PNG encoders.
pub struct PngPool {
    jobs: Option<SyncSender<Job>>,
    spare: Receiver<Vec<u8>>,
    workers: Vec<JoinHandle<()>>,
    error: Arc<Mutex<Option<OutputError>>>,
    written: Arc<Mutex<u64>>,
    submitted: u64,
}

impl std::fmt::Debug for PngPool {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("PngPool").field("workers", &self.workers.len()).finish_non_exhaustive()
    }
}

/// Encode one RGBA8 image as PNG: fast compression with the `Sub` filter.
/// On a 720p Test 3 frame that takes half the time of the adaptive filter
/// (2.6 ms against 5.3 ms) for a file 1 % larger (467 kB against 462 kB).
pub fn encode_png(
    width: u32,
    height: u32,
    rgba: &[u8],
    out: &mut impl std::io::Write,
) -> Result<(), image::ImageError> {
    use image::ImageEncoder;
    let encoder = image::codecs::png::PngEncoder::new_with_quality(
        out,
        image::codecs::png::CompressionType::Fast,
        image::codecs::png::FilterType::Sub,
    );
    encoder.write_image(rgba, width, height, image::ExtendedColorType::Rgba8)
}

/// Write one PNG atomically.
pub fn write_png(path: &Path, width: u32, height: u32, rgba: &[u8]) -> Result<(), OutputError> {
    write_png_of(path, width, height, rgba, image::ExtendedColorType::Rgba8)
}

/// Write one PNG of 8-bit RGB pixels (no alpha) atomically.
pub fn write_png_rgb(path: &Path, width: u32, height: u32, rgb: &[u8]) -> Result<(), OutputError> {
    write_png_of(path, width, height, rgb, image::ExtendedColorType::Rgb8)
}

/// Write one PNG of 16-bit grey values atomically: a depth image in
/// millimetres (0: no return), as RealSense tools write them.
pub fn write_png_l16(path: &Path, width: u32, height: u32, values: &[u16]) -> Result<(), OutputError> {
    // The encoder takes native-endian samples and writes PNG's big-endian.
    let bytes: Vec<u8> = values.iter().flat_map(|v| v.to_ne_bytes()).collect();
    write_png_of(path, width, height, &bytes, image::ExtendedColorType::L16)
}

fn write_png_of(
    path: &Path,
    width: u32,
    height: u32,
    pixels: &[u8],
    color: image::ExtendedColorType,
) -> Result<(), OutputError> {
    use image::ImageEncoder;
    let mut file = AtomicFile::create(path)?;
    let mut bytes = Vec::with_capacity(pixels.len() / 2);
    image::codecs::png::PngEncoder::new_with_quality(
        &mut bytes,
        image::codecs::png::CompressionType::Fast,
        image::codecs::png::FilterType::Sub,
    )
    .write_image(pixels, width, height, color)
    .map_err(|e| OutputError::Image { path: path.to_path_buf(), message: e.to_string() })?;
    file.write_all(&bytes)?;
    file.commit()?;
    Ok(())
}

impl PngPool {
    /// Start `workers` encoder threads with `queue` frames in flight.
    pub fn new(workers: usize, queue: usize) -> Self {
        let (job_tx, job_rx) = sync_channel::<Job>(queue);
        let (spare_tx, spare_rx) = sync_channel::<Vec<u8>>(queue + workers + 2);
        let job_rx = Arc::new(Mutex::new(job_rx));
        let error = Arc::new(Mutex::new(None));
        let written = Arc::new(Mutex::new(0u64));
        let workers = (0..workers.max(1))
            .map(|i| {
                let rx = Arc::clone(&job_rx);
                let spare = spare_tx.clone();
                let error = Arc::clone(&error);
                let written = Arc::clone(&written);
                std::thread::Builder::new()
                    .name(format!("png-{i}"))
                    .spawn(move || {
                        loop {
                            let job = match rx.lock() {
                                Ok(guard) => guard.recv(),
                                Err(_) => return,
                            };
                            let Ok(job) = job else { return };
                            match write_png(&job.path, job.width, job.height, &job.rgba) {
                                Ok(()) => {
                                    if let Ok(mut n) = written.lock() {
                                        *n += 1;
                                    }
                                }
                                Err(e) => {
                                    if let Ok(mut slot) = error.lock() {
                                        slot.get_or_insert(e);
                                    }
                                }
                            }
                            let _ = spare.try_send(job.rgba);
                        }
                    })
                    .expect("spawning a PNG encoder thread")
            })
            .collect();
        Self { jobs: Some(job_tx), spare: spare_rx, workers, error, written, submitted: 0 }
    }

    /// A pixel buffer to render into (recycled when possible).
    pub fn buffer(&self) -> Vec<u8> {
        self.spare.try_recv().unwrap_or_default()
    }

    fn take_error(&self) -> Option<OutputError> {
        self.error.lock().ok().and_then(|mut e| e.take())
    }

    /// Queue a frame (blocks while the queue is full).
    pub fn submit(&mut self, path: PathBuf, width: u32, height: u32, rgba: Vec<u8>) -> Result<(), OutputError> {
        if let Some(e) = self.take_error() {
            return Err(e);
        }
        let job = Job { path: path.clone(), width, height, rgba };
        match self.jobs.as_ref().map(|tx| tx.send(job)) {
            Some(Ok(())) => {
                self.submitted += 1;
                Ok(())
            }
            _ => Err(OutputError::Io { path, source: std::io::Error::other("the PNG encoder threads stopped") }),
        }
    }

    /// Wait for every queued frame; returns how many were written.
    pub fn finish(mut self) -> Result<u64, OutputError> {
        self.jobs = None;
        let mut crashed = false;
        for w in self.workers.drain(..) {
            crashed |= w.join().is_err();
        }
        if let Some(e) = self.take_error() {
            return Err(e);
        }
        let written = self.written.lock().map(|n| *n).unwrap_or(0);
        if crashed || written != self.submitted {
            return Err(OutputError::Io {
                path: PathBuf::from("frames"),
                source: std::io::Error::other(format!(
                    "a PNG encoder thread failed: {written} of {} frames written",
                    self.submitted
                )),
            });
        }
        Ok(written)
    }
}
