//! Control: the potential field (paper eq. 1–8), damped least squares,
//! joint limits, the avoidance strategies, the controller seam and the task
//! state machine.
//!
//! * [`controller`]: what a controller sees each step ([`StepInputs`]) and
//!   the [`Controller`] trait; the built-in strategies implement it.
//! * [`potential_field`]: eq. 1–8 with several repulsors.
//! * [`strategy`]: which points repel, SSM speed scaling, anticipation.
//! * [`dls`]: damped least squares with fixed-size solves.
//! * [`limits`]: position, speed and acceleration limits of a command.
//! * [`task`]: hold and pick-and-place state machine; [`layout`]: the
//!   pick-and-place cell and its nominal route; `path`: trapezoidal timing.

pub mod controller;
pub mod dls;
pub mod ik;
pub mod layout;
pub mod limits;
mod path;
pub mod potential_field;
pub mod strategy;
pub mod task;

pub use controller::{Controller, FieldController, JointVelocities, StepInputs};
pub use layout::{Conveyor, Leg, Object, ObjectState, PickPlaceConfig, PickPlaceLayout};
pub use limits::{Limits, TcpLimit, limit_joint_velocity, limit_tcp_acceleration};
pub use potential_field::{FieldInput, FieldParams, FieldTerms, Goal, PotentialField, Tool};
pub use strategy::{SsmGate, SsmScaling, Strategy, StrategyKind, StrategyParams, anticipate};
pub use task::{AvoidSwitch, SwitchState, Task, TaskInput, TaskProgress, TaskState};
