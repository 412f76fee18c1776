//! The text HUD, laid out and tessellated by egui after the scene, over the
//! resolved (single-sample) image: egui anti-aliases its shapes and glyphs
//! itself, and at 4× MSAA the software rasteriser blended every glyph four
//! times over.
//!
//! Frames read back get it painted on the CPU ([`Hud::paint_pixels`],
//! with `dream-soft-render`): on a software GPU its pass cost ~5 ms of CPU
//! a 720p frame (a large shader for a few thousand small triangles), on the
//! CPU it is a fraction of a millisecond. Frames shown in the viewer's
//! window stay on the GPU ([`Hud::upload`], [`Hud::paint`], egui-wgpu), and
//! so do HUDs too large for the CPU rasteriser's budgets (at 1920×1080 its
//! regions and font atlas already outgrow its limits): the two painters
//! agree (tests/snapshots.rs).
//!
//! It shows:
//! scenario name, time, task state, d_min, the ISO/TS 15066 protective
//! distance S_p and its margin, and f_rep.
//!
//! The HUD must depend on its text only, never on what was drawn before:
//! animations are off, the panel sits at a fixed position, the camera label
//! is painted at an explicit anchor, and the one-off invisible "sizing"
//! pass egui makes for a new area is spent at construction.

use std::collections::HashMap;

use dream_soft_render as soft;

use super::RenderError;
use super::hud_regions::{GROUP_MARGIN, groups, inside, mesh_bounds, regions};
use super::target::COLOR_FORMAT;

/// What the HUD shows.
#[derive(Debug, Clone, PartialEq)]
pub struct HudText {
    /// Scenario name.
    pub title: String,
    /// Simulated time (s).
    pub time: f64,
    /// Task state name.
    pub state: &'static str,
    /// Whether the state is Avoid.
    pub avoiding: bool,
    /// d_min (m).
    pub d_min: f64,
    /// d0 (m).
    pub d0: f64,
    /// In a cell of several co-workers: the nearest (1-based, on the true
    /// bodies); `None` with one.
    pub nearest: Option<usize>,
    /// f_rep (m/s).
    pub f_rep: f64,
    /// ISO/TS 15066 speed and separation monitoring: the protective
    /// separation distance S_p and the margin d_min − S_p (m), when shown.
    pub ssm: Option<(f64, f64)>,
    /// Completed cycles, for pick and place.
    pub cycles: Option<u32>,
    /// In a cell with sensors: what perception gave (`d_min` above is
    /// then the perceived distance).
    pub sensed: Option<HudSensed>,
    /// Camera name.
    pub camera: String,
}

/// The HUD's perception line.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HudSensed {
    /// d_min on the true body (m).
    pub true_d_min: f64,
    /// Whether the newest fusion saw the co-worker.
    pub seen: bool,
    /// Points in the newest fusion.
    pub points: usize,
    /// Age of the newest observation (s), if any.
    pub age: Option<f64>,
}

impl HudSensed {
    /// The line for `frame`; `None` without sensors.
    pub fn of(frame: &crate::sim::Frame<'_>) -> Option<Self> {
        frame.perception.map(|p| Self {
            true_d_min: frame.truth.proximity.distance,
            seen: p.seen,
            points: p.points,
            age: p.age,
        })
    }
}

/// egui context and renderers for offscreen HUDs.
pub struct Hud {
    ctx: egui::Context,
    renderer: egui_wgpu::Renderer,
    cpu: Cpu,
}

/// The CPU painter: its renderer, egui's textures in it, and a texture
/// holding the image under the region being painted.
struct Cpu {
    renderer: soft::SoftwareRenderer,
    /// egui's textures in it, with their sizes in bytes.
    textures: HashMap<egui::TextureId, (soft::TextureId, usize)>,
    backdrop: Option<(soft::TextureId, [usize; 2])>,
    /// The image under the region being painted (reused).
    under: Vec<u8>,
    vertices: Vec<soft::Vertex>,
    /// False once a texture did not fit its budget: from then on the HUD
    /// is painted on the GPU.
    usable: bool,
}

impl Cpu {
    /// Whether a HUD whose meshes touch `regions` can be painted here: each
    /// region within the rasteriser's surface limit, and egui's textures
    /// plus the largest region's backdrop within its texture budget (large
    /// images, whose fonts fill a large atlas, go to the GPU).
    fn fits(&self, regions: &[[u32; 4]]) -> bool {
        let pixels = |r: &[u32; 4]| (r[2] - r[0]) as usize * (r[3] - r[1]) as usize;
        let textures: usize = self.textures.values().map(|(_, bytes)| bytes).sum();
        let backdrop = regions.iter().map(pixels).max().unwrap_or(0) * 4;
        self.usable
            && regions.iter().all(|r| pixels(r) <= soft::MAX_SURFACE_PIXELS)
            && textures + backdrop <= soft::MAX_TEXTURE_BYTES
    }
}

impl std::fmt::Debug for Hud {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Hud").finish_non_exhaustive()
    }
}

/// A HUD laid out and tessellated, ready to paint.
pub struct PreparedHud {
    jobs: Vec<egui::ClippedPrimitive>,
    screen: egui_wgpu::ScreenDescriptor,
    free: Vec<egui::TextureId>,
    /// Per job, the pixels its mesh can touch ([`mesh_bounds`]).
    bounds: Vec<Option<[u32; 4]>>,
    /// Those bounds, overlapping ones merged: where the CPU paints.
    regions: Vec<[u32; 4]>,
    /// Whether the CPU can paint it ([`PreparedHud::on_cpu`]).
    on_cpu: bool,
}

impl PreparedHud {
    /// Whether [`Hud::paint_pixels`] can paint this HUD; otherwise it must
    /// go through [`Hud::upload`] and [`Hud::paint`].
    pub fn on_cpu(&self) -> bool {
        self.on_cpu
    }
}

impl std::fmt::Debug for PreparedHud {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("PreparedHud").field("jobs", &self.jobs.len()).finish_non_exhaustive()
    }
}

fn soft_error(e: soft::Error) -> RenderError {
    RenderError::Gpu(format!("painting the HUD: {e}"))
}

impl Hud {
    /// A HUD renderer for a single-sample pass without depth over the
    /// resolved image ([`super::target::Target::overlay_attachment`]), and
    /// for painting into read-back pixels.
    pub fn new(device: &wgpu::Device, queue: &wgpu::Queue, size: [u32; 2]) -> Result<Self, RenderError> {
        let renderer = egui_wgpu::Renderer::new(
            device,
            COLOR_FORMAT,
            egui_wgpu::RendererOptions {
                msaa_samples: 1,
                depth_stencil_format: None,
                dithering: false,
                ..Default::default()
            },
        );
        let ctx = egui::Context::default();
        ctx.set_visuals(egui::Visuals::dark());
        // No animations: a frame must depend on its state only.
        ctx.all_styles_mut(|s| s.animation_time = 0.0);
        let cpu = Cpu {
            renderer: soft::SoftwareRenderer::default(),
            textures: HashMap::new(),
            backdrop: None,
            under: Vec::new(),
            vertices: Vec::new(),
            usable: true,
        };
        let mut hud = Self { ctx, renderer, cpu };
        let warm_up = HudText {
            title: String::new(),
            time: 0.0,
            state: "hold",
            avoiding: false,
            d_min: 0.0,
            d0: 1.0,
            nearest: None,
            f_rep: 0.0,
            ssm: None,
            cycles: None,
            sensed: None,
            camera: String::new(),
        };
        let prepared = hud.prepare(device, queue, size, &warm_up)?;
        hud.release(prepared)?;
        Ok(hud)
    }

    /// The HUD's scale: a constant share of the frame's height, but never
    /// so small that its 13-point figures fall below 8 px.
    fn pixels_per_point(size: [u32; 2]) -> f32 {
        (size[1] as f32 / 620.0).max(0.62)
    }

    fn run(&self, text: &HudText, size: [u32; 2]) -> egui::FullOutput {
        let ppp = Self::pixels_per_point(size);
        let mut input = egui::RawInput {
            screen_rect: Some(egui::Rect::from_min_size(
                egui::Pos2::ZERO,
                egui::vec2(size[0] as f32 / ppp, size[1] as f32 / ppp),
            )),
            time: Some(text.time),
            ..Default::default()
        };
        input.viewports.entry(egui::ViewportId::ROOT).or_default().native_pixels_per_point = Some(ppp);
        self.ctx.run_pass(input, |ctx| panel(ctx, text, size[1] < COMPACT_BELOW_PX))
    }

    /// Apply the texture updates to both painters and hand back the ids to
    /// free after painting (the delta is left empty, as egui requires).
    fn apply_textures(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        delta: &mut egui::TexturesDelta,
    ) -> Result<Vec<egui::TextureId>, RenderError> {
        for (id, deltas) in std::mem::take(&mut delta.set) {
            for d in &deltas {
                self.renderer.update_texture(device, queue, id, d);
                let egui::ImageData::Color(image) = &d.image;
                let [w, h] = image.size;
                let bytes: &[u8] = bytemuck::cast_slice(&image.pixels);
                let cpu = &mut self.cpu;
                if !cpu.usable {
                    continue;
                }
                let done = match (d.pos, cpu.textures.get(&id)) {
                    (Some([x, y]), Some(&(t, _))) => cpu.renderer.update_texture(t, x, y, w, h, bytes),
                    _ => {
                        if let Some((old, _)) = cpu.textures.remove(&id) {
                            cpu.renderer.free_texture(old).map_err(soft_error)?;
                        }
                        cpu.renderer.create_texture(w, h, bytes).map(|t| {
                            cpu.textures.insert(id, (t, w * h * 4));
                        })
                    }
                };
                // Over the CPU rasteriser's budget (a large image's font
                // atlas): the GPU paints from now on.
                if done.is_err() {
                    cpu.usable = false;
                }
            }
        }
        Ok(std::mem::take(&mut delta.free).into_iter().collect())
    }

    /// Lay out and tessellate the HUD, and apply egui's texture updates.
    pub fn prepare(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        size: [u32; 2],
        text: &HudText,
    ) -> Result<PreparedHud, RenderError> {
        let mut output = self.run(text, size);
        let free = self.apply_textures(device, queue, &mut output.textures_delta)?;
        // Tessellated group by group: egui merges every shape with the same
        // texture and clip into one mesh, which would make the panel and the
        // camera label in opposite corners one region of nearly the whole
        // image for the CPU painter to copy.
        let jobs = groups(std::mem::take(&mut output.shapes), GROUP_MARGIN)
            .into_iter()
            .flat_map(|group| self.ctx.tessellate(group, output.pixels_per_point))
            .collect::<Vec<_>>();
        let screen = egui_wgpu::ScreenDescriptor { size_in_pixels: size, pixels_per_point: output.pixels_per_point };
        let bounds: Vec<Option<[u32; 4]>> = jobs
            .iter()
            .map(|job| match &job.primitive {
                egui::epaint::Primitive::Mesh(mesh) => mesh_bounds(mesh, job.clip_rect, screen.pixels_per_point, size),
                egui::epaint::Primitive::Callback(_) => None,
            })
            .collect();
        let regions = regions(bounds.iter().flatten().copied().collect());
        let on_cpu = self.cpu.fits(&regions);
        Ok(PreparedHud { jobs, screen, free, bounds, regions, on_cpu })
    }

    /// Upload a prepared HUD's buffers for [`Hud::paint`] (before the pass
    /// begins).
    pub fn upload(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        encoder: &mut wgpu::CommandEncoder,
        prepared: &PreparedHud,
    ) {
        let extra = self.renderer.update_buffers(device, queue, encoder, &prepared.jobs, &prepared.screen);
        if !extra.is_empty() {
            queue.submit(extra);
        }
    }

    /// Paint a prepared and uploaded HUD into the current pass.
    pub fn paint(&mut self, pass: &mut wgpu::RenderPass<'static>, prepared: &PreparedHud) {
        self.renderer.render(pass, &prepared.jobs, &prepared.screen);
    }

    /// Paint a prepared HUD over `pixels`: tightly packed sRGB RGBA8 rows of
    /// the size it was prepared for, opaque. Each region egui draws in is
    /// handed to the CPU rasteriser with the image under it, painted
    /// (premultiplied source-over, as on the GPU) and copied back.
    pub fn paint_pixels(&mut self, prepared: &PreparedHud, pixels: &mut [u8]) -> Result<(), RenderError> {
        let [width, height] = prepared.screen.size_in_pixels;
        let (w, h) = (width as usize, height as usize);
        if pixels.len() != w * h * 4 {
            return Err(RenderError::Gpu(format!(
                "painting the HUD: {} bytes for a {width}×{height} image",
                pixels.len()
            )));
        }
        let ppp = prepared.screen.pixels_per_point;
        let meshes: Vec<(&egui::Mesh, [u32; 4])> = prepared
            .jobs
            .iter()
            .zip(&prepared.bounds)
            .filter_map(|(job, b)| match &job.primitive {
                egui::epaint::Primitive::Mesh(mesh) => Some((mesh, (*b)?)),
                egui::epaint::Primitive::Callback(_) => None,
            })
            .collect();
        for &region in &prepared.regions {
            let [x0, y0, x1, y1] = region.map(|v| v as usize);
            let (rw, rh) = (x1 - x0, y1 - y0);
            let cpu = &mut self.cpu;
            cpu.under.clear();
            for row in y0..y1 {
                cpu.under.extend_from_slice(&pixels[(row * w + x0) * 4..(row * w + x1) * 4]);
            }
            let backdrop = match cpu.backdrop {
                Some((t, s)) if s == [rw, rh] => {
                    cpu.renderer.update_texture(t, 0, 0, rw, rh, &cpu.under).map_err(soft_error)?;
                    t
                }
                other => {
                    if let Some((t, _)) = other {
                        cpu.renderer.free_texture(t).map_err(soft_error)?;
                    }
                    let t = cpu.renderer.create_texture(rw, rh, &cpu.under).map_err(soft_error)?;
                    cpu.backdrop = Some((t, [rw, rh]));
                    t
                }
            };
            let mut frame = cpu.renderer.begin_frame(rw, rh).map_err(soft_error)?;
            let all = soft::ClipRect::new(0, 0, rw as u32, rh as u32);
            let whole = soft::Rect::from_min_max([0.0, 0.0], [rw as f32, rh as f32]);
            frame.textured_rect(whole, soft::Rect::FULL_UV, backdrop, soft::Color::WHITE, all).map_err(soft_error)?;
            for (mesh, b) in meshes.iter().filter(|(_, b)| inside(b, &region)) {
                let Some(&(texture, _)) = cpu.textures.get(&mesh.texture_id) else {
                    return Err(RenderError::Gpu(format!("painting the HUD: no texture {:?}", mesh.texture_id)));
                };
                cpu.vertices.clear();
                cpu.vertices.extend(mesh.vertices.iter().map(|v| {
                    let [r, g, b, a] = v.color.to_array();
                    soft::Vertex::new(
                        [v.pos.x * ppp - x0 as f32 - EDGE_BIAS, v.pos.y * ppp - y0 as f32 - EDGE_BIAS],
                        [v.uv.x, v.uv.y],
                        soft::Color::from_rgba_premultiplied(r, g, b, a),
                    )
                }));
                let clip = soft::ClipRect::new(b[0] - region[0], b[1] - region[1], b[2] - region[0], b[3] - region[1]);
                frame
                    .mesh(soft::Mesh { vertices: &cpu.vertices, indices: &mesh.indices, texture: Some(texture) }, clip)
                    .map_err(soft_error)?;
            }
            let painted = &frame.surface().pixels;
            for (k, row) in (y0..y1).enumerate() {
                pixels[(row * w + x0) * 4..(row * w + x1) * 4].copy_from_slice(&painted[k * rw * 4..(k + 1) * rw * 4]);
            }
        }
        Ok(())
    }

    /// Free what egui released (after painting; on the GPU, after the pass
    /// has ended).
    pub fn release(&mut self, prepared: PreparedHud) -> Result<(), RenderError> {
        for id in &prepared.free {
            self.renderer.free_texture(id);
            if let Some((t, _)) = self.cpu.textures.remove(id) {
                self.cpu.renderer.free_texture(t).map_err(soft_error)?;
            }
        }
        Ok(())
    }
}

/// Shift (px) of every vertex up and to the left for the CPU rasteriser.
/// egui puts edges on pixel centres (a panel's fill ends where its feather
/// begins, both at x.5), and a pixel whose centre lies on an edge shared
/// by two triangles must be drawn by one of them: GPUs give it to the
/// triangle right of or below the edge, the CPU rasteriser's paths for
/// fans and for axis-aligned quads disagree and can give it to neither (a
/// panel lost its right-hand column at 320×240). Shifted so, no centre
/// lies on an edge and each goes where the GPU puts it; colours sampled
/// across a one-pixel feather move by under one 8-bit step.
const EDGE_BIAS: f32 = 1.0 / 512.0;

/// Frames shorter than this (px) get the compact HUD: the scenario's short
/// name, fewer words, and tighter margins, so that at the floor of
/// [`Hud::pixels_per_point`] its text stays readable without covering
/// the cell (at 320×240 it takes about the top-left sixth).
const COMPACT_BELOW_PX: u32 = 400;

fn panel(ctx: &egui::Context, t: &HudText, compact: bool) {
    let white = egui::Color32::from_rgb(240, 240, 240);
    let grey = egui::Color32::from_rgb(185, 190, 196);
    let dist_color = if t.d_min <= 0.0 {
        egui::Color32::from_rgb(255, 70, 60)
    } else if t.d_min < t.d0 {
        egui::Color32::from_rgb(255, 170, 60)
    } else {
        egui::Color32::from_rgb(120, 230, 140)
    };
    let state_color =
        if t.avoiding { egui::Color32::from_rgb(255, 150, 40) } else { egui::Color32::from_rgb(130, 200, 255) };
    let background = egui::Color32::from_rgba_unmultiplied(18, 22, 28, 205);
    let (corner, margin) =
        if compact { (5.0, egui::Margin::symmetric(6, 4)) } else { (10.0, egui::Margin::symmetric(10, 8)) };
    egui::Area::new(egui::Id::unique("safecell hud")).fixed_pos(egui::pos2(corner, corner)).fade_in(false).show(
        ctx,
        |ui| {
            egui::Frame::new().fill(background).corner_radius(6.0).inner_margin(margin).show(ui, |ui| {
                ui.spacing_mut().item_spacing.y = if compact { 1.0 } else { 2.0 };
                ui.style_mut().wrap_mode = Some(egui::TextWrapMode::Extend);
                let mono = |s: String, c: egui::Color32| egui::RichText::new(s).monospace().size(13.0).color(c);
                let title = if compact { t.title.split(" - ").next().unwrap_or(&t.title) } else { &t.title };
                ui.label(egui::RichText::new(title).size(if compact { 14.0 } else { 15.0 }).strong().color(white));
                ui.horizontal(|ui| {
                    ui.label(mono(format!("t = {:7.2} s", t.time), white));
                    ui.label(mono(t.state.to_uppercase().replace('_', " "), state_color).strong());
                });
                let d0 = if compact { format!("(d0 {:.2})", t.d0) } else { format!("  (d0 = {:.2} m)", t.d0) };
                ui.label(mono(format!("d_min = {:6.3} m {d0}", t.d_min), dist_color));
                if let Some(n) = t.nearest {
                    ui.label(mono(format!("nearest: co-worker {n}"), white));
                }
                if let Some(s) = &t.sensed {
                    let age = s.age.map_or("-".to_string(), |a| format!("{:.0} ms", a * 1e3));
                    let seen = if s.seen { format!("{} pts", s.points) } else { "UNSEEN".to_string() };
                    let line = if compact {
                        format!("true  = {:6.3} m {seen}", s.true_d_min)
                    } else {
                        format!("true  = {:6.3} m   (seen: {seen}, {age} old)", s.true_d_min)
                    };
                    let color = if s.seen {
                        egui::Color32::from_rgb(120, 220, 240)
                    } else {
                        egui::Color32::from_rgb(255, 170, 60)
                    };
                    ui.label(mono(line, color));
                }
                if let Some((s_p, margin)) = t.ssm {
                    let color = if margin < 0.0 {
                        egui::Color32::from_rgb(255, 70, 60)
                    } else {
                        egui::Color32::from_rgb(190, 160, 255)
                    };
                    let line = if compact {
                        format!("S_p   = {s_p:6.3} m ({margin:+.2})")
                    } else {
                        format!("S_p   = {s_p:6.3} m   (margin {margin:+.3} m)")
                    };
                    ui.label(mono(line, color));
                }
                match (t.cycles, compact) {
                    (Some(c), true) => {
                        ui.label(mono(format!("f_rep = {:6.3} m/s  cycles {c}", t.f_rep), grey));
                    }
                    (cycles, _) => {
                        ui.label(mono(format!("f_rep = {:6.3} m/s", t.f_rep), grey));
                        if let Some(c) = cycles {
                            ui.label(mono(format!("cycles = {c}"), grey));
                        }
                    }
                }
            });
        },
    );
    // The camera label, painted at an explicit anchor (an anchored Area
    // would position itself from the previous frame's size).
    let painter = ctx.layer_painter(egui::LayerId::new(egui::Order::Foreground, egui::Id::unique("camera label")));
    let screen = ctx.content_rect();
    let label_size = if compact { 13.0 } else { 11.0 };
    let galley =
        painter.layout_no_wrap(format!("safecell · {}", t.camera), egui::FontId::proportional(label_size), grey);
    let rect = egui::Align2::RIGHT_BOTTOM.anchor_size(screen.right_bottom() + egui::vec2(-10.0, -8.0), galley.size());
    painter.rect_filled(
        rect.expand2(egui::vec2(6.0, 2.0)),
        4.0,
        egui::Color32::from_rgba_unmultiplied(18, 22, 28, 150),
    );
    painter.galley(rect.min, galley, grey);
}
