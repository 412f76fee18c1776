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
//! Nominal trajectories are polylines through via points; the goal moves
//! along each straight segment with a trapezoidal speed profile (rest to
//! rest at every via point, like an industrial "fine" move). In Avoid the
//! goal's clock slows to a stop over [`TIME_SCALE_RAMP`] seconds and picks up
//! again when the state resumes, so the goal never jumps. Positions are in
//! the world frame (m), times in s.

use crate::control::potential_field::Goal;
use crate::math::{DQuat, DVec2, DVec3};

/// Time for the trajectory clock to slow from full speed to a stop, or back (s).
pub const TIME_SCALE_RAMP: f64 = 0.25;
pub use super::path::MAX_PATH_POINTS;
use super::path::Path;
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

/// Hysteresis switch into and out of Avoid.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AvoidSwitch {
    /// Enter Avoid when d_min < this (m).
    pub safety_distance: f64,
    /// Leave only once d_min > safety_distance + this (m)…
    pub hysteresis: f64,
    /// …for this long without interruption (s).
    pub clear_time: f64,
    active: bool,
    clear_for: f64,
}

impl AvoidSwitch {
    /// A switch, initially inactive.
    pub fn new(safety_distance: f64, hysteresis: f64, clear_time: f64) -> Self {
        Self { safety_distance, hysteresis, clear_time, active: false, clear_for: 0.0 }
    }

    /// Update with this step's distance; returns whether Avoid is active.
    pub fn update(&mut self, distance: f64, dt: f64) -> bool {
        if distance < self.safety_distance {
            self.active = true;
            self.clear_for = 0.0;
        } else if self.active {
            if distance > self.safety_distance + self.hysteresis {
                self.clear_for += dt;
                if self.clear_for >= self.clear_time {
                    self.active = false;
                    self.clear_for = 0.0;
                }
            } else {
                self.clear_for = 0.0;
            }
        }
        self.active
    }

    /// Whether Avoid is active.
    pub fn active(&self) -> bool {
        self.active
    }
}

/// A conveyor belt: the top surface runs from `start` to `end` at `height`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Conveyor {
    /// Upstream end of the belt's centre line (m, floor XY).
    pub start: DVec2,
    /// Downstream end (m).
    pub end: DVec2,
    /// Height of the belt surface (m).
    pub height: f64,
    /// Belt width (m).
    pub width: f64,
    /// Belt speed (m/s).
    pub speed: f64,
}

impl Conveyor {
    /// Unit direction of travel.
    pub fn direction(&self) -> DVec2 {
        (self.end - self.start).normalize_or_zero()
    }

    /// Belt length (m).
    pub fn length(&self) -> f64 {
        (self.end - self.start).length()
    }

    /// Point on the belt surface at `s` metres from the start.
    pub fn point(&self, s: f64) -> DVec3 {
        let p = self.start + self.direction() * s;
        DVec3::new(p.x, p.y, self.height)
    }
}

/// Where an object is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ObjectState {
    /// Travelling on conveyor A towards the pick point.
    OnConveyorA,
    /// Stopped at the pick point.
    Waiting,
    /// Held by the gripper.
    Carried,
    /// Travelling away on conveyor B.
    OnConveyorB,
}

/// One object (a box of the configured size).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Object {
    /// Centre of the box (m, world).
    pub position: DVec3,
    /// Distance travelled along its current belt (m).
    pub belt_s: f64,
    /// Where it is.
    pub state: ObjectState,
}

/// Layout and timing of the pick-and-place cell.
#[derive(Debug, Clone, PartialEq)]
pub struct PickPlaceConfig {
    /// Supply belt.
    pub conveyor_a: Conveyor,
    /// Take-away belt.
    pub conveyor_b: Conveyor,
    /// Object size (m).
    pub object_size: DVec3,
    /// The object stops this far before conveyor A's end (centre, m).
    pub pick_before_end: f64,
    /// Objects are placed this far after conveyor B's start (centre, m).
    pub place_after_start: f64,
    /// Height of the approach points above grasp and place (m).
    pub approach_height: f64,
    /// Via points between the pick approach and the place approach (m).
    pub via: Vec<DVec3>,
    /// Cruise speed of the nominal trajectory (m/s).
    pub tool_speed: f64,
    /// Acceleration of the nominal trajectory (m/s²).
    pub tool_accel: f64,
    /// Dwell at the pick (s).
    pub pick_time: f64,
    /// Dwell at the place (s).
    pub place_time: f64,
    /// How close the TCP must come to a path's end to call it reached (m).
    pub tolerance: f64,
    /// Home TCP position (m).
    pub home: DVec3,
    /// Tool orientation held throughout.
    pub orientation: DQuat,
}

impl PickPlaceConfig {
    /// Where the TCP touches the top of an object waiting at the pick point.
    pub fn grasp_point(&self) -> DVec3 {
        let a = &self.conveyor_a;
        a.point(a.length() - self.pick_before_end) + DVec3::Z * self.object_size.z
    }

    /// Where the TCP releases an object on conveyor B.
    pub fn place_point(&self) -> DVec3 {
        self.conveyor_b.point(self.place_after_start) + DVec3::Z * self.object_size.z
    }
}

/// The `hold` task.
#[derive(Debug, Clone, PartialEq)]
pub struct Hold {
    /// The resting goal.
    pub goal: Goal,
    /// The Avoid labelling switch.
    pub switch: AvoidSwitch,
}

/// The `pick_and_place` task.
#[derive(Debug, Clone, PartialEq)]
pub struct PickAndPlace {
    /// Layout and timing.
    pub config: PickPlaceConfig,
    switch: AvoidSwitch,
    state: TaskState,
    path: Path,
    awaiting_object: bool,
    dwell: f64,
    time_scale: f64,
    cycles: u32,
    objects: [Option<Object>; MAX_OBJECTS],
}

/// A task and its state.
#[derive(Debug, Clone, PartialEq)]
pub enum Task {
    /// Keep a resting pose.
    Hold(Hold),
    /// Pick and place between two conveyors.
    PickAndPlace(Box<PickAndPlace>),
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
    /// A hold task.
    pub fn hold(goal: Goal, switch: AvoidSwitch) -> Self {
        Task::Hold(Hold { goal, switch })
    }

    /// A pick-and-place task starting at rest, with the first object at the
    /// start of conveyor A.
    pub fn pick_and_place(config: PickPlaceConfig, switch: AvoidSwitch, tcp: DVec3) -> Self {
        let mut objects = [None; MAX_OBJECTS];
        objects[0] = Some(spawn(&config));
        let path = Path::new(&[tcp, config.home]);
        Task::PickAndPlace(Box::new(PickAndPlace {
            config,
            switch,
            state: TaskState::Home,
            path,
            awaiting_object: false,
            dwell: 0.0,
            time_scale: 1.0,
            cycles: 0,
            objects,
        }))
    }

    /// Advance the task by one step and return the goal for the controller.
    pub fn update(&mut self, input: &TaskInput) -> Goal {
        match self {
            Task::Hold(h) => {
                h.switch.update(input.distance, input.dt);
                h.goal
            }
            Task::PickAndPlace(p) => p.update(input),
        }
    }

    /// The state to report (Avoid while avoiding).
    pub fn state(&self) -> TaskState {
        match self {
            Task::Hold(h) => {
                if h.switch.active() {
                    TaskState::Avoid
                } else {
                    TaskState::Hold
                }
            }
            Task::PickAndPlace(p) => {
                if p.switch.active() {
                    TaskState::Avoid
                } else {
                    p.state
                }
            }
        }
    }

    /// Completed pick-and-place cycles (objects placed).
    pub fn cycles(&self) -> u32 {
        match self {
            Task::Hold(_) => 0,
            Task::PickAndPlace(p) => p.cycles,
        }
    }

    /// Objects in the cell (empty for `hold`).
    pub fn objects(&self) -> &[Option<Object>] {
        match self {
            Task::Hold(_) => &[],
            Task::PickAndPlace(p) => &p.objects,
        }
    }

    /// The resting or home TCP position.
    pub fn rest_position(&self) -> DVec3 {
        match self {
            Task::Hold(h) => h.goal.position,
            Task::PickAndPlace(p) => p.config.home,
        }
    }

    /// The pick-and-place configuration, if that is the task.
    pub fn pick_place_config(&self) -> Option<&PickPlaceConfig> {
        match self {
            Task::Hold(_) => None,
            Task::PickAndPlace(p) => Some(&p.config),
        }
    }
}

fn spawn(config: &PickPlaceConfig) -> Object {
    Object {
        position: config.conveyor_a.point(0.0) + DVec3::Z * (config.object_size.z * 0.5),
        belt_s: 0.0,
        state: ObjectState::OnConveyorA,
    }
}

impl PickAndPlace {
    fn update(&mut self, input: &TaskInput) -> Goal {
        let dt = input.dt;
        let avoiding = self.switch.update(input.distance, dt);
        let target = if avoiding { 0.0 } else { 1.0 };
        let step = dt / TIME_SCALE_RAMP;
        self.time_scale = if self.time_scale < target {
            (self.time_scale + step).min(target)
        } else {
            (self.time_scale - step).max(target)
        };
        self.move_objects(input);
        let cfg = &self.config;
        let clock = self.time_scale * input.speed_scale;
        self.path.advance(clock * dt, cfg.tool_speed, cfg.tool_accel);
        if !avoiding {
            self.transition(input);
        }
        let (position, velocity) = self.path.sample(self.config.tool_speed, self.config.tool_accel);
        Goal { position, velocity: velocity * clock, orientation: self.config.orientation }
    }

    fn move_objects(&mut self, input: &TaskInput) {
        let cfg = &self.config;
        let half = cfg.object_size.z * 0.5;
        let pick_s = (cfg.conveyor_a.length() - cfg.pick_before_end).max(0.0);
        for slot in self.objects.iter_mut() {
            let Some(obj) = slot else { continue };
            match obj.state {
                ObjectState::OnConveyorA => {
                    obj.belt_s = (obj.belt_s + cfg.conveyor_a.speed * input.dt).min(pick_s);
                    obj.position = cfg.conveyor_a.point(obj.belt_s) + DVec3::Z * half;
                    if obj.belt_s >= pick_s {
                        obj.state = ObjectState::Waiting;
                    }
                }
                ObjectState::Waiting => {}
                ObjectState::Carried => obj.position = input.tcp + input.tool_z * half,
                ObjectState::OnConveyorB => {
                    obj.belt_s += cfg.conveyor_b.speed * input.dt;
                    obj.position = cfg.conveyor_b.point(obj.belt_s) + DVec3::Z * half;
                    if obj.belt_s >= cfg.conveyor_b.length() {
                        *slot = None;
                    }
                }
            }
        }
    }

    fn find(&mut self, state: ObjectState) -> Option<&mut Object> {
        self.objects.iter_mut().flatten().find(|o| o.state == state)
    }

    fn transition(&mut self, input: &TaskInput) {
        let cfg = &self.config;
        let reached = self.path.done() && (input.tcp - self.path.end()).length() < cfg.tolerance;
        let up = DVec3::Z * cfg.approach_height;
        let grasp = cfg.grasp_point();
        let place = cfg.place_point();
        match self.state {
            TaskState::Home | TaskState::ToHome if reached => {
                self.state = TaskState::ToObject;
                self.path = Path::new(&[cfg.home, grasp + up]);
                self.awaiting_object = true;
            }
            TaskState::ToObject
                if self.path.done()
                    && self.awaiting_object
                    && self.objects.iter().flatten().any(|o| o.state == ObjectState::Waiting) =>
            {
                self.path = Path::new(&[grasp + up, grasp]);
                self.awaiting_object = false;
            }
            TaskState::ToObject if self.awaiting_object => {}
            TaskState::ToObject if reached => {
                self.state = TaskState::Pick;
                self.dwell = 0.0;
            }
            TaskState::Pick => {
                // The gripper only works at the grasp point: the dwell counts
                // while the TCP is there and restarts otherwise (e.g. when an
                // avoidance pushed it away).
                self.dwell = if reached { self.dwell + input.dt } else { 0.0 };
                if self.dwell >= cfg.pick_time {
                    // grasp, lift, via points, place approach, place (the
                    // scenario allows at most MAX_PATH_POINTS - 4 via points).
                    let mut points = [DVec3::ZERO; MAX_PATH_POINTS];
                    let via = &cfg.via[..cfg.via.len().min(MAX_PATH_POINTS - 4)];
                    points[0] = grasp;
                    points[1] = grasp + up;
                    points[2..2 + via.len()].copy_from_slice(via);
                    points[2 + via.len()] = place + up;
                    points[3 + via.len()] = place;
                    self.path = Path::new(&points[..4 + via.len()]);
                    self.state = TaskState::ToGoal;
                    if let Some(obj) = self.find(ObjectState::Waiting) {
                        obj.state = ObjectState::Carried;
                    }
                    if let Some(free) = self.objects.iter_mut().find(|o| o.is_none()) {
                        *free = Some(spawn(&self.config));
                    }
                }
            }
            TaskState::ToGoal if reached => {
                self.state = TaskState::Place;
                self.dwell = 0.0;
            }
            TaskState::Place => {
                self.dwell = if reached { self.dwell + input.dt } else { 0.0 };
                if self.dwell >= cfg.place_time {
                    let (home, after) = (cfg.home, cfg.place_after_start);
                    self.path = Path::new(&[place, place + up, home]);
                    self.state = TaskState::ToHome;
                    let half = self.config.object_size.z * 0.5;
                    let b = self.config.conveyor_b;
                    if let Some(obj) = self.find(ObjectState::Carried) {
                        obj.state = ObjectState::OnConveyorB;
                        obj.belt_s = after;
                        obj.position = b.point(after) + DVec3::Z * half;
                    }
                    self.cycles += 1;
                }
            }
            _ => {}
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn switch_has_hysteresis_and_clear_time() {
        let mut s = AvoidSwitch::new(1.0, 0.1, 0.5);
        assert!(!s.update(1.5, 0.1));
        assert!(s.update(0.9, 0.1));
        // Above d0 but inside the hysteresis band: stays.
        for _ in 0..20 {
            assert!(s.update(1.05, 0.1));
        }
        // Clear for 0.4 s, then dips: stays.
        for _ in 0..4 {
            assert!(s.update(1.2, 0.1));
        }
        assert!(s.update(1.05, 0.1));
        for _ in 0..4 {
            assert!(s.update(1.2, 0.1));
        }
        assert!(!s.update(1.2, 0.1));
    }
}
