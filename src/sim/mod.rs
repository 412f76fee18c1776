//! The simulation: the [`World`], its fixed-step loop, the [`Frame`] each
//! step yields and the [`Summary`] accumulated over a run.

pub mod frame;
pub mod summary;
pub mod world;

use std::path::PathBuf;

pub use frame::{Frame, FrameSink, OwnedFrame};
pub use summary::{ConveyorOutline, Separation, Summary, SummaryBuilder, SummaryContext};
pub use world::World;

use crate::control::TaskState;
use crate::geometry::GeometryError;
use crate::robot::RobotError;
use crate::scenario::{Scenario, ScenarioError};

/// Why a world could not be built.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum SimError {
    /// A scenario value is wrong for this robot.
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    /// The robot could not be loaded.
    #[error("{scenario}: robot.model: {source}", scenario = scenario.display())]
    Robot {
        /// Scenario file.
        scenario: PathBuf,
        /// Cause.
        source: Box<RobotError>,
    },
    /// The robot's collision geometry is unusable.
    #[error("{scenario}: robot.model: {source}", scenario = scenario.display())]
    Geometry {
        /// Scenario file.
        scenario: PathBuf,
        /// Cause.
        source: Box<GeometryError>,
    },
}

/// Run `steps` control steps, handing each frame to `on_frame`.
pub fn run<E>(world: &mut World, steps: u64, mut on_frame: impl FnMut(&Frame<'_>) -> Result<(), E>) -> Result<(), E> {
    for _ in 0..steps {
        world.step();
        on_frame(&world.frame())?;
    }
    Ok(())
}

/// The summary context of a world built from `scenario`.
pub fn summary_context(scenario: &Scenario, world: &World) -> SummaryContext {
    let model = world.model();
    let states = match world.task() {
        crate::control::Task::Hold(_) => vec![TaskState::Hold, TaskState::Avoid],
        crate::control::Task::PickAndPlace(_) => TaskState::ALL[1..].to_vec(),
    };
    SummaryContext {
        scenario: scenario.name.clone(),
        scenario_file: scenario.path.display().to_string(),
        robot: format!("{} ({})", model.name, model.source),
        geometry: match world.geometry_level() {
            crate::geometry::GeometryLevel::Capsules => "capsules".into(),
            crate::geometry::GeometryLevel::Exact => "exact".into(),
        },
        dt: world.dt(),
        velocity_limits: model.velocity_limits().to_vec(),
        link_names: model.links().iter().map(|l| l.name.clone()).collect(),
        rest: world.task().rest_position(),
        states,
        d0: world.params.d0,
        joint_names: (0..model.dof()).map(|i| model.dof_name(i).to_string()).collect(),
        conveyors: world
            .task()
            .pick_place_config()
            .map(|c| {
                [c.conveyor_a, c.conveyor_b]
                    .iter()
                    .map(|k| ConveyorOutline { start: k.start.to_array(), end: k.end.to_array(), width: k.width })
                    .collect()
            })
            .unwrap_or_default(),
    }
}
