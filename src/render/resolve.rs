//! The resolve as a draw, from the 3-D pass's colour into the single-sample
//! image, written only inside given screen rectangles: the mean of each
//! pixel's four samples under 4× MSAA, or FXAA over a single-sample pass
//! ([`Resolve`]).
//!
//! The render pass's own MSAA resolve (a blit in the software rasterisers)
//! resolves the whole image every frame, ~8 ms of CPU at 1280×720. Over a
//! cached background ([`super::background`]) only the rectangles where
//! something was drawn, grown by the resolve's reach
//! ([`Resolver::margin`]), can differ from the background's own resolved
//! image, so a frame copies that image and resolves those rectangles alone
//! ([`super::background::drawn_rects`]). Backgrounds are resolved by the
//! same shader, so the seams cannot show: outside the rectangles the pass's
//! pixels within the reach are the background's, and so is their resolve.
//!
//! The same single-sample pass then draws the d0 envelope over the resolved
//! image ([`super::pipelines::ShellOver`]), tested against the pass's depth
//! in its shader: blended into every sample of the multisampled pass, it
//! had cost more CPU than anything else in a 720p frame (~13 ms of ~70 on a
//! busy machine, against ~5 so). Its own outline is then not anti-aliased.
//!
//! The MSAA resolve is not on wgpu's GL backend, whose multisampled targets
//! misbehave once they are anything but render attachments (render/mod.rs):
//! there the pass resolves. FXAA reads a single-sample texture and runs on
//! both.

use super::background::Rect;
use super::target::COLOR_FORMAT;

/// How the 3-D pass's colour becomes the image.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Resolve {
    /// The mean of [`SAMPLES`] samples (`fs_resolve`).
    Msaa,
    /// FXAA over a single-sample pass (`fs_fxaa`).
    Fxaa,
}

/// Samples per pixel the MSAA resolve averages (`shaders/resolve.wgsl`).
pub const SAMPLES: u32 = 4;

/// How far (px) FXAA reads around a pixel: its taps reach ±4 px along the
/// edge (`SPAN_MAX` / 2 in the shader), one more for the bilinear filter.
pub const FXAA_REACH: u32 = 5;

/// The resolve pipeline and its bind group layout.
#[derive(Debug)]
pub struct Resolver {
    kind: Resolve,
    pipeline: wgpu::RenderPipeline,
    layout: wgpu::BindGroupLayout,
    /// FXAA's bilinear sampler.
    sampler: Option<wgpu::Sampler>,
}

impl Resolver {
    /// Compile the shader and build the pipeline of `kind` (single-sample
    /// target, no depth, no blending).
    pub fn new(device: &wgpu::Device, kind: Resolve) -> Self {
        let shader = device.create_shader_module(wgpu::include_wgsl!("../../shaders/resolve.wgsl"));
        let texture = |binding, multisampled, filterable| wgpu::BindGroupLayoutEntry {
            binding,
            visibility: wgpu::ShaderStages::FRAGMENT,
            ty: wgpu::BindingType::Texture {
                sample_type: wgpu::TextureSampleType::Float { filterable },
                view_dimension: wgpu::TextureViewDimension::D2,
                multisampled,
            },
            count: None,
        };
        let entries = match kind {
            Resolve::Msaa => vec![texture(0, true, false)],
            Resolve::Fxaa => vec![
                texture(1, false, true),
                wgpu::BindGroupLayoutEntry {
                    binding: 2,
                    visibility: wgpu::ShaderStages::FRAGMENT,
                    ty: wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Filtering),
                    count: None,
                },
            ],
        };
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("resolve layout"),
            entries: &entries,
        });
        let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("resolve pipeline layout"),
            bind_group_layouts: &[Some(&layout)],
            immediate_size: 0,
        });
        let entry = match kind {
            Resolve::Msaa => "fs_resolve",
            Resolve::Fxaa => "fs_fxaa",
        };
        let pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some(entry),
            layout: Some(&pipeline_layout),
            vertex: wgpu::VertexState {
                module: &shader,
                entry_point: Some("vs_full"),
                compilation_options: Default::default(),
                buffers: &[],
            },
            primitive: Default::default(),
            depth_stencil: None,
            multisample: Default::default(),
            fragment: Some(wgpu::FragmentState {
                module: &shader,
                entry_point: Some(entry),
                compilation_options: Default::default(),
                targets: &[Some(wgpu::ColorTargetState {
                    format: COLOR_FORMAT,
                    blend: None,
                    write_mask: wgpu::ColorWrites::ALL,
                })],
            }),
            multiview_mask: None,
            cache: None,
        });
        let sampler = (kind == Resolve::Fxaa).then(|| {
            device.create_sampler(&wgpu::SamplerDescriptor {
                label: Some("fxaa bilinear"),
                address_mode_u: wgpu::AddressMode::ClampToEdge,
                address_mode_v: wgpu::AddressMode::ClampToEdge,
                mag_filter: wgpu::FilterMode::Linear,
                min_filter: wgpu::FilterMode::Linear,
                ..Default::default()
            })
        });
        Self { kind, pipeline, layout, sampler }
    }

    /// The sample count of the pass colour it reads.
    pub fn samples(&self) -> u32 {
        match self.kind {
            Resolve::Msaa => SAMPLES,
            Resolve::Fxaa => 1,
        }
    }

    /// How far (px) beyond a pixel its resolve reads: the rectangles
    /// resolved over a background grow by this much.
    pub fn margin(&self) -> u32 {
        match self.kind {
            Resolve::Msaa => 0,
            Resolve::Fxaa => FXAA_REACH,
        }
    }

    /// A bind group reading `color`, the pass's colour texture
    /// ([`Resolver::samples`] samples, `TEXTURE_BINDING` usage).
    pub fn bind(&self, device: &wgpu::Device, color: &wgpu::Texture) -> wgpu::BindGroup {
        let view = color.create_view(&Default::default());
        let texture = wgpu::BindingResource::TextureView(&view);
        let entries = match &self.sampler {
            None => vec![wgpu::BindGroupEntry { binding: 0, resource: texture }],
            Some(s) => vec![
                wgpu::BindGroupEntry { binding: 1, resource: texture },
                wgpu::BindGroupEntry { binding: 2, resource: wgpu::BindingResource::Sampler(s) },
            ],
        };
        device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("resolve source"),
            layout: &self.layout,
            entries: &entries,
        })
    }

    /// Record the resolve of `source` (from [`Resolver::bind`]) into the
    /// pass's single-sample target of `size` pixels, inside `rects` only;
    /// leaves the scissor at the whole target.
    pub fn draw(&self, pass: &mut wgpu::RenderPass<'_>, source: &wgpu::BindGroup, rects: &[Rect], size: [u32; 2]) {
        pass.set_pipeline(&self.pipeline);
        pass.set_bind_group(0, source, &[]);
        for r in rects {
            pass.set_scissor_rect(r[0], r[1], r[2], r[3]);
            pass.draw(0..3, 0..1);
        }
        pass.set_scissor_rect(0, 0, size[0], size[1]);
    }

    /// Record a pass resolving all of `color` (the pass's colour as
    /// [`Resolver::bind`] takes it) into `dst`, single-sample, of the same
    /// size.
    pub fn resolve_whole(
        &self,
        device: &wgpu::Device,
        encoder: &mut wgpu::CommandEncoder,
        color: &wgpu::Texture,
        dst: &wgpu::Texture,
    ) {
        let source = self.bind(device, color);
        let view = dst.create_view(&Default::default());
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("resolve"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view: &view,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations { load: wgpu::LoadOp::Load, store: wgpu::StoreOp::Store },
            })],
            depth_stencil_attachment: None,
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        let size = [dst.width(), dst.height()];
        self.draw(&mut pass, &source, &[[0, 0, size[0], size[1]]], size);
    }
}
