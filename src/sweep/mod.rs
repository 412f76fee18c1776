//! Monte Carlo sweeps: many headless runs of one scenario over co-worker
//! behaviours (seeds) and varied keys, in parallel, sharded across
//! machines and merged back.
//!
//! ```text
//! SweepConfig ─▶ SweepPlan (every combination validated) ─▶ run (rayon) ─▶ [RunResult]
//!     ─▶ results.csv, summary.json, sweep.json, plots/      (write)
//! shard dirs ─▶ merge ─▶ the same files as one unsharded sweep
//! ```
//!
//! * [`plan`]: `--vary`, `--shard`, combinations, per-run seeds.
//! * [`results`]: the per-run rows and the per-combination summary.
//! * [`figures`]: the sweep's plots.
//! * [`journal`]: the record of a sweep in progress, and its folder's lock.
//! * `execute`: a sweep into its folder, start to finish under its lock
//!   ([`SweepPlan::execute`]).
//! * `merge`: shard folders back into one sweep ([`merge()`]).
//! * `signature`: the robot's fingerprint in `sweep.json`.
//!
//! Nothing here depends on the number of threads or on sharding: every
//! run is a pure function of (scenario, combination, seed), and rows are
//! ordered by episode index.

mod execute;
pub mod figures;
pub mod journal;
mod merge;
pub mod meta;
pub mod plan;
pub mod results;
mod signature;

use std::path::{Path, PathBuf};

use rayon::prelude::*;
use serde::Serialize;

use std::sync::Arc;

use crate::output::OutputError;
use crate::output::atomic::write_atomic;
use crate::plots::PlotError;
use crate::scenario::{Scenario, ScenarioError};
use crate::sim::{CellModel, SimError};
pub use execute::{ExecuteOptions, Executed, is_comparison};
use merge::check_rows;
pub use merge::merge;
pub use meta::SweepMeta;
pub use plan::{Shard, Vary, run_seed};
pub use results::{CombinationSummary, Outcome, Rate, RunResult, Stats, SweepSummary};

/// Why a sweep or a merge failed.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum SweepError {
    /// A varied key (`KEY=SPEC`) is malformed.
    #[error("{arg}: {reason}")]
    Vary {
        /// The argument as given.
        arg: String,
        /// What is wrong.
        reason: String,
    },
    /// A shard (`I/N`) is malformed.
    #[error("shard {arg}: {reason}")]
    Shard {
        /// The argument as given.
        arg: String,
        /// What is wrong.
        reason: String,
    },
    /// The number of runs is 0.
    #[error("a sweep needs at least 1 run per combination")]
    NoRuns,
    /// The sweep has more runs than one sweep may hold.
    #[error("the sweep is too large: {0}")]
    TooLarge(String),
    /// The scenario itself is invalid.
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    /// One combination of varied values is invalid.
    #[error("combination {values}:\n{source}")]
    Combination {
        /// `key=value, ...`.
        values: String,
        /// Why.
        source: Box<SimError>,
    },
    /// The thread pool could not start.
    #[error("cannot start {jobs} worker threads: {message}")]
    Threads {
        /// Threads asked for.
        jobs: usize,
        /// Why.
        message: String,
    },
    /// A file could not be read.
    #[error("{path}: {source}", path = path.display())]
    Read {
        /// File.
        path: PathBuf,
        /// Cause.
        source: std::io::Error,
    },
    /// A `results.csv` is malformed.
    #[error("{path}:{line}: {reason}", path = path.display())]
    Results {
        /// File.
        path: PathBuf,
        /// 1-based line.
        line: usize,
        /// What is wrong.
        reason: String,
    },
    /// A `sweep.json` is malformed or does not belong with the others.
    #[error("{path}: {reason}", path = path.display())]
    Meta {
        /// File.
        path: PathBuf,
        /// What is wrong.
        reason: String,
    },
    /// The shards given do not make one sweep.
    #[error("{0}")]
    Shards(String),
    /// The output folder holds the journal of an interrupted sweep.
    #[error(
        "{dir} holds an interrupted sweep ({done} of {total} runs finished): resume it, or remove {dir}/{rows} \
         to start over",
        dir = dir.display(),
        rows = journal::ROWS
    )]
    Interrupted {
        /// The output folder.
        dir: PathBuf,
        /// Runs finished.
        done: u64,
        /// Runs in the sweep (or shard).
        total: u64,
    },
    /// Another sweep or merge is writing to the output folder now.
    #[error(
        "{dir} is in use by another safecell sweep, merge or falsify (it holds {dir}/{lock} locked): wait for that \
         one to finish, or give this one another output folder",
        dir = dir.display(),
        lock = journal::LOCK
    )]
    Busy {
        /// The output folder.
        dir: PathBuf,
    },
    /// Writing failed.
    #[error(transparent)]
    Output(#[from] OutputError),
    /// Plotting failed.
    #[error(transparent)]
    Plot(#[from] PlotError),
}

impl crate::error::Kind for SweepError {
    fn kind(&self) -> crate::error::ErrorKind {
        use crate::error::ErrorKind;
        match self {
            SweepError::Vary { .. }
            | SweepError::Shard { .. }
            | SweepError::NoRuns
            | SweepError::TooLarge(_)
            | SweepError::Interrupted { .. } => ErrorKind::Usage,
            SweepError::Scenario(e) => e.kind(),
            SweepError::Combination { source, .. } => source.kind(),
            SweepError::Read { .. } | SweepError::Results { .. } | SweepError::Meta { .. } | SweepError::Shards(_) => {
                ErrorKind::Input
            }
            SweepError::Threads { .. } | SweepError::Busy { .. } => ErrorKind::Environment,
            SweepError::Output(e) => e.kind(),
            SweepError::Plot(e) => e.kind(),
        }
    }

    fn remedy(&self) -> Option<crate::error::Remedy> {
        matches!(self, SweepError::Interrupted { .. }).then_some(crate::error::Remedy::ResumeSweep)
    }
}

/// Most runs in one sweep (all shards together).
pub const MAX_EPISODES: u64 = 100_000_000;

/// What to sweep.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepConfig {
    /// The scenario file.
    pub scenario: PathBuf,
    /// `--set KEY=VALUE` applied to every run (before the varied keys).
    pub overrides: Vec<String>,
    /// `--package-path NAME=DIR` for the robot's URDF.
    pub packages: Vec<(String, PathBuf)>,
    /// Runs per combination.
    pub runs: u64,
    /// Seed of the co-worker behaviours.
    pub seed: u64,
    /// Varied keys.
    pub vary: Vec<Vary>,
    /// Worker threads (0: one per core).
    pub jobs: usize,
    /// The part of the sweep to run here.
    pub shard: Shard,
}

/// A validated sweep, ready to run: one cell model per combination, which
/// every episode of the combination shares (an episode compiles only its
/// co-worker's random walk).
#[derive(Debug, Clone)]
pub struct SweepPlan {
    config: SweepConfig,
    combos: Vec<Vec<(String, String)>>,
    models: Vec<Arc<CellModel>>,
    meta: SweepMeta,
}

impl SweepPlan {
    /// Read the scenario and check every combination (scenario keys and
    /// the robot-dependent ones) before anything runs.
    pub fn new(config: SweepConfig) -> Result<Self, SweepError> {
        if config.runs == 0 {
            return Err(SweepError::NoRuns);
        }
        let path = &config.scenario;
        let text = std::fs::read_to_string(path)
            .map_err(|source| SweepError::Scenario(ScenarioError::Read { path: path.clone(), source }))?;
        let base = Scenario::from_str(&text, path, &config.overrides)?;
        let mut keys: Vec<&str> = Vec::new();
        for v in &config.vary {
            if keys.contains(&v.key.as_str()) {
                return Err(SweepError::Vary { arg: v.to_string(), reason: format!("{} is varied twice", v.key) });
            }
            keys.push(&v.key);
        }
        let count = config.vary.iter().try_fold(1u64, |n, v| n.checked_mul(v.values.len() as u64));
        let total = count.and_then(|c| c.checked_mul(config.runs)).filter(|t| *t <= MAX_EPISODES).ok_or_else(|| {
            SweepError::TooLarge(format!(
                "{} combinations x {} runs is more than {MAX_EPISODES} runs",
                config.vary.iter().map(|v| v.values.len().to_string()).collect::<Vec<_>>().join(" x "),
                config.runs
            ))
        })?;
        let combos = plan::combinations(&config.vary);
        let mut durations = Vec::with_capacity(combos.len());
        let mut random_motion = Vec::with_capacity(combos.len());
        let mut models = Vec::with_capacity(combos.len());
        let mut robot_fingerprint = String::new();
        for combo in &combos {
            let scenario = load(&text, &config, combo)?;
            let model = CellModel::headless(&scenario).map_err(|e| combination_error(combo, e))?;
            if robot_fingerprint.is_empty() {
                robot_fingerprint = signature::robot_signature(&model);
            }
            durations.push(scenario.steps as f64 * scenario.dt);
            random_motion.push(model.random_walk());
            models.push(Arc::new(model));
        }
        let shard = config.shard;
        let (n, i) = (u64::from(shard.count), u64::from(shard.index));
        let meta = SweepMeta {
            safecell_version: env!("CARGO_PKG_VERSION").to_string(),
            scenario_file: path.display().to_string(),
            scenario_name: base.name.clone(),
            scenario_fingerprint: plan::fingerprint(&text),
            set: config.overrides.clone(),
            runs: config.runs,
            seed: config.seed,
            vary: config.vary.clone(),
            durations_s: durations,
            random_motion,
            robot_fingerprint,
            shard_count: shard.count,
            shards: vec![shard.index],
            episodes_total: total,
            // Episodes e < total with e mod n = i.
            episodes: if i < total { (total - i).div_ceil(n) } else { 0 },
        };
        Ok(Self { config, combos, models, meta })
    }

    /// What loading the robot chose for the user and says so (e.g. a
    /// package found beside the URDF), one line each.
    pub fn robot_notes(&self) -> &[String] {
        self.models.first().map_or(&[], |m| m.robot().notes())
    }

    /// The metadata of this sweep (or shard).
    pub fn meta(&self) -> &SweepMeta {
        &self.meta
    }

    /// The episodes this shard runs, in order.
    pub fn episodes(&self) -> impl Iterator<Item = u64> + use<> {
        let shard = self.config.shard;
        (u64::from(shard.index)..self.meta.episodes_total).step_by(shard.count as usize)
    }

    /// Run this shard's episodes on `config.jobs` threads, calling
    /// `progress` after each (from any thread). Results are in episode
    /// order whatever the threads do.
    pub fn run(&self, progress: &(dyn Fn() + Sync)) -> Result<Vec<RunResult>, SweepError> {
        self.run_remaining(Vec::new(), &|_| {
            progress();
            Ok(())
        })
    }

    /// Run the episodes of this shard that `done` (results of an earlier,
    /// interrupted run: see [`journal`]) lacks, handing each result to
    /// `finished` as it comes (from any thread; an error stops the sweep).
    /// Returns every result of the shard, in episode order.
    pub fn run_remaining(
        &self,
        done: Vec<RunResult>,
        finished: &(dyn Fn(&RunResult) -> Result<(), SweepError> + Sync),
    ) -> Result<Vec<RunResult>, SweepError> {
        self.run_remaining_timed(done, &|r, _| finished(r))
    }

    /// [`SweepPlan::run_remaining`], telling `finished` each episode's
    /// simulation time too (s, its loop's wall time).
    pub fn run_remaining_timed(
        &self,
        done: Vec<RunResult>,
        finished: &(dyn Fn(&RunResult, f64) -> Result<(), SweepError> + Sync),
    ) -> Result<Vec<RunResult>, SweepError> {
        let jobs = if self.config.jobs == 0 {
            std::thread::available_parallelism().map_or(1, |n| n.get())
        } else {
            self.config.jobs
        };
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(jobs)
            .thread_name(|i| format!("sweep-{i}"))
            .build()
            .map_err(|e| SweepError::Threads { jobs, message: e.to_string() })?;
        let mut done = done;
        done.sort_by_key(|r| r.episode);
        let todo: Vec<u64> = self.episodes().filter(|e| done.binary_search_by_key(e, |r| r.episode).is_err()).collect();
        let fresh: Vec<RunResult> = pool.install(|| {
            todo.into_par_iter()
                .map(|e| {
                    let (r, wall) = self.episode(e);
                    finished(&r, wall)?;
                    Ok(r)
                })
                .collect::<Result<_, SweepError>>()
        })?;
        done.extend(fresh);
        done.sort_by_key(|r| r.episode);
        Ok(done)
    }

    /// One episode: a pure function of the plan and `e`.
    pub fn run_episode(&self, e: u64) -> Result<RunResult, SweepError> {
        Ok(self.episode(e).0)
    }

    /// One episode and the wall time of its simulation loop (s).
    fn episode(&self, e: u64) -> (RunResult, f64) {
        let runs = self.config.runs;
        let (combination, run) = ((e / runs) as usize, e % runs);
        let combo = &self.combos[combination];
        let shared = &self.models[combination];
        let seed = shared.random_walk().then(|| run_seed(self.config.seed, run));
        let model = match seed {
            Some(seed) => Arc::new(shared.with_walk_seed(seed)),
            None => Arc::clone(shared),
        };
        let s = crate::runner::simulate_model(model);
        let result = RunResult {
            episode: e,
            combination,
            run,
            values: combo.iter().map(|(_, v)| v.clone()).collect(),
            seed,
            min_distance_m: s.min_distance_m,
            collision_steps: s.collision_steps,
            time_below_sp_s: s.time_below_sp_s,
            worst_ssm_margin_m: s.worst_ssm_margin_m,
            cycles_completed: s.cycles_completed,
            avoidance_time_s: s.avoidance_time_s,
            protective_stop_time_s: s.protective_stop_time_s,
            min_distance_link: s.min_distance_link,
            min_distance_part: s.min_distance_part,
        };
        (result, s.wall_time_s)
    }

    /// Write `rows` (this plan's episodes) into `dir`.
    pub fn write(&self, dir: &Path, rows: &[RunResult]) -> Result<Written, SweepError> {
        write_outputs(dir, &self.meta, rows)
    }
}

fn load(text: &str, config: &SweepConfig, combo: &[(String, String)]) -> Result<Scenario, SweepError> {
    let mut overrides = config.overrides.clone();
    overrides.extend(combo.iter().map(|(k, v)| format!("{k}={v}")));
    let mut scenario = Scenario::from_str(text, &config.scenario, &overrides)
        .map_err(|e| combination_error(combo, SimError::Scenario(e)))?;
    for (name, dir) in &config.packages {
        scenario.robot.source.packages.insert(name.clone(), dir.clone());
    }
    Ok(scenario)
}

fn combination_error(combo: &[(String, String)], e: SimError) -> SweepError {
    if combo.is_empty() {
        return match e {
            SimError::Scenario(s) => SweepError::Scenario(s),
            other => SweepError::Combination { values: "(none varied)".into(), source: Box::new(other) },
        };
    }
    let values = combo.iter().map(|(k, v)| format!("{k}={v}")).collect::<Vec<_>>().join(", ");
    // The varied values reach the scenario as overrides: say which option
    // they came from.
    let keys: Vec<&str> = combo.iter().map(|(k, _)| k.as_str()).collect();
    let e = match e {
        SimError::Scenario(s) => SimError::Scenario(s.set_by(&keys, "--vary")),
        other => other,
    };
    SweepError::Combination { values, source: Box::new(e) }
}

/// The files a sweep or merge wrote.
#[derive(Debug, Clone, PartialEq)]
pub struct Written {
    /// `results.csv`.
    pub results: PathBuf,
    /// `summary.json`.
    pub summary: PathBuf,
    /// `sweep.json`.
    pub meta: PathBuf,
    /// Plots.
    pub plots: Vec<PathBuf>,
    /// `compare.md`, for a comparison of strategies.
    pub compare: Option<PathBuf>,
    /// The summary written.
    pub summary_data: SweepSummary,
}

/// The summary of `rows` under `meta`.
pub fn summarise(meta: &SweepMeta, rows: &[RunResult]) -> SweepSummary {
    let combos = plan::combinations(&meta.vary);
    results::summarise(&meta.scenario_name, &meta.durations_s, meta.runs, meta.seed, &meta.vary, &combos, rows)
}

fn write_outputs(dir: &Path, meta: &SweepMeta, rows: &[RunResult]) -> Result<Written, SweepError> {
    crate::output::create_dir(dir)?;
    let keys: Vec<String> = meta.vary.iter().map(|v| v.key.clone()).collect();
    let summary = summarise(meta, rows);
    let results = write_atomic(&dir.join("results.csv"), results::to_csv(&keys, rows).as_bytes())?;
    let summary_path = write_atomic(&dir.join("summary.json"), &pretty(&summary))?;
    let meta_path = write_atomic(&dir.join("sweep.json"), &pretty(meta))?;
    let plots = figures::write_all(&summary, rows, &dir.join("plots"))?;
    Ok(Written { results, summary: summary_path, meta: meta_path, plots, compare: None, summary_data: summary })
}

/// The summary as a Markdown table, one row per combination.
pub fn table_markdown(summary: &SweepSummary) -> String {
    let keys: Vec<&str> = summary.vary.iter().map(|v| v.key.as_str()).collect();
    let mut head: Vec<String> = keys.iter().map(|k| format!("`{k}`")).collect();
    head.extend(
        [
            "runs",
            "collision rate (95 % CI)",
            "SSM violation rate (95 % CI)",
            "min distance p5 / p50 (m)",
            "worst SSM margin (m)",
            "time below S_p, mean (s)",
            "protective stop, mean (s)",
            "cycles / min",
        ]
        .map(String::from),
    );
    // Percent, with two decimals below 1 % (a 0-in-1000 interval ends at 0.38 %).
    let p = |x: f64| if x < 0.01 { format!("{:.2}", x * 100.0) } else { format!("{:.1}", x * 100.0) };
    let pct = |r: &Rate| format!("{} % ({}–{} %)", p(r.rate), p(r.ci95[0]), p(r.ci95[1]));
    let mut out = format!("| {} |\n|{}\n", head.join(" | "), "---|".repeat(head.len()));
    for c in &summary.combinations {
        let mut cells: Vec<String> = c
            .values
            .values()
            .map(|v| match v {
                serde_json::Value::String(s) => s.clone(),
                other => other.to_string(),
            })
            .collect();
        cells.push(c.runs.to_string());
        match &c.outcome {
            Some(o) => cells.extend([
                pct(&o.collision),
                pct(&o.ssm_violation),
                format!("{:.3} / {:.3}", o.min_distance_m.p5, o.min_distance_m.p50),
                format!("{:.3}", o.worst_ssm_margin_m.min),
                format!("{:.2}", o.time_below_sp_s.mean),
                format!("{:.2}", o.protective_stop_time_s.mean),
                format!("{:.2}", o.cycles_per_minute),
            ]),
            // A shard may hold no run of a combination: no figures to show.
            None => cells.resize(head.len(), "—".into()),
        }
        out.push_str(&format!("| {} |\n", cells.join(" | ")));
    }
    out
}

/// Pretty JSON with a trailing newline (the types here always serialise).
fn pretty<T: Serialize>(v: &T) -> Vec<u8> {
    let mut out = serde_json::to_vec_pretty(v).unwrap_or_default();
    out.push(b'\n');
    out
}
