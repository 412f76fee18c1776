//! The perception overlay (`render.overlays.perception`): each sensor's
//! frustum, the points its newest observation kept (coloured by sensor),
//! and the perceived co-worker beside the true one: a tracker's parts as
//! wire cages in the sensor's colour, and under the `unseen` policy the
//! last cloud that saw the co-worker, in grey. World frame (m), Z up.

use glam::{Mat4, Quat, Vec3};

use super::overlays::cage;
use super::primitives::Primitives;
use super::scene::{DrawList, Material, Pass, srgb, v3};
use crate::math::{DAffine3, DVec3};
use crate::perception::{Mount, Sensor, SensorKind};
use crate::sim::Frame;

/// Colours of sensors 0, 1, … (cycled): cyan, magenta, lime, amber.
const COLORS: [(f32, f32, f32); 4] = [(0.05, 0.80, 0.95), (0.95, 0.20, 0.80), (0.55, 0.95, 0.15), (1.0, 0.70, 0.10)];

/// The colour of sensor `i` (sRGB, opaque).
pub fn sensor_color(i: usize) -> [f32; 4] {
    let (r, g, b) = COLORS[i % COLORS.len()];
    srgb(r, g, b, 1.0)
}

/// Length of a drawn frustum along the optical axis (m): long enough to
/// show where the sensor looks, short enough not to hide the cell.
const FRUSTUM_DEPTH: f64 = 0.45;

/// At most this many points of each observation are drawn (a stride
/// through the cloud's cell order); the controller uses them all.
const MAX_POINTS: usize = 6000;

/// Edge of the cube drawn for each point (m).
const POINT_SIZE: f32 = 0.018;

/// A sensor as the renderer needs it: its mount and the directions of its
/// field of view's corners in its optical frame (x right, y down, z
/// forward; z = 1).
#[derive(Debug, Clone, PartialEq)]
pub struct SensorView {
    mount: Mount,
    corners: [DVec3; 4],
}

impl SensorView {
    /// The view of `sensor`.
    pub fn new(sensor: &Sensor) -> Self {
        let corners = match &sensor.kind {
            SensorKind::Depth(d) => {
                let k = &d.intrinsics;
                let (w, h) = (k.width as f64, k.height as f64);
                [(0.0, 0.0), (w, 0.0), (w, h), (0.0, h)]
                    .map(|(u, v)| DVec3::new((u - k.cx) / k.fx, (v - k.cy) / k.fy, 1.0))
            }
            SensorKind::Skeleton(t) => {
                let (x, y) = ((t.fov.0 * 0.5).tan(), (t.fov.1 * 0.5).tan());
                [(-x, -y), (x, -y), (x, y), (-x, y)].map(|(a, b)| DVec3::new(a, b, 1.0))
            }
        };
        Self { mount: sensor.mount, corners }
    }
}

/// Add the perception overlay of `frame` for `sensors` to `list`.
pub(super) fn draw(p: &Primitives, sensors: &[SensorView], frame: &Frame<'_>, list: &mut DrawList) {
    let Some(perception) = frame.perception else { return };
    for (i, s) in sensors.iter().enumerate() {
        frustum(list, p, &s.mount.pose(frame.link_poses), &s.corners, sensor_color(i));
    }
    for o in perception.observations.iter() {
        let color = sensor_color(o.sensor);
        points(list, p, o.cloud.points(), color);
        for (_, c) in &o.parts {
            cage(list, p, v3(c.a), v3(c.b), c.radius as f32, color);
        }
    }
    // Unseen now: what the controller holds on to.
    if !perception.seen {
        let grey = srgb(0.55, 0.55, 0.58, 1.0);
        let grown = perception.grown as f32;
        points(list, p, perception.coworker.cloud.points(), grey);
        for (_, c) in &perception.coworker.parts {
            cage(list, p, v3(c.a), v3(c.b), c.radius as f32 + grown, grey);
        }
    }
}

fn points(list: &mut DrawList, p: &Primitives, points: &[DVec3], color: [f32; 4]) {
    let stride = points.len().div_ceil(MAX_POINTS).max(1);
    for q in points.iter().step_by(stride) {
        let model = Mat4::from_scale_rotation_translation(Vec3::splat(POINT_SIZE), Quat::IDENTITY, v3(*q));
        list.add(Pass::Overlay, p.cube, model, color, Material::Unlit);
    }
}

/// The pyramid from the optical centre to the corners at
/// [`FRUSTUM_DEPTH`], and a small box for the sensor's body.
fn frustum(list: &mut DrawList, p: &Primitives, pose: &DAffine3, corners: &[DVec3; 4], color: [f32; 4]) {
    let apex = v3(pose.translation);
    let at: Vec<Vec3> = corners.iter().map(|c| v3(pose.transform_point3(*c * FRUSTUM_DEPTH))).collect();
    let width = 0.006;
    for (k, c) in at.iter().enumerate() {
        list.line(p, apex, *c, width, color);
        list.line(p, *c, at[(k + 1) % at.len()], width, color);
    }
    let rotation = Quat::from_mat3(&pose.matrix3.as_mat3());
    let body = Mat4::from_scale_rotation_translation(Vec3::new(0.09, 0.03, 0.03), rotation, apex);
    list.add(Pass::Caster, p.cube, body, srgb(0.12, 0.12, 0.14, 1.0), Material::Lit);
}
