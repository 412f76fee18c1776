//! The paper's checks: what is measured from a run (reaction distance,
//! velocity ripple, joint excursions) and the rows of the comparison table,
//! each with the paper's value, safecell's and the tolerance.

use crate::output::columns as col;
use crate::plots::{MissingColumn, TraceTable};
use crate::sim::Summary;

/// One row of the comparison table.
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    /// Which test.
    pub test: &'static str,
    /// What is compared.
    pub quantity: String,
    /// The paper's value.
    pub paper: String,
    /// safecell's value.
    pub safecell: String,
    /// The accepted range.
    pub tolerance: String,
    /// Pass, fail, or not evaluated (a `--quick` run too short to tell).
    pub pass: Option<bool>,
}

impl Row {
    pub(crate) fn result(&self) -> &'static str {
        match self.pass {
            Some(true) => "pass",
            Some(false) => "FAIL",
            None => "not evaluated",
        }
    }
}

/// What the tests measured, beyond the summary.
#[derive(Debug, Clone, PartialEq)]
pub struct TestResult {
    /// The summary.
    pub summary: Summary,
    /// When the robot first reacts: see [`reaction`].
    pub reaction: Option<Reaction>,
    /// How smooth the TCP moves: see [`velocity_ripple`].
    pub ripple: Option<Ripple>,
    /// Largest excursion of each joint from its start, max |q_i − q_i(0)|
    /// (rad or m).
    pub excursion: Vec<f64>,
    /// Whether the run was shortened (`--quick`).
    pub quick: bool,
}

impl TestResult {
    /// Everything measured from a run's summary and trace; a column the
    /// checks need and the trace lacks is an error, never a check skipped.
    pub fn measure(summary: Summary, table: &TraceTable, quick: bool) -> Result<Self, MissingColumn> {
        Ok(Self {
            reaction: reaction(table)?,
            ripple: velocity_ripple(table)?,
            excursion: joint_excursion(table, summary.joint_names.len())?,
            summary,
            quick,
        })
    }
}

/// The moment the robot first reacts.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Reaction {
    /// d_min then (m).
    pub distance: f64,
    /// d0 then (m).
    pub d0: f64,
}

/// d_min (and d0) when the robot first reacts: the first row where the TCP
/// moves faster than 5 mm/s (`None`: it never does). Whenever the robot
/// starts at rest this follows from d0 (nothing else moves it), so it
/// checks that repulsion starts where it should rather than measuring an
/// independent quantity.
pub fn reaction(table: &TraceTable) -> Result<Option<Reaction>, MissingColumn> {
    let (vx, vy, vz, d, d0) = (
        table.require(col::TCP_VX)?,
        table.require(col::TCP_VY)?,
        table.require(col::TCP_VZ)?,
        table.require(col::D_MIN)?,
        table.require(col::D0)?,
    );
    Ok((0..vx.len())
        .find(|&i| (vx[i] * vx[i] + vy[i] * vy[i] + vz[i] * vz[i]).sqrt() > 0.005)
        .map(|i| Reaction { distance: d[i], d0: d0[i] }))
}

/// Chatter in the TCP velocity.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ripple {
    /// RMS over the run of |v(t) − v̄(t)|, with v̄ the mean over
    /// t ± [`RIPPLE_WINDOW_S`] (m/s).
    pub rms: f64,
    /// Peak TCP speed (m/s).
    pub peak_speed: f64,
}

impl Ripple {
    /// `rms / peak_speed` (0 when the TCP never moves).
    pub fn ratio(&self) -> f64 {
        if self.peak_speed > 0.0 { self.rms / self.peak_speed } else { 0.0 }
    }
}

/// Half-width of the moving mean that [`velocity_ripple`] subtracts (s):
/// what varies faster than this counts as chatter.
pub const RIPPLE_WINDOW_S: f64 = 0.1;

/// The largest ripple, as a fraction of peak speed, that still reads as smooth.
pub const RIPPLE_LIMIT: f64 = 0.05;

/// Below this peak TCP speed (m/s) the ripple ratio is noise over almost
/// nothing, and the smoothness check is not made.
pub const RIPPLE_MIN_PEAK_MPS: f64 = 0.02;

/// The high-frequency part of the TCP velocity: what is left after the
/// moving mean over ±[`RIPPLE_WINDOW_S`] is subtracted. A smooth avoidance
/// leaves a few per cent of the peak speed; a robot that chatters between
/// closest points leaves much more. `None` when the trace is too short.
pub fn velocity_ripple(table: &TraceTable) -> Result<Option<Ripple>, MissingColumn> {
    let (t, vx, vy, vz) =
        (table.require(col::T)?, table.require(col::TCP_VX)?, table.require(col::TCP_VY)?, table.require(col::TCP_VZ)?);
    Ok(ripple(t, [vx, vy, vz]))
}

fn ripple(t: &[f64], v: [&[f64]; 3]) -> Option<Ripple> {
    let step = t.get(1)? - t.first()?;
    if step.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) {
        return None;
    }
    let w = ((RIPPLE_WINDOW_S / step).round() as usize).max(1);
    let n = v[0].len();
    if n < 2 * w + 2 {
        return None;
    }
    // Prefix sums for the moving mean.
    let prefix: Vec<[f64; 3]> = std::iter::once([0.0; 3])
        .chain((0..n).scan([0.0; 3], |acc, i| {
            for k in 0..3 {
                acc[k] += v[k][i];
            }
            Some(*acc)
        }))
        .collect();
    let (mut sum_sq, mut count, mut peak) = (0.0, 0usize, 0.0f64);
    for i in 0..n {
        peak = peak.max((0..3).map(|k| v[k][i] * v[k][i]).sum::<f64>().sqrt());
        if i < w || i + w >= n {
            continue;
        }
        let e2: f64 = (0..3)
            .map(|k| {
                let mean = (prefix[i + w + 1][k] - prefix[i - w][k]) / (2 * w + 1) as f64;
                (v[k][i] - mean).powi(2)
            })
            .sum();
        sum_sq += e2;
        count += 1;
    }
    Some(Ripple { rms: (sum_sq / count as f64).sqrt(), peak_speed: peak })
}

/// max |q_i − q_i(0)| of each of the `dof` joints over the trace.
pub fn joint_excursion(table: &TraceTable, dof: usize) -> Result<Vec<f64>, MissingColumn> {
    (1..=dof)
        .map(|i| {
            let q = table.require(&col::q(i))?;
            let q0 = q.first().copied().unwrap_or(0.0);
            Ok(q.iter().filter(|v| v.is_finite()).fold(0.0f64, |m, v| m.max((v - q0).abs())))
        })
        .collect()
}

fn range_row(test: &'static str, quantity: &str, paper: &str, value: f64, lo: f64, hi: f64, unit: &str) -> Row {
    Row {
        test,
        quantity: quantity.into(),
        paper: paper.into(),
        safecell: format!("{value:.3}{unit}"),
        tolerance: format!("{lo:.2}–{hi:.2}{unit}"),
        pass: Some((lo..=hi).contains(&value)),
    }
}

fn ripple_row(test: &'static str, r: &TestResult) -> Row {
    let quantity = format!("smooth motion: TCP velocity ripple (RMS beyond a ±{RIPPLE_WINDOW_S} s mean / peak speed)");
    match r.ripple {
        Some(ripple) if ripple.peak_speed < RIPPLE_MIN_PEAK_MPS => Row {
            test,
            quantity,
            paper: "smooth".into(),
            safecell: format!("not judged: the TCP barely moves (peak {:.4} m/s)", ripple.peak_speed),
            tolerance: format!("< {:.0} %", 100.0 * RIPPLE_LIMIT),
            pass: None,
        },
        Some(ripple) => {
            let pct = 100.0 * ripple.ratio();
            // Near the bound, one more decimal: "5.0 %" must not fail "< 5 %".
            let digits = if (pct - 100.0 * RIPPLE_LIMIT).abs() < 0.05 { 2 } else { 1 };
            Row {
                test,
                quantity,
                paper: "smooth".into(),
                safecell: format!("{pct:.digits$} % ({:.4} of {:.3} m/s)", ripple.rms, ripple.peak_speed),
                tolerance: format!("< {:.0} %", 100.0 * RIPPLE_LIMIT),
                pass: Some(ripple.ratio() < RIPPLE_LIMIT),
            }
        }
        None => Row {
            test,
            quantity,
            paper: "smooth".into(),
            safecell: "trace too short".into(),
            tolerance: format!("< {:.0} %", 100.0 * RIPPLE_LIMIT),
            pass: None,
        },
    }
}

/// The comparison table for the three results (in `TESTS` order).
pub fn rows(results: &[TestResult; 3]) -> Vec<Row> {
    let [t1, t2, t3] = results;
    let (s1, s2, s3) = (&t1.summary, &t2.summary, &t3.summary);
    let mut rows = vec![
        range_row("Test 1", "minimum robot–co-worker distance", "0.75 m", s1.min_distance_m, 0.70, 0.80, " m"),
        Row {
            test: "Test 1",
            quantity: "collision (steps with d_min ≤ 0)".into(),
            paper: "none".into(),
            safecell: s1.collision_steps.to_string(),
            tolerance: "0".into(),
            pass: Some(s1.collision_steps == 0),
        },
        ripple_row("Test 1", t1),
        Row {
            test: "Test 1",
            quantity: "back at rest after the co-worker leaves".into(),
            paper: "returns to rest".into(),
            safecell: format!("{:.4} m from rest", s1.final_rest_error_m),
            tolerance: "< 0.01 m".into(),
            pass: if t1.quick { None } else { Some(s1.final_rest_error_m < 0.01) },
        },
        match t2.reaction {
            Some(r) => Row {
                tolerance: format!("{:.2}–{:.2} m (d0 − 5 cm to d0)", r.d0 - 0.05, r.d0),
                ..range_row(
                    "Test 2",
                    "d_min when the TCP starts to move (set by d0: a consistency check)",
                    "0.7 m (text), d0 = 0.75 m",
                    r.distance,
                    r.d0 - 0.05,
                    r.d0,
                    " m",
                )
            },
            None => Row {
                test: "Test 2",
                quantity: "d_min when the TCP starts to move (set by d0: a consistency check)".into(),
                paper: "0.7 m (text), d0 = 0.75 m".into(),
                safecell: "never reacted".into(),
                tolerance: "d0 − 5 cm to d0".into(),
                pass: Some(false),
            },
        },
        range_row(
            "Test 2",
            "minimum Y distance TCP – co-worker",
            "0.52 m",
            s2.min_tcp_separation_m.y,
            0.47,
            0.57,
            " m",
        ),
        {
            let x = &t2.excursion;
            let j = |i: usize| x.get(i).copied().unwrap_or(0.0);
            let others = x.iter().skip(1).copied().fold(0.0f64, f64::max);
            Row {
                test: "Test 2",
                quantity: "axis 1 moves most (largest excursion from the start pose)".into(),
                paper: "mainly axis 1".into(),
                safecell: format!("J1 {:.2}, J2 {:.2}, J3 {:.2} rad", j(0), j(1), j(2)),
                tolerance: "J1 > every other joint".into(),
                pass: Some(!x.is_empty() && j(0) > others),
            }
        },
        ripple_row("Test 2", t2),
        Row {
            test: "Test 2",
            quantity: "collision (steps with d_min ≤ 0)".into(),
            paper: "none".into(),
            safecell: s2.collision_steps.to_string(),
            tolerance: "0".into(),
            pass: Some(s2.collision_steps == 0),
        },
        Row {
            test: "Test 3",
            quantity: "pick-and-place cycles completed".into(),
            paper: "task completed".into(),
            safecell: format!("{} in {:.0} s", s3.cycles_completed, s3.duration_s),
            tolerance: "≥ 3".into(),
            pass: if t3.quick { None } else { Some(s3.cycles_completed >= 3) },
        },
        Row {
            test: "Test 3",
            quantity: "collision (steps with d_min ≤ 0)".into(),
            paper: "none".into(),
            safecell: s3.collision_steps.to_string(),
            tolerance: "0".into(),
            pass: Some(s3.collision_steps == 0),
        },
    ];
    let avoid = s3.time_in_state_s.get(crate::control::TaskState::Avoid.name()).copied().unwrap_or(0.0);
    rows.push(Row {
        test: "Test 3",
        quantity: "the co-worker gets in the way (time in Avoid)".into(),
        paper: "avoids the co-worker".into(),
        safecell: format!("{avoid:.1} s"),
        tolerance: "> 0".into(),
        pass: if t3.quick && avoid == 0.0 { None } else { Some(avoid > 0.0) },
    });
    rows
}
