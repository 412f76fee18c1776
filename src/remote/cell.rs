//! The cell a remote client drives: a model and its state, the joint
//! targets the client set, the simulation state (stopped, running,
//! paused), stepping, and the run's trace and summary.
//!
//! What a client reads between steps is the cell as the next step will
//! measure it ([`crate::sim::sense`]): after n steps, time n·dt, the robot
//! at q_n, the co-worker at t_n, the distance between them. That is row n
//! of the trace a `run` of the same scenario writes, bit for bit.

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::Instant;

use super::tree::Tree;
use crate::geometry::DistanceQuery;
use crate::output::OutputError;
use crate::runner::RunFiles;
use crate::scenario::Scenario;
use crate::sim::{CellModel, CellState, CommandSource, Scratch, Sensed, SimError, Summary, sense, step};

/// Who commands the joints.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ControllerMode {
    /// The client: a joint it sets a target for follows that target; the
    /// built-in controller commands the others.
    #[default]
    Client,
    /// safecell's own controller, always: the client observes (joint
    /// targets are refused).
    Builtin,
}

/// CoppeliaSim's simulation states (`sim.simulation_*`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SimulationState {
    /// `simulation_stopped` (0).
    Stopped,
    /// `simulation_advancing_running` (0x11).
    Running,
    /// `simulation_paused` (0x08).
    Paused,
}

impl SimulationState {
    /// CoppeliaSim's code of the state.
    pub fn code(self) -> i64 {
        match self {
            SimulationState::Stopped => 0x00,
            SimulationState::Running => 0x11,
            SimulationState::Paused => 0x08,
        }
    }
}

/// What a client asked a joint to do.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Target {
    /// Nothing: the built-in controller commands it.
    None,
    /// Move at this velocity (rad/s or m/s).
    Velocity(f64),
    /// Go to this position (rad or m), braking in time at the joint's
    /// acceleration limit.
    Position(f64),
}

/// Most simulated time spent catching up with the wall clock in one go (s),
/// in real-time mode.
const MAX_CATCH_UP: f64 = 0.25;

/// The remote session's cell.
#[derive(Debug)]
pub struct RemoteCell {
    pub(super) model: Arc<CellModel>,
    pub(super) state: CellState,
    scratch: Scratch,
    sensed: Sensed,
    sensed_for: Option<u64>,
    pub(super) query: DistanceQuery,
    pub(super) tree: Tree,
    pub(super) targets: Vec<Target>,
    overrides: Vec<Option<f64>>,
    pub(super) mode: ControllerMode,
    pub(super) simulation: SimulationState,
    pub(super) stepping: u32,
    out_dir: PathBuf,
    trace_every: u32,
    trace_format: crate::output::TraceFormat,
    files: Option<(RunFiles, Instant)>,
    realtime: Option<(Instant, f64)>,
    published: Vec<Summary>,
}

impl RemoteCell {
    /// The cell of `scenario`, stopped; runs write their trace and summary
    /// into `out_dir`.
    pub fn new(scenario: &Scenario, out_dir: &Path, mode: ControllerMode) -> Result<Self, SimError> {
        let model = Arc::new(CellModel::from_scenario(scenario)?);
        let state = CellState::initial(&model);
        let n = model.robot().dof();
        Ok(Self {
            scratch: Scratch::new(&model),
            sensed: Sensed::new(&model),
            sensed_for: None,
            query: DistanceQuery::new(model.geometry(), model.initial_settings().geometry),
            tree: Tree::new(model.robot(), model.humans().len()),
            targets: vec![Target::None; n],
            overrides: vec![None; n],
            mode,
            simulation: SimulationState::Stopped,
            stepping: 0,
            out_dir: out_dir.to_path_buf(),
            trace_every: scenario.trace_every,
            trace_format: crate::runner::trace_format(scenario),
            files: None,
            realtime: None,
            published: Vec::new(),
            state,
            model,
        })
    }

    /// The model.
    pub fn model(&self) -> &CellModel {
        &self.model
    }

    /// The state.
    pub fn state(&self) -> &CellState {
        &self.state
    }

    /// The simulation state.
    pub fn simulation(&self) -> SimulationState {
        self.simulation
    }

    /// Simulated time (s): the time the next step starts at.
    pub fn time(&self) -> f64 {
        self.state.steps_taken() as f64 * self.model.dt()
    }

    /// The summaries of the runs published so far (one per stop).
    pub fn published(&self) -> &[Summary] {
        &self.published
    }

    /// The cell as the next step will measure it.
    pub fn sensed(&mut self) -> &Sensed {
        let k = self.state.steps_taken();
        if self.sensed_for != Some(k) {
            sense(&self.model, &self.state, &mut self.scratch, &mut self.sensed);
            self.sensed_for = Some(k);
        }
        &self.sensed
    }

    /// The state changed without a step (a joint set, a reset): read it
    /// again next time.
    pub(super) fn invalidate(&mut self) {
        self.sensed_for = None;
    }

    /// `startSimulation`: from stopped, a new run (its trace and summary
    /// started in the output folder); from paused, running again.
    pub fn start(&mut self) -> Result<(), OutputError> {
        match self.simulation {
            SimulationState::Running => {}
            SimulationState::Paused => self.simulation = SimulationState::Running,
            SimulationState::Stopped => {
                crate::output::create_dir(&self.out_dir)?;
                let ours = |name: &str| matches!(name, "trace.csv" | "trace.parquet" | "summary.json");
                crate::output::remove_stale_partials(&self.out_dir, &ours)?;
                let files = RunFiles::create(&self.out_dir, &self.model, self.trace_every, self.trace_format)?;
                self.files = Some((files, Instant::now()));
                self.simulation = SimulationState::Running;
            }
        }
        self.realtime = None;
        Ok(())
    }

    /// `pauseSimulation`.
    pub fn pause(&mut self) {
        if self.simulation == SimulationState::Running {
            self.simulation = SimulationState::Paused;
        }
    }

    /// `stopSimulation`: publish the run's trace and summary, and go back to
    /// the initial state (targets cleared, stepping off, as CoppeliaSim's
    /// stop does). Returns the summary when a run was recorded.
    pub fn stop(&mut self) -> Result<Option<&Summary>, OutputError> {
        if self.simulation == SimulationState::Stopped {
            return Ok(None);
        }
        self.simulation = SimulationState::Stopped;
        self.stepping = 0;
        self.realtime = None;
        let settings = *self.state.settings();
        self.state = CellState::initial(&self.model);
        self.state.set_settings(settings);
        self.targets.iter_mut().for_each(|t| *t = Target::None);
        self.invalidate();
        match self.files.take() {
            Some((files, started)) => {
                let (summary, _, _) = files.finish(started.elapsed().as_secs_f64())?;
                self.published.push(summary);
                Ok(self.published.last())
            }
            None => Ok(None),
        }
    }

    /// One control step, if the simulation runs: the client's targets for
    /// its joints, the built-in controller for the others; the frame goes
    /// to the trace.
    pub fn step(&mut self) -> Result<(), OutputError> {
        if self.simulation != SimulationState::Running {
            return Ok(());
        }
        let robot = self.model.robot();
        let dt = self.model.dt();
        let q = self.state.q();
        for (i, (o, t)) in self.overrides.iter_mut().zip(&self.targets).enumerate() {
            *o = match *t {
                Target::None => None,
                Target::Velocity(v) => Some(v),
                Target::Position(p) => {
                    // Reach p, braking in time: |v| ≤ √(2 a |e|), and not
                    // past it within the step.
                    let e = p - q[i];
                    let a = robot.acceleration_limits()[i];
                    let brake = if a.is_finite() { (2.0 * a * e.abs()).sqrt() } else { f64::INFINITY };
                    Some(e.signum() * (e.abs() / dt).min(brake).min(robot.velocity_limits()[i]))
                }
            };
        }
        let source = match self.mode {
            ControllerMode::Builtin => CommandSource::Builtin,
            ControllerMode::Client => CommandSource::BuiltinExcept(&self.overrides),
        };
        step(&self.model, &mut self.state, &mut self.scratch, source);
        if let Some((files, _)) = self.files.as_mut() {
            files.record(&self.state.frame(&self.model))?;
        }
        Ok(())
    }

    /// In real-time mode (running, stepping off): take the steps the wall
    /// clock has asked for since the last call.
    pub fn tick(&mut self, now: Instant) -> Result<(), OutputError> {
        if self.simulation != SimulationState::Running || self.stepping > 0 {
            self.realtime = None;
            return Ok(());
        }
        let dt = self.model.dt();
        let (last, debt) = self.realtime.unwrap_or((now, 0.0));
        let mut debt = (debt + now.duration_since(last).as_secs_f64()).min(MAX_CATCH_UP);
        while debt >= dt * (1.0 - 1e-9) {
            debt = (debt - dt).max(0.0);
            self.step()?;
        }
        self.realtime = Some((now, debt));
        Ok(())
    }

    /// Whether the cell advances by itself (real-time mode).
    pub fn realtime(&self) -> bool {
        self.simulation == SimulationState::Running && self.stepping == 0
    }
}
