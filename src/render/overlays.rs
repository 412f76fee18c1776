//! The overlays drawn over the cell, each switchable in `[render.overlays]`:
//! the minimum-distance segment, the nominal trajectory and current goal,
//! the TCP trail, the d0 envelope, the robot's capsule proxies and what
//! the sensors perceive (render/sensed.rs). Frames:
//! world (m), Z up.

use glam::{Mat4, Quat, Vec3};

use super::primitives::Primitives;
use super::props;
use super::scene::{DrawList, InstanceRaw, Material, Pass, SceneStatic, srgb, v3};
use crate::math::DVec3;
use crate::sim::Frame;

/// Which overlays to draw.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Overlays {
    /// The P_r–P_o segment: green while d ≥ d0; inside d0 (repulsion on)
    /// yellow at d0 to red at contact, as the HUD colours d_min.
    pub distance: bool,
    /// The d0 envelope around the co-worker.
    pub envelope: bool,
    /// The TCP trail.
    pub trail: bool,
    /// The nominal pick-and-place trajectory.
    pub trajectory: bool,
    /// The text HUD.
    pub hud: bool,
    /// The robot's capsule proxies, as wire cages: what d_min is measured
    /// to at `distance.geometry = "capsules"` (the default), so P_r lies on
    /// one of them. Off by default.
    pub proxies: bool,
    /// In a cell with sensors: each sensor's frustum, the points its newest
    /// observation kept (coloured by sensor) and the perceived co-worker
    /// (render/sensed.rs). On by default.
    pub perception: bool,
    /// Length of the TCP trail (s).
    pub trail_seconds: f64,
}

impl Default for Overlays {
    fn default() -> Self {
        Self {
            distance: true,
            envelope: true,
            trail: true,
            trajectory: true,
            hud: true,
            proxies: false,
            perception: true,
            trail_seconds: 6.0,
        }
    }
}

/// State the overlays keep between frames (the TCP trail).
#[derive(Debug, Clone, Default)]
pub struct OverlayState {
    trail: std::collections::VecDeque<(f64, Vec3)>,
}

impl OverlayState {
    /// Record the TCP at a rendered frame, forgetting samples older than
    /// `seconds`.
    pub fn push(&mut self, time: f64, tcp: DVec3, seconds: f64) {
        self.trail.push_back((time, v3(tcp)));
        while self.trail.front().is_some_and(|(t, _)| time - t > seconds) {
            self.trail.pop_front();
        }
    }
}

/// Add the overlays `overlays` asks for to `list`.
pub(super) fn draw(
    scene: &SceneStatic,
    frame: &Frame<'_>,
    overlays: &Overlays,
    state: &OverlayState,
    list: &mut DrawList,
) {
    let p = &scene.prims;
    let d0 = scene.d0;
    let d = frame.proximity.distance as f32;
    if overlays.distance {
        let red = Vec3::new(0.95, 0.08, 0.05);
        let yellow = Vec3::new(1.0, 0.80, 0.05);
        let green = Vec3::new(0.10, 0.85, 0.25);
        let c = if d >= d0 { green } else { red.lerp(yellow, (d / d0).clamp(0.0, 1.0)) };
        let color = [c.x, c.y, c.z, 1.0];
        let (a, b) = (v3(frame.proximity.human_point), v3(frame.proximity.robot_point));
        list.line(p, a, b, 0.011, color);
        for e in [a, b] {
            list.add(
                Pass::Overlay,
                p.sphere,
                Mat4::from_scale_rotation_translation(Vec3::splat(0.03), Quat::IDENTITY, e),
                color,
                Material::Unlit,
            );
        }
    }
    if overlays.trajectory && scene.trajectory.len() > 1 {
        let color = srgb(0.85, 0.25, 0.90, 1.0);
        for w in scene.trajectory.windows(2) {
            dashed(list, p, w[0], w[1], color);
        }
        let goal = v3(frame.goal);
        list.add(
            Pass::Overlay,
            p.sphere,
            Mat4::from_scale_rotation_translation(Vec3::splat(0.02), Quat::IDENTITY, goal),
            srgb(0.95, 0.85, 0.20, 1.0),
            Material::Unlit,
        );
    }
    if overlays.trail {
        let n = state.trail.len();
        for (i, w) in state.trail.iter().collect::<Vec<_>>().windows(2).enumerate() {
            let age = 1.0 - (i as f32 + 1.0) / n as f32;
            let c = Vec3::new(0.10, 0.70, 0.95).lerp(Vec3::new(0.05, 0.20, 0.35), age * 0.8);
            list.line(p, w[0].1, w[1].1, 0.009, [c.x, c.y, c.z, 1.0]);
        }
    }
    if overlays.proxies {
        let color = srgb(0.10, 0.22, 0.50, 1.0);
        for (link, c) in &scene.proxies {
            let pose = &frame.link_poses[link.0];
            let (a, b) = (v3(pose.transform_point3(c.a)), v3(pose.transform_point3(c.b)));
            cage(list, p, a, b, c.radius as f32, color);
        }
    }
    if overlays.perception {
        super::sensed::draw(p, &scene.sensors, frame, list);
    }
    if overlays.envelope {
        let color = if d < d0 { [1.0, 0.45, 0.08, 0.22] } else { [0.30, 0.60, 1.0, 0.16] };
        // The convex hull of the enclosing capsules grown by d0: it contains
        // every point within d0 of the body (of the nearest co-worker).
        let nearest = &frame.bodies[frame.truth.coworker.min(frame.bodies.len() - 1)];
        let spheres: Vec<(Vec3, f32)> =
            props::envelope_capsules(nearest).iter().flat_map(|&(a, b, r)| [(a, r + d0), (b, r + d0)]).collect();
        scene.shell.vertices(&spheres, &mut list.shell_vertices);
        list.shell = Some(InstanceRaw::new(Mat4::IDENTITY, color, Material::Shell));
    }
}

fn dashed(list: &mut DrawList, p: &Primitives, a: Vec3, b: Vec3, color: [f32; 4]) {
    let len = (b - a).length();
    let dash = 0.05;
    let n = (len / dash).floor() as usize;
    for k in (0..n).step_by(2) {
        let s0 = k as f32 * dash / len;
        let s1 = ((k as f32 + 1.0) * dash / len).min(1.0);
        list.line(p, a.lerp(b, s0), a.lerp(b, s1), 0.006, color);
    }
}

/// Segments of a capsule's wire cage: a ring at each end of its axis, four
/// lines along it, and two half rings over each cap.
const CAGE_SEGMENTS: usize = 16;

/// The capsule with axis `a`–`b` and radius `r` as a wire cage of thin
/// lines, so that the link it encloses stays visible.
pub(super) fn cage(list: &mut DrawList, p: &Primitives, a: Vec3, b: Vec3, r: f32, color: [f32; 4]) {
    let axis = (b - a).try_normalize().unwrap_or(Vec3::Z);
    let (u, v) = axis.any_orthonormal_pair();
    let step = std::f32::consts::TAU / CAGE_SEGMENTS as f32;
    let at = |centre: Vec3, k: usize| {
        let (s, c) = (k as f32 * step).sin_cos();
        centre + r * (u * c + v * s)
    };
    let width = 0.004;
    for centre in [a, b] {
        for k in 0..CAGE_SEGMENTS {
            list.line(p, at(centre, k), at(centre, k + 1), width, color);
        }
    }
    for k in (0..CAGE_SEGMENTS).step_by(CAGE_SEGMENTS / 4) {
        list.line(p, at(a, k), at(b, k), width, color);
    }
    for (centre, out) in [(a, -axis), (b, axis)] {
        for side in [u, v] {
            let arc = |k: usize| {
                let (s, c) = (k as f32 * step).sin_cos();
                centre + r * (side * c + out * s)
            };
            for k in 0..CAGE_SEGMENTS / 2 {
                list.line(p, arc(k), arc(k + 1), width, color);
            }
        }
    }
}
