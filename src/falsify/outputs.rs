//! A search end to end, under its folder's lock: the journal (resumed or
//! new), the search, and its files:
//!
//! | file | content |
//! |---|---|
//! | `falsify.json` | what was searched, the worst case (its behaviour, figures and parameters) and every evaluation in order |
//! | `worst.toml` | a self-contained scenario whose co-worker walks the worst case (`human.motion = "waypoints"`): `safecell run worst.toml` replays it |
//! | `worst/` | that replay, run here: `trace.csv`, `summary.json`, `plots/` (the top view; d_min against S_p) |
//! | `convergence.png`, `.svg` | the best robustness so far against evaluations, and every evaluation |
//!
//! The replay is checked: its robustness must equal the search's to the
//! bit, or the search fails ([`FalsifyError::Replay`]).

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Instant;

use plotters::coord::Shift;
use plotters::prelude::*;
use serde::{Deserialize, Serialize};

use super::journal::{Journal, key};
use super::search::{self, Hooks, Point};
use super::{Evaluation, FalsifyError, FalsifyMeta, FalsifyPlan, Figures, Objective};
use crate::output::atomic::write_atomic;
use crate::plots::style::{COLORS, GREY_, e, legend, legend_line, range, tick_formatter, title_font};
use crate::plots::{DrawResult, Figure, PlotError};
use crate::runner::{RunOptions, run_to_dir};
use crate::scenario::Scenario;
use crate::scenario::replay::{WaypointWalk, with_waypoints};

/// One waypoint of the worst behaviour.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct WaypointJson {
    /// Position (m, world XY).
    pub at: [f64; 2],
    /// Cruise speed of the leg towards it (m/s).
    pub speed: f64,
    /// Pause after arriving (s).
    pub pause: f64,
}

/// The worst case found.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Best {
    /// Its evaluation's index.
    pub eval: u64,
    /// Its figures.
    #[serde(flatten)]
    pub figures: Figures,
    /// Whether d_min fell below S_p.
    pub ssm_violated: bool,
    /// Whether robot and co-worker touched (d_min ≤ 0).
    pub collided: bool,
    /// Start (m).
    pub start: [f64; 2],
    /// Standing time before the walk (s).
    pub start_delay: f64,
    /// The loop of waypoints, walked until the end of the run.
    pub waypoints: Vec<WaypointJson>,
    /// Its point in the space (every dimension, in order).
    pub params: Vec<f64>,
}

/// `falsify.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FalsifyReport {
    /// What was searched.
    pub meta: FalsifyMeta,
    /// The worst case.
    pub best: Best,
    /// Every evaluation, in order.
    pub history: Vec<Evaluation>,
}

impl FalsifyReport {
    /// The best robustness after each evaluation.
    pub fn best_so_far(&self) -> Vec<f64> {
        let mut best = f64::INFINITY;
        self.history
            .iter()
            .map(|h| {
                best = best.min(h.figures.robustness);
                best
            })
            .collect()
    }
}

/// What a search did.
#[derive(Debug, Clone)]
pub struct Falsified {
    /// `falsify.json`'s content.
    pub report: FalsifyReport,
    /// `falsify.json`.
    pub json: PathBuf,
    /// `worst.toml`.
    pub worst_toml: PathBuf,
    /// The replay's folder.
    pub worst_dir: PathBuf,
    /// The figures written (PNG and SVG).
    pub plots: Vec<PathBuf>,
    /// Evaluations the journal held (not run again).
    pub resumed: u64,
    /// Evaluations run now.
    pub ran: u64,
    /// Wall time of the search (s).
    pub seconds: f64,
    /// Of which the episodes' simulation loops, summed over threads (s).
    pub simulation_s: f64,
}

impl FalsifyPlan {
    /// Run the search into `out`: every evaluation goes to the journal as
    /// it finishes, then the files are written, the worst case replayed and
    /// checked, and the journal removed. `started` is told how many
    /// evaluations the journal held (with `resume`), `finished` is called
    /// after each evaluation with its robustness (from any thread).
    pub fn execute(
        &self,
        out: &Path,
        resume: bool,
        started: &mut dyn FnMut(u64),
        finished: &(dyn Fn(f64) + Sync),
    ) -> Result<Falsified, FalsifyError> {
        let (journal, cache) = Journal::open(out, self.meta(), resume)?;
        let resumed = cache.len() as u64;
        started(resumed);
        let jobs = self.jobs();
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(jobs)
            .thread_name(|i| format!("falsify-{i}"))
            .build()
            .map_err(|e| FalsifyError::Threads { jobs, message: e.to_string() })?;
        let start = Instant::now();
        let known: Mutex<HashMap<Vec<u64>, Figures>> = Mutex::new(cache);
        let failed: Mutex<Option<FalsifyError>> = Mutex::new(None);
        let simulation = Mutex::new(0.0f64);
        let ran = AtomicU64::new(0);
        let evaluate = |u: &[f64]| -> f64 {
            let k = key(u);
            let before = lock(&known).get(&k).copied();
            let f = match before {
                Some(f) => f,
                None => {
                    let (f, wall) = self.evaluate(u);
                    if let Err(e) = journal.append(u, &f) {
                        failed.lock().unwrap_or_else(|p| p.into_inner()).get_or_insert(e);
                    }
                    *simulation.lock().unwrap_or_else(|p| p.into_inner()) += wall;
                    ran.fetch_add(1, Ordering::Relaxed);
                    lock(&known).insert(k, f);
                    f
                }
            };
            finished(f.robustness);
            f.robustness
        };
        let mut history: Vec<Evaluation> = Vec::with_capacity(self.meta().budget as usize);
        let mut points: Vec<Vec<f64>> = Vec::with_capacity(self.meta().budget as usize);
        let mut generation = |batch: &[Point]| -> Result<(), FalsifyError> {
            if let Some(e) = failed.lock().unwrap_or_else(|p| p.into_inner()).take() {
                return Err(e);
            }
            let known = lock(&known);
            for p in batch {
                let Some(figures) = known.get(&key(&p.u)).copied() else {
                    return Err(FalsifyError::Optimiser("a point was reported that was never evaluated".into()));
                };
                history.push(Evaluation {
                    eval: history.len() as u64,
                    generation: p.generation,
                    restart: p.restart,
                    figures,
                    params: self.space().values(&p.u),
                });
                points.push(p.u.clone());
            }
            Ok(())
        };
        let m = self.meta();
        search::run(
            m.method,
            self.space().dim(),
            m.budget,
            m.seed,
            &pool,
            Hooks { evaluate: &evaluate, generation: &mut generation },
        )?;
        if let Some(e) = failed.into_inner().unwrap_or_else(|p| p.into_inner()) {
            return Err(e);
        }
        let seconds = start.elapsed().as_secs_f64();
        let simulation_s = simulation.into_inner().unwrap_or_else(|p| p.into_inner());
        let Some(best_index) =
            (0..history.len()).min_by(|&a, &b| history[a].figures.robustness.total_cmp(&history[b].figures.robustness))
        else {
            return Err(FalsifyError::NoBudget);
        };
        let behaviour = self.space().decode(&points[best_index]);
        let h = &history[best_index];
        let best = Best {
            eval: h.eval,
            figures: h.figures,
            ssm_violated: h.figures.worst_ssm_margin_m < 0.0,
            collided: h.figures.collision_steps > 0,
            start: behaviour.start.to_array(),
            start_delay: behaviour.start_delay,
            waypoints: behaviour
                .points
                .iter()
                .map(|w| WaypointJson { at: w.at.to_array(), speed: w.speed, pause: w.pause })
                .collect(),
            params: h.params.clone(),
        };
        let report = FalsifyReport { meta: m.clone(), best, history };
        let (text, path, config) = self.source();
        let header = format!(
            "# The worst co-worker behaviour that `safecell falsify` found for {}:\n\
             # {} = {} m at evaluation {} of {} ({}, seed {}, {} waypoints).\n\
             # The rest of the cell is the scenario's, with its --set overrides.\n\
             # Replay it: safecell run {}\n",
            path.display(),
            m.objective.name(),
            report.best.figures.robustness,
            report.best.eval + 1,
            m.budget,
            m.method.name(),
            m.seed,
            m.waypoints,
            out.join("worst.toml").display()
        );
        let walk = WaypointWalk {
            start: behaviour.start,
            points: &behaviour.points,
            repeat: true,
            start_delay: behaviour.start_delay,
        };
        let toml = with_waypoints(text, path, &config.overrides, &config.packages, &walk, &header)?;
        let worst_toml = write_atomic(&out.join("worst.toml"), toml.as_bytes())?;
        let worst_dir = out.join("worst");
        replay(&worst_toml, &worst_dir, m.objective, report.best.figures.robustness)?;
        let json = write_atomic(&out.join("falsify.json"), &pretty(&report))?;
        let plots = write_convergence(&[(m.method.name(), &report)], out)?;
        journal.finish()?;
        Ok(Falsified {
            report,
            json,
            worst_toml,
            worst_dir,
            plots,
            resumed,
            ran: ran.into_inner(),
            seconds,
            simulation_s,
        })
    }
}

/// A mutex's guard, poisoned or not (the data is plain values).
fn lock<T>(m: &Mutex<T>) -> std::sync::MutexGuard<'_, T> {
    m.lock().unwrap_or_else(|p| p.into_inner())
}

/// Run `scenario` into `dir` with its plots, and check that its robustness
/// is `expected` to the bit.
fn replay(scenario: &Path, dir: &Path, objective: Objective, expected: f64) -> Result<(), FalsifyError> {
    let s = Scenario::load(scenario, &[])?;
    let options = RunOptions { render: None, plots: true, depth_images: false };
    let outcome = run_to_dir(&s, dir, options, &mut |_| {}, &mut |_| {}).map_err(|e| FalsifyError::Run(Box::new(e)))?;
    let got = objective.of(&outcome.summary);
    if got.to_bits() != expected.to_bits() {
        return Err(FalsifyError::Replay { path: scenario.to_path_buf(), objective: objective.name(), expected, got });
    }
    Ok(())
}

/// Pretty JSON with a trailing newline (the types here always serialise).
fn pretty<T: Serialize>(v: &T) -> Vec<u8> {
    let mut out = serde_json::to_vec_pretty(v).unwrap_or_default();
    out.push(b'\n');
    out
}

/// Draw `DIR/convergence.png` and `.svg`: for each (method, report), the
/// best robustness so far against evaluations, and every evaluation as a
/// dot.
pub fn write_convergence(runs: &[(&str, &FalsifyReport)], dir: &Path) -> Result<Vec<PathBuf>, PlotError> {
    crate::plots::save(&Convergence { runs }, dir)
}

struct Convergence<'a> {
    runs: &'a [(&'a str, &'a FalsifyReport)],
}

impl Figure for Convergence<'_> {
    fn name(&self) -> &'static str {
        "convergence"
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult {
        e(root.fill(&WHITE))?;
        let Some((_, first)) = self.runs.first() else { return Ok(()) };
        let objective = first.meta.objective;
        let n = self.runs.iter().map(|(_, r)| r.history.len()).max().unwrap_or(1).max(2);
        let values = self.runs.iter().flat_map(|(_, r)| r.history.iter().map(|h| h.figures.robustness));
        let (lo, hi) = range(values.chain(std::iter::once(0.0)));
        let pad = (hi - lo).max(1e-3) * 0.05;
        let (lo, hi) = (lo - pad, hi + (hi - lo).max(1e-3) * 0.3);
        let title = format!("{}: worst {} found", first.meta.scenario_name, objective.name());
        let mut chart = e(ChartBuilder::on(root)
            .caption(title, title_font())
            .margin(18)
            .x_label_area_size(48)
            .y_label_area_size(80)
            .build_cartesian_2d(0f64..n as f64, lo..hi))?;
        let what = match objective {
            Objective::SsmMargin => "d_min − S_p (m)",
            Objective::DMin => "d_min, floored at 0 (m)",
            Objective::CollisionDepth => "signed d_min (m)",
        };
        e(chart
            .configure_mesh()
            .x_desc("evaluations (episodes)")
            .y_desc(what)
            .x_label_formatter(&tick_formatter(0.0, n as f64))
            .y_label_formatter(&tick_formatter(lo, hi))
            .label_style(("sans-serif", 17))
            .axis_desc_style(("sans-serif", 19))
            .light_line_style(RGBColor(235, 235, 235))
            .bold_line_style(RGBColor(205, 205, 205))
            .draw())?;
        let zero = match objective {
            Objective::SsmMargin => "0: S_p violated below",
            Objective::DMin | Objective::CollisionDepth => "0: contact",
        };
        e(chart.draw_series(DashedLineSeries::new([(0.0, 0.0), (n as f64, 0.0)], 8, 6, GREY_.stroke_width(2))))?
            .label(zero)
            .legend(|(x, y)| PathElement::new([(x, y), (x + 24, y)], GREY_.stroke_width(2)));
        for (i, (name, report)) in self.runs.iter().enumerate() {
            let color = COLORS[i % COLORS.len()];
            e(chart.draw_series(
                report
                    .history
                    .iter()
                    .enumerate()
                    .map(|(k, h)| Circle::new(((k + 1) as f64, h.figures.robustness), 2, color.mix(0.35).filled())),
            ))?;
            let best = report.best_so_far();
            let line: Vec<(f64, f64)> = best.iter().enumerate().map(|(k, v)| ((k + 1) as f64, *v)).collect();
            let last = best.last().copied().unwrap_or(f64::NAN);
            e(chart.draw_series(LineSeries::new(line, color.stroke_width(3))))?
                .label(format!("{name}: best {last:.3} m"))
                .legend(legend_line(color));
        }
        legend(&mut chart)
    }
}
