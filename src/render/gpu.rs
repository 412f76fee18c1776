//! The GPU context: instance, adapter choice, device. Rendering is
//! offscreen; [`Gpu::with_surface`] additionally opens a window's surface
//! for the interactive viewer.
//!
//! Adapter choice: `--backend` (or the scenario) wins, then the usual
//! `WGPU_BACKEND` environment variable, then `auto` (Vulkan and GL). Among
//! the adapters found, hardware ones are preferred (discrete, integrated,
//! virtual), then software rasterisers (Mesa's lavapipe on Vulkan before
//! llvmpipe on GL).

use super::RenderError;

/// Which graphics API to use.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum BackendChoice {
    /// `WGPU_BACKEND` if set, else Vulkan and GL, best adapter first.
    #[default]
    Auto,
    /// Vulkan only (lavapipe on a machine without a GPU).
    Vulkan,
    /// OpenGL/GLES through EGL only (llvmpipe on a machine without a GPU).
    Gl,
}

/// A device ready to render.
#[derive(Debug)]
pub struct Gpu {
    /// The device.
    pub device: wgpu::Device,
    /// Its queue.
    pub queue: wgpu::Queue,
    /// What was chosen.
    pub info: wgpu::AdapterInfo,
    /// The adapter's limits (what the device was opened with).
    pub limits: wgpu::Limits,
    /// The adapter.
    pub adapter: wgpu::Adapter,
    errors: std::sync::Arc<std::sync::Mutex<Option<String>>>,
}

/// Which kind of adapter to prefer.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Preference {
    /// Hardware first (discrete, integrated, virtual), then software.
    #[default]
    Hardware,
    /// Software rasterisers first (reproducible images, e.g. for goldens).
    Software,
}

/// One line describing an adapter, e.g. `llvmpipe (LLVM 15.0.6, 256 bits) (Gl, Cpu)`.
pub fn describe(info: &wgpu::AdapterInfo) -> String {
    let driver = if info.driver_info.is_empty() { String::new() } else { format!(", {}", info.driver_info) };
    format!("{} ({:?}, {:?}{driver})", info.name, info.backend, info.device_type)
}

fn rank(info: &wgpu::AdapterInfo) -> (u8, u8) {
    let device = match info.device_type {
        wgpu::DeviceType::DiscreteGpu => 0,
        wgpu::DeviceType::IntegratedGpu => 1,
        wgpu::DeviceType::VirtualGpu => 2,
        wgpu::DeviceType::Cpu => 3,
        wgpu::DeviceType::Other => 4,
    };
    let backend = match info.backend {
        wgpu::Backend::Vulkan => 0,
        wgpu::Backend::Metal | wgpu::Backend::Dx12 => 1,
        wgpu::Backend::Gl => 2,
        _ => 3,
    };
    (device, backend)
}

fn backends(choice: BackendChoice) -> Result<wgpu::Backends, RenderError> {
    Ok(match choice {
        BackendChoice::Vulkan => wgpu::Backends::VULKAN,
        BackendChoice::Gl => wgpu::Backends::GL,
        BackendChoice::Auto => match std::env::var("WGPU_BACKEND") {
            Ok(value) if !value.trim().is_empty() => {
                // wgpu ignores the names it does not know.
                let named = wgpu::Backends::from_comma_list(&value);
                if named.is_empty() {
                    return Err(RenderError::BackendEnv { value });
                }
                named
            }
            _ => wgpu::Backends::VULKAN | wgpu::Backends::GL,
        },
    })
}

/// `Vulkan, GL` rather than `Backends(VULKAN | GL)`.
fn names(backends: wgpu::Backends) -> String {
    let all = [
        (wgpu::Backends::VULKAN, "Vulkan"),
        (wgpu::Backends::GL, "GL"),
        (wgpu::Backends::METAL, "Metal"),
        (wgpu::Backends::DX12, "DX12"),
        (wgpu::Backends::BROWSER_WEBGPU, "WebGPU"),
    ];
    let named: Vec<&str> = all.iter().filter(|(b, _)| backends.contains(*b)).map(|(_, n)| *n).collect();
    if named.is_empty() { "none".into() } else { named.join(", ") }
}

impl Gpu {
    /// Find an adapter (hardware first) and open a device.
    pub fn new(choice: BackendChoice) -> Result<Self, RenderError> {
        Self::with_preference(choice, Preference::Hardware)
    }

    /// Find an adapter with the given preference and open a device. GPU
    /// errors that wgpu reports asynchronously are collected and returned
    /// by [`Gpu::take_error`] instead of aborting the process.
    pub fn with_preference(choice: BackendChoice, preference: Preference) -> Result<Self, RenderError> {
        let backends = backends(choice)?;
        let mut desc = wgpu::InstanceDescriptor::new_without_display_handle_from_env();
        desc.backends = backends;
        Self::open(&wgpu::Instance::new(desc), backends, preference, None)
    }

    /// Open a device that can also present to a window: `display` is the
    /// window system connection (winit's `OwnedDisplayHandle`), `window` the
    /// window. Only adapters that support the surface are considered.
    pub fn with_surface(
        choice: BackendChoice,
        display: Box<dyn wgpu::wgt::WgpuHasDisplayHandle>,
        window: impl Into<wgpu::SurfaceTarget<'static>>,
    ) -> Result<(Self, wgpu::Surface<'static>), RenderError> {
        let backends = backends(choice)?;
        let mut desc = wgpu::InstanceDescriptor::new_with_display_handle_from_env(display);
        desc.backends = backends;
        let instance = wgpu::Instance::new(desc);
        let surface = instance.create_surface(window).map_err(|e| RenderError::Surface(e.to_string()))?;
        let gpu = Self::open(&instance, backends, Preference::Hardware, Some(&surface))?;
        Ok((gpu, surface))
    }

    fn open(
        instance: &wgpu::Instance,
        backends: wgpu::Backends,
        preference: Preference,
        surface: Option<&wgpu::Surface<'_>>,
    ) -> Result<Self, RenderError> {
        let mut adapters = pollster::block_on(instance.enumerate_adapters(backends));
        if let Some(surface) = surface {
            adapters.retain(|a| a.is_surface_supported(surface));
        }
        adapters.sort_by_key(|a| {
            let (device, backend) = rank(&a.get_info());
            let device = if preference == Preference::Software && device == 3 { 0 } else { device + 1 };
            (device, backend)
        });
        let Some(adapter) = adapters.into_iter().next() else {
            return Err(RenderError::NoAdapter { backends: names(backends) });
        };
        let info = adapter.get_info();
        let limits = adapter.limits();
        let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some("safecell device"),
            required_features: wgpu::Features::empty(),
            required_limits: limits.clone(),
            ..Default::default()
        }))
        .map_err(|e| RenderError::Device { adapter: describe(&info), message: e.to_string() })?;
        let errors = std::sync::Arc::new(std::sync::Mutex::new(None::<String>));
        let sink = std::sync::Arc::clone(&errors);
        device.on_uncaptured_error(std::sync::Arc::new(move |e: wgpu::Error| {
            if let Ok(mut slot) = sink.lock() {
                slot.get_or_insert_with(|| e.to_string());
            }
        }));
        Ok(Self { device, queue, info, limits, adapter, errors })
    }

    /// The first GPU error reported since the last call, if any.
    pub fn take_error(&self) -> Option<String> {
        self.errors.lock().ok().and_then(|mut e| e.take())
    }
}
