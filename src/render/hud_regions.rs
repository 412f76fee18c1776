//! Where the HUD paints, for the CPU painter: egui's shapes split into
//! groups that touch no other group, and the disjoint pixel rectangles
//! their meshes cover, so that each rectangle is painted once over the
//! image read back, in egui's order.

use std::collections::HashMap;

/// The pixel rectangle (x0, y0, x1, y1) a mesh can touch: its vertices'
/// bounds within its clip rectangle (rounded as egui-wgpu rounds scissors)
/// and the image; `None` when empty.
pub(super) fn mesh_bounds(mesh: &egui::Mesh, clip: egui::Rect, ppp: f32, size: [u32; 2]) -> Option<[u32; 4]> {
    let (mut lo, mut hi) = (egui::pos2(f32::INFINITY, f32::INFINITY), egui::pos2(f32::NEG_INFINITY, f32::NEG_INFINITY));
    for v in &mesh.vertices {
        lo = lo.min(v.pos);
        hi = hi.max(v.pos);
    }
    let px = |v: f32, max: u32| ((v * ppp).round().max(0.0) as u32).min(max);
    let clip = [px(clip.min.x, size[0]), px(clip.min.y, size[1]), px(clip.max.x, size[0]), px(clip.max.y, size[1])];
    let floor = |v: f32, max: u32| ((v * ppp).floor().max(0.0) as u32).min(max);
    let ceil = |v: f32, max: u32| ((v * ppp).ceil().max(0.0) as u32 + 1).min(max);
    let b = [
        floor(lo.x, size[0]).max(clip[0]),
        floor(lo.y, size[1]).max(clip[1]),
        ceil(hi.x, size[0]).min(clip[2]),
        ceil(hi.y, size[1]).min(clip[3]),
    ];
    (b[0] < b[2] && b[1] < b[3]).then_some(b)
}

/// Whether rectangle `b` lies within `region`.
pub(super) fn inside(b: &[u32; 4], region: &[u32; 4]) -> bool {
    b[0] >= region[0] && b[1] >= region[1] && b[2] <= region[2] && b[3] <= region[3]
}

/// Margin around each shape's visual bounds (points) within which two
/// shapes are painted as one group: more than egui's feathering (one pixel)
/// at any scale the HUD is drawn at.
pub(super) const GROUP_MARGIN: f32 = 4.0;

/// `shapes` (in paint order) split into groups whose visual bounds, grown
/// by `margin` (points), touch no other group's: each group keeps its
/// shapes' order, and groups come in the order of their first shape. No
/// pixel is painted by two groups, so painting them one after another
/// gives what painting the shapes in order gives.
pub(super) fn groups(shapes: Vec<egui::epaint::ClippedShape>, margin: f32) -> Vec<Vec<egui::epaint::ClippedShape>> {
    let rects: Vec<egui::Rect> = shapes
        .iter()
        .map(|s| {
            (s.transform_after_tessellation * s.shape.visual_bounding_rect()).intersect(s.clip_rect).expand(margin)
        })
        .collect();
    // Union-find over the pairs that touch (a HUD has a few dozen shapes).
    let mut parent: Vec<usize> = (0..shapes.len()).collect();
    fn root(parent: &mut [usize], mut i: usize) -> usize {
        while parent[i] != i {
            parent[i] = parent[parent[i]];
            i = parent[i];
        }
        i
    }
    for i in 0..rects.len() {
        for j in i + 1..rects.len() {
            if rects[i].is_positive() && rects[j].is_positive() && rects[i].intersects(rects[j]) {
                let (a, b) = (root(&mut parent, i), root(&mut parent, j));
                parent[a.max(b)] = a.min(b);
            }
        }
    }
    let mut groups: Vec<Vec<egui::epaint::ClippedShape>> = Vec::new();
    let mut index_of_root: HashMap<usize, usize> = HashMap::new();
    for (i, shape) in shapes.into_iter().enumerate() {
        let r = root(&mut parent, i);
        let k = *index_of_root.entry(r).or_insert_with(|| {
            groups.push(Vec::new());
            groups.len() - 1
        });
        groups[k].push(shape);
    }
    groups
}

/// Disjoint rectangles covering `bounds`: overlapping ones merged.
pub(super) fn regions(mut rects: Vec<[u32; 4]>) -> Vec<[u32; 4]> {
    let overlap = |a: &[u32; 4], b: &[u32; 4]| a[0] < b[2] && b[0] < a[2] && a[1] < b[3] && b[1] < a[3];
    let mut merged = true;
    while merged {
        merged = false;
        'outer: for i in 0..rects.len() {
            for j in i + 1..rects.len() {
                if overlap(&rects[i], &rects[j]) {
                    let (a, b) = (rects[i], rects.swap_remove(j));
                    rects[i] = [a[0].min(b[0]), a[1].min(b[1]), a[2].max(b[2]), a[3].max(b[3])];
                    merged = true;
                    break 'outer;
                }
            }
        }
    }
    rects
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn overlapping_regions_merge_and_apart_ones_stay() {
        let panel = [10, 10, 200, 120];
        let glyph = [20, 20, 30, 34];
        let label = [1100, 690, 1270, 712];
        let mut r = regions(vec![panel, glyph, label]);
        r.sort();
        assert_eq!(r, vec![panel, label]);
        // Touching edges (half-open) do not overlap.
        assert_eq!(regions(vec![[0, 0, 10, 10], [10, 0, 20, 10]]).len(), 2);
        assert_eq!(regions(vec![[0, 0, 10, 10], [5, 5, 20, 20], [18, 18, 30, 30]]), vec![[0, 0, 30, 30]]);
    }

    #[test]
    fn a_mesh_touches_its_vertices_pixels_within_its_clip_and_the_image() {
        let mut mesh = egui::Mesh::default();
        mesh.colored_vertex(egui::pos2(10.2, 5.0), egui::Color32::WHITE);
        mesh.colored_vertex(egui::pos2(40.7, 25.5), egui::Color32::WHITE);
        let everywhere = egui::Rect::EVERYTHING;
        assert_eq!(mesh_bounds(&mesh, everywhere, 1.0, [100, 100]), Some([10, 5, 42, 27]));
        // Points → pixels.
        assert_eq!(mesh_bounds(&mesh, everywhere, 2.0, [100, 100]), Some([20, 10, 83, 52]));
        let clip = egui::Rect::from_min_max(egui::pos2(0.0, 0.0), egui::pos2(20.0, 20.0));
        assert_eq!(mesh_bounds(&mesh, clip, 1.0, [100, 100]), Some([10, 5, 20, 20]));
        assert_eq!(mesh_bounds(&mesh, everywhere, 1.0, [30, 15]), Some([10, 5, 30, 15]));
        let away = egui::Rect::from_min_max(egui::pos2(60.0, 60.0), egui::pos2(70.0, 70.0));
        assert_eq!(mesh_bounds(&mesh, away, 1.0, [100, 100]), None);
    }

    #[test]
    fn shapes_apart_are_separate_groups_in_paint_order_and_touching_ones_one() {
        let rect = |x0: f32, y0: f32, x1: f32, y1: f32| {
            let r = egui::Rect::from_min_max(egui::pos2(x0, y0), egui::pos2(x1, y1));
            egui::epaint::ClippedShape {
                clip_rect: egui::Rect::EVERYTHING,
                shape: egui::Shape::rect_filled(r, 0.0, egui::Color32::WHITE),
                transform_after_tessellation: egui::emath::TSTransform::IDENTITY,
            }
        };
        let panel = rect(10.0, 10.0, 200.0, 120.0);
        let label = rect(1100.0, 690.0, 1270.0, 712.0);
        let text = rect(20.0, 20.0, 60.0, 34.0);
        // Within the margin of the panel, though not overlapping it.
        let beside = rect(202.0, 10.0, 220.0, 20.0);
        let g = groups(vec![panel.clone(), label.clone(), text.clone(), beside.clone()], GROUP_MARGIN);
        let bounds =
            |g: &Vec<egui::epaint::ClippedShape>| g.iter().map(|s| s.shape.visual_bounding_rect()).collect::<Vec<_>>();
        assert_eq!(g.len(), 2);
        assert_eq!(bounds(&g[0]), bounds(&vec![panel, text, beside]));
        assert_eq!(bounds(&g[1]), bounds(&vec![label.clone()]));
        // A shape clipped away from its neighbour is apart from it.
        let mut clipped = label;
        clipped.clip_rect = egui::Rect::from_min_max(egui::pos2(0.0, 0.0), egui::pos2(1.0, 1.0));
        assert_eq!(groups(vec![rect(1100.0, 600.0, 1270.0, 700.0), clipped], GROUP_MARGIN).len(), 2);
    }
}
