//! Scenarios: TOML files that describe one run (time base, robot,
//! controller, co-worker, task, outputs).
//!
//! [`Scenario::load`] reads a file, applies `--set KEY=VALUE` overrides,
//! checks it against the file format (`schema`, private: unknown keys rejected) and
//! validates every value (`validate`, into the plain types of [`spec`] and
//! [`render_spec`]). Errors name the file, the key and
//! the reason — `scenarios/x.toml: controller.d0 = -1: must be > 0 (line 12)`
//! — and TOML syntax errors give line and column. All problems found are
//! reported together.

pub mod render_spec;
pub mod replay;
mod schema;
mod source;
pub mod spec;
mod validate;

use std::fmt;
use std::path::{Path, PathBuf};

pub use render_spec::{
    BackendSpec, CameraPreset, CameraSpec, EncoderSpec, OverlaySpec, RenderSpec, TableSpec, TraceFormatSpec,
};
pub use spec::{HomePose, HumanSpec, PerJoint, PerceptionSpec, RobotSpec, SafetySpec, SensorSpec, TaskSpec};

use crate::control::{FieldParams, Strategy, StrategyKind, StrategyParams};
use crate::geometry::GeometryLevel;

/// A validated scenario.
#[derive(Debug, Clone, PartialEq)]
pub struct Scenario {
    /// Display name.
    pub name: String,
    /// Free text.
    pub description: String,
    /// The file it came from.
    pub path: PathBuf,
    /// Directory that relative paths in the file are taken from.
    pub base_dir: PathBuf,
    /// Control period (s).
    pub dt: f64,
    /// Simulated time (s).
    pub duration: f64,
    /// Number of control steps, `round(duration / dt)`.
    pub steps: u64,
    /// Robot.
    pub robot: RobotSpec,
    /// Potential-field gains (`controller.null_space_gain` 0 when the file
    /// leaves it to the robot: see [`Scenario::null_space_gain`]).
    pub controller: FieldParams,
    /// `controller.null_space_gain` as the file gives it; `None`: 1 for arms
    /// with more than 6 actuated joints, 0 otherwise (decided when the
    /// robot is loaded).
    pub null_space_gain: Option<f64>,
    /// Distance geometry level.
    pub geometry: GeometryLevel,
    /// Avoidance strategy.
    pub strategy: StrategyKind,
    /// The parameters of every strategy.
    pub strategies: StrategyParams,
    /// SSM monitoring parameters.
    pub safety: SafetySpec,
    /// The co-workers, in file order (at least one): `[human]` is one,
    /// `[[human]]` lists several. The first is the one a remote client
    /// calls `/Bill`, the viewer moves and `falsify` searches.
    pub humans: Vec<HumanSpec>,
    /// Task.
    pub task: TaskSpec,
    /// Trace decimation (every k-th step).
    pub trace_every: u32,
    /// The trace's file format (`output.trace_format`).
    pub trace_format: TraceFormatSpec,
    /// Rendering.
    pub render: RenderSpec,
    /// Tables and stands to draw (`[[cell.tables]]`).
    pub tables: Vec<TableSpec>,
    /// The cell's sensors (`[[sensor]]`; none: the controller knows the
    /// co-worker exactly).
    pub sensors: Vec<SensorSpec>,
    /// What the perception pipeline does (`[perception]`).
    pub perception: PerceptionSpec,
    /// What the loader adjusted and says so, e.g. a sensor latency rounded
    /// to the step: not errors, but worth a line (the CLI prints them).
    pub notes: Vec<Issue>,
    /// The file's text and the keys `--set` overrode, to locate later
    /// problems (those that need the robot) the same way as parse errors.
    origin: Origin,
}

#[derive(Debug, Clone, Default, PartialEq)]
struct Origin {
    text: String,
    overridden: Vec<String>,
}

impl Origin {
    fn locate(&self, path: &Path, mut issues: Vec<Issue>) -> ScenarioError {
        self.annotate(&mut issues);
        // Report in file order; keys not written in the file last.
        issues.sort_by_key(|i| i.line.unwrap_or(usize::MAX));
        ScenarioError::Invalid { path: path.into(), issues }
    }

    /// Give each issue its line, or mark it as overridden.
    fn annotate(&self, issues: &mut [Issue]) {
        for issue in issues {
            if self.overridden.iter().any(|k| source::same_or_inside(&issue.key, k)) {
                issue.set_by = Some("--set");
            } else {
                issue.line = source::line_of_key_or_parent(&self.text, &issue.key);
            }
        }
    }
}

/// One problem with a scenario.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Issue {
    /// Dotted key, e.g. `controller.d0` or `human.waypoints[1].speed`.
    pub key: String,
    /// The offending value as written, when there is one.
    pub value: Option<String>,
    /// What is wrong.
    pub reason: String,
    /// Line in the file, when the key is written there.
    pub line: Option<usize>,
    /// The command-line option the value came from (`--set`, or `--vary`
    /// in a sweep), or `None` when it is the file's.
    pub set_by: Option<&'static str>,
}

impl fmt::Display for Issue {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match &self.value {
            Some(v) => write!(f, "{} = {}: {}", self.key, v, self.reason)?,
            None => write!(f, "{}: {}", self.key, self.reason)?,
        }
        if let Some(option) = self.set_by {
            write!(f, " (set by {option})")
        } else if let Some(line) = self.line {
            write!(f, " (line {line})")
        } else {
            Ok(())
        }
    }
}

/// Why a scenario could not be loaded.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ScenarioError {
    /// The file could not be read.
    #[error("{path}: cannot read scenario: {source}", path = path.display())]
    Read {
        /// File.
        path: PathBuf,
        /// Cause.
        source: std::io::Error,
    },
    /// The file is not valid TOML.
    #[error("{path}:{line}:{column}: TOML syntax error: {message}", path = path.display())]
    Syntax {
        /// File.
        path: PathBuf,
        /// 1-based line.
        line: usize,
        /// 1-based column.
        column: usize,
        /// Parser message.
        message: String,
    },
    /// A `--set` argument is malformed.
    #[error("--set {arg}: {reason}")]
    Override {
        /// The argument as given.
        arg: String,
        /// What is wrong.
        reason: String,
    },
    /// One or more values are invalid.
    #[error("{}", list(path, issues))]
    Invalid {
        /// File.
        path: PathBuf,
        /// Every problem found.
        issues: Vec<Issue>,
    },
}

impl crate::error::Kind for ScenarioError {
    fn kind(&self) -> crate::error::ErrorKind {
        match self {
            ScenarioError::Override { .. } => crate::error::ErrorKind::Usage,
            ScenarioError::Read { .. } | ScenarioError::Syntax { .. } | ScenarioError::Invalid { .. } => {
                crate::error::ErrorKind::Input
            }
        }
    }
}

fn list(path: &Path, issues: &[Issue]) -> String {
    let lines: Vec<String> = issues.iter().map(|i| format!("{}: {i}", path.display())).collect();
    lines.join("\n")
}

impl ScenarioError {
    /// The individual problems (one for syntax and read errors).
    pub fn messages(&self) -> Vec<String> {
        match self {
            ScenarioError::Invalid { path, issues } => {
                issues.iter().map(|i| format!("{}: {i}", path.display())).collect()
            }
            other => vec![other.to_string()],
        }
    }

    /// Say that the values of `keys` (and of keys inside them) came from
    /// the command-line `option` (e.g. a sweep's `--vary`), not the file.
    pub fn set_by(mut self, keys: &[&str], option: &'static str) -> Self {
        if let ScenarioError::Invalid { issues, .. } = &mut self {
            for issue in issues.iter_mut().filter(|i| keys.iter().any(|k| source::same_or_inside(&i.key, k))) {
                issue.set_by = Some(option);
                issue.line = None;
            }
        }
        self
    }
}

/// Check the form of one `KEY=VALUE` override without a scenario (the
/// key's syntax, and a VALUE that starts like an array, table or quoted
/// string must parse as TOML); whether the key exists is checked on load.
pub fn check_override(arg: &str) -> Result<(), ScenarioError> {
    // `KEY.*.REST` needs the scenario's array: check its form as entry 0's.
    let form = match arg.split_once('=') {
        // `KEY.N` (an array's entry N) needs the scenario's array: check
        // the form as KEY's.
        Some((key, value))
            if key.rsplit_once('.').is_some_and(|(head, n)| !head.is_empty() && n.trim().parse::<usize>().is_ok()) =>
        {
            let head = key.rsplit_once('.').map_or(key, |(head, _)| head);
            return check_override(&format!("{head}={value}"));
        }
        Some((key, value)) if key.split('.').any(|p| p.trim() == "*") => {
            let mut parts: Vec<&str> = key.split('.').collect();
            if parts.len() > 1 && parts[..parts.len() - 1].iter().filter(|p| p.trim() == "*").count() == 1 {
                parts.iter_mut().filter(|p| p.trim() == "*").for_each(|p| *p = "0");
            }
            format!("{}={value}", parts.join("."))
        }
        _ => arg.to_string(),
    };
    source::apply_override(&mut toml::Table::new(), &form).map(|_| ())
}

/// The file's text as a TOML table, or its syntax error (line and column).
fn parse_table(text: &str, path: &Path) -> Result<toml::Table, ScenarioError> {
    toml::from_str(text).map_err(|e| {
        let (line, column) = e.span().map_or((1, 1), |s| source::line_col(text, s.start));
        ScenarioError::Syntax { path: path.into(), line, column, message: e.message().trim().to_string() }
    })
}

impl Scenario {
    /// Load and validate a scenario file, applying `overrides` (each
    /// `KEY=VALUE`, VALUE in TOML syntax; bare words are strings).
    pub fn load(path: &Path, overrides: &[String]) -> Result<Self, ScenarioError> {
        let text = std::fs::read_to_string(path).map_err(|source| ScenarioError::Read { path: path.into(), source })?;
        Self::from_str(&text, path, overrides)
    }

    /// [`Scenario::load`] from text; `path` names the file in messages and
    /// anchors relative paths.
    pub fn from_str(text: &str, path: &Path, overrides: &[String]) -> Result<Self, ScenarioError> {
        let mut table = parse_table(text, path)?;
        let mut overridden = Vec::new();
        for arg in overrides {
            overridden.push(source::apply_override(&mut table, arg)?);
        }
        let origin = Origin { text: text.to_string(), overridden };
        let locate = |issues: Vec<Issue>| origin.locate(path, issues);
        let file: schema::ScenarioFile = match serde_path_to_error::deserialize(toml::Value::Table(table.clone())) {
            Ok(f) => f,
            Err(e) => {
                let key = e.path().to_string();
                let reason = source::explain_serde(e.inner().to_string().trim());
                let value = source::value_at(&table, &key);
                return Err(locate(vec![Issue { key, value, reason, line: None, set_by: None }]));
            }
        };
        let mut scenario = validate::validate(file, path).map_err(locate)?;
        origin.annotate(&mut scenario.notes);
        scenario.origin = origin;
        Ok(scenario)
    }

    /// The avoidance strategy with its parameters.
    pub fn strategy(&self) -> Strategy {
        self.strategies.strategy(self.strategy)
    }

    /// A problem with one key found after loading (e.g. one that needs the
    /// robot), reported like the loader's own: with its line, or marked as
    /// coming from `--set`.
    pub fn invalid(&self, key: &str, value: Option<String>, reason: impl Into<String>) -> ScenarioError {
        let issue = Issue { key: key.to_string(), value, reason: reason.into(), line: None, set_by: None };
        self.origin.locate(&self.path, vec![issue])
    }
}
