//! Tasks: what the attraction pulls the tool towards, and the task state
//! machine of the paper's Test 3.
//!
//! * `hold`: keep the tool at a resting pose (Tests 1 and 2).
//! * `pick_and_place`: Home → ToObject → Pick → ToGoal → Place → ToHome →
//!   ToObject …, with Avoid entered from any state while the co-worker is
//!   closer than the safety distance, and left (back to the interrupted
//!   state) once the distance has stayed above safety + hysteresis for the
//!   clear time.
//!
//! A [`Task`] is what the scenario fixes (the goal, the layout, the switch's
//! thresholds); [`TaskProgress`] is what a step changes (the state, the
//! path being followed, the objects, the switch's memory), small and
//! `Copy`.
//!
//! Nominal trajectories are polylines through via points; the goal moves
//! along each straight segment with a trapezoidal speed profile (rest to
//! rest at every via point, like an industrial "fine" move). In Avoid the
//! goal's clock slows to a stop over [`TIME_SCALE_RAMP`] seconds and picks up
//! again when the state resumes, so the goal never jumps. Positions are in
//! the world frame (m), times in s.

use super::layout::{Leg, Object, ObjectState, PickPlaceConfig};
use super::path::Path;
use crate::control::potential_field::Goal;
use crate::math::DVec3;

/// Time for the trajectory clock to slow from full speed to a stop, or back (s).
pub const TIME_SCALE_RAMP: f64 = 0.25;
/// Most objects alive at once (on conveyor A, carried, on conveyor B).
pub const MAX_OBJECTS: usize = 4;

/// The states of the task state machine.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum TaskState {
    /// Holding the resting pose (`hold` task).
    Hold,
    /// Moving to the home position (state 1 of the paper).
    Home,
    /// Moving from home towards the object (2).
    ToObject,
    /// Picking the object (3).
    Pick,
    /// Carrying the object to the goal (4).
    ToGoal,
    /// Placing the object (5).
    Place,
    /// Returning home (6).
    ToHome,
    /// Collision avoidance (7).
    Avoid,
}

impl TaskState {
    /// Every state, in the order used for summaries.
    pub const ALL: [TaskState; 8] = [
        TaskState::Hold,
        TaskState::Home,
        TaskState::ToObject,
        TaskState::Pick,
        TaskState::ToGoal,
        TaskState::Place,
        TaskState::ToHome,
        TaskState::Avoid,
    ];

    /// snake_case name, as written in traces and summaries.
    pub fn name(self) -> &'static str {
        match self {
            TaskState::Hold => "hold",
            TaskState::Home => "home",
            TaskState::ToObject => "to_object",
            TaskState::Pick => "pick",
            TaskState::ToGoal => "to_goal",
            TaskState::Place => "place",
            TaskState::ToHome => "to_home",
            TaskState::Avoid => "avoid",
        }
    }

    /// Parse a [`TaskState::name`].
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|s| s.name() == name)
    }

    /// Index into [`TaskState::ALL`].
    pub fn index(self) -> usize {
        self as usize
    }
}

/// Hysteresis switch into and out of Avoid: its thresholds. Its memory is
/// a [`SwitchState`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AvoidSwitch {
    /// Enter Avoid when d_min < this (m).
    pub safety_distance: f64,
    /// Leave only once d_min > safety_distance + this (m)…
    pub hysteresis: f64,
    /// …for this long without interruption (s).
    pub clear_time: f64,
}

/// What an [`AvoidSwitch`] remembers between steps.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SwitchState {
    active: bool,
    clear_for: f64,
}

impl SwitchState {
    /// Whether Avoid is active.
    pub fn active(&self) -> bool {
        self.active
    }
}

impl AvoidSwitch {
    /// Update `state` with this step's distance (m); returns whether Avoid
    /// is active.
    pub fn update(&self, state: &mut SwitchState, distance: f64, dt: f64) -> bool {
        if distance < self.safety_distance {
            state.active = true;
            state.clear_for = 0.0;
        } else if state.active {
            if distance > self.safety_distance + self.hysteresis {
                state.clear_for += dt;
                if state.clear_for >= self.clear_time {
                    state.active = false;
                    state.clear_for = 0.0;
                }
            } else {
                state.clear_for = 0.0;
            }
        }
        state.active
    }
}

/// A task: what the scenario fixes about it.
#[derive(Debug, Clone, PartialEq)]
pub enum Task {
    /// Keep a resting pose.
    Hold {
        /// The resting goal.
        goal: Goal,
        /// The Avoid labelling switch.
        switch: AvoidSwitch,
    },
    /// Pick and place between two conveyors.
    PickAndPlace {
        /// Layout, timing and home.
        config: Box<PickPlaceConfig>,
        /// The Avoid switch.
        switch: AvoidSwitch,
    },
}

/// Where a task is: what each step changes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TaskProgress {
    switch: SwitchState,
    state: TaskState,
    path: Path,
    awaiting_object: bool,
    dwell: f64,
    time_scale: f64,
    cycles: u32,
    objects: [Option<Object>; MAX_OBJECTS],
    /// Object slots in use: 0 for `hold`, [`MAX_OBJECTS`] for pick and place.
    slots: usize,
}

impl TaskProgress {
    /// The state to report (Avoid while avoiding).
    pub fn state(&self) -> TaskState {
        if self.switch.active() { TaskState::Avoid } else { self.state }
    }

    /// Completed pick-and-place cycles (objects placed).
    pub fn cycles(&self) -> u32 {
        self.cycles
    }

    /// Objects in the cell (none for `hold`).
    pub fn objects(&self) -> &[Option<Object>] {
        &self.objects[..self.slots]
    }
}

/// What the task sees of the robot each step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TaskInput {
    /// TCP position (m).
    pub tcp: DVec3,
    /// Tool Z axis (unit, world): the gripper's approach direction.
    pub tool_z: DVec3,
    /// Current signed minimum distance to the co-worker (m).
    pub distance: f64,
    /// Control period (s).
    pub dt: f64,
    /// Scale of the task's clock in [0, 1] (the `ssm_scaling` strategy;
    /// 1 = full speed): the nominal path advances `speed_scale · dt` per
    /// step. Conveyors and dwell timers are not scaled.
    pub speed_scale: f64,
}

impl Task {
    /// The progress at the start of a run with the tool at `tcp`: holding,
    /// or (pick and place) at rest on the way home, with the first object
    /// at the start of conveyor A.
    pub fn start(&self, tcp: DVec3) -> TaskProgress {
        let mut progress = TaskProgress {
            switch: SwitchState::default(),
            state: TaskState::Hold,
            path: Path::new(&[tcp]),
            awaiting_object: false,
            dwell: 0.0,
            time_scale: 1.0,
            cycles: 0,
            objects: [None; MAX_OBJECTS],
            slots: 0,
        };
        if let Task::PickAndPlace { config, .. } = self {
            progress.state = TaskState::Home;
            progress.path = Path::new(&[tcp, config.home]);
            progress.objects[0] = Some(spawn(config));
            progress.slots = MAX_OBJECTS;
        }
        progress
    }

    /// Advance `progress` by one step and return the goal for the controller.
    pub fn update(&self, progress: &mut TaskProgress, input: &TaskInput) -> Goal {
        match self {
            Task::Hold { goal, switch } => {
                switch.update(&mut progress.switch, input.distance, input.dt);
                *goal
            }
            Task::PickAndPlace { config, switch } => pick_and_place(config, switch, progress, input),
        }
    }

    /// The states this task can report, in summary order.
    pub fn states(&self) -> Vec<TaskState> {
        match self {
            Task::Hold { .. } => vec![TaskState::Hold, TaskState::Avoid],
            Task::PickAndPlace { .. } => TaskState::ALL[1..].to_vec(),
        }
    }

    /// The resting or home TCP position.
    pub fn rest_position(&self) -> DVec3 {
        match self {
            Task::Hold { goal, .. } => goal.position,
            Task::PickAndPlace { config, .. } => config.home,
        }
    }

    /// The pick-and-place configuration, if that is the task.
    pub fn pick_place_config(&self) -> Option<&PickPlaceConfig> {
        match self {
            Task::Hold { .. } => None,
            Task::PickAndPlace { config, .. } => Some(config),
        }
    }
}

fn spawn(config: &PickPlaceConfig) -> Object {
    let l = &config.layout;
    Object {
        position: l.conveyor_a.point(0.0) + DVec3::Z * (l.object_size.z * 0.5),
        belt_s: 0.0,
        state: ObjectState::OnConveyorA,
    }
}

fn pick_and_place(cfg: &PickPlaceConfig, switch: &AvoidSwitch, p: &mut TaskProgress, input: &TaskInput) -> Goal {
    let dt = input.dt;
    let avoiding = switch.update(&mut p.switch, input.distance, dt);
    let target = if avoiding { 0.0 } else { 1.0 };
    let step = dt / TIME_SCALE_RAMP;
    p.time_scale =
        if p.time_scale < target { (p.time_scale + step).min(target) } else { (p.time_scale - step).max(target) };
    move_objects(cfg, p, input);
    let l = &cfg.layout;
    let clock = p.time_scale * input.speed_scale;
    p.path.advance(clock * dt, l.tool_speed, l.tool_accel);
    if !avoiding {
        transition(cfg, p, input);
    }
    let (position, velocity) = p.path.sample(l.tool_speed, l.tool_accel);
    Goal { position, velocity: velocity * clock, orientation: cfg.orientation }
}

fn move_objects(cfg: &PickPlaceConfig, p: &mut TaskProgress, input: &TaskInput) {
    let l = &cfg.layout;
    let half = l.object_size.z * 0.5;
    let pick_s = (l.conveyor_a.length() - l.pick_before_end).max(0.0);
    for slot in p.objects.iter_mut() {
        let Some(obj) = slot else { continue };
        match obj.state {
            ObjectState::OnConveyorA => {
                obj.belt_s = (obj.belt_s + l.conveyor_a.speed * input.dt).min(pick_s);
                obj.position = l.conveyor_a.point(obj.belt_s) + DVec3::Z * half;
                if obj.belt_s >= pick_s {
                    obj.state = ObjectState::Waiting;
                }
            }
            ObjectState::Waiting => {}
            ObjectState::Carried => obj.position = input.tcp + input.tool_z * half,
            ObjectState::OnConveyorB => {
                obj.belt_s += l.conveyor_b.speed * input.dt;
                obj.position = l.conveyor_b.point(obj.belt_s) + DVec3::Z * half;
                if obj.belt_s >= l.conveyor_b.length() {
                    *slot = None;
                }
            }
        }
    }
}

fn find(p: &mut TaskProgress, state: ObjectState) -> Option<&mut Object> {
    p.objects.iter_mut().flatten().find(|o| o.state == state)
}

fn follow(cfg: &PickPlaceConfig, leg: Leg) -> Path {
    Path::new(cfg.leg(leg).points())
}

fn transition(cfg: &PickPlaceConfig, p: &mut TaskProgress, input: &TaskInput) {
    let l = &cfg.layout;
    let reached = p.path.done() && (input.tcp - p.path.end()).length() < l.tolerance;
    match p.state {
        TaskState::Home | TaskState::ToHome if reached => {
            p.state = TaskState::ToObject;
            p.path = follow(cfg, Leg::Approach);
            p.awaiting_object = true;
        }
        TaskState::ToObject
            if p.path.done()
                && p.awaiting_object
                && p.objects.iter().flatten().any(|o| o.state == ObjectState::Waiting) =>
        {
            p.path = follow(cfg, Leg::Descend);
            p.awaiting_object = false;
        }
        TaskState::ToObject if p.awaiting_object => {}
        TaskState::ToObject if reached => {
            p.state = TaskState::Pick;
            p.dwell = 0.0;
        }
        TaskState::Pick => {
            // The gripper only works at the grasp point: the dwell counts
            // while the TCP is there and restarts otherwise (e.g. when an
            // avoidance pushed it away).
            p.dwell = if reached { p.dwell + input.dt } else { 0.0 };
            if p.dwell >= l.pick_time {
                p.path = follow(cfg, Leg::Carry);
                p.state = TaskState::ToGoal;
                if let Some(obj) = find(p, ObjectState::Waiting) {
                    obj.state = ObjectState::Carried;
                }
                if let Some(free) = p.objects.iter_mut().find(|o| o.is_none()) {
                    *free = Some(spawn(cfg));
                }
            }
        }
        TaskState::ToGoal if reached => {
            p.state = TaskState::Place;
            p.dwell = 0.0;
        }
        TaskState::Place => {
            p.dwell = if reached { p.dwell + input.dt } else { 0.0 };
            if p.dwell >= l.place_time {
                p.path = follow(cfg, Leg::Return);
                p.state = TaskState::ToHome;
                let (half, after, b) = (l.object_size.z * 0.5, l.place_after_start, l.conveyor_b);
                if let Some(obj) = find(p, ObjectState::Carried) {
                    obj.state = ObjectState::OnConveyorB;
                    obj.belt_s = after;
                    obj.position = b.point(after) + DVec3::Z * half;
                }
                p.cycles += 1;
            }
        }
        _ => {}
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn switch_has_hysteresis_and_clear_time() {
        let s = AvoidSwitch { safety_distance: 1.0, hysteresis: 0.1, clear_time: 0.5 };
        let mut m = SwitchState::default();
        assert!(!s.update(&mut m, 1.5, 0.1));
        assert!(s.update(&mut m, 0.9, 0.1));
        // Above d0 but inside the hysteresis band: stays.
        for _ in 0..20 {
            assert!(s.update(&mut m, 1.05, 0.1));
        }
        // Clear for 0.4 s, then dips: stays.
        for _ in 0..4 {
            assert!(s.update(&mut m, 1.2, 0.1));
        }
        assert!(s.update(&mut m, 1.05, 0.1));
        for _ in 0..4 {
            assert!(s.update(&mut m, 1.2, 0.1));
        }
        assert!(!s.update(&mut m, 1.2, 0.1));
    }
}
