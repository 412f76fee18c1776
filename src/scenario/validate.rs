//! From the file's schema to a validated [`Scenario`]: every range check,
//! every key that a motion or task needs, every key it does not use.

mod human;

use std::path::{Path, PathBuf};

use super::schema::{ConveyorEntry, Gain3, OneOrMany, SafetySection, ScenarioFile, StrategyKind, TaskMode};
use super::{Issue, Scenario};
use crate::control::{Conveyor, FieldParams, SsmScaling, Strategy};
use crate::geometry::GeometryLevel;
use crate::human::{Gait, MotionSpec};
use crate::math::{DVec2, DVec3};
use crate::robot::{PackageMap, RobotSource};

/// The robot part of a scenario (checked against the model when the world
/// is built).
#[derive(Debug, Clone, PartialEq)]
pub struct RobotSpec {
    /// Which robot and chain.
    pub source: RobotSource,
    /// TCP offset in the tip link frame (m).
    pub tcp_offset: DVec3,
    /// Acceleration limits: one for all joints, or one per joint.
    pub max_joint_accel: OneOrMany,
    /// First-order lag of the joint drives (s; 0 = ideal).
    pub drive_time_constant: f64,
}

/// The co-worker part of a scenario.
#[derive(Debug, Clone, PartialEq)]
pub struct HumanSpec {
    /// Height (m).
    pub height: f64,
    /// Where it walks.
    pub motion: MotionSpec,
    /// Walking limits.
    pub gait: Gait,
}

/// Home (or resting) joint positions as written.
#[derive(Debug, Clone, PartialEq)]
pub enum HomePose {
    /// Not given: all joints at 0.
    Zero,
    /// `home_q` (rad or m).
    Si(Vec<f64>),
    /// `home_q_deg` (deg).
    Degrees(Vec<f64>),
}

/// The Avoid switch parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SwitchSpec {
    /// Enter below (m).
    pub safety_distance: f64,
    /// Leave above safety + this (m).
    pub hysteresis: f64,
    /// After this long (s).
    pub clear_time: f64,
}

/// The pick-and-place layout as written (positions in the world frame).
#[derive(Debug, Clone, PartialEq)]
pub struct LayoutSpec {
    /// Supply belt.
    pub conveyor_a: Conveyor,
    /// Take-away belt.
    pub conveyor_b: Conveyor,
    /// Object size (m).
    pub object_size: DVec3,
    /// See [`crate::control::PickPlaceConfig::pick_before_end`].
    pub pick_before_end: f64,
    /// See [`crate::control::PickPlaceConfig::place_after_start`].
    pub place_after_start: f64,
    /// Approach height (m).
    pub approach_height: f64,
    /// Via points (m).
    pub via: Vec<DVec3>,
    /// Tool speed (m/s).
    pub tool_speed: f64,
    /// Tool acceleration (m/s²).
    pub tool_accel: f64,
    /// Pick dwell (s).
    pub pick_time: f64,
    /// Place dwell (s).
    pub place_time: f64,
    /// Reach tolerance (m).
    pub tolerance: f64,
}

/// The task part of a scenario.
#[derive(Debug, Clone, PartialEq)]
pub enum TaskSpec {
    /// Keep the resting pose.
    Hold {
        /// Resting pose.
        home: HomePose,
        /// Avoid labelling.
        switch: SwitchSpec,
    },
    /// Pick and place.
    PickAndPlace {
        /// Home pose.
        home: HomePose,
        /// Avoid switching.
        switch: SwitchSpec,
        /// Cell layout.
        layout: Box<LayoutSpec>,
    },
}

impl TaskSpec {
    /// The home pose as written.
    pub fn home(&self) -> &HomePose {
        match self {
            TaskSpec::Hold { home, .. } | TaskSpec::PickAndPlace { home, .. } => home,
        }
    }
}

pub(crate) struct Checker {
    pub issues: Vec<Issue>,
}

pub(crate) fn fmt_value(v: f64) -> String {
    format!("{v}")
}

impl Checker {
    pub fn new() -> Self {
        Self { issues: Vec::new() }
    }

    pub fn issue(&mut self, key: &str, value: Option<String>, reason: impl Into<String>) {
        self.issues.push(Issue { key: key.to_string(), value, reason: reason.into(), line: None, set_by: None });
    }

    fn check(&mut self, key: &str, v: f64, ok: bool, reason: &str) -> f64 {
        if !v.is_finite() {
            self.issue(key, Some(fmt_value(v)), "must be a finite number");
        } else if !ok {
            self.issue(key, Some(fmt_value(v)), reason);
        }
        v
    }

    pub fn positive(&mut self, key: &str, v: f64) -> f64 {
        self.check(key, v, v > 0.0, "must be > 0")
    }

    pub fn nonneg(&mut self, key: &str, v: f64) -> f64 {
        self.check(key, v, v >= 0.0, "must be >= 0")
    }

    pub fn finite(&mut self, key: &str, v: f64) -> f64 {
        self.check(key, v, true, "")
    }

    pub fn unit(&mut self, key: &str, v: f64) -> f64 {
        self.check(key, v, (0.0..=1.0).contains(&v), "must be between 0 and 1")
    }

    pub fn point2(&mut self, key: &str, p: [f64; 2]) -> DVec2 {
        for (i, v) in p.iter().enumerate() {
            self.finite(&format!("{key}[{i}]"), *v);
        }
        DVec2::from_array(p)
    }

    pub fn point3(&mut self, key: &str, p: [f64; 3]) -> DVec3 {
        for (i, v) in p.iter().enumerate() {
            self.finite(&format!("{key}[{i}]"), *v);
        }
        DVec3::from_array(p)
    }

    pub fn range(&mut self, key: &str, r: [f64; 2], positive: bool) -> (f64, f64) {
        let [lo, hi] = r;
        let shown = Some(format!("[{lo}, {hi}]"));
        if !(lo.is_finite() && hi.is_finite()) {
            self.issue(key, shown, "must be finite numbers");
        } else if lo > hi {
            self.issue(key, shown, "the first value must not exceed the second");
        } else if positive && lo <= 0.0 {
            self.issue(key, shown, "must be > 0");
        } else if lo < 0.0 {
            self.issue(key, shown, "must be >= 0");
        }
        (lo, hi)
    }

    fn require<T: Clone>(&mut self, key: &str, v: &Option<T>, context: &str) -> Option<T> {
        if v.is_none() {
            self.issue(key, None, format!("is required when {context}"));
        }
        v.clone()
    }

    fn unused<T>(&mut self, key: &str, v: &Option<T>, used_by: &str) {
        if v.is_some() {
            self.issue(key, None, format!("is only used by {used_by}"));
        }
    }
}

/// Validate a parsed file. `path` is the scenario file (names it in
/// messages and anchors relative paths).
pub(crate) fn validate(file: ScenarioFile, path: &Path) -> Result<Scenario, Vec<Issue>> {
    let mut c = Checker::new();
    let dt = c.positive("sim.dt", file.sim.dt);
    let duration = c.positive("sim.duration", file.sim.duration);
    if dt > 0.0 && dt.is_finite() && dt > 0.1 {
        c.issue("sim.dt", Some(fmt_value(dt)), "must be <= 0.1 s (the controller runs at 10 Hz or faster)");
    }
    let steps = if dt > 0.0 && duration > 0.0 && dt.is_finite() && duration.is_finite() {
        let n = (duration / dt).round();
        if n > 1e10 {
            c.issue("sim.duration", Some(fmt_value(duration)), "is more than 10^10 steps of sim.dt");
        }
        n.max(1.0) as u64
    } else {
        1
    };
    let base_dir = path.parent().map(Path::to_path_buf).unwrap_or_default();

    // [robot]
    let r = &file.robot;
    if r.model.trim().is_empty() {
        c.issue("robot.model", Some("\"\"".into()), "must name a URDF file or builtin:NAME");
    }
    let mut packages = PackageMap::from_env();
    for (name, dir) in &r.package_paths {
        let dir = PathBuf::from(dir);
        packages.insert(name.clone(), if dir.is_absolute() { dir } else { base_dir.join(dir) });
    }
    let tcp_offset = c.point3("robot.tcp_offset", r.tcp_offset);
    match &r.max_joint_accel {
        OneOrMany::One(v) => {
            c.positive("robot.max_joint_accel", *v);
        }
        OneOrMany::Many(vs) => {
            for (i, v) in vs.iter().enumerate() {
                c.positive(&format!("robot.max_joint_accel[{i}]"), *v);
            }
        }
    }
    let robot = RobotSpec {
        source: RobotSource {
            model: r.model.clone(),
            base_link: r.base_link.clone(),
            tip_link: r.tip_link.clone(),
            packages,
        },
        tcp_offset,
        max_joint_accel: r.max_joint_accel.clone(),
        drive_time_constant: c.nonneg("robot.drive_time_constant", r.drive_time_constant),
    };

    // [controller]
    let k = &file.controller;
    let gain = |c: &mut Checker, key: &str, g: &Gain3, positive: bool| -> DVec3 {
        let mut check = |key: &str, v: f64| if positive { c.positive(key, v) } else { c.nonneg(key, v) };
        match g {
            Gain3::One(v) => DVec3::splat(check(key, *v)),
            Gain3::Three(a) => DVec3::new(
                check(&format!("{key}[0]"), a[0]),
                check(&format!("{key}[1]"), a[1]),
                check(&format!("{key}[2]"), a[2]),
            ),
        }
    };
    let controller = FieldParams {
        kp: gain(&mut c, "controller.kp", &k.kp, true),
        ki: gain(&mut c, "controller.ki", &k.ki, false),
        kp_rot: c.nonneg("controller.kp_rot", k.kp_rot),
        lambda: c.positive("controller.lambda", k.lambda),
        k_rep: c.nonneg("controller.k_rep", k.k_rep),
        d0: c.positive("controller.d0", k.d0),
        f_rep_max: c.positive("controller.f_rep_max", k.f_rep_max),
        integral_limit: c.nonneg("controller.integral_limit", k.integral_limit),
        max_tcp_speed: c.positive("controller.max_tcp_speed", k.max_tcp_speed),
    };
    let geometry: GeometryLevel = k.geometry;
    // Every strategy's keys are checked, whichever is chosen: a wrong value
    // should not wait for the strategy to change.
    let slow_band = c.positive("controller.ssm_slow_band", k.ssm_slow_band);
    let resume_margin = c.nonneg("controller.ssm_resume_margin", k.ssm_resume_margin);
    let predict_time = c.nonneg("controller.predict_time", k.predict_time);
    let strategy = match k.strategy {
        StrategyKind::Paper => Strategy::Paper,
        StrategyKind::MultiPoint => Strategy::MultiPoint,
        StrategyKind::SsmScaling => Strategy::SsmScaling(SsmScaling { slow_band, resume_margin }),
        StrategyKind::Predictive => Strategy::Predictive { predict_time },
    };

    // [safety]
    let safety = safety(&mut c, &file.safety);

    // [human]
    let human = human::human(&mut c, &file.human);

    // [task]
    let t = &file.task;
    let home = match (&t.home_q, &t.home_q_deg) {
        (Some(_), Some(_)) => {
            c.issue("task.home_q_deg", None, "give either task.home_q (rad) or task.home_q_deg, not both");
            HomePose::Zero
        }
        (Some(q), None) => {
            for (i, v) in q.iter().enumerate() {
                c.finite(&format!("task.home_q[{i}]"), *v);
            }
            HomePose::Si(q.clone())
        }
        (None, Some(q)) => {
            for (i, v) in q.iter().enumerate() {
                c.finite(&format!("task.home_q_deg[{i}]"), *v);
            }
            HomePose::Degrees(q.clone())
        }
        (None, None) => HomePose::Zero,
    };
    let switch = SwitchSpec {
        safety_distance: match t.safety_distance {
            Some(v) => c.positive("task.safety_distance", v),
            None => controller.d0,
        },
        hysteresis: c.nonneg("task.hysteresis", t.hysteresis),
        clear_time: c.nonneg("task.clear_time", t.clear_time),
    };
    let task = match t.mode {
        TaskMode::Hold => {
            let pp = "task.mode = \"pick_and_place\"";
            c.unused("task.conveyor_a", &t.conveyor_a, pp);
            c.unused("task.conveyor_b", &t.conveyor_b, pp);
            if !t.via.is_empty() {
                c.issue("task.via", None, format!("is only used by {pp}"));
            }
            TaskSpec::Hold { home, switch }
        }
        TaskMode::PickAndPlace => {
            let ctx = "task.mode = \"pick_and_place\"";
            let a = c.require("task.conveyor_a", &t.conveyor_a, ctx);
            let b = c.require("task.conveyor_b", &t.conveyor_b, ctx);
            let conveyor_a = a.map(|e| conveyor(&mut c, "task.conveyor_a", &e));
            let conveyor_b = b.map(|e| conveyor(&mut c, "task.conveyor_b", &e));
            if t.via.len() > crate::control::task::MAX_PATH_POINTS - 4 {
                c.issue(
                    "task.via",
                    None,
                    format!("has {} points (at most {})", t.via.len(), crate::control::task::MAX_PATH_POINTS - 4),
                );
            }
            let object_size = c.point3("task.object_size", t.object_size);
            for (i, v) in t.object_size.iter().enumerate() {
                c.positive(&format!("task.object_size[{i}]"), *v);
            }
            let layout = LayoutSpec {
                conveyor_a: conveyor_a.unwrap_or(DEFAULT_CONVEYOR),
                conveyor_b: conveyor_b.unwrap_or(DEFAULT_CONVEYOR),
                object_size,
                pick_before_end: c.nonneg("task.pick_before_end", t.pick_before_end),
                place_after_start: c.nonneg("task.place_after_start", t.place_after_start),
                approach_height: c.nonneg("task.approach_height", t.approach_height),
                via: t.via.iter().enumerate().map(|(i, p)| c.point3(&format!("task.via[{i}]"), *p)).collect(),
                tool_speed: c.positive("task.tool_speed", t.tool_speed),
                tool_accel: c.positive("task.tool_accel", t.tool_accel),
                pick_time: c.nonneg("task.pick_time", t.pick_time),
                place_time: c.nonneg("task.place_time", t.place_time),
                tolerance: c.positive("task.tolerance", t.tolerance),
            };
            if layout.pick_before_end > layout.conveyor_a.length() && conveyor_a.is_some() {
                c.issue("task.pick_before_end", Some(fmt_value(layout.pick_before_end)), "is longer than conveyor A");
            }
            if layout.place_after_start > layout.conveyor_b.length() && conveyor_b.is_some() {
                c.issue(
                    "task.place_after_start",
                    Some(fmt_value(layout.place_after_start)),
                    "is longer than conveyor B",
                );
            }
            TaskSpec::PickAndPlace { home, switch, layout: Box::new(layout) }
        }
    };
    if file.output.trace_every == 0 {
        c.issue("output.trace_every", Some("0".into()), "must be >= 1");
    }
    let render = super::render_spec::render(&mut c, &file);
    let tables = file
        .cell
        .tables
        .iter()
        .enumerate()
        .map(|(i, t)| {
            let key = format!("cell.tables[{i}]");
            let position = c.point2(&format!("{key}.position"), t.position);
            for (j, v) in t.size.iter().enumerate() {
                if !(v.is_finite() && (0.05..=10.0).contains(v)) {
                    c.issue(&format!("{key}.size[{j}]"), Some(fmt_value(*v)), "must be between 0.05 and 10 m");
                }
            }
            crate::render::scene::Table {
                position: position.as_vec2(),
                size: DVec3::from_array(t.size).as_vec3(),
                yaw: (c.finite(&format!("{key}.yaw_deg"), t.yaw_deg) as f32).to_radians(),
            }
        })
        .collect();

    if file.name.as_deref().is_some_and(|n| n.trim().is_empty()) {
        c.issue(
            "name",
            file.name.as_ref().map(|n| format!("{n:?}")),
            "must not be empty (it titles the HUD, plots and report)",
        );
    }
    if !c.issues.is_empty() {
        return Err(c.issues);
    }
    let name = file
        .name
        .clone()
        .unwrap_or_else(|| path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default());
    Ok(Scenario {
        name,
        description: file.description.clone().unwrap_or_default(),
        path: path.to_path_buf(),
        base_dir,
        dt,
        duration,
        steps,
        robot,
        controller,
        geometry,
        strategy,
        safety,
        human,
        task,
        trace_every: file.output.trace_every,
        render,
        tables,
        file,
        origin: Default::default(),
    })
}

/// `[safety]`, checked; the stop decelerations are matched to the robot
/// when the world is built.
fn safety(c: &mut Checker, s: &SafetySection) -> SafetySection {
    match &s.stop_decel {
        Some(OneOrMany::One(v)) => {
            c.positive("safety.stop_decel", *v);
        }
        Some(OneOrMany::Many(vs)) => {
            for (i, v) in vs.iter().enumerate() {
                c.positive(&format!("safety.stop_decel[{i}]"), *v);
            }
        }
        None => {}
    }
    c.nonneg("safety.human_speed", s.human_speed);
    c.nonneg("safety.reaction_time", s.reaction_time);
    c.nonneg("safety.intrusion", s.intrusion);
    c.nonneg("safety.sensor_uncertainty", s.sensor_uncertainty);
    c.nonneg("safety.robot_uncertainty", s.robot_uncertainty);
    s.clone()
}

const DEFAULT_CONVEYOR: Conveyor = Conveyor { start: DVec2::ZERO, end: DVec2::X, height: 0.8, width: 0.5, speed: 0.25 };

fn conveyor(c: &mut Checker, key: &str, e: &ConveyorEntry) -> Conveyor {
    let start = c.point2(&format!("{key}.start"), e.start);
    let end = c.point2(&format!("{key}.end"), e.end);
    if (end - start).length() < 0.5 {
        c.issue(&format!("{key}.end"), None, "must be at least 0.5 m from start");
    }
    if !(0.3..=2.0).contains(&e.height) {
        c.issue(&format!("{key}.height"), Some(fmt_value(e.height)), "must be between 0.3 and 2 m");
    }
    if !(0.1..=2.0).contains(&e.width) {
        c.issue(&format!("{key}.width"), Some(fmt_value(e.width)), "must be between 0.1 and 2 m");
    }
    Conveyor { start, end, height: e.height, width: e.width, speed: c.nonneg(&format!("{key}.speed"), e.speed) }
}
