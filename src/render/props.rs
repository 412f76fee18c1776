//! The things in the cell, as instances: the co-worker (colours, hard hat,
//! the enclosing capsules of the d0 envelope), conveyors and furniture.

use glam::{Mat4, Quat, Vec3};

use super::primitives::{Primitives, cylinder_between};
use super::scene::{DrawList, Material, Pass, Table, srgb, v3};
use crate::control::Conveyor;
use crate::human::{Body, BodyPart};

/// Colours of the co-workers: skin, hi-vis shirts (one per co-worker, in
/// turn), work trousers, shoes, hard hat.
mod palette {
    pub const SKIN: (f32, f32, f32) = (0.86, 0.64, 0.50);
    /// Orange (the first co-worker, as always), green, blue, magenta,
    /// yellow (last of the bright ones: the FANUC is yellow), red, cyan,
    /// white.
    pub const SHIRTS: [(f32, f32, f32); 8] = [
        (0.96, 0.45, 0.10),
        (0.30, 0.80, 0.25),
        (0.18, 0.45, 0.90),
        (0.80, 0.25, 0.75),
        (0.93, 0.86, 0.12),
        (0.85, 0.15, 0.15),
        (0.15, 0.80, 0.80),
        (0.92, 0.92, 0.90),
    ];
    pub const TROUSERS: (f32, f32, f32) = (0.20, 0.24, 0.32);
    pub const SHOES: (f32, f32, f32) = (0.10, 0.09, 0.09);
    pub const HELMET: (f32, f32, f32) = (0.95, 0.95, 0.92);
}

/// The colour of co-worker `index`'s `part`.
fn body_color(part: BodyPart, index: usize) -> [f32; 4] {
    use BodyPart::*;
    let (r, g, b) = match part {
        Head | Neck | ForearmLeft | ForearmRight | HandLeft | HandRight => palette::SKIN,
        Torso | UpperArmLeft | UpperArmRight => palette::SHIRTS[index % palette::SHIRTS.len()],
        Pelvis | ThighLeft | ThighRight | ShinLeft | ShinRight => palette::TROUSERS,
        FootLeft | FootRight => palette::SHOES,
    };
    srgb(r, g, b, 1.0)
}

/// Five capsules that enclose the body (trunk, arms, legs), for drawing
/// the d0 envelope cheaply: each encloses every part of its group, so the
/// drawn shell contains the true envelope (it is at most a few centimetres
/// larger where a limb is bent).
pub fn envelope_capsules(body: &Body) -> [(Vec3, Vec3, f32); 5] {
    use BodyPart::*;
    let group = |parts: &[BodyPart], from: Vec3, to: Vec3| {
        let seg = to - from;
        let dist = |p: Vec3| {
            let t = if seg.length_squared() > 0.0 {
                ((p - from).dot(seg) / seg.length_squared()).clamp(0.0, 1.0)
            } else {
                0.0
            };
            (p - (from + seg * t)).length()
        };
        let r = parts
            .iter()
            .map(|&q| {
                let c = body.part(q);
                dist(v3(c.a)).max(dist(v3(c.b))) + c.radius as f32
            })
            .fold(0.0, f32::max);
        (from, to, r)
    };
    let pt = |q: BodyPart, end_b: bool| {
        let c = body.part(q);
        v3(if end_b { c.b } else { c.a })
    };
    let pelvis_mid = (pt(Pelvis, false) + pt(Pelvis, true)) * 0.5;
    [
        group(&[Head, Neck, Torso, Pelvis], pelvis_mid, pt(Head, false)),
        group(&[UpperArmLeft, ForearmLeft, HandLeft], pt(UpperArmLeft, false), pt(HandLeft, false)),
        group(&[UpperArmRight, ForearmRight, HandRight], pt(UpperArmRight, false), pt(HandRight, false)),
        group(&[ThighLeft, ShinLeft, FootLeft], pt(ThighLeft, false), pt(ShinLeft, true)),
        group(&[ThighRight, ShinRight, FootRight], pt(ThighRight, false), pt(ShinRight, true)),
    ]
}

/// Co-worker `index` (0-based; it picks the shirt colour).
pub(super) fn body(list: &mut DrawList, p: &Primitives, body: &Body, index: usize) {
    for part in BodyPart::ALL {
        let c = body.part(part);
        list.capsule(p, Pass::Caster, (v3(c.a), v3(c.b), c.radius as f32), (body_color(part, index), Material::Lit));
    }
    // A hard hat whose brim shows where the co-worker faces.
    let head = body.part(BodyPart::Head);
    let r = head.radius as f32;
    let centre = v3(head.a);
    let yaw = Quat::from_rotation_z(body.heading as f32);
    let (hr, hg, hb) = palette::HELMET;
    let helmet = srgb(hr, hg, hb, 1.0);
    list.add(
        Pass::Caster,
        p.sphere,
        Mat4::from_scale_rotation_translation(Vec3::new(1.1 * r, 1.05 * r, 0.8 * r), yaw, centre + Vec3::Z * (0.3 * r)),
        helmet,
        Material::Lit,
    );
    list.add(
        Pass::Caster,
        p.cylinder,
        Mat4::from_scale_rotation_translation(
            Vec3::new(1.25 * r, 1.1 * r, 0.08 * r),
            yaw,
            centre + yaw * Vec3::new(0.25 * r, 0.0, 0.3 * r),
        ),
        helmet,
        Material::Lit,
    );
}

pub(super) fn furniture(list: &mut DrawList, p: &Primitives, t: &Table) {
    let rot = Quat::from_rotation_z(t.yaw);
    let centre = Vec3::new(t.position.x, t.position.y, 0.0);
    let (l, w, h) = (t.size.x, t.size.y, t.size.z);
    let top = 0.04f32.min(h * 0.5);
    list.add(
        Pass::Fixed,
        p.cube,
        Mat4::from_scale_rotation_translation(Vec3::new(l, w, top), rot, centre + Vec3::Z * (h - top * 0.5)),
        srgb(0.62, 0.55, 0.46, 1.0),
        Material::Lit,
    );
    let leg = 0.05f32.min(l * 0.25).min(w * 0.25);
    for (sx, sy) in [(-1.0f32, -1.0f32), (1.0, -1.0), (-1.0, 1.0), (1.0, 1.0)] {
        let offset = rot * Vec3::new(sx * (l * 0.5 - leg), sy * (w * 0.5 - leg), (h - top) * 0.5);
        list.add(
            Pass::Fixed,
            p.cube,
            Mat4::from_scale_rotation_translation(Vec3::new(leg, leg, h - top), rot, centre + offset),
            srgb(0.30, 0.31, 0.33, 1.0),
            Material::Lit,
        );
    }
}

pub(super) fn conveyor(list: &mut DrawList, p: &Primitives, c: &Conveyor, t: f32) {
    let dir = c.direction();
    let yaw = dir.y.atan2(dir.x) as f32;
    let rot = Quat::from_rotation_z(yaw);
    let origin = Vec3::new(c.start.x as f32, c.start.y as f32, 0.0);
    let (len, w, h) = (c.length() as f32, c.width as f32, c.height as f32);
    let at = |x: f32, y: f32, z: f32| origin + rot * Vec3::new(x, y, z);
    let frame_color = srgb(0.36, 0.38, 0.42, 1.0);
    let rail_color = srgb(0.58, 0.60, 0.63, 1.0);
    let belt_color = srgb(0.16, 0.16, 0.17, 1.0);
    let rib_spacing = 0.12;
    list.add(
        Pass::Belt,
        p.cube,
        Mat4::from_scale_rotation_translation(Vec3::new(len, w, 0.04), rot, at(len * 0.5, 0.0, h - 0.02)),
        belt_color,
        Material::Belt { ribs: len / rib_spacing, offset: (c.speed as f32 * t / rib_spacing).fract() },
    );
    for side in [-1.0f32, 1.0] {
        list.add(
            Pass::Fixed,
            p.cube,
            Mat4::from_scale_rotation_translation(
                Vec3::new(len + 0.1, 0.05, 0.13),
                rot,
                at(len * 0.5, side * (w * 0.5 + 0.025), h - 0.035),
            ),
            rail_color,
            Material::Lit,
        );
        for x in [0.12, len - 0.12] {
            list.add(
                Pass::Fixed,
                p.cube,
                Mat4::from_scale_rotation_translation(
                    Vec3::new(0.06, 0.06, h - 0.1),
                    rot,
                    at(x, side * (w * 0.5 - 0.02), (h - 0.1) * 0.5),
                ),
                frame_color,
                Material::Lit,
            );
        }
    }
    for x in [0.0, len] {
        list.add(
            Pass::Fixed,
            p.cylinder,
            cylinder_between(at(x, -w * 0.5, h - 0.05), at(x, w * 0.5, h - 0.05), 0.05),
            rail_color,
            Material::Lit,
        );
    }
}
