//! `trace.csv`: one row per control step (or per `output.trace_every`
//! steps). Floats are written in their shortest exact form, so the file
//! round-trips bit for bit; time is rounded to the nanosecond for display.
//! `output.trace_format = "parquet"` writes the same rows and columns as
//! `trace.parquet` instead ([`super::parquet`]).
//!
//! Columns (n = number of actuated joints, named in [`super::columns`]):
//! `t, q1..qn, qd1..qdn, tcp_x, tcp_y, tcp_z, tcp_vx, tcp_vy, tcp_vz,
//! goal_x, goal_y, goal_z, human_x, human_y, human_z, human_heading,
//! human_speed, d_min, d0, pr_x, pr_y, pr_z, po_x, po_y, po_z, s_p,
//! ssm_margin, ssm_scale, link, part, f_rep, state, cycles, object_x,
//! object_y, object_z`.
//! `human_*` is the co-worker's reference point; `pr_*`/`po_*` are P_r and
//! P_o; `s_p` is the ISO/TS 15066 protective separation distance,
//! `ssm_margin` = d_min − s_p and `ssm_scale` the `ssm_scaling` strategy's
//! speed scale (1 for other strategies); `object_*` is the object the task is working on (empty when none).
//! Units: s, rad (or m), m, m/s, rad. A cell with sensors adds
//! `d_min_true, ssm_margin_true, obs_age, points, seen` (see
//! [`super::columns`]).
//!
//! Formatting and writing run on a worker thread: the simulation thread only
//! copies each row's numbers into a batch, and full batches travel through a
//! bounded channel (memory stays flat however long the run).

use std::path::{Path, PathBuf};
use std::sync::mpsc::{Receiver, SyncSender, sync_channel};
use std::thread::JoinHandle;

use super::atomic::AtomicFile;
use super::parquet::{Cell, ParquetTrace};
use super::{OutputError, TraceFormat};
use crate::control::{ObjectState, TaskState};
use crate::human::BodyPart;
use crate::sim::{Frame, FrameSink};

/// The column names for `dof` joints, with the perception columns when
/// `sensors` and the co-workers' when `coworkers` ≥ 2
/// ([`super::columns::names`]).
pub fn columns(dof: usize, sensors: bool, coworkers: usize) -> Vec<String> {
    super::columns::names(dof, sensors, coworkers)
}

/// Numbers of the co-worker columns per row (0 for one co-worker):
/// `nearest`, m distances, 5 per further co-worker.
fn coworker_width(coworkers: usize) -> usize {
    if coworkers < 2 { 0 } else { 1 + coworkers + 5 * (coworkers - 1) }
}

/// Rows per batch handed to the writer thread.
const BATCH_ROWS: usize = 1024;
/// Batches in flight (bounds memory).
const BATCHES: usize = 4;

/// Numbers before the `link` column: t, q, qd, tcp, tcp_v, goal, human xyz,
/// heading, speed, d_min, d0, P_r, P_o, S_p, margin, scale.
fn head_width(dof: usize) -> usize {
    1 + 2 * dof + 3 * 4 + 2 + 2 + 6 + 3
}

#[derive(Debug, Clone, Copy)]
struct Tags {
    link: usize,
    part: Option<BodyPart>,
    state: TaskState,
    cycles: u32,
    f_rep: f64,
    object: Option<[f64; 3]>,
    /// d_min_true, ssm_margin_true, obs_age (NaN: none), points, seen.
    perception: Option<[f64; 5]>,
}

#[derive(Debug, Default)]
struct Batch {
    values: Vec<f64>,
    tags: Vec<Tags>,
    /// The co-worker columns, [`coworker_width`] per row.
    coworkers: Vec<f64>,
}

/// Streams frames into `trace.csv` (or `trace.parquet`), published atomically on
/// [`TraceWriter::commit`].
#[derive(Debug)]
pub struct TraceWriter {
    every: u64,
    width: usize,
    coworkers: usize,
    batch: Batch,
    full: Option<SyncSender<Batch>>,
    empty: Receiver<Batch>,
    worker: Option<JoinHandle<Result<AtomicFile, OutputError>>>,
    path: PathBuf,
}

impl TraceWriter {
    /// Create the file in `format`, write the header (with the
    /// perception columns when `sensors`, the co-workers' when `coworkers`
    /// ≥ 2; a Parquet file's schema) and start the writer thread.
    #[allow(clippy::too_many_arguments)]
    pub fn create(
        path: &Path,
        format: TraceFormat,
        dof: usize,
        sensors: bool,
        coworkers: usize,
        link_names: Vec<String>,
        every: u32,
    ) -> Result<Self, OutputError> {
        let mut file = AtomicFile::create(path)?;
        let names = columns(dof, sensors, coworkers);
        let sink = match format {
            TraceFormat::Csv => {
                let mut header = names.join(",");
                header.push('\n');
                file.write_all(header.as_bytes())?;
                Sink::Csv(file)
            }
            TraceFormat::Parquet => Sink::Parquet(Box::new(ParquetTrace::create(file, &names)?)),
        };
        let width = head_width(dof);
        let extra = coworker_width(coworkers);
        let batch = || Batch {
            values: Vec::with_capacity(BATCH_ROWS * width),
            tags: Vec::with_capacity(BATCH_ROWS),
            coworkers: Vec::with_capacity(BATCH_ROWS * extra),
        };
        let (full_tx, full_rx) = sync_channel::<Batch>(BATCHES);
        let (empty_tx, empty_rx) = sync_channel::<Batch>(BATCHES + 1);
        for _ in 0..BATCHES {
            // The channel has room for every batch; a send cannot fail here.
            let _ = empty_tx.send(batch());
        }
        let worker = std::thread::Builder::new()
            .name("trace-writer".into())
            .spawn(move || write_batches(sink, (width, extra), link_names, full_rx, empty_tx))
            .map_err(|source| OutputError::Io { path: path.to_path_buf(), source })?;
        Ok(Self {
            every: u64::from(every.max(1)),
            width,
            coworkers,
            batch: batch(),
            full: Some(full_tx),
            empty: empty_rx,
            worker: Some(worker),
            path: path.to_path_buf(),
        })
    }

    fn flush_batch(&mut self) -> Result<(), OutputError> {
        let next = self.empty.recv().unwrap_or_default();
        let full = std::mem::replace(&mut self.batch, next);
        let sent = self.full.as_ref().is_some_and(|tx| tx.send(full).is_ok());
        if sent { Ok(()) } else { Err(self.worker_failure()) }
    }

    /// The writer thread stopped early: collect its error.
    fn worker_failure(&mut self) -> OutputError {
        self.full = None;
        match self.worker.take().map(JoinHandle::join) {
            Some(Ok(Err(e))) => e,
            _ => OutputError::Io {
                path: self.path.clone(),
                source: std::io::Error::other("the trace writer thread stopped unexpectedly"),
            },
        }
    }

    /// Write what is left and stop the writer thread; the file is complete
    /// but not yet published (see [`AtomicFile::commit`]).
    pub fn finish(mut self) -> Result<AtomicFile, OutputError> {
        if !self.batch.tags.is_empty() {
            self.flush_batch()?;
        }
        self.full = None;
        match self.worker.take().map(JoinHandle::join) {
            Some(Ok(result)) => result,
            _ => Err(self.worker_failure()),
        }
    }

    /// Write what is left and publish the file under its final name.
    pub fn commit(self) -> Result<PathBuf, OutputError> {
        self.finish()?.commit()
    }
}

impl FrameSink for TraceWriter {
    type Error = OutputError;

    fn record(&mut self, fr: &Frame<'_>) -> Result<(), OutputError> {
        if !fr.step.is_multiple_of(self.every) {
            return Ok(());
        }
        let v = &mut self.batch.values;
        let start = v.len();
        v.push((fr.time * 1e9).round() / 1e9);
        v.extend_from_slice(fr.q);
        v.extend_from_slice(fr.qd);
        for p in [fr.tcp, fr.tcp_velocity, fr.goal, fr.bodies[0].reference] {
            v.extend_from_slice(&p.to_array());
        }
        let first = &fr.motions[0];
        v.extend_from_slice(&[first.heading, first.speed, fr.proximity.distance, fr.d0]);
        v.extend_from_slice(&fr.proximity.robot_point.to_array());
        v.extend_from_slice(&fr.proximity.human_point.to_array());
        v.extend_from_slice(&[fr.ssm.s_p, fr.ssm.margin, fr.ssm.scale]);
        debug_assert_eq!(v.len() - start, self.width);
        if self.coworkers >= 2 {
            let c = &mut self.batch.coworkers;
            c.push((fr.truth.coworker + 1) as f64);
            c.extend_from_slice(fr.distances);
            for (b, m) in fr.bodies.iter().zip(fr.motions).skip(1) {
                c.extend_from_slice(&b.reference.to_array());
                c.extend_from_slice(&[m.heading, m.speed]);
            }
        }
        let object = [ObjectState::Carried, ObjectState::Waiting, ObjectState::OnConveyorA]
            .iter()
            .find_map(|s| fr.objects.iter().flatten().find(|o| o.state == *s))
            .map(|o| o.position.to_array());
        self.batch.tags.push(Tags {
            link: fr.proximity.link.0,
            part: fr.proximity.part,
            state: fr.state,
            cycles: fr.cycles,
            f_rep: fr.terms.f_rep,
            object,
            perception: fr.perception.map(|p| {
                [
                    fr.truth.proximity.distance,
                    fr.truth.ssm.margin,
                    p.age.unwrap_or(f64::NAN),
                    p.points as f64,
                    f64::from(u8::from(p.seen)),
                ]
            }),
        });
        if self.batch.tags.len() >= BATCH_ROWS { self.flush_batch() } else { Ok(()) }
    }
}

/// Where the writer thread puts the rows.
enum Sink {
    Csv(AtomicFile),
    Parquet(Box<ParquetTrace>),
}

/// The cells of one row in column order (the one place that order is
/// written down for both formats).
fn row_cells<'a>(
    row: &[f64],
    tags: &Tags,
    coworkers: Option<&[f64]>,
    link_names: &'a [String],
    out: &mut Vec<Cell<'a>>,
) {
    out.clear();
    out.extend(row.iter().map(|x| Cell::Number(*x)));
    out.push(Cell::Text(link_names.get(tags.link).map_or("", String::as_str)));
    out.push(Cell::Text(tags.part.map_or("", |p| p.name())));
    out.push(Cell::Number(tags.f_rep));
    out.push(Cell::Text(tags.state.name()));
    out.push(Cell::Integer(u64::from(tags.cycles)));
    match tags.object {
        Some(p) => out.extend(p.map(Cell::Number)),
        None => out.extend([Cell::Blank; 3]),
    }
    if let Some([d, m, age, points, seen]) = tags.perception {
        out.extend([Cell::Number(d), Cell::Number(m)]);
        out.push(if age.is_nan() { Cell::Blank } else { Cell::Number(age) });
        out.extend([Cell::Integer(points as u64), Cell::Integer(seen as u64)]);
    }
    if let Some(c) = coworkers {
        out.push(Cell::Integer(c[0] as u64));
        out.extend(c[1..].iter().map(|x| Cell::Number(*x)));
    }
}

fn write_batches(
    mut sink: Sink,
    (width, extra): (usize, usize),
    link_names: Vec<String>,
    full: Receiver<Batch>,
    empty: SyncSender<Batch>,
) -> Result<AtomicFile, OutputError> {
    let mut float = ryu::Buffer::new();
    let mut int = itoa::Buffer::new();
    let mut out: Vec<u8> = Vec::with_capacity(1 << 20);
    while let Ok(mut batch) = full.recv() {
        out.clear();
        let mut coworkers = batch.coworkers.chunks_exact(extra.max(1));
        let mut cells = Vec::with_capacity(width + 16 + extra);
        for (row, tags) in batch.values.chunks_exact(width).zip(&batch.tags) {
            let c = if extra > 0 { coworkers.next() } else { None };
            row_cells(row, tags, c, &link_names, &mut cells);
            match &mut sink {
                Sink::Csv(_) => {
                    for (i, cell) in cells.iter().enumerate() {
                        if i > 0 {
                            out.push(b',');
                        }
                        match *cell {
                            Cell::Number(x) if x.is_finite() => {
                                out.extend_from_slice(float.format_finite(x).as_bytes())
                            }
                            Cell::Number(x) if x.is_nan() => out.extend_from_slice(b"NaN"),
                            Cell::Number(x) => out.extend_from_slice(if x > 0.0 { b"inf" } else { b"-inf" }),
                            Cell::Blank => {}
                            Cell::Integer(n) => out.extend_from_slice(int.format(n).as_bytes()),
                            Cell::Text(t) => out.extend_from_slice(t.as_bytes()),
                        }
                    }
                    out.push(b'\n');
                }
                Sink::Parquet(p) => p.push_row(cells.iter().copied())?,
            }
        }
        if let Sink::Csv(file) = &mut sink {
            file.write_all(&out)?;
        }
        batch.values.clear();
        batch.tags.clear();
        batch.coworkers.clear();
        // The simulation side may already be gone (it stopped early).
        let _ = empty.send(batch);
    }
    match sink {
        Sink::Csv(file) => Ok(file),
        Sink::Parquet(p) => p.finish(),
    }
}
