//! The MSAA resolve as a draw: the mean of each pixel's four samples,
//! written only inside given screen rectangles.
//!
//! The render pass's own resolve (a blit in the software rasterisers)
//! resolves the whole image every frame, ~8 ms of CPU at 1280×720. Over a
//! cached background ([`super::background`]) only the rectangles where
//! something was drawn can differ from the background's own resolved image,
//! so a frame copies that image and resolves those rectangles alone
//! ([`super::background::drawn_rects`]). Backgrounds are resolved by the
//! same shader, so the seams cannot show: outside the rectangles the
//! samples are the background's, and so is their mean.
//!
//! The same single-sample pass then draws the d0 envelope over the resolved
//! image ([`super::pipelines::ShellOver`]), tested against each sample of
//! the multisampled depth in its shader: blended into every sample of the
//! multisampled pass, it had cost more CPU than anything else in a 720p
//! frame (~13 ms of ~70 on a busy machine, against ~5 so). Its own outline
//! is then not multisampled.
//!
//! Not on wgpu's GL backend, whose multisampled targets misbehave once
//! they are anything but render attachments (render/mod.rs): there the
//! pass resolves.

use super::background::Rect;
use super::target::COLOR_FORMAT;

/// Samples per pixel the shader averages (`shaders/resolve.wgsl`).
pub const SAMPLES: u32 = 4;

/// The resolve pipeline and its bind group layout (one multisampled colour
/// texture).
#[derive(Debug)]
pub struct Resolver {
    pipeline: wgpu::RenderPipeline,
    layout: wgpu::BindGroupLayout,
}

impl Resolver {
    /// Compile the shader and build the pipeline (single-sample target,
    /// no depth, no blending).
    pub fn new(device: &wgpu::Device) -> Self {
        let shader = device.create_shader_module(wgpu::include_wgsl!("../../shaders/resolve.wgsl"));
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("resolve layout"),
            entries: &[wgpu::BindGroupLayoutEntry {
                binding: 0,
                visibility: wgpu::ShaderStages::FRAGMENT,
                ty: wgpu::BindingType::Texture {
                    sample_type: wgpu::TextureSampleType::Float { filterable: false },
                    view_dimension: wgpu::TextureViewDimension::D2,
                    multisampled: true,
                },
                count: None,
            }],
        });
        let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("resolve pipeline layout"),
            bind_group_layouts: &[Some(&layout)],
            immediate_size: 0,
        });
        let pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("resolve"),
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
                entry_point: Some("fs_resolve"),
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
        Self { pipeline, layout }
    }

    /// A bind group reading `msaa`, a [`SAMPLES`]-sample colour texture
    /// with `TEXTURE_BINDING` usage.
    pub fn bind(&self, device: &wgpu::Device, msaa: &wgpu::Texture) -> wgpu::BindGroup {
        let view = msaa.create_view(&Default::default());
        device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("resolve source"),
            layout: &self.layout,
            entries: &[wgpu::BindGroupEntry { binding: 0, resource: wgpu::BindingResource::TextureView(&view) }],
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

    /// Record a pass resolving all of `msaa` (a [`SAMPLES`]-sample colour
    /// texture with `TEXTURE_BINDING` usage) into `dst`, single-sample, of
    /// the same size.
    pub fn resolve_whole(
        &self,
        device: &wgpu::Device,
        encoder: &mut wgpu::CommandEncoder,
        msaa: &wgpu::Texture,
        dst: &wgpu::Texture,
    ) {
        let source = self.bind(device, msaa);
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
