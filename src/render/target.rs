//! Offscreen render targets and readback.
//!
//! Colour: an `Rgba8Unorm` multisampled texture holding sRGB-encoded values
//! (the scene's shaders encode their output, egui writes its gamma-space
//! colours), resolved at the end of the pass into a single-sample
//! one, copied into a mappable buffer whose rows are padded to 256 bytes as
//! wgpu requires and unpadded on the way out.
//!
//! A frame either starts from a clear or from a copy of a view's cached
//! background (colour and depth at the same size and sample count).
//!
//! With a shader resolve ([`super::resolve`]) the pass keeps its colour
//! instead (its samples, or under FXAA its single-sample image), and a
//! second, single-sample pass resolves it into the resolved texture, over a
//! copy of the background's resolved image.

use super::RenderError;

/// Colour format of every target. Not `Rgba8UnormSrgb`: the values are
/// sRGB-encoded by the shaders instead, so blending and the resolve work on
/// encoded values and the software rasteriser converts nothing per sample
/// (an sRGB target made a 4× MSAA frame ~20 % slower on llvmpipe).
pub const COLOR_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8Unorm;
/// Depth format of the main pass and the shadow map.
pub const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;

/// Textures for a view's background, from [`Target::background_textures`].
#[derive(Debug)]
pub struct BackgroundTextures {
    /// Colour, the target's format and sample count.
    pub color: wgpu::Texture,
    /// Depth, the target's format and sample count.
    pub depth: wgpu::Texture,
    /// Single-sample colour for the shader-resolved background.
    pub resolved: Option<wgpu::Texture>,
}

/// An offscreen target of one size and sample count.
#[derive(Debug)]
pub struct Target {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// MSAA sample count (1 or 4).
    pub samples: u32,
    /// The 3-D pass's colour where it is not `resolved` itself:
    /// multisampled, or single-sample for a shader resolve (FXAA).
    pass_color: Option<(wgpu::Texture, wgpu::TextureView)>,
    resolved: wgpu::Texture,
    resolved_view: wgpu::TextureView,
    depth: wgpu::Texture,
    depth_view: wgpu::TextureView,
    readback: wgpu::Buffer,
    padded_row: u32,
    /// The pass's colour as the resolve shader reads it, when the target is
    /// resolved so.
    resolve_source: Option<wgpu::BindGroup>,
    /// The pass's depth as the envelope drawn over the resolved image reads
    /// it, when it is drawn so.
    shell_depth: Option<wgpu::BindGroup>,
}

impl Target {
    /// Allocate the textures and the readback buffer; with `copyable`, the
    /// colour and depth drawn into accept copies (of a background); with a
    /// `resolver` for `samples`, they are resolved by its shader, and with
    /// `shell_over` too the depth is bound for it ([`Target::shell_depth`]).
    pub fn new(
        device: &wgpu::Device,
        width: u32,
        height: u32,
        samples: u32,
        copyable: bool,
        resolver: Option<&super::resolve::Resolver>,
        shell_over: Option<&super::pipelines::ShellOver>,
    ) -> Self {
        let size = wgpu::Extent3d { width, height, depth_or_array_layers: 1 };
        let texture = |label, format, samples, usage| {
            device.create_texture(&wgpu::TextureDescriptor {
                label: Some(label),
                size,
                mip_level_count: 1,
                sample_count: samples,
                dimension: wgpu::TextureDimension::D2,
                format,
                usage,
                view_formats: &[],
            })
        };
        let attachment = if copyable {
            wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_DST
        } else {
            wgpu::TextureUsages::RENDER_ATTACHMENT
        };
        let resolver = resolver.filter(|r| r.samples() == samples);
        let pass_usage =
            if resolver.is_some() { attachment | wgpu::TextureUsages::TEXTURE_BINDING } else { attachment };
        let pass_color = (samples > 1 || resolver.is_some()).then(|| {
            let t = texture("pass colour", COLOR_FORMAT, samples, pass_usage);
            let v = t.create_view(&Default::default());
            (t, v)
        });
        let resolve_source = resolver.zip(pass_color.as_ref()).map(|(r, (t, _))| r.bind(device, t));
        let resolved = texture("resolved colour", COLOR_FORMAT, 1, attachment | wgpu::TextureUsages::COPY_SRC);
        let resolved_view = resolved.create_view(&Default::default());
        // With a shader resolve, the envelope drawn over the resolved image
        // reads the pass's depth (render/mod.rs).
        let depth_usage =
            if resolver.is_some() { attachment | wgpu::TextureUsages::TEXTURE_BINDING } else { attachment };
        let depth = texture("depth", DEPTH_FORMAT, samples, depth_usage);
        let depth_view = depth.create_view(&Default::default());
        let shell_depth = resolver.and(shell_over).map(|o| o.bind(device, &depth));
        let padded_row = (width * 4).div_ceil(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT) * wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;
        let readback = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("readback"),
            size: u64::from(padded_row) * u64::from(height),
            usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
            mapped_at_creation: false,
        });
        Self {
            width,
            height,
            samples,
            pass_color,
            resolved,
            resolved_view,
            depth,
            depth_view,
            readback,
            padded_row,
            resolve_source,
            shell_depth,
        }
    }

    /// The pass's colour for the resolve shader, when this target is
    /// resolved by it rather than by its pass.
    pub fn resolve_source(&self) -> Option<&wgpu::BindGroup> {
        self.resolve_source.as_ref()
    }

    /// A colour and a depth texture like this target's (size, format,
    /// samples) to render a background into and copy from, and with a
    /// shader resolve a single-sample colour texture to resolve it into.
    pub fn background_textures(&self, device: &wgpu::Device) -> BackgroundTextures {
        let make = |label, format, samples, usage| {
            device.create_texture(&wgpu::TextureDescriptor {
                label: Some(label),
                size: self.extent(),
                mip_level_count: 1,
                sample_count: samples,
                dimension: wgpu::TextureDimension::D2,
                format,
                usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC | usage,
                view_formats: &[],
            })
        };
        let shader_resolve = self.resolve_source.is_some();
        let sampled = if shader_resolve { wgpu::TextureUsages::TEXTURE_BINDING } else { wgpu::TextureUsages::empty() };
        BackgroundTextures {
            color: make("background colour", COLOR_FORMAT, self.samples, sampled),
            depth: make("background depth", DEPTH_FORMAT, self.samples, wgpu::TextureUsages::empty()),
            resolved: shader_resolve
                .then(|| make("background resolved", COLOR_FORMAT, 1, wgpu::TextureUsages::empty())),
        }
    }

    /// Record the copy of a background's resolved image into the resolved
    /// texture (the second pass then resolves what was drawn over it).
    pub fn copy_resolved_background(&self, encoder: &mut wgpu::CommandEncoder, src: &wgpu::Texture) {
        encoder.copy_texture_to_texture(src.as_image_copy(), self.resolved.as_image_copy(), self.extent());
    }

    fn extent(&self) -> wgpu::Extent3d {
        wgpu::Extent3d { width: self.width, height: self.height, depth_or_array_layers: 1 }
    }

    /// Record copies of a background (from [`Target::background_textures`])
    /// into the colour and depth this target draws into; the pass then
    /// loads them instead of clearing.
    pub fn copy_background(&self, encoder: &mut wgpu::CommandEncoder, color: &wgpu::Texture, depth: &wgpu::Texture) {
        let dst = self.pass_color.as_ref().map_or(&self.resolved, |(t, _)| t);
        encoder.copy_texture_to_texture(color.as_image_copy(), dst.as_image_copy(), self.extent());
        encoder.copy_texture_to_texture(depth.as_image_copy(), self.depth.as_image_copy(), self.extent());
    }

    /// The colour attachment of the 3-D pass (the pass's own colour for a
    /// shader resolve, MSAA resolving into the single-sample texture, or
    /// that texture directly), cleared to `clear` or, with `None`, loaded
    /// (after [`Target::copy_background`]).
    pub fn color_attachment(&self, clear: Option<wgpu::Color>) -> wgpu::RenderPassColorAttachment<'_> {
        let load = clear.map_or(wgpu::LoadOp::Load, wgpu::LoadOp::Clear);
        let ops = wgpu::Operations { load, store: wgpu::StoreOp::Store };
        match self.pass_color.as_ref().map(|(_, v)| v) {
            Some(own) if self.resolve_source.is_some() => {
                wgpu::RenderPassColorAttachment { view: own, depth_slice: None, resolve_target: None, ops }
            }
            Some(msaa) => wgpu::RenderPassColorAttachment {
                view: msaa,
                depth_slice: None,
                resolve_target: Some(&self.resolved_view),
                ops: wgpu::Operations { store: wgpu::StoreOp::Discard, ..ops },
            },
            None => wgpu::RenderPassColorAttachment {
                view: &self.resolved_view,
                depth_slice: None,
                resolve_target: None,
                ops,
            },
        }
    }

    /// The colour attachment of a pass over the resolved image, such as the
    /// shader resolve's and the HUD's: loads it, single-sample, no depth.
    pub fn overlay_attachment(&self) -> wgpu::RenderPassColorAttachment<'_> {
        wgpu::RenderPassColorAttachment {
            view: &self.resolved_view,
            depth_slice: None,
            resolve_target: None,
            ops: wgpu::Operations { load: wgpu::LoadOp::Load, store: wgpu::StoreOp::Store },
        }
    }

    /// The depth attachment of the 3-D pass: cleared to the far plane, or
    /// loaded; kept after the pass only with a shader resolve, whose pass
    /// reads it ([`Target::shell_depth`]).
    pub fn depth_attachment(&self, clear: bool) -> wgpu::RenderPassDepthStencilAttachment<'_> {
        let load = if clear { wgpu::LoadOp::Clear(1.0) } else { wgpu::LoadOp::Load };
        let store = if self.resolve_source.is_some() { wgpu::StoreOp::Store } else { wgpu::StoreOp::Discard };
        wgpu::RenderPassDepthStencilAttachment {
            view: &self.depth_view,
            depth_ops: Some(wgpu::Operations { load, store }),
            stencil_ops: None,
        }
    }

    /// The 3-D pass's depth for [`super::pipelines::ShellOver`] (group 1),
    /// when the envelope is drawn over the resolved image.
    pub fn shell_depth(&self) -> Option<&wgpu::BindGroup> {
        self.shell_depth.as_ref()
    }

    /// Record the copy of the resolved image into the readback buffer.
    pub fn copy_out(&self, encoder: &mut wgpu::CommandEncoder) {
        encoder.copy_texture_to_buffer(
            self.resolved.as_image_copy(),
            wgpu::TexelCopyBufferInfo {
                buffer: &self.readback,
                layout: wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(self.padded_row),
                    rows_per_image: Some(self.height),
                },
            },
            self.extent(),
        );
    }

    /// Record a copy of the resolved image into `dst` (same size, a format
    /// `Rgba8Unorm` or `Rgba8UnormSrgb`, `COPY_DST`).
    pub fn copy_to(&self, encoder: &mut wgpu::CommandEncoder, dst: &wgpu::Texture) {
        encoder.copy_texture_to_texture(self.resolved.as_image_copy(), dst.as_image_copy(), self.extent());
    }

    /// Wait for the copy and return tightly packed RGBA8 rows (sRGB), top row
    /// first, written into `out` (resized to `width × height × 4`).
    pub fn read(&self, device: &wgpu::Device, out: &mut Vec<u8>) -> Result<(), RenderError> {
        let slice = self.readback.slice(..);
        let (tx, rx) = std::sync::mpsc::channel();
        slice.map_async(wgpu::MapMode::Read, move |r| {
            let _ = tx.send(r);
        });
        device.poll(wgpu::PollType::wait_indefinitely()).map_err(|e| RenderError::Gpu(e.to_string()))?;
        rx.recv().map_err(|e| RenderError::Gpu(e.to_string()))?.map_err(|e| RenderError::Gpu(e.to_string()))?;
        {
            let data = slice.get_mapped_range().map_err(|e| RenderError::Gpu(e.to_string()))?;
            let row = (self.width * 4) as usize;
            out.clear();
            out.reserve(row * self.height as usize);
            for chunk in data.chunks(self.padded_row as usize).take(self.height as usize) {
                out.extend_from_slice(&chunk[..row]);
            }
        }
        self.readback.unmap();
        Ok(())
    }
}
