//! The subcommands of the `safecell` binary (one file each, or one per
//! family), and what they share: the failure type and its exit status, the
//! option parsers (so that a malformed `--set`, `--package-path`, `--runs`
//! or image name is a usage error, status 2), scenario loading and the
//! progress bar.

use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::{Duration, Instant};

use clap::Args;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use safecell::error::{ErrorKind, Kind, Remedy};
use safecell::robot::PackageMap;
use safecell::scenario::{BackendSpec, Scenario, ScenarioError, check_override};

pub mod falsify;
pub mod kin;
pub mod paper;
pub mod run;
pub mod serve;
pub mod sweep;
pub mod view;

/// Why a subcommand failed, with the kind that decides the exit status.
#[derive(Debug)]
pub enum Failure {
    /// An error to print (`error: …`, then a hint when there is one).
    Error {
        /// Its kind.
        kind: ErrorKind,
        /// What would mend it.
        remedy: Option<Remedy>,
        /// The error and its causes.
        error: anyhow::Error,
    },
    /// Already reported on stderr, one line per problem (a scenario's
    /// list of invalid values).
    Reported(ErrorKind),
}

impl<E: Kind + std::error::Error + Send + Sync + 'static> From<E> for Failure {
    fn from(e: E) -> Self {
        Failure::Error { kind: e.kind(), remedy: e.remedy(), error: e.into() }
    }
}

impl Failure {
    /// A mistake in how the command was called.
    pub fn usage(message: impl Into<String>) -> Self {
        Failure::Error { kind: ErrorKind::Usage, remedy: None, error: anyhow::anyhow!(message.into()) }
    }

    /// A library error with the option it came from named first
    /// (`--camera: unknown camera …`).
    pub fn of_option(option: &str, e: impl Kind + std::error::Error + Send + Sync + 'static) -> Self {
        let (kind, remedy) = (e.kind(), e.remedy());
        Failure::Error { kind, remedy, error: anyhow::Error::new(e).context(option.to_string()) }
    }

    /// The kind.
    pub fn kind(&self) -> ErrorKind {
        match self {
            Failure::Error { kind, .. } | Failure::Reported(kind) => *kind,
        }
    }
}

/// What a subcommand returns.
pub type Outcome = Result<ExitCode, Failure>;

/// The exit status of a failure: 2 when the call or the machine is at
/// fault (as clap's own usage errors), 1 when an input or an output is.
pub fn exit_status(kind: ErrorKind) -> ExitCode {
    match kind {
        ErrorKind::Usage | ErrorKind::Environment => ExitCode::from(2),
        ErrorKind::Input | ErrorKind::Output => ExitCode::from(1),
    }
}

/// The error and its causes, each cause only once: most messages already
/// name their cause (`FILE: cannot read scenario: No such file ...`).
pub fn error_text(err: &anyhow::Error) -> String {
    let mut text = err.to_string();
    for cause in err.chain().skip(1) {
        let c = cause.to_string();
        if !text.contains(&c) {
            text.push_str(": ");
            text.push_str(&c);
        }
    }
    text
}

/// A remedy in this command line's words (`None` where the command has no
/// option for it).
pub fn remedy_text(remedy: Remedy, command: &str) -> Option<&'static str> {
    match (remedy, command) {
        (Remedy::RunWithoutRendering, "run") => {
            Some("`safecell run --no-render` writes the trace, summary and plots without drawing")
        }
        (Remedy::ResumeSweep, "sweep" | "compare" | "falsify") => Some("add --resume to continue it"),
        _ => None,
    }
}

/// `--trace-format`: the trace's file format (`output.trace_format`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum TraceFormatArg {
    /// trace.csv: text, one line a row.
    Csv,
    /// trace.parquet: Apache Parquet, the same columns, typed and compressed.
    Parquet,
}

impl From<TraceFormatArg> for safecell::scenario::TraceFormatSpec {
    fn from(f: TraceFormatArg) -> Self {
        match f {
            TraceFormatArg::Csv => Self::Csv,
            TraceFormatArg::Parquet => Self::Parquet,
        }
    }
}

/// `--backend`: the graphics API (the scenario's `render.backend` values).
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum BackendArg {
    /// WGPU_BACKEND if set, else Vulkan and GL, best adapter first.
    Auto,
    /// Vulkan only (lavapipe on a machine without a GPU).
    Vulkan,
    /// OpenGL/GLES through EGL only (llvmpipe on a machine without a GPU).
    Gl,
}

impl From<BackendArg> for BackendSpec {
    fn from(b: BackendArg) -> Self {
        match b {
            BackendArg::Auto => BackendSpec::Auto,
            BackendArg::Vulkan => BackendSpec::Vulkan,
            BackendArg::Gl => BackendSpec::Gl,
        }
    }
}

/// `--set` and `--package-path`, shared by the commands that load a
/// scenario.
#[derive(Args, Debug)]
pub struct Overrides {
    /// Override a scenario key, e.g. --set sim.dt=0.005 (VALUE in TOML syntax; repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE", value_parser = parse_set)]
    pub set: Vec<String>,
    /// Resolve package://NAME/ in the robot's URDF to DIR (repeatable; wins over
    /// robot.package_paths and ROS_PACKAGE_PATH).
    #[arg(long = "package-path", value_name = "NAME=DIR", value_parser = parse_package_path)]
    pub package_path: Vec<(String, PathBuf)>,
}

/// Load a scenario with the command line's overrides and package paths,
/// printing its notes (values it accepts but changes, e.g. a latency
/// rounded to whole steps) to stderr; or print every problem (each after
/// `prefix`) and fail with the problem's kind.
pub fn load(path: &Path, overrides: &Overrides, prefix: &str) -> Result<Scenario, Failure> {
    match Scenario::load(path, &overrides.set) {
        Ok(mut scenario) => {
            for note in &scenario.notes {
                eprintln!("note: {note}");
            }
            for (name, dir) in &overrides.package_path {
                scenario.robot.source.packages.insert(name.clone(), dir.clone());
            }
            Ok(scenario)
        }
        Err(e) => {
            for m in e.messages() {
                eprintln!("{prefix}{m}");
            }
            Err(Failure::Reported(e.kind()))
        }
    }
}

/// `out/<scenario file stem>` under `out/` (and `kind/` when given).
pub fn default_out(kind: Option<&str>, scenario: &Path) -> PathBuf {
    let stem = scenario.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_else(|| "run".into());
    let base = PathBuf::from("out");
    match kind {
        Some(k) => base.join(k).join(stem),
        None => base.join(stem),
    }
}

/// `--set KEY=VALUE`: the form is checked here, so that a malformed one is
/// a usage error; the key and value are checked against the scenario.
pub fn parse_set(arg: &str) -> Result<String, String> {
    match check_override(arg) {
        Ok(()) => Ok(arg.to_string()),
        // clap names the option and the value: give the reason only.
        Err(ScenarioError::Override { reason, .. }) => Err(reason),
        Err(other) => Err(other.to_string()),
    }
}

/// `--package-path NAME=DIR`.
pub fn parse_package_path(arg: &str) -> Result<(String, PathBuf), String> {
    // clap shows the value itself.
    PackageMap::parse_entry(arg).map_err(|_| "expected NAME=DIR, both non-empty, e.g. my_robot=./urdf".to_string())
}

/// A count that must be at least 1 (`--runs`).
pub fn parse_count(arg: &str) -> Result<u64, String> {
    match arg.trim().parse::<u64>() {
        Ok(0) => Err("must be at least 1".into()),
        Ok(n) => Ok(n),
        Err(_) => Err("expected a whole number >= 1".into()),
    }
}

/// An image file to write: safecell writes PNG, so the name must say so.
pub fn parse_png_path(arg: &str) -> Result<PathBuf, String> {
    let path = PathBuf::from(arg);
    match path.extension().and_then(|e| e.to_str()) {
        Some(e) if e.eq_ignore_ascii_case("png") => Ok(path),
        _ => Err("images are written as PNG: give a file name ending in .png".into()),
    }
}

/// A finite number.
pub fn parse_finite(arg: &str) -> Result<f64, String> {
    let s = arg.trim();
    s.parse::<f64>().ok().filter(|v| v.is_finite()).ok_or_else(|| format!("\"{s}\" is not a number"))
}

/// A comma-separated list of finite numbers.
pub fn parse_numbers(arg: &str) -> Result<Vec<f64>, String> {
    arg.split(',').map(parse_finite).collect()
}

/// `1 run`, `2 runs`: a count and its noun (English plural in -s).
pub fn count(n: impl Into<u64>, noun: &str) -> String {
    let n = n.into();
    if n == 1 { format!("1 {noun}") } else { format!("{n} {noun}s") }
}

/// A progress bar on stderr, shown only on a terminal and only once the
/// work has taken 400 ms (short runs stay quiet).
pub struct Progress {
    bar: ProgressBar,
    start: Instant,
    shown: bool,
    enabled: bool,
}

impl Progress {
    /// A bar over `total` units with `template` (indicatif's), shown when
    /// `enabled` and stderr is a terminal.
    pub fn new(total: u64, enabled: bool, template: &str) -> Self {
        let bar = ProgressBar::with_draw_target(Some(total), ProgressDrawTarget::hidden());
        bar.set_style(
            ProgressStyle::with_template(template)
                .unwrap_or_else(|_| ProgressStyle::default_bar())
                .progress_chars("=> "),
        );
        Self { bar, start: Instant::now(), shown: false, enabled: enabled && std::io::stderr().is_terminal() }
    }

    /// Show the bar now (a sweep's, whose updates come from its threads).
    pub fn show_now(&mut self) {
        if self.enabled && !self.shown {
            self.bar.set_draw_target(ProgressDrawTarget::stderr());
            self.shown = true;
        }
    }

    /// The bar, to move or label.
    pub fn bar(&mut self) -> &ProgressBar {
        if self.enabled && !self.shown && self.start.elapsed() > Duration::from_millis(400) {
            self.bar.set_draw_target(ProgressDrawTarget::stderr());
            self.shown = true;
        }
        &self.bar
    }

    /// Seconds since the bar was made.
    pub fn elapsed(&self) -> f64 {
        self.start.elapsed().as_secs_f64()
    }

    /// Print a line above the bar.
    pub fn note(&self, line: &str) {
        self.bar.suspend(|| eprintln!("{line}"));
    }

    /// Remove the bar.
    pub fn finish(self) {
        self.bar.finish_and_clear();
    }
}
