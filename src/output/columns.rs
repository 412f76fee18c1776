//! The columns of `trace.csv`, named once: the writer ([`super::trace`]),
//! the reader (`plots::TraceTable`), the figures and the report's checks
//! all use these names, so a renamed column is renamed everywhere (and a
//! reader that asks for a column the trace lacks gets an error naming it).
//!
//! Order (n = number of actuated joints): `t, q1..qn, qd1..qdn`, then
//! [`AFTER_JOINTS`], then in a cell with sensors [`PERCEPTION`], then in a
//! cell of m ≥ 2 co-workers [`coworker_columns`]. Units: s, rad (or m), m,
//! m/s, rad.
//!
//! In a cell of several co-workers, `human_*` are the first co-worker's,
//! `d_min`, `pr_*`, `po_*` and `part` are to the nearest one (on the true
//! bodies, or as perceived with sensors), `nearest` names it (1-based),
//! `d_min_I` is the true d_min to co-worker I, and `humanI_*` (I ≥ 2)
//! are co-worker I's reference point, heading and speed.
//!
//! In a cell with sensors, `d_min`, `pr_*`, `po_*`, `s_p`, `ssm_margin`,
//! `link` and `part` are what the controller acted on, measured against
//! the perceived co-worker (`part` is empty for a point of a depth
//! cloud); `d_min_true` and `ssm_margin_true` are on the true body.

/// Time (s).
pub const T: &str = "t";
/// TCP position (m).
pub const TCP_X: &str = "tcp_x";
/// TCP position (m).
pub const TCP_Y: &str = "tcp_y";
/// TCP position (m).
pub const TCP_Z: &str = "tcp_z";
/// TCP velocity (m/s).
pub const TCP_VX: &str = "tcp_vx";
/// TCP velocity (m/s).
pub const TCP_VY: &str = "tcp_vy";
/// TCP velocity (m/s).
pub const TCP_VZ: &str = "tcp_vz";
/// The attraction's goal (m).
pub const GOAL_X: &str = "goal_x";
/// The attraction's goal (m).
pub const GOAL_Y: &str = "goal_y";
/// The attraction's goal (m).
pub const GOAL_Z: &str = "goal_z";
/// The co-worker's reference point (m).
pub const HUMAN_X: &str = "human_x";
/// The co-worker's reference point (m).
pub const HUMAN_Y: &str = "human_y";
/// The co-worker's reference point (m).
pub const HUMAN_Z: &str = "human_z";
/// The co-worker's heading (rad).
pub const HUMAN_HEADING: &str = "human_heading";
/// The co-worker's walking speed (m/s).
pub const HUMAN_SPEED: &str = "human_speed";
/// Signed minimum robot–co-worker distance (m).
pub const D_MIN: &str = "d_min";
/// The repulsion's activation distance in force (m).
pub const D0: &str = "d0";
/// P_r, the robot's closest point (m).
pub const PR_X: &str = "pr_x";
/// P_r (m).
pub const PR_Y: &str = "pr_y";
/// P_r (m).
pub const PR_Z: &str = "pr_z";
/// P_o, the co-worker's closest point (m).
pub const PO_X: &str = "po_x";
/// P_o (m).
pub const PO_Y: &str = "po_y";
/// P_o (m).
pub const PO_Z: &str = "po_z";
/// ISO/TS 15066 protective separation distance S_p (m).
pub const S_P: &str = "s_p";
/// d_min − S_p (m).
pub const SSM_MARGIN: &str = "ssm_margin";
/// The `ssm_scaling` speed scale (1 under other strategies).
pub const SSM_SCALE: &str = "ssm_scale";
/// The link holding P_r (text).
pub const LINK: &str = "link";
/// The body part holding P_o (text).
pub const PART: &str = "part";
/// f_rep (m/s).
pub const F_REP: &str = "f_rep";
/// The task state (text).
pub const STATE: &str = "state";
/// Pick-and-place cycles completed.
pub const CYCLES: &str = "cycles";
/// The object the task works on (m; empty when none).
pub const OBJECT_X: &str = "object_x";
/// The object (m).
pub const OBJECT_Y: &str = "object_y";
/// The object (m).
pub const OBJECT_Z: &str = "object_z";

/// d_min on the true body (m; cells with sensors).
pub const D_MIN_TRUE: &str = "d_min_true";
/// d_min_true − S_p on the true body (m; cells with sensors).
pub const SSM_MARGIN_TRUE: &str = "ssm_margin_true";
/// Time since the newest capture fused (s; empty before any).
pub const OBS_AGE: &str = "obs_age";
/// Points in the newest fusion.
pub const POINTS: &str = "points";
/// 1 when the newest fusion saw the co-worker, else 0.
pub const SEEN: &str = "seen";

/// The columns a cell with sensors adds at the end, in order.
pub const PERCEPTION: [&str; 5] = [D_MIN_TRUE, SSM_MARGIN_TRUE, OBS_AGE, POINTS, SEEN];

/// The columns after the joints', in order.
pub const AFTER_JOINTS: [&str; 33] = [
    TCP_X,
    TCP_Y,
    TCP_Z,
    TCP_VX,
    TCP_VY,
    TCP_VZ,
    GOAL_X,
    GOAL_Y,
    GOAL_Z,
    HUMAN_X,
    HUMAN_Y,
    HUMAN_Z,
    HUMAN_HEADING,
    HUMAN_SPEED,
    D_MIN,
    D0,
    PR_X,
    PR_Y,
    PR_Z,
    PO_X,
    PO_Y,
    PO_Z,
    S_P,
    SSM_MARGIN,
    SSM_SCALE,
    LINK,
    PART,
    F_REP,
    STATE,
    CYCLES,
    OBJECT_X,
    OBJECT_Y,
    OBJECT_Z,
];

/// The text columns; every other one is a number.
pub const TEXT: [&str; 3] = [LINK, PART, STATE];

/// Joint `i`'s position (1-based: `q1`).
pub fn q(i: usize) -> String {
    format!("q{i}")
}

/// Joint `i`'s velocity (1-based: `qd1`).
pub fn qd(i: usize) -> String {
    format!("qd{i}")
}

/// The co-worker nearest the robot on the true bodies (1-based; cells of
/// several co-workers).
pub const NEAREST: &str = "nearest";

/// The true d_min to co-worker `i` (1-based: `d_min_1`; m).
pub fn d_min_of(i: usize) -> String {
    format!("d_min_{i}")
}

/// Co-worker `i`'s column `field` (`x`, `y`, `z`, `heading`, `speed`):
/// `human_x` for the first, `human2_x` for the second.
pub fn human_of(i: usize, field: &str) -> String {
    if i <= 1 { format!("human_{field}") } else { format!("human{i}_{field}") }
}

/// The columns a cell of `coworkers` ≥ 2 co-workers adds at the end:
/// `nearest`, `d_min_1..d_min_m`, then for each co-worker I ≥ 2
/// `humanI_x, humanI_y, humanI_z, humanI_heading, humanI_speed`. None for
/// one co-worker.
pub fn coworker_columns(coworkers: usize) -> Vec<String> {
    if coworkers < 2 {
        return Vec::new();
    }
    let mut c = vec![NEAREST.to_string()];
    c.extend((1..=coworkers).map(d_min_of));
    for i in 2..=coworkers {
        c.extend(["x", "y", "z", "heading", "speed"].iter().map(|f| human_of(i, f)));
    }
    c
}

/// Every column name for `dof` joints, in order, with the perception
/// columns when `sensors` and the co-workers' when `coworkers` ≥ 2.
pub fn names(dof: usize, sensors: bool, coworkers: usize) -> Vec<String> {
    let mut c = vec![T.to_string()];
    c.extend((1..=dof).map(q));
    c.extend((1..=dof).map(qd));
    c.extend(AFTER_JOINTS.iter().map(|s| s.to_string()));
    if sensors {
        c.extend(PERCEPTION.iter().map(|s| s.to_string()));
    }
    c.extend(coworker_columns(coworkers));
    c
}
