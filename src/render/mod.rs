//! The renderer: wgpu 30, offscreen (frames are read back, or copied into a
//! texture the viewer shows); it never needs a window itself.
//!
//! * [`gpu`]: adapter choice and device.
//! * [`target`]: colour (single-sample or MSAA) + depth targets, resolve,
//!   padded readback.
//! * `frame`: one frame's work, the draw list uploaded and each view's
//!   passes recorded, submitted and read back.
//! * [`mesh`]: unit primitives and robot meshes in shared buffers.
//! * [`scene`]: the static cell and the per-frame draw list.
//! * [`background`]: each fixed camera's background, drawn once and reused.
//! * [`props`]: the co-worker, conveyors and furniture as instances.
//! * [`shell`]: the d0 envelope as one convex mesh.
//! * [`sensed`]: the perception overlay (frusta, points by sensor, the
//!   perceived co-worker).
//! * [`resolve`]: FXAA or the MSAA resolve as a draw, limited to what
//!   changed; the envelope drawn after it, single-sample.
//! * [`pipelines`]: shaders (`shaders/scene.wgsl`), pipelines, group 0.
//! * [`camera`]: presets and custom cameras.
//! * [`hud`]: the egui text overlay.
//!
//! The renderer only reads [`Frame`]s; it never touches the simulation.

pub mod background;
pub mod camera;
mod frame;
pub mod gpu;
pub mod hud;
mod hud_regions;
pub mod lod;
pub mod mesh;
pub mod overlays;
pub mod pipelines;
pub mod primitives;
pub mod props;
pub mod resolve;
pub mod scene;
pub mod sensed;
pub mod shell;
pub mod target;

use glam::{Mat4, Vec3};

pub use camera::Camera;
pub use gpu::{BackendChoice, Gpu};
pub use hud::HudText;
pub use overlays::{OverlayState, Overlays};
pub use scene::{DrawList, Pass, SceneStatic};

use crate::sim::Frame;
use background::BackgroundCache;
use frame::Dest;
use mesh::MeshLibrary;
use pipelines::{FixedShadow, Pipelines};
use target::Target;

/// Rendering failures.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum RenderError {
    /// No graphics adapter at all.
    #[error(
        "no graphics adapter found (backends tried: {backends}). Without a GPU, install Mesa's software \
         drivers: `apt-get install -y mesa-vulkan-drivers` (Vulkan/lavapipe) or `libegl-mesa0 \
         libgl1-mesa-dri` (GL/llvmpipe)"
    )]
    NoAdapter {
        /// The backends that were searched.
        backends: String,
    },
    /// `WGPU_BACKEND` names no backend.
    #[error(
        "WGPU_BACKEND={value:?} names no graphics backend: use vulkan, gl (or metal, dx12 where they exist), \
         comma-separated, or unset it"
    )]
    BackendEnv {
        /// The variable's value.
        value: String,
    },
    /// A window's surface could not be created.
    #[error("cannot create a drawing surface for the window: {0}")]
    Surface(String),
    /// The adapter refused a device.
    #[error("{adapter}: cannot open a device: {message}")]
    Device {
        /// The adapter.
        adapter: String,
        /// Why.
        message: String,
    },
    /// A GPU operation failed.
    #[error("GPU error: {0}")]
    Gpu(String),
    /// The image is larger than the adapter allows.
    #[error("render.width × render.height = {width}×{height}: the adapter allows at most {max}×{max} pixels")]
    TooLarge {
        /// Requested width.
        width: u32,
        /// Requested height.
        height: u32,
        /// The adapter's largest 2-D texture side.
        max: u32,
    },
}

impl crate::error::Kind for RenderError {
    fn kind(&self) -> crate::error::ErrorKind {
        use crate::error::ErrorKind;
        match self {
            RenderError::NoAdapter { .. }
            | RenderError::BackendEnv { .. }
            | RenderError::Surface(_)
            | RenderError::Device { .. }
            | RenderError::Gpu(_) => ErrorKind::Environment,
            // The scenario asks for more than this adapter can draw.
            RenderError::TooLarge { .. } => ErrorKind::Input,
        }
    }

    fn remedy(&self) -> Option<crate::error::Remedy> {
        matches!(self, RenderError::NoAdapter { .. } | RenderError::BackendEnv { .. })
            .then_some(crate::error::Remedy::RunWithoutRendering)
    }
}

/// How to render.
#[derive(Debug, Clone, PartialEq)]
pub struct RenderSettings {
    /// Image width (px).
    pub width: u32,
    /// Image height (px).
    pub height: u32,
    /// MSAA samples (1 or 4).
    pub msaa: u32,
    /// FXAA over a single-sample image (with `msaa` 1; ignored at 4).
    pub fxaa: bool,
    /// Shadow mapping of the key light.
    pub shadows: bool,
    /// Overlays.
    pub overlays: Overlays,
}

/// Renders frames of one cell.
#[derive(Debug)]
pub struct Renderer {
    gpu: Gpu,
    target: Target,
    pipelines: Pipelines,
    meshes: MeshLibrary,
    scene: SceneStatic,
    settings: RenderSettings,
    hud: Option<hud::Hud>,
    instances: wgpu::Buffer,
    instance_capacity: usize,
    shell_vertices: wgpu::Buffer,
    shell_indices: wgpu::Buffer,
    shell_index_count: u32,
    list: DrawList,
    backgrounds: BackgroundCache,
    /// Whether this adapter allows background copies ([`backgrounds_supported`]).
    cacheable: bool,
    /// The shader resolve: MSAA's where backgrounds are cached and MSAA is
    /// on, FXAA's wherever it is on.
    resolver: Option<resolve::Resolver>,
    /// The fixed casters' shadow map, where backgrounds are cached.
    fixed_shadow: Option<FixedShadow>,
}

/// Whether backgrounds can be cached: not on wgpu's GL backend, where
/// (wgpu 30 on llvmpipe) a multisampled target that accepts copies draws
/// nothing, and at 1× the fixed surfaces drawn again with depth test
/// `Equal` never pass, so moving shadows vanish from them. GL draws every
/// frame from scratch.
fn backgrounds_supported(adapter: &wgpu::AdapterInfo) -> bool {
    adapter.backend != wgpu::Backend::Gl
}

/// The background behind the cell: linear (0.42, 0.48, 0.55) sRGB-encoded,
/// as the target stores encoded values ([`target::COLOR_FORMAT`]).
const CLEAR: wgpu::Color = wgpu::Color { r: 0.679_976, g: 0.722_027, b: 0.767_376, a: 1.0 };
/// Direction towards the key light (front-left, high).
const KEY_DIR: Vec3 = Vec3::new(0.38, -0.42, 0.82);
/// Centre of the cell the shadow map covers (m).
const CELL_CENTRE: Vec3 = Vec3::new(1.2, 0.0, 0.5);
/// Half-size of the shadow map's footprint (m).
const SHADOW_HALF: f32 = 5.0;

impl Renderer {
    /// Upload the static scene to an opened GPU.
    pub fn new(
        gpu: Gpu,
        scene: SceneStatic,
        meshes: &[mesh::MeshData],
        settings: RenderSettings,
    ) -> Result<Self, RenderError> {
        let max = gpu.limits.max_texture_dimension_2d;
        if settings.width > max || settings.height > max {
            return Err(RenderError::TooLarge { width: settings.width, height: settings.height, max });
        }
        let device = &gpu.device;
        let cacheable = backgrounds_supported(&gpu.info);
        let kind = match settings.msaa {
            resolve::SAMPLES if cacheable => Some(resolve::Resolve::Msaa),
            1 if settings.fxaa => Some(resolve::Resolve::Fxaa),
            _ => None,
        };
        let resolver = kind.map(|k| resolve::Resolver::new(device, k));
        // Sized for the first image: a resize keeps it.
        let shadow_size = pipelines::shadow_size(settings.height);
        let pipelines = Pipelines::new(device, settings.msaa, resolver.is_some(), shadow_size);
        let target = Target::new(
            device,
            settings.width,
            settings.height,
            settings.msaa,
            cacheable,
            resolver.as_ref(),
            pipelines.shell_over.as_ref(),
        );
        let meshes = MeshLibrary::new(device, meshes);
        let hud = match settings.overlays.hud {
            true => Some(hud::Hud::new(device, &gpu.queue, [settings.width, settings.height])?),
            false => None,
        };
        let instance_capacity = 1024;
        let instances = Self::instance_buffer(device, instance_capacity);
        let shell_vertices = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("envelope vertices"),
            size: (scene.shell().vertex_count() * std::mem::size_of::<mesh::Vertex>()) as u64,
            usage: wgpu::BufferUsages::VERTEX | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let shell_indices = wgpu::util::DeviceExt::create_buffer_init(
            device,
            &wgpu::util::BufferInitDescriptor {
                label: Some("envelope indices"),
                contents: bytemuck::cast_slice(scene.shell().indices()),
                usage: wgpu::BufferUsages::INDEX,
            },
        );
        let shell_index_count = scene.shell().indices().len() as u32;
        let mut renderer = Self {
            gpu,
            target,
            pipelines,
            meshes,
            scene,
            settings,
            hud,
            instances,
            instance_capacity,
            shell_vertices,
            shell_indices,
            shell_index_count,
            list: DrawList::default(),
            backgrounds: BackgroundCache::default(),
            cacheable,
            resolver,
            fixed_shadow: None,
        };
        renderer.set_background_cache(true);
        match renderer.gpu.take_error() {
            Some(e) => Err(RenderError::Gpu(e)),
            None => Ok(renderer),
        }
    }

    fn instance_buffer(device: &wgpu::Device, n: usize) -> wgpu::Buffer {
        device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("instances"),
            size: (n * std::mem::size_of::<scene::InstanceRaw>()) as u64,
            usage: wgpu::BufferUsages::VERTEX | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        })
    }

    /// The adapter in use.
    pub fn adapter(&self) -> &wgpu::AdapterInfo {
        &self.gpu.info
    }

    /// The settings.
    pub fn settings(&self) -> &RenderSettings {
        &self.settings
    }

    /// Triangles in the uploaded meshes.
    pub fn mesh_triangles(&self) -> usize {
        self.meshes.triangles
    }

    /// The activation distance d0 the envelope shows (m), from the next
    /// frame on. The overlays are drawn over the cameras' backgrounds, so
    /// the cached backgrounds stay.
    pub fn set_d0(&mut self, d0: f64) {
        self.scene.set_d0(d0);
    }

    /// Whether this adapter keeps camera backgrounds between frames (not
    /// on GL, which cannot copy them).
    pub fn caches_backgrounds(&self) -> bool {
        self.cacheable
    }

    /// Reuse each fixed camera's background between frames (the default;
    /// see [`background`]) or draw every frame from scratch. The pixels are
    /// the same either way.
    pub fn set_background_cache(&mut self, on: bool) {
        let on = on && self.cacheable;
        self.backgrounds.set_enabled(on);
        self.fixed_shadow = match (on, self.fixed_shadow.take()) {
            (true, Some(kept)) => Some(kept),
            (true, None) => Some(FixedShadow::new(&self.gpu.device, self.pipelines.shadow_size)),
            (false, _) => None,
        };
    }

    /// Number of camera backgrounds currently cached.
    pub fn cached_backgrounds(&self) -> usize {
        self.backgrounds.len()
    }

    /// Views drawn over a cached background so far (each copied it in
    /// instead of drawing the fixed passes).
    pub fn background_reuses(&self) -> u64 {
        self.backgrounds.reuses()
    }

    /// The overlays drawn from the next frame on.
    pub fn overlays_mut(&mut self) -> &mut Overlays {
        &mut self.settings.overlays
    }

    /// The GPU (e.g. to draw a user interface on the same device).
    pub fn gpu(&self) -> &Gpu {
        &self.gpu
    }

    /// Change the image size (px) from the next frame on.
    pub fn resize(&mut self, width: u32, height: u32) -> Result<(), RenderError> {
        let max = self.gpu.limits.max_texture_dimension_2d;
        if width == 0 || height == 0 || width > max || height > max {
            return Err(RenderError::TooLarge { width, height, max });
        }
        if (width, height) != (self.settings.width, self.settings.height) {
            self.target = Target::new(
                &self.gpu.device,
                width,
                height,
                self.settings.msaa,
                self.cacheable,
                self.resolver.as_ref(),
                self.pipelines.shell_over.as_ref(),
            );
            self.backgrounds.clear();
            self.settings.width = width;
            self.settings.height = height;
        }
        Ok(())
    }

    /// Render one frame from `camera` into `dst`, a texture of the current
    /// size in `Rgba8Unorm` or `Rgba8UnormSrgb` with `COPY_DST` usage (the
    /// pixels are sRGB-encoded either way), without reading it back: for
    /// showing the view in a window.
    pub fn render_to_texture(
        &mut self,
        frame: &Frame<'_>,
        overlays: &OverlayState,
        camera: &Camera,
        hud: Option<&HudText>,
        dst: &wgpu::Texture,
    ) -> Result<(), RenderError> {
        let prepared = self.prepare(frame, overlays);
        self.render_view(&prepared, true, camera, hud, Dest::Texture(dst))
    }

    /// Render one frame from `camera` and return its pixels as tightly
    /// packed sRGB RGBA8 rows, top first, in `out`.
    pub fn render(
        &mut self,
        frame: &Frame<'_>,
        overlays: &OverlayState,
        camera: &Camera,
        hud: Option<&HudText>,
        out: &mut Vec<u8>,
    ) -> Result<(), RenderError> {
        self.render_views(frame, overlays, &mut [View { camera, hud, out }])
    }

    /// Render one frame from several cameras: the draw list, its upload and
    /// the shadow map are made once and shared by every view.
    pub fn render_views(
        &mut self,
        frame: &Frame<'_>,
        overlays: &OverlayState,
        views: &mut [View<'_>],
    ) -> Result<(), RenderError> {
        let prepared = self.prepare(frame, overlays);
        for (k, view) in views.iter_mut().enumerate() {
            self.render_view(&prepared, k == 0, view.camera, view.hud, Dest::Pixels(view.out))?;
        }
        Ok(())
    }
}

/// One camera's view of a frame: where to look from, the HUD to draw and
/// where the pixels go.
#[derive(Debug)]
pub struct View<'a> {
    /// The camera.
    pub camera: &'a Camera,
    /// The HUD text, when the HUD is drawn.
    pub hud: Option<&'a HudText>,
    /// The pixels (tightly packed sRGB RGBA8 rows, top first).
    pub out: &'a mut Vec<u8>,
}

/// A placement of the camera's view for tests and tools: world → clip.
pub fn view_projection(camera: &Camera, width: u32, height: u32) -> Mat4 {
    camera.view_projection(width as f32 / height as f32)
}
