//! [`CellState`]: what a step changes — time, joint positions and
//! velocities, the attraction's integral, the task's progress, the SSM
//! gate's memory, a co-worker's detour, the settings in force — and the
//! last step's observation, which [`CellState::frame`] shows. Small,
//! `Clone` and cheap: a session's history, a sweep's episodes and a Python
//! batch copy states, never models.

use crate::control::{FieldTerms, SsmGate, TaskProgress, TaskState};
use crate::human::Detour;
use crate::math::DVec3;

use super::frame::{Frame, PerceptionFrame};
use super::model::{CellModel, Settings};
use super::step::Sensed;

/// The changing part of a simulated cell, at the start of step `k`.
#[derive(Debug, Clone)]
pub struct CellState {
    /// The step to take next, k.
    pub(super) step: u64,
    /// q_k.
    pub(super) q: Vec<f64>,
    /// q̇_{k−1}, applied over the previous step.
    pub(super) qd_prev: Vec<f64>,
    /// ∫e dt of the built-in attraction (m·s).
    pub(super) integral: DVec3,
    pub(super) task: TaskProgress,
    pub(super) gate: SsmGate,
    pub(super) detour: Option<Detour>,
    pub(super) settings: Settings,
    /// Perception's queues and newest observations (cells with sensors).
    pub(super) perception: Option<crate::perception::PerceptionState>,
    /// The last step's observation (step 0's initial state before any).
    pub(super) last: Observation,
}

/// What a step saw and did, for [`CellState::frame`].
#[derive(Debug, Clone)]
pub(super) struct Observation {
    /// What it measured (its SSM state with the gate's scale).
    pub sensed: Sensed,
    pub q: Vec<f64>,
    pub qd: Vec<f64>,
    pub terms: FieldTerms,
    pub tcp_velocity: DVec3,
    pub goal: DVec3,
    pub state: TaskState,
    pub speed_scale: f64,
    pub d0: f64,
    /// What perception gave the step (cells with sensors).
    pub perception: Option<PerceptionFrame>,
}

impl CellState {
    /// The state a run of `model` starts in: at home, at rest, t = 0, with
    /// the scenario's settings. Its frame shows the initial cell (the
    /// co-worker posed at t = 0, d_min measured, S_p at rest).
    pub fn initial(model: &CellModel) -> Self {
        let n = model.robot().dof();
        let settings = model.initial_settings();
        // At rest: S_p is the co-worker's travel during the reaction time
        // plus the constants.
        let sensed = Sensed::new(model);
        let task = model.task().start(sensed.tcp);
        let last = Observation {
            q: model.home_q().to_vec(),
            qd: vec![0.0; n],
            terms: FieldTerms::default(),
            tcp_velocity: DVec3::ZERO,
            goal: sensed.tcp,
            state: task.state(),
            speed_scale: 1.0,
            d0: settings.gains.d0,
            perception: model.perception().map(|_| PerceptionFrame {
                coworker: Default::default(),
                grown: 0.0,
                seen: false,
                stop: false,
                age: None,
                points: 0,
                observations: std::sync::Arc::new([]),
            }),
            sensed,
        };
        Self {
            step: 0,
            q: model.home_q().to_vec(),
            qd_prev: vec![0.0; n],
            integral: DVec3::ZERO,
            task,
            gate: SsmGate::default(),
            detour: None,
            settings,
            perception: model.perception().map(crate::perception::PerceptionState::new),
            last,
        }
    }

    /// The last step's frame (step 0's initial state before any step).
    pub fn frame(&self, model: &CellModel) -> Frame<'_> {
        let o = &self.last;
        let s = &o.sensed;
        Frame {
            step: s.step,
            time: s.step as f64 * model.dt(),
            q: &o.q,
            qd: &o.qd,
            link_poses: s.kin.link_poses(),
            tcp: s.tcp,
            tcp_velocity: o.tcp_velocity,
            goal: o.goal,
            bodies: &s.bodies,
            motions: &s.motions,
            distances: &s.distances,
            proximity: s.proximity,
            truth: s.truth,
            perception: o.perception.as_ref(),
            fixture: s.fixture,
            terms: o.terms,
            state: o.state,
            cycles: self.task.cycles(),
            objects: self.task.objects(),
            speed_scale: o.speed_scale,
            d0: o.d0,
            ssm: s.ssm,
        }
    }

    /// Steps taken so far (the index of the next step).
    pub fn steps_taken(&self) -> u64 {
        self.step
    }

    /// Joint positions after the last step, q_{k+1} (rad or m).
    pub fn q(&self) -> &[f64] {
        &self.q
    }

    /// The joint velocities the last step applied (rad/s or m/s).
    pub fn qd(&self) -> &[f64] {
        &self.qd_prev
    }

    /// The settings in force.
    pub fn settings(&self) -> &Settings {
        &self.settings
    }

    /// Change the settings (from the next step). A strategy change lifts a
    /// protective stop in force.
    pub fn set_settings(&mut self, settings: Settings) {
        if settings.strategy != self.settings.strategy {
            self.gate = SsmGate::default();
        }
        self.settings = settings;
    }

    /// The task's progress.
    pub fn task(&self) -> &TaskProgress {
        &self.task
    }

    /// The co-worker's detour in force, if any.
    pub fn detour(&self) -> Option<&Detour> {
        self.detour.as_ref()
    }

    /// Put actuated joint `i` at `position` (rad or m, clamped to its
    /// limits) at rest: a teleport, as CoppeliaSim's `setJointPosition`
    /// does for a kinematic joint. The next step starts from there.
    pub fn set_joint_position(&mut self, model: &CellModel, i: usize, position: f64) {
        let robot = model.robot();
        if i < self.q.len() {
            self.q[i] = position.clamp(robot.lower_limits()[i], robot.upper_limits()[i]);
            self.qd_prev[i] = 0.0;
        }
    }

    /// Send the first co-worker walking from the next step's time to `target`
    /// (floor, m) at `speed` (m/s); afterwards it stands there, or with
    /// `resume` walks back and carries on with its scenario motion.
    pub fn redirect_human(&mut self, model: &CellModel, target: crate::math::DVec2, speed: f64, resume: bool) {
        let t = self.step as f64 * model.dt();
        self.detour = Some(model.human().redirect(self.detour.as_ref(), t, target, speed, resume));
    }
}
