//! An interactive session: a [`World`] advanced against wall-clock time,
//! with the commands a user interface sends (pause, speed, gains, dragging
//! the co-worker, scrubbing back through history).
//!
//! The user interface never touches the world directly: every action is a
//! [`Command`] applied between steps by [`Session::apply`], so the viewer
//! and the tests drive exactly the same path. The world still advances by
//! its fixed step; pacing is an accumulator of wall time × speed that is
//! spent one step at a time (zero or more steps per displayed frame).
//!
//! The history for scrubbing holds [`CellState`]s, not worlds: the cell
//! model (robot, meshes, the co-worker's hour-long plan) is shared.

use std::collections::VecDeque;

use crate::control::StrategyKind;
use crate::geometry::GeometryLevel;
use crate::math::DVec2;
use crate::scenario::Scenario;
use crate::sim::{CellState, Frame, SimError, World};

/// What the co-worker does after being dragged somewhere.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum AfterDrag {
    /// Stand at the drop point.
    #[default]
    Stay,
    /// Walk back and continue the scenario's motion.
    Continue,
}

/// Everything a user interface can ask of a session.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Command {
    /// Stop advancing.
    Pause,
    /// Advance again (from the scrubbed point when scrubbing).
    Resume,
    /// Pause or resume.
    TogglePause,
    /// Advance one control step (pauses).
    Step,
    /// Start over from the scenario's initial state.
    Restart,
    /// Simulated seconds per wall second, clamped to 0.1–10.
    SetSpeed(f64),
    /// Show the recorded state at history index `i` (pauses).
    Scrub(usize),
    /// d0 (m, > 0).
    SetD0(f64),
    /// k_rep (m/s, ≥ 0).
    SetKRep(f64),
    /// Kp on every axis (1/s, > 0).
    SetKp(f64),
    /// Ki on every axis (1/s², ≥ 0).
    SetKi(f64),
    /// DLS damping λ (m, > 0).
    SetLambda(f64),
    /// Orientation gain (1/s, ≥ 0).
    SetKpRot(f64),
    /// Distance geometry.
    SetGeometry(GeometryLevel),
    /// Avoidance strategy, with the scenario's parameters for it
    /// (`controller.ssm_slow_band`, `ssm_resume_margin`, `predict_time`).
    SetStrategy(StrategyKind),
    /// Walk the co-worker to a floor point (m).
    DragHuman {
        /// Where to.
        target: DVec2,
        /// Then.
        after: AfterDrag,
    },
}

/// One sample of the live plots.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LiveSample {
    /// Time (s).
    pub t: f64,
    /// d_min (m).
    pub d_min: f64,
    /// d0 (m).
    pub d0: f64,
    /// S_p, the ISO/TS 15066 protective separation distance (m).
    pub s_p: f64,
    /// TCP speed (m/s).
    pub speed: f64,
    /// f_rep (m/s).
    pub f_rep: f64,
}

/// Seconds of history kept for scrubbing.
pub const HISTORY_SECONDS: f64 = 120.0;
/// History snapshots per simulated second.
pub const HISTORY_RATE: f64 = 10.0;
/// Seconds shown by the live plots.
pub const LIVE_SECONDS: f64 = 20.0;
/// Simulated seconds the co-worker's motion is planned for in a session.
pub const SESSION_HORIZON: f64 = 3600.0;
/// Most simulated time spent per call of [`Session::advance`] (s): beyond
/// it the session falls behind wall time instead of freezing the UI.
pub const MAX_CATCH_UP: f64 = 0.25;

/// A world under interactive control.
#[derive(Debug, Clone)]
pub struct Session {
    scenario: Scenario,
    world: World,
    paused: bool,
    speed: f64,
    debt: f64,
    history: VecDeque<CellState>,
    cursor: Option<usize>,
    live: VecDeque<LiveSample>,
    walk_speed: f64,
}

impl Session {
    /// A session at the scenario's initial state, running at real time.
    ///
    /// An interactive session runs as long as the user watches, so the
    /// co-worker's motion is planned for at least [`SESSION_HORIZON`]
    /// seconds instead of `sim.duration` (the first `sim.duration` seconds
    /// are the same as in a batch run: motions are planned in time order).
    pub fn new(mut scenario: Scenario) -> Result<Self, SimError> {
        scenario.duration = scenario.duration.max(SESSION_HORIZON);
        let world = World::from_scenario(&scenario)?;
        Ok(Self {
            scenario,
            world,
            paused: false,
            speed: 1.0,
            debt: 0.0,
            history: VecDeque::new(),
            cursor: None,
            live: VecDeque::new(),
            walk_speed: 0.5,
        })
    }

    /// The live world (its model; its state is not the one shown while
    /// scrubbing: see [`Session::frame`]).
    pub fn world(&self) -> &World {
        &self.world
    }

    /// The state shown: the scrubbed snapshot while scrubbing, else the
    /// live one.
    pub fn shown_state(&self) -> &CellState {
        self.cursor.and_then(|i| self.history.get(i)).unwrap_or(self.world.state())
    }

    /// The live world's gains (what the next step uses, also while the
    /// view shows a history snapshot).
    pub fn live_params(&self) -> crate::control::FieldParams {
        *self.world.params()
    }

    /// The live world's avoidance strategy.
    pub fn live_strategy(&self) -> StrategyKind {
        self.world.strategy().kind()
    }

    /// The live world's distance geometry level.
    pub fn live_geometry_level(&self) -> GeometryLevel {
        self.world.geometry_level()
    }

    /// The frame to show.
    pub fn frame(&self) -> Frame<'_> {
        self.shown_state().frame(self.world.model())
    }

    /// The scenario.
    pub fn scenario(&self) -> &Scenario {
        &self.scenario
    }

    /// Whether the session is paused.
    pub fn paused(&self) -> bool {
        self.paused
    }

    /// Simulated seconds per wall second.
    pub fn speed(&self) -> f64 {
        self.speed
    }

    /// History snapshots recorded, and the one shown (when scrubbing).
    pub fn history(&self) -> (usize, Option<usize>) {
        (self.history.len(), self.cursor)
    }

    /// Time of a history snapshot (s).
    pub fn history_time(&self, i: usize) -> Option<f64> {
        self.history.get(i).map(|w| w.frame(self.world.model()).time)
    }

    /// The live plot samples (oldest first).
    pub fn live(&self) -> &VecDeque<LiveSample> {
        &self.live
    }

    /// Apply one command (between steps).
    pub fn apply(&mut self, command: Command) {
        match command {
            Command::Pause => self.paused = true,
            Command::Resume => self.resume(),
            Command::TogglePause => {
                if self.paused {
                    self.resume()
                } else {
                    self.paused = true
                }
            }
            Command::Step => {
                self.resume_from_cursor();
                self.paused = true;
                self.step_once();
            }
            Command::Restart => {
                // The scenario's initial state, with the user's tuning.
                let settings = *self.world.state().settings();
                let mut state = CellState::initial(self.world.model());
                state.set_settings(settings);
                self.world.set_state(state);
                self.history.clear();
                self.live.clear();
                self.cursor = None;
                self.debt = 0.0;
            }
            Command::SetSpeed(s) => self.speed = if s.is_finite() { s.clamp(0.1, 10.0) } else { 1.0 },
            Command::Scrub(i) if i < self.history.len() => {
                self.cursor = Some(i);
                self.paused = true;
            }
            Command::SetD0(v) if v.is_finite() && v > 0.0 => self.tune(|g| g.d0 = v),
            Command::SetKRep(v) if v.is_finite() && v >= 0.0 => self.tune(|g| g.k_rep = v),
            Command::SetKp(v) if v.is_finite() && v > 0.0 => self.tune(|g| g.kp = crate::math::DVec3::splat(v)),
            Command::SetKi(v) if v.is_finite() && v >= 0.0 => self.tune(|g| g.ki = crate::math::DVec3::splat(v)),
            Command::SetLambda(v) if v.is_finite() && v > 0.0 => self.tune(|g| g.lambda = v),
            Command::SetKpRot(v) if v.is_finite() && v >= 0.0 => self.tune(|g| g.kp_rot = v),
            Command::SetGeometry(level) => self.world.set_geometry_level(level),
            Command::SetStrategy(kind) if kind != self.world.strategy().kind() => {
                let strategy = self.world.model().strategies().strategy(kind);
                self.world.set_strategy(strategy);
            }
            Command::DragHuman { target, after } if target.is_finite() => {
                self.resume_from_cursor();
                self.world.redirect_human(target, self.walk_speed, after == AfterDrag::Continue);
            }
            // Out-of-range values are ignored (the UI clamps them first).
            _ => {}
        }
    }

    fn tune(&mut self, change: impl FnOnce(&mut crate::control::FieldParams)) {
        let mut gains = *self.world.params();
        change(&mut gains);
        self.world.set_params(gains);
    }

    fn resume(&mut self) {
        self.resume_from_cursor();
        self.paused = false;
        self.debt = 0.0;
    }

    /// Continue from the scrubbed snapshot: the later history is dropped.
    fn resume_from_cursor(&mut self) {
        if let Some(i) = self.cursor.take()
            && let Some(snapshot) = self.history.get(i)
        {
            // The snapshot's motion, with the tuning of now.
            let settings = *self.world.state().settings();
            let mut state = snapshot.clone();
            state.set_settings(settings);
            self.world.set_state(state);
            self.history.truncate(i + 1);
            let t = self.world.frame().time;
            while self.live.back().is_some_and(|s| s.t > t) {
                self.live.pop_back();
            }
        }
    }

    fn step_once(&mut self) {
        self.world.step();
        let f = self.world.frame();
        let every = ((1.0 / HISTORY_RATE) / self.world.dt()).round().max(1.0) as u64;
        if f.step.is_multiple_of(every) {
            self.history.push_back(self.world.state().clone());
            let max = (HISTORY_SECONDS * HISTORY_RATE) as usize;
            while self.history.len() > max {
                self.history.pop_front();
            }
        }
        let live_every = (0.01 / self.world.dt()).round().max(1.0) as u64;
        if f.step.is_multiple_of(live_every) {
            self.live.push_back(LiveSample {
                t: f.time,
                d_min: f.proximity.distance,
                d0: f.d0,
                s_p: f.ssm.s_p,
                speed: f.tcp_velocity.length(),
                f_rep: f.terms.f_rep,
            });
            while self.live.front().is_some_and(|s| f.time - s.t > LIVE_SECONDS) {
                self.live.pop_front();
            }
        }
    }

    /// Advance by `wall_dt` seconds of wall time at the current speed:
    /// zero or more fixed steps. Returns the number of steps taken.
    pub fn advance(&mut self, wall_dt: f64) -> u64 {
        if self.paused || !wall_dt.is_finite() || wall_dt <= 0.0 {
            return 0;
        }
        let dt = self.world.dt();
        self.debt = (self.debt + wall_dt * self.speed).min(MAX_CATCH_UP);
        let mut n = 0;
        // A relative epsilon so that exactly k steps' worth of time (which
        // floating point may leave a hair short) still takes k steps.
        while self.debt >= dt * (1.0 - 1e-9) {
            self.debt = (self.debt - dt).max(0.0);
            self.step_once();
            n += 1;
        }
        n
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn session(file: &str) -> Session {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios").join(file);
        Session::new(Scenario::load(&path, &[]).unwrap()).unwrap()
    }

    #[test]
    fn pacing_takes_whole_steps_and_carries_the_remainder() {
        let mut s = session("test1.toml");
        assert_eq!(s.advance(0.0105), 10);
        assert_eq!(s.advance(0.0105), 11, "the half step carried over");
        s.apply(Command::SetSpeed(2.0));
        assert_eq!(s.advance(0.01), 20);
        s.apply(Command::SetSpeed(100.0));
        assert_eq!(s.speed(), 10.0);
        s.apply(Command::Pause);
        assert_eq!(s.advance(1.0), 0);
        s.apply(Command::Step);
        assert_eq!(s.frame().step, 41);
    }

    #[test]
    fn dragging_moves_the_co_worker() {
        let mut s = session("test1.toml");
        s.advance(0.1);
        let before = s.frame().bodies[0].reference;
        let target = DVec2::new(1.8, 1.5);
        s.apply(Command::DragHuman { target, after: AfterDrag::Stay });
        for _ in 0..200 {
            s.advance(0.1);
        }
        let after = s.frame().bodies[0].reference;
        assert!((after.truncate() - target).length() < 1e-6, "{after:?}");
        assert!((after - before).length() > 1.0);
        // Continue: it comes back to the scenario's path and goes on walking.
        s.apply(Command::DragHuman { target: DVec2::new(2.0, -1.0), after: AfterDrag::Continue });
        for _ in 0..400 {
            s.advance(0.1);
        }
        assert!(s.frame().bodies[0].reference.y.abs() < 1e-6, "back on the X path");
    }

    #[test]
    fn a_d0_change_changes_the_next_steps_repulsion() {
        let mut s = session("test1.toml");
        // Run to a moment where the co-worker is inside d0 = 1 m.
        while s.frame().proximity.distance > 0.9 {
            s.advance(0.05);
        }
        let mut twin = s.clone();
        twin.apply(Command::SetD0(2.0));
        s.apply(Command::Step);
        twin.apply(Command::Step);
        let (a, b) = (s.frame(), twin.frame());
        assert_eq!(a.d0, 1.0);
        assert_eq!(b.d0, 2.0);
        assert!(b.terms.f_rep > a.terms.f_rep, "{} vs {}", b.terms.f_rep, a.terms.f_rep);
        // The bad value is ignored.
        twin.apply(Command::SetD0(-1.0));
        assert_eq!(twin.world().params().d0, 2.0);
    }

    #[test]
    fn scrubbing_shows_history_and_resumes_from_it() {
        let mut s = session("test1.toml");
        for _ in 0..20 {
            s.advance(0.1);
        }
        let (n, _) = s.history();
        assert!(n >= 19, "{n} snapshots");
        s.apply(Command::Scrub(5));
        assert!(s.paused());
        let t5 = s.history_time(5).unwrap();
        assert_eq!(s.frame().time, t5);
        s.apply(Command::Resume);
        s.advance(0.05);
        assert!(s.frame().time > t5 && s.frame().time < t5 + 0.1);
        assert_eq!(s.history().0, 6 + usize::from(s.frame().time >= t5 + 0.1));
    }

    #[test]
    fn restart_keeps_the_tuning() {
        let mut s = session("test1.toml");
        s.apply(Command::SetKRep(2.0));
        s.apply(Command::SetStrategy(StrategyKind::SsmScaling));
        s.advance(0.2);
        s.apply(Command::Restart);
        assert_eq!(s.world().steps_taken(), 0);
        assert_eq!(s.world().params().k_rep, 2.0);
        // With the scenario's parameters for the strategy.
        assert_eq!(
            s.world().strategy(),
            crate::control::Strategy::SsmScaling(crate::control::SsmScaling { slow_band: 0.5, resume_margin: 0.1 }),
            "the scenario's defaults"
        );
        assert_eq!(s.live_strategy(), StrategyKind::SsmScaling);
    }

    #[test]
    fn a_strategy_change_acts_from_the_next_step_like_a_scenario_with_it() {
        // Switching at t = 0 gives the run of a scenario that names it.
        let mut s = session("test1.toml");
        s.apply(Command::SetStrategy(StrategyKind::MultiPoint));
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/test1.toml");
        let scenario = Scenario::load(&path, &["controller.strategy=multi_point".into()]).unwrap();
        let mut twin = World::from_scenario(&scenario).unwrap();
        let mut paper = World::from_scenario(&Scenario::load(&path, &[]).unwrap()).unwrap();
        for _ in 0..40_000 {
            s.apply(Command::Step);
            twin.step();
            paper.step();
        }
        assert_eq!(s.frame().q, twin.frame().q);
        assert_ne!(s.frame().q, paper.frame().q, "and not the paper's run: the co-worker came within d0");
    }

    #[test]
    fn pacing_does_not_change_the_simulation() {
        // Irregular wall-time chunks and speed changes, no other input: the
        // world is exactly the one a plain loop of steps gives.
        let mut s = session("test3.toml");
        let chunks = [0.016, 0.0333, 0.0071, 0.25, 0.1, 0.049, 0.3];
        let mut steps = 0;
        for (i, c) in chunks.iter().cycle().take(60).enumerate() {
            if i == 20 {
                s.apply(Command::SetSpeed(3.7));
            }
            steps += s.advance(*c);
        }
        let mut world = World::from_scenario(s.scenario()).unwrap();
        for _ in 0..steps {
            world.step();
        }
        let (a, b) = (s.frame(), world.frame());
        assert_eq!(a.step, b.step);
        assert_eq!(a.q, b.q, "joint positions differ");
        assert_eq!(a.proximity, b.proximity);
        assert_eq!(a.tcp, b.tcp);
    }

    #[test]
    fn a_session_plans_the_motion_beyond_the_scenario_and_matches_it_within() {
        // Test 3's random walk continues after its 120 s, and its first
        // seconds are those of a batch run.
        let s = session("test3.toml");
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/test3.toml");
        let batch = World::from_scenario(&Scenario::load(&path, &[]).unwrap()).unwrap();
        for t in [0.0, 17.3, 64.0, 119.9] {
            assert_eq!(s.world().human_sample(t), batch.human_sample(t), "t = {t}");
        }
        let (a, b) = (s.world().human_sample(500.0), s.world().human_sample(530.0));
        assert!(a.distance < b.distance, "still walking at 500 s");
    }

    #[test]
    fn the_live_gains_show_while_scrubbing() {
        let mut s = session("test1.toml");
        for _ in 0..10 {
            s.advance(0.1);
        }
        s.apply(Command::Scrub(2));
        s.apply(Command::SetD0(1.4));
        assert_eq!(s.live_params().d0, 1.4);
        assert_eq!(s.frame().d0, 1.0, "the snapshot is shown as it was");
        s.apply(Command::Resume);
        s.apply(Command::Step);
        assert_eq!(s.frame().d0, 1.4, "resuming keeps the new tuning");
    }
}
