//! The one render entry point: [`Renderer::render`] draws a scene into a
//! `wgpu::TextureView`. The headless snapshot, the viewer and the tests all call it.
//! A frame is planned (`crate::plan`), then drawn: shadow masks (`masks.rs`), then the
//! lit scene, through pipelines made once per feature set (`pipelines.rs`), with the
//! lights in buffers kept between frames (`lights.rs`) and targets resized as needed
//! (`targets.rs`).

use std::collections::HashMap;

use phong_scene::Scene;
use wgpu::util::DeviceExt;

use crate::camera::View;
use crate::context::GpuContext;
use crate::error::RenderError;
use crate::gpu_types::{
    DRAW_STRIDE, GpuDraw, GpuFrame, GpuShadowPass, GpuVertex, SHADOW_PASS_STRIDE,
    UniformLightCapacity, mat4, plane,
};
use crate::plan::{FramePlan, Specialization, plan_frame, plane_mask_side};
use crate::settings::{ColorOutput, PLANE_MASK_TEXELS, RenderSettings, ShadowMasks};
use crate::upload::{Detail, GpuScene, texture_bind_group_layout};

mod lights;
mod masks;
mod pipelines;
mod targets;
pub(crate) use targets::check_target_bytes;
pub use targets::{MAX_TARGET_BYTES, target_bytes};

use lights::{LightBindings, storage_entry, uniform_entry};
use masks::{LayerWork, MaskPipelines, encode_shadow_masks, held_shadows, plan_mask_layers};
use pipelines::{MeshPipelineKey, pipeline_keys};
pub use pipelines::{mesh_shader_source, shadow_shader_source};
use targets::Targets;

/// Format of the output the renderer draws into (what egui can show as a native texture).
pub const COLOR_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8Unorm;
/// Depth buffer format.
pub const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;
/// Shadow mask format: one light per channel.
const MASK_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8Unorm;

/// What a frame did.
#[derive(Clone, Debug, Default)]
pub struct FrameReport {
    /// Draw calls of scene geometry.
    pub draws: usize,
    /// Lights drawn with.
    pub lights: usize,
    /// Lights that cast shadows.
    pub shadow_lights: usize,
    /// Shadows drawn into their masks this frame; the others were kept from an earlier
    /// frame, where nothing that decides them changed.
    pub shadows_redrawn: usize,
    /// Texels a side of the plane-space shadow masks the frame read, `None` where they
    /// lay on the screen (for [`ShadowMasks::PlaneWhereKept`], what it chose).
    pub plane_mask_texels: Option<u32>,
    /// Light entries skipped for draws they cannot reach.
    pub culled_light_draws: usize,
    /// Pipeline features used.
    pub specialization: Option<Specialization>,
    /// Pipelines this frame had to make (the first frame of a scene makes them; later
    /// ones reuse them), and the time that took.
    pub pipelines_built: usize,
    /// See `pipelines_built`.
    pub pipeline_build_time: std::time::Duration,
    /// Whether the lights were read from uniform buffers (else storage buffers).
    pub uniform_lights: bool,
    /// Things the user should know (a light in the shadow plane, ...).
    pub warnings: Vec<String>,
}

/// Pipelines, layouts and per-frame buffers; create once per device and output format.
pub struct Renderer {
    /// The mesh shader, per set of light groups ([`mesh_shader_source`]), made on first
    /// use.
    mesh_modules: HashMap<u32, wgpu::ShaderModule>,
    /// What the uniform light buffers hold on this device.
    light_capacity: UniformLightCapacity,
    shadow_module: wgpu::ShaderModule,
    frame_layout: wgpu::BindGroupLayout,
    draw_layout: wgpu::BindGroupLayout,
    texture_layout: wgpu::BindGroupLayout,
    shadow_pass_layout: wgpu::BindGroupLayout,
    mesh_pipeline_layout: wgpu::PipelineLayout,
    shadow_pipeline_layout: wgpu::PipelineLayout,
    mesh_pipelines: HashMap<MeshPipelineKey, wgpu::RenderPipeline>,
    /// Whether the next frame drops the mesh pipelines it does not draw with
    /// ([`Renderer::drop_unused_pipelines_at_next_frame`]).
    prune_pipelines: bool,
    shadow_pipelines: HashMap<(u32, u32), wgpu::RenderPipeline>,
    /// Per mask channel, the pipeline that clears only that channel (made when first
    /// needed: a layer where some channels are kept and others redrawn).
    mask_clear_pipelines: [Option<wgpu::RenderPipeline>; 4],
    targets: Option<Targets>,
    /// Plane-space shadow masks ([`crate::ShadowMasks::Plane`]), kept apart from the
    /// targets so that a frame of another size (a preview) does not lose them.
    plane_masks: Option<targets::MaskSet>,
    /// Bilinear, for plane-space masks.
    mask_sampler: wgpu::Sampler,
    light_bindings: LightBindings,
    /// The FXAA pass, made when a frame first asks for it.
    fxaa: Option<crate::fxaa::Fxaa>,
}

impl Renderer {
    /// Compiles the shaders and creates the layouts.
    #[must_use]
    pub fn new(ctx: &GpuContext) -> Self {
        let device = &ctx.device;
        let capacity = UniformLightCapacity::for_limits(&device.limits());
        let shadow_module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("phong shadow.wgsl"),
            source: wgpu::ShaderSource::Wgsl(shadow_shader_source().into()),
        });
        let frame_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("phong frame"),
            entries: &[
                uniform_entry(0, false, size_of::<GpuFrame>() as u64),
                storage_entry(1),
                storage_entry(2),
                wgpu::BindGroupLayoutEntry {
                    binding: 3,
                    visibility: wgpu::ShaderStages::VERTEX_FRAGMENT,
                    ty: wgpu::BindingType::Texture {
                        sample_type: wgpu::TextureSampleType::Float { filterable: true },
                        view_dimension: wgpu::TextureViewDimension::D2Array,
                        multisampled: false,
                    },
                    count: None,
                },
                uniform_entry(4, false, capacity.light_bytes()),
                uniform_entry(5, false, capacity.entry_bytes()),
                wgpu::BindGroupLayoutEntry {
                    binding: 6,
                    visibility: wgpu::ShaderStages::VERTEX_FRAGMENT,
                    ty: wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Filtering),
                    count: None,
                },
            ],
        });
        let draw_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("phong draw"),
            entries: &[uniform_entry(0, true, size_of::<GpuDraw>() as u64)],
        });
        let shadow_pass_layout =
            device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
                label: Some("phong shadow pass"),
                entries: &[uniform_entry(0, true, size_of::<GpuShadowPass>() as u64)],
            });
        let texture_layout = texture_bind_group_layout(device);
        let mesh_pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("phong mesh"),
            bind_group_layouts: &[
                Some(&frame_layout),
                Some(&draw_layout),
                Some(&texture_layout),
            ],
            immediate_size: 0,
        });
        let shadow_pipeline_layout =
            device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                label: Some("phong shadow"),
                bind_group_layouts: &[Some(&shadow_pass_layout), Some(&draw_layout)],
                immediate_size: 0,
            });
        Self {
            mesh_modules: HashMap::new(),
            light_capacity: capacity,
            shadow_module,
            frame_layout,
            draw_layout,
            texture_layout,
            shadow_pass_layout,
            mesh_pipeline_layout,
            shadow_pipeline_layout,
            mesh_pipelines: HashMap::new(),
            prune_pipelines: false,
            shadow_pipelines: HashMap::new(),
            mask_clear_pipelines: [None, None, None, None],
            light_bindings: LightBindings::new(device, capacity),
            targets: None,
            plane_masks: None,
            mask_sampler: device.create_sampler(&wgpu::SamplerDescriptor {
                label: Some("phong shadow masks"),
                mag_filter: wgpu::FilterMode::Linear,
                min_filter: wgpu::FilterMode::Linear,
                ..wgpu::SamplerDescriptor::default()
            }),
            fxaa: None,
        }
    }

    /// The FXAA pass of this device (made on first use).
    pub fn fxaa(&mut self, ctx: &GpuContext) -> &crate::fxaa::Fxaa {
        self.fxaa.get_or_insert_with(|| crate::fxaa::Fxaa::new(ctx))
    }

    /// Uploads a scene for this renderer.
    pub fn upload(&self, ctx: &GpuContext, scene: &Scene) -> Result<GpuScene, RenderError> {
        GpuScene::new(ctx, &self.texture_layout, scene)
    }

    /// Renders `scene` (uploaded as `gpu`) seen through `view` into `target`, a
    /// `width` x `height` view of a [`COLOR_FORMAT`] texture.
    #[allow(clippy::too_many_arguments, clippy::too_many_lines)]
    pub fn render(
        &mut self,
        ctx: &GpuContext,
        scene: &Scene,
        gpu: &GpuScene,
        view: &View,
        settings: &RenderSettings,
        target: &wgpu::TextureView,
        width: u32,
        height: u32,
    ) -> Result<FrameReport, RenderError> {
        if width == 0
            || height == 0
            || width > ctx.max_texture_side
            || height > ctx.max_texture_side
        {
            return Err(RenderError::Size {
                width,
                height,
                max: ctx.max_texture_side,
            });
        }
        let mut plan = plan_frame(scene, &gpu.summary, view, settings)?;
        let max_plane_side = PLANE_MASK_TEXELS.min(ctx.max_texture_side);
        let plane_side = |plan: &FramePlan| {
            plan.mask_square.map_or(max_plane_side, |corners| {
                plane_mask_side(&corners, view, (width, height), max_plane_side)
            })
        };
        if settings.shadow_masks == ShadowMasks::PlaneWhereKept && !plan.shadows.is_empty() {
            let layers = (plan.shadows.len() as u32).div_ceil(4);
            let needed = plane_side(&plan);
            let kept = self.plane_masks.as_ref().is_some_and(|m| {
                m.covers(needed, layers) && held_shadows(m, scene, gpu, &plan, false).all
            });
            if !kept {
                let screen = RenderSettings {
                    shadow_masks: ShadowMasks::Screen,
                    ..*settings
                };
                plan = plan_frame(scene, &gpu.summary, view, &screen)?;
            }
        }
        let samples = settings.antialiasing.samples(ctx);
        let mask_layers = (plan.shadows.len() as u32).div_ceil(4);
        let plane_masks = plan.mask_uv.is_some();
        // Plane-space masks are always of the full geometry, so that previews may reuse
        // those of a full-quality frame.
        let shadow_preview = settings.preview_geometry && !plane_masks;
        let screen_mask_layers = if plane_masks { 0 } else { mask_layers };
        check_target_bytes(width, height, samples, screen_mask_layers)?;
        self.ensure_targets(ctx, width, height, samples, screen_mask_layers);
        if plane_masks {
            let hold_some = self
                .plane_masks
                .as_ref()
                .is_some_and(|m| held_shadows(m, scene, gpu, &plan, false).any);
            self.ensure_plane_masks(ctx, plane_side(&plan), mask_layers, hold_some);
        }
        let spec = if settings.specialize {
            plan.specialization
        } else {
            plan.specialization.generic()
        };

        let device = &ctx.device;
        let frame = GpuFrame {
            clip_from_world: mat4(view.clip_from_world()),
            eye_position: view.eye.extend(1.0).to_array(),
            view_direction: view.towards_viewer().extend(0.0).to_array(),
            global_ambient: settings.light_model.ambient.to_array(),
            ground_plane: plane(plan.plane),
            light_count: plan.lights.len() as u32,
            shadow_count: plan.shadows.len() as u32,
            plane_tolerance: plan.plane_tolerance,
            plane_masks: u32::from(plan.mask_uv.is_some()),
            mask_uv: plan.mask_uv.unwrap_or_default().map(|row| row.to_array()),
        };
        let frame_buffer = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("phong frame"),
            contents: bytemuck::bytes_of(&frame),
            usage: wgpu::BufferUsages::UNIFORM,
        });
        let uniform_lights =
            self.light_bindings
                .write(device, &ctx.queue, &plan, settings.light_buffers);
        let draw_bytes = draw_uniform_bytes(&plan);
        let max_buffer = device.limits().max_buffer_size;
        if draw_bytes.len() as u64 > max_buffer {
            return Err(RenderError::Scene(format!(
                "its {} draws need a {} byte draw buffer, over this device's limit of {max_buffer} \
                 bytes (fewer instances or primitives)",
                plan.draws.len(),
                draw_bytes.len()
            )));
        }
        let draw_buffer = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("phong draws"),
            contents: &draw_bytes,
            usage: wgpu::BufferUsages::UNIFORM,
        });
        let mut shadow_bytes = vec![0u8; (plan.shadows.len().max(1)) * SHADOW_PASS_STRIDE as usize];
        for (k, s) in plan.shadows.iter().enumerate() {
            let at = k * SHADOW_PASS_STRIDE as usize;
            shadow_bytes[at..at + size_of::<GpuShadowPass>()]
                .copy_from_slice(bytemuck::bytes_of(&s.uniform));
        }
        let shadow_buffer = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("phong shadow passes"),
            contents: &shadow_bytes,
            usage: wgpu::BufferUsages::UNIFORM,
        });
        let ground_buffer = plan.ground.as_ref().map(|g| {
            let vertices: Vec<GpuVertex> = g
                .corners
                .iter()
                .map(|c| GpuVertex {
                    position: c.to_array(),
                    normal: g.normal.to_array(),
                    uv0: [0.0; 2],
                    uv1: [0.0; 2],
                    color: [1.0; 4],
                    tangent: [1.0, 0.0, 0.0, 1.0],
                })
                .collect();
            device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("phong ground"),
                contents: bytemuck::cast_slice(&vertices),
                usage: wgpu::BufferUsages::VERTEX,
            })
        });
        let ground_indices = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("phong ground indices"),
            contents: bytemuck::cast_slice(&[0u32, 1, 2, 0, 2, 3]),
            usage: wgpu::BufferUsages::INDEX,
        });

        // Pipelines first (they borrow self mutably).
        let (draw_keys, ground_key) = pipeline_keys(&plan, spec, settings, uniform_lights, samples);
        // Only the mask channels in use (pipeline creation is costly on CPU drivers).
        let channels = plan.shadows.len().min(4) as u32;
        let all_keys: Vec<MeshPipelineKey> = draw_keys.iter().copied().chain(ground_key).collect();
        let building = std::time::Instant::now();
        let pipelines_built = self.prepare_pipelines(ctx, &all_keys, channels);
        let pipeline_build_time = building.elapsed();
        let draw_pipelines: Vec<wgpu::RenderPipeline> = draw_keys
            .iter()
            .map(|&key| self.mesh_pipeline(ctx, key))
            .collect();
        let ground_pipeline = ground_key.map(|key| self.mesh_pipeline(ctx, key));
        let shadow_pipelines: Vec<wgpu::RenderPipeline> = (0..channels)
            .map(|channel| self.shadow_pipeline(ctx, channel))
            .collect();
        let layer_work = match (plane_masks, &mut self.plane_masks, &mut self.targets) {
            (true, Some(masks), _) | (false, _, Some(Targets { masks, .. })) => {
                plan_mask_layers(masks, scene, gpu, &plan, shadow_preview)
            }
            _ => return Err(RenderError::Gpu("shadow masks were not created".to_owned())),
        };
        let shadows_redrawn = plan
            .shadows
            .iter()
            .filter(|s| match layer_work.get((s.slot / 4) as usize) {
                Some(LayerWork::Redraw) => true,
                Some(LayerWork::Channels(channels)) => channels.contains(&(s.slot % 4)),
                _ => false,
            })
            .count();
        let mut clear_pipelines: Vec<wgpu::RenderPipeline> = Vec::new();
        if layer_work
            .iter()
            .any(|w| matches!(w, LayerWork::Channels(_)))
        {
            clear_pipelines = (0..4)
                .map(|channel| self.mask_clear_pipeline(ctx, channel))
                .collect();
        }
        let targets = self
            .targets
            .as_ref()
            .ok_or_else(|| RenderError::Gpu("render targets were not created".to_owned()))?;
        let masks = match &self.plane_masks {
            Some(plane) if plane_masks => plane,
            _ => &targets.masks,
        };

        let frame_group = self.frame_bind_group(device, &frame_buffer, &masks.array);
        let draw_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("phong draw"),
            layout: &self.draw_layout,
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: wgpu::BindingResource::Buffer(wgpu::BufferBinding {
                    buffer: &draw_buffer,
                    offset: 0,
                    size: wgpu::BufferSize::new(size_of::<GpuDraw>() as u64),
                }),
            }],
        });
        let shadow_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("phong shadow pass"),
            layout: &self.shadow_pass_layout,
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: wgpu::BindingResource::Buffer(wgpu::BufferBinding {
                    buffer: &shadow_buffer,
                    offset: 0,
                    size: wgpu::BufferSize::new(size_of::<GpuShadowPass>() as u64),
                }),
            }],
        });

        let lit_detail = if settings.preview_geometry {
            Detail::PreviewLit
        } else {
            Detail::Full
        };
        let shadow_detail = if shadow_preview {
            Detail::PreviewShadow
        } else {
            Detail::Full
        };
        let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("phong frame"),
        });
        let drawing = Drawing {
            scene,
            gpu,
            plan: &plan,
            draw_group: &draw_group,
        };
        encode_shadow_masks(
            &mut encoder,
            &drawing,
            masks,
            &layer_work,
            &MaskPipelines {
                shadow: &shadow_pipelines,
                clear: &clear_pipelines,
                group: &shadow_group,
            },
            shadow_detail,
        );
        encode_scene(
            &mut encoder,
            &drawing,
            &ScenePass {
                targets,
                target,
                settings,
                frame_group: &frame_group,
                draw_pipelines: &draw_pipelines,
                ground: ground_pipeline.as_ref().zip(ground_buffer.as_ref()),
                ground_indices: &ground_indices,
            },
            lit_detail,
        );
        ctx.queue.submit([encoder.finish()]);
        Ok(FrameReport {
            draws: plan.draws.len(),
            lights: plan.lights.len(),
            shadow_lights: plan.shadows.len(),
            shadows_redrawn,
            plane_mask_texels: plane_masks
                .then(|| self.plane_masks.as_ref().map(|m| m.width))
                .flatten(),
            culled_light_draws: plan.culled_light_draws,
            specialization: Some(spec),
            pipelines_built,
            pipeline_build_time,
            uniform_lights,
            warnings: plan.warnings,
        })
    }
}

/// What both passes of a frame draw from.
struct Drawing<'a> {
    pub(super) scene: &'a Scene,
    pub(super) gpu: &'a GpuScene,
    pub(super) plan: &'a FramePlan,
    /// The draws' uniforms, at [`DRAW_STRIDE`] apart.
    pub(super) draw_group: &'a wgpu::BindGroup,
}

/// The lit scene's pass: its targets and what it draws with.
struct ScenePass<'a> {
    targets: &'a Targets,
    /// The output (the resolve target with multisampling).
    target: &'a wgpu::TextureView,
    settings: &'a RenderSettings,
    frame_group: &'a wgpu::BindGroup,
    /// Per draw of the plan, its pipeline.
    draw_pipelines: &'a [wgpu::RenderPipeline],
    /// The ground's pipeline and vertices, when it is drawn.
    ground: Option<(&'a wgpu::RenderPipeline, &'a wgpu::Buffer)>,
    ground_indices: &'a wgpu::Buffer,
}

/// The lit scene: opaque draws, the ground, then blended draws.
fn encode_scene(
    encoder: &mut wgpu::CommandEncoder,
    d: &Drawing<'_>,
    p: &ScenePass<'_>,
    detail: Detail,
) {
    let bg = p.settings.background;
    let bg = if p.settings.color == ColorOutput::Srgb {
        glam::Vec3::from_array(
            bg.truncate()
                .to_array()
                .map(|c| srgb_encode(f64::from(c.clamp(0.0, 1.0))) as f32),
        )
        .extend(bg.w)
    } else {
        bg
    };
    let (view, resolve) = match &p.targets.color_msaa {
        Some(msaa) => (msaa, Some(p.target)),
        None => (p.target, None),
    };
    let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
        label: Some("phong scene"),
        color_attachments: &[Some(wgpu::RenderPassColorAttachment {
            view,
            depth_slice: None,
            resolve_target: resolve,
            ops: wgpu::Operations {
                load: wgpu::LoadOp::Clear(wgpu::Color {
                    r: f64::from(bg.x),
                    g: f64::from(bg.y),
                    b: f64::from(bg.z),
                    a: f64::from(bg.w),
                }),
                store: if resolve.is_some() {
                    wgpu::StoreOp::Discard
                } else {
                    wgpu::StoreOp::Store
                },
            },
        })],
        depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
            view: &p.targets.depth,
            depth_ops: Some(wgpu::Operations {
                load: wgpu::LoadOp::Clear(1.0),
                store: wgpu::StoreOp::Discard,
            }),
            stencil_ops: None,
        }),
        timestamp_writes: None,
        occlusion_query_set: None,
        multiview_mask: None,
    });
    pass.set_bind_group(0, p.frame_group, &[]);
    let draws = &d.plan.draws;
    let ground_index = draws.len();
    let first_blended = draws.iter().position(|d| d.blended).unwrap_or(draws.len());
    let color_mode = usize::from(p.settings.color == ColorOutput::LegacyGl);
    let draw_one = |pass: &mut wgpu::RenderPass<'_>, k: usize| {
        let draw = &draws[k];
        let Some((primitive, vertices)) = primitive_of(d.scene, d.gpu, draw) else {
            return;
        };
        pass.set_pipeline(&p.draw_pipelines[k]);
        pass.set_bind_group(1, d.draw_group, &[(k as u64 * DRAW_STRIDE) as u32]);
        let textures = draw
            .material
            .and_then(|m| d.gpu.material_bind_groups.get(m))
            .map_or(&d.gpu.default_bind_group, |g| &g[color_mode]);
        pass.set_bind_group(2, textures, &[]);
        let (indices, index_count) = primitive.indices_for(detail);
        pass.set_vertex_buffer(0, vertices.slice(..));
        pass.set_index_buffer(indices.slice(..), wgpu::IndexFormat::Uint32);
        pass.draw_indexed(0..index_count, 0, 0..1);
    };
    for k in 0..first_blended {
        draw_one(&mut pass, k);
    }
    if let Some((pipeline, buffer)) = p.ground {
        pass.set_pipeline(pipeline);
        pass.set_bind_group(
            1,
            d.draw_group,
            &[(ground_index as u64 * DRAW_STRIDE) as u32],
        );
        pass.set_bind_group(2, &d.gpu.default_bind_group, &[]);
        pass.set_vertex_buffer(0, buffer.slice(..));
        pass.set_index_buffer(p.ground_indices.slice(..), wgpu::IndexFormat::Uint32);
        pass.draw_indexed(0..6, 0, 0..1);
    }
    for k in first_blended..draws.len() {
        draw_one(&mut pass, k);
    }
}

/// A draw's primitive buffers and the vertex buffer it draws (a deformed instance's own).
pub(super) fn primitive_of<'a>(
    scene: &Scene,
    gpu: &'a GpuScene,
    d: &crate::plan::DrawPlan,
) -> Option<(&'a crate::upload::GpuPrimitive, &'a wgpu::Buffer)> {
    let mesh = scene.instances.get(d.instance)?.mesh;
    let primitive = gpu.meshes.get(mesh)?.get(d.primitive)?;
    Some((primitive, gpu.vertices_of(d.instance, mesh, d.primitive)?))
}

/// The draws' uniforms (and the ground's, last) at [`DRAW_STRIDE`] apart.
fn draw_uniform_bytes(plan: &FramePlan) -> Vec<u8> {
    let count = plan.draws.len() + 1;
    let mut bytes = vec![0u8; count * DRAW_STRIDE as usize];
    let uniforms = plan
        .draws
        .iter()
        .map(|d| d.uniform)
        .chain(plan.ground.map(|g| g.uniform));
    for (k, u) in uniforms.enumerate() {
        let at = k * DRAW_STRIDE as usize;
        bytes[at..at + size_of::<GpuDraw>()].copy_from_slice(bytemuck::bytes_of(&u));
    }
    bytes
}

/// The sRGB transfer function (IEC 61966-2-1), as the shader applies it.
#[must_use]
pub fn srgb_encode(linear: f64) -> f64 {
    if linear <= 0.003_130_8 {
        linear * 12.92
    } else {
        1.055 * linear.powf(1.0 / 2.4) - 0.055
    }
}

/// The 8-bit sRGB value (unrounded, in [0, 255]) a linear colour should show as: clamped
/// to [0, 1], then encoded. What the analytic tests and the report compare pixels with.
#[must_use]
pub fn expected_srgb8(linear: glam::DVec3) -> [f64; 3] {
    linear
        .clamp(glam::DVec3::ZERO, glam::DVec3::ONE)
        .to_array()
        .map(|x| 255.0 * srgb_encode(x))
}
