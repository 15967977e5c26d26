//! A phong-scene `Scene` on the GPU: vertex and index buffers per primitive, textures
//! with their samplers, and one texture bind group per material and colour mode.

use std::collections::HashMap;

use phong_scene::{ColorSpace, Scene, TextureRef, Wrap};
use wgpu::util::DeviceExt;

use crate::context::GpuContext;
use crate::error::RenderError;
use crate::gpu_types::{GpuVertex, TEXTURE_SLOTS};
use crate::lod::PreviewLod;
use crate::plan::SceneSummary;
use crate::settings::ColorOutput;

/// One primitive's buffers.
#[derive(Debug)]
pub struct GpuPrimitive {
    /// Interleaved vertices.
    pub vertices: wgpu::Buffer,
    /// u32 indices.
    pub indices: wgpu::Buffer,
    /// Number of indices.
    pub index_count: u32,
    /// The simplified index buffers previews draw instead (see [`crate::lod`]); `None`:
    /// previews draw the full indices.
    pub preview: Option<PreviewBuffers>,
}

/// A primitive's simplified index buffers and their index counts.
#[derive(Debug)]
pub struct PreviewBuffers {
    /// For the lit scene.
    pub lit: (wgpu::Buffer, u32),
    /// For the shadow passes.
    pub shadow: (wgpu::Buffer, u32),
}

/// Which of a primitive's index buffers a draw uses.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Detail {
    /// The primitive's own indices.
    Full,
    /// The preview's lit level, where there is one.
    PreviewLit,
    /// The preview's shadow level, where there is one.
    PreviewShadow,
}

impl GpuPrimitive {
    /// The index buffer and index count to draw at `detail` (the full ones where the
    /// primitive has no preview level).
    #[must_use]
    pub fn indices_for(&self, detail: Detail) -> (&wgpu::Buffer, u32) {
        match (&self.preview, detail) {
            (Some(p), Detail::PreviewLit) => (&p.lit.0, p.lit.1),
            (Some(p), Detail::PreviewShadow) => (&p.shadow.0, p.shadow.1),
            _ => (&self.indices, self.index_count),
        }
    }
}

/// The scene's GPU resources.
#[derive(Debug)]
pub struct GpuScene {
    /// Buffers per mesh, per primitive.
    pub meshes: Vec<Vec<GpuPrimitive>>,
    /// Texture bind groups per material: `[sRGB decoding, legacy GL (raw texels)]`.
    pub material_bind_groups: Vec<[wgpu::BindGroup; 2]>,
    /// Bind group of white textures, for draws without a material.
    pub default_bind_group: wgpu::BindGroup,
    /// CPU-side facts the frame plan needs.
    pub summary: SceneSummary,
    /// Bytes of vertex, index and texture data uploaded.
    pub uploaded_bytes: u64,
    /// Unique among the scenes uploaded by this process, and renewed when its geometry
    /// changes (the renderer keeps shadow masks for the geometry they were drawn from).
    pub geometry_id: u64,
    /// Per deformed instance ([`GpuScene::set_deformed`]), the vertex buffers of its
    /// primitives, drawn instead of its mesh's.
    pub deformed: HashMap<usize, Vec<wgpu::Buffer>>,
}

/// A fresh [`GpuScene::geometry_id`].
fn next_geometry_id() -> u64 {
    static NEXT: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(1);
    NEXT.fetch_add(1, std::sync::atomic::Ordering::Relaxed)
}

/// Layout entries of a filterable 2D texture at `binding` and its filtering sampler at
/// `binding + 1`, both read by the fragment stage.
#[must_use]
pub fn texture_and_sampler_entries(binding: u32) -> [wgpu::BindGroupLayoutEntry; 2] {
    [
        wgpu::BindGroupLayoutEntry {
            binding,
            visibility: wgpu::ShaderStages::FRAGMENT,
            ty: wgpu::BindingType::Texture {
                sample_type: wgpu::TextureSampleType::Float { filterable: true },
                view_dimension: wgpu::TextureViewDimension::D2,
                multisampled: false,
            },
            count: None,
        },
        wgpu::BindGroupLayoutEntry {
            binding: binding + 1,
            visibility: wgpu::ShaderStages::FRAGMENT,
            ty: wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Filtering),
            count: None,
        },
    ]
}

/// The layout of group 2 (textures): a texture + sampler pair per slot
/// ([`TEXTURE_SLOTS`]).
#[must_use]
pub fn texture_bind_group_layout(device: &wgpu::Device) -> wgpu::BindGroupLayout {
    let entries: Vec<wgpu::BindGroupLayoutEntry> = (0..TEXTURE_SLOTS as u32)
        .flat_map(|k| texture_and_sampler_entries(2 * k))
        .collect();
    device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some("phong textures"),
        entries: &entries,
    })
}

fn address_mode(wrap: Wrap) -> wgpu::AddressMode {
    match wrap {
        Wrap::Repeat => wgpu::AddressMode::Repeat,
        Wrap::MirroredRepeat => wgpu::AddressMode::MirrorRepeat,
        Wrap::ClampToEdge => wgpu::AddressMode::ClampToEdge,
    }
}

/// Interleaves a primitive's attributes (missing UVs 0, missing colours white).
#[must_use]
pub fn interleave(primitive: &phong_scene::Primitive) -> Vec<GpuVertex> {
    interleave_with(
        primitive,
        &primitive.positions,
        &primitive.normals,
        primitive.tangents.as_deref(),
    )
}

/// Interleaves a primitive's attributes with these positions, normals and tangents
/// (a deformed primitive's).
fn interleave_with(
    primitive: &phong_scene::Primitive,
    positions: &[[f32; 3]],
    normals: &[[f32; 3]],
    tangents: Option<&[[f32; 4]]>,
) -> Vec<GpuVertex> {
    let uv = |set: usize, i: usize| {
        primitive
            .tex_coords
            .get(set)
            .and_then(|t| t.get(i))
            .copied()
            .unwrap_or([0.0; 2])
    };
    (0..positions.len())
        .map(|i| GpuVertex {
            position: positions[i],
            normal: normals.get(i).copied().unwrap_or([0.0; 3]),
            uv0: uv(0, i),
            uv1: uv(1, i),
            color: primitive
                .colors
                .as_ref()
                .and_then(|c| c.get(i))
                .copied()
                .unwrap_or([1.0; 4]),
            tangent: tangents
                .and_then(|t| t.get(i))
                .copied()
                .unwrap_or([1.0, 0.0, 0.0, 1.0]),
        })
        .collect()
}

impl GpuScene {
    /// Uploads the vertices of deformed instances (from [`Scene::deformed`], for the
    /// scene this was uploaded from): each instance's own buffers, drawn instead of its
    /// mesh's, written over in place from the second pose on. Entries that do not match
    /// the scene's primitives are left out (those draw the mesh's own vertices).
    pub fn set_deformed(
        &mut self,
        ctx: &GpuContext,
        scene: &Scene,
        deformed: &[phong_scene::deform::DeformedInstance],
    ) {
        for d in deformed {
            let Some(mesh) = scene
                .instances
                .get(d.instance)
                .and_then(|i| scene.meshes.get(i.mesh))
            else {
                continue;
            };
            if mesh.primitives.len() != d.primitives.len()
                || mesh.primitives.iter().zip(&d.primitives).any(|(p, dp)| {
                    p.positions.len() != dp.positions.len() || p.positions.is_empty()
                })
            {
                continue;
            }
            let vertices: Vec<Vec<GpuVertex>> = mesh
                .primitives
                .iter()
                .zip(&d.primitives)
                .map(|(p, dp)| {
                    interleave_with(p, &dp.positions, &dp.normals, dp.tangents.as_deref())
                })
                .collect();
            match self.deformed.get(&d.instance) {
                Some(buffers) => {
                    for (buffer, v) in buffers.iter().zip(&vertices) {
                        ctx.queue.write_buffer(buffer, 0, bytemuck::cast_slice(v));
                    }
                }
                None => {
                    let buffers = vertices
                        .iter()
                        .map(|v| {
                            ctx.device
                                .create_buffer_init(&wgpu::util::BufferInitDescriptor {
                                    label: Some("phong deformed vertices"),
                                    contents: bytemuck::cast_slice(v),
                                    usage: wgpu::BufferUsages::VERTEX
                                        | wgpu::BufferUsages::COPY_DST,
                                })
                        })
                        .collect();
                    self.deformed.insert(d.instance, buffers);
                }
            }
            let spheres = d
                .primitives
                .iter()
                .map(|p| crate::plan::Sphere::around(&p.positions))
                .collect();
            self.summary.deformed_spheres.insert(d.instance, spheres);
        }
        self.geometry_id = next_geometry_id();
    }

    /// The vertex buffer draw `primitive` of `instance` (of mesh `mesh`) uses: its
    /// deformed one where there is one.
    #[must_use]
    pub fn vertices_of(
        &self,
        instance: usize,
        mesh: usize,
        primitive: usize,
    ) -> Option<&wgpu::Buffer> {
        self.deformed
            .get(&instance)
            .and_then(|b| b.get(primitive))
            .or_else(|| self.meshes.get(mesh)?.get(primitive).map(|p| &p.vertices))
    }

    /// Uploads the simplified index buffers of `lod` (made by
    /// [`crate::lod::preview_lod`] for the scene this was uploaded from) for previews.
    /// Entries that do not match a primitive, or index beyond its vertices, are left
    /// out (that primitive's previews draw it whole).
    pub fn add_preview_lod(&mut self, ctx: &GpuContext, scene: &Scene, lod: &PreviewLod) {
        let buffer = |indices: &[u32]| {
            let buffer = ctx
                .device
                .create_buffer_init(&wgpu::util::BufferInitDescriptor {
                    label: Some("phong preview indices"),
                    contents: bytemuck::cast_slice(indices),
                    usage: wgpu::BufferUsages::INDEX,
                });
            (buffer, indices.len() as u32)
        };
        for (mesh_index, lods) in lod.primitives.iter().enumerate() {
            for (primitive_index, primitive_lod) in lods.iter().enumerate() {
                let (Some(primitive_lod), Some(gpu), Some(primitive)) = (
                    primitive_lod,
                    self.meshes
                        .get_mut(mesh_index)
                        .and_then(|m| m.get_mut(primitive_index)),
                    scene
                        .meshes
                        .get(mesh_index)
                        .and_then(|m| m.primitives.get(primitive_index)),
                ) else {
                    continue;
                };
                let vertex_count = primitive.positions.len();
                let valid = |indices: &[u32]| {
                    !indices.is_empty() && indices.iter().all(|&i| (i as usize) < vertex_count)
                };
                if !valid(&primitive_lod.lit) || !valid(&primitive_lod.shadow) {
                    continue;
                }
                self.uploaded_bytes += ((primitive_lod.lit.len() + primitive_lod.shadow.len())
                    * size_of::<u32>()) as u64;
                gpu.preview = Some(PreviewBuffers {
                    lit: buffer(&primitive_lod.lit),
                    shadow: buffer(&primitive_lod.shadow),
                });
            }
        }
        self.geometry_id = next_geometry_id();
    }

    /// Uploads `scene` (its skinned and morphed instances deformed at rest).
    pub fn new(
        ctx: &GpuContext,
        layout: &wgpu::BindGroupLayout,
        scene: &Scene,
    ) -> Result<Self, RenderError> {
        let device = &ctx.device;
        let mut uploaded_bytes = 0u64;
        let mut meshes = Vec::with_capacity(scene.meshes.len());
        for (mesh_index, mesh) in scene.meshes.iter().enumerate() {
            let mut primitives = Vec::with_capacity(mesh.primitives.len());
            for (primitive_index, primitive) in mesh.primitives.iter().enumerate() {
                let vertex_count = primitive.positions.len();
                if let Some(bad) = primitive
                    .indices
                    .iter()
                    .find(|&&i| i as usize >= vertex_count)
                {
                    return Err(RenderError::Scene(format!(
                        "mesh {mesh_index} primitive {primitive_index}: index {bad} is beyond its {vertex_count} vertices"
                    )));
                }
                let vertices = interleave(primitive);
                // Buffers may not be empty; an empty primitive draws nothing anyway.
                let vertex_bytes: &[u8] = if vertices.is_empty() {
                    &[0; 56]
                } else {
                    bytemuck::cast_slice(&vertices)
                };
                let index_bytes: &[u8] = if primitive.indices.is_empty() {
                    &[0; 4]
                } else {
                    bytemuck::cast_slice(&primitive.indices)
                };
                uploaded_bytes += (vertex_bytes.len() + index_bytes.len()) as u64;
                primitives.push(GpuPrimitive {
                    preview: None,
                    vertices: device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                        label: Some("phong vertices"),
                        contents: vertex_bytes,
                        usage: wgpu::BufferUsages::VERTEX,
                    }),
                    indices: device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                        label: Some("phong indices"),
                        contents: index_bytes,
                        usage: wgpu::BufferUsages::INDEX,
                    }),
                    index_count: primitive.indices.len() as u32,
                });
            }
            meshes.push(primitives);
        }

        let mut textures = Vec::with_capacity(scene.images.len());
        for (index, image) in scene.images.iter().enumerate() {
            let expected = u64::from(image.width) * u64::from(image.height) * 4;
            if image.width == 0
                || image.height == 0
                || image.rgba8.len() as u64 != expected
                || image.width > ctx.max_texture_side
                || image.height > ctx.max_texture_side
            {
                return Err(RenderError::Scene(format!(
                    "image {index}: {}x{} with {} bytes cannot be a texture (at most {} per side)",
                    image.width,
                    image.height,
                    image.rgba8.len(),
                    ctx.max_texture_side
                )));
            }
            uploaded_bytes += expected;
            textures.push(device.create_texture_with_data(
                &ctx.queue,
                &wgpu::TextureDescriptor {
                    label: image.name.as_deref(),
                    size: wgpu::Extent3d {
                        width: image.width,
                        height: image.height,
                        depth_or_array_layers: 1,
                    },
                    mip_level_count: 1,
                    sample_count: 1,
                    dimension: wgpu::TextureDimension::D2,
                    format: wgpu::TextureFormat::Rgba8Unorm,
                    usage: wgpu::TextureUsages::TEXTURE_BINDING,
                    view_formats: &[wgpu::TextureFormat::Rgba8UnormSrgb],
                },
                wgpu::util::TextureDataOrder::LayerMajor,
                &image.rgba8,
            ));
        }
        let white = device.create_texture_with_data(
            &ctx.queue,
            &wgpu::TextureDescriptor {
                label: Some("phong white"),
                size: wgpu::Extent3d {
                    width: 1,
                    height: 1,
                    depth_or_array_layers: 1,
                },
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format: wgpu::TextureFormat::Rgba8Unorm,
                usage: wgpu::TextureUsages::TEXTURE_BINDING,
                view_formats: &[],
            },
            wgpu::util::TextureDataOrder::LayerMajor,
            &[255; 4],
        );
        let white_view = white.create_view(&wgpu::TextureViewDescriptor::default());

        let mut samplers: HashMap<([Wrap; 2], bool), wgpu::Sampler> = HashMap::new();
        let mut sampler_for = |wrap: [Wrap; 2], linear: bool| {
            samplers
                .entry((wrap, linear))
                .or_insert_with(|| {
                    let filter = if linear {
                        wgpu::FilterMode::Linear
                    } else {
                        wgpu::FilterMode::Nearest
                    };
                    device.create_sampler(&wgpu::SamplerDescriptor {
                        label: Some("phong sampler"),
                        address_mode_u: address_mode(wrap[0]),
                        address_mode_v: address_mode(wrap[1]),
                        mag_filter: filter,
                        min_filter: filter,
                        ..wgpu::SamplerDescriptor::default()
                    })
                })
                .clone()
        };
        let default_sampler = sampler_for([Wrap::Repeat; 2], true);

        let view_of = |t: &TextureRef, output: ColorOutput| {
            let format = match (t.color_space, output) {
                (ColorSpace::Srgb, ColorOutput::Srgb) => wgpu::TextureFormat::Rgba8UnormSrgb,
                _ => wgpu::TextureFormat::Rgba8Unorm,
            };
            textures.get(t.image).map(|texture| {
                texture.create_view(&wgpu::TextureViewDescriptor {
                    format: Some(format),
                    ..wgpu::TextureViewDescriptor::default()
                })
            })
        };
        let bind_group = |views: [(wgpu::TextureView, wgpu::Sampler); TEXTURE_SLOTS]| {
            let entries: Vec<wgpu::BindGroupEntry> = views
                .iter()
                .enumerate()
                .flat_map(|(k, (view, sampler))| {
                    [
                        wgpu::BindGroupEntry {
                            binding: 2 * k as u32,
                            resource: wgpu::BindingResource::TextureView(view),
                        },
                        wgpu::BindGroupEntry {
                            binding: 2 * k as u32 + 1,
                            resource: wgpu::BindingResource::Sampler(sampler),
                        },
                    ]
                })
                .collect();
            device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("phong material textures"),
                layout,
                entries: &entries,
            })
        };
        let default_bind_group = bind_group(std::array::from_fn(|_| {
            (white_view.clone(), default_sampler.clone())
        }));
        let mut material_bind_groups = Vec::with_capacity(scene.materials.len());
        for material in &scene.materials {
            let slots = [
                material.textures.base_color,
                material.textures.emissive,
                material.textures.metallic_roughness,
                material.textures.normal,
                material.textures.occlusion,
            ];
            let mut group = |output: ColorOutput| {
                let views = slots.map(|slot| match slot {
                    Some(t) => match view_of(&t, output) {
                        Some(view) => (view, sampler_for(t.wrap, t.linear_filter)),
                        None => (white_view.clone(), default_sampler.clone()),
                    },
                    None => (white_view.clone(), default_sampler.clone()),
                });
                bind_group(views)
            };
            let srgb = group(ColorOutput::Srgb);
            let legacy = group(ColorOutput::LegacyGl);
            material_bind_groups.push([srgb, legacy]);
        }
        let mut gpu = Self {
            meshes,
            material_bind_groups,
            default_bind_group,
            summary: SceneSummary::new(scene),
            deformed: HashMap::new(),
            uploaded_bytes,
            geometry_id: next_geometry_id(),
        };
        // Skinned and morphed meshes are drawn deformed from the start: at rest.
        if let Some(rest) = scene.rest_pose().filter(|_| scene.deforms()) {
            gpu.set_deformed(ctx, scene, &scene.deformed(&rest));
        }
        Ok(gpu)
    }
}
