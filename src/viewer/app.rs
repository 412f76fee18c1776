//! The window and its frame loop.
//!
//! Each displayed frame: spend the wall time since the last one on fixed
//! simulation steps, lay out the panels (which return actions), apply the
//! actions (commands go to the session; they act from the next step),
//! render the 3-D view into a texture, and paint the interface over the
//! window with that texture in the middle.

use std::path::PathBuf;
use std::sync::Arc;
use std::time::{Duration, Instant};

use glam::Vec2;
use winit::application::ApplicationHandler;
use winit::dpi::LogicalSize;
use winit::event::WindowEvent;
use winit::event_loop::{ActiveEventLoop, ControlFlow, EventLoop};
use winit::window::{Window, WindowId};

use super::orbit::{OrbitCamera, floor_point};
use super::ui::{self, Actions, UiState};
use super::{ViewOptions, ViewOutcome, ViewerError, capture};
use crate::control::TaskState;
use crate::math::DVec2;
use crate::output::frames::write_png;
use crate::recording::spec;
use crate::render::{Camera, Gpu, HudText, OverlayState, Overlays, RenderError, Renderer, SceneStatic, gpu::describe};
use crate::scenario::{CameraPreset, CameraSpec, Scenario};
use crate::session::{Command, Session};

/// Run the viewer's event loop until the window closes.
pub fn run(scenario: Scenario, options: ViewOptions) -> Result<ViewOutcome, ViewerError> {
    let session = Session::new(scenario)?;
    let event_loop = EventLoop::new().map_err(|e| {
        let display = std::env::var("DISPLAY").ok().filter(|d| !d.is_empty());
        let named = display.map_or_else(String::new, |d| format!(" \"{d}\""));
        ViewerError::NoDisplay { reason: format!("cannot connect to the display{named} ({e})") }
    })?;
    event_loop.set_control_flow(ControlFlow::Poll);
    let mut app = App {
        session,
        options,
        running: None,
        error: None,
        frames: 0,
        screenshots: Vec::new(),
        adapter: String::new(),
    };
    event_loop.run_app(&mut app).map_err(|e| ViewerError::Window(e.to_string()))?;
    if let Some(e) = app.error {
        return Err(e);
    }
    Ok(ViewOutcome {
        frames: app.frames,
        time: app.session.frame().time,
        screenshots: app.screenshots,
        adapter: app.adapter,
    })
}

struct App {
    session: Session,
    options: ViewOptions,
    running: Option<Running>,
    error: Option<ViewerError>,
    frames: u64,
    screenshots: Vec<PathBuf>,
    adapter: String,
}

/// The 3-D view's texture, shown by egui.
struct ViewTexture {
    texture: wgpu::Texture,
    id: egui::TextureId,
    size: [u32; 2],
}

struct Running {
    window: Arc<Window>,
    surface: wgpu::Surface<'static>,
    config: wgpu::SurfaceConfiguration,
    renderer: Renderer,
    egui_ctx: egui::Context,
    egui_state: egui_winit::State,
    egui_renderer: egui_wgpu::Renderer,
    view: Option<ViewTexture>,
    cameras: Vec<Camera>,
    orbit: OrbitCamera,
    ui: UiState,
    trail: OverlayState,
    trail_time: f64,
    last_frame: Instant,
}

impl App {
    fn start(&mut self, event_loop: &ActiveEventLoop) -> Result<Running, ViewerError> {
        let scenario = self.session.scenario();
        let (w, h) = self.options.size;
        let attributes = Window::default_attributes()
            .with_title(format!("safecell — {}", scenario.name))
            .with_inner_size(LogicalSize::new(w, h))
            .with_min_inner_size(LogicalSize::new(640, 480));
        let window = Arc::new(event_loop.create_window(attributes).map_err(|e| ViewerError::Window(e.to_string()))?);
        let display = event_loop.owned_display_handle();
        let (gpu, surface) = Gpu::with_surface(self.options.backend, Box::new(display), Arc::clone(&window))?;
        let caps = surface.get_capabilities(&gpu.adapter);
        // egui blends in gamma space: prefer a plain (non-sRGB) 8-bit
        // format; screenshots read 8-bit RGBA/BGRA back.
        use wgpu::TextureFormat as F;
        let pick = |wanted: &[F]| caps.formats.iter().copied().find(|f| wanted.contains(f));
        let format = pick(&[F::Bgra8Unorm, F::Rgba8Unorm])
            .or_else(|| pick(&[F::Bgra8UnormSrgb, F::Rgba8UnormSrgb]))
            .ok_or_else(|| {
                RenderError::Surface(format!(
                    "{} offers no 8-bit RGBA/BGRA format for this window (it offers {:?})",
                    describe(&gpu.info),
                    caps.formats
                ))
            })?;
        let size = window.inner_size();
        let config = wgpu::SurfaceConfiguration {
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT,
            format,
            width: size.width.max(1),
            height: size.height.max(1),
            present_mode: wgpu::PresentMode::AutoVsync,
            desired_maximum_frame_latency: 2,
            alpha_mode: caps.alpha_modes.first().copied().unwrap_or(wgpu::CompositeAlphaMode::Auto),
            view_formats: Vec::new(),
            color_space: wgpu::SurfaceColorSpace::Auto,
        };
        surface.configure(&gpu.device, &config);
        self.adapter = describe(&gpu.info);

        let egui_ctx = egui::Context::default();
        egui_ctx.set_visuals(egui::Visuals::dark());
        let max_texture = gpu.limits.max_texture_dimension_2d as usize;
        let egui_state = egui_winit::State::new(
            egui_ctx.clone(),
            egui::ViewportId::ROOT,
            &window,
            Some(window.scale_factor() as f32),
            None,
            Some(max_texture),
        );
        let egui_renderer = egui_wgpu::Renderer::new(
            &gpu.device,
            format,
            egui_wgpu::RendererOptions {
                msaa_samples: 1,
                depth_stencil_format: None,
                dithering: true,
                ..Default::default()
            },
        );

        // The renderer of the offscreen frames, with its HUD available (the
        // panel shows the same numbers, so the HUD starts off).
        let world = self.session.world();
        let mut settings = spec::settings(&scenario.render);
        let mut overlays = settings.overlays;
        settings.overlays.hud = true;
        overlays.hud = false;
        let (scene, meshes) = SceneStatic::for_cell(world.model(), world.params().d0, &spec::tables(&scenario.tables));
        let renderer = Renderer::new(gpu, scene, &meshes, settings)?;

        // Keys 1–9: the scenario's cameras, then the other presets.
        let mut names: Vec<String> = scenario.render.cameras.iter().map(|(n, _)| n.clone()).collect();
        // The presets frame the cell at the scenario's aspect (the window
        // opens at its size).
        let framing = spec::Framing::of(scenario, world.model());
        let mut cameras: Vec<Camera> = scenario.render.cameras.iter().map(|(_, c)| framing.camera(c)).collect();
        for preset in CameraPreset::ALL {
            if !names.iter().any(|n| n == preset.name()) {
                names.push(preset.name().to_string());
                cameras.push(framing.camera(&CameraSpec::Preset(preset)));
            }
        }
        names.truncate(9);
        cameras.truncate(9);
        let Some(first) = cameras.first().copied() else {
            return Err(ViewerError::Window("no camera to show the cell from".into()));
        };
        Ok(Running {
            window,
            surface,
            config,
            renderer,
            egui_ctx,
            egui_state,
            egui_renderer,
            view: None,
            orbit: OrbitCamera::from_camera(&first),
            cameras,
            ui: UiState {
                after_drag: Default::default(),
                overlays,
                cameras: names,
                camera: Some(0),
                status: None,
                adapter: self.adapter.clone(),
                fps: 0.0,
                drag_mode: None,
            },
            trail: OverlayState::default(),
            trail_time: f64::NEG_INFINITY,
            last_frame: Instant::now(),
        })
    }

    /// One displayed frame. Returns whether the loop should end.
    fn redraw(&mut self) -> Result<bool, ViewerError> {
        let Some(r) = self.running.as_mut() else { return Ok(false) };
        if r.window.is_minimized() == Some(true) {
            // Nothing to show; the simulation waits too.
            r.last_frame = Instant::now();
            return Ok(false);
        }
        let now = Instant::now();
        let wall = now.duration_since(r.last_frame).as_secs_f64();
        r.last_frame = now;
        if wall > 0.0 {
            r.ui.fps = if r.ui.fps == 0.0 { 1.0 / wall } else { 0.9 * r.ui.fps + 0.1 / wall };
        }
        self.session.advance(wall);

        // The trail follows the shown time (it restarts after a jump back).
        {
            let frame = self.session.frame();
            if frame.time < r.trail_time {
                r.trail = OverlayState::default();
                r.trail_time = f64::NEG_INFINITY;
            }
            if frame.time - r.trail_time >= 1.0 / 30.0 {
                r.trail.push(frame.time, frame.tcp, r.ui.overlays.trail_seconds);
                r.trail_time = frame.time;
            }
        }

        // Lay out the interface.
        let raw = r.egui_state.take_egui_input(&r.window);
        let mut actions = Actions::default();
        let view_id = r.view.as_ref().map(|v| v.id);
        let session = &self.session;
        let ui_state = &mut r.ui;
        let full = r.egui_ctx.run_ui(raw, |ui| actions = ui::draw(ui, session, ui_state, view_id));
        let egui::FullOutput { platform_output, textures_delta, shapes, pixels_per_point, .. } = full;
        r.egui_state.handle_platform_output(&r.window, platform_output);

        // Apply what the user asked for.
        let quit = apply(&mut self.session, r, &actions);
        r.renderer.resize(actions.view_size[0], actions.view_size[1])?;
        ensure_view_texture(r, actions.view_size);

        // The 3-D view.
        let camera = current_camera(r);
        let hud = r.ui.overlays.hud.then(|| hud_text(&self.session, &r.ui));
        if let Some(view) = &r.view {
            draw_view(&mut r.renderer, &self.session, r.ui.overlays, &r.trail, &camera, hud.as_ref(), &view.texture)?;
        }

        // The interface, over the window.
        let device = r.renderer.gpu().device.clone();
        let queue = r.renderer.gpu().queue.clone();
        for (id, deltas) in &textures_delta.set {
            for delta in deltas {
                r.egui_renderer.update_texture(&device, &queue, *id, delta);
            }
        }
        let jobs = r.egui_ctx.tessellate(shapes, pixels_per_point);
        let screen =
            egui_wgpu::ScreenDescriptor { size_in_pixels: [r.config.width, r.config.height], pixels_per_point };
        let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("viewer ui") });
        let extra = r.egui_renderer.update_buffers(&device, &queue, &mut encoder, &jobs, &screen);
        let surface_texture = match r.surface.get_current_texture() {
            wgpu::CurrentSurfaceTexture::Success(t) | wgpu::CurrentSurfaceTexture::Suboptimal(t) => Some(t),
            wgpu::CurrentSurfaceTexture::Timeout | wgpu::CurrentSurfaceTexture::Occluded => None,
            wgpu::CurrentSurfaceTexture::Outdated | wgpu::CurrentSurfaceTexture::Lost => {
                r.surface.configure(&device, &r.config);
                None
            }
            wgpu::CurrentSurfaceTexture::Validation => {
                return Err(RenderError::Surface("the window surface failed validation".into()).into());
            }
        };
        if let Some(st) = &surface_texture {
            let target = st.texture.create_view(&Default::default());
            paint_ui(&r.egui_renderer, &mut encoder, &target, &jobs, &screen);
        }
        queue.submit(extra.into_iter().chain([encoder.finish()]));
        if let Some(st) = surface_texture {
            r.window.pre_present_notify();
            queue.present(st);
        }

        // Screenshots: on request, and on the way out when asked for.
        self.frames += 1;
        let last = self.options.exit_after_frames.is_some_and(|n| self.frames >= n);
        let mut shots = Vec::new();
        if actions.screenshot {
            let t = self.session.frame().time;
            let stem = self.session.scenario().path.file_stem().map(|s| s.to_string_lossy().into_owned());
            let stem = stem.unwrap_or_else(|| "view".into());
            let mut n = 0;
            let mut path = capture::key_path(&self.options.out_dir, &stem, t, n);
            while path.exists() {
                n += 1;
                path = capture::key_path(&self.options.out_dir, &stem, t, n);
            }
            shots.push(path);
        }
        if last && let Some(p) = &self.options.screenshot {
            shots.push(p.clone());
        }
        for path in shots {
            let written = screenshot(r, &self.session, &camera, hud.as_ref(), &jobs, &screen, &path)?;
            r.ui.status = Some((format!("wrote {}", written.0.display()), Instant::now() + Duration::from_secs(4)));
            self.screenshots.extend([written.0, written.1]);
        }
        for id in &textures_delta.free {
            r.egui_renderer.free_texture(id);
        }
        Ok(quit || last)
    }
}

/// Apply the actions: commands to the session, camera moves to the view.
/// Returns whether to quit.
fn apply(session: &mut Session, r: &mut Running, a: &Actions) -> bool {
    for c in &a.commands {
        session.apply(*c);
    }
    if let Some(target) = a.drag_to.and_then(|px| drop_point(&current_camera(r), px, a.view_size)) {
        session.apply(Command::DragHuman { target, after: r.ui.after_drag });
    }
    if a.reset_camera {
        select_camera(r, 0);
    }
    if let Some(i) = a.camera {
        select_camera(r, i);
    }
    if a.orbit != Vec2::ZERO || a.pan != Vec2::ZERO || a.zoom != 0.0 {
        r.ui.camera = None;
        r.orbit.orbit(a.orbit);
        r.orbit.pan(a.pan, a.view_size[1] as f32);
        r.orbit.zoom(a.zoom);
    }
    a.quit
}

/// The floor point (m) under pixel `px` of a view of `size` pixels, where a
/// dragged co-worker is sent.
pub fn drop_point(camera: &Camera, px: Vec2, size: [u32; 2]) -> Option<DVec2> {
    let p = floor_point(camera, px, Vec2::new(size[0] as f32, size[1] as f32))?;
    Some(DVec2::new(f64::from(p.x), f64::from(p.y)))
}

fn select_camera(r: &mut Running, i: usize) {
    if let Some(c) = r.cameras.get(i) {
        r.ui.camera = Some(i);
        r.orbit = OrbitCamera::from_camera(c);
    }
}

/// The exact preset while one is selected, else the orbit camera.
fn current_camera(r: &Running) -> Camera {
    r.ui.camera.and_then(|i| r.cameras.get(i).copied()).unwrap_or_else(|| r.orbit.camera())
}

fn hud_text(session: &Session, ui: &UiState) -> HudText {
    let f = session.frame();
    HudText {
        title: session.scenario().name.clone(),
        time: f.time,
        state: f.state.name(),
        avoiding: f.state == TaskState::Avoid,
        d_min: f.proximity.distance,
        d0: f.d0,
        nearest: (f.bodies.len() > 1).then_some(f.truth.coworker + 1),
        f_rep: f.terms.f_rep,
        ssm: Some((f.ssm.s_p, f.ssm.margin)),
        cycles: session.world().model().task().pick_place_config().map(|_| f.cycles),
        sensed: crate::render::hud::HudSensed::of(&f),
        camera: ui.camera.and_then(|i| ui.cameras.get(i).cloned()).unwrap_or_else(|| "orbit".into()),
    }
}

/// Draw the 3-D view of the session's shown frame into `texture` (the
/// renderer's size, `Rgba8Unorm(Srgb)`, `COPY_DST`), with the interface's
/// `overlays` and the frame's own d0. Neither touches the cameras' cached
/// backgrounds: with nothing changed, a frame reuses them.
pub fn draw_view(
    renderer: &mut Renderer,
    session: &Session,
    overlays: Overlays,
    trail: &OverlayState,
    camera: &Camera,
    hud: Option<&HudText>,
    texture: &wgpu::Texture,
) -> Result<(), RenderError> {
    let frame = session.frame();
    *renderer.overlays_mut() = overlays;
    renderer.set_d0(frame.d0);
    renderer.render_to_texture(&frame, trail, camera, hud, texture)
}

/// (Re)create the 3-D view's texture when the view changes size; its egui
/// id stays the same.
fn ensure_view_texture(r: &mut Running, size: [u32; 2]) {
    if r.view.as_ref().is_some_and(|v| v.size == size) {
        return;
    }
    let device = &r.renderer.gpu().device;
    let texture = device.create_texture(&wgpu::TextureDescriptor {
        label: Some("3-D view"),
        size: wgpu::Extent3d { width: size[0], height: size[1], depth_or_array_layers: 1 },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        // Holds the sRGB-encoded bytes as they are, which is what egui
        // expects of a user texture.
        format: wgpu::TextureFormat::Rgba8Unorm,
        usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
        view_formats: &[],
    });
    let view = texture.create_view(&Default::default());
    let id = match &r.view {
        Some(old) => {
            r.egui_renderer.update_egui_texture_from_wgpu_texture(device, &view, wgpu::FilterMode::Linear, old.id);
            old.id
        }
        None => r.egui_renderer.register_native_texture(device, &view, wgpu::FilterMode::Linear),
    };
    r.view = Some(ViewTexture { texture, id, size });
}

fn paint_ui(
    renderer: &egui_wgpu::Renderer,
    encoder: &mut wgpu::CommandEncoder,
    target: &wgpu::TextureView,
    jobs: &[egui::ClippedPrimitive],
    screen: &egui_wgpu::ScreenDescriptor,
) {
    let mut pass = encoder
        .begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("egui"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view: target,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Clear(wgpu::Color { r: 0.08, g: 0.09, b: 0.1, a: 1.0 }),
                    store: wgpu::StoreOp::Store,
                },
            })],
            depth_stencil_attachment: None,
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        })
        .forget_lifetime();
    renderer.render(&mut pass, jobs, screen);
}

/// Write the whole window to `path` and the 3-D view alone beside it.
fn screenshot(
    r: &mut Running,
    session: &Session,
    camera: &Camera,
    hud: Option<&HudText>,
    jobs: &[egui::ClippedPrimitive],
    screen: &egui_wgpu::ScreenDescriptor,
    path: &std::path::Path,
) -> Result<(PathBuf, PathBuf), ViewerError> {
    let (window_path, view_path) = capture::paths_for(path);
    if let Some(dir) = window_path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir)
            .map_err(|source| crate::output::OutputError::Io { path: dir.to_path_buf(), source })?;
    }
    // The 3-D view, through the renderer's own readback.
    let mut pixels = Vec::new();
    r.renderer.render(&session.frame(), &r.trail, camera, hud, &mut pixels)?;
    let s = r.renderer.settings();
    write_png(&view_path, s.width, s.height, &pixels)?;
    // The window: the same interface painted into a readable texture.
    let device = r.renderer.gpu().device.clone();
    let queue = r.renderer.gpu().queue.clone();
    let texture = device.create_texture(&wgpu::TextureDescriptor {
        label: Some("window screenshot"),
        size: wgpu::Extent3d { width: r.config.width, height: r.config.height, depth_or_array_layers: 1 },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format: r.config.format,
        usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
        view_formats: &[],
    });
    let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("screenshot ui") });
    paint_ui(&r.egui_renderer, &mut encoder, &texture.create_view(&Default::default()), jobs, screen);
    queue.submit([encoder.finish()]);
    let mut rgba = capture::read_texture(&device, &queue, &texture)?;
    // Both kinds of surface format hold display (sRGB-encoded) values here:
    // a plain one because egui writes gamma-space colour, an sRGB one
    // because the hardware encodes on store.
    for p in rgba.chunks_exact_mut(4) {
        p[3] = 255;
    }
    write_png(&window_path, r.config.width, r.config.height, &rgba)?;
    Ok((window_path, view_path))
}

impl ApplicationHandler for App {
    fn resumed(&mut self, event_loop: &ActiveEventLoop) {
        if self.running.is_some() {
            return;
        }
        match self.start(event_loop) {
            Ok(r) => {
                r.window.request_redraw();
                self.running = Some(r);
            }
            Err(e) => {
                self.error = Some(e);
                event_loop.exit();
            }
        }
    }

    fn window_event(&mut self, event_loop: &ActiveEventLoop, _id: WindowId, event: WindowEvent) {
        let Some(r) = self.running.as_mut() else { return };
        let response = r.egui_state.on_window_event(&r.window, &event);
        match event {
            WindowEvent::CloseRequested => event_loop.exit(),
            WindowEvent::Resized(size) => {
                r.config.width = size.width.max(1);
                r.config.height = size.height.max(1);
                r.surface.configure(&r.renderer.gpu().device, &r.config);
                r.window.request_redraw();
            }
            WindowEvent::RedrawRequested => match self.redraw() {
                Ok(true) => event_loop.exit(),
                Ok(false) => {}
                Err(e) => {
                    self.error = Some(e);
                    event_loop.exit();
                }
            },
            _ => {}
        }
        if response.repaint
            && let Some(r) = self.running.as_ref()
        {
            r.window.request_redraw();
        }
    }

    fn about_to_wait(&mut self, event_loop: &ActiveEventLoop) {
        if let Some(r) = self.running.as_ref() {
            // Keep drawing while time runs; idle gently while paused or
            // minimised.
            if self.session.paused() || r.window.is_minimized() == Some(true) {
                event_loop.set_control_flow(ControlFlow::WaitUntil(Instant::now() + Duration::from_millis(100)));
            } else {
                event_loop.set_control_flow(ControlFlow::Poll);
            }
            r.window.request_redraw();
        }
    }
}
