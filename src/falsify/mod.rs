//! Falsification: search the co-worker behaviours a scenario allows for the
//! one that is worst for the cell, instead of sampling them at random.
//!
//! ```text
//! FalsifyConfig ─▶ FalsifyPlan (scenario, headless CellModel, Space) ─▶ search (rayon) ─▶ [Evaluation]
//!     each evaluation: u ∈ [0,1]^d ─Space::decode─▶ Behaviour (waypoints) ─CellModel::with_motion─▶ run ─▶ robustness
//!     ─▶ falsify.json, worst.toml (replayed here, to the bit), worst/ (its trace, summary, plots), convergence.png
//! ```
//!
//! * [`space`]: the parameterisation (waypoints, speeds, pauses, a start
//!   delay) and its bounds.
//! * [`search`]: CMA-ES, the cross-entropy method and random sampling.
//! * `journal`: the record of a search in progress, for `--resume`.
//! * `outputs`: the files, the replay and the figures.
//!
//! The robustness of a run is its worst value over the run ([`Objective`]);
//! lower is worse for the cell, and the search minimises it. Every
//! evaluation is a pure function of the plan and its point, so the search
//! is the same with any number of threads, and a resumed one the same as
//! one never interrupted.

mod journal;
mod outputs;
pub mod search;
pub mod space;

use std::path::{Path, PathBuf};
use std::sync::Arc;

use serde::{Deserialize, Serialize};

pub use outputs::{Best, Falsified, FalsifyReport, write_convergence};
pub use space::{Behaviour, Bound, Dimension, Space};

use crate::output::OutputError;
use crate::plots::PlotError;
use crate::scenario::{Scenario, ScenarioError};
use crate::sim::{CellModel, SimError, Summary};
use crate::sweep::SweepError;

/// Why a search failed.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum FalsifyError {
    /// A `--bound` is malformed or leaves the scenario's own values.
    #[error("--bound {arg}: {reason}")]
    Bound {
        /// The argument as given.
        arg: String,
        /// What is wrong.
        reason: String,
    },
    /// The co-worker has nothing to search within.
    #[error(
        "the co-worker (human.motion = \"{motion}\") has no area, speeds or pauses to search: give it \
         human.motion = \"random\" with human.area = {{ min = [x, y], max = [x, y] }}, human.speed_range and \
         human.pause_range, or give the search box yourself with --bound (missing: {missing}), e.g. \
         --bound x=1.5:3 --bound y=-1:1 --bound speed=0.3:1.2"
    )]
    NoArea {
        /// The scenario's motion.
        motion: &'static str,
        /// The groups without bounds.
        missing: String,
    },
    /// Every dimension is fixed.
    #[error("every dimension of the search is fixed (each bound has LO = HI): there is nothing to search")]
    NothingToSearch,
    /// The budget is 0.
    #[error("a search needs a budget of at least 1 episode")]
    NoBudget,
    /// The number of waypoints is out of range.
    #[error("{0} waypoints: a behaviour has 1 to {max} waypoints", max = space::MAX_WAYPOINTS)]
    Waypoints(usize),
    /// The scenario is invalid.
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    /// The cell cannot be built (robot, geometry).
    #[error(transparent)]
    Sim(Box<SimError>),
    /// The optimiser refused its options.
    #[error("the optimiser refused its options: {0}")]
    Optimiser(String),
    /// The thread pool could not start.
    #[error("cannot start {jobs} worker threads: {message}")]
    Threads {
        /// Threads asked for.
        jobs: usize,
        /// Why.
        message: String,
    },
    /// The output folder holds the journal of an interrupted search.
    #[error(
        "{dir} holds an interrupted search ({done} of {total} evaluations finished): resume it, or remove \
         {dir}/{file} to start over",
        dir = dir.display(),
        file = journal::FILE
    )]
    Interrupted {
        /// The folder.
        dir: PathBuf,
        /// Evaluations journaled.
        done: u64,
        /// The budget.
        total: u64,
    },
    /// The journal there belongs to another search, or is malformed.
    #[error("{path}: {reason}", path = path.display())]
    Journal {
        /// File.
        path: PathBuf,
        /// What is wrong.
        reason: String,
    },
    /// The written `worst.toml` did not replay the worst case to the bit.
    #[error(
        "{path}: replaying the worst case gave {objective} = {got:e}, the search had {expected:e}: this is \
         a bug in safecell, please report it",
        path = path.display()
    )]
    Replay {
        /// The scenario written.
        path: PathBuf,
        /// The objective.
        objective: &'static str,
        /// The search's value.
        expected: f64,
        /// The replay's.
        got: f64,
    },
    /// The folder is locked, or its lock failed.
    #[error(transparent)]
    Folder(#[from] SweepError),
    /// The replay run failed.
    #[error(transparent)]
    Run(Box<crate::runner::RunError>),
    /// Writing failed.
    #[error(transparent)]
    Output(#[from] OutputError),
    /// Plotting failed.
    #[error(transparent)]
    Plot(#[from] PlotError),
}

impl crate::error::Kind for FalsifyError {
    fn kind(&self) -> crate::error::ErrorKind {
        use crate::error::ErrorKind;
        match self {
            FalsifyError::Bound { .. }
            | FalsifyError::NothingToSearch
            | FalsifyError::NoBudget
            | FalsifyError::Waypoints(_)
            | FalsifyError::Interrupted { .. } => ErrorKind::Usage,
            FalsifyError::NoArea { .. } | FalsifyError::Journal { .. } => ErrorKind::Input,
            FalsifyError::Scenario(e) => e.kind(),
            FalsifyError::Sim(e) => e.kind(),
            FalsifyError::Folder(e) => e.kind(),
            FalsifyError::Run(e) => e.kind(),
            FalsifyError::Optimiser(_) | FalsifyError::Replay { .. } | FalsifyError::Output(_) => ErrorKind::Output,
            FalsifyError::Threads { .. } => ErrorKind::Environment,
            FalsifyError::Plot(e) => e.kind(),
        }
    }

    fn remedy(&self) -> Option<crate::error::Remedy> {
        matches!(self, FalsifyError::Interrupted { .. }).then_some(crate::error::Remedy::ResumeSweep)
    }
}

impl From<SimError> for FalsifyError {
    fn from(e: SimError) -> Self {
        match e {
            SimError::Scenario(s) => FalsifyError::Scenario(s),
            other => FalsifyError::Sim(Box::new(other)),
        }
    }
}

/// What a run's robustness is: its worst value over the run, in metres;
/// lower is worse for the cell.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Objective {
    /// The smallest ISO/TS 15066 separation margin d_min − S_p (negative:
    /// S_p was violated).
    SsmMargin,
    /// The smallest distance d_min, floored at 0: falsified at contact,
    /// where every collision counts the same.
    DMin,
    /// The smallest signed distance: positive while apart, minus the
    /// penetration depth in contact, so the search goes on past contact to
    /// the deepest collision (capsule geometry; meshes give 0 in contact).
    CollisionDepth,
}

impl Objective {
    /// Every objective.
    pub const ALL: [Objective; 3] = [Objective::SsmMargin, Objective::DMin, Objective::CollisionDepth];

    /// Its name on the command line and in files.
    pub fn name(self) -> &'static str {
        match self {
            Objective::SsmMargin => "ssm_margin",
            Objective::DMin => "d_min",
            Objective::CollisionDepth => "collision_depth",
        }
    }

    /// The objective named `name`.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|o| o.name() == name)
    }

    /// The robustness of a run (m).
    pub fn of(self, s: &Summary) -> f64 {
        match self {
            Objective::SsmMargin => s.worst_ssm_margin_m,
            Objective::DMin => s.min_distance_m.max(0.0),
            Objective::CollisionDepth => s.min_distance_m,
        }
    }
}

/// How to search.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Method {
    /// CMA-ES with restarts.
    Cmaes,
    /// The cross-entropy method with restarts.
    Cem,
    /// Uniform random sampling (the Monte Carlo baseline).
    Random,
}

impl Method {
    /// Every method.
    pub const ALL: [Method; 3] = [Method::Cmaes, Method::Cem, Method::Random];

    /// Its name on the command line and in files.
    pub fn name(self) -> &'static str {
        match self {
            Method::Cmaes => "cmaes",
            Method::Cem => "cem",
            Method::Random => "random",
        }
    }

    /// The method named `name`.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|m| m.name() == name)
    }
}

/// What to search.
#[derive(Debug, Clone, PartialEq)]
pub struct FalsifyConfig {
    /// The scenario file.
    pub scenario: PathBuf,
    /// `--set KEY=VALUE`, applied before anything else.
    pub overrides: Vec<String>,
    /// `--package-path NAME=DIR` for the robot's URDF.
    pub packages: Vec<(String, PathBuf)>,
    /// Episodes to run (≥ 1).
    pub budget: u64,
    /// The robustness minimised.
    pub objective: Objective,
    /// The optimiser.
    pub method: Method,
    /// Seed of the search.
    pub seed: u64,
    /// Worker threads (0: one per core).
    pub jobs: usize,
    /// Waypoints per behaviour.
    pub waypoints: usize,
    /// Bounds over the scenario's own.
    pub bounds: Vec<Bound>,
}

/// What identifies a search: a journal resumes only the same one.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FalsifyMeta {
    /// safecell's version.
    pub safecell_version: String,
    /// The scenario file.
    pub scenario_file: String,
    /// Its display name.
    pub scenario_name: String,
    /// FNV-1a of its text.
    pub scenario_fingerprint: String,
    /// `--set` arguments.
    pub set: Vec<String>,
    /// The objective.
    pub objective: Objective,
    /// The method.
    pub method: Method,
    /// Episodes.
    pub budget: u64,
    /// Seed.
    pub seed: u64,
    /// Waypoints per behaviour.
    pub waypoints: usize,
    /// Every dimension and its bounds (fixed ones with lo = hi).
    pub dimensions: Vec<Dimension>,
    /// Simulated time of an episode (s).
    pub duration_s: f64,
}

/// The figures of one evaluated behaviour.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Figures {
    /// The objective's value (m).
    pub robustness: f64,
    /// Smallest signed distance (m).
    pub min_distance_m: f64,
    /// Smallest margin d_min − S_p (m).
    pub worst_ssm_margin_m: f64,
    /// Time with d_min < S_p (s).
    pub time_below_sp_s: f64,
    /// Steps with d_min ≤ 0.
    pub collision_steps: u64,
    /// Objects placed.
    pub cycles_completed: u32,
}

/// One evaluation of the search, in order.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Evaluation {
    /// Index, from 0.
    pub eval: u64,
    /// The optimiser's generation.
    pub generation: u32,
    /// Its restart.
    pub restart: u32,
    /// What the run gave.
    #[serde(flatten)]
    pub figures: Figures,
    /// The value of every dimension ([`FalsifyMeta::dimensions`], in order).
    pub params: Vec<f64>,
}

/// A validated search, ready to run.
#[derive(Debug, Clone)]
pub struct FalsifyPlan {
    config: FalsifyConfig,
    text: String,
    model: Arc<CellModel>,
    space: Space,
    meta: FalsifyMeta,
}

impl FalsifyPlan {
    /// Read the scenario, build the cell and the space, and check the
    /// bounds, before anything runs.
    pub fn new(config: FalsifyConfig) -> Result<Self, FalsifyError> {
        if config.budget == 0 {
            return Err(FalsifyError::NoBudget);
        }
        let path = &config.scenario;
        let text = std::fs::read_to_string(path)
            .map_err(|source| FalsifyError::Scenario(ScenarioError::Read { path: path.clone(), source }))?;
        let mut scenario = Scenario::from_str(&text, path, &config.overrides)?;
        for (name, dir) in &config.packages {
            scenario.robot.source.packages.insert(name.clone(), dir.clone());
        }
        let space = Space::new(&scenario.humans[0], config.waypoints, &config.bounds)?;
        if space.dim() == 0 {
            return Err(FalsifyError::NothingToSearch);
        }
        let model = CellModel::headless(&scenario)?;
        let meta = FalsifyMeta {
            safecell_version: env!("CARGO_PKG_VERSION").to_string(),
            scenario_file: path.display().to_string(),
            scenario_name: scenario.name.clone(),
            scenario_fingerprint: crate::sweep::plan::fingerprint(&text),
            set: config.overrides.clone(),
            objective: config.objective,
            method: config.method,
            budget: config.budget,
            seed: config.seed,
            waypoints: config.waypoints,
            dimensions: space.dimensions().to_vec(),
            duration_s: scenario.steps as f64 * scenario.dt,
        };
        Ok(Self { config, text, model: Arc::new(model), space, meta })
    }

    /// What identifies this search.
    pub fn meta(&self) -> &FalsifyMeta {
        &self.meta
    }

    /// The space searched.
    pub fn space(&self) -> &Space {
        &self.space
    }

    /// The cell every evaluation shares.
    pub fn model(&self) -> &CellModel {
        &self.model
    }

    /// The cell with the co-worker walking `behaviour`.
    pub fn model_for(&self, behaviour: &Behaviour) -> CellModel {
        self.model.with_motion(behaviour.motion(), self.space.gait(behaviour))
    }

    /// Run the behaviour at `u` (a point of the unit cube, one coordinate
    /// per searched dimension) and return its figures, and the wall time of
    /// its simulation (s).
    pub fn evaluate(&self, u: &[f64]) -> (Figures, f64) {
        let behaviour = self.space.decode(u);
        let s = crate::runner::simulate_model(Arc::new(self.model_for(&behaviour)));
        (figures(self.config.objective, &s), s.wall_time_s)
    }

    /// Worker threads to use.
    fn jobs(&self) -> usize {
        if self.config.jobs == 0 {
            std::thread::available_parallelism().map_or(1, |n| n.get())
        } else {
            self.config.jobs
        }
    }

    /// The scenario's text, `path` and the search's `--set`/`--package-path`.
    fn source(&self) -> (&str, &Path, &FalsifyConfig) {
        (&self.text, &self.config.scenario, &self.config)
    }
}

/// The figures of a run under `objective`.
pub fn figures(objective: Objective, s: &Summary) -> Figures {
    Figures {
        robustness: objective.of(s),
        min_distance_m: s.min_distance_m,
        worst_ssm_margin_m: s.worst_ssm_margin_m,
        time_below_sp_s: s.time_below_sp_s,
        collision_steps: s.collision_steps,
        cycles_completed: s.cycles_completed,
    }
}
