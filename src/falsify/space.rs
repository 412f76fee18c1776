//! The search space: a co-worker's behaviour as a point of the unit cube.
//!
//! A behaviour is K waypoints walked in a loop from the scenario's start
//! (`human.from`) for the whole run: for each waypoint i its position
//! (`waypoint.i.x`, `waypoint.i.y`, m, world XY), the cruise speed of the
//! leg towards it (`waypoint.i.speed`, m/s) and the pause after arriving
//! (`waypoint.i.pause`, s); then the standing time before the walk starts
//! (`start_delay`, s). Each dimension has bounds [lo, hi]; a point u of the
//! unit cube maps to lo + u (hi − lo), and a dimension with lo = hi is fixed
//! and not searched. Walks keep the scenario's gait: every leg accelerates
//! from rest and brakes back to rest at `human.accel` and turns on the spot
//! at `human.turn_rate_deg`, so no behaviour is physically absurd.
//!
//! The bounds come from the scenario's random walk (`human.area`,
//! `human.speed_range`, `human.pause_range`, `human.start_delay`) and may be
//! narrowed or widened per group (`--bound speed=0.4:1.6`) or per dimension
//! (`--bound waypoint.2.pause=0:10`), but never moved off the scenario's own
//! values.

use std::fmt;
use std::str::FromStr;

use serde::{Deserialize, Serialize};

use super::FalsifyError;
use crate::human::{Gait, MotionSpec, Waypoint};
use crate::math::DVec2;
use crate::scenario::HumanSpec;

/// Most waypoints a behaviour may have.
pub const MAX_WAYPOINTS: usize = 64;
/// The fastest cruise speed a bound may allow (m/s): ISO 13855's approach
/// speed of a hand or arm, K = 2000 mm/s (1600 mm/s for walking).
pub const MAX_SPEED: f64 = 2.0;

/// The groups of dimensions a `--bound` may name.
pub const GROUPS: [&str; 5] = ["x", "y", "speed", "pause", "start_delay"];
/// The per-waypoint fields.
const FIELDS: [&str; 4] = ["x", "y", "speed", "pause"];

/// `--bound KEY=LO:HI` (or `KEY=VALUE`, fixed): a group of dimensions
/// (`x`, `y`, `speed`, `pause`, `start_delay`) or one dimension
/// (`waypoint.I.FIELD`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Bound {
    /// The group or dimension.
    pub key: String,
    /// Lower bound (m, m/s or s).
    pub lo: f64,
    /// Upper bound.
    pub hi: f64,
}

impl FromStr for Bound {
    type Err = FalsifyError;

    fn from_str(arg: &str) -> Result<Self, FalsifyError> {
        let bad = |reason: String| FalsifyError::Bound { arg: arg.to_string(), reason };
        let (key, spec) = arg.split_once('=').ok_or_else(|| {
            bad("expected KEY=LO:HI, e.g. speed=0.4:1.6 (KEY: x, y, speed, pause, start_delay or waypoint.I.FIELD)"
                .into())
        })?;
        let key = key.trim();
        let known = GROUPS.contains(&key)
            || key
                .strip_prefix("waypoint.")
                .and_then(|r| r.split_once('.'))
                .is_some_and(|(i, f)| i.parse::<usize>().is_ok_and(|i| i < MAX_WAYPOINTS) && FIELDS.contains(&f));
        if !known {
            return Err(bad(format!(
                "unknown key \"{key}\": expected one of {} or waypoint.I.FIELD (I from 0, FIELD one of {})",
                GROUPS.join(", "),
                FIELDS.join(", ")
            )));
        }
        let num = |s: &str| {
            s.trim()
                .parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| bad(format!("\"{}\" is not a number", s.trim())))
        };
        let (lo, hi) = match spec.split_once(':') {
            Some((lo, hi)) => (num(lo)?, num(hi)?),
            None => {
                let v = num(spec)?;
                (v, v)
            }
        };
        if lo > hi {
            return Err(bad(format!("LO {lo} is above HI {hi}")));
        }
        let group = key.rsplit('.').next().unwrap_or(key);
        match group {
            "speed" if lo <= 0.0 => return Err(bad("speeds must be > 0".into())),
            "speed" if hi > MAX_SPEED => {
                return Err(bad(format!(
                    "{hi} m/s is faster than {MAX_SPEED} m/s, ISO 13855's approach speed of a hand or arm"
                )));
            }
            "pause" | "start_delay" if lo < 0.0 => return Err(bad("times must be >= 0".into())),
            _ => {}
        }
        Ok(Bound { key: key.to_string(), lo, hi })
    }
}

impl fmt::Display for Bound {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}={}:{}", self.key, self.lo, self.hi)
    }
}

/// One dimension of the space.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Dimension {
    /// `waypoint.I.FIELD` or `start_delay`.
    pub name: String,
    /// Lower bound (m, m/s or s).
    pub lo: f64,
    /// Upper bound; equal to `lo` when the dimension is fixed.
    pub hi: f64,
}

/// A behaviour: where the co-worker walks.
#[derive(Debug, Clone, PartialEq)]
pub struct Behaviour {
    /// Start (`human.from`, m).
    pub start: DVec2,
    /// The loop's waypoints.
    pub points: Vec<Waypoint>,
    /// Standing time before the walk (s).
    pub start_delay: f64,
}

impl Behaviour {
    /// The motion: the waypoints in a loop until the end of the run.
    pub fn motion(&self) -> MotionSpec {
        MotionSpec::Waypoints { start: self.start, points: self.points.clone(), repeat: true }
    }
}

/// The space of behaviours.
#[derive(Debug, Clone, PartialEq)]
pub struct Space {
    start: DVec2,
    waypoints: usize,
    dims: Vec<Dimension>,
    free: Vec<usize>,
    gait: Gait,
}

/// The scenario's own range of a group (what bounds may not leave), and
/// the key it comes from.
struct Own {
    key: &'static str,
    range: Option<(f64, f64)>,
}

impl Space {
    /// The space of `waypoints`-point behaviours of `human`, with `bounds`
    /// applied over the scenario's own (later bounds win; a group first,
    /// then its dimensions, in the order given).
    pub fn new(human: &HumanSpec, waypoints: usize, bounds: &[Bound]) -> Result<Self, FalsifyError> {
        if waypoints == 0 || waypoints > MAX_WAYPOINTS {
            return Err(FalsifyError::Waypoints(waypoints));
        }
        let gait = human.gait;
        let delay = Some((gait.start_delay, gait.start_delay));
        let own = |key, range| Own { key, range };
        let (start, own, defaults) = match &human.motion {
            MotionSpec::Random(w) => {
                let own = [
                    own("human.area (x)", Some((w.area_min.x, w.area_max.x))),
                    own("human.area (y)", Some((w.area_min.y, w.area_max.y))),
                    own("human.speed_range", Some(w.speed_range)),
                    own("human.pause_range", Some(w.pause_range)),
                    own("human.start_delay", delay),
                ];
                let defaults = own.iter().map(|o| o.range).collect::<Vec<_>>();
                (w.start, own, defaults)
            }
            other => {
                let start = match other {
                    MotionSpec::Stand { at, .. } => *at,
                    MotionSpec::Oscillate { from, .. } | MotionSpec::Approach { from, .. } => *from,
                    MotionSpec::Waypoints { start, .. } => *start,
                    MotionSpec::Random(w) => w.start,
                };
                // No area, speeds or pauses of its own: the box is the
                // user's (pauses none unless given).
                let own = [
                    own("human.area (x)", None),
                    own("human.area (y)", None),
                    own("human.speed_range", None),
                    own("human.pause_range", None),
                    own("human.start_delay", delay),
                ];
                (start, own, vec![None, None, None, Some((0.0, 0.0)), delay])
            }
        };
        let mut group = defaults;
        for b in bounds.iter().filter(|b| GROUPS.contains(&b.key.as_str())) {
            let g = GROUPS.iter().position(|k| *k == b.key).unwrap_or(0);
            check_overlap(b, &own[g])?;
            group[g] = Some((b.lo, b.hi));
        }
        let missing: Vec<&str> = GROUPS[..3].iter().zip(&group).filter(|(_, r)| r.is_none()).map(|(k, _)| *k).collect();
        if !missing.is_empty() {
            return Err(FalsifyError::NoArea { motion: human.motion.name(), missing: missing.join(", ") });
        }
        let range = |g: usize| group[g].unwrap_or((0.0, 0.0));
        let mut dims = Vec::with_capacity(FIELDS.len() * waypoints + 1);
        for i in 0..waypoints {
            for (g, field) in FIELDS.iter().enumerate() {
                let (lo, hi) = range(g);
                dims.push(Dimension { name: format!("waypoint.{i}.{field}"), lo, hi });
            }
        }
        let (lo, hi) = range(4);
        dims.push(Dimension { name: "start_delay".into(), lo, hi });
        for b in bounds.iter().filter(|b| !GROUPS.contains(&b.key.as_str())) {
            let Some(d) = dims.iter_mut().find(|d| d.name == b.key) else {
                return Err(FalsifyError::Bound {
                    arg: b.to_string(),
                    reason: format!("there are {waypoints} waypoints (0 to {}): see --waypoints", waypoints - 1),
                });
            };
            let g = FIELDS.iter().position(|f| b.key.ends_with(&format!(".{f}"))).unwrap_or(0);
            check_overlap(b, &own[g])?;
            (d.lo, d.hi) = (b.lo, b.hi);
        }
        let free = (0..dims.len()).filter(|&i| dims[i].hi > dims[i].lo).collect();
        Ok(Self { start, waypoints, dims, free, gait })
    }

    /// Number of searched dimensions (those not fixed).
    pub fn dim(&self) -> usize {
        self.free.len()
    }

    /// Every dimension, fixed ones included, in order.
    pub fn dimensions(&self) -> &[Dimension] {
        &self.dims
    }

    /// Waypoints per behaviour.
    pub fn waypoints(&self) -> usize {
        self.waypoints
    }

    /// The scenario's gait with `behaviour`'s start delay.
    pub fn gait(&self, behaviour: &Behaviour) -> Gait {
        Gait { start_delay: behaviour.start_delay, ..self.gait }
    }

    /// The value of every dimension at `u` (one coordinate in [0, 1] per
    /// searched dimension, in order).
    pub fn values(&self, u: &[f64]) -> Vec<f64> {
        let mut v: Vec<f64> = self.dims.iter().map(|d| d.lo).collect();
        for (&i, &x) in self.free.iter().zip(u) {
            let d = &self.dims[i];
            v[i] = (d.lo + x.clamp(0.0, 1.0) * (d.hi - d.lo)).clamp(d.lo, d.hi);
        }
        v
    }

    /// The behaviour at `u`.
    pub fn decode(&self, u: &[f64]) -> Behaviour {
        let v = self.values(u);
        let points = v[..FIELDS.len() * self.waypoints]
            .chunks_exact(FIELDS.len())
            .map(|c| Waypoint { at: DVec2::new(c[0], c[1]), speed: c[2], pause: c[3] })
            .collect();
        Behaviour { start: self.start, points, start_delay: v[v.len() - 1] }
    }
}

/// A bound may narrow or widen the scenario's own range, not leave it.
fn check_overlap(b: &Bound, own: &Own) -> Result<(), FalsifyError> {
    let Some((lo, hi)) = own.range else { return Ok(()) };
    if b.hi < lo || b.lo > hi {
        let own_text = if lo == hi { format!("{lo}") } else { format!("{lo} to {hi}") };
        return Err(FalsifyError::Bound {
            arg: b.to_string(),
            reason: format!(
                "excludes the scenario's own values ({} gives {own_text}): a bound may narrow or widen them, \
                 not leave them",
                own.key
            ),
        });
    }
    Ok(())
}
