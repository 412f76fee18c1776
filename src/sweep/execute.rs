//! A sweep end to end, as one call that holds its folder's lock from the
//! first row to the last file: the journal (resumed or new), the runs, the
//! outputs, and a comparison's `compare.md` (or the removal of an earlier
//! one that no longer goes with the results).

use std::path::{Path, PathBuf};
use std::time::Instant;

use super::journal::Journal;
use super::{SweepError, SweepPlan, SweepSummary, Written, table_markdown};
use crate::output::OutputError;
use crate::output::atomic::write_atomic;

/// How to run a sweep into its folder.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct ExecuteOptions {
    /// Continue the interrupted sweep the folder's journal holds (else a
    /// journal there stops the sweep: [`SweepError::Interrupted`]).
    pub resume: bool,
    /// The sweep compares strategies (`safecell compare`): write
    /// `compare.md` once the whole sweep is in the folder (not for a shard:
    /// [`super::merge()`] writes it once all shards are in).
    pub comparison: bool,
}

/// What a sweep did.
#[derive(Debug, Clone)]
pub struct Executed {
    /// The files written.
    pub written: Written,
    /// Runs finished before (a resumed sweep), not run again.
    pub resumed: u64,
    /// Runs done now.
    pub ran: u64,
    /// Wall time of the runs done now (s).
    pub seconds: f64,
    /// Of which the episodes' simulation loops took, summed over threads
    /// (s): the rest of `seconds × threads` went to setting episodes up.
    pub simulation_s: f64,
}

impl SweepPlan {
    /// Run this plan into `out`: every finished run goes to the journal as
    /// it comes (so an interruption loses nothing), then the outputs are
    /// written and the journal removed. `started` is told how many runs were
    /// finished before (with `resume`), `finished` is called after each run
    /// done now (from any thread).
    pub fn execute(
        &self,
        out: &Path,
        options: ExecuteOptions,
        started: &mut dyn FnMut(u64),
        finished: &(dyn Fn() + Sync),
    ) -> Result<Executed, SweepError> {
        let (journal, done) = Journal::open(out, self.meta(), options.resume)?;
        let resumed = done.len() as u64;
        started(resumed);
        let start = Instant::now();
        let simulation = std::sync::Mutex::new(0.0f64);
        let rows = self.run_remaining_timed(done, &|r, wall| {
            journal.append(r)?;
            *simulation.lock().unwrap_or_else(|p| p.into_inner()) += wall;
            finished();
            Ok(())
        })?;
        let seconds = start.elapsed().as_secs_f64();
        let simulation_s = simulation.into_inner().unwrap_or_else(|p| p.into_inner());
        let mut written = self.write(out, &rows)?;
        let whole = self.meta().shard_count == 1;
        written.compare = compare_md(out, &written.summary_data, options.comparison && whole)?;
        journal.finish()?;
        Ok(Executed { written, resumed, ran: self.meta().episodes - resumed, seconds, simulation_s })
    }
}

/// Whether a sweep is a comparison of strategies: it varies
/// `controller.strategy` alone (what `safecell compare` runs).
pub fn is_comparison(summary: &SweepSummary) -> bool {
    matches!(summary.vary.as_slice(), [v] if v.key == "controller.strategy")
}

/// With `comparison`, write `DIR/compare.md`; without, remove the one an
/// earlier comparison left (it no longer goes with these results).
pub(super) fn compare_md(out: &Path, summary: &SweepSummary, comparison: bool) -> Result<Option<PathBuf>, SweepError> {
    if comparison { write_compare(out, summary).map(Some) } else { remove_compare(out).map(|()| None) }
}

/// Write `DIR/compare.md`: the table of a comparison of strategies and its
/// two figures.
fn write_compare(out: &Path, summary: &SweepSummary) -> Result<PathBuf, SweepError> {
    let doc = format!(
        "# {}: strategies compared\n\nThe same {} co-worker behaviours (seed {}) for every strategy.\n\n{}\n\
         ![safety against productivity](plots/safety_vs_productivity.png)\n\n\
         ![minimum distances](plots/min_distance_hist.png)\n",
        summary.scenario,
        summary.runs,
        summary.seed,
        table_markdown(summary)
    );
    Ok(write_atomic(&out.join("compare.md"), doc.as_bytes())?)
}

/// Remove a `compare.md` an earlier comparison left in `out`.
fn remove_compare(out: &Path) -> Result<(), SweepError> {
    let md = out.join("compare.md");
    match std::fs::remove_file(&md) {
        Err(e) if e.kind() != std::io::ErrorKind::NotFound => {
            Err(SweepError::Output(OutputError::Io { path: md, source: e }))
        }
        _ => Ok(()),
    }
}
