//! The simulation: the [`CellModel`] (fixed for a run) and the
//! [`CellState`] (what a step changes), one [`step()`] from one to the next,
//! the [`World`] that holds both, the [`Frame`] each step yields and the
//! [`Summary`] accumulated over a run.
//!
//! * [`model`]: the cell model, built once from a scenario and shared.
//! * [`state`]: the state, small and cheap to copy.
//! * [`step`]: the step, its order and its command source.
//! * [`world`]: model + state + scratch.
//! * [`frame`], [`summary`]: what sinks read.
//! * [`extent`]: the box a camera preset frames.

pub mod extent;
pub mod frame;
pub mod model;
mod sensors;
pub mod state;
pub mod step;
pub mod summary;
pub mod world;

use std::path::PathBuf;

pub use extent::{Extent, cell_extent};
pub use frame::{Frame, FrameSink, GroundTruth, OwnedFrame, PerceptionFrame};
pub use model::{CellModel, Settings};
pub use state::CellState;
pub use step::{CommandSource, Scratch, Sensed, sense, step};
pub use summary::{
    ConveyorOutline, CoworkerSummary, FixtureSummary, Separation, Summary, SummaryBuilder, SummaryContext,
};
pub use world::World;

use crate::geometry::GeometryError;
use crate::robot::RobotError;
use crate::scenario::ScenarioError;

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

impl crate::error::Kind for SimError {
    fn kind(&self) -> crate::error::ErrorKind {
        match self {
            SimError::Scenario(e) => e.kind(),
            SimError::Robot { source, .. } => source.kind(),
            SimError::Geometry { source, .. } => source.kind(),
        }
    }
}

/// Why a command from outside was refused (nothing was stepped).
#[derive(Debug, thiserror::Error, Clone, PartialEq)]
#[non_exhaustive]
pub enum CommandError {
    /// Not one value per actuated joint.
    #[error("the command has {given} joint velocities, the robot has {joints} actuated joints")]
    Count {
        /// Values given.
        given: usize,
        /// Actuated joints.
        joints: usize,
    },
    /// A value is NaN or infinite.
    #[error("the command for joint \"{joint}\" is {value}: joint velocities must be finite")]
    NotFinite {
        /// The joint.
        joint: String,
        /// The value.
        value: f64,
    },
}

impl crate::error::Kind for CommandError {
    fn kind(&self) -> crate::error::ErrorKind {
        crate::error::ErrorKind::Usage
    }
}

/// Run `steps` control steps, handing each frame to `on_frame`.
pub fn run<E>(world: &mut World, steps: u64, mut on_frame: impl FnMut(&Frame<'_>) -> Result<(), E>) -> Result<(), E> {
    for _ in 0..steps {
        world.step();
        on_frame(&world.frame())?;
    }
    Ok(())
}

/// The summary context of a cell: its name, robot, geometry, limits and
/// task, as `summary.json` reports them.
pub fn summary_context(model: &CellModel) -> SummaryContext {
    let robot = model.robot();
    let settings = model.initial_settings();
    SummaryContext {
        scenario: model.name().to_string(),
        scenario_file: model.file().display().to_string(),
        robot: format!("{} ({})", robot.name, robot.source),
        geometry: match settings.geometry {
            crate::geometry::GeometryLevel::Capsules => "capsules".into(),
            crate::geometry::GeometryLevel::Exact => "exact".into(),
        },
        dt: model.dt(),
        velocity_limits: robot.velocity_limits().to_vec(),
        link_names: robot.links().iter().map(|l| l.name.clone()).collect(),
        rest: model.task().rest_position(),
        states: model.task().states(),
        d0: settings.gains.d0,
        joint_names: (0..robot.dof()).map(|i| robot.dof_name(i).to_string()).collect(),
        conveyors: model
            .task()
            .pick_place_config()
            .map(|c| {
                [c.layout.conveyor_a, c.layout.conveyor_b]
                    .iter()
                    .map(|k| ConveyorOutline { start: k.start.to_array(), end: k.end.to_array(), width: k.width })
                    .collect()
            })
            .unwrap_or_default(),
        coworkers: model.humans().len(),
    }
}
