//! The journal of a search in progress, so that an interrupted search loses
//! nothing: `DIR/falsify.partial.jsonl`, its first line the plan's
//! [`FalsifyMeta`], then one line per finished evaluation (the point of the
//! cube and its figures, every float as its IEEE bits), appended and flushed
//! as evaluations finish, in any order.
//!
//! `--resume` runs the same optimiser again from the start and takes every
//! point the journal holds from it instead of simulating it: the search is
//! deterministic, so it walks the same points and the result is the same,
//! bit for bit, as that of a search never interrupted. A line cut short by
//! the interruption is dropped and its point run again. The folder is held
//! by the same lock as a sweep's (`DIR/sweep.lock`).

use std::collections::HashMap;
use std::fs::File;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

use serde::{Deserialize, Serialize};

use super::{FalsifyError, FalsifyMeta, Figures};
use crate::output::OutputError;
use crate::output::atomic::write_atomic;
use crate::sweep::journal::FolderLock;

/// File name of the journal.
pub const FILE: &str = "falsify.partial.jsonl";

/// The figures of the points evaluated before, by the bits of their
/// coordinates.
pub type Cache = HashMap<Vec<u64>, Figures>;

#[derive(Debug, Serialize, Deserialize)]
struct Line {
    u: Vec<u64>,
    robustness: u64,
    min_distance_m: u64,
    worst_ssm_margin_m: u64,
    time_below_sp_s: u64,
    collision_steps: u64,
    cycles_completed: u32,
}

/// The bits of a point, its key in a [`Cache`].
pub fn key(u: &[f64]) -> Vec<u64> {
    u.iter().map(|v| v.to_bits()).collect()
}

/// An open journal: lines are appended to it from any thread.
#[derive(Debug)]
pub struct Journal {
    path: PathBuf,
    file: Mutex<File>,
    lock: FolderLock,
}

impl Journal {
    /// Open the journal of `meta`'s search in `dir`: a new one, or with
    /// `resume` the one an interrupted run of the same search left, whose
    /// evaluations are returned.
    pub fn open(dir: &Path, meta: &FalsifyMeta, resume: bool) -> Result<(Self, Cache), FalsifyError> {
        crate::output::create_dir(dir)?;
        let lock = FolderLock::acquire(dir)?;
        let path = dir.join(FILE);
        let bad = |reason: String| FalsifyError::Journal { path: path.clone(), reason };
        let mut cache = Cache::new();
        let mut kept = serde_json::to_string(meta).map_err(|e| bad(e.to_string()))? + "\n";
        if path.exists() {
            let text = std::fs::read_to_string(&path)
                .map_err(|source| FalsifyError::Output(OutputError::Io { path: path.clone(), source }))?;
            // A last line without its line break was cut by the interruption.
            let complete = &text[..text.rfind('\n').map_or(0, |i| i + 1)];
            let mut lines = complete.lines();
            let theirs: Option<FalsifyMeta> = lines.next().and_then(|l| serde_json::from_str(l).ok());
            let rows: Vec<Line> = lines
                .enumerate()
                .map(|(i, l)| serde_json::from_str(l).map_err(|e| bad(format!("line {}: {e}", i + 2))))
                .collect::<Result<_, _>>()?;
            if !resume {
                return Err(FalsifyError::Interrupted {
                    dir: dir.to_path_buf(),
                    done: rows.len() as u64,
                    total: meta.budget,
                });
            }
            if theirs.as_ref() != Some(meta) {
                return Err(bad(format!(
                    "cannot resume: the interrupted search there is another one (scenario, --set, --objective, \
                     --method, --budget, --seed, --waypoints or --bound differ); run the same command again, or \
                     remove {FILE} to start over"
                )));
            }
            for r in rows {
                if r.u.len() != meta.dimensions.iter().filter(|d| d.hi > d.lo).count() {
                    return Err(bad("a line has the wrong number of coordinates".into()));
                }
                let f = Figures {
                    robustness: f64::from_bits(r.robustness),
                    min_distance_m: f64::from_bits(r.min_distance_m),
                    worst_ssm_margin_m: f64::from_bits(r.worst_ssm_margin_m),
                    time_below_sp_s: f64::from_bits(r.time_below_sp_s),
                    collision_steps: r.collision_steps,
                    cycles_completed: r.cycles_completed,
                };
                if cache.insert(r.u.clone(), f).is_none() {
                    kept.push_str(&line(&r)?);
                }
            }
        }
        // Start the file again from what was kept (no torn line), then append.
        write_atomic(&path, kept.as_bytes())?;
        let file = std::fs::OpenOptions::new()
            .append(true)
            .open(&path)
            .map_err(|source| FalsifyError::Output(OutputError::Io { path: path.clone(), source }))?;
        Ok((Self { path, file: Mutex::new(file), lock }, cache))
    }

    /// Record a finished evaluation (written and flushed before returning).
    pub fn append(&self, u: &[f64], f: &Figures) -> Result<(), FalsifyError> {
        let text = line(&Line {
            u: key(u),
            robustness: f.robustness.to_bits(),
            min_distance_m: f.min_distance_m.to_bits(),
            worst_ssm_margin_m: f.worst_ssm_margin_m.to_bits(),
            time_below_sp_s: f.time_below_sp_s.to_bits(),
            collision_steps: f.collision_steps,
            cycles_completed: f.cycles_completed,
        })?;
        let mut file = self.file.lock().unwrap_or_else(|p| p.into_inner());
        file.write_all(text.as_bytes())
            .and_then(|()| file.flush())
            .map_err(|source| FalsifyError::Output(OutputError::Io { path: self.path.clone(), source }))
    }

    /// The search's outputs are written: remove the journal, then the lock.
    pub fn finish(self) -> Result<(), FalsifyError> {
        drop(self.file);
        std::fs::remove_file(&self.path)
            .map_err(|source| FalsifyError::Output(OutputError::Io { path: self.path.clone(), source }))?;
        Ok(self.lock.release()?)
    }
}

fn line(l: &Line) -> Result<String, FalsifyError> {
    serde_json::to_string(l)
        .map(|s| s + "\n")
        .map_err(|e| FalsifyError::Optimiser(format!("cannot write a journal line: {e}")))
}
