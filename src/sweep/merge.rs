//! Shards back into one sweep: every row checked against the plan its
//! `sweep.json` describes, every shard present once, and the outputs
//! written as the unsharded sweep writes them.

use std::path::{Path, PathBuf};

use super::results::RunResult;
use super::{SweepError, SweepMeta, Written, is_comparison, plan, results, run_seed, write_outputs};

/// Check that every row of `rows` (read from `path`) is one the sweep of
/// `meta` computes: an episode of its shards, with that episode's
/// combination, run, varied values and seed.
pub(super) fn check_rows(meta: &SweepMeta, rows: &[RunResult], path: &Path) -> Result<(), SweepError> {
    let combos = plan::combinations(&meta.vary);
    for (i, r) in rows.iter().enumerate() {
        let (e, count) = (r.episode, u64::from(meta.shard_count.max(1)));
        let combo = combos.get(r.combination);
        let random = meta.random_motion.get(r.combination).copied().unwrap_or(false);
        let ok = e < meta.episodes_total
            && meta.shards.iter().any(|s| e % count == u64::from(*s))
            && r.combination as u64 == e / meta.runs.max(1)
            && r.run == e % meta.runs.max(1)
            && combo.is_some_and(|c| c.iter().map(|(_, v)| v).eq(r.values.iter()))
            && r.seed == random.then(|| run_seed(meta.seed, r.run));
        if !ok {
            return Err(SweepError::Results {
                path: path.to_path_buf(),
                line: i + 2,
                reason: format!(
                    "episode {e} (combination {}, run {}) does not match this shard's sweep: its index, values \
                     or seed were changed",
                    r.combination, r.run
                ),
            });
        }
    }
    Ok(())
}

/// Combine the shard folders `dirs` into `out`: the same `results.csv`
/// and `summary.json` as the unsharded sweep, and for the shards of a
/// comparison its `compare.md`. Every shard of the sweep
/// must be there exactly once, all from the same scenario and arguments.
pub fn merge(dirs: &[PathBuf], out: &Path) -> Result<Written, SweepError> {
    // The merged result replaces what `out` holds: never one of the shards.
    if let Ok(target) = out.canonicalize()
        && let Some(dir) = dirs.iter().find(|d| d.canonicalize().is_ok_and(|d| d == target))
    {
        return Err(SweepError::Shards(format!(
            "the output folder {} is one of the shard folders ({}): merge into a new folder",
            out.display(),
            dir.display()
        )));
    }
    let mut merged: Option<SweepMeta> = None;
    let mut rows = Vec::new();
    for dir in dirs {
        if !dir.is_dir() {
            let reason = if dir.exists() { "is a file, not a sweep's output folder" } else { "no such folder" };
            return Err(SweepError::Meta { path: dir.clone(), reason: reason.into() });
        }
        let path = dir.join("sweep.json");
        if !path.exists() {
            return Err(SweepError::Meta {
                path,
                reason: "missing: this folder was not written by `safecell sweep` or `compare`".into(),
            });
        }
        let text = std::fs::read_to_string(&path).map_err(|source| SweepError::Read { path: path.clone(), source })?;
        let meta: SweepMeta = serde_json::from_str(&text)
            .map_err(|e| SweepError::Meta { path: path.clone(), reason: format!("not a safecell sweep.json: {e}") })?;
        let keys: Vec<String> = meta.vary.iter().map(|v| v.key.clone()).collect();
        let mine = results::read_csv(&dir.join("results.csv"), &keys)?;
        check_rows(&meta, &mine, &dir.join("results.csv"))?;
        if mine.len() as u64 != meta.episodes {
            return Err(SweepError::Meta {
                path,
                reason: format!("says {} episodes, results.csv has {}", meta.episodes, mine.len()),
            });
        }
        rows.extend(mine);
        merged = Some(match merged {
            None => meta,
            Some(mut m) => {
                if let Some(what) = m.same_sweep(&meta) {
                    return Err(SweepError::Meta {
                        path,
                        reason: format!("is from a different sweep than {}: its {what} differs", dirs[0].display()),
                    });
                }
                if let Some(dup) = meta.shards.iter().find(|s| m.shards.contains(s)) {
                    return Err(SweepError::Shards(format!(
                        "shard {dup}/{} is given twice (again in {})",
                        m.shard_count,
                        dir.display()
                    )));
                }
                m.shards.extend(&meta.shards);
                m.episodes += meta.episodes;
                m
            }
        });
    }
    let mut meta = merged.ok_or_else(|| SweepError::Shards("give at least one sweep folder to merge".into()))?;
    meta.shards.sort_unstable();
    let missing: Vec<String> = (0..meta.shard_count)
        .filter(|s| !meta.shards.contains(s))
        .map(|s| format!("{s}/{}", meta.shard_count))
        .collect();
    if !missing.is_empty() {
        return Err(SweepError::Shards(format!("missing shards: {}", missing.join(", "))));
    }
    rows.sort_by_key(|r| r.episode);
    if rows.windows(2).any(|w| w[0].episode == w[1].episode) || rows.len() as u64 != meta.episodes_total {
        return Err(SweepError::Shards(format!(
            "the shards hold {} runs for a sweep of {}: a results.csv was edited or mixed up",
            rows.len(),
            meta.episodes_total
        )));
    }
    // Like a sweep, one writer at a time in the folder.
    crate::output::create_dir(out)?;
    let lock = super::journal::FolderLock::acquire(out)?;
    let mut written = write_outputs(out, &meta, &rows)?;
    // The shards of a comparison make a comparison again.
    written.compare = super::execute::compare_md(out, &written.summary_data, is_comparison(&written.summary_data))?;
    lock.release()?;
    Ok(written)
}
