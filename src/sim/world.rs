//! [`World`]: a cell model, a state and the step's scratch, together. The
//! model is shared (`Arc`), the state is the cell's changing part; see
//! [`super::step`] for what one step does.

use std::sync::Arc;

use crate::control::{Controller, FieldParams, JointVelocities, Strategy};
use crate::geometry::GeometryLevel;
use crate::scenario::Scenario;

use super::frame::Frame;
use super::model::CellModel;
use super::state::CellState;
use super::step::{CommandSource, Scratch, step};
use super::{CommandError, SimError};

/// A simulated cell: its model, its state, and the buffers a step reuses.
#[derive(Debug, Clone)]
pub struct World {
    model: Arc<CellModel>,
    state: CellState,
    scratch: Scratch,
}

impl World {
    /// The world a scenario describes, at its initial state.
    pub fn from_scenario(scenario: &Scenario) -> Result<Self, SimError> {
        Ok(Self::new(Arc::new(CellModel::from_scenario(scenario)?)))
    }

    /// A world of `model` at its initial state.
    pub fn new(model: Arc<CellModel>) -> Self {
        let state = CellState::initial(&model);
        let scratch = Scratch::new(&model);
        Self { model, state, scratch }
    }

    /// Advance one control step with the built-in controller. Afterwards
    /// [`World::frame`] shows the step just taken.
    pub fn step(&mut self) {
        step(&self.model, &mut self.state, &mut self.scratch, CommandSource::Builtin);
    }

    /// Advance one control step with `controller` in place of the built-in
    /// one; the drive lag and the joint limits still apply after it.
    pub fn step_with(&mut self, controller: &mut dyn Controller) {
        step(&self.model, &mut self.state, &mut self.scratch, CommandSource::External(controller));
    }

    /// Advance one control step commanding the joint velocities `qd` (rad/s
    /// or m/s, one per actuated joint, finite); the limits still apply.
    pub fn step_commanded(&mut self, qd: &[f64]) -> Result<(), CommandError> {
        let n = self.model.robot().dof();
        if qd.len() != n {
            return Err(CommandError::Count { given: qd.len(), joints: n });
        }
        if let Some(i) = qd.iter().position(|v| !v.is_finite()) {
            return Err(CommandError::NotFinite { joint: self.model.robot().dof_name(i).to_string(), value: qd[i] });
        }
        self.step_with(&mut JointVelocities(qd));
        Ok(())
    }

    /// The depth images the last step captured: (sensor index, capture
    /// index, image).
    pub fn captures(&self) -> impl Iterator<Item = (usize, u64, &crate::perception::DepthImage)> {
        self.scratch.captures()
    }

    /// The last step's frame (step 0 before any step: the initial state).
    pub fn frame(&self) -> Frame<'_> {
        self.state.frame(&self.model)
    }

    /// The model.
    pub fn model(&self) -> &CellModel {
        &self.model
    }

    /// The shared model.
    pub fn shared_model(&self) -> &Arc<CellModel> {
        &self.model
    }

    /// The state.
    pub fn state(&self) -> &CellState {
        &self.state
    }

    /// The state, to change (settings, a detour).
    pub fn state_mut(&mut self) -> &mut CellState {
        &mut self.state
    }

    /// Replace the state (e.g. with a snapshot taken from this model).
    pub fn set_state(&mut self, state: CellState) {
        self.state = state;
    }

    /// Steps taken so far.
    pub fn steps_taken(&self) -> u64 {
        self.state.steps_taken()
    }

    /// Control period (s).
    pub fn dt(&self) -> f64 {
        self.model.dt()
    }

    /// Time of the next step (s).
    pub fn time(&self) -> f64 {
        self.state.steps_taken() as f64 * self.model.dt()
    }

    /// The gains in force.
    pub fn params(&self) -> &FieldParams {
        &self.state.settings().gains
    }

    /// Change the gains (from the next step).
    pub fn set_params(&mut self, gains: FieldParams) {
        let mut s = *self.state.settings();
        s.gains = gains;
        self.state.set_settings(s);
    }

    /// The avoidance strategy in force.
    pub fn strategy(&self) -> Strategy {
        self.state.settings().strategy
    }

    /// Change the avoidance strategy (from the next step; a protective stop
    /// in force is lifted).
    pub fn set_strategy(&mut self, strategy: Strategy) {
        let mut s = *self.state.settings();
        s.strategy = strategy;
        self.state.set_settings(s);
    }

    /// The distance geometry in force.
    pub fn geometry_level(&self) -> GeometryLevel {
        self.state.settings().geometry
    }

    /// Change the distance geometry (from the next step).
    pub fn set_geometry_level(&mut self, level: GeometryLevel) {
        let mut s = *self.state.settings();
        s.geometry = level;
        self.state.set_settings(s);
    }

    /// Send the first co-worker walking to `target` (floor, m) at `speed` (m/s)
    /// from where it is now; afterwards it stands there, or with
    /// `resume` walks back and carries on with its scenario motion.
    pub fn redirect_human(&mut self, target: crate::math::DVec2, speed: f64, resume: bool) {
        self.state.redirect_human(&self.model, target, speed, resume);
    }

    /// The first co-worker's motion at time `t` (s), with the detour in force.
    pub fn human_sample(&self, t: f64) -> crate::human::MotionSample {
        self.model.human().sample(self.state.detour(), t)
    }
}
