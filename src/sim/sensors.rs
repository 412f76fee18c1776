//! The cell's perception, built from the scenario's `[[sensor]]` entries
//! against the robot: mounts resolved to links, poses checked against the
//! robot at home and the fixed cell, the fixed cell's boxes collected.

use crate::geometry::{Obb, RobotGeometry, conveyor_boxes, table_boxes};
use crate::math::{DAffine3, DVec2, DVec3};
use crate::perception::{Filters, Mount, Perception, Sensor, look_at};
use crate::robot::RobotModel;
use crate::scenario::{Scenario, TaskSpec};

use super::SimError;

fn invalid(scenario: &Scenario, key: &str, value: Option<String>, reason: String) -> SimError {
    SimError::Scenario(scenario.invalid(key, value, reason))
}

fn show(p: DVec3) -> String {
    format!("[{}, {}, {}]", p.x, p.y, p.z)
}

/// The fixed cell as boxes: the task's conveyors and `[[cell.tables]]`.
pub(crate) fn fixtures(scenario: &Scenario) -> Vec<Obb> {
    let mut out = Vec::new();
    if let TaskSpec::PickAndPlace { layout, .. } = &scenario.task {
        for c in [&layout.conveyor_a, &layout.conveyor_b] {
            conveyor_boxes(c.start, c.end, c.height, c.width, &mut out);
        }
    }
    for t in &scenario.tables {
        table_boxes(DVec2::new(t.position.x, t.position.y), t.size, t.yaw_deg.to_radians(), &mut out);
    }
    out
}

/// The perception of `scenario`'s sensors, `None` without sensors. The
/// robot's links are at `home` (its link poses at the home pose).
pub(super) fn perception(
    scenario: &Scenario,
    robot: &RobotModel,
    geometry: &RobotGeometry,
    home: &[DAffine3],
) -> Result<Option<Perception>, SimError> {
    if scenario.sensors.is_empty() {
        return Ok(None);
    }
    let fixtures = fixtures(scenario);
    let mut sensors = Vec::with_capacity(scenario.sensors.len());
    for (i, s) in scenario.sensors.iter().enumerate() {
        let key = |k: &str| format!("sensor[{i}].{k}");
        let Some(optical) = look_at(s.position, s.look_at) else {
            return Err(invalid(scenario, &key("look_at"), Some(show(s.look_at)), "must differ from position".into()));
        };
        let (mount, own) = match &s.link {
            None => (Mount::Fixed(optical), None),
            Some(name) => {
                let Some(link) = robot.link_id(name) else {
                    return Err(invalid(
                        scenario,
                        &key("link"),
                        Some(format!("{name:?}")),
                        format!("is not a link of the robot (links: {})", robot.link_names().join(", ")),
                    ));
                };
                (Mount::Link { link, offset: optical }, Some(link))
            }
        };
        let at = mount.pose(home).translation;
        for e in geometry.elements().iter().filter(|e| Some(e.link) != own) {
            let c = e.proxy.transformed(&home[e.link.0]);
            let ab = c.b - c.a;
            let t = if ab.length_squared() > 0.0 {
                ((at - c.a).dot(ab) / ab.length_squared()).clamp(0.0, 1.0)
            } else {
                0.0
            };
            if (at - (c.a + ab * t)).length() < c.radius {
                return Err(invalid(
                    scenario,
                    &key("position"),
                    Some(show(s.position)),
                    format!(
                        "is inside the robot at its home pose (link \"{}\"'s enclosing capsule)",
                        robot.link(e.link).name
                    ),
                ));
            }
        }
        if own.is_none() {
            if at.z <= 0.0 {
                return Err(invalid(
                    scenario,
                    &key("position"),
                    Some(show(s.position)),
                    "must be above the floor (z > 0)".into(),
                ));
            }
            if fixtures.iter().any(|b| b.distance_to(at) == 0.0) {
                return Err(invalid(
                    scenario,
                    &key("position"),
                    Some(show(s.position)),
                    "is inside the fixed cell (a conveyor or a table)".into(),
                ));
            }
        }
        sensors.push(Sensor {
            name: s.name.clone(),
            kind: s.kind,
            mount,
            rate: s.rate,
            latency: s.latency,
            seed: s.seed,
        });
    }
    let p = &scenario.perception;
    let filters = Filters {
        margin: p.margin,
        sigmas: p.noise_sigmas,
        min_neighbors: p.min_neighbors,
        neighbor_radius: p.neighbor_radius,
    };
    Ok(Some(Perception::new(sensors, fixtures, filters, p.unseen, scenario.safety.human_speed, scenario.dt)))
}
