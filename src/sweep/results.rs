//! One row per run (`results.csv`) and the figures per combination
//! (`summary.json`), computed from the rows alone so that merged shards
//! give the same summary as one unsharded sweep.
//!
//! Rates are fractions of runs (0–1) with Wilson score 95 % intervals;
//! percentiles interpolate linearly between order statistics (type 7 of
//! Hyndman & Fan, numpy's default).

use std::path::Path;

use serde::{Deserialize, Serialize};

use super::SweepError;
use super::plan::Vary;

/// The outcome of one run.
#[derive(Debug, Clone, PartialEq)]
pub struct RunResult {
    /// Episode index e (see [`super::plan`]).
    pub episode: u64,
    /// Combination index.
    pub combination: usize,
    /// Run index within the combination.
    pub run: u64,
    /// The varied keys' values, in `--vary` order.
    pub values: Vec<String>,
    /// The co-worker's seed (`None` when its motion is not random).
    pub seed: Option<u64>,
    /// Smallest signed robot–co-worker distance (m).
    pub min_distance_m: f64,
    /// Steps with d_min ≤ 0.
    pub collision_steps: u64,
    /// Time with d_min < S_p (s).
    pub time_below_sp_s: f64,
    /// Smallest d_min − S_p (m).
    pub worst_ssm_margin_m: f64,
    /// Objects placed.
    pub cycles_completed: u32,
    /// Time with repulsion active (s).
    pub avoidance_time_s: f64,
    /// Time in a protective stop (s).
    pub protective_stop_time_s: f64,
    /// Robot link at the minimum distance.
    pub min_distance_link: String,
    /// Body part at the minimum distance.
    pub min_distance_part: String,
}

impl RunResult {
    /// Whether the run had contact.
    pub fn collided(&self) -> bool {
        self.collision_steps > 0
    }

    /// Whether the run violated the protective separation distance.
    pub fn violated_ssm(&self) -> bool {
        self.time_below_sp_s > 0.0
    }
}

const METRICS: [&str; 10] = [
    "seed",
    "min_distance_m",
    "collision_steps",
    "time_below_sp_s",
    "worst_ssm_margin_m",
    "cycles_completed",
    "avoidance_time_s",
    "protective_stop_time_s",
    "min_distance_link",
    "min_distance_part",
];

/// The header of `results.csv` for the varied `keys`.
pub fn header(keys: &[String]) -> String {
    let mut h = vec!["episode".to_string(), "combination".into(), "run".into()];
    h.extend(keys.iter().cloned());
    h.extend(METRICS.iter().map(|s| s.to_string()));
    h.join(",")
}

/// `results.csv` text: the header and one row per result, in the order
/// given. Floats in their shortest exact form (they read back bit for bit).
pub fn to_csv(keys: &[String], rows: &[RunResult]) -> String {
    let mut out = header(keys);
    out.push('\n');
    for r in rows {
        out.push_str(&row_line(r));
    }
    out
}

/// One row of `results.csv`, with its line break. Numbers are written in
/// their shortest round-trip form, so reading a row back gives the same
/// bits.
pub fn row_line(r: &RunResult) -> String {
    let mut f = ryu::Buffer::new();
    let mut cells: Vec<String> = vec![r.episode.to_string(), r.combination.to_string(), r.run.to_string()];
    cells.extend(r.values.iter().cloned());
    cells.push(r.seed.map(|s| s.to_string()).unwrap_or_default());
    cells.push(f.format(r.min_distance_m).to_string());
    cells.push(r.collision_steps.to_string());
    cells.push(f.format(r.time_below_sp_s).to_string());
    cells.push(f.format(r.worst_ssm_margin_m).to_string());
    cells.push(r.cycles_completed.to_string());
    cells.push(f.format(r.avoidance_time_s).to_string());
    cells.push(f.format(r.protective_stop_time_s).to_string());
    cells.push(label(&r.min_distance_link));
    cells.push(label(&r.min_distance_part));
    let mut line = cells.join(",");
    line.push('\n');
    line
}

/// A name as a CSV cell: commas, quotes and line breaks (possible in URDF
/// link names) become `_`, so the file needs no quoting.
fn label(name: &str) -> String {
    name.chars().map(|c| if matches!(c, ',' | '"' | '\n' | '\r') { '_' } else { c }).collect()
}

/// Read a `results.csv` written for the varied `keys`.
pub fn read_csv(path: &Path, keys: &[String]) -> Result<Vec<RunResult>, SweepError> {
    let text = std::fs::read_to_string(path).map_err(|source| SweepError::Read { path: path.into(), source })?;
    parse_csv(&text, path, keys)
}

/// Parse the text of a `results.csv` (read from `path`, for messages).
pub fn parse_csv(text: &str, path: &Path, keys: &[String]) -> Result<Vec<RunResult>, SweepError> {
    let bad = |line: usize, reason: String| SweepError::Results { path: path.into(), line, reason };
    let mut lines = text.lines();
    let expected = header(keys);
    match lines.next() {
        Some(h) if h == expected => {}
        Some(h) => return Err(bad(1, format!("header \"{h}\" is not \"{expected}\""))),
        None => return Err(bad(1, "the file is empty".into())),
    }
    let width = 3 + keys.len() + METRICS.len();
    let mut rows = Vec::new();
    for (i, line) in lines.enumerate() {
        let n = i + 2;
        let cells: Vec<&str> = line.split(',').collect();
        if cells.len() != width {
            return Err(bad(n, format!("has {} fields, expected {width}", cells.len())));
        }
        let num = |k: usize, what: &str| -> Result<f64, SweepError> {
            cells[k].parse::<f64>().map_err(|_| bad(n, format!("{what} \"{}\" is not a number", cells[k])))
        };
        let int = |k: usize, what: &str| -> Result<u64, SweepError> {
            cells[k].parse::<u64>().map_err(|_| bad(n, format!("{what} \"{}\" is not a whole number", cells[k])))
        };
        let m = 3 + keys.len();
        rows.push(RunResult {
            episode: int(0, "episode")?,
            combination: int(1, "combination")? as usize,
            run: int(2, "run")?,
            values: cells[3..m].iter().map(|s| s.to_string()).collect(),
            seed: if cells[m].is_empty() { None } else { Some(int(m, "seed")?) },
            min_distance_m: num(m + 1, "min_distance_m")?,
            collision_steps: int(m + 2, "collision_steps")?,
            time_below_sp_s: num(m + 3, "time_below_sp_s")?,
            worst_ssm_margin_m: num(m + 4, "worst_ssm_margin_m")?,
            cycles_completed: u32::try_from(int(m + 5, "cycles_completed")?)
                .map_err(|_| bad(n, "cycles_completed is too large".into()))?,
            avoidance_time_s: num(m + 6, "avoidance_time_s")?,
            protective_stop_time_s: num(m + 7, "protective_stop_time_s")?,
            min_distance_link: cells[m + 8].to_string(),
            min_distance_part: cells[m + 9].to_string(),
        });
    }
    Ok(rows)
}

/// Order statistics of a sample.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Stats {
    /// Smallest.
    pub min: f64,
    /// 5th percentile.
    pub p5: f64,
    /// 25th percentile.
    pub p25: f64,
    /// Median.
    pub p50: f64,
    /// 75th percentile.
    pub p75: f64,
    /// 95th percentile.
    pub p95: f64,
    /// Largest.
    pub max: f64,
    /// Mean.
    pub mean: f64,
}

impl Stats {
    /// The statistics of `values`; `None` for an empty sample.
    pub fn of(values: &[f64]) -> Option<Self> {
        let mut v: Vec<f64> = values.to_vec();
        v.sort_by(f64::total_cmp);
        let (&min, &max) = (v.first()?, v.last()?);
        Some(Stats {
            min,
            p5: percentile(&v, 0.05),
            p25: percentile(&v, 0.25),
            p50: percentile(&v, 0.5),
            p75: percentile(&v, 0.75),
            p95: percentile(&v, 0.95),
            max,
            mean: v.iter().sum::<f64>() / v.len() as f64,
        })
    }
}

/// The `p` quantile of sorted, non-empty `v` (linear interpolation).
pub fn percentile(v: &[f64], p: f64) -> f64 {
    let h = (v.len() - 1) as f64 * p;
    let lo = h.floor() as usize;
    let hi = (lo + 1).min(v.len() - 1);
    v[lo] + (h - lo as f64) * (v[hi] - v[lo])
}

/// A proportion with its Wilson score 95 % interval.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Rate {
    /// Runs where it happened.
    pub count: u64,
    /// count / runs.
    pub rate: f64,
    /// Wilson score 95 % interval of the rate.
    pub ci95: [f64; 2],
}

impl Rate {
    /// `count` of `runs`; `None` when there are no runs.
    pub fn of(count: u64, runs: u64) -> Option<Self> {
        if runs == 0 {
            return None;
        }
        let n = runs as f64;
        let p = count as f64 / n;
        let z = 1.959_963_984_540_054_f64;
        let z2 = z * z;
        let denom = 1.0 + z2 / n;
        let centre = (p + z2 / (2.0 * n)) / denom;
        let half = z * (p * (1.0 - p) / n + z2 / (4.0 * n * n)).sqrt() / denom;
        let lo = if count == 0 { 0.0 } else { (centre - half).max(0.0) };
        let hi = if count == runs { 1.0 } else { (centre + half).min(1.0) };
        Some(Rate { count, rate: p, ci95: [lo, hi] })
    }
}

/// One combination of a sweep.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CombinationSummary {
    /// Combination index.
    pub combination: usize,
    /// The varied keys and their values here.
    pub values: serde_json::Map<String, serde_json::Value>,
    /// Runs.
    pub runs: u64,
    /// Simulated time of each run (s).
    pub duration_s: f64,
    /// What its runs came to, beside the fields above in the JSON; `None`
    /// (none of these keys in the JSON) when the summary holds no run of
    /// the combination, as a shard may not.
    #[serde(flatten)]
    pub outcome: Option<Outcome>,
}

/// The figures of a combination's runs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Outcome {
    /// Smallest distance of each run (m).
    pub min_distance_m: Stats,
    /// Runs with contact (d_min ≤ 0 at any step).
    pub collision: Rate,
    /// Runs with d_min < S_p at any step.
    pub ssm_violation: Rate,
    /// Time below S_p per run (s).
    pub time_below_sp_s: Stats,
    /// Worst SSM margin per run (m).
    pub worst_ssm_margin_m: Stats,
    /// Throughput: objects placed per minute of simulated time, mean over
    /// runs.
    pub cycles_per_minute: f64,
    /// Objects placed per run.
    pub cycles_completed: Stats,
    /// Time with repulsion active per run (s).
    pub avoidance_time_s: Stats,
    /// Time in a protective stop per run (s).
    pub protective_stop_time_s: Stats,
}

/// `summary.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SweepSummary {
    /// Scenario name.
    pub scenario: String,
    /// Runs per combination.
    pub runs: u64,
    /// The sweep's seed.
    pub seed: u64,
    /// The varied keys.
    pub vary: Vec<Vary>,
    /// Runs in this summary.
    pub episodes: u64,
    /// Per combination, in combination order.
    pub combinations: Vec<CombinationSummary>,
}

/// Summarise `rows` (any order: they are taken in episode order) per
/// combination.
pub fn summarise(
    scenario: &str,
    durations_s: &[f64],
    runs: u64,
    seed: u64,
    vary: &[Vary],
    combos: &[Vec<(String, String)>],
    rows: &[RunResult],
) -> SweepSummary {
    // Means depend on the order of summation: use episode order always.
    let mut sorted: Vec<&RunResult> = rows.iter().collect();
    sorted.sort_by_key(|r| r.episode);
    let combinations = combos
        .iter()
        .enumerate()
        .map(|(c, values)| {
            let mine: Vec<&RunResult> = sorted.iter().copied().filter(|r| r.combination == c).collect();
            let col = |f: &dyn Fn(&RunResult) -> f64| -> Vec<f64> { mine.iter().map(|r| f(r)).collect() };
            let n = mine.len() as u64;
            let duration_s = durations_s.get(c).copied().unwrap_or(0.0);
            let minutes = duration_s / 60.0;
            let outcome = || -> Option<Outcome> {
                let cycles = Stats::of(&col(&|r| f64::from(r.cycles_completed)))?;
                Some(Outcome {
                    min_distance_m: Stats::of(&col(&|r| r.min_distance_m))?,
                    collision: Rate::of(mine.iter().filter(|r| r.collided()).count() as u64, n)?,
                    ssm_violation: Rate::of(mine.iter().filter(|r| r.violated_ssm()).count() as u64, n)?,
                    time_below_sp_s: Stats::of(&col(&|r| r.time_below_sp_s))?,
                    worst_ssm_margin_m: Stats::of(&col(&|r| r.worst_ssm_margin_m))?,
                    cycles_per_minute: if minutes > 0.0 { cycles.mean / minutes } else { 0.0 },
                    cycles_completed: cycles,
                    avoidance_time_s: Stats::of(&col(&|r| r.avoidance_time_s))?,
                    protective_stop_time_s: Stats::of(&col(&|r| r.protective_stop_time_s))?,
                })
            };
            CombinationSummary {
                combination: c,
                values: values.iter().map(|(k, v)| (k.clone(), json_value(v))).collect(),
                runs: n,
                duration_s,
                outcome: outcome(),
            }
        })
        .collect();
    SweepSummary {
        scenario: scenario.to_string(),
        runs,
        seed,
        vary: vary.to_vec(),
        episodes: rows.len() as u64,
        combinations,
    }
}

/// A varied value as JSON: a number when it reads as one, else a string.
fn json_value(v: &str) -> serde_json::Value {
    match v.parse::<f64>() {
        Ok(x) if x.is_finite() => serde_json::Number::from_f64(x).map_or(v.into(), serde_json::Value::Number),
        _ => serde_json::Value::String(v.to_string()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn percentiles_interpolate() {
        let v = [1.0, 2.0, 3.0, 4.0, 5.0];
        assert_eq!(percentile(&v, 0.5), 3.0);
        assert_eq!(percentile(&v, 0.25), 2.0);
        assert!((percentile(&v, 0.05) - 1.2).abs() < 1e-12);
        let s = Stats::of(&[5.0, 1.0, 3.0]).unwrap();
        assert_eq!((s.min, s.p50, s.max, s.mean), (1.0, 3.0, 5.0, 3.0));
        assert_eq!(Stats::of(&[]), None);
    }

    #[test]
    fn wilson_intervals() {
        assert_eq!(Rate::of(0, 0), None);
        let r = Rate::of(0, 1000).unwrap();
        assert_eq!(r.rate, 0.0);
        assert_eq!(r.ci95[0], 0.0);
        // The "rule of three" neighbourhood: about 3.8/1000.
        assert!((r.ci95[1] - 0.003_83).abs() < 1e-4, "{r:?}");
        let r = Rate::of(50, 100).unwrap();
        assert!((r.ci95[0] - 0.4038).abs() < 1e-3 && (r.ci95[1] - 0.5962).abs() < 1e-3, "{r:?}");
    }
}
