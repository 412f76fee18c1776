//! Beyond the paper: Tests 1–3 with the co-worker seen, not known. Each
//! test is re-run headless with the sensors and `[perception]` of
//! `scenarios/test3_sensed.toml` (two depth cameras on the cell's corners,
//! 30 Hz, 50 ms latency, Kinect-like noise), and the paper's rows are
//! checked again on the result. These rows are findings: they are
//! reported, pass or fail, and never fail `safecell paper`.

use std::path::Path;
use std::time::Instant;

use super::checks::{Row, TestResult, rows};
use super::doc::Block;
use super::{PaperOptions, ReportError, TESTS, TestDef, load_test, table_block};
use crate::plots::{MissingColumn, PlotError, TraceTable};
use crate::runner::{self, RunOptions, RunOutcome};
use crate::scenario::Scenario;

/// The rig the tests are seen through.
pub const RIG: TestDef = TestDef {
    key: "test3_sensed",
    title: "Test 3 seen by two depth cameras",
    embedded: include_str!("../../scenarios/test3_sensed.toml"),
    quick_duration: 20.0,
};

/// What the sensed re-runs gave.
#[derive(Debug, Clone)]
pub(super) struct Sensed {
    /// The rig's scenario (its sensors described in the report).
    pub rig: Scenario,
    /// Per test, its run and wall time.
    pub outcomes: Vec<(RunOutcome, f64)>,
    /// The paper's rows on the sensed runs.
    pub rows: Vec<Row>,
}

/// Re-run `tests` (as loaded for the report, quick or not) headless with
/// the rig's sensors, into `OUT/KEY_sensed/`.
pub(super) fn run(
    opts: &PaperOptions,
    tests: &[Scenario; 3],
    progress: &mut dyn FnMut(&str),
) -> Result<Sensed, ReportError> {
    let (rig, _) = load_test(&RIG, opts.scenarios.as_deref().filter(|d| d.join("test3_sensed.toml").is_file()), &[])?;
    let mut done: [Option<((RunOutcome, f64), TestResult)>; 3] = Default::default();
    // The longest first: beside the rendered runs, the last re-run to
    // start is then the shortest, and the least of it is left when the
    // renderers end.
    let mut by_length = [0, 1, 2];
    by_length.sort_by_key(|i| std::cmp::Reverse(tests[*i].steps));
    for i in by_length {
        let (def, test) = (&TESTS[i], &tests[i]);
        progress(&format!("{} seen by test3_sensed's cameras", def.key));
        let mut scenario = test.clone();
        scenario.sensors = rig.sensors.clone();
        scenario.perception = rig.perception;
        let start = Instant::now();
        let dir = opts.out.join(format!("{}_sensed", def.key));
        let options = RunOptions { render: None, plots: true, depth_images: false };
        let outcome = runner::run_to_dir(&scenario, &dir, options, &mut |_| {}, &mut |_| {})?;
        let table = TraceTable::read(&outcome.trace_path).map_err(ReportError::Plot)?;
        let trace_error = |e: MissingColumn| {
            ReportError::Plot(PlotError::Trace { path: outcome.trace_path.clone(), reason: e.to_string() })
        };
        let result = TestResult::measure(outcome.summary.clone(), &table, opts.quick).map_err(trace_error)?;
        done[i] = Some(((outcome, start.elapsed().as_secs_f64()), result));
    }
    // `by_length` is a permutation of the three.
    let [Some((o1, r1)), Some((o2, r2)), Some((o3, r3))] = done else { unreachable!("each test is re-run once") };
    let (outcomes, results) = (vec![o1, o2, o3], [r1, r2, r3]);
    Ok(Sensed { rig, outcomes, rows: rows(&results) })
}

fn rig_description(rig: &Scenario) -> String {
    let cams: Vec<String> = rig
        .sensors
        .iter()
        .map(|s| {
            format!(
                "`{}` at ({}, {}, {}) m, {} Hz, {} ms",
                s.name,
                s.position.x,
                s.position.y,
                s.position.z,
                s.rate,
                (s.latency * 1e3).round()
            )
        })
        .collect();
    cams.join("; ")
}

/// The report's section.
pub(super) fn blocks(sensed: &Sensed, paper: &[Row], out: &Path) -> Vec<Block> {
    let mut b = vec![Block::Heading(2, "Beyond the paper: Tests 1–3 seen through depth cameras".into())];
    let passed = sensed.rows.iter().filter(|r| r.pass == Some(true)).count();
    let failed = sensed.rows.iter().filter(|r| r.pass == Some(false)).count();
    let changed: Vec<String> = sensed
        .rows
        .iter()
        .zip(paper)
        .filter(|(s, p)| s.pass != p.pass)
        .map(|(s, _)| format!("{}: {} ({})", s.test, s.quantity, s.result()))
        .collect();
    b.push(Block::Para(format!(
        "The paper's controller knew the co-worker exactly. Here each test is re-run without rendering, the \
         controller given only what the cameras of `test3_sensed.toml` report: {}. Depth images are ray cast \
         against the true cell, back-projected, filtered of the robot and the fixed cell, and fused; the \
         controller acts on the nearest perceived point. The rows below are judged on the true body, as above. \
         {passed} of {} pass, {failed} fail{}. These are findings, not failures of the reproduction: \
         they say what the paper's gains and d0 need once the co-worker is seen late and noisily.",
        rig_description(&sensed.rig),
        sensed.rows.len(),
        if changed.is_empty() {
            ": every row has the result it has under ground truth".to_string()
        } else {
            format!("; changed from ground truth: {}", changed.join("; "))
        }
    )));
    b.push(table_block(&sensed.rows));
    let table: Vec<Vec<String>> = TESTS
        .iter()
        .zip(&sensed.outcomes)
        .map(|(def, (o, wall))| {
            let s = &o.summary;
            let (over, under, unseen, age) = s.perception.as_ref().map_or((0.0, 0.0, 0.0, 0.0), |p| {
                (p.worst_overestimate_m, p.worst_underestimate_m, p.unseen_time_s, p.max_observation_age_s)
            });
            vec![
                def.key.into(),
                format!("{:.3} m", s.min_distance_m),
                format!("{over:.3} m"),
                format!("{under:.3} m"),
                format!("{unseen:.2} s"),
                format!("{:.0} ms", age * 1e3),
                format!("{wall:.1} s"),
            ]
        })
        .collect();
    b.push(Block::Table(
        [
            "test",
            "true min d_min",
            "perceived farther than true, worst",
            "perceived nearer, worst",
            "unseen",
            "oldest observation",
            "run time",
        ]
        .map(String::from)
        .to_vec(),
        table,
    ));
    let imgs: Vec<(String, String)> = TESTS
        .iter()
        .filter(|def| out.join(format!("{}_sensed/plots/perception.png", def.key)).is_file())
        .map(|def| {
            (format!("{}_sensed/plots/perception.png", def.key), format!("{}: perceived and true d_min", def.key))
        })
        .collect();
    b.push(Block::Images(imgs));
    b
}
