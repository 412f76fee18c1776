//! `[human]` (or each `[[human]]` entry): a co-worker's size, gait and
//! motion, with the keys each motion needs and those it does not use.
//! Keys are named with the entry's prefix: `human.speed` for a `[human]`
//! table, `human[1].speed` for the second `[[human]]` entry.

use super::{Checker, fmt_value};
use crate::human::{Gait, MotionSpec, RandomWalk, Waypoint};
use crate::math::DVec2;
use crate::scenario::schema::{HumanSection, MotionKind};
use crate::scenario::spec::HumanSpec;

pub(super) fn human(c: &mut Checker, prefix: &str, h: &HumanSection, seed: u64) -> HumanSpec {
    let k = |key: &str| format!("{prefix}.{key}");
    let height = c.positive(&k("height"), h.height);
    if height.is_finite() && !(1.0..=2.5).contains(&height) {
        c.issue(&k("height"), Some(fmt_value(height)), "must be between 1.0 and 2.5 m");
    }
    let gait = Gait {
        accel: c.positive(&k("accel"), h.accel),
        turn_rate: c.positive(&k("turn_rate_deg"), h.turn_rate_deg).to_radians(),
        start_delay: c.nonneg(&k("start_delay"), h.start_delay),
    };
    let kind = h.motion;
    let ctx = |m: &str| format!("{prefix}.motion = \"{m}\"");
    let from = h.from.map(|p| c.point2(&k("from"), p));
    let speed = |c: &mut Checker, ctx: &str| c.require(&k("speed"), &h.speed, ctx).map(|v| c.positive(&k("speed"), v));

    // Keys that belong to one motion only.
    let only = |c: &mut Checker, key: &str, present: bool, owners: &[MotionKind], names: &str| {
        if present && !owners.contains(&kind) {
            c.issue(key, None, format!("is only used by {prefix}.motion = {names}"));
        }
    };
    use MotionKind::*;
    only(c, &k("heading_deg"), h.heading_deg.is_some(), &[Stand], "\"stand\"");
    only(c, &k("to"), h.to.is_some(), &[Oscillate, Approach], "\"oscillate\" or \"approach\"");
    only(c, &k("cycles"), h.cycles.is_some(), &[Oscillate], "\"oscillate\"");
    only(c, &k("pause"), h.pause.is_some(), &[Approach], "\"approach\"");
    only(c, &k("retreat"), h.retreat.is_some(), &[Approach], "\"approach\"");
    only(c, &k("retreat_speed"), h.retreat_speed.is_some(), &[Approach], "\"approach\"");
    only(c, &k("waypoints"), h.waypoints.is_some(), &[Waypoints], "\"waypoints\"");
    only(c, &k("repeat"), h.repeat.is_some(), &[Waypoints], "\"waypoints\"");
    for (key, present) in [
        (&k("area"), h.area.is_some()),
        (&k("speed_range"), h.speed_range.is_some()),
        (&k("leg_range"), h.leg_range.is_some()),
        (&k("max_turn_deg"), h.max_turn_deg.is_some()),
        (&k("pause_probability"), h.pause_probability.is_some()),
        (&k("pause_range"), h.pause_range.is_some()),
        (&k("seed"), h.seed.is_some()),
    ] {
        only(c, key, present, &[Random], "\"random\"");
    }
    only(
        c,
        &k("speed"),
        h.speed.is_some(),
        &[Oscillate, Approach, Waypoints],
        "\"oscillate\", \"approach\" or \"waypoints\"",
    );

    let motion = match kind {
        Stand => MotionSpec::Stand {
            at: from.unwrap_or(DVec2::new(4.0, 0.0)),
            heading: c.finite(&k("heading_deg"), h.heading_deg.unwrap_or(180.0)).to_radians(),
        },
        Oscillate => {
            let from = c.require(&k("from"), &from, &ctx("oscillate")).unwrap_or_default();
            let to = c.require(&k("to"), &h.to, &ctx("oscillate")).map(|p| c.point2(&k("to"), p)).unwrap_or_default();
            let speed = speed(c, &ctx("oscillate")).unwrap_or(1.0);
            if h.from.is_some() && h.to.is_some() && (to - from).length() < 0.05 {
                c.issue(&k("to"), None, format!("must be at least 0.05 m from {prefix}.from"));
            }
            if h.cycles == Some(0) {
                c.issue(&k("cycles"), Some("0".into()), "must be >= 1");
            }
            MotionSpec::Oscillate { from, to, speed, cycles: h.cycles }
        }
        Approach => {
            let from = c.require(&k("from"), &from, &ctx("approach")).unwrap_or_default();
            let to = c.require(&k("to"), &h.to, &ctx("approach")).map(|p| c.point2(&k("to"), p)).unwrap_or_default();
            let speed = speed(c, &ctx("approach")).unwrap_or(1.0);
            let pause = c.nonneg(&k("pause"), h.pause.unwrap_or(0.0));
            let retreat_speed = if h.retreat.unwrap_or(true) {
                Some(c.positive(&k("retreat_speed"), h.retreat_speed.unwrap_or(speed)))
            } else {
                if h.retreat_speed.is_some() {
                    c.issue(&k("retreat_speed"), None, format!("is not used when {prefix}.retreat = false"));
                }
                None
            };
            MotionSpec::Approach { from, to, speed, pause, retreat_speed }
        }
        Waypoints => {
            let start = c.require(&k("from"), &from, &ctx("waypoints")).unwrap_or_default();
            let list = c.require(&k("waypoints"), &h.waypoints, &ctx("waypoints")).unwrap_or_default();
            if h.waypoints.as_ref().is_some_and(Vec::is_empty) {
                c.issue(&k("waypoints"), None, "must list at least one point");
            }
            let points = list
                .iter()
                .enumerate()
                .map(|(i, w)| {
                    let key = format!("{prefix}.waypoints[{i}]");
                    let speed = match (w.speed, h.speed) {
                        (Some(v), _) | (None, Some(v)) => c.positive(&format!("{key}.speed"), v),
                        (None, None) => {
                            c.issue(&format!("{key}.speed"), None, format!("is required (or set {prefix}.speed)"));
                            1.0
                        }
                    };
                    Waypoint {
                        at: c.point2(&format!("{key}.at"), w.at),
                        speed,
                        pause: c.nonneg(&format!("{key}.pause"), w.pause),
                    }
                })
                .collect();
            MotionSpec::Waypoints { start, points, repeat: h.repeat.unwrap_or(false) }
        }
        Random => {
            let area = c.require(&k("area"), &h.area, &ctx("random"));
            let (area_min, area_max) = match area {
                Some(a) => {
                    let lo = c.point2(&k("area.min"), a.min);
                    let hi = c.point2(&k("area.max"), a.max);
                    if !(hi.x - lo.x >= 0.2 && hi.y - lo.y >= 0.2) {
                        c.issue(&k("area"), None, "max must exceed min by at least 0.2 m on both axes");
                    }
                    (lo, hi)
                }
                None => (DVec2::ZERO, DVec2::ONE),
            };
            let start = from.unwrap_or((area_min + area_max) * 0.5);
            if from.is_some() && !(start.cmpge(area_min).all() && start.cmple(area_max).all()) {
                c.issue(&k("from"), None, format!("must lie inside {prefix}.area"));
            }
            MotionSpec::Random(RandomWalk {
                start,
                area_min,
                area_max,
                speed_range: c.range(&k("speed_range"), h.speed_range.unwrap_or([0.2, 0.6]), true),
                leg_range: c.range(&k("leg_range"), h.leg_range.unwrap_or([0.5, 2.0]), true),
                max_turn: c.nonneg(&k("max_turn_deg"), h.max_turn_deg.unwrap_or(120.0)).to_radians(),
                pause_probability: c.unit(&k("pause_probability"), h.pause_probability.unwrap_or(0.3)),
                pause_range: c.range(&k("pause_range"), h.pause_range.unwrap_or([0.5, 3.0]), false),
                seed: h.seed.unwrap_or(seed),
            })
        }
    };
    HumanSpec { height, motion, gait }
}
