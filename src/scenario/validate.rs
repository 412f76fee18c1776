//! From the file's schema to a validated [`Scenario`]: every range check,
//! every key that a motion or task needs, every key it does not use. One
//! function per section; `[human]` and `[task]` have files of their own,
//! `[render]` and the cameras are in `render_spec.rs`.

mod human;
mod sensor;
mod task;

use std::path::{Path, PathBuf};

use super::schema::{ControllerSection, Gain3, OneOrMany, RobotSection, SafetySection, ScenarioFile, SsmMonitor};
use super::spec::{PerJoint, RobotSpec, SafetySpec};
use super::{Issue, Scenario};
use crate::control::{FieldParams, SsmScaling, StrategyKind, StrategyParams};
use crate::geometry::GeometryLevel;
use crate::math::{DVec2, DVec3};
use crate::robot::{PackageMap, RobotSource};

pub(crate) struct Checker {
    pub issues: Vec<Issue>,
    /// What the loader adjusted and says so (not errors).
    pub notes: Vec<Issue>,
}

pub(crate) fn fmt_value(v: f64) -> String {
    format!("{v}")
}

impl Checker {
    pub fn new() -> Self {
        Self { issues: Vec::new(), notes: Vec::new() }
    }

    /// Say something about a key that is not an error (e.g. a value
    /// rounded to the step).
    pub fn note(&mut self, key: &str, value: Option<String>, reason: impl Into<String>) {
        self.notes.push(Issue { key: key.to_string(), value, reason: reason.into(), line: None, set_by: None });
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

    pub fn require<T: Clone>(&mut self, key: &str, v: &Option<T>, context: &str) -> Option<T> {
        if v.is_none() {
            self.issue(key, None, format!("is required when {context}"));
        }
        v.clone()
    }

    pub fn unused<T>(&mut self, key: &str, v: &Option<T>, used_by: &str) {
        if v.is_some() {
            self.issue(key, None, format!("is only used by {used_by}"));
        }
    }
}

/// Validate a parsed file. `path` is the scenario file (names it in
/// messages and anchors relative paths).
pub(crate) fn validate(file: ScenarioFile, path: &Path) -> Result<Scenario, Vec<Issue>> {
    // (`Scenario::notes` are kept only when the scenario loads.)
    let mut c = Checker::new();
    let (dt, duration, steps) = time_base(&mut c, &file);
    let base_dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
    let robot = robot(&mut c, &file.robot, &base_dir);
    let Controller { gains: controller, geometry, strategy, strategies } = controller(&mut c, &file.controller);
    let safety = safety(&mut c, &file.safety);
    let humans = coworkers(&mut c, &file.human);
    let task = task::task(&mut c, &file.task, controller.d0);
    if file.output.trace_every == 0 {
        c.issue("output.trace_every", Some("0".into()), "must be >= 1");
    }
    let sensors = sensor::sensors(&mut c, &file.sensor, dt);
    let perception = sensor::perception(&mut c, &file.perception);
    let render = super::render_spec::render(&mut c, &file);
    let tables = super::render_spec::tables(&mut c, &file);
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
        null_space_gain: file.controller.null_space_gain,
        geometry,
        strategy,
        strategies,
        safety,
        humans,
        task,
        trace_every: file.output.trace_every,
        trace_format: file.output.trace_format,
        render,
        tables,
        sensors,
        perception,
        notes: c.notes,
        origin: Default::default(),
    })
}

/// The most co-workers a cell may hold (each has its own trace columns
/// and shirt colour).
pub(crate) const MAX_COWORKERS: usize = 8;

/// `[human]` or `[[human]]`: every co-worker, the i-th random walk seeded
/// by default with [`crate::human::coworker_seed`]`(1, i)`.
fn coworkers(c: &mut Checker, entries: &crate::scenario::schema::HumanEntries) -> Vec<crate::scenario::HumanSpec> {
    let entries = entries.entries();
    if entries.is_empty() {
        c.issue("human", None, "lists no co-worker: give at least one [[human]] entry (or one [human] table)");
    } else if entries.len() > MAX_COWORKERS {
        c.issue("human", None, format!("lists {} co-workers; a cell holds at most {MAX_COWORKERS}", entries.len()));
    }
    entries
        .iter()
        .enumerate()
        .map(|(i, (prefix, h))| human::human(c, prefix, h, crate::human::coworker_seed(1, i)))
        .collect()
}

/// `[sim]`: dt, duration and the number of steps.
fn time_base(c: &mut Checker, file: &ScenarioFile) -> (f64, f64, u64) {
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
    (dt, duration, steps)
}

/// A number or a list of numbers, each checked to be > 0.
fn per_joint_positive(c: &mut Checker, key: &str, v: &OneOrMany) -> PerJoint {
    match v {
        OneOrMany::One(v) => PerJoint::All(c.positive(key, *v)),
        OneOrMany::Many(vs) => {
            PerJoint::Each(vs.iter().enumerate().map(|(i, v)| c.positive(&format!("{key}[{i}]"), *v)).collect())
        }
    }
}

/// `[robot]`.
fn robot(c: &mut Checker, r: &RobotSection, base_dir: &Path) -> RobotSpec {
    if r.model.trim().is_empty() {
        c.issue("robot.model", Some("\"\"".into()), "must name a URDF file or builtin:NAME");
    }
    let mut packages = PackageMap::from_env();
    for (name, dir) in &r.package_paths {
        let dir = PathBuf::from(dir);
        packages.insert(name.clone(), if dir.is_absolute() { dir } else { base_dir.join(dir) });
    }
    let tcp_offset = c.point3("robot.tcp_offset", r.tcp_offset);
    RobotSpec {
        source: RobotSource {
            model: r.model.clone(),
            base_link: r.base_link.clone(),
            tip_link: r.tip_link.clone(),
            packages,
        },
        tcp_offset,
        max_joint_accel: per_joint_positive(c, "robot.max_joint_accel", &r.max_joint_accel),
        drive_time_constant: c.nonneg("robot.drive_time_constant", r.drive_time_constant),
        base: r.base.as_ref().map_or(crate::math::DAffine3::IDENTITY, |b| {
            let p = c.point3("robot.base.position", b.position);
            let yaw = c.finite("robot.base.yaw_deg", b.yaw_deg).to_radians();
            crate::math::DAffine3::from_translation(p) * crate::math::DAffine3::from_rotation_z(yaw)
        }),
        pedestal: r.pedestal.as_ref().map(|p| pedestal(c, p, r.base.as_ref().map_or(0.0, |b| b.position[2]))),
        max_tcp_accel: r.max_tcp_accel.map(|a| c.positive("robot.max_tcp_accel", a)),
    }
}

/// `robot.pedestal` under a base frame `base_z` m above the floor.
fn pedestal(c: &mut Checker, p: &super::schema::Pedestal, base_z: f64) -> (f64, f64) {
    let radius = c.positive("robot.pedestal.radius", p.radius);
    let height = match p.height {
        Some(h) => c.positive("robot.pedestal.height", h),
        None if base_z > 0.0 => base_z,
        None => {
            c.issue(
                "robot.pedestal",
                None,
                "stands on the floor with no height: give robot.pedestal.height, or raise the robot with \
                 robot.base = { position = [x, y, z] }",
            );
            0.0
        }
    };
    if height.is_finite() && base_z.is_finite() && height > base_z + 1e-9 {
        c.issue(
            "robot.pedestal.height",
            Some(fmt_value(height)),
            format!(
                "reaches {:.3} m below the floor (robot.base.position's z is {}); give at most {}",
                height - base_z,
                fmt_value(base_z),
                fmt_value(base_z)
            ),
        );
    }
    (height, radius)
}

/// What `[controller]` sets.
struct Controller {
    gains: FieldParams,
    geometry: GeometryLevel,
    strategy: StrategyKind,
    strategies: StrategyParams,
}

/// `[controller]`.
fn controller(c: &mut Checker, k: &ControllerSection) -> Controller {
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
    let gains = FieldParams {
        kp: gain(c, "controller.kp", &k.kp, true),
        ki: gain(c, "controller.ki", &k.ki, false),
        kp_rot: c.nonneg("controller.kp_rot", k.kp_rot),
        lambda: c.positive("controller.lambda", k.lambda),
        k_rep: c.nonneg("controller.k_rep", k.k_rep),
        d0: c.positive("controller.d0", k.d0),
        f_rep_max: c.positive("controller.f_rep_max", k.f_rep_max),
        integral_limit: c.nonneg("controller.integral_limit", k.integral_limit),
        max_tcp_speed: c.positive("controller.max_tcp_speed", k.max_tcp_speed),
        // Resolved against the robot's joint count when the cell is built
        // (`Scenario::null_space_gain` keeps what the file says).
        null_space_gain: k.null_space_gain.map_or(0.0, |g| c.nonneg("controller.null_space_gain", g)),
    };
    // Every strategy's keys are checked, whichever is chosen: a wrong value
    // should not wait for the strategy to change.
    let strategies = StrategyParams {
        ssm_scaling: SsmScaling {
            slow_band: c.positive("controller.ssm_slow_band", k.ssm_slow_band),
            resume_margin: c.nonneg("controller.ssm_resume_margin", k.ssm_resume_margin),
        },
        predict_time: c.nonneg("controller.predict_time", k.predict_time),
    };
    Controller { gains, geometry: k.geometry, strategy: k.strategy, strategies }
}

/// `[safety]`, checked; the stop decelerations are matched to the robot
/// when the cell is built.
fn safety(c: &mut Checker, s: &SafetySection) -> SafetySpec {
    SafetySpec {
        stop_decel: s.stop_decel.as_ref().map(|v| per_joint_positive(c, "safety.stop_decel", v)),
        human_speed: c.nonneg("safety.human_speed", s.human_speed),
        reaction_time: c.nonneg("safety.reaction_time", s.reaction_time),
        intrusion: c.nonneg("safety.intrusion", s.intrusion),
        sensor_uncertainty: c.nonneg("safety.sensor_uncertainty", s.sensor_uncertainty),
        robot_uncertainty: c.nonneg("safety.robot_uncertainty", s.robot_uncertainty),
        every_link: s.monitor == SsmMonitor::EveryLink,
    }
}
