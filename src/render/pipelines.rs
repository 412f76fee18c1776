//! Render pipelines and the globals bind group (group 0: per-frame uniforms
//! and the shadow map).

use bytemuck::{Pod, Zeroable};

use super::mesh::Vertex;
use super::scene::{InstanceRaw, Shading};
use super::target::{COLOR_FORMAT, DEPTH_FORMAT};

/// Shadow map resolution (texels per side) for images `height` pixels tall:
/// 32/15 texels per image row (1536 at 720 px, the size its look was tuned
/// at), in steps of 64 within 1024..=2048, so that a shadow's softness in
/// pixels stays about the same at every size and a small image does not pay
/// for texels it cannot show (each frame copies the map and draws into it).
pub fn shadow_size(height: u32) -> u32 {
    (height.saturating_mul(32) / 15).div_ceil(64).saturating_mul(64).clamp(1024, 2048)
}

/// The uniform block of `shaders/scene.wgsl`.
#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable)]
pub struct GlobalsRaw {
    /// World → clip of the camera.
    pub view_proj: [[f32; 4]; 4],
    /// World → clip of the key light.
    pub light_view_proj: [[f32; 4]; 4],
    /// Camera position.
    pub camera_pos: [f32; 4],
    /// Direction towards the key light; w = shadows on.
    pub light_dir: [f32; 4],
    /// Key light radiance; w = shadow texel size.
    pub key_color: [f32; 4],
    /// Direction towards the fill light.
    pub fill_dir: [f32; 4],
    /// Fill light radiance.
    pub fill_color: [f32; 4],
    /// Ambient from above.
    pub ambient_sky: [f32; 4],
    /// Ambient from below.
    pub ambient_ground: [f32; 4],
}

/// All pipelines and the resources they share.
#[derive(Debug)]
pub struct Pipelines {
    /// Opaque meshes.
    pub lit: Surfaces,
    /// Opaque meshes drawn again over their own depth (test `Equal`, no
    /// depth write): fixed surfaces re-shaded under moving shadows.
    pub lit_reshade: Surfaces,
    /// Opaque meshes without back-face culling (robot meshes).
    pub lit_two_sided: Surfaces,
    /// Depth-only shadow casters.
    pub shadow: wgpu::RenderPipeline,
    /// The translucent d0 envelope: a convex mesh, back faces culled,
    /// blended over the opaque scene, depth tested but not written. Drawn
    /// so where there is no shader resolve (GL, 1× MSAA); otherwise
    /// [`Pipelines::shell_over`] draws it.
    pub shell: wgpu::RenderPipeline,
    /// The envelope drawn over the resolved image instead
    /// ([`Pipelines::new`] with `shell_over`).
    pub shell_over: Option<ShellOver>,
    /// Group 0 of the scene passes (uniforms, shadow map, sampler).
    pub bind_group: wgpu::BindGroup,
    /// Group 0 of the shadow pass (uniforms only: the map is being written).
    pub shadow_bind_group: wgpu::BindGroup,
    /// The uniform buffer behind group 0.
    pub globals: wgpu::Buffer,
    /// The shadow map (`COPY_DST`: a [`FixedShadow`] is copied in).
    pub shadow_map: wgpu::Texture,
    /// Its size, texels per side ([`shadow_size`]).
    pub shadow_size: u32,
    /// The shadow map's view for rendering into it.
    pub shadow_view: wgpu::TextureView,
}

/// The shadow map of the fixed casters alone, kept between frames: a frame
/// copies it into the shadow map and draws only what moves over it, instead
/// of clearing the map (on lavapipe ~4 ms of CPU for 1536² texels) and
/// drawing every caster again. With the depth test `Less` the map holds the
/// nearest caster per texel whatever the order of drawing, so the result is
/// the same to the bit.
#[derive(Debug)]
pub struct FixedShadow {
    /// The map (`COPY_SRC`).
    pub texture: wgpu::Texture,
    /// Its view for rendering into it.
    pub view: wgpu::TextureView,
    /// [`super::background::caster_hash`] of the casters it holds; `None`
    /// until drawn.
    pub drawn_for: Option<u64>,
}

impl FixedShadow {
    /// An undrawn map of the shadow map's format, `size` texels per side
    /// ([`Pipelines::shadow_size`]).
    pub fn new(device: &wgpu::Device, size: u32) -> Self {
        let texture = device.create_texture(&shadow_descriptor(
            "fixed casters' shadow map",
            wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
            size,
        ));
        let view = texture.create_view(&Default::default());
        Self { texture, view, drawn_for: None }
    }
}

fn shadow_descriptor(label: &str, usage: wgpu::TextureUsages, size: u32) -> wgpu::TextureDescriptor<'_> {
    wgpu::TextureDescriptor {
        label: Some(label),
        size: wgpu::Extent3d { width: size, height: size, depth_or_array_layers: 1 },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format: DEPTH_FORMAT,
        usage,
        view_formats: &[],
    }
}

/// One pipeline per [`Shading`], alike but for the fragment shader.
#[derive(Debug)]
pub struct Surfaces([wgpu::RenderPipeline; 4]);

impl Surfaces {
    /// The pipeline for surfaces of `shading`.
    pub fn get(&self, shading: Shading) -> &wgpu::RenderPipeline {
        &self.0[shading.index()]
    }
}

/// The d0 envelope drawn single-sample over the resolved image, blended,
/// without a depth attachment: its fragment shader tests its depth against
/// each of the pixel's samples of the 3-D pass's depth itself (group 1)
/// and covers the share of them it is in front of.
#[derive(Debug)]
pub struct ShellOver {
    /// The pipeline (`fs_shell_over`, or `fs_shell_over_1` for a
    /// single-sample pass).
    pub pipeline: wgpu::RenderPipeline,
    /// Group 1: the 3-D pass's depth.
    pub depth_layout: wgpu::BindGroupLayout,
    /// The single-sample depth's comparison sampler (binding 2; the depth
    /// is then binding 1, multisampled binding 0): `Less`,
    /// nearest, read at texel centres (GLSL reads no depth texture by
    /// `textureLoad`).
    sampler: Option<wgpu::Sampler>,
}

impl ShellOver {
    /// The depth's binding in group 1: 1 beside the single-sample depth's
    /// sampler, 0 multisampled (`shaders/scene.wgsl`).
    fn depth_binding(&self) -> u32 {
        u32::from(self.sampler.is_some())
    }

    /// Group 1 reading `depth`, the 3-D pass's depth (`TEXTURE_BINDING`
    /// usage, the sample count the pipelines were built for).
    pub fn bind(&self, device: &wgpu::Device, depth: &wgpu::Texture) -> wgpu::BindGroup {
        let view = depth.create_view(&Default::default());
        let mut entries = vec![wgpu::BindGroupEntry {
            binding: self.depth_binding(),
            resource: wgpu::BindingResource::TextureView(&view),
        }];
        if let Some(s) = &self.sampler {
            entries.push(wgpu::BindGroupEntry { binding: 2, resource: wgpu::BindingResource::Sampler(s) });
        }
        device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("envelope over: scene depth"),
            layout: &self.depth_layout,
            entries: &entries,
        })
    }
}

impl Pipelines {
    /// Compile the shaders and build every pipeline for `samples`-sample
    /// targets; with `shell_over`, also [`ShellOver`] (for a shader
    /// resolve: MSAA's at 4 samples, FXAA's at 1). The
    /// shadow map is `shadow_size` texels per side ([`shadow_size`]).
    pub fn new(device: &wgpu::Device, samples: u32, shell_over: bool, shadow_size: u32) -> Self {
        let shader = device.create_shader_module(wgpu::include_wgsl!("../../shaders/scene.wgsl"));
        let layout_entries = [
            wgpu::BindGroupLayoutEntry {
                binding: 0,
                visibility: wgpu::ShaderStages::VERTEX_FRAGMENT,
                ty: wgpu::BindingType::Buffer {
                    ty: wgpu::BufferBindingType::Uniform,
                    has_dynamic_offset: false,
                    min_binding_size: None,
                },
                count: None,
            },
            wgpu::BindGroupLayoutEntry {
                binding: 1,
                visibility: wgpu::ShaderStages::FRAGMENT,
                ty: wgpu::BindingType::Texture {
                    sample_type: wgpu::TextureSampleType::Depth,
                    view_dimension: wgpu::TextureViewDimension::D2,
                    multisampled: false,
                },
                count: None,
            },
            wgpu::BindGroupLayoutEntry {
                binding: 2,
                visibility: wgpu::ShaderStages::FRAGMENT,
                ty: wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Comparison),
                count: None,
            },
        ];
        let bgl = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("globals layout"),
            entries: &layout_entries,
        });
        let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("scene layout"),
            bind_group_layouts: &[Some(&bgl)],
            immediate_size: 0,
        });
        let globals = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("globals"),
            size: std::mem::size_of::<GlobalsRaw>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let shadow_map = device.create_texture(&shadow_descriptor(
            "shadow map",
            wgpu::TextureUsages::RENDER_ATTACHMENT
                | wgpu::TextureUsages::TEXTURE_BINDING
                | wgpu::TextureUsages::COPY_DST,
            shadow_size,
        ));
        let shadow_view = shadow_map.create_view(&Default::default());
        let sampler = device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("shadow sampler"),
            address_mode_u: wgpu::AddressMode::ClampToEdge,
            address_mode_v: wgpu::AddressMode::ClampToEdge,
            mag_filter: wgpu::FilterMode::Linear,
            min_filter: wgpu::FilterMode::Linear,
            compare: Some(wgpu::CompareFunction::LessEqual),
            ..Default::default()
        });
        let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("globals"),
            layout: &bgl,
            entries: &[
                wgpu::BindGroupEntry { binding: 0, resource: globals.as_entire_binding() },
                wgpu::BindGroupEntry { binding: 1, resource: wgpu::BindingResource::TextureView(&shadow_view) },
                wgpu::BindGroupEntry { binding: 2, resource: wgpu::BindingResource::Sampler(&sampler) },
            ],
        });
        let shadow_bgl = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("shadow globals layout"),
            entries: &layout_entries[..1],
        });
        let shadow_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("shadow layout"),
            bind_group_layouts: &[Some(&shadow_bgl)],
            immediate_size: 0,
        });
        let shadow_bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("shadow globals"),
            layout: &shadow_bgl,
            entries: &[wgpu::BindGroupEntry { binding: 0, resource: globals.as_entire_binding() }],
        });
        let buffers = [Some(Vertex::LAYOUT), Some(InstanceRaw::LAYOUT)];
        let multisample = wgpu::MultisampleState { count: samples, mask: !0, alpha_to_coverage_enabled: false };
        let make = |label: &str,
                    cull: Option<wgpu::Face>,
                    (vs, fs): (&str, &str),
                    blend: Option<wgpu::BlendState>,
                    writes: wgpu::ColorWrites,
                    depth_write: bool,
                    compare: wgpu::CompareFunction| {
            device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some(label),
                layout: Some(&layout),
                vertex: wgpu::VertexState {
                    module: &shader,
                    entry_point: Some(vs),
                    compilation_options: Default::default(),
                    buffers: &buffers,
                },
                primitive: wgpu::PrimitiveState { cull_mode: cull, ..Default::default() },
                depth_stencil: Some(wgpu::DepthStencilState {
                    format: DEPTH_FORMAT,
                    depth_write_enabled: Some(depth_write),
                    depth_compare: Some(compare),
                    stencil: Default::default(),
                    bias: Default::default(),
                }),
                multisample,
                fragment: Some(wgpu::FragmentState {
                    module: &shader,
                    entry_point: Some(fs),
                    compilation_options: Default::default(),
                    targets: &[Some(wgpu::ColorTargetState { format: COLOR_FORMAT, blend, write_mask: writes })],
                }),
                multiview_mask: None,
                cache: None,
            })
        };
        let back = Some(wgpu::Face::Back);
        let (all, less) = (wgpu::ColorWrites::ALL, wgpu::CompareFunction::Less);
        let surfaces = |label: &str, cull: Option<wgpu::Face>, depth_write: bool, compare: wgpu::CompareFunction| {
            Surfaces(
                Shading::ALL.map(|s| make(label, cull, ("vs_main", s.entry_point()), None, all, depth_write, compare)),
            )
        };
        let lit = surfaces("lit", back, true, less);
        let lit_reshade = surfaces("lit re-shade", back, false, wgpu::CompareFunction::Equal);
        let lit_two_sided = surfaces("lit two-sided", None, true, less);
        let shell = make(
            "shell",
            back,
            ("vs_shell", "fs_shell"),
            Some(wgpu::BlendState::PREMULTIPLIED_ALPHA_BLENDING),
            wgpu::ColorWrites::ALL,
            false,
            less,
        );
        let shell_over = shell_over.then(|| {
            let multisampled = samples > 1;
            let (binding, entry) = if multisampled { (0, "fs_shell_over") } else { (1, "fs_shell_over_1") };
            let mut entries = vec![wgpu::BindGroupLayoutEntry {
                binding,
                visibility: wgpu::ShaderStages::FRAGMENT,
                ty: wgpu::BindingType::Texture {
                    sample_type: wgpu::TextureSampleType::Depth,
                    view_dimension: wgpu::TextureViewDimension::D2,
                    multisampled,
                },
                count: None,
            }];
            if !multisampled {
                entries.push(wgpu::BindGroupLayoutEntry {
                    binding: 2,
                    visibility: wgpu::ShaderStages::FRAGMENT,
                    ty: wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Comparison),
                    count: None,
                });
            }
            let depth_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
                label: Some("envelope over: scene depth layout"),
                entries: &entries,
            });
            let sampler = (!multisampled).then(|| {
                device.create_sampler(&wgpu::SamplerDescriptor {
                    label: Some("envelope over: in front of the scene"),
                    address_mode_u: wgpu::AddressMode::ClampToEdge,
                    address_mode_v: wgpu::AddressMode::ClampToEdge,
                    compare: Some(wgpu::CompareFunction::Less),
                    ..Default::default()
                })
            });
            let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                label: Some("envelope over layout"),
                bind_group_layouts: &[Some(&bgl), Some(&depth_layout)],
                immediate_size: 0,
            });
            let pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some("envelope over"),
                layout: Some(&layout),
                vertex: wgpu::VertexState {
                    module: &shader,
                    entry_point: Some("vs_shell"),
                    compilation_options: Default::default(),
                    buffers: &buffers,
                },
                primitive: wgpu::PrimitiveState { cull_mode: back, ..Default::default() },
                depth_stencil: None,
                multisample: Default::default(),
                fragment: Some(wgpu::FragmentState {
                    module: &shader,
                    entry_point: Some(entry),
                    compilation_options: Default::default(),
                    targets: &[Some(wgpu::ColorTargetState {
                        format: COLOR_FORMAT,
                        blend: Some(wgpu::BlendState::PREMULTIPLIED_ALPHA_BLENDING),
                        write_mask: wgpu::ColorWrites::ALL,
                    })],
                }),
                multiview_mask: None,
                cache: None,
            });
            ShellOver { pipeline, depth_layout, sampler }
        });
        let shadow = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("shadow"),
            layout: Some(&shadow_layout),
            vertex: wgpu::VertexState {
                module: &shader,
                entry_point: Some("vs_shadow"),
                compilation_options: Default::default(),
                buffers: &buffers,
            },
            primitive: wgpu::PrimitiveState { cull_mode: None, ..Default::default() },
            depth_stencil: Some(wgpu::DepthStencilState {
                format: DEPTH_FORMAT,
                depth_write_enabled: Some(true),
                depth_compare: Some(wgpu::CompareFunction::Less),
                stencil: Default::default(),
                bias: wgpu::DepthBiasState { constant: 2, slope_scale: 2.0, clamp: 0.0 },
            }),
            multisample: Default::default(),
            fragment: None,
            multiview_mask: None,
            cache: None,
        });
        Self {
            lit,
            lit_reshade,
            lit_two_sided,
            shadow,
            shell,
            shell_over,
            bind_group,
            shadow_bind_group,
            globals,
            shadow_map,
            shadow_size,
            shadow_view,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::shadow_size;

    #[test]
    fn the_shadow_map_follows_the_image_height_within_its_bounds() {
        assert_eq!(shadow_size(720), 1536);
        assert_eq!(shadow_size(480), 1024);
        assert_eq!(shadow_size(600), 1280);
        assert_eq!(shadow_size(240), 1024);
        assert_eq!(shadow_size(0), 1024);
        assert_eq!(shadow_size(1080), 2048);
        assert_eq!(shadow_size(u32::MAX), 2048);
    }
}
