//! The journal of a sweep in progress, so that an interrupted sweep loses
//! nothing: `DIR/sweep.partial.json` (the plan's [`SweepMeta`]) and
//! `DIR/results.partial.csv` (the header of `results.csv`, then one row per
//! finished run, appended and flushed as runs finish, in any order).
//!
//! A sweep that finds a journal in its folder stops and asks for
//! `--resume` (which runs only the missing episodes against the same plan;
//! in a folder that holds the same sweep finished, none) or for the journal
//! to be removed; a finished sweep removes it after
//! `results.csv` and the rest are written. A row cut short by the
//! interruption is dropped and its run done again. Resumed or not, the
//! results are the same bit for bit: every run is a pure function of the
//! plan and its episode number, and rows read back give the same numbers.
//!
//! One sweep at a time writes to a folder: the journal holds an exclusive
//! lock on `DIR/sweep.lock` (an advisory `flock`, released by the system
//! when the process ends however it ends), and a second sweep given the
//! same folder stops with [`SweepError::Busy`] instead of interleaving its
//! rows with the first's (`merge` holds the same lock on its `--out` while
//! it writes). A finished sweep removes the lock file; a stale
//! one left by a killed process is simply locked again. On a file system
//! without locks (some network mounts) the sweep runs unguarded.

use std::fs::{File, TryLockError};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

use super::results::{self, RunResult};
use super::{SweepError, SweepMeta};
use crate::output::OutputError;
use crate::output::atomic::write_atomic;

/// File name of the journal's rows.
pub const ROWS: &str = "results.partial.csv";
/// File name of the journal's plan.
pub const META: &str = "sweep.partial.json";
/// File name of the lock a sweep holds on its folder.
pub const LOCK: &str = "sweep.lock";

/// An exclusive hold on an output folder (a sweep's, a merge's, a
/// search's): one writer at a time.
#[derive(Debug)]
pub struct FolderLock {
    path: PathBuf,
    _file: File,
}

impl FolderLock {
    /// Lock `dir`, or fail with [`SweepError::Busy`] if another process
    /// holds it.
    pub fn acquire(dir: &Path) -> Result<Self, SweepError> {
        let path = dir.join(LOCK);
        let io = |source| SweepError::Output(OutputError::Io { path: path.clone(), source });
        // A holder that finishes removes the file; one that opened it just
        // before may then lock a file no longer in the folder: try again.
        for _ in 0..3 {
            let file = std::fs::OpenOptions::new().create(true).write(true).truncate(false).open(&path).map_err(io)?;
            match file.try_lock() {
                Ok(()) => {}
                Err(TryLockError::WouldBlock) => return Err(SweepError::Busy { dir: dir.to_path_buf() }),
                Err(TryLockError::Error(e)) if e.kind() == std::io::ErrorKind::Unsupported => {
                    return Ok(Self { path, _file: file });
                }
                Err(TryLockError::Error(e)) => return Err(io(e)),
            }
            if still_at(&file, &path) {
                return Ok(Self { path, _file: file });
            }
        }
        Err(SweepError::Busy { dir: dir.to_path_buf() })
    }

    /// Remove the lock file, then let go of the lock.
    pub fn release(self) -> Result<(), SweepError> {
        std::fs::remove_file(&self.path)
            .map_err(|source| SweepError::Output(OutputError::Io { path: self.path.clone(), source }))
    }
}

/// Whether `path` still names the open `file`.
#[cfg(unix)]
fn still_at(file: &File, path: &Path) -> bool {
    use std::os::unix::fs::MetadataExt;
    match (file.metadata(), std::fs::metadata(path)) {
        (Ok(a), Ok(b)) => (a.dev(), a.ino()) == (b.dev(), b.ino()),
        _ => false,
    }
}

/// Whether `path` still names the open `file` (an open file cannot be
/// removed here).
#[cfg(not(unix))]
fn still_at(_file: &File, _path: &Path) -> bool {
    true
}

/// An open journal: rows are appended to it from any thread.
#[derive(Debug)]
pub struct Journal {
    rows: PathBuf,
    meta: PathBuf,
    file: Mutex<File>,
    lock: FolderLock,
}

/// The rows of a finished sweep of exactly `meta` in `dir`, if it holds
/// one (`sweep.json` equal, `results.csv` complete).
fn finished(dir: &Path, meta: &SweepMeta, keys: &[String]) -> Option<Vec<RunResult>> {
    let theirs: SweepMeta = serde_json::from_slice(&std::fs::read(dir.join("sweep.json")).ok()?).ok()?;
    let path = dir.join("results.csv");
    let rows = results::read_csv(&path, keys).ok()?;
    super::check_rows(meta, &rows, &path).ok()?;
    (theirs == *meta && rows.len() as u64 == meta.episodes).then_some(rows)
}

impl Journal {
    /// Open the journal of `meta`'s sweep in `dir`: a new one, or with
    /// `resume` the one an interrupted run of the same plan left, whose
    /// finished runs are returned (in episode order).
    pub fn open(dir: &Path, meta: &SweepMeta, resume: bool) -> Result<(Self, Vec<RunResult>), SweepError> {
        let io = |path: &Path| {
            let path = path.to_path_buf();
            move |source| SweepError::Output(OutputError::Io { path, source })
        };
        crate::output::create_dir(dir)?;
        let lock = FolderLock::acquire(dir)?;
        let (rows_path, meta_path) = (dir.join(ROWS), dir.join(META));
        let keys: Vec<String> = meta.vary.iter().map(|v| v.key.clone()).collect();
        let mut done = Vec::new();
        let mut kept = format!("{}\n", results::header(&keys));
        if rows_path.exists() {
            let text = std::fs::read_to_string(&rows_path)
                .map_err(|source| SweepError::Read { path: rows_path.clone(), source })?;
            // A last line without its line break was cut by the interruption.
            let complete = &text[..text.rfind('\n').map_or(0, |i| i + 1)];
            let rows = if complete.is_empty() { Vec::new() } else { results::parse_csv(complete, &rows_path, &keys)? };
            if !resume {
                return Err(SweepError::Interrupted {
                    dir: dir.to_path_buf(),
                    done: rows.len() as u64,
                    total: meta.episodes,
                });
            }
            let theirs: SweepMeta = std::fs::read(&meta_path)
                .map_err(|source| SweepError::Read { path: meta_path.clone(), source })
                .and_then(|bytes| {
                    serde_json::from_slice(&bytes)
                        .map_err(|e| SweepError::Meta { path: meta_path.clone(), reason: e.to_string() })
                })?;
            if theirs != *meta {
                let what = meta.same_sweep(&theirs).unwrap_or("shard or robot");
                return Err(SweepError::Meta {
                    path: meta_path,
                    reason: format!(
                        "cannot resume: the interrupted sweep there differs in {what}; run the same command \
                         again, or remove {ROWS} to start over"
                    ),
                });
            }
            super::check_rows(meta, &rows, &rows_path)?;
            for r in rows {
                if !done.iter().any(|d: &RunResult| d.episode == r.episode) {
                    kept.push_str(&results::row_line(&r));
                    done.push(r);
                }
            }
            done.sort_by_key(|r| r.episode);
        } else {
            // With --resume, a folder that already holds this very sweep,
            // finished, counts as fully done (a compare resumed after its
            // first strategies finished).
            if resume && let Some(rows) = finished(dir, meta, &keys) {
                for r in &rows {
                    kept.push_str(&results::row_line(r));
                }
                done = rows;
            }
            write_atomic(&meta_path, &super::pretty(meta))?;
        }
        // Start the file again from what was kept (no torn line, no
        // duplicates), then append.
        write_atomic(&rows_path, kept.as_bytes())?;
        let file = std::fs::OpenOptions::new().append(true).open(&rows_path).map_err(io(&rows_path))?;
        Ok((Self { rows: rows_path, meta: meta_path, file: Mutex::new(file), lock }, done))
    }

    /// Record a finished run (written and flushed before returning).
    pub fn append(&self, r: &RunResult) -> Result<(), SweepError> {
        let line = results::row_line(r);
        let mut file = self.file.lock().unwrap_or_else(|poisoned| poisoned.into_inner());
        file.write_all(line.as_bytes())
            .and_then(|()| file.flush())
            .map_err(|source| SweepError::Output(OutputError::Io { path: self.rows.clone(), source }))
    }

    /// The sweep's outputs are written: remove the journal, then the lock.
    pub fn finish(self) -> Result<(), SweepError> {
        drop(self.file);
        for path in [&self.rows, &self.meta] {
            std::fs::remove_file(path)
                .map_err(|source| SweepError::Output(OutputError::Io { path: path.clone(), source }))?;
        }
        self.lock.release()
    }
}
