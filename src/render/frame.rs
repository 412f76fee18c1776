//! One frame's work for the [`Renderer`]: the draw list built and uploaded
//! once per frame ([`Renderer::prepare`]), then per view the uniforms, the
//! passes (shadow map, background, scene, resolve and overlays) recorded and
//! submitted, and the pixels read back or copied ([`Renderer::render_view`]).
//! The order of the passes and what each draws is described in
//! [`super::background`], [`super::resolve`] and [`super::pipelines`].

use glam::{Mat4, Vec3};

use super::background::{self, Background, Lookup};
use super::pipelines::{GlobalsRaw, Surfaces};
use super::scene::{self, Pass, Shading};
use super::{CELL_CENTRE, CLEAR, Camera, HudText, KEY_DIR, OverlayState, RenderError, Renderer, SHADOW_HALF};
use super::{lod, mesh};
use crate::sim::Frame;

/// A frame's draw list as uploaded: instanced runs of (pass, mesh) and the
/// instance index of the envelope, when it is drawn.
pub(super) struct Prepared {
    groups: Vec<(Pass, Shading, mesh::MeshId, std::ops::Range<u32>)>,
    shell: Option<u32>,
    /// [`background::content_hash`] of the fixed instances.
    content: u64,
    /// [`background::caster_hash`] of the fixed casters.
    casters: u64,
}

/// Where a rendered view goes.
pub(super) enum Dest<'a> {
    /// Read back into memory.
    Pixels(&'a mut Vec<u8>),
    /// Copied into a texture on the GPU.
    Texture(&'a wgpu::Texture),
}

impl Renderer {
    /// The uniforms of a view from `camera`: its transform and the lights.
    fn globals(&self, camera: &Camera) -> GlobalsRaw {
        let aspect = self.settings.width as f32 / self.settings.height as f32;
        let dir = KEY_DIR.normalize();
        let light_view = glam::camera::rh::view::look_at_mat4(CELL_CENTRE + dir * 12.0, CELL_CENTRE, Vec3::Z);
        let light_proj = glam::camera::rh::proj::directx::orthographic(
            -SHADOW_HALF,
            SHADOW_HALF,
            -SHADOW_HALF,
            SHADOW_HALF,
            1.0,
            25.0,
        );
        let fill = Vec3::new(-0.6, 0.55, 0.35).normalize();
        let v4 = |v: Vec3, w: f32| [v.x, v.y, v.z, w];
        GlobalsRaw {
            view_proj: camera.view_projection(aspect).to_cols_array_2d(),
            light_view_proj: (light_proj * light_view).to_cols_array_2d(),
            camera_pos: v4(camera.eye, 1.0),
            light_dir: v4(dir, if self.settings.shadows { 1.0 } else { 0.0 }),
            key_color: [1.6, 1.54, 1.42, 1.0 / self.pipelines.shadow_size as f32],
            fill_dir: v4(fill, 0.0),
            fill_color: [0.30, 0.34, 0.40, 0.0],
            ambient_sky: [0.46, 0.49, 0.55, 0.0],
            ambient_ground: [0.22, 0.21, 0.20, 0.0],
        }
    }

    /// Build and upload the draw list of a frame; returns its instanced
    /// draws as contiguous runs of (pass, mesh), and the envelope.
    pub(super) fn prepare(&mut self, frame: &Frame<'_>, overlays: &OverlayState) -> Prepared {
        scene::build(&self.scene, frame, &self.settings.overlays, overlays, &mut self.list);
        self.list.sort_by_key(|(pass, mesh, i)| (*pass, i.shading(), *mesh));
        let mut raw: Vec<scene::InstanceRaw> = self.list.items.iter().map(|(_, _, i)| *i).collect();
        let shell = match self.list.shell {
            Some(instance) if !self.list.shell_vertices.is_empty() => {
                raw.push(instance);
                self.gpu.queue.write_buffer(&self.shell_vertices, 0, bytemuck::cast_slice(&self.list.shell_vertices));
                Some(raw.len() as u32 - 1)
            }
            _ => None,
        };
        if raw.len() > self.instance_capacity {
            self.instance_capacity = raw.len().next_power_of_two();
            self.instances = Self::instance_buffer(&self.gpu.device, self.instance_capacity);
        }
        self.gpu.queue.write_buffer(&self.instances, 0, bytemuck::cast_slice(&raw));
        let mut groups: Vec<(Pass, Shading, mesh::MeshId, std::ops::Range<u32>)> = Vec::new();
        for (i, (pass, mesh, instance)) in self.list.items.iter().enumerate() {
            let shading = instance.shading();
            match groups.last_mut() {
                Some((p, s, m, r)) if p == pass && *s == shading && m == mesh => r.end = i as u32 + 1,
                _ => groups.push((*pass, shading, *mesh, i as u32..i as u32 + 1)),
            }
        }
        Prepared {
            groups,
            shell,
            content: background::content_hash(&self.list.items),
            casters: background::caster_hash(&self.list.items),
        }
    }

    /// The mesh each item of the draw list is drawn with under `scale`: its
    /// own, or for a round primitive the level of detail `scale` calls for.
    fn meshes_at(&self, scale: &lod::Scale) -> Vec<mesh::MeshId> {
        let chains = self.scene.primitives();
        (self.list.items.iter().enumerate())
            .map(|(i, (_, mesh, _))| match chains.chain(*mesh) {
                Some(chain) => chain.mesh_for(scale.radius_px(&self.list.extent(i, chain.round))),
                None => *mesh,
            })
            .collect()
    }

    pub(super) fn render_view(
        &mut self,
        prepared: &Prepared,
        with_shadow_pass: bool,
        camera: &Camera,
        hud: Option<&HudText>,
        dest: Dest<'_>,
    ) -> Result<(), RenderError> {
        let globals = self.globals(camera);
        self.gpu.queue.write_buffer(&self.pipelines.globals, 0, bytemuck::bytes_of(&globals));
        let key = background::Key { camera: *camera, content: prepared.content };
        let lookup = self.backgrounds.lookup(&key);
        let built = (lookup == Lookup::Build).then(|| self.target.background_textures(&self.gpu.device));
        let (device, queue) = (&self.gpu.device, &self.gpu.queue);
        let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("frame") });
        // The mesh of each instance in the view and in the shadow map: round
        // primitives at the level of detail each calls for.
        let view_meshes = self.meshes_at(&lod::Scale::of_camera(camera, self.settings.height));
        // (No shadow pass runs without shadows: nothing to choose then.)
        let shadow_meshes = if self.settings.shadows {
            let px_per_m = self.pipelines.shadow_size as f32 / (2.0 * SHADOW_HALF);
            self.meshes_at(&lod::Scale::Orthographic { px_per_m })
        } else {
            Vec::new()
        };
        // The groups of the passes `which` selects, each with the pipeline of
        // its shading from `surfaces` (none: the pass's one pipeline is set),
        // each instance with its mesh from `meshes`.
        let draw_in = |pass: &mut wgpu::RenderPass<'_>,
                       surfaces: Option<&Surfaces>,
                       meshes: &[mesh::MeshId],
                       which: &dyn Fn(Pass) -> bool,
                       reverse: bool| {
            let mut groups: Box<dyn Iterator<Item = _>> =
                if reverse { Box::new(prepared.groups.iter().rev()) } else { Box::new(prepared.groups.iter()) };
            let mut current = None;
            for (p, shading, _, range) in &mut groups {
                if !which(*p) {
                    continue;
                }
                if let Some(surfaces) = surfaces
                    && current != Some(*shading)
                {
                    pass.set_pipeline(surfaces.get(*shading));
                    current = Some(*shading);
                }
                // Runs of consecutive instances drawn with the same mesh.
                let mut start = range.start;
                for i in range.start + 1..=range.end {
                    let mesh = meshes[start as usize];
                    if i == range.end || meshes[i as usize] != mesh {
                        let r = self.meshes.ranges[mesh.0];
                        pass.draw_indexed(r.first_index..r.first_index + r.index_count, r.base_vertex, start..i);
                        start = i;
                    }
                }
            }
        };
        let draw = |pass: &mut wgpu::RenderPass<'_>, surfaces: &Surfaces, which: &dyn Fn(Pass) -> bool| {
            draw_in(pass, Some(surfaces), &view_meshes, which, false)
        };
        let bind = |pass: &mut wgpu::RenderPass<'_>, group: &wgpu::BindGroup| {
            pass.set_bind_group(0, group, &[]);
            pass.set_vertex_buffer(0, self.meshes.vertices.slice(..));
            pass.set_vertex_buffer(1, self.instances.slice(..));
            pass.set_index_buffer(self.meshes.indices.slice(..), wgpu::IndexFormat::Uint32);
        };
        // The envelope's mesh, with its pipeline and bind groups set.
        let draw_shell = |pass: &mut wgpu::RenderPass<'_>, instance: u32| {
            pass.set_vertex_buffer(0, self.shell_vertices.slice(..));
            pass.set_vertex_buffer(1, self.instances.slice(..));
            pass.set_index_buffer(self.shell_indices.slice(..), wgpu::IndexFormat::Uint32);
            pass.draw_indexed(0..self.shell_index_count, 0, instance..instance + 1);
        };
        // Draw the casters `which` selects into a shadow map, cleared first
        // or over what it holds.
        let shadow_pass = |encoder: &mut wgpu::CommandEncoder,
                           view: &wgpu::TextureView,
                           clear: bool,
                           which: &dyn Fn(Pass) -> bool| {
            let load = if clear { wgpu::LoadOp::Clear(1.0) } else { wgpu::LoadOp::Load };
            let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("shadow"),
                color_attachments: &[],
                depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                    view,
                    depth_ops: Some(wgpu::Operations { load, store: wgpu::StoreOp::Store }),
                    stencil_ops: None,
                }),
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            });
            pass.set_pipeline(&self.pipelines.shadow);
            bind(&mut pass, &self.pipelines.shadow_bind_group);
            draw_in(&mut pass, None, &shadow_meshes, which, false);
        };
        let fixed_casters = |p: Pass| p.casts() && !p.moves();
        let shadow_view = &self.pipelines.shadow_view;
        // The fixed casters' own map, drawn again only when they changed.
        let fixed_shadow = self.fixed_shadow.as_ref().filter(|_| self.settings.shadows);
        let redraw_fixed = fixed_shadow.is_some_and(|f| f.drawn_for != Some(prepared.casters));
        if let (Some(f), true) = (fixed_shadow, redraw_fixed) {
            shadow_pass(&mut encoder, &f.view, true, &fixed_casters);
        }
        // The shadow map holding the fixed casters alone.
        let fixed_only = |encoder: &mut wgpu::CommandEncoder| match fixed_shadow {
            Some(f) => encoder.copy_texture_to_texture(
                f.texture.as_image_copy(),
                self.pipelines.shadow_map.as_image_copy(),
                f.texture.size(),
            ),
            None => shadow_pass(encoder, shadow_view, true, &fixed_casters),
        };
        if let Some(textures) = &built {
            // The fixed part, shaded against the fixed casters' shadows only.
            if self.settings.shadows {
                fixed_only(&mut encoder);
            }
            let color = textures.color.create_view(&Default::default());
            let depth = textures.depth.create_view(&Default::default());
            let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("background"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view: &color,
                    depth_slice: None,
                    resolve_target: None,
                    ops: wgpu::Operations { load: wgpu::LoadOp::Clear(CLEAR), store: wgpu::StoreOp::Store },
                })],
                depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                    view: &depth,
                    depth_ops: Some(wgpu::Operations { load: wgpu::LoadOp::Clear(1.0), store: wgpu::StoreOp::Store }),
                    stencil_ops: None,
                }),
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            });
            bind(&mut pass, &self.pipelines.bind_group);
            draw(&mut pass, &self.pipelines.lit, &|p| p.is_background());
            drop(pass);
            if let (Some(resolver), Some(resolved)) = (self.resolver.as_ref(), textures.resolved.as_ref()) {
                resolver.resolve_whole(device, &mut encoder, &textures.color, resolved);
            }
        }
        // The shadow map of this frame: every caster (shared by the views of
        // a frame unless a background was just built over it).
        if self.settings.shadows && (with_shadow_pass || built.is_some()) {
            match fixed_shadow {
                Some(_) => {
                    fixed_only(&mut encoder);
                    shadow_pass(&mut encoder, shadow_view, false, &|p| p.moves());
                }
                None => shadow_pass(&mut encoder, shadow_view, true, &|p| p.casts()),
            }
        }
        let background = match lookup {
            Lookup::Use(i) => Some(&self.backgrounds.get(i).textures),
            Lookup::Build => built.as_ref(),
            Lookup::Draw => None,
        };
        let size = [self.settings.width, self.settings.height];
        let rects = match background {
            Some(b) => {
                self.target.copy_background(&mut encoder, &b.color, &b.depth);
                if self.settings.shadows {
                    let view_proj = Mat4::from_cols_array_2d(&globals.view_proj);
                    background::shadow_rects(
                        &self.list.items,
                        &self.meshes.bounds,
                        view_proj,
                        KEY_DIR.normalize(),
                        size,
                    )
                } else {
                    Vec::new()
                }
            }
            None => Vec::new(),
        };
        // The HUD: painted on the CPU into read-back pixels, on the GPU into
        // a texture (hud.rs).
        let hud_prepared = match (self.hud.as_mut(), hud) {
            (Some(h), Some(text)) => Some(h.prepare(device, queue, size, text)?),
            _ => None,
        };
        let hud_on_gpu = matches!(dest, Dest::Texture(_)) || hud_prepared.as_ref().is_some_and(|p| !p.on_cpu());
        if let (Some(h), Some(p), true) = (self.hud.as_mut(), hud_prepared.as_ref(), hud_on_gpu) {
            h.upload(device, queue, &mut encoder, p);
        }
        {
            let fresh = background.is_none();
            let mut pass = encoder
                .begin_render_pass(&wgpu::RenderPassDescriptor {
                    label: Some("scene"),
                    color_attachments: &[Some(self.target.color_attachment(fresh.then_some(CLEAR)))],
                    depth_stencil_attachment: Some(self.target.depth_attachment(fresh)),
                    timestamp_writes: None,
                    occlusion_query_set: None,
                    multiview_mask: None,
                })
                .forget_lifetime();
            bind(&mut pass, &self.pipelines.bind_group);
            if fresh {
                draw(&mut pass, &self.pipelines.lit, &|p| p != Pass::MeshCaster);
                draw(&mut pass, &self.pipelines.lit_two_sided, &|p| p == Pass::MeshCaster);
            } else {
                // What moves, then the fixed surfaces where moving shadows
                // may fall, shaded again against the full shadow map with
                // depth test `Equal`: only where they are still the nearest
                // surface, so what moves in front of them costs no shading.
                // Ties go as when drawn from scratch, where the fixed part
                // comes first and `Less` keeps the first surface drawn: a
                // moving surface never passes a tie with the copied depth,
                // and among fixed surfaces `Equal` keeps the last drawn, so
                // they are drawn in reverse order.
                draw(&mut pass, &self.pipelines.lit, &|p| !p.is_background() && p != Pass::MeshCaster);
                draw(&mut pass, &self.pipelines.lit_two_sided, &|p| p == Pass::MeshCaster);
                if !rects.is_empty() {
                    for r in &rects {
                        pass.set_scissor_rect(r[0], r[1], r[2], r[3]);
                        draw_in(
                            &mut pass,
                            Some(&self.pipelines.lit_reshade),
                            &view_meshes,
                            &|p| p.is_background(),
                            true,
                        );
                    }
                    pass.set_scissor_rect(0, 0, size[0], size[1]);
                }
            }
            if let (Some(instance), None) = (prepared.shell, self.target.shell_depth()) {
                // One convex mesh, back faces culled: a single blended layer.
                pass.set_pipeline(&self.pipelines.shell);
                draw_shell(&mut pass, instance);
            }
        }
        // The shader resolve: where something was drawn over a background
        // (over a copy of its resolved image), or everywhere.
        let resolve = match (self.resolver.as_ref(), self.target.resolve_source()) {
            (Some(resolver), Some(source)) => {
                let resolve_rects = match background.and_then(|b| b.resolved.as_ref()) {
                    Some(resolved) => {
                        self.target.copy_resolved_background(&mut encoder, resolved);
                        let view_proj = Mat4::from_cols_array_2d(&globals.view_proj);
                        let margin = resolver.margin();
                        background::drawn_rects(&self.list.items, &self.meshes.bounds, &rects, margin, view_proj, size)
                    }
                    _ => vec![[0, 0, size[0], size[1]]],
                };
                Some((resolver, source, resolve_rects))
            }
            _ => None,
        };
        if resolve.is_some() || (hud_on_gpu && hud_prepared.is_some()) {
            let mut pass = encoder
                .begin_render_pass(&wgpu::RenderPassDescriptor {
                    label: Some("resolve and hud"),
                    color_attachments: &[Some(self.target.overlay_attachment())],
                    depth_stencil_attachment: None,
                    timestamp_writes: None,
                    occlusion_query_set: None,
                    multiview_mask: None,
                })
                .forget_lifetime();
            if let Some((resolver, source, resolve_rects)) = &resolve {
                resolver.draw(&mut pass, source, resolve_rects, size);
            }
            // The envelope, single-sample over the resolved image: at 4×
            // MSAA, blending it into every sample of the ~third of a frame
            // it covers cost more than anything else drawn.
            debug_assert!(self.target.shell_depth().is_none() || resolve.is_some(), "ShellOver goes with a resolve");
            if let (Some(instance), Some(over), Some(depth)) =
                (prepared.shell, &self.pipelines.shell_over, self.target.shell_depth())
            {
                pass.set_pipeline(&over.pipeline);
                pass.set_bind_group(0, &self.pipelines.bind_group, &[]);
                pass.set_bind_group(1, depth, &[]);
                draw_shell(&mut pass, instance);
            }
            if let (Some(h), Some(p), true) = (self.hud.as_mut(), hud_prepared.as_ref(), hud_on_gpu) {
                h.paint(&mut pass, p);
            }
        }
        if let Some(textures) = built {
            self.backgrounds.insert(Background { key, textures });
        }
        if let (Some(f), true) = (self.fixed_shadow.as_mut(), redraw_fixed) {
            f.drawn_for = Some(prepared.casters);
        }
        match dest {
            Dest::Pixels(out) => {
                self.target.copy_out(&mut encoder);
                queue.submit([encoder.finish()]);
                self.target.read(device, out)?;
                if let (Some(h), Some(p), false) = (self.hud.as_mut(), hud_prepared.as_ref(), hud_on_gpu) {
                    h.paint_pixels(p, out)?;
                }
            }
            Dest::Texture(texture) => {
                self.target.copy_to(&mut encoder, texture);
                queue.submit([encoder.finish()]);
            }
        }
        if let (Some(h), Some(p)) = (self.hud.as_mut(), hud_prepared) {
            h.release(p)?;
        }
        match self.gpu.take_error() {
            Some(e) => Err(RenderError::Gpu(e)),
            None => Ok(()),
        }
    }
}
