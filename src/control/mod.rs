//! Control: the potential field (paper eq. 1–8), damped least squares,
//! joint limits and the task state machine.

pub mod dls;
pub mod limits;
pub mod path;
pub mod potential_field;
pub mod strategy;
pub mod task;

pub use limits::{Limits, limit_joint_velocity};
pub use potential_field::{FieldInput, FieldParams, FieldTerms, Goal, PotentialField, Tool};
pub use strategy::{SsmGate, SsmScaling, Strategy, anticipate};
pub use task::{AvoidSwitch, Conveyor, Object, ObjectState, PickPlaceConfig, Task, TaskInput, TaskState};
