//! Running a scenario end to end: build the world, step it, stream the
//! trace, accumulate the summary, publish both files atomically.

use std::path::{Path, PathBuf};
use std::time::Instant;

use crate::output::{AtomicFile, OutputError, TraceFormat, TraceWriter};
use crate::recording::{Recording, RecordingError, RecordingOptions, RecordingOutcome};
use crate::scenario::{Scenario, TraceFormatSpec};
use crate::sim::{self, CellModel, FrameSink, SimError, Summary, SummaryBuilder, World};

/// Why a run failed.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum RunError {
    /// The world could not be built.
    #[error(transparent)]
    Sim(#[from] SimError),
    /// An output file could not be written.
    #[error(transparent)]
    Output(#[from] OutputError),
    /// Rendering failed.
    #[error(transparent)]
    Recording(#[from] RecordingError),
    /// Plotting failed.
    #[error(transparent)]
    Plot(#[from] crate::plots::PlotError),
}

impl crate::error::Kind for RunError {
    fn kind(&self) -> crate::error::ErrorKind {
        match self {
            RunError::Sim(e) => e.kind(),
            RunError::Output(e) => e.kind(),
            RunError::Recording(e) => e.kind(),
            RunError::Plot(e) => e.kind(),
        }
    }

    fn remedy(&self) -> Option<crate::error::Remedy> {
        match self {
            RunError::Recording(e) => e.remedy(),
            _ => None,
        }
    }
}

impl From<crate::render::RenderError> for RunError {
    fn from(e: crate::render::RenderError) -> Self {
        RunError::Recording(RecordingError::Render(e))
    }
}

/// What a run produced.
#[derive(Debug, Clone)]
pub struct RunOutcome {
    /// The summary (also in `summary.json`).
    pub summary: Summary,
    /// Path of `trace.csv`.
    pub trace_path: PathBuf,
    /// Path of `summary.json`.
    pub summary_path: PathBuf,
    /// What rendering produced, when it ran.
    pub recording: Option<RecordingOutcome>,
    /// Plots written (PNG and SVG).
    pub plots: Vec<PathBuf>,
    /// Where the wall time went.
    pub timings: RunTimings,
}

/// Wall time of the parts of a run (s). Rendering is interleaved with the
/// simulation; `render_s` is the time spent inside the recorder (drawing,
/// read-back, PNG encoding, feeding ffmpeg) and `simulate_s` the rest of the
/// loop (stepping, trace, summary).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct RunTimings {
    /// Stepping the world and writing the trace and summary.
    pub simulate_s: f64,
    /// Rendering and encoding frames, including closing the videos.
    pub render_s: f64,
    /// Drawing the plots.
    pub plots_s: f64,
}

/// How far a run has got.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Progress {
    /// Steps done.
    pub steps: u64,
    /// Steps in the run.
    pub total_steps: u64,
    /// Frames rendered (per camera).
    pub frames: u64,
    /// Frames the run will render (per camera; 0 without rendering).
    pub total_frames: u64,
}

/// What to do besides simulating.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct RunOptions {
    /// Render (frames and/or video), or `None` for a headless run.
    pub render: Option<RecordingOptions>,
    /// Draw the plots into `DIR/plots/` after the run.
    pub plots: bool,
    /// Write every depth image captured to `DIR/frames/SENSOR/NNNNNN.png`
    /// (16-bit, mm; NNNNNN the capture index m, taken at step
    /// round(m / (rate·dt))).
    pub depth_images: bool,
}

/// How often the progress callback is called (steps).
pub const PROGRESS_EVERY: u64 = 2000;

/// Run a scenario and write `out_dir/trace.csv` and `out_dir/summary.json`
/// (and, when rendering, the frames and videos). `notes` receives messages
/// for the user as they arise (the adapter in use, ffmpeg missing, …);
/// `progress` is called every [`PROGRESS_EVERY`] steps and at the end.
pub fn run_to_dir(
    scenario: &Scenario,
    out_dir: &Path,
    options: RunOptions,
    notes: &mut dyn FnMut(&str),
    progress: &mut dyn FnMut(Progress),
) -> Result<RunOutcome, RunError> {
    let mut world = World::from_scenario(scenario)?;
    for note in world.model().robot().notes() {
        notes(&format!("note: {note}"));
    }
    let created = !out_dir.exists();
    crate::output::create_dir(out_dir)?;
    // What an interrupted run into this folder left half-written.
    let ours = |name: &str| matches!(name, "trace.csv" | "trace.parquet" | "summary.json") || name.ends_with(".mp4");
    let stale = crate::output::remove_stale_partials(out_dir, &ours)?
        + crate::output::remove_stale_partials(&out_dir.join("plots"), &|name| {
            crate::plots::figures::NAMES.iter().any(|n| name == format!("{n}.png") || name == format!("{n}.svg"))
        })?;
    if stale > 0 {
        notes(&format!("removed {stale} unfinished file(s) an interrupted run had left in {}", out_dir.display()));
    }
    let mut recording = match options.render {
        Some(opts) => {
            let (rec, messages) = Recording::new(scenario, &world, out_dir, opts).inspect_err(|_| {
                // A run refused before it started (no adapter, a bad
                // camera) leaves no empty folder behind.
                if created {
                    let _ = std::fs::remove_dir(out_dir);
                }
            })?;
            notes(&format!("renderer: {}", rec.adapter()));
            for m in &messages {
                notes(m);
            }
            Some(rec)
        }
        None => None,
    };
    let total_frames = recording.as_ref().map_or(0, |r| r.frames_for(scenario.steps));
    let mut files = RunFiles::create(out_dir, world.model(), scenario.trace_every, trace_format(scenario))?;
    // Only depth cameras have images.
    let depth_dirs = match (options.depth_images, world.model().perception()) {
        (true, Some(p)) => {
            let dirs: Vec<PathBuf> = p.sensors().iter().map(|s| out_dir.join("frames").join(&s.name)).collect();
            for (dir, s) in dirs.iter().zip(p.sensors()) {
                if matches!(s.kind, crate::perception::SensorKind::Depth(_)) {
                    crate::output::create_dir(dir)?;
                }
            }
            Some(dirs)
        }
        _ => None,
    };
    let start = Instant::now();
    let total = scenario.steps;
    let mut done = 0;
    let mut render_time = std::time::Duration::ZERO;
    while done < total {
        let chunk = PROGRESS_EVERY.min(total - done);
        for _ in 0..chunk {
            world.step();
            let frame = world.frame();
            files.record(&frame)?;
            if let Some(r) = recording.as_mut() {
                let t = Instant::now();
                r.record(&frame)?;
                render_time += t.elapsed();
            }
            if let Some(dirs) = &depth_dirs {
                for (i, m, image) in world.captures() {
                    let path = dirs[i].join(format!("{m:06}.png"));
                    crate::output::frames::write_png_l16(&path, image.width, image.height, &image.millimetres())?;
                }
            }
        }
        done += chunk;
        let frames = recording.as_ref().map_or(0, Recording::frames);
        progress(Progress { steps: done, total_steps: total, frames, total_frames });
    }
    let simulate_time = start.elapsed().saturating_sub(render_time);
    let finish_start = Instant::now();
    let recording = recording.map(Recording::finish).transpose()?;
    render_time += finish_start.elapsed();
    let (summary, trace_path, summary_path) = files.finish(start.elapsed().as_secs_f64())?;
    let plots_start = Instant::now();
    let plots = if options.plots {
        // At most PLOT_ROWS rows: memory stays flat however long the run.
        let table = crate::plots::TraceTable::read_at_most(&trace_path, crate::plots::PLOT_ROWS)?;
        crate::plots::write_plots(&table, &crate::plots::PlotContext::from_summary(&summary), &out_dir.join("plots"))?
    } else {
        Vec::new()
    };
    let timings = RunTimings {
        simulate_s: simulate_time.as_secs_f64(),
        render_s: render_time.as_secs_f64(),
        plots_s: plots_start.elapsed().as_secs_f64(),
    };
    Ok(RunOutcome { summary, trace_path, summary_path, recording, plots, timings })
}

/// The trace format a scenario asks for (`output.trace_format`).
pub fn trace_format(scenario: &Scenario) -> TraceFormat {
    match scenario.trace_format {
        TraceFormatSpec::Csv => TraceFormat::Csv,
        TraceFormatSpec::Parquet => TraceFormat::Parquet,
    }
}

/// A run's trace (`trace.csv` or `trace.parquet`) and `summary.json`:
/// frames stream into both, and [`RunFiles::finish`] publishes them
/// together (never a new trace beside an old summary, nor beside an old
/// trace of the other format).
#[derive(Debug)]
pub struct RunFiles {
    trace: TraceWriter,
    summary: SummaryBuilder,
    dir: PathBuf,
    format: TraceFormat,
}

impl RunFiles {
    /// Start both files in `dir` (which must exist) for a run of `model`,
    /// the trace in `format` keeping every `trace_every`-th step.
    pub fn create(dir: &Path, model: &CellModel, trace_every: u32, format: TraceFormat) -> Result<Self, OutputError> {
        let robot = model.robot();
        let link_names = robot.links().iter().map(|l| l.name.clone()).collect();
        let sensors = model.perception().is_some();
        let coworkers = model.humans().len();
        let path = dir.join(format.file_name());
        let trace = TraceWriter::create(&path, format, robot.dof(), sensors, coworkers, link_names, trace_every)?;
        let summary = SummaryBuilder::new(sim::summary_context(model));
        Ok(Self { trace, summary, dir: dir.to_path_buf(), format })
    }

    /// Record one frame in both.
    pub fn record(&mut self, frame: &crate::sim::Frame<'_>) -> Result<(), OutputError> {
        let Ok(()) = self.summary.record(frame);
        self.trace.record(frame)
    }

    /// Complete both and publish them; `wall_time_s` is the run's. Returns
    /// the summary and the two paths.
    pub fn finish(self, wall_time_s: f64) -> Result<(Summary, PathBuf, PathBuf), OutputError> {
        let trace_file = self.trace.finish()?;
        let summary = self.summary.finish(wall_time_s);
        let summary_path = self.dir.join("summary.json");
        let mut json = serde_json::to_vec_pretty(&summary)
            .map_err(|source| OutputError::Json { path: summary_path.clone(), source })?;
        json.push(b'\n');
        let mut summary_file = AtomicFile::create(&summary_path)?;
        summary_file.write_all(&json)?;
        // Both files are complete; publish them. Should the second rename
        // fail, withdraw the first, so the directory never pairs a new
        // trace with an old summary.
        let trace_path = trace_file.commit()?;
        if let Err(e) = summary_file.commit() {
            let _ = std::fs::remove_file(&trace_path);
            return Err(e);
        }
        // A trace of the other format from an earlier run would now sit
        // beside a summary it does not belong to.
        let stale = self.dir.join(self.format.other().file_name());
        if stale.is_file() {
            std::fs::remove_file(&stale).map_err(|source| OutputError::Io { path: stale, source })?;
        }
        Ok((summary, trace_path, summary_path))
    }
}

/// Run a scenario headless without writing anything; returns the summary.
pub fn simulate(scenario: &Scenario) -> Result<Summary, SimError> {
    Ok(simulate_model(std::sync::Arc::new(CellModel::headless(scenario)?)))
}

/// Run a cell model headless from its initial state for its steps, writing
/// nothing; returns the summary (what a sweep's episode is).
pub fn simulate_model(model: std::sync::Arc<CellModel>) -> Summary {
    let mut summary = SummaryBuilder::new(sim::summary_context(&model));
    let steps = model.steps();
    let mut world = World::new(model);
    let start = Instant::now();
    let Ok(()) = sim::run(&mut world, steps, |frame| summary.record(frame));
    summary.finish(start.elapsed().as_secs_f64())
}
