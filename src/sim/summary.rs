//! Run summary: figures computed over **every** control step (not only the
//! steps written to the trace).

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use super::frame::{Frame, FrameSink};
use crate::control::TaskState;
use crate::math::DVec3;

/// Smallest TCP-to-reference-point separations (m).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Separation {
    /// min |x_tcp − x_ref|.
    pub x: f64,
    /// min |y_tcp − y_ref|.
    pub y: f64,
    /// min of the floor-plane distance.
    pub xy: f64,
}

/// A conveyor's outline on the floor, for plots.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ConveyorOutline {
    /// Upstream end of the centre line (m).
    pub start: [f64; 2],
    /// Downstream end (m).
    pub end: [f64; 2],
    /// Belt width (m).
    pub width: f64,
}

/// `summary.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    /// Scenario name.
    pub scenario: String,
    /// Scenario file.
    pub scenario_file: String,
    /// Robot name and source.
    pub robot: String,
    /// Distance geometry level.
    pub geometry: String,
    /// Control period (s).
    pub dt_s: f64,
    /// Simulated time (s).
    pub duration_s: f64,
    /// Control steps.
    pub steps: u64,
    /// Smallest signed robot–co-worker distance (m), on the true body.
    pub min_distance_m: f64,
    /// When it happened (s).
    pub min_distance_time_s: f64,
    /// Robot link holding P_r then.
    pub min_distance_link: String,
    /// Body part holding P_o then.
    pub min_distance_part: String,
    /// Smallest TCP–reference point separations.
    pub min_tcp_separation_m: Separation,
    /// Steps with d_min ≤ 0.
    pub collision_steps: u64,
    /// ISO/TS 15066: time with d_min < S_p, the protective separation
    /// distance (s).
    pub time_below_sp_s: f64,
    /// Steps with d_min < S_p.
    pub ssm_violation_steps: u64,
    /// Smallest separation margin d_min − S_p (m; negative: S_p was
    /// violated).
    pub worst_ssm_margin_m: f64,
    /// When it happened (s).
    pub worst_ssm_margin_time_s: f64,
    /// Time in a protective stop (`ssm_scaling`: speed scale 0) (s).
    pub protective_stop_time_s: f64,
    /// Largest TCP speed (m/s).
    pub max_tcp_speed_mps: f64,
    /// Largest TCP acceleration, |Δv|/dt between steps (m/s²).
    pub max_tcp_accel_mps2: f64,
    /// Largest |q̇ᵢ| / limitᵢ.
    pub max_joint_speed_ratio: f64,
    /// Σ |Δqᵢ| per joint (rad or m).
    pub joint_travel_rad: Vec<f64>,
    /// Time with f_rep > 0 (s).
    pub avoidance_time_s: f64,
    /// Objects placed.
    pub cycles_completed: u32,
    /// Time in each task state (s).
    pub time_in_state_s: BTreeMap<String, f64>,
    /// TCP distance to its resting/home position at the end (m).
    pub final_rest_error_m: f64,
    /// Wall-clock time of the run (s); the only field that is not
    /// deterministic.
    pub wall_time_s: f64,
    /// Repulsion activation distance d0 (m).
    pub d0_m: f64,
    /// Actuated joints, in `q1..qn` order.
    pub joint_names: Vec<String>,
    /// Their speed limits (rad/s or m/s).
    pub joint_speed_limits: Vec<f64>,
    /// Conveyor outlines (pick-and-place cells), for the top-view plot.
    pub conveyors: Vec<ConveyorOutline>,
    /// How perception erred (cells with sensors only; the figures above are
    /// judged on the true body either way).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub perception: Option<PerceptionSummary>,
    /// The robot's clearance to the fixed cell (conveyors, tables); absent
    /// in a cell without fixtures.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub fixtures: Option<FixtureSummary>,
    /// Each co-worker's own figures, in the scenario's order (cells of
    /// several co-workers only; the figures above are over all of them).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub coworkers: Vec<CoworkerSummary>,
}

/// The robot's clearance to the fixed cell over a run, from the enclosing
/// capsules of its moving links.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FixtureSummary {
    /// The smallest clearance (m; 0 at contact).
    pub clearance_m: f64,
    /// The link that came nearest.
    pub link: String,
    /// When (s).
    pub time_s: f64,
    /// Steps with the robot touching a fixture (clearance 0).
    pub contact_steps: u64,
}

/// One co-worker's figures in a cell of several, on its true body.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CoworkerSummary {
    /// Its smallest signed distance to the robot (m).
    pub min_distance_m: f64,
    /// When it happened (s).
    pub min_distance_time_s: f64,
    /// Time it was the co-worker nearest the robot (s).
    pub nearest_time_s: f64,
    /// Steps with its d_min ≤ 0.
    pub collision_steps: u64,
}

/// What the sensors made of the co-worker, over every step.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PerceptionSummary {
    /// The smallest perceived d_min (m).
    pub min_perceived_distance_m: f64,
    /// The largest perceived − true d_min (m) over the steps where
    /// something was perceived: how much farther the co-worker seemed
    /// than it was (positive: the dangerous side).
    pub worst_overestimate_m: f64,
    /// When it happened (s).
    pub worst_overestimate_time_s: f64,
    /// The largest true − perceived d_min (m): how much nearer it seemed.
    pub worst_underestimate_m: f64,
    /// Time the newest observations saw nothing of the co-worker (s).
    pub unseen_time_s: f64,
    /// Time the `stop` policy held the robot (s).
    pub stopped_time_s: f64,
    /// The oldest the newest observation got (s).
    pub max_observation_age_s: f64,
    /// The mean number of points in the newest fusion.
    pub mean_points: f64,
    /// The worst SSM margin the controller saw, on the perceived distance
    /// (m; the summary's `worst_ssm_margin_m` is on the true one).
    pub worst_perceived_ssm_margin_m: f64,
}

/// Static facts the summary reports alongside the accumulated figures.
#[derive(Debug, Clone, PartialEq)]
pub struct SummaryContext {
    /// Scenario name.
    pub scenario: String,
    /// Scenario file.
    pub scenario_file: String,
    /// Robot description.
    pub robot: String,
    /// Distance geometry level.
    pub geometry: String,
    /// Control period (s).
    pub dt: f64,
    /// Per-joint speed limits.
    pub velocity_limits: Vec<f64>,
    /// Link names by `LinkId`.
    pub link_names: Vec<String>,
    /// Resting/home TCP position (m).
    pub rest: DVec3,
    /// States the task can report, listed in the summary even at 0 s.
    pub states: Vec<TaskState>,
    /// d0 (m).
    pub d0: f64,
    /// Actuated joint names.
    pub joint_names: Vec<String>,
    /// Conveyor outlines.
    pub conveyors: Vec<ConveyorOutline>,
    /// Co-workers in the cell.
    pub coworkers: usize,
}

/// The summary as `safecell run` prints it: the figures a reader looks at
/// first, one per line.
impl std::fmt::Display for Summary {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let s = self;
        writeln!(f, "{}: {} steps of {} ms in {:.2} s", s.scenario, s.steps, s.dt_s * 1e3, s.wall_time_s)?;
        writeln!(
            f,
            "  min distance     {:.3} m at t = {:.2} s ({} <-> {})",
            s.min_distance_m, s.min_distance_time_s, s.min_distance_link, s.min_distance_part
        )?;
        writeln!(
            f,
            "  min TCP-human    x {:.3} m, y {:.3} m, floor {:.3} m",
            s.min_tcp_separation_m.x, s.min_tcp_separation_m.y, s.min_tcp_separation_m.xy
        )?;
        writeln!(f, "  collision steps  {}", s.collision_steps)?;
        let stop = if s.protective_stop_time_s > 0.0 {
            format!(", {:.2} s in protective stop", s.protective_stop_time_s)
        } else {
            String::new()
        };
        writeln!(
            f,
            "  ISO/TS 15066     worst margin d_min - S_p {:.3} m at t = {:.2} s, {:.2} s below S_p{stop}",
            s.worst_ssm_margin_m, s.worst_ssm_margin_time_s, s.time_below_sp_s
        )?;
        writeln!(f, "  max TCP speed    {:.3} m/s, accel {:.2} m/s^2", s.max_tcp_speed_mps, s.max_tcp_accel_mps2)?;
        if let Some(p) = &s.perception {
            writeln!(
                f,
                "  perceived        min d_min {:.3} m; up to {:.3} m farther than true (t = {:.2} s), {:.3} m nearer; {:.2} s unseen, oldest {:.0} ms",
                p.min_perceived_distance_m,
                p.worst_overestimate_m,
                p.worst_overestimate_time_s,
                p.worst_underestimate_m,
                p.unseen_time_s,
                p.max_observation_age_s * 1e3
            )?;
        }
        if let Some(x) = &s.fixtures {
            writeln!(
                f,
                "  fixtures         clearance {:.3} m at t = {:.2} s ({}), {} contact steps",
                x.clearance_m, x.time_s, x.link, x.contact_steps
            )?;
        }
        for (i, c) in s.coworkers.iter().enumerate() {
            writeln!(
                f,
                "  co-worker {}      min distance {:.3} m at t = {:.2} s, nearest for {:.2} s",
                i + 1,
                c.min_distance_m,
                c.min_distance_time_s,
                c.nearest_time_s
            )?;
        }
        let in_avoid = s.time_in_state_s.get(TaskState::Avoid.name()).copied().unwrap_or(0.0);
        writeln!(f, "  repulsion on     {:.2} s (f_rep > 0), {in_avoid:.2} s in Avoid", s.avoidance_time_s)?;
        // The task's own result: how well a held pose was held, or how
        // many objects were placed.
        if s.time_in_state_s.contains_key(TaskState::Hold.name()) {
            write!(f, "  final rest error {:.4} m (TCP to its resting pose at the end)", s.final_rest_error_m)
        } else {
            write!(f, "  cycles completed {}", s.cycles_completed)
        }
    }
}

/// Accumulates a [`Summary`] frame by frame.
#[derive(Debug, Clone)]
pub struct SummaryBuilder {
    ctx: SummaryContext,
    steps: u64,
    min_distance: f64,
    min_time: f64,
    min_link: usize,
    min_part: &'static str,
    sep: Separation,
    collisions: u64,
    ssm_violations: u64,
    worst_margin: f64,
    worst_margin_time: f64,
    stop_steps: u64,
    max_speed: f64,
    max_accel: f64,
    max_ratio: f64,
    travel: Vec<f64>,
    avoid_steps: u64,
    cycles: u32,
    state_steps: [u64; TaskState::ALL.len()],
    last_velocity: Option<DVec3>,
    last_tcp: DVec3,
    perception: Option<PerceptionAcc>,
    /// Per co-worker (cells of several): min d, its time, steps nearest,
    /// collision steps.
    coworkers: Vec<(f64, f64, u64, u64)>,
    /// Fixture clearance: (min, link, time, contact steps), once seen.
    fixture: Option<(f64, usize, f64, u64)>,
}

#[derive(Debug, Clone)]
struct PerceptionAcc {
    min_perceived: f64,
    over: f64,
    over_time: f64,
    under: f64,
    unseen_steps: u64,
    stopped_steps: u64,
    max_age: f64,
    points: u64,
    worst_margin: f64,
}

impl SummaryBuilder {
    /// An empty accumulator.
    pub fn new(ctx: SummaryContext) -> Self {
        let n = ctx.velocity_limits.len();
        let people = if ctx.coworkers >= 2 { ctx.coworkers } else { 0 };
        Self {
            coworkers: vec![(f64::INFINITY, 0.0, 0, 0); people],
            fixture: None,
            ctx,
            steps: 0,
            min_distance: f64::INFINITY,
            min_time: 0.0,
            min_link: 0,
            min_part: "",
            sep: Separation { x: f64::INFINITY, y: f64::INFINITY, xy: f64::INFINITY },
            collisions: 0,
            ssm_violations: 0,
            worst_margin: f64::INFINITY,
            worst_margin_time: 0.0,
            stop_steps: 0,
            max_speed: 0.0,
            max_accel: 0.0,
            max_ratio: 0.0,
            travel: vec![0.0; n],
            avoid_steps: 0,
            cycles: 0,
            state_steps: [0; TaskState::ALL.len()],
            last_velocity: None,
            last_tcp: DVec3::ZERO,
            perception: None,
        }
    }

    /// The summary so far. `wall_time_s` is the caller's measurement.
    pub fn finish(&self, wall_time_s: f64) -> Summary {
        let dt = self.ctx.dt;
        let mut time_in_state = BTreeMap::new();
        for s in &self.ctx.states {
            time_in_state.insert(s.name().to_string(), self.state_steps[s.index()] as f64 * dt);
        }
        for s in TaskState::ALL {
            if self.state_steps[s.index()] > 0 {
                time_in_state.insert(s.name().to_string(), self.state_steps[s.index()] as f64 * dt);
            }
        }
        Summary {
            scenario: self.ctx.scenario.clone(),
            scenario_file: self.ctx.scenario_file.clone(),
            robot: self.ctx.robot.clone(),
            geometry: self.ctx.geometry.clone(),
            dt_s: dt,
            duration_s: self.steps as f64 * dt,
            steps: self.steps,
            min_distance_m: self.min_distance,
            min_distance_time_s: self.min_time,
            min_distance_link: self.ctx.link_names.get(self.min_link).cloned().unwrap_or_default(),
            min_distance_part: self.min_part.to_string(),
            min_tcp_separation_m: self.sep,
            collision_steps: self.collisions,
            time_below_sp_s: self.ssm_violations as f64 * dt,
            ssm_violation_steps: self.ssm_violations,
            worst_ssm_margin_m: self.worst_margin,
            worst_ssm_margin_time_s: self.worst_margin_time,
            protective_stop_time_s: self.stop_steps as f64 * dt,
            max_tcp_speed_mps: self.max_speed,
            max_tcp_accel_mps2: self.max_accel,
            max_joint_speed_ratio: self.max_ratio,
            joint_travel_rad: self.travel.clone(),
            avoidance_time_s: self.avoid_steps as f64 * dt,
            cycles_completed: self.cycles,
            time_in_state_s: time_in_state,
            final_rest_error_m: (self.last_tcp - self.ctx.rest).length(),
            wall_time_s,
            d0_m: self.ctx.d0,
            joint_names: self.ctx.joint_names.clone(),
            joint_speed_limits: self.ctx.velocity_limits.clone(),
            conveyors: self.ctx.conveyors.clone(),
            fixtures: self.fixture.map(|(d, link, t, n)| FixtureSummary {
                clearance_m: d,
                link: self.ctx.link_names.get(link).cloned().unwrap_or_default(),
                time_s: t,
                contact_steps: n,
            }),
            coworkers: self
                .coworkers
                .iter()
                .map(|&(d, t, nearest, hits)| CoworkerSummary {
                    min_distance_m: d,
                    min_distance_time_s: t,
                    nearest_time_s: nearest as f64 * dt,
                    collision_steps: hits,
                })
                .collect(),
            perception: self.perception.as_ref().map(|p| PerceptionSummary {
                min_perceived_distance_m: p.min_perceived,
                worst_overestimate_m: p.over,
                worst_overestimate_time_s: p.over_time,
                worst_underestimate_m: p.under,
                unseen_time_s: p.unseen_steps as f64 * dt,
                stopped_time_s: p.stopped_steps as f64 * dt,
                max_observation_age_s: p.max_age,
                mean_points: if self.steps > 0 { p.points as f64 / self.steps as f64 } else { 0.0 },
                worst_perceived_ssm_margin_m: p.worst_margin,
            }),
        }
    }
}

impl FrameSink for SummaryBuilder {
    type Error = std::convert::Infallible;

    fn record(&mut self, f: &Frame<'_>) -> Result<(), Self::Error> {
        let dt = self.ctx.dt;
        self.steps += 1;
        // Safety is judged on the true body.
        let d = f.truth.proximity.distance;
        if d < self.min_distance {
            self.min_distance = d;
            self.min_time = f.time;
            self.min_link = f.truth.proximity.link.0;
            self.min_part = f.truth.proximity.part.map_or("", |p| p.name());
        }
        if d <= 0.0 {
            self.collisions += 1;
        }
        let m = f.truth.ssm.margin;
        if m < 0.0 {
            self.ssm_violations += 1;
        }
        if m < self.worst_margin {
            self.worst_margin = m;
            self.worst_margin_time = f.time;
        }
        if f.ssm.scale == 0.0 {
            self.stop_steps += 1;
        }
        for body in f.bodies {
            let gap = f.tcp - body.reference;
            self.sep.x = self.sep.x.min(gap.x.abs());
            self.sep.y = self.sep.y.min(gap.y.abs());
            self.sep.xy = self.sep.xy.min(gap.truncate().length());
        }
        if let Some((d, link)) = f.fixture {
            let acc = self.fixture.get_or_insert((f64::INFINITY, 0, 0.0, 0));
            if d < acc.0 {
                *acc = (d, link.0, f.time, acc.3);
            }
            acc.3 += u64::from(d <= 0.0);
        }
        for (i, (acc, d)) in self.coworkers.iter_mut().zip(f.distances).enumerate() {
            if *d < acc.0 {
                acc.0 = *d;
                acc.1 = f.time;
            }
            acc.2 += u64::from(i == f.truth.coworker);
            acc.3 += u64::from(*d <= 0.0);
        }
        self.max_speed = self.max_speed.max(f.tcp_velocity.length());
        if let Some(v) = self.last_velocity {
            self.max_accel = self.max_accel.max((f.tcp_velocity - v).length() / dt);
        }
        self.last_velocity = Some(f.tcp_velocity);
        for ((travel, qd), lim) in self.travel.iter_mut().zip(f.qd).zip(&self.ctx.velocity_limits) {
            *travel += qd.abs() * dt;
            self.max_ratio = self.max_ratio.max(qd.abs() / lim);
        }
        if f.terms.f_rep > 0.0 {
            self.avoid_steps += 1;
        }
        self.state_steps[f.state.index()] += 1;
        self.cycles = f.cycles;
        self.last_tcp = f.tcp;
        if let Some(pf) = f.perception {
            let p = self.perception.get_or_insert(PerceptionAcc {
                min_perceived: f64::INFINITY,
                over: f64::NEG_INFINITY,
                over_time: 0.0,
                under: f64::NEG_INFINITY,
                unseen_steps: 0,
                stopped_steps: 0,
                max_age: 0.0,
                points: 0,
                worst_margin: f64::INFINITY,
            });
            let seen = f.proximity.distance;
            p.min_perceived = p.min_perceived.min(seen);
            if seen.is_finite() {
                if seen - d > p.over {
                    p.over = seen - d;
                    p.over_time = f.time;
                }
                p.under = p.under.max(d - seen);
            }
            p.unseen_steps += u64::from(!pf.seen);
            p.stopped_steps += u64::from(pf.stop);
            p.max_age = p.max_age.max(pf.age.unwrap_or(0.0));
            p.points += pf.points as u64;
            p.worst_margin = p.worst_margin.min(f.ssm.margin);
        }
        Ok(())
    }
}
