//! `[task]`: the home pose, the Avoid switch and, for pick and place, the
//! layout, with the keys each mode needs and those it does not use.

use super::{Checker, fmt_value};
use crate::control::layout::MAX_VIA_POINTS;
use crate::control::{AvoidSwitch, Conveyor, PickPlaceLayout};
use crate::math::DVec2;
use crate::scenario::schema::{ConveyorEntry, TaskMode, TaskSection};
use crate::scenario::spec::{HomePose, TaskSpec};

/// `[task]`; `d0` is the default safety distance.
pub(super) fn task(c: &mut Checker, t: &TaskSection, d0: f64) -> TaskSpec {
    let home = home(c, t);
    let switch = AvoidSwitch {
        safety_distance: match t.safety_distance {
            Some(v) => c.positive("task.safety_distance", v),
            None => d0,
        },
        hysteresis: c.nonneg("task.hysteresis", t.hysteresis),
        clear_time: c.nonneg("task.clear_time", t.clear_time),
    };
    let pp = "task.mode = \"pick_and_place\"";
    match t.mode {
        TaskMode::Hold => {
            c.unused("task.conveyor_a", &t.conveyor_a, pp);
            c.unused("task.conveyor_b", &t.conveyor_b, pp);
            if !t.via.is_empty() {
                c.issue("task.via", None, format!("is only used by {pp}"));
            }
            TaskSpec::Hold { home, switch }
        }
        TaskMode::PickAndPlace => TaskSpec::PickAndPlace { home, switch, layout: Box::new(layout(c, t, pp)) },
    }
}

fn home(c: &mut Checker, t: &TaskSection) -> HomePose {
    if let Some(h) = &t.home_tcp {
        if t.home_q.is_some() || t.home_q_deg.is_some() {
            c.issue("task.home_tcp", None, "give one of task.home_q, task.home_q_deg and task.home_tcp");
            return HomePose::Zero;
        }
        let [x, y, z] = h.position.map(|v| c.finite("task.home_tcp.position", v));
        let orientation = h.rpy_deg.map(|rpy| {
            let rpy = rpy.map(|v| c.finite("task.home_tcp.rpy_deg", v).to_radians());
            crate::math::DQuat::from_mat3(&crate::math::rotation_from_rpy(rpy))
        });
        return HomePose::Tcp { position: crate::math::DVec3::new(x, y, z), orientation };
    }
    match (&t.home_q, &t.home_q_deg) {
        (Some(_), Some(_)) => {
            c.issue("task.home_q_deg", None, "give either task.home_q (rad) or task.home_q_deg, not both");
            HomePose::Zero
        }
        (Some(q), None) => {
            for (i, v) in q.iter().enumerate() {
                c.finite(&format!("task.home_q[{i}]"), *v);
            }
            HomePose::Si(q.clone())
        }
        (None, Some(q)) => {
            for (i, v) in q.iter().enumerate() {
                c.finite(&format!("task.home_q_deg[{i}]"), *v);
            }
            HomePose::Degrees(q.clone())
        }
        (None, None) => HomePose::Zero,
    }
}

fn layout(c: &mut Checker, t: &TaskSection, ctx: &str) -> PickPlaceLayout {
    let a = c.require("task.conveyor_a", &t.conveyor_a, ctx);
    let b = c.require("task.conveyor_b", &t.conveyor_b, ctx);
    let conveyor_a = a.map(|e| conveyor(c, "task.conveyor_a", &e));
    let conveyor_b = b.map(|e| conveyor(c, "task.conveyor_b", &e));
    if t.via.len() > MAX_VIA_POINTS {
        c.issue("task.via", None, format!("has {} points (at most {MAX_VIA_POINTS})", t.via.len()));
    }
    let object_size = c.point3("task.object_size", t.object_size);
    for (i, v) in t.object_size.iter().enumerate() {
        c.positive(&format!("task.object_size[{i}]"), *v);
    }
    let layout = PickPlaceLayout {
        conveyor_a: conveyor_a.unwrap_or(DEFAULT_CONVEYOR),
        conveyor_b: conveyor_b.unwrap_or(DEFAULT_CONVEYOR),
        object_size,
        pick_before_end: c.nonneg("task.pick_before_end", t.pick_before_end),
        place_after_start: c.nonneg("task.place_after_start", t.place_after_start),
        approach_height: c.nonneg("task.approach_height", t.approach_height),
        via: t.via.iter().enumerate().map(|(i, p)| c.point3(&format!("task.via[{i}]"), *p)).collect(),
        tool_speed: c.positive("task.tool_speed", t.tool_speed),
        tool_accel: c.positive("task.tool_accel", t.tool_accel),
        pick_time: c.nonneg("task.pick_time", t.pick_time),
        place_time: c.nonneg("task.place_time", t.place_time),
        tolerance: c.positive("task.tolerance", t.tolerance),
    };
    if layout.pick_before_end > layout.conveyor_a.length() && conveyor_a.is_some() {
        c.issue("task.pick_before_end", Some(fmt_value(layout.pick_before_end)), "is longer than conveyor A");
    }
    if layout.place_after_start > layout.conveyor_b.length() && conveyor_b.is_some() {
        c.issue("task.place_after_start", Some(fmt_value(layout.place_after_start)), "is longer than conveyor B");
    }
    layout
}

const DEFAULT_CONVEYOR: Conveyor = Conveyor { start: DVec2::ZERO, end: DVec2::X, height: 0.8, width: 0.5, speed: 0.25 };

fn conveyor(c: &mut Checker, key: &str, e: &ConveyorEntry) -> Conveyor {
    let start = c.point2(&format!("{key}.start"), e.start);
    let end = c.point2(&format!("{key}.end"), e.end);
    if (end - start).length() < 0.5 {
        c.issue(&format!("{key}.end"), None, "must be at least 0.5 m from start");
    }
    if !(0.3..=2.0).contains(&e.height) {
        c.issue(&format!("{key}.height"), Some(fmt_value(e.height)), "must be between 0.3 and 2 m");
    }
    if !(0.1..=2.0).contains(&e.width) {
        c.issue(&format!("{key}.width"), Some(fmt_value(e.width)), "must be between 0.1 and 2 m");
    }
    Conveyor { start, end, height: e.height, width: e.width, speed: c.nonneg(&format!("{key}.speed"), e.speed) }
}
