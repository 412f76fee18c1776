//! `safecell paper`: run the paper's three tests (frames, video, plots) and
//! write `report.md` and a self-contained `report.html` that hold safecell's
//! results beside the paper's.
//!
//! * [`checks`]: measurements and the rows against the paper.
//! * [`doc`]: the document model, written as Markdown and HTML.
//! * [`figures`]: the state-machine figure (Fig. 7) and contact sheets (Fig. 8).

pub mod checks;
pub mod doc;
pub mod figures;
mod sensed;

use std::path::{Path, PathBuf};
use std::time::Instant;

pub use checks::{
    RIPPLE_LIMIT, RIPPLE_WINDOW_S, Reaction, Ripple, Row, TestResult, joint_excursion, reaction, rows, velocity_ripple,
};
use doc::Block;

use crate::control::TaskState;
use crate::output::OutputError;
use crate::output::atomic::write_atomic;
use crate::output::columns as col;
use crate::plots::{MissingColumn, PlotError, TraceTable, save};
use crate::recording::RecordingOptions;
use crate::runner::{self, RunError, RunOptions, RunOutcome};
use crate::scenario::{Scenario, ScenarioError, TaskSpec};

/// Why the report could not be made.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ReportError {
    /// A test scenario is invalid.
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    /// A run failed.
    #[error(transparent)]
    Run(#[from] RunError),
    /// A figure failed.
    #[error(transparent)]
    Plot(#[from] crate::plots::PlotError),
    /// Writing failed.
    #[error(transparent)]
    Output(#[from] OutputError),
    /// Rendering a contact sheet's frames failed.
    #[error(transparent)]
    Frames(#[from] crate::recording::RenderFrameError),
}

impl crate::error::Kind for ReportError {
    fn kind(&self) -> crate::error::ErrorKind {
        match self {
            ReportError::Scenario(e) => e.kind(),
            ReportError::Run(e) => e.kind(),
            ReportError::Plot(e) => e.kind(),
            ReportError::Output(e) => e.kind(),
            ReportError::Frames(e) => e.kind(),
        }
    }

    fn remedy(&self) -> Option<crate::error::Remedy> {
        match self {
            ReportError::Run(e) => e.remedy(),
            _ => None,
        }
    }
}

/// report.html embeds the videos when together they are at most this
/// large (bytes); otherwise it plays them from their files beside it.
pub const EMBED_VIDEOS_BYTES: u64 = 20_000_000;

/// The paper's tests.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TestDef {
    /// Folder and key, e.g. `test1`.
    pub key: &'static str,
    /// Title in the report.
    pub title: &'static str,
    /// The scenario as shipped (used when `scenarios/KEY.toml` is absent).
    pub embedded: &'static str,
    /// Duration for `--quick` (s).
    pub quick_duration: f64,
}

/// Tests 1–3.
pub const TESTS: [TestDef; 3] = [
    TestDef {
        key: "test1",
        title: "Test 1 — frontal approach along X, d0 = 1.0 m",
        embedded: include_str!("../../scenarios/test1.toml"),
        quick_duration: 12.0,
    },
    TestDef {
        key: "test2",
        title: "Test 2 — side approach along Y, d0 = 0.75 m",
        embedded: include_str!("../../scenarios/test2.toml"),
        quick_duration: 20.0,
    },
    TestDef {
        key: "test3",
        title: "Test 3 — pick and place with a random co-worker, d0 = 1.0 m",
        embedded: include_str!("../../scenarios/test3.toml"),
        quick_duration: 20.0,
    },
];

/// How to make the report.
#[derive(Debug, Clone, PartialEq)]
pub struct PaperOptions {
    /// Output folder.
    pub out: PathBuf,
    /// Small images and short runs, for a smoke check.
    pub quick: bool,
    /// Where `test1.toml` … are read from; each must be there. `None`:
    /// from `scenarios/`, with the shipped copy of any file missing there
    /// (so that `paper` works from any folder).
    pub scenarios: Option<PathBuf>,
    /// Graphics backend, over the scenarios' `render.backend`.
    pub backend: Option<crate::scenario::BackendSpec>,
    /// Encode videos (`output.encoder`: built in unless a scenario asks
    /// for ffmpeg).
    pub video: bool,
    /// Also write every PNG frame (`TEST/frames/iso/`; over a gigabyte for
    /// the full report). Otherwise only the frames of the contact sheets
    /// are drawn, in a second simulation pass (`TEST/key_frames/`).
    pub keep_frames: bool,
    /// Every run's trace format, over the scenarios' `output.trace_format`
    /// (the sensed re-runs' too).
    pub trace_format: crate::scenario::TraceFormatSpec,
}

/// How far the report has got.
#[derive(Debug, Clone, PartialEq)]
pub struct PaperProgress {
    /// What is running.
    pub phase: String,
    /// Steps done over all tests.
    pub steps: u64,
    /// Steps of all tests.
    pub total_steps: u64,
    /// Frames rendered over all tests.
    pub frames: u64,
}

/// Beyond the paper: the ISO/TS 15066 speed and separation figures of each
/// test (informative; the paper has no such check).
fn ssm_blocks(scenarios: &[Scenario], outcomes: &[(RunOutcome, f64)]) -> Vec<Block> {
    let mut b = vec![Block::Heading(2, "Beyond the paper: ISO/TS 15066 speed and separation monitoring".into())];
    if let Some(s) = scenarios.first().map(|s| &s.safety) {
        b.push(Block::Para(format!(
            "Every step, the protective separation distance S_p = v_h (T_r + T_s) + v_r T_r + v_r T_s / 2 + C + Z_d + Z_r \
             is computed from the robot's joint speeds (T_s: every joint stopping at its deceleration) and the speed v_r \
             of P_r towards the co-worker, with v_h = {} m/s, T_r = {} s, C = {} m, Z_d = {} m, Z_r = {} m. The paper's \
             controller does not use it; it shows how far the paper's cell is from the standard's separation. \
             `safecell compare` measures it over many co-worker behaviours and strategies.",
            s.human_speed, s.reaction_time, s.intrusion, s.sensor_uncertainty, s.robot_uncertainty
        )));
    }
    let rows = TESTS
        .iter()
        .zip(outcomes)
        .map(|(def, (o, _))| {
            let s = &o.summary;
            vec![
                def.key.to_string(),
                format!("{:.3} m", s.min_distance_m),
                format!("{:.3} m at {:.1} s", s.worst_ssm_margin_m, s.worst_ssm_margin_time_s),
                format!("{:.2} s", s.time_below_sp_s),
            ]
        })
        .collect();
    b.push(Block::Table(
        ["test", "smallest d_min", "worst margin d_min − S_p", "time with d_min < S_p"].map(String::from).to_vec(),
        rows,
    ));
    b
}

/// The scenario of one test: `dir/KEY.toml`, or without `dir`
/// `scenarios/KEY.toml` where it exists and the shipped copy where not
/// (the `bool`).
pub fn load_test(def: &TestDef, dir: Option<&Path>, overrides: &[String]) -> Result<(Scenario, bool), ScenarioError> {
    let file = dir.unwrap_or(Path::new("scenarios")).join(format!("{}.toml", def.key));
    if dir.is_some() || file.is_file() {
        Ok((Scenario::load(&file, overrides)?, false))
    } else {
        let label = PathBuf::from(format!("scenarios/{}.toml (built in)", def.key));
        Ok((Scenario::from_str(def.embedded, &label, overrides)?, true))
    }
}

fn overrides(def: &TestDef, quick: bool) -> Vec<String> {
    let mut o: Vec<String> = vec!["render.cameras=[\"iso\"]".into()];
    if quick {
        o.extend([
            format!("sim.duration={}", def.quick_duration),
            "render.width=320".into(),
            "render.height=180".into(),
            "render.fps=8".into(),
        ]);
    } else {
        o.extend(["render.width=960".into(), "render.height=540".into(), "render.fps=20".into()]);
    }
    o
}

/// Times of interest in a trace: approach (d_min drops below d0 for the
/// pass that holds the closest point), closest point, retreat (d_min back
/// above d0 after the closest point).
fn key_moments(table: &TraceTable) -> Result<Vec<(f64, String)>, MissingColumn> {
    let (t, d, d0) = (table.require(col::T)?, table.require(col::D_MIN)?, table.require(col::D0)?);
    let mut out = Vec::new();
    let Some(imin) = (0..d.len()).min_by(|&a, &b| d[a].total_cmp(&d[b])) else { return Ok(out) };
    if d[imin] < d0[imin] {
        let i = (0..imin).rev().find(|&i| d[i] >= d0[i]).map_or(0, |i| i + 1);
        out.push((t[i], format!("approach: d_min reaches d0, t = {:.2} s", t[i])));
    }
    out.push((t[imin], format!("closest: d_min = {:.3} m, t = {:.2} s", d[imin], t[imin])));
    if let Some(i) = (imin..d.len()).find(|&i| d[i] > d0[i]) {
        out.push((t[i], format!("retreat: back outside d0, t = {:.2} s", t[i])));
    }
    Ok(out)
}

/// The first time each task state appears (Test 3).
fn state_moments(table: &TraceTable) -> Result<Vec<(f64, String)>, MissingColumn> {
    let (t, state) = (table.require(col::T)?, table.require_text(col::STATE)?);
    // Home lasts about one step; the first frame shows the robot there.
    let home = t.first().map(|&t0| (t0, format!("home pose: t = {t0:.2} s (Home lasts one step)")));
    use TaskState::*;
    Ok(home
        .into_iter()
        .chain([ToObject, Pick, ToGoal, Place, ToHome, Avoid].map(TaskState::name).iter().filter_map(|s| {
            // The middle of the state's first occurrence shows it best.
            let start = state.iter().position(|x| x == s)?;
            let end = (start..state.len()).find(|&i| state[i] != *s).unwrap_or(state.len());
            let i = (start + end) / 2;
            Some((t[i], format!("{}: t = {:.2} s", s.replace('_', " "), t[i])))
        }))
        .collect())
}

fn parameters(s: &Scenario) -> Vec<Vec<String>> {
    let c = &s.controller;
    let mut rows = vec![
        vec!["control step `sim.dt`".into(), format!("{} ms", s.dt * 1e3)],
        vec!["duration".into(), format!("{} s", s.duration)],
        vec!["robot".into(), s.robot.source.model.clone()],
        vec!["Kp, Ki".into(), format!("{:?} 1/s, {:?} 1/s²", c.kp.to_array(), c.ki.to_array())],
        vec!["orientation gain `kp_rot`".into(), format!("{} 1/s", c.kp_rot)],
        vec!["DLS damping λ".into(), format!("{} m", c.lambda)],
        vec!["k_rep, d0".into(), format!("{} m/s, {} m", c.k_rep, c.d0)],
        vec!["f_rep saturation".into(), format!("{} m/s", c.f_rep_max)],
        vec!["distance geometry".into(), format!("{:?}", s.geometry).to_lowercase()],
    ];
    let several = s.humans.len() > 1;
    for (i, h) in s.humans.iter().enumerate() {
        let who = if several { format!("co-worker {}", i + 1) } else { "co-worker".into() };
        rows.push(vec![who.clone(), format!("{}, {} m tall", h.motion.name(), h.height)]);
        if let Some(v) = h.motion.cruise_speed() {
            rows.push(vec![format!("{who} speed"), format!("{v} m/s")]);
        }
    }
    if let TaskSpec::PickAndPlace { layout, switch, .. } = &s.task {
        rows.push(vec!["tool speed".into(), format!("{} m/s", layout.tool_speed)]);
        rows.push(vec![
            "Avoid switch".into(),
            format!(
                "below {} m, back above {} m for {} s",
                switch.safety_distance,
                switch.safety_distance + switch.hysteresis,
                switch.clear_time
            ),
        ]);
    }
    rows
}

/// A run and its wall time (s).
type Timed = (RunOutcome, f64);

/// Make the report.
pub fn run_paper(
    opts: &PaperOptions,
    notes: &mut dyn FnMut(&str),
    progress: &mut dyn FnMut(&PaperProgress),
) -> Result<PaperReport, ReportError> {
    let start = Instant::now();
    let [test1, test2, test3] = TESTS.each_ref().map(|def| -> Result<Scenario, ReportError> {
        let (mut s, embedded) = load_test(def, opts.scenarios.as_deref(), &overrides(def, opts.quick))?;
        s.trace_format = opts.trace_format;
        if embedded {
            notes(&format!("{}: scenarios/{}.toml not found, using the built-in copy", def.key, def.key));
        }
        Ok(s)
    });
    let scenarios = [test1?, test2?, test3?];
    crate::output::create_dir(&opts.out)?;
    let total_steps: u64 = scenarios.iter().map(|s| s.steps).sum();
    let mut done_steps = 0;
    let mut frames = 0;
    let mut outcomes: Vec<(RunOutcome, f64)> = Vec::new();
    let mut adapter = String::from("(none)");
    let scenarios = &scenarios;
    // The re-runs through the depth cameras are headless and independent
    // of the rendered runs: they run on their own thread beside them, from
    // Test 1's first frame on (a renderer that fails does so before), and
    // fill the cores the renderers leave idle. Their results do not depend
    // on it.
    let (phase_tx, phases) = std::sync::mpsc::channel::<String>();
    let sensed = std::thread::scope(|scope| -> Result<sensed::Sensed, ReportError> {
        let mut beside: Option<std::thread::ScopedJoinHandle<'_, Result<sensed::Sensed, ReportError>>> = None;
        let mut sender = Some(phase_tx);
        // Start the re-runs' thread (once); without a thread, they run
        // after the rendered runs.
        let mut unthreaded = None;
        let mut start_sensed = || {
            let Some(tx) = sender.take() else { return };
            let spawned = std::thread::Builder::new().name("sensed-runs".into()).spawn_scoped(scope, move || {
                let run = || {
                    sensed::run(opts, scenarios, &mut |phase| {
                        let _ = tx.send(phase.to_string());
                    })
                };
                // On this thread alone: the renderer has the other cores,
                // and rayon's workers would spin between captures, idle
                // but busy, taking the renderer's time. (The captures are
                // the same with any number of threads.)
                match rayon::ThreadPoolBuilder::new().num_threads(1).use_current_thread().build() {
                    Ok(pool) => pool.install(run),
                    Err(_) => run(),
                }
            });
            match spawned {
                Ok(handle) => beside = Some(handle),
                Err(e) => unthreaded = Some(e),
            }
        };
        let mut sensed_phase = String::new();
        for (i, (def, scenario)) in TESTS.iter().zip(scenarios).enumerate() {
            // Without frames (no video, no PNGs), once Test 1 has run.
            if i == 1 {
                start_sensed();
            }
            let run_start = Instant::now();
            let options = RunOptions {
                render: (opts.video || opts.keep_frames).then(|| RecordingOptions {
                    frames: opts.keep_frames,
                    video: opts.video,
                    backend: crate::recording::spec::backend(opts.backend, scenario.render.backend),
                }),
                plots: true,
                depth_images: false,
            };
            let phase = format!("{} ({})", def.key, scenario.name);
            let outcome = runner::run_to_dir(
                scenario,
                &opts.out.join(def.key),
                options,
                &mut |n| {
                    if !n.starts_with("renderer: ") || adapter == "(none)" {
                        notes(n);
                    }
                    if let Some(a) = n.strip_prefix("renderer: ") {
                        adapter = a.to_string();
                    }
                },
                &mut |p| {
                    // Once Test 1 has drawn a frame: rendering works.
                    if p.frames > 0 {
                        start_sensed();
                    }
                    if let Some(latest) = phases.try_iter().last() {
                        sensed_phase = format!("; beside it {latest}");
                    }
                    progress(&PaperProgress {
                        phase: format!("{phase}{sensed_phase}"),
                        steps: done_steps + p.steps,
                        total_steps,
                        frames: frames + p.frames,
                    })
                },
            )?;
            done_steps += scenario.steps;
            frames += outcome.recording.as_ref().map_or(0, |r| r.frames);
            outcomes.push((outcome, run_start.elapsed().as_secs_f64()));
        }
        let mut report = |phase: String| {
            progress(&PaperProgress { phase, steps: total_steps, total_steps, frames });
        };
        if let Some(e) = unthreaded {
            notes(&format!("the sensed re-runs run after the rendered ones (no thread: {e})"));
        }
        match beside {
            Some(handle) => {
                // Until the thread ends (and drops its sender).
                let done = if opts.video || opts.keep_frames { "rendered; " } else { "" };
                for phase in phases.iter() {
                    report(format!("{done}{phase}"));
                }
                handle.join().unwrap_or_else(|panic| std::panic::resume_unwind(panic))
            }
            None => sensed::run(opts, scenarios, &mut |phase| report(phase.into())),
        }
    })?;
    progress(&PaperProgress { phase: "report".into(), steps: total_steps, total_steps, frames });
    let report_start = Instant::now();
    let mut results = Vec::new();
    let mut sheets = Vec::new();
    for ((def, scenario), (outcome, _)) in TESTS.iter().zip(scenarios).zip(&outcomes) {
        let table = TraceTable::read(&outcome.trace_path).map_err(ReportError::Plot)?;
        let trace_error = |e: MissingColumn| {
            ReportError::Plot(PlotError::Trace { path: outcome.trace_path.clone(), reason: e.to_string() })
        };
        let moments = if def.key == "test3" { state_moments(&table) } else { key_moments(&table) };
        let moments = moments.map_err(trace_error)?;
        // The frames the sheet shows (the video's frame nearest each
        // moment), drawn as `render-frame` draws them.
        let key_frames = opts.out.join(def.key).join("key_frames");
        let schedule = crate::recording::FrameSchedule::new(scenario.render.fps, scenario.dt);
        let last = schedule.frames_in(scenario.steps).saturating_sub(1);
        let mut wanted: Vec<(f64, PathBuf)> = Vec::new();
        let mut shots: Vec<figures::Shot> = Vec::new();
        for (t, caption) in &moments {
            let n = ((t * scenario.render.fps).round() as u64).min(last);
            let frame = key_frames.join(format!("{n:06}.png"));
            wanted.push((schedule.step_of(n) as f64 * scenario.dt, frame.clone()));
            shots.push(figures::Shot { frame, caption: caption.clone() });
        }
        let _ = std::fs::remove_dir_all(&key_frames);
        let backend = crate::recording::spec::backend(opts.backend, scenario.render.backend);
        crate::recording::render_frames_on(scenario, "iso", &wanted, backend)?;
        let sheet = opts.out.join(def.key).join("contact_sheet.png");
        let thumb = if opts.quick { 320 } else { 400 };
        let placed = figures::contact_sheet(&shots, 3, thumb, &sheet)?;
        sheets.push(placed > 0);
        results.push(TestResult::measure(outcome.summary.clone(), &table, opts.quick).map_err(trace_error)?);
    }
    let switch = match &scenarios[2].task {
        TaskSpec::PickAndPlace { switch, .. } | TaskSpec::Hold { switch, .. } => *switch,
    };
    save(
        &figures::StateMachine {
            safety: switch.safety_distance,
            hysteresis: switch.hysteresis,
            clear_time: switch.clear_time,
        },
        &opts.out,
    )?;
    let results: [TestResult; 3] = [results[0].clone(), results[1].clone(), results[2].clone()];
    let table = rows(&results);
    let beyond = sensed::blocks(&sensed, &table, &opts.out);
    let runs = (&outcomes[..], &sensed.outcomes[..]);
    let blocks = document(opts, scenarios, runs, (&table, beyond), &sheets, &adapter, report_start, start);
    let md = doc::markdown(&blocks);
    let md_path = opts.out.join("report.md");
    write_atomic(&md_path, md.as_bytes())?;
    let html = doc::html("safecell — Safeea & Neto reproduced", &blocks, &opts.out);
    let html_path = opts.out.join("report.html");
    write_atomic(&html_path, html.as_bytes())?;
    Ok(PaperReport { html: html_path, markdown: md_path, rows: table, sensed_rows: sensed.rows })
}

/// The comparison table as a document block.
pub fn table_block(table: &[Row]) -> Block {
    Block::Table(
        ["test", "quantity", "paper", "safecell", "tolerance", "result"].map(String::from).to_vec(),
        table
            .iter()
            .map(|r| {
                vec![
                    r.test.into(),
                    r.quantity.clone(),
                    r.paper.clone(),
                    r.safecell.clone(),
                    r.tolerance.clone(),
                    r.result().into(),
                ]
            })
            .collect(),
    )
}

/// What `safecell paper` wrote.
#[derive(Debug, Clone, PartialEq)]
pub struct PaperReport {
    /// `report.html`.
    pub html: PathBuf,
    /// `report.md`.
    pub markdown: PathBuf,
    /// The comparison table.
    pub rows: Vec<Row>,
    /// The same checks with the co-worker seen through `test3_sensed`'s
    /// cameras: findings, never counted by [`PaperReport::failed`].
    pub sensed_rows: Vec<Row>,
}

impl PaperReport {
    /// Whether any evaluated check failed.
    pub fn failed(&self) -> bool {
        self.rows.iter().any(|r| r.pass == Some(false))
    }
}

#[allow(clippy::too_many_arguments)]
fn document(
    opts: &PaperOptions,
    scenarios: &[Scenario],
    (outcomes, sensed): (&[Timed], &[Timed]),
    (table, beyond): (&[Row], Vec<Block>),
    sheets: &[bool],
    adapter: &str,
    report_start: Instant,
    start: Instant,
) -> Vec<Block> {
    let mut b = vec![Block::Heading(1, "safecell: Safeea & Neto, reproduced".into())];
    let passed = table.iter().filter(|r| r.pass == Some(true)).count();
    let failed = table.iter().filter(|r| r.pass == Some(false)).count();
    b.push(Block::Para(format!(
        "Safeea & Neto, \"Human-Robot Collision Avoidance for Industrial Robots: A V-REP Based Solution\", Tests 1–3 \
         re-run with safecell {}{}. {passed} of {} checks pass, {failed} fail.",
        env!("CARGO_PKG_VERSION"),
        if opts.quick { " in `--quick` mode (short runs, small frames: some checks are not evaluated)" } else { "" },
        table.len()
    )));
    b.push(Block::Heading(2, "Results against the paper".into()));
    b.push(table_block(table));
    let figs: [&[(&str, &str)]; 3] = [
        &[
            ("tcp_human_x", "Fig. 2: X of the TCP and of the co-worker, and their difference"),
            ("min_distance", "Fig. 3: minimum distance, d0 and the minimum"),
            ("tcp_velocity", "Fig. 4: TCP velocity, X component and speed"),
            ("states", "task state"),
        ],
        &[
            ("tcp_human_y", "Fig. 5: Y of the TCP and of the co-worker, and their difference"),
            ("min_distance", "minimum distance"),
            ("tcp_velocity", "TCP velocity"),
            ("joint_speeds", "joint speeds against their limits"),
        ],
        &[
            ("top_view", "Fig. 6: TCP and co-worker paths from above"),
            ("states", "task state over time"),
            ("min_distance", "minimum distance"),
            ("joint_speeds", "joint speeds against their limits"),
        ],
    ];
    // The page embeds the videos while they are small together, else they
    // play from beside it.
    let video_bytes: u64 = outcomes
        .iter()
        .filter_map(|(o, _)| o.recording.as_ref())
        .flat_map(|r| &r.videos)
        .filter_map(|v| std::fs::metadata(v).ok())
        .map(|m| m.len())
        .sum();
    let embed = video_bytes <= EMBED_VIDEOS_BYTES;
    if video_bytes > 0 {
        b.push(Block::Para(if embed {
            format!(
                "The videos ({:.1} MB together, under {} MB) are embedded in report.html; report.md links them.",
                video_bytes as f64 / 1e6,
                EMBED_VIDEOS_BYTES / 1_000_000
            )
        } else {
            format!(
                "The videos ({:.1} MB together, over {} MB) play from their files beside report.html \
                 (TEST/iso.mp4): keep them with the page.",
                video_bytes as f64 / 1e6,
                EMBED_VIDEOS_BYTES / 1_000_000
            )
        }));
    }
    for (i, ((def, scenario), (outcome, wall))) in TESTS.iter().zip(scenarios).zip(outcomes).enumerate() {
        b.push(Block::Heading(2, def.title.into()));
        b.push(Block::Para(format!("Scenario `{}`. {}", scenario.path.display(), scenario.description)));
        b.push(Block::Table(vec!["parameter".into(), "value".into()], parameters(scenario)));
        let imgs: Vec<(String, String)> = figs[i]
            .iter()
            .filter(|(name, _)| outcome.plots.iter().any(|p| p.file_stem().is_some_and(|s| s == *name)))
            .map(|(name, caption)| (format!("{}/plots/{name}.png", def.key), caption.to_string()))
            .collect();
        b.push(Block::Images(imgs));
        if sheets[i] {
            let caption = if def.key == "test3" {
                "Fig. 8: the cell in each state (first occurrence)"
            } else {
                "frames at the key moments: approach, closest point, retreat"
            };
            b.push(Block::Image(format!("{}/contact_sheet.png", def.key), caption.into()));
        }
        if let Some(r) = &outcome.recording {
            for v in &r.videos {
                if let Some(name) = v.file_name() {
                    let mb = std::fs::metadata(v).map_or(0.0, |m| m.len() as f64 / 1e6);
                    b.push(Block::Video(
                        format!("{}/{}", def.key, name.to_string_lossy()),
                        format!(
                            "{} from the {} camera: {} frames, {:.1} s, {mb:.1} MB",
                            def.key,
                            name.to_string_lossy().trim_end_matches(".mp4"),
                            r.frames,
                            r.frames as f64 / scenario.render.fps
                        ),
                        embed,
                    ));
                }
            }
        }
        let t = &outcome.timings;
        b.push(Block::Para(format!(
            "Run time {wall:.1} s: simulation {:.1} s, rendering and encoding {:.1} s, plots {:.1} s.",
            t.simulate_s, t.render_s, t.plots_s
        )));
    }
    b.extend(ssm_blocks(scenarios, outcomes));
    b.push(Block::Heading(2, "Fig. 7: the state machine of Test 3".into()));
    b.push(Block::Image("state_machine.png".into(), "states 1–6 of the paper and Avoid (7) from any state".into()));
    b.extend(beyond);
    b.push(Block::Heading(2, "Where the time went".into()));
    let mut timing: Vec<Vec<String>> = TESTS
        .iter()
        .zip(outcomes)
        .map(|(d, (o, wall))| {
            let frames = o.recording.as_ref().map_or(0, |r| r.frames);
            let t = &o.timings;
            vec![
                d.key.into(),
                format!("{wall:.1} s"),
                format!("{:.1} s", t.simulate_s),
                format!("{:.1} s", t.render_s),
                format!("{:.1} s", t.plots_s),
                format!("{} steps, {frames} frames", o.summary.steps),
            ]
        })
        .collect();
    // The headless re-runs through the depth cameras: their simulation
    // holds the ray casting and the perception pipeline.
    timing.extend(TESTS.iter().zip(sensed).map(|(d, (o, wall))| {
        let t = &o.timings;
        vec![
            format!("{} seen by the cameras", d.key),
            format!("{wall:.1} s"),
            format!("{:.1} s", t.simulate_s),
            "—".into(),
            format!("{:.1} s", t.plots_s),
            format!("{} steps, headless", o.summary.steps),
        ]
    }));
    let blank = || vec![String::new(); 3];
    let mut row =
        vec!["report (contact sheets, Fig. 7, pages)".into(), format!("{:.1} s", report_start.elapsed().as_secs_f64())];
    row.extend(blank());
    row.push(String::new());
    timing.push(row);
    let mut row = vec!["total".into(), format!("{:.1} s", start.elapsed().as_secs_f64())];
    row.extend(blank());
    row.push(String::new());
    timing.push(row);
    b.push(Block::Table(
        ["part", "wall time", "simulation", "rendering", "plots", "work"].map(String::from).to_vec(),
        timing,
    ));
    b.push(Block::Para(format!(
        "Rendered on: {adapter}. The re-runs through the cameras run headless beside the rendered runs, on one \
         thread of their own and the longest first, so their rows overlap those; the total is the wall time of \
         the whole report."
    )));
    b
}
