//! `[[sensor]]` and `[perception]`: each sensor's keys for its kind, its
//! ranges, and what the loader rounds (said as notes, not errors).

use super::{Checker, fmt_value};
use crate::perception::{BodyTracker, DepthCamera, Intrinsics, SensorKind, Unseen};
use crate::scenario::schema::{PerceptionSection, SensorEntry, SensorKindEntry, UnseenEntry};
use crate::scenario::spec::{PerceptionSpec, SensorSpec};

/// The largest image side (pixels).
pub(crate) const MAX_SIDE: u32 = 4096;

pub(super) fn perception(c: &mut Checker, p: &PerceptionSection) -> PerceptionSpec {
    let neighbor_radius = c.positive("perception.neighbor_radius", p.neighbor_radius);
    if neighbor_radius > crate::perception::cloud::CELL {
        c.issue(
            "perception.neighbor_radius",
            Some(fmt_value(neighbor_radius)),
            format!("must be at most {} m (the point grid's cell)", crate::perception::cloud::CELL),
        );
    }
    PerceptionSpec {
        margin: c.nonneg("perception.margin", p.margin),
        noise_sigmas: c.nonneg("perception.noise_sigmas", p.noise_sigmas),
        min_neighbors: p.min_neighbors as usize,
        neighbor_radius,
        unseen: match p.unseen {
            UnseenEntry::HoldLast => Unseen::HoldLast,
            UnseenEntry::Grow => Unseen::Grow,
            UnseenEntry::Stop => Unseen::Stop,
        },
    }
}

pub(super) fn sensors(c: &mut Checker, entries: &[SensorEntry], dt: f64) -> Vec<SensorSpec> {
    let mut out: Vec<SensorSpec> = Vec::new();
    for (i, s) in entries.iter().enumerate() {
        let key = |k: &str| format!("sensor[{i}].{k}");
        let name = s.name.clone().unwrap_or_else(|| format!("sensor{i}"));
        if name.is_empty() || !name.chars().all(|ch| ch.is_ascii_alphanumeric() || ch == '_' || ch == '-') {
            c.issue(&key("name"), Some(format!("{name:?}")), "must be letters, digits, '_' or '-' (it names a folder)");
        } else if let Some(j) = out.iter().position(|o| o.name == name) {
            c.issue(&key("name"), Some(format!("{name:?}")), format!("is sensor[{j}]'s name too"));
        }
        let position = c.point3(&key("position"), s.position);
        let look_at = c.point3(&key("look_at"), s.look_at);
        if position == look_at {
            c.issue(&key("look_at"), None, "must differ from position (the sensor looks from one to the other)");
        }
        if let Some(link) = &s.link
            && link.trim().is_empty()
        {
            c.issue(&key("link"), Some("\"\"".into()), "must name a robot link");
        }
        let rate = c.positive(&key("rate"), s.rate);
        if rate.is_finite() && rate > 0.0 && dt > 0.0 && rate * dt > 1.0 + 1e-9 {
            c.note(
                &key("rate"),
                Some(fmt_value(rate)),
                format!("is above 1/sim.dt = {} Hz: the sensor captures once a step", fmt_value(1.0 / dt)),
            );
        }
        let latency = c.nonneg(&key("latency"), s.latency);
        if latency.is_finite() && latency >= 0.0 && dt > 0.0 {
            let steps = (latency / dt).round();
            if (steps * dt - latency).abs() > 1e-9 * latency.max(dt) {
                let what = if latency < dt { "is shorter than sim.dt" } else { "is not a whole number of steps" };
                c.note(
                    &key("latency"),
                    Some(fmt_value(latency)),
                    // (To the nanosecond: 51 steps of 1 ms are 0.051 s, not 0.051000000000000004.)
                    format!("{what}: rounded to {steps} steps ({} s)", fmt_value((steps * dt * 1e9).round() / 1e9)),
                );
            }
        }
        let dropout = c.check(&key("dropout"), s.dropout, (0.0..1.0).contains(&s.dropout), "must be >= 0 and < 1");
        let kind = match s.kind {
            SensorKindEntry::Depth => {
                for (k, present) in [("vfov_deg", s.vfov_deg.is_some()), ("noise", s.noise.is_some())] {
                    if present {
                        c.issue(&key(k), None, "is only used by kind = \"skeleton\"");
                    }
                }
                let side = |c: &mut Checker, k: &str, v: Option<u32>, default: u32| {
                    let v = v.unwrap_or(default);
                    if v == 0 || v > MAX_SIDE {
                        c.issue(&key(k), Some(v.to_string()), format!("must be 1 to {MAX_SIDE} pixels"));
                    }
                    v.clamp(1, MAX_SIDE)
                };
                let (w, h) = (side(c, "width", s.width, 320), side(c, "height", s.height, 240));
                let intrinsics = match (&s.intrinsics, s.fov_deg) {
                    (Some(_), Some(_)) => {
                        c.issue(&key("intrinsics"), None, "and fov_deg are alternatives: give one");
                        Intrinsics::from_fov(w, h, 87.0)
                    }
                    (Some(k), None) => Intrinsics {
                        width: w,
                        height: h,
                        fx: c.positive(&key("intrinsics.fx"), k.fx),
                        fy: c.positive(&key("intrinsics.fy"), k.fy),
                        cx: k.cx.map_or(w as f64 * 0.5, |v| c.finite(&key("intrinsics.cx"), v)),
                        cy: k.cy.map_or(h as f64 * 0.5, |v| c.finite(&key("intrinsics.cy"), v)),
                    },
                    (None, fov) => {
                        let fov = fov.unwrap_or(87.0);
                        c.check(&key("fov_deg"), fov, fov > 0.0 && fov < 180.0, "must be > 0 and < 180");
                        Intrinsics::from_fov(w, h, fov)
                    }
                };
                let range_min = c.nonneg(&key("range_min"), s.range_min.unwrap_or(0.3));
                let range_max = c.positive(&key("range_max"), s.range_max.unwrap_or(6.0));
                if range_max <= range_min {
                    c.issue(&key("range_max"), Some(fmt_value(range_max)), "must be above range_min");
                }
                SensorKind::Depth(DepthCamera {
                    intrinsics,
                    range_min,
                    range_max,
                    noise_a: c.nonneg(&key("noise_a"), s.noise_a.unwrap_or(0.0)),
                    noise_b: c.nonneg(&key("noise_b"), s.noise_b.unwrap_or(0.0)),
                    dropout,
                })
            }
            SensorKindEntry::Skeleton => {
                for (k, present) in [
                    ("width", s.width.is_some()),
                    ("height", s.height.is_some()),
                    ("intrinsics", s.intrinsics.is_some()),
                    ("range_min", s.range_min.is_some()),
                    ("noise_a", s.noise_a.is_some()),
                    ("noise_b", s.noise_b.is_some()),
                ] {
                    if present {
                        c.issue(&key(k), None, "is only used by kind = \"depth\"");
                    }
                }
                let h = s.fov_deg.unwrap_or(70.0);
                c.check(&key("fov_deg"), h, h > 0.0 && h < 180.0, "must be > 0 and < 180");
                let v = s.vfov_deg.unwrap_or(60.0);
                c.check(&key("vfov_deg"), v, v > 0.0 && v < 180.0, "must be > 0 and < 180");
                SensorKind::Skeleton(BodyTracker {
                    fov: (h.to_radians(), v.to_radians()),
                    range_max: c.positive(&key("range_max"), s.range_max.unwrap_or(4.5)),
                    noise: c.nonneg(&key("noise"), s.noise.unwrap_or(0.0)),
                    dropout,
                })
            }
        };
        out.push(SensorSpec {
            name,
            kind,
            position,
            look_at,
            link: s.link.clone(),
            rate,
            latency,
            seed: s.seed.unwrap_or(i as u64),
        });
    }
    out
}
