//! The scenario file format, as serde reads it (`deny_unknown_fields`
//! everywhere). Every key has a documented default; `scenarios/README.md`
//! is the user-facing reference and must stay in step with this file.
//!
//! Units: m, s, m/s, rad unless the key name says `_deg`.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use crate::control::StrategyKind;
use crate::geometry::GeometryLevel;

mod render;
mod sensor;
pub use render::{OutputSection, RenderSection};
pub use sensor::{PerceptionSection, SensorEntry, SensorKindEntry, UnseenEntry};

/// A whole scenario file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct ScenarioFile {
    /// Display name (default: the file stem).
    #[serde(default)]
    pub name: Option<String>,
    /// Free text.
    #[serde(default)]
    pub description: Option<String>,
    /// `[sim]`.
    #[serde(default)]
    pub sim: SimSection,
    /// `[robot]`.
    #[serde(default)]
    pub robot: RobotSection,
    /// `[controller]`.
    #[serde(default)]
    pub controller: ControllerSection,
    /// `[human]`, or `[[human]]` entries: the co-workers.
    #[serde(default)]
    pub human: HumanEntries,
    /// `[task]`.
    #[serde(default)]
    pub task: TaskSection,
    /// `[safety]`: ISO/TS 15066 speed and separation monitoring.
    #[serde(default)]
    pub safety: SafetySection,
    /// `[cell]`: furniture drawn in the scene.
    #[serde(default)]
    pub cell: CellSection,
    /// `[[sensor]]`: the cell's simulated sensors (none: the controller
    /// knows the co-worker exactly).
    #[serde(default)]
    pub sensor: Vec<SensorEntry>,
    /// `[perception]`: what is done with the sensors' observations.
    #[serde(default)]
    pub perception: PerceptionSection,
    /// `[render]`.
    #[serde(default)]
    pub render: RenderSection,
    /// `[output]`.
    #[serde(default)]
    pub output: OutputSection,
}

/// `[sim]`: time base.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SimSection {
    /// Control period (s). Default 0.001.
    pub dt: f64,
    /// Simulated time (s). Default 60.
    pub duration: f64,
}

impl Default for SimSection {
    fn default() -> Self {
        Self { dt: 0.001, duration: 60.0 }
    }
}

/// A number or a list of numbers.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum OneOrMany {
    /// The same value for every element.
    One(f64),
    /// One value per element.
    Many(Vec<f64>),
}

/// `[robot]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RobotSection {
    /// `builtin:NAME` or a URDF path relative to the scenario file.
    /// Default `builtin:fanuc_m710ic50`.
    pub model: String,
    /// Base link of the chain (default: the root link).
    pub base_link: Option<String>,
    /// Tip (tool) link (default: the single leaf link).
    pub tip_link: Option<String>,
    /// `package://NAME` → directory (relative to the scenario file).
    pub package_paths: BTreeMap<String, String>,
    /// TCP offset in the tip link's frame (m). Default [0, 0, 0].
    pub tcp_offset: [f64; 3],
    /// Joint acceleration limits (rad/s² or m/s²): one value for all joints
    /// or one per joint. Default 10; the URDF's own `acceleration` limits,
    /// where given, take precedence when lower.
    pub max_joint_accel: OneOrMany,
    /// Time constant of the joint drives (s): each joint follows the
    /// commanded velocity through a first-order lag. 0 = ideal drives.
    /// Default 0.
    pub drive_time_constant: f64,
    /// Where the robot's base stands in the cell (world frame).
    pub base: Option<BasePlacement>,
    /// A column under the base, drawn and part of the robot's collision
    /// geometry.
    pub pedestal: Option<Pedestal>,
    /// The TCP's largest acceleration (m/s²), enforced after the joints'
    /// limits. Default: none.
    pub max_tcp_accel: Option<f64>,
}

impl Default for RobotSection {
    fn default() -> Self {
        Self {
            model: "builtin:fanuc_m710ic50".to_string(),
            base_link: None,
            tip_link: None,
            package_paths: BTreeMap::new(),
            tcp_offset: [0.0; 3],
            max_joint_accel: OneOrMany::One(10.0),
            drive_time_constant: 0.0,
            base: None,
            pedestal: None,
            max_tcp_accel: None,
        }
    }
}

/// A diagonal gain: one value for X, Y and Z or three values.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum Gain3 {
    /// Same gain on every axis.
    One(f64),
    /// Per-axis gains.
    Three([f64; 3]),
}

/// `[controller]`: the potential field's gains.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ControllerSection {
    /// Kp diagonal (1/s). Default 1.5.
    pub kp: Gain3,
    /// Ki diagonal (1/s²). Default 0.3.
    pub ki: Gain3,
    /// Orientation hold gain (1/s); 0 = position-only as in the paper.
    /// Default 0.
    pub kp_rot: f64,
    /// Gain of the null-space joint-limit term (1/s); default 1 for arms
    /// with more than 6 actuated joints, 0 (off) otherwise.
    pub null_space_gain: Option<f64>,
    /// DLS damping λ (m). Default 0.1.
    pub lambda: f64,
    /// Repulsion gain k_rep (m/s). Default 0.5.
    pub k_rep: f64,
    /// Repulsion activation distance d0 (m). Default 1.0.
    pub d0: f64,
    /// Saturation of f_rep (m/s). Default 2.0.
    pub f_rep_max: f64,
    /// Anti-windup clamp of each component of ∫e dt (m·s). Default 0.2.
    pub integral_limit: f64,
    /// Largest attraction speed (m/s). Default 1.0.
    pub max_tcp_speed: f64,
    /// Distance geometry: `capsules` (default) or `exact`.
    pub geometry: GeometryLevel,
    /// Avoidance strategy (default `paper`).
    pub strategy: StrategyKind,
    /// `ssm_scaling`: the SSM margin (m) at and above which the task runs
    /// at full speed; below it the attraction scales with margin / band.
    /// Default 0.5.
    pub ssm_slow_band: f64,
    /// `ssm_scaling`: after a protective stop, the margin (m) the
    /// separation must regain before the task resumes. Default 0.1.
    pub ssm_resume_margin: f64,
    /// `predictive`: how far ahead (s) the co-worker's approach is
    /// anticipated: the repulsion acts on d_min − v_approach · this.
    /// Default 0.5.
    pub predict_time: f64,
}

impl Default for ControllerSection {
    fn default() -> Self {
        Self {
            kp: Gain3::One(1.5),
            ki: Gain3::One(0.3),
            kp_rot: 0.0,
            null_space_gain: None,
            lambda: 0.1,
            k_rep: 0.5,
            d0: 1.0,
            f_rep_max: 2.0,
            integral_limit: 0.2,
            max_tcp_speed: 1.0,
            geometry: GeometryLevel::Capsules,
            strategy: StrategyKind::Paper,
            ssm_slow_band: 0.5,
            ssm_resume_margin: 0.1,
            predict_time: 0.5,
        }
    }
}

/// `[safety]`: the parameters of ISO/TS 15066 speed and separation
/// monitoring (see `safety::ssm`). Monitoring never changes the motion
/// unless `controller.strategy = "ssm_scaling"`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SafetySection {
    /// v_h: the co-worker's speed towards the robot assumed in S_p (m/s).
    /// Default 1.6 (ISO/TS 15066 when not measured).
    pub human_speed: f64,
    /// T_r: the robot system's reaction time (s). Default 0.1.
    pub reaction_time: f64,
    /// Joint decelerations of a stop (rad/s² or m/s²), one value or one
    /// per joint. Default: the robot's acceleration limits.
    pub stop_decel: Option<OneOrMany>,
    /// C: intrusion distance (m). Default 0: the whole body is sensed.
    pub intrusion: f64,
    /// Z_d: the co-worker sensing's position uncertainty (m). Default 0.05.
    pub sensor_uncertainty: f64,
    /// Z_r: the robot's position uncertainty (m). Default 0.02.
    pub robot_uncertainty: f64,
    /// Which robot points are monitored: `closest` (P_r only, default) or
    /// `every_link` (the closest point of every link, each with its own
    /// speed; the smallest margin counts).
    pub monitor: SsmMonitor,
}

/// `safety.monitor`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum SsmMonitor {
    /// The robot point closest to the co-worker.
    #[default]
    Closest,
    /// The closest point of every link.
    EveryLink,
}

impl Default for SafetySection {
    fn default() -> Self {
        Self {
            human_speed: 1.6,
            reaction_time: 0.1,
            stop_decel: None,
            intrusion: 0.0,
            sensor_uncertainty: 0.05,
            robot_uncertainty: 0.02,
            monitor: SsmMonitor::Closest,
        }
    }
}

/// The co-worker's motions.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum MotionKind {
    /// Stand still at `from`.
    #[default]
    Stand,
    /// Back and forth between `from` and `to`.
    Oscillate,
    /// From `from` to `to`, pause, retreat.
    Approach,
    /// Through `waypoints`.
    Waypoints,
    /// Seeded random walk in `area`.
    Random,
}

/// One waypoint in `human.waypoints`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WaypointEntry {
    /// Position (m).
    pub at: [f64; 2],
    /// Cruise speed on the way there (m/s). Default: `human.speed`.
    #[serde(default)]
    pub speed: Option<f64>,
    /// Standing time after arriving (s). Default 0.
    #[serde(default)]
    pub pause: f64,
}

/// A rectangle on the floor.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Area {
    /// Lower corner (m).
    pub min: [f64; 2],
    /// Upper corner (m).
    pub max: [f64; 2],
}

/// The co-workers: one `[human]` table, or `[[human]]` entries (one
/// table each). Serialised back the way it was written.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(untagged)]
pub enum HumanEntries {
    /// `[human]`: one co-worker.
    One(Box<HumanSection>),
    /// `[[human]]`: several (validation refuses an empty list).
    Many(Vec<HumanSection>),
}

impl Default for HumanEntries {
    fn default() -> Self {
        Self::One(Box::default())
    }
}

impl HumanEntries {
    /// The entries in order, with the key prefix of each (`human`, or
    /// `human[i]`).
    pub fn entries(&self) -> Vec<(String, &HumanSection)> {
        match self {
            Self::One(h) => vec![("human".to_string(), &**h)],
            Self::Many(list) => list.iter().enumerate().map(|(i, h)| (format!("human[{i}]"), h)).collect(),
        }
    }
}

impl<'de> Deserialize<'de> for HumanEntries {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct Entries;
        impl<'de> serde::de::Visitor<'de> for Entries {
            type Value = HumanEntries;
            fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str("a [human] table or [[human]] entries")
            }
            fn visit_map<A: serde::de::MapAccess<'de>>(self, map: A) -> Result<Self::Value, A::Error> {
                HumanSection::deserialize(serde::de::value::MapAccessDeserializer::new(map))
                    .map(|h| HumanEntries::One(Box::new(h)))
            }
            fn visit_seq<A: serde::de::SeqAccess<'de>>(self, seq: A) -> Result<Self::Value, A::Error> {
                Vec::<HumanSection>::deserialize(serde::de::value::SeqAccessDeserializer::new(seq))
                    .map(HumanEntries::Many)
            }
        }
        d.deserialize_any(Entries)
    }
}

/// `[human]` (or one `[[human]]` entry): a co-worker.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct HumanSection {
    /// Standing height (m). Default 1.75.
    pub height: f64,
    /// Motion kind. Default `stand`.
    pub motion: MotionKind,
    /// Start point (m). Default [4, 0].
    pub from: Option<[f64; 2]>,
    /// Turn-around / target point (oscillate, approach).
    pub to: Option<[f64; 2]>,
    /// Cruise speed (m/s): oscillate, approach, default for waypoints.
    pub speed: Option<f64>,
    /// Stand: facing direction (deg). Default 180 (towards −X).
    pub heading_deg: Option<f64>,
    /// Oscillate: there-and-back cycles (default: until the end).
    pub cycles: Option<u32>,
    /// Approach: time at the target (s). Default 0.
    pub pause: Option<f64>,
    /// Approach: walk back to `from` afterwards. Default true.
    pub retreat: Option<bool>,
    /// Approach: retreat speed (m/s). Default: `speed`.
    pub retreat_speed: Option<f64>,
    /// Waypoints: the list.
    pub waypoints: Option<Vec<WaypointEntry>>,
    /// Waypoints: start over after the last. Default false.
    pub repeat: Option<bool>,
    /// Random: the rectangle to stay in.
    pub area: Option<Area>,
    /// Random: cruise speed range (m/s). Default [0.2, 0.6].
    pub speed_range: Option<[f64; 2]>,
    /// Random: leg length range (m). Default [0.5, 2.0].
    pub leg_range: Option<[f64; 2]>,
    /// Random: largest heading change per leg (deg). Default 120.
    pub max_turn_deg: Option<f64>,
    /// Random: probability of a pause after a leg. Default 0.3.
    pub pause_probability: Option<f64>,
    /// Random: pause duration range (s). Default [0.5, 3.0].
    pub pause_range: Option<[f64; 2]>,
    /// Random: seed. Default 1.
    pub seed: Option<u64>,
    /// Walking acceleration (m/s²). Default 0.5.
    pub accel: f64,
    /// Turning rate (deg/s). Default 120.
    pub turn_rate_deg: f64,
    /// Standing time before the motion starts (s). Default 0.
    pub start_delay: f64,
}

impl Default for HumanSection {
    fn default() -> Self {
        Self {
            height: 1.75,
            motion: MotionKind::Stand,
            from: None,
            to: None,
            speed: None,
            heading_deg: None,
            cycles: None,
            pause: None,
            retreat: None,
            retreat_speed: None,
            waypoints: None,
            repeat: None,
            area: None,
            speed_range: None,
            leg_range: None,
            max_turn_deg: None,
            pause_probability: None,
            pause_range: None,
            seed: None,
            accel: 0.5,
            turn_rate_deg: 120.0,
            start_delay: 0.0,
        }
    }
}

/// Task kinds.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum TaskMode {
    /// Keep the resting pose.
    #[default]
    Hold,
    /// Pick and place between two conveyors.
    PickAndPlace,
}

/// A conveyor in the scenario.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ConveyorEntry {
    /// Upstream end of the centre line (m).
    pub start: [f64; 2],
    /// Downstream end (m).
    pub end: [f64; 2],
    /// Belt surface height (m). Default 0.8.
    #[serde(default = "default_belt_height")]
    pub height: f64,
    /// Belt width (m). Default 0.5.
    #[serde(default = "default_belt_width")]
    pub width: f64,
    /// Belt speed (m/s). Default 0.25.
    #[serde(default = "default_belt_speed")]
    pub speed: f64,
}

fn default_belt_height() -> f64 {
    0.8
}
fn default_belt_width() -> f64 {
    0.5
}
fn default_belt_speed() -> f64 {
    0.25
}

/// `robot.base`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BasePlacement {
    /// The base frame's origin in the world (m). Default [0, 0, 0].
    #[serde(default)]
    pub position: [f64; 3],
    /// Its rotation about the world's Z (deg). Default 0.
    #[serde(default)]
    pub yaw_deg: f64,
}

/// `robot.pedestal`: a cylinder under the robot's base frame, down from
/// its origin.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Pedestal {
    /// Height (m): from the base frame's origin down. Default: down to the
    /// floor (`robot.base.position`'s z).
    #[serde(default)]
    pub height: Option<f64>,
    /// Radius (m).
    pub radius: f64,
}

/// `task.home_tcp`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HomeTcp {
    /// TCP position (m, base frame).
    pub position: [f64; 3],
    /// Tip-link orientation as roll, pitch, yaw (deg, URDF convention); free
    /// when absent.
    pub rpy_deg: Option<[f64; 3]>,
}

/// `[task]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TaskSection {
    /// `hold` (default) or `pick_and_place`.
    pub mode: TaskMode,
    /// Resting (hold) or home (pick_and_place) joint positions (rad, m).
    pub home_q: Option<Vec<f64>>,
    /// The same in degrees (revolute joints only).
    pub home_q_deg: Option<Vec<f64>>,
    /// The home pose as a TCP pose, solved by inverse kinematics.
    pub home_tcp: Option<HomeTcp>,
    /// Enter Avoid below this distance (m). Default: `controller.d0`.
    pub safety_distance: Option<f64>,
    /// Leave Avoid above safety_distance + this (m). Default 0.1.
    pub hysteresis: f64,
    /// …after this long clear (s). Default 0.5.
    pub clear_time: f64,
    /// Supply conveyor (pick_and_place).
    pub conveyor_a: Option<ConveyorEntry>,
    /// Take-away conveyor (pick_and_place).
    pub conveyor_b: Option<ConveyorEntry>,
    /// Object size (m). Default [0.3, 0.2, 0.15].
    pub object_size: [f64; 3],
    /// The object stops this far before conveyor A's end (m). Default 0.25.
    pub pick_before_end: f64,
    /// It is placed this far after conveyor B's start (m). Default 0.3.
    pub place_after_start: f64,
    /// Approach height above grasp and place points (m). Default 0.25.
    pub approach_height: f64,
    /// Via points between pick and place approaches (m). Default none.
    pub via: Vec<[f64; 3]>,
    /// Nominal tool speed (m/s). Default 0.6.
    pub tool_speed: f64,
    /// Nominal tool acceleration (m/s²). Default 1.0.
    pub tool_accel: f64,
    /// Dwell at the pick (s). Default 0.5.
    pub pick_time: f64,
    /// Dwell at the place (s). Default 0.5.
    pub place_time: f64,
    /// Distance at which a path end counts as reached (m). Default 0.01.
    pub tolerance: f64,
}

impl Default for TaskSection {
    fn default() -> Self {
        Self {
            mode: TaskMode::Hold,
            home_q: None,
            home_q_deg: None,
            home_tcp: None,
            safety_distance: None,
            hysteresis: 0.1,
            clear_time: 0.5,
            conveyor_a: None,
            conveyor_b: None,
            object_size: [0.3, 0.2, 0.15],
            pick_before_end: 0.25,
            place_after_start: 0.3,
            approach_height: 0.25,
            via: Vec::new(),
            tool_speed: 0.6,
            tool_accel: 1.0,
            pick_time: 0.5,
            place_time: 0.5,
            tolerance: 0.01,
        }
    }
}

/// `[cell]`: static furniture. It is drawn and sensors see it, but it is
/// not an obstacle: distances are between the robot and the co-worker only.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields, default)]
pub struct CellSection {
    /// Tables and stands, `[[cell.tables]]`.
    pub tables: Vec<TableEntry>,
}

/// One table or stand.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TableEntry {
    /// Centre of the table on the floor (m).
    pub position: [f64; 2],
    /// Length (along its yaw), width and height of the top (m).
    pub size: [f64; 3],
    /// Rotation about Z (deg). Default 0.
    #[serde(default)]
    pub yaw_deg: f64,
}
