//! The one render entry point: [`Renderer::render`] draws a scene into a
//! `wgpu::TextureView`. The headless snapshot, the viewer and the tests all call it.

use std::collections::HashMap;

use phong_scene::Scene;
use wgpu::util::DeviceExt;

use crate::camera::View;
use crate::context::GpuContext;
use crate::error::RenderError;
use crate::gpu_types::{
    DRAW_ON_SHADOW_PLANE, DRAW_STRIDE, GpuDraw, GpuFrame, GpuLight, GpuShadowPass, GpuVertex,
    SHADOW_PASS_STRIDE, UniformLightCapacity, mat4, plane,
};
use crate::plan::{FramePlan, Specialization, plan_frame};
use crate::settings::{ColorOutput, LightBuffers, RenderSettings};
use crate::upload::{Detail, GpuScene, texture_bind_group_layout};

/// Format of the output the renderer draws into (what egui can show as a native texture).
pub const COLOR_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8Unorm;
/// Depth buffer format.
pub const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;
/// Shadow mask format: one light per channel.
const MASK_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8Unorm;

/// WGSL of the lit geometry: the uniform light buffers' sizes, lighting.wgsl, mesh.wgsl.
#[must_use]
pub fn mesh_shader_source(capacity: UniformLightCapacity) -> String {
    format!(
        "const UNIFORM_LIGHT_CAPACITY: u32 = {}u;\n\
         const UNIFORM_LIGHT_INDEX_CAPACITY: u32 = {}u;\n{}\n{}",
        capacity.lights,
        capacity.entries,
        include_str!("shaders/lighting.wgsl"),
        include_str!("shaders/mesh.wgsl")
    )
}

/// WGSL of the shadow mask pass.
#[must_use]
pub fn shadow_shader_source() -> &'static str {
    include_str!("shaders/shadow.wgsl")
}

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
    /// Light entries skipped for draws they cannot reach.
    pub culled_light_draws: usize,
    /// Pipeline features used.
    pub specialization: Option<Specialization>,
    /// Whether the lights were read from uniform buffers (else storage buffers).
    pub uniform_lights: bool,
    /// Things the user should know (a light in the shadow plane, ...).
    pub warnings: Vec<String>,
}

#[derive(Clone, Copy, PartialEq, Eq, Hash)]
struct MeshPipelineKey {
    spec: Specialization,
    uniform_lights: bool,
    is_ground: bool,
    blended: bool,
    alpha_mask: bool,
    cull_back: bool,
    clockwise: bool,
    samples: u32,
}

struct Targets {
    width: u32,
    height: u32,
    samples: u32,
    mask_layers: u32,
    color_msaa: Option<wgpu::TextureView>,
    depth: wgpu::TextureView,
    mask_layer_views: Vec<wgpu::TextureView>,
    mask_array: wgpu::TextureView,
    /// What each mask channel holds: the [`mask_key`] of the shadow drawn into it
    /// (`None`: nothing known). A channel whose key matches this frame's is kept.
    mask_contents: Vec<[Option<u64>; 4]>,
}

/// Pipelines, layouts and per-frame buffers; create once per device and output format.
pub struct Renderer {
    mesh_module: wgpu::ShaderModule,
    shadow_module: wgpu::ShaderModule,
    frame_layout: wgpu::BindGroupLayout,
    draw_layout: wgpu::BindGroupLayout,
    texture_layout: wgpu::BindGroupLayout,
    shadow_pass_layout: wgpu::BindGroupLayout,
    mesh_pipeline_layout: wgpu::PipelineLayout,
    shadow_pipeline_layout: wgpu::PipelineLayout,
    mesh_pipelines: HashMap<MeshPipelineKey, wgpu::RenderPipeline>,
    shadow_pipelines: HashMap<(u32, u32), wgpu::RenderPipeline>,
    /// Per mask channel, the pipeline that clears only that channel (made when first
    /// needed: a layer where some channels are kept and others redrawn).
    mask_clear_pipelines: [Option<wgpu::RenderPipeline>; 4],
    targets: Option<Targets>,
    light_bindings: LightBindings,
}

/// The lights and light lists of the frame being drawn, in buffers kept from frame to
/// frame: the uniform pair at the capacity's size (created once), the storage pair grown
/// when a frame needs more. Each frame writes only its own bytes into the pair it uses;
/// the other pair keeps what it holds, bound but never read (the pipelines'
/// `UNIFORM_LIGHTS` picks the pair), as do the entries past a frame's own in either.
struct LightBindings {
    capacity: UniformLightCapacity,
    storage_lights: wgpu::Buffer,
    storage_indices: wgpu::Buffer,
    uniform_lights: wgpu::Buffer,
    uniform_indices: wgpu::Buffer,
}

impl LightBindings {
    fn new(device: &wgpu::Device, capacity: UniformLightCapacity) -> Self {
        let zeros = |label, size, usage| {
            device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size,
                usage: usage | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            })
        };
        let storage = wgpu::BufferUsages::STORAGE;
        let uniform = wgpu::BufferUsages::UNIFORM;
        Self {
            capacity,
            storage_lights: zeros("phong lights", size_of::<GpuLight>() as u64, storage),
            storage_indices: zeros("phong light lists", 16, storage),
            uniform_lights: zeros("phong uniform lights", capacity.light_bytes(), uniform),
            uniform_indices: zeros("phong uniform light lists", capacity.entry_bytes(), uniform),
        }
    }

    /// Writes the plan's lights and lists into the uniform pair when `wanted` allows it
    /// and they fit, else into the storage pair; returns whether the uniform pair holds
    /// them.
    fn write(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        plan: &FramePlan,
        wanted: LightBuffers,
    ) -> bool {
        let uniform = wanted == LightBuffers::Auto
            && plan.lights.len() <= self.capacity.lights
            && plan.light_indices.len() <= self.capacity.entries;
        let lights: &[u8] = bytemuck::cast_slice(&plan.lights);
        let indices: &[u8] = bytemuck::cast_slice(&plan.light_indices);
        let (light_buffer, index_buffer) = if uniform {
            (&mut self.uniform_lights, &mut self.uniform_indices)
        } else {
            grow_storage(
                device,
                &mut self.storage_lights,
                lights.len(),
                "phong lights",
            );
            grow_storage(
                device,
                &mut self.storage_indices,
                indices.len(),
                "phong light lists",
            );
            (&mut self.storage_lights, &mut self.storage_indices)
        };
        for (buffer, bytes) in [(light_buffer, lights), (index_buffer, indices)] {
            if !bytes.is_empty() {
                queue.write_buffer(buffer, 0, bytes);
            }
        }
        uniform
    }
}

/// Replaces a storage `buffer` smaller than `len` bytes by one of the next power of two.
fn grow_storage(device: &wgpu::Device, buffer: &mut wgpu::Buffer, len: usize, label: &str) {
    if buffer.size() < len as u64 {
        *buffer = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some(label),
            size: (len as u64).next_power_of_two(),
            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
    }
}

fn uniform_entry(binding: u32, dynamic: bool, size: u64) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::VERTEX_FRAGMENT,
        ty: wgpu::BindingType::Buffer {
            ty: wgpu::BufferBindingType::Uniform,
            has_dynamic_offset: dynamic,
            min_binding_size: wgpu::BufferSize::new(size),
        },
        count: None,
    }
}

fn storage_entry(binding: u32) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::VERTEX_FRAGMENT,
        ty: wgpu::BindingType::Buffer {
            ty: wgpu::BufferBindingType::Storage { read_only: true },
            has_dynamic_offset: false,
            min_binding_size: None,
        },
        count: None,
    }
}

const VERTEX_ATTRIBUTES: [wgpu::VertexAttribute; 5] = wgpu::vertex_attr_array![
    0 => Float32x3, 1 => Float32x3, 2 => Float32x2, 3 => Float32x2, 4 => Float32x4
];

impl Renderer {
    /// Compiles the shaders and creates the layouts.
    #[must_use]
    pub fn new(ctx: &GpuContext) -> Self {
        let device = &ctx.device;
        let capacity = UniformLightCapacity::for_limits(&device.limits());
        let mesh_module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("phong mesh.wgsl"),
            source: wgpu::ShaderSource::Wgsl(mesh_shader_source(capacity).into()),
        });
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
                        sample_type: wgpu::TextureSampleType::Float { filterable: false },
                        view_dimension: wgpu::TextureViewDimension::D2Array,
                        multisampled: false,
                    },
                    count: None,
                },
                uniform_entry(4, false, capacity.light_bytes()),
                uniform_entry(5, false, capacity.entry_bytes()),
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
            mesh_module,
            shadow_module,
            frame_layout,
            draw_layout,
            texture_layout,
            shadow_pass_layout,
            mesh_pipeline_layout,
            shadow_pipeline_layout,
            mesh_pipelines: HashMap::new(),
            shadow_pipelines: HashMap::new(),
            mask_clear_pipelines: [None, None, None, None],
            light_bindings: LightBindings::new(device, capacity),
            targets: None,
        }
    }

    /// Uploads a scene for this renderer.
    pub fn upload(&self, ctx: &GpuContext, scene: &Scene) -> Result<GpuScene, RenderError> {
        GpuScene::new(ctx, &self.texture_layout, scene)
    }

    /// Creates the pipelines of `keys` and shadow `channels` that do not exist yet, on
    /// up to four threads (each costs tens of milliseconds on CPU drivers, where shader
    /// code generation happens at pipeline creation).
    fn prepare_pipelines(&mut self, ctx: &GpuContext, keys: &[MeshPipelineKey], channels: u32) {
        let mut missing: Vec<MeshPipelineKey> = keys
            .iter()
            .filter(|k| !self.mesh_pipelines.contains_key(k))
            .copied()
            .collect();
        let mut seen = std::collections::HashSet::new();
        missing.retain(|k| seen.insert(*k));
        let missing_channels: Vec<u32> = (0..channels)
            .filter(|c| !self.shadow_pipelines.contains_key(&(*c, 1)))
            .collect();
        let this = &*self;
        let (meshes, shadows) = std::thread::scope(|scope| {
            let meshes: Vec<_> = missing
                .iter()
                .map(|&key| scope.spawn(move || (key, this.build_mesh_pipeline(ctx, key))))
                .collect();
            let shadows: Vec<_> = missing_channels
                .iter()
                .map(|&c| scope.spawn(move || (c, this.build_shadow_pipeline(ctx, c))))
                .collect();
            (
                meshes
                    .into_iter()
                    .filter_map(|h| h.join().ok())
                    .collect::<Vec<_>>(),
                shadows
                    .into_iter()
                    .filter_map(|h| h.join().ok())
                    .collect::<Vec<_>>(),
            )
        });
        for (key, pipeline) in meshes {
            self.mesh_pipelines.insert(key, pipeline);
        }
        for (channel, pipeline) in shadows {
            self.shadow_pipelines.insert((channel, 1), pipeline);
        }
    }

    fn mesh_pipeline(&mut self, ctx: &GpuContext, key: MeshPipelineKey) -> wgpu::RenderPipeline {
        if let Some(p) = self.mesh_pipelines.get(&key) {
            return p.clone();
        }
        let pipeline = self.build_mesh_pipeline(ctx, key);
        self.mesh_pipelines.insert(key, pipeline.clone());
        pipeline
    }

    fn build_mesh_pipeline(&self, ctx: &GpuContext, key: MeshPipelineKey) -> wgpu::RenderPipeline {
        let mut constants = key.spec.constants(key.is_ground, key.alpha_mask);
        constants.push(("UNIFORM_LIGHTS", f64::from(u8::from(key.uniform_lights))));
        let options = wgpu::PipelineCompilationOptions {
            constants: &constants,
            zero_initialize_workgroup_memory: false,
        };
        let blend = key.blended.then_some(wgpu::BlendState::ALPHA_BLENDING);
        ctx.device
            .create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some("phong mesh"),
                layout: Some(&self.mesh_pipeline_layout),
                vertex: wgpu::VertexState {
                    module: &self.mesh_module,
                    entry_point: Some("vs_main"),
                    compilation_options: options.clone(),
                    buffers: &[Some(wgpu::VertexBufferLayout {
                        array_stride: size_of::<GpuVertex>() as u64,
                        step_mode: wgpu::VertexStepMode::Vertex,
                        attributes: &VERTEX_ATTRIBUTES,
                    })],
                },
                primitive: wgpu::PrimitiveState {
                    topology: wgpu::PrimitiveTopology::TriangleList,
                    front_face: if key.clockwise {
                        wgpu::FrontFace::Cw
                    } else {
                        wgpu::FrontFace::Ccw
                    },
                    cull_mode: key.cull_back.then_some(wgpu::Face::Back),
                    ..wgpu::PrimitiveState::default()
                },
                depth_stencil: Some(wgpu::DepthStencilState {
                    format: DEPTH_FORMAT,
                    depth_write_enabled: Some(!key.blended),
                    depth_compare: Some(wgpu::CompareFunction::Less),
                    stencil: wgpu::StencilState::default(),
                    bias: if key.is_ground {
                        GROUND_DEPTH_BIAS
                    } else {
                        wgpu::DepthBiasState::default()
                    },
                }),
                multisample: wgpu::MultisampleState {
                    count: key.samples,
                    ..wgpu::MultisampleState::default()
                },
                fragment: Some(wgpu::FragmentState {
                    module: &self.mesh_module,
                    entry_point: Some("fs_main"),
                    compilation_options: options,
                    targets: &[Some(wgpu::ColorTargetState {
                        format: COLOR_FORMAT,
                        blend,
                        write_mask: wgpu::ColorWrites::ALL,
                    })],
                }),
                multiview_mask: None,
                cache: None,
            })
    }

    fn shadow_pipeline(&mut self, ctx: &GpuContext, channel: u32) -> wgpu::RenderPipeline {
        if let Some(p) = self.shadow_pipelines.get(&(channel, 1)) {
            return p.clone();
        }
        let pipeline = self.build_shadow_pipeline(ctx, channel);
        self.shadow_pipelines.insert((channel, 1), pipeline.clone());
        pipeline
    }

    fn build_shadow_pipeline(&self, ctx: &GpuContext, channel: u32) -> wgpu::RenderPipeline {
        self.mask_channel_pipeline(
            ctx,
            "phong shadow mask",
            &self.shadow_pipeline_layout,
            (
                "vs_shadow",
                &[Some(wgpu::VertexBufferLayout {
                    array_stride: size_of::<GpuVertex>() as u64,
                    step_mode: wgpu::VertexStepMode::Vertex,
                    attributes: &VERTEX_ATTRIBUTES[..1],
                })],
            ),
            "fs_shadow",
            channel,
        )
    }

    /// A pipeline of `shadow.wgsl` that writes only mask channel `channel`, with both
    /// windings drawn (a projected triangle may face either way) and no depth. Masks are
    /// single-sampled: at 4x, projected geometry's overdraw cost more than the rest of a
    /// 1080p frame on lavapipe, for antialiased shadow edges only.
    fn mask_channel_pipeline(
        &self,
        ctx: &GpuContext,
        label: &str,
        layout: &wgpu::PipelineLayout,
        (vertex_entry, buffers): (&str, &[Option<wgpu::VertexBufferLayout<'_>>]),
        fragment_entry: &str,
        channel: u32,
    ) -> wgpu::RenderPipeline {
        ctx.device
            .create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some(label),
                layout: Some(layout),
                vertex: wgpu::VertexState {
                    module: &self.shadow_module,
                    entry_point: Some(vertex_entry),
                    compilation_options: wgpu::PipelineCompilationOptions::default(),
                    buffers,
                },
                primitive: wgpu::PrimitiveState::default(),
                depth_stencil: None,
                multisample: wgpu::MultisampleState::default(),
                fragment: Some(wgpu::FragmentState {
                    module: &self.shadow_module,
                    entry_point: Some(fragment_entry),
                    compilation_options: wgpu::PipelineCompilationOptions::default(),
                    targets: &[Some(wgpu::ColorTargetState {
                        format: MASK_FORMAT,
                        blend: None,
                        write_mask: channel_writes(channel),
                    })],
                }),
                multiview_mask: None,
                cache: None,
            })
    }

    /// Forgets the shadow masks kept from earlier frames: the next frame draws every
    /// shadow (benchmarks call this to time whole frames of an unchanged scene).
    pub fn forget_shadow_masks(&mut self) {
        if let Some(targets) = &mut self.targets {
            targets.mask_contents.fill([None; 4]);
        }
    }

    /// Decides, per mask layer, what this frame must draw into it, and records the
    /// channels' new contents (the frame draws what this returns).
    fn plan_mask_layers(
        &mut self,
        scene: &Scene,
        gpu: &GpuScene,
        plan: &FramePlan,
        preview: bool,
    ) -> Vec<LayerWork> {
        let Some(targets) = self.targets.as_mut() else {
            return Vec::new();
        };
        let casters = caster_hash(scene, gpu, plan, preview);
        let mut wanted = vec![[None; 4]; targets.mask_contents.len()];
        for shadow in &plan.shadows {
            if let Some(layer) = wanted.get_mut((shadow.slot / 4) as usize) {
                layer[(shadow.slot % 4) as usize] = Some(mask_key(casters, shadow));
            }
        }
        wanted
            .into_iter()
            .zip(&mut targets.mask_contents)
            .map(|(want, held)| {
                // Channels no shadow uses this frame are never read: they may keep
                // anything.
                let stale: Vec<u32> = (0..4u32)
                    .filter(|&c| want[c as usize].is_some() && want[c as usize] != held[c as usize])
                    .collect();
                let used = want.iter().filter(|w| w.is_some()).count();
                if stale.is_empty() {
                    LayerWork::Keep
                } else if stale.len() == used {
                    *held = want;
                    LayerWork::Redraw
                } else {
                    for &c in &stale {
                        held[c as usize] = want[c as usize];
                    }
                    LayerWork::Channels(stale)
                }
            })
            .collect()
    }

    /// The pipeline that sets one mask channel to 0 over the whole target.
    fn mask_clear_pipeline(&mut self, ctx: &GpuContext, channel: u32) -> wgpu::RenderPipeline {
        if let Some(p) = &self.mask_clear_pipelines[channel as usize] {
            return p.clone();
        }
        let layout = ctx
            .device
            .create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                label: Some("phong shadow mask channel clear"),
                bind_group_layouts: &[],
                immediate_size: 0,
            });
        let pipeline = self.mask_channel_pipeline(
            ctx,
            "phong shadow mask channel clear",
            &layout,
            ("vs_whole_target", &[]),
            "fs_clear",
            channel,
        );
        self.mask_clear_pipelines[channel as usize] = Some(pipeline.clone());
        pipeline
    }

    fn ensure_targets(
        &mut self,
        ctx: &GpuContext,
        width: u32,
        height: u32,
        samples: u32,
        mask_layers: u32,
    ) {
        if let Some(t) = &self.targets
            && t.width == width
            && t.height == height
            && t.samples == samples
            && t.mask_layers == mask_layers
        {
            return;
        }
        let device = &ctx.device;
        let size = wgpu::Extent3d {
            width,
            height,
            depth_or_array_layers: 1,
        };
        let texture = |label, format, samples, layers, usage| {
            device.create_texture(&wgpu::TextureDescriptor {
                label: Some(label),
                size: wgpu::Extent3d {
                    depth_or_array_layers: layers,
                    ..size
                },
                mip_level_count: 1,
                sample_count: samples,
                dimension: wgpu::TextureDimension::D2,
                format,
                usage,
                view_formats: &[],
            })
        };
        let attachment = wgpu::TextureUsages::RENDER_ATTACHMENT;
        let color_msaa = (samples > 1).then(|| {
            texture("phong colour (MSAA)", COLOR_FORMAT, samples, 1, attachment)
                .create_view(&wgpu::TextureViewDescriptor::default())
        });
        let depth = texture("phong depth", DEPTH_FORMAT, samples, 1, attachment)
            .create_view(&wgpu::TextureViewDescriptor::default());
        // Without shadows a 1x1 texture stands in: bound, never read.
        let masks = if mask_layers == 0 {
            device.create_texture(&wgpu::TextureDescriptor {
                label: Some("phong shadow masks (none)"),
                size: wgpu::Extent3d {
                    width: 1,
                    height: 1,
                    depth_or_array_layers: 1,
                },
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format: MASK_FORMAT,
                usage: wgpu::TextureUsages::TEXTURE_BINDING,
                view_formats: &[],
            })
        } else {
            texture(
                "phong shadow masks",
                MASK_FORMAT,
                1,
                mask_layers,
                attachment | wgpu::TextureUsages::TEXTURE_BINDING,
            )
        };
        let mask_layer_views = (0..mask_layers)
            .map(|layer| {
                masks.create_view(&wgpu::TextureViewDescriptor {
                    dimension: Some(wgpu::TextureViewDimension::D2),
                    base_array_layer: layer,
                    array_layer_count: Some(1),
                    ..wgpu::TextureViewDescriptor::default()
                })
            })
            .collect();
        let mask_array = masks.create_view(&wgpu::TextureViewDescriptor {
            dimension: Some(wgpu::TextureViewDimension::D2Array),
            ..wgpu::TextureViewDescriptor::default()
        });
        self.targets = Some(Targets {
            width,
            height,
            samples,
            mask_layers,
            color_msaa,
            depth,
            mask_layer_views,
            mask_array,
            mask_contents: vec![[None; 4]; mask_layers as usize],
        });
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
        let plan = plan_frame(scene, &gpu.summary, view, settings)?;
        let samples = if settings.msaa && ctx.msaa_supported {
            4
        } else {
            1
        };
        let mask_layers = (plan.shadows.len() as u32).div_ceil(4);
        self.ensure_targets(ctx, width, height, samples, mask_layers);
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
            pad: 0,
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
        // Only draws reaching the plane get the on-plane test: CPU drivers run both sides
        // of a branch whose condition varies over the pixels, the shadow mask loads of
        // every light included (5 % of 2CylinderEngine's frame when all had it).
        let draw_keys: Vec<MeshPipelineKey> = plan
            .draws
            .iter()
            .map(|d| MeshPipelineKey {
                spec: if settings.specialize {
                    Specialization {
                        plane_receivers: d.uniform.flags & DRAW_ON_SHADOW_PLANE != 0,
                        ..spec
                    }
                } else {
                    spec
                },
                uniform_lights,
                is_ground: false,
                blended: d.blended,
                alpha_mask: d.alpha_mask,
                cull_back: !d.double_sided,
                clockwise: d.flips_winding,
                samples,
            })
            .collect();
        let ground_key = plan.ground.as_ref().map(|g| MeshPipelineKey {
            spec: if settings.specialize {
                g.specialization
            } else {
                g.specialization.generic()
            },
            uniform_lights,
            is_ground: true,
            blended: false,
            alpha_mask: false,
            cull_back: false,
            clockwise: false,
            samples,
        });
        // Only the mask channels in use (pipeline creation is costly on CPU drivers).
        let channels = plan.shadows.len().min(4) as u32;
        let all_keys: Vec<MeshPipelineKey> = draw_keys.iter().copied().chain(ground_key).collect();
        self.prepare_pipelines(ctx, &all_keys, channels);
        let draw_pipelines: Vec<wgpu::RenderPipeline> = draw_keys
            .iter()
            .map(|&key| self.mesh_pipeline(ctx, key))
            .collect();
        let ground_pipeline = ground_key.map(|key| self.mesh_pipeline(ctx, key));
        let shadow_pipelines: Vec<wgpu::RenderPipeline> = (0..channels)
            .map(|channel| self.shadow_pipeline(ctx, channel))
            .collect();
        let layer_work = self.plan_mask_layers(scene, gpu, &plan, settings.preview_geometry);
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

        let frame_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("phong frame"),
            layout: &self.frame_layout,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: frame_buffer.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: self.light_bindings.storage_lights.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 2,
                    resource: self.light_bindings.storage_indices.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 3,
                    resource: wgpu::BindingResource::TextureView(&targets.mask_array),
                },
                wgpu::BindGroupEntry {
                    binding: 4,
                    resource: self.light_bindings.uniform_lights.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 5,
                    resource: self.light_bindings.uniform_indices.as_entire_binding(),
                },
            ],
        });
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

        let (lit_detail, shadow_detail) = if settings.preview_geometry {
            (Detail::PreviewLit, Detail::PreviewShadow)
        } else {
            (Detail::Full, Detail::Full)
        };
        let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("phong frame"),
        });
        // Shadow masks: one pass per layer of four lights, for the layers (and channels)
        // whose shadows are not already there from an earlier frame.
        for (layer, layer_view) in targets.mask_layer_views.iter().enumerate() {
            let work = &layer_work[layer];
            if matches!(work, LayerWork::Keep) {
                continue;
            }
            let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("phong shadow masks"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view: layer_view,
                    depth_slice: None,
                    resolve_target: None,
                    ops: wgpu::Operations {
                        load: match work {
                            LayerWork::Channels(_) => wgpu::LoadOp::Load,
                            _ => wgpu::LoadOp::Clear(wgpu::Color::TRANSPARENT),
                        },
                        store: wgpu::StoreOp::Store,
                    },
                })],
                depth_stencil_attachment: None,
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            });
            if let LayerWork::Channels(channels) = work {
                for &channel in channels {
                    pass.set_pipeline(&clear_pipelines[channel as usize]);
                    pass.draw(0..3, 0..1);
                }
            }
            for shadow in plan.shadows.iter().filter(|s| {
                s.slot / 4 == layer as u32
                    && match work {
                        LayerWork::Channels(channels) => channels.contains(&(s.slot % 4)),
                        _ => true,
                    }
            }) {
                pass.set_pipeline(&shadow_pipelines[(shadow.slot % 4) as usize]);
                pass.set_bind_group(
                    0,
                    &shadow_group,
                    &[(shadow.slot as u64 * SHADOW_PASS_STRIDE) as u32],
                );
                for (k, d) in plan.draws.iter().enumerate() {
                    if d.blended {
                        continue;
                    }
                    let Some(primitive) = primitive_of(scene, gpu, d) else {
                        continue;
                    };
                    pass.set_bind_group(1, &draw_group, &[(k as u64 * DRAW_STRIDE) as u32]);
                    let (indices, index_count) = primitive.indices_for(shadow_detail);
                    pass.set_vertex_buffer(0, primitive.vertices.slice(..));
                    pass.set_index_buffer(indices.slice(..), wgpu::IndexFormat::Uint32);
                    pass.draw_indexed(0..index_count, 0, 0..1);
                }
            }
        }

        // The lit scene.
        {
            let bg = settings.background;
            let bg = if settings.color == ColorOutput::Srgb {
                glam::Vec3::from_array(
                    bg.truncate()
                        .to_array()
                        .map(|c| srgb_encode(f64::from(c.clamp(0.0, 1.0))) as f32),
                )
                .extend(bg.w)
            } else {
                bg
            };
            let (view, resolve) = match &targets.color_msaa {
                Some(msaa) => (msaa, Some(target)),
                None => (target, None),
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
                    view: &targets.depth,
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
            pass.set_bind_group(0, &frame_group, &[]);
            let ground_index = plan.draws.len();
            let first_blended = plan
                .draws
                .iter()
                .position(|d| d.blended)
                .unwrap_or(plan.draws.len());
            let color_mode = usize::from(settings.color == ColorOutput::LegacyGl);
            let draw_one = |pass: &mut wgpu::RenderPass<'_>, k: usize| {
                let d = &plan.draws[k];
                let Some(primitive) = primitive_of(scene, gpu, d) else {
                    return;
                };
                pass.set_pipeline(&draw_pipelines[k]);
                pass.set_bind_group(1, &draw_group, &[(k as u64 * DRAW_STRIDE) as u32]);
                let textures = d
                    .material
                    .and_then(|m| gpu.material_bind_groups.get(m))
                    .map_or(&gpu.default_bind_group, |g| &g[color_mode]);
                pass.set_bind_group(2, textures, &[]);
                let (indices, index_count) = primitive.indices_for(lit_detail);
                pass.set_vertex_buffer(0, primitive.vertices.slice(..));
                pass.set_index_buffer(indices.slice(..), wgpu::IndexFormat::Uint32);
                pass.draw_indexed(0..index_count, 0, 0..1);
            };
            for k in 0..first_blended {
                draw_one(&mut pass, k);
            }
            if let (Some(pipeline), Some(buffer)) = (&ground_pipeline, &ground_buffer) {
                pass.set_pipeline(pipeline);
                pass.set_bind_group(
                    1,
                    &draw_group,
                    &[(ground_index as u64 * DRAW_STRIDE) as u32],
                );
                pass.set_bind_group(2, &gpu.default_bind_group, &[]);
                pass.set_vertex_buffer(0, buffer.slice(..));
                pass.set_index_buffer(ground_indices.slice(..), wgpu::IndexFormat::Uint32);
                pass.draw_indexed(0..6, 0, 0..1);
            }
            for k in first_blended..plan.draws.len() {
                draw_one(&mut pass, k);
            }
        }
        ctx.queue.submit([encoder.finish()]);
        Ok(FrameReport {
            draws: plan.draws.len(),
            lights: plan.lights.len(),
            shadow_lights: plan.shadows.len(),
            shadows_redrawn,
            culled_light_draws: plan.culled_light_draws,
            specialization: Some(spec),
            uniform_lights,
            warnings: plan.warnings,
        })
    }
}

/// Pushes the ground a little behind whatever lies in its plane, so that a floor of the
/// scene's own (usually at the bottom of the bounds, where the ground goes) always wins
/// the depth test instead of z-fighting with it: a few steps of the depth format's
/// precision, more at grazing angles.
const GROUND_DEPTH_BIAS: wgpu::DepthBiasState = wgpu::DepthBiasState {
    constant: 8,
    slope_scale: 2.0,
    clamp: 0.0,
};

/// The colour write mask of mask channel `channel` (0 to 3).
fn channel_writes(channel: u32) -> wgpu::ColorWrites {
    [
        wgpu::ColorWrites::RED,
        wgpu::ColorWrites::GREEN,
        wgpu::ColorWrites::BLUE,
        wgpu::ColorWrites::ALPHA,
    ][channel as usize % 4]
}

/// What decides the content of a shadow's mask channel, hashed: the geometry drawn into
/// it (the uploaded scene, which primitives cast, their transforms, full or preview
/// geometry) and the shadow pass itself (the light's shadow matrix seen through the
/// camera, the plane). The target's size is not in it: new targets start unknown.
fn mask_key(caster_hash: u64, shadow: &crate::plan::ShadowPlan) -> u64 {
    use std::hash::{Hash, Hasher};
    let mut hasher = std::collections::hash_map::DefaultHasher::new();
    caster_hash.hash(&mut hasher);
    bytemuck::bytes_of(&shadow.uniform).hash(&mut hasher);
    hasher.finish()
}

/// The casting geometry of a frame, hashed (see [`mask_key`]).
fn caster_hash(scene: &Scene, gpu: &GpuScene, plan: &FramePlan, preview: bool) -> u64 {
    use std::hash::{Hash, Hasher};
    let mut hasher = std::collections::hash_map::DefaultHasher::new();
    (gpu.geometry_id, preview).hash(&mut hasher);
    for (k, d) in plan.draws.iter().enumerate() {
        if d.blended {
            continue;
        }
        let mesh = scene.instances.get(d.instance).map(|i| i.mesh);
        (k, mesh, d.primitive).hash(&mut hasher);
        bytemuck::bytes_of(&d.uniform.world_from_local).hash(&mut hasher);
    }
    hasher.finish()
}

/// How one mask layer is brought up to date this frame.
enum LayerWork {
    /// Every channel it needs is already there.
    Keep,
    /// Cleared, then every shadow in it drawn.
    Redraw,
    /// Loaded; these channels cleared and their shadows drawn again.
    Channels(Vec<u32>),
}

fn primitive_of<'a>(
    scene: &Scene,
    gpu: &'a GpuScene,
    d: &crate::plan::DrawPlan,
) -> Option<&'a crate::upload::GpuPrimitive> {
    let mesh = scene.instances.get(d.instance)?.mesh;
    gpu.meshes.get(mesh)?.get(d.primitive)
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
