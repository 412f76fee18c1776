//! The controller seam: a controller from outside plugs into the same
//! step, sees what the built-in one sees, and is limited the same way.

use safecell::control::{Controller, FieldController, FieldParams, FieldTerms, PotentialField, StepInputs, Strategy};
use safecell::geometry::Proximity;
use safecell::math::DVec3;
use safecell::sim::{CommandError, World};

use crate::common::scenario;

/// The built-in potential field, run from outside the step with its own
/// state: what an external program would compute with safecell's law.
struct Outside {
    strategy: Strategy,
    integral: DVec3,
    field: PotentialField,
    repulsors: Vec<Proximity>,
}

impl Outside {
    fn new(world: &World) -> Self {
        Self {
            strategy: world.strategy(),
            integral: DVec3::ZERO,
            field: PotentialField::new(world.model().robot().dof()),
            repulsors: Vec::new(),
        }
    }

    fn builtin(&mut self) -> FieldController<'_> {
        FieldController {
            strategy: self.strategy,
            integral: &mut self.integral,
            field: &mut self.field,
            repulsors: &mut self.repulsors,
        }
    }
}

impl Controller for Outside {
    fn per_link_cutoff(&self, gains: &FieldParams) -> Option<f64> {
        (self.strategy == Strategy::MultiPoint).then_some(gains.d0)
    }

    fn command(&mut self, inputs: &StepInputs<'_>, qd: &mut [f64]) -> FieldTerms {
        self.builtin().command(inputs, qd)
    }
}

#[test]
fn an_outside_controller_with_the_builtin_law_runs_the_same_bit_for_bit() {
    // The paper's strategy, and multi_point (the per-link pairs the step
    // hands a controller that asks for them).
    for strategy in ["paper", "multi_point"] {
        let s = scenario("test1.toml", &["sim.duration=40", &format!("controller.strategy={strategy}")]);
        let mut builtin = World::from_scenario(&s).unwrap();
        let mut outside = builtin.clone();
        let mut law = Outside::new(&outside);
        let mut repelled = 0;
        for _ in 0..s.steps {
            builtin.step();
            outside.step_with(&mut law);
            let (a, b) = (builtin.frame(), outside.frame());
            assert_eq!(a.q, b.q, "{strategy}: t = {}", a.time);
            assert_eq!(a.qd, b.qd, "{strategy}: t = {}", a.time);
            assert_eq!(a.terms, b.terms, "{strategy}: t = {}", a.time);
            repelled += usize::from(a.terms.f_rep > 0.0);
        }
        assert!(repelled > 1000, "{strategy}: the co-worker came within d0 ({repelled} steps)");
    }
}

/// Records what the step shows a controller, and commands nothing.
#[derive(Default)]
struct Watcher {
    seen: Vec<(f64, Vec<f64>, DVec3, f64, f64, usize)>,
}

impl Controller for Watcher {
    fn command(&mut self, inputs: &StepInputs<'_>, qd: &mut [f64]) -> FieldTerms {
        self.seen.push((
            inputs.time,
            inputs.q.to_vec(),
            inputs.tool.position,
            inputs.proximity.distance,
            inputs.ssm.s_p,
            inputs.per_link.len(),
        ));
        qd.fill(0.0);
        FieldTerms::default()
    }
}

#[test]
fn a_controller_sees_the_steps_measurements() {
    let s = scenario("test1.toml", &["sim.duration=1"]);
    let mut world = World::from_scenario(&s).unwrap();
    let mut watcher = Watcher::default();
    for k in 0..50u64 {
        world.step_with(&mut watcher);
        let f = world.frame();
        let (t, q, tcp, d, s_p, per_link) = watcher.seen.last().unwrap().clone();
        assert_eq!(t, k as f64 * s.dt);
        assert_eq!(q, f.q, "q_k, before the step's integration");
        assert_eq!(tcp, f.tcp);
        assert_eq!(d, f.proximity.distance);
        assert_eq!(s_p, f.ssm.s_p);
        assert_eq!(per_link, 0, "no per-link pairs unless asked for");
    }
    // Commanding nothing holds the robot where it is.
    assert_eq!(world.frame().q, world.state().q());
}

#[test]
fn the_limits_apply_after_an_outside_command() {
    let s = scenario("test1.toml", &["sim.duration=5"]);
    let mut world = World::from_scenario(&s).unwrap();
    let robot = world.model().robot().clone();
    let n = robot.dof();
    let mut prev = vec![0.0; n];
    for k in 0..3000 {
        // Far beyond every limit, alternating in sign.
        // (Every 0.2 s: the joints stay well inside their position limits.)
        let command: Vec<f64> = (0..n).map(|i| if (k / 200 + i) % 2 == 0 { 100.0 } else { -100.0 }).collect();
        world.step_commanded(&command).unwrap();
        let f = world.frame();
        for (i, (qd, before)) in f.qd.iter().zip(&prev).enumerate() {
            let (v, a) = (robot.velocity_limits()[i], robot.acceleration_limits()[i]);
            assert!(qd.abs() <= v * (1.0 + 1e-12), "joint {i} at {qd} rad/s, limit {v}");
            assert!((qd - before).abs() <= a * s.dt * (1.0 + 1e-9) + 1e-12, "joint {i} jumped");
            let q = world.state().q()[i];
            assert!(q >= robot.lower_limits()[i] && q <= robot.upper_limits()[i], "joint {i} left its limits");
        }
        prev = f.qd.to_vec();
    }
    assert!(prev.iter().any(|v| v.abs() > 0.1), "the command moved the robot: {prev:?}");
}

#[test]
fn a_malformed_command_is_refused_and_nothing_steps() {
    let s = scenario("test1.toml", &["sim.duration=1"]);
    let mut world = World::from_scenario(&s).unwrap();
    let err = world.step_commanded(&[0.0; 3]).unwrap_err();
    assert_eq!(err, CommandError::Count { given: 3, joints: 6 });
    assert_eq!(err.to_string(), "the command has 3 joint velocities, the robot has 6 actuated joints");
    let err = world.step_commanded(&[0.0, 0.0, f64::NAN, 0.0, 0.0, 0.0]).unwrap_err();
    assert_eq!(err.to_string(), "the command for joint \"joint_3\" is NaN: joint velocities must be finite");
    assert_eq!(world.steps_taken(), 0);
}

/// The README's example controller, as written there (it must compile and
/// do what it says: back away from the co-worker).
#[test]
fn the_readme_controller_backs_away() {
    use safecell::scenario::Scenario;

    struct Retreat;
    impl Controller for Retreat {
        fn command(&mut self, step: &StepInputs<'_>, qd: &mut [f64]) -> FieldTerms {
            let v = step.proximity.direction * 0.2; // m/s, world frame
            for (i, q) in qd.iter_mut().enumerate() {
                *q = step.tool_linear[i].dot(v); // Jᵀ v
            }
            FieldTerms::default()
        }
    }

    let path = crate::common::root().join("scenarios/test1.toml");
    let scenario = Scenario::load(&path, &["sim.duration=2".into()]).unwrap();
    let mut world = World::from_scenario(&scenario).unwrap();
    let start = world.frame().proximity.distance;
    for _ in 0..scenario.steps {
        world.step_with(&mut Retreat);
    }
    assert!(world.frame().proximity.distance > start, "{start} -> {}", world.frame().proximity.distance);
}
