//! The render pipelines: one per mesh feature set ([`MeshPipelineKey`]), made on first
//! use and kept; the shadow mask pipelines, one per mask channel.

use crate::context::GpuContext;
use crate::gpu_types::DRAW_ON_SHADOW_PLANE;
use crate::gpu_types::{GpuVertex, LIGHT_GROUPS, UniformLightCapacity};
use crate::plan::{FramePlan, Specialization};
use crate::settings::RenderSettings;

use super::{COLOR_FORMAT, DEPTH_FORMAT, MASK_FORMAT, Renderer};

/// WGSL of the lit geometry: the uniform light buffers' sizes, lighting.wgsl, mesh.wgsl,
/// and its `scene_light_groups` for a scene whose lights fill the list groups of
/// `light_groups` (bit g: group g, [`crate::gpu_types::light_group`]): one `group_lights`
/// loop per group present, in order. Only those are written: lavapipe works through every
/// loop of the module while it builds a pipeline, before it drops the dead ones
/// (docs/PERFORMANCE.md, "What lavapipe's shader code costs").
#[must_use]
pub fn mesh_shader_source(capacity: UniformLightCapacity, light_groups: u32) -> String {
    use std::fmt::Write;
    // The flags each group's lights lack, cleared.
    const KEEP: [&str; LIGHT_GROUPS] = [
        "~(LIGHT_SPOT | LIGHT_SPECULAR)",
        "~LIGHT_SPOT",
        "~LIGHT_SPECULAR",
        "~0u",
    ];
    let mut groups = String::from(
        "fn scene_light_groups(sum_in: Side, masks: MaskLayers, material: Material, \
         p: vec3f, n: vec3f, to_eye: vec3f, on_plane: bool) -> Side {\n    var sum = sum_in;\n\
         \x20   let ends = draw.light_group_ends;\n",
    );
    for (g, keep) in KEEP.iter().enumerate() {
        if light_groups & 1 << g != 0 {
            let first = if g == 0 {
                "0u".to_owned()
            } else {
                format!("ends[{}]", g - 1)
            };
            let _ = writeln!(
                groups,
                "    sum = group_lights(sum, {first}, ends[{g}], {keep}, masks, material, p, n, \
                 to_eye, on_plane);"
            );
        }
    }
    groups.push_str("    return sum;\n}\n");
    format!(
        "const UNIFORM_LIGHT_CAPACITY: u32 = {}u;\n\
         const UNIFORM_LIGHT_INDEX_CAPACITY: u32 = {}u;\n{}\n{}\n{groups}",
        capacity.lights,
        capacity.entries,
        include_str!("../shaders/lighting.wgsl"),
        include_str!("../shaders/mesh.wgsl"),
    )
}

/// WGSL of the shadow mask pass.
#[must_use]
pub fn shadow_shader_source() -> &'static str {
    include_str!("../shaders/shadow.wgsl")
}

/// What decides a mesh pipeline.
#[derive(Clone, Copy, PartialEq, Eq, Hash)]
pub(super) struct MeshPipelineKey {
    pub(super) spec: Specialization,
    pub(super) uniform_lights: bool,
    pub(super) is_ground: bool,
    pub(super) blended: bool,
    pub(super) alpha_mask: bool,
    pub(super) cull_back: bool,
    pub(super) clockwise: bool,
    pub(super) samples: u32,
}

const VERTEX_ATTRIBUTES: [wgpu::VertexAttribute; 6] = wgpu::vertex_attr_array![
    0 => Float32x3, 1 => Float32x3, 2 => Float32x2, 3 => Float32x2, 4 => Float32x4,
    5 => Float32x4
];

impl Renderer {
    /// Creates the pipelines of `keys` and shadow `channels` that do not exist yet, each
    /// on a thread of its own (each costs tens of milliseconds on CPU drivers, where
    /// shader code generation happens at pipeline creation); returns how many it made.
    pub(super) fn prepare_pipelines(
        &mut self,
        ctx: &GpuContext,
        keys: &[MeshPipelineKey],
        channels: u32,
    ) -> usize {
        if std::mem::take(&mut self.prune_pipelines) {
            self.mesh_pipelines.retain(|key, _| keys.contains(key));
        }
        let mut missing: Vec<MeshPipelineKey> = keys
            .iter()
            .filter(|k| !self.mesh_pipelines.contains_key(k))
            .copied()
            .collect();
        let mut seen = std::collections::HashSet::new();
        missing.retain(|k| seen.insert(*k));
        for key in &missing {
            self.ensure_mesh_module(ctx, key.spec.light_groups);
        }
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
        let built = meshes.len() + shadows.len();
        for (key, pipeline) in meshes {
            self.mesh_pipelines.insert(key, pipeline);
        }
        for (channel, pipeline) in shadows {
            self.shadow_pipelines.insert((channel, 1), pipeline);
        }
        built
    }

    /// Makes the next frame drop, before it builds any, the mesh pipelines it does not
    /// draw with: a batch of snapshots calls it between scenes, so that the pipelines of
    /// the files before do not add up (on lavapipe, keeping every pipeline of the 43
    /// files of `../shared/gltf/real` raised the batch's peak memory by some 50 MB) nor
    /// sit beside the next file's, while consecutive files alike (one exporter's) still
    /// share theirs.
    pub fn drop_unused_pipelines_at_next_frame(&mut self) {
        self.prune_pipelines = true;
    }

    pub(super) fn mesh_pipeline(
        &mut self,
        ctx: &GpuContext,
        key: MeshPipelineKey,
    ) -> wgpu::RenderPipeline {
        if let Some(p) = self.mesh_pipelines.get(&key) {
            return p.clone();
        }
        self.ensure_mesh_module(ctx, key.spec.light_groups);
        let pipeline = self.build_mesh_pipeline(ctx, key);
        self.mesh_pipelines.insert(key, pipeline.clone());
        pipeline
    }

    /// Makes the mesh shader module of scenes with the light groups `light_groups`
    /// ([`mesh_shader_source`]) unless it exists.
    fn ensure_mesh_module(&mut self, ctx: &GpuContext, light_groups: u32) {
        let capacity = self.light_capacity;
        self.mesh_modules.entry(light_groups).or_insert_with(|| {
            ctx.device
                .create_shader_module(wgpu::ShaderModuleDescriptor {
                    label: Some("phong mesh.wgsl"),
                    source: wgpu::ShaderSource::Wgsl(
                        mesh_shader_source(capacity, light_groups).into(),
                    ),
                })
        });
    }

    pub(super) fn build_mesh_pipeline(
        &self,
        ctx: &GpuContext,
        key: MeshPipelineKey,
    ) -> wgpu::RenderPipeline {
        let module = &self.mesh_modules[&key.spec.light_groups];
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
                    module,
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
                    module,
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

    pub(super) fn shadow_pipeline(
        &mut self,
        ctx: &GpuContext,
        channel: u32,
    ) -> wgpu::RenderPipeline {
        if let Some(p) = self.shadow_pipelines.get(&(channel, 1)) {
            return p.clone();
        }
        let pipeline = self.build_shadow_pipeline(ctx, channel);
        self.shadow_pipelines.insert((channel, 1), pipeline.clone());
        pipeline
    }

    pub(super) fn build_shadow_pipeline(
        &self,
        ctx: &GpuContext,
        channel: u32,
    ) -> wgpu::RenderPipeline {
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
    pub(super) fn mask_channel_pipeline(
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

    /// The pipeline that sets one mask channel to 0 over the whole target.
    pub(super) fn mask_clear_pipeline(
        &mut self,
        ctx: &GpuContext,
        channel: u32,
    ) -> wgpu::RenderPipeline {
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

/// The pipeline key of each draw of `plan`, and of the ground, for the frame's feature
/// set `spec` (the generic one where `settings` does not specialise).
pub(super) fn pipeline_keys(
    plan: &FramePlan,
    spec: Specialization,
    settings: &RenderSettings,
    uniform_lights: bool,
    samples: u32,
) -> (Vec<MeshPipelineKey>, Option<MeshPipelineKey>) {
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
    (draw_keys, ground_key)
}
