//! The text HUD, drawn with egui in a pass of its own over the resolved
//! (single-sample) image, after the scene: egui anti-aliases its shapes and
//! glyphs itself, and at 4× MSAA the software rasteriser blended every
//! glyph four times over.
//!
//! It shows:
//! scenario name, time, task state, d_min, the ISO/TS 15066 protective
//! distance S_p and its margin, and f_rep.
//!
//! The HUD must depend on its text only, never on what was drawn before:
//! animations are off, the panel sits at a fixed position, the camera label
//! is painted at an explicit anchor, and the one-off invisible "sizing"
//! pass egui makes for a new area is spent at construction.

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
    /// f_rep (m/s).
    pub f_rep: f64,
    /// ISO/TS 15066 speed and separation monitoring: the protective
    /// separation distance S_p and the margin d_min − S_p (m), when shown.
    pub ssm: Option<(f64, f64)>,
    /// Completed cycles, for pick and place.
    pub cycles: Option<u32>,
    /// Camera name.
    pub camera: String,
}

/// egui context and renderer for offscreen HUDs.
pub struct Hud {
    ctx: egui::Context,
    renderer: egui_wgpu::Renderer,
}

impl std::fmt::Debug for Hud {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Hud").finish_non_exhaustive()
    }
}

/// A HUD tessellated and uploaded, ready to paint.
pub struct PreparedHud {
    jobs: Vec<egui::ClippedPrimitive>,
    screen: egui_wgpu::ScreenDescriptor,
    free: Vec<egui::TextureId>,
}

impl std::fmt::Debug for PreparedHud {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("PreparedHud").field("jobs", &self.jobs.len()).finish_non_exhaustive()
    }
}

impl Hud {
    /// A HUD renderer for a single-sample pass without depth over the
    /// resolved image ([`super::target::Target::overlay_attachment`]).
    pub fn new(device: &wgpu::Device, queue: &wgpu::Queue, size: [u32; 2]) -> Self {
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
        let mut hud = Self { ctx, renderer };
        let warm_up = HudText {
            title: String::new(),
            time: 0.0,
            state: "hold",
            avoiding: false,
            d_min: 0.0,
            d0: 1.0,
            f_rep: 0.0,
            ssm: None,
            cycles: None,
            camera: String::new(),
        };
        let mut output = hud.run(&warm_up, size);
        let free = hud.apply_textures(device, queue, &mut output.textures_delta);
        for id in &free {
            hud.renderer.free_texture(id);
        }
        hud
    }

    fn pixels_per_point(size: [u32; 2]) -> f32 {
        (size[1] as f32 / 620.0).max(0.4)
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
        self.ctx.run_pass(input, |ctx| panel(ctx, text))
    }

    /// Upload the texture updates and hand back the ids to free after
    /// painting (the delta is left empty, as egui requires).
    fn apply_textures(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        delta: &mut egui::TexturesDelta,
    ) -> Vec<egui::TextureId> {
        for (id, deltas) in std::mem::take(&mut delta.set) {
            for d in &deltas {
                self.renderer.update_texture(device, queue, id, d);
            }
        }
        std::mem::take(&mut delta.free).into_iter().collect()
    }

    /// Lay out, tessellate and upload the HUD (before the pass begins).
    pub fn prepare(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        encoder: &mut wgpu::CommandEncoder,
        size: [u32; 2],
        text: &HudText,
    ) -> PreparedHud {
        let mut output = self.run(text, size);
        let free = self.apply_textures(device, queue, &mut output.textures_delta);
        let jobs = self.ctx.tessellate(std::mem::take(&mut output.shapes), output.pixels_per_point);
        let screen = egui_wgpu::ScreenDescriptor { size_in_pixels: size, pixels_per_point: output.pixels_per_point };
        let extra = self.renderer.update_buffers(device, queue, encoder, &jobs, &screen);
        if !extra.is_empty() {
            queue.submit(extra);
        }
        PreparedHud { jobs, screen, free }
    }

    /// Paint a prepared HUD into the current pass, then release textures
    /// egui no longer needs.
    pub fn paint(&mut self, pass: &mut wgpu::RenderPass<'static>, prepared: &PreparedHud) {
        self.renderer.render(pass, &prepared.jobs, &prepared.screen);
    }

    /// Free what egui released (after the pass has ended).
    pub fn release(&mut self, prepared: PreparedHud) {
        for id in &prepared.free {
            self.renderer.free_texture(id);
        }
    }
}

fn panel(ctx: &egui::Context, t: &HudText) {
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
    egui::Area::new(egui::Id::unique("safecell hud")).fixed_pos(egui::pos2(10.0, 10.0)).fade_in(false).show(
        ctx,
        |ui| {
            egui::Frame::new().fill(background).corner_radius(6.0).inner_margin(egui::Margin::symmetric(10, 8)).show(
                ui,
                |ui| {
                    ui.spacing_mut().item_spacing.y = 2.0;
                    ui.style_mut().wrap_mode = Some(egui::TextWrapMode::Extend);
                    let mono = |s: String, c: egui::Color32| egui::RichText::new(s).monospace().size(13.0).color(c);
                    ui.label(egui::RichText::new(&t.title).size(15.0).strong().color(white));
                    ui.horizontal(|ui| {
                        ui.label(mono(format!("t = {:7.2} s", t.time), white));
                        ui.label(mono(t.state.to_uppercase().replace('_', " "), state_color).strong());
                    });
                    ui.label(mono(format!("d_min = {:6.3} m   (d0 = {:.2} m)", t.d_min, t.d0), dist_color));
                    if let Some((s_p, margin)) = t.ssm {
                        let color = if margin < 0.0 {
                            egui::Color32::from_rgb(255, 70, 60)
                        } else {
                            egui::Color32::from_rgb(190, 160, 255)
                        };
                        ui.label(mono(format!("S_p   = {s_p:6.3} m   (margin {margin:+.3} m)"), color));
                    }
                    ui.label(mono(format!("f_rep = {:6.3} m/s", t.f_rep), grey));
                    if let Some(c) = t.cycles {
                        ui.label(mono(format!("cycles = {c}"), grey));
                    }
                },
            );
        },
    );
    // The camera label, painted at an explicit anchor (an anchored Area
    // would position itself from the previous frame's size).
    let painter = ctx.layer_painter(egui::LayerId::new(egui::Order::Foreground, egui::Id::unique("camera label")));
    let screen = ctx.content_rect();
    let galley = painter.layout_no_wrap(format!("safecell · {}", t.camera), egui::FontId::proportional(11.0), grey);
    let rect = egui::Align2::RIGHT_BOTTOM.anchor_size(screen.right_bottom() + egui::vec2(-10.0, -8.0), galley.size());
    painter.rect_filled(
        rect.expand2(egui::vec2(6.0, 2.0)),
        4.0,
        egui::Color32::from_rgba_unmultiplied(18, 22, 28, 150),
    );
    painter.galley(rect.min, galley, grey);
}
