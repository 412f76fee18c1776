//! A scenario rewritten with the co-worker walking given waypoints: what
//! `safecell falsify` writes as `worst.toml`. Everything else stays as the
//! file and its `--set` overrides give it; relative paths (the robot's URDF,
//! its package folders) become absolute, so the new file runs from
//! anywhere. The co-worker's size and gait limits (`height`, `accel`,
//! `turn_rate_deg`) are kept; its motion keys are replaced.

use std::path::{Path, PathBuf};

use crate::human::Waypoint;
use crate::math::DVec2;

use super::{Issue, ScenarioError, parse_table, source};

/// The co-worker's walk written into the scenario (`human.motion =
/// "waypoints"`).
#[derive(Debug, Clone, PartialEq)]
pub struct WaypointWalk<'a> {
    /// Where it starts (`human.from`, m, world XY).
    pub start: DVec2,
    /// The points, in order (`human.waypoints`).
    pub points: &'a [Waypoint],
    /// Start over from the first point after the last (`human.repeat`).
    pub repeat: bool,
    /// Standing time before the walk (`human.start_delay`, s).
    pub start_delay: f64,
}

/// The `[human]` keys of motions; what a waypoint walk does not set is
/// removed.
const MOTION_KEYS: [&str; 19] = [
    "motion",
    "from",
    "to",
    "speed",
    "heading_deg",
    "cycles",
    "pause",
    "retreat",
    "retreat_speed",
    "waypoints",
    "repeat",
    "area",
    "speed_range",
    "leg_range",
    "max_turn_deg",
    "pause_probability",
    "pause_range",
    "seed",
    "start_delay",
];

/// The scenario `text` (from `path`, with `overrides` applied and
/// `packages`, `--package-path`'s, added to `robot.package_paths`) with its
/// co-worker walking `walk`, as TOML text, `header` (comment lines, each
/// starting with `#`) first.
pub fn with_waypoints(
    text: &str,
    path: &Path,
    overrides: &[String],
    packages: &[(String, PathBuf)],
    walk: &WaypointWalk<'_>,
    header: &str,
) -> Result<String, ScenarioError> {
    let mut table = parse_table(text, path)?;
    for arg in overrides {
        source::apply_override(&mut table, arg)?;
    }
    let base = path.parent().unwrap_or(Path::new("."));
    let base = std::path::absolute(base).unwrap_or_else(|_| base.to_path_buf());
    if !packages.is_empty() {
        let robot = table.entry("robot").or_insert_with(|| toml::Value::Table(toml::Table::new()));
        if let toml::Value::Table(robot) = robot {
            let paths = robot.entry("package_paths").or_insert_with(|| toml::Value::Table(toml::Table::new()));
            if let toml::Value::Table(paths) = paths {
                for (name, dir) in packages {
                    paths.insert(name.clone(), toml::Value::String(dir.display().to_string()));
                }
            }
        }
    }
    if let Some(toml::Value::Table(robot)) = table.get_mut("robot") {
        if let Some(toml::Value::String(model)) = robot.get_mut("model")
            && !model.starts_with("builtin:")
        {
            *model = absolute(&base, model);
        }
        if let Some(toml::Value::Table(packages)) = robot.get_mut("package_paths") {
            for (_, dir) in packages.iter_mut() {
                if let toml::Value::String(d) = dir {
                    *d = absolute(&base, d);
                }
            }
        }
    }
    let human = table.entry("human").or_insert_with(|| toml::Value::Table(toml::Table::new()));
    // `[human]`, or the first `[[human]]` entry (the others walk as they did).
    let human = match human {
        toml::Value::Array(list) => list.first_mut(),
        other => Some(other),
    };
    let Some(toml::Value::Table(human)) = human else {
        // The loader refuses a `human` that is neither.
        return Err(invalid(path, "human", "is neither a [human] table nor [[human]] entries".into()));
    };
    for key in MOTION_KEYS {
        human.remove(key);
    }
    let point = |p: DVec2| toml::Value::Array(vec![toml::Value::Float(p.x), toml::Value::Float(p.y)]);
    human.insert("motion".into(), toml::Value::String("waypoints".into()));
    human.insert("from".into(), point(walk.start));
    human.insert("repeat".into(), toml::Value::Boolean(walk.repeat));
    human.insert("start_delay".into(), toml::Value::Float(walk.start_delay));
    let points = walk
        .points
        .iter()
        .map(|w| {
            let mut t = toml::Table::new();
            t.insert("at".into(), point(w.at));
            t.insert("speed".into(), toml::Value::Float(w.speed));
            t.insert("pause".into(), toml::Value::Float(w.pause));
            toml::Value::Table(t)
        })
        .collect();
    human.insert("waypoints".into(), toml::Value::Array(points));
    let body =
        toml::to_string(&table).map_err(|e| invalid(path, "human", format!("cannot be written as TOML: {e}")))?;
    Ok(format!("{header}\n{body}"))
}

fn invalid(path: &Path, key: &str, reason: String) -> ScenarioError {
    let issue = Issue { key: key.into(), value: None, reason, line: None, set_by: None };
    ScenarioError::Invalid { path: path.to_path_buf(), issues: vec![issue] }
}

/// `p` taken from `base` when relative.
fn absolute(base: &Path, p: &str) -> String {
    let path = PathBuf::from(p);
    if path.is_absolute() { p.to_string() } else { base.join(path).display().to_string() }
}
