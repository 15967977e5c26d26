//! Rust mirrors of the WGSL structs in `shaders/`, byte for byte (sizes asserted at
//! compile time), and their construction from phong-core and phong-scene values.

use bytemuck::{Pod, Zeroable};
use glam::{DVec4, Mat3, Mat4, Vec3, Vec4};
use phong_core::reference::{cos_cutoff, sin2_cutoff};
use phong_core::{Falloff, Light, Material};

/// `Light.flags`: a directional light (`w = 0`).
pub const LIGHT_DIRECTIONAL: u32 = 1;
/// `Light.flags`: a spot light (cutoff other than 180).
pub const LIGHT_SPOT: u32 = 2;
/// `Light.flags`: attenuation other than `(1, 0, 0)`.
pub const LIGHT_ATTENUATED: u32 = 4;
/// `Light.flags`: KHR_lights_punctual's exact falloff.
pub const LIGHT_GLTF_FALLOFF: u32 = 8;
/// `Light.flags`: the glTF falloff has a finite range.
pub const LIGHT_HAS_RANGE: u32 = 16;
/// `Light.flags`: the specular colour is not zero.
pub const LIGHT_SPECULAR: u32 = 32;

/// `Draw.flags`: alpha mode MASK.
pub const DRAW_ALPHA_MASK: u32 = 1;
/// `Draw.flags`: alpha mode BLEND.
pub const DRAW_ALPHA_BLEND: u32 = 2;
/// `Draw.flags`: a base colour texture is bound.
pub const DRAW_BASE_TEXTURE: u32 = 4;
/// `Draw.flags`: an emissive texture is bound.
pub const DRAW_EMISSIVE_TEXTURE: u32 = 8;
/// `Draw.flags`: a metallic-roughness texture is bound (per-texel mapping).
pub const DRAW_MR_TEXTURE: u32 = 16;
/// `Draw.flags`: the mesh has vertex colours.
pub const DRAW_VERTEX_COLORS: u32 = 32;
/// `Draw.flags`: the draw reaches the shadow plane, so its fragments lying on the plane
/// (within `Frame.plane_tolerance`) receive the shadows there.
pub const DRAW_ON_SHADOW_PLANE: u32 = 64;
/// `Draw.flags`: the per-texel mapping bounds its specular colour to [0, 1]
/// (`phong_scene::mapping::texel_terms` with the displayed fit).
pub const DRAW_BOUNDED_SPECULAR: u32 = 128;
/// `Draw.flags`: a normal texture is bound and the primitive has tangents (per-fragment
/// shading perturbs the normal).
pub const DRAW_NORMAL_TEXTURE: u32 = 256;
/// `Draw.flags`: an occlusion texture is bound (per-fragment shading scales ambient).
pub const DRAW_OCCLUSION_TEXTURE: u32 = 512;
/// Texture slots of group 2, in binding order (texture `2k`, sampler `2k + 1`): base
/// colour, emissive, metallic-roughness, normal, occlusion.
pub const TEXTURE_SLOTS: usize = 5;

/// WGSL `Light`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct GpuLight {
    /// Position (divided by w) or unit direction towards the light.
    pub position: [f32; 4],
    /// Ambient colour.
    pub ambient: [f32; 4],
    /// Diffuse colour.
    pub diffuse: [f32; 4],
    /// Specular colour.
    pub specular: [f32; 4],
    /// Unit spot axis.
    pub spot_direction: [f32; 3],
    /// `cos(cutoff)`, exact at 0 and 90 degrees.
    pub spot_cos_cutoff: f32,
    /// `a0, a1, a2`.
    pub attenuation: [f32; 3],
    /// Spot exponent.
    pub spot_exponent: f32,
    /// `LIGHT_*` flags.
    pub flags: u32,
    /// glTF range (with `LIGHT_HAS_RANGE`).
    pub range: f32,
    /// `cos(inner cone)` of the glTF falloff.
    pub spot_cos_inner: f32,
    /// Shadow mask slot, or -1.
    pub shadow_slot: i32,
    /// `sin^2(cutoff)` of the glTF falloff (its cone test without cancellation).
    pub spot_sin2_cutoff: f32,
    /// `sin^2(inner cone)` of the glTF falloff.
    pub spot_sin2_inner: f32,
    /// Padding to the WGSL struct's 16-byte alignment.
    pub _pad: [f32; 2],
}
const _: () = assert!(size_of::<GpuLight>() == 128);

/// The most lights a frame reads from its uniform buffer of lights; frames with more read
/// them from storage buffers. Devices whose uniform bindings are smaller than wgpu's
/// default 64 KiB hold fewer ([`UniformLightCapacity::for_limits`]).
pub const UNIFORM_LIGHT_CAPACITY: usize = 256;
/// The most entries of the draws' light lists in their uniform buffer (4 per `vec4u`).
pub const UNIFORM_LIGHT_INDEX_CAPACITY: usize = 16_384;
const _: () = assert!(UNIFORM_LIGHT_CAPACITY * size_of::<GpuLight>() <= 65_536);
const _: () = assert!(UNIFORM_LIGHT_INDEX_CAPACITY * size_of::<u32>() <= 65_536);

/// How many lights and light-list entries the uniform light buffers hold on one device
/// (the WGSL array sizes `UNIFORM_LIGHT_CAPACITY` and `UNIFORM_LIGHT_INDEX_CAPACITY`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct UniformLightCapacity {
    /// Lights.
    pub lights: usize,
    /// Light-list entries (a multiple of 4).
    pub entries: usize,
}

impl UniformLightCapacity {
    /// What a device with wgpu's default limits holds.
    pub const DEFAULT: Self = Self {
        lights: UNIFORM_LIGHT_CAPACITY,
        entries: UNIFORM_LIGHT_INDEX_CAPACITY,
    };

    /// What fits the device's uniform binding size (at least 128 lights and 4,096
    /// entries: wgpu guarantees 16 KiB).
    #[must_use]
    pub fn for_limits(limits: &wgpu::Limits) -> Self {
        let bytes = limits.max_uniform_buffer_binding_size as usize;
        Self {
            lights: (bytes / size_of::<GpuLight>()).clamp(1, UNIFORM_LIGHT_CAPACITY),
            entries: (bytes / size_of::<u32>() / 4 * 4).clamp(4, UNIFORM_LIGHT_INDEX_CAPACITY),
        }
    }

    /// Bytes of the uniform buffer of lights.
    #[must_use]
    pub fn light_bytes(self) -> u64 {
        (self.lights * size_of::<GpuLight>()) as u64
    }

    /// Bytes of the uniform buffer of light lists.
    #[must_use]
    pub fn entry_bytes(self) -> u64 {
        (self.entries * size_of::<u32>()) as u64
    }
}

impl GpuLight {
    /// The GPU form of a world-space light.
    #[must_use]
    pub fn new(light: &Light, shadow_slot: Option<u32>) -> Self {
        let p = light.position;
        let directional = light.is_directional();
        let position = if directional {
            p.truncate().normalize_or_zero().extend(0.0)
        } else {
            // The reference divides in f64; the quotient rounds to the same f32 here.
            (p.as_dvec4().truncate() / f64::from(p.w))
                .as_vec3()
                .extend(1.0)
        };
        let mut flags = 0;
        if directional {
            flags |= LIGHT_DIRECTIONAL;
        }
        if light.is_spot() {
            flags |= LIGHT_SPOT;
        }
        if !directional && light.is_attenuated() {
            flags |= LIGHT_ATTENUATED;
        }
        if light.specular.truncate() != Vec3::ZERO {
            flags |= LIGHT_SPECULAR;
        }
        let (mut range, mut spot_cos_inner, mut spot_sin2_inner) = (0.0, 1.0, 0.0);
        if let Falloff::Gltf {
            range: r,
            inner_cone,
        } = light.falloff
        {
            flags |= LIGHT_GLTF_FALLOFF;
            if let Some(r) = r {
                flags |= LIGHT_HAS_RANGE;
                range = r;
            }
            spot_cos_inner = cos_cutoff(f64::from(inner_cone)) as f32;
            spot_sin2_inner = sin2_cutoff(f64::from(inner_cone)) as f32;
        }
        Self {
            position: position.to_array(),
            ambient: light.ambient.to_array(),
            diffuse: light.diffuse.to_array(),
            specular: light.specular.to_array(),
            spot_direction: light.spot_direction.normalize_or_zero().to_array(),
            spot_cos_cutoff: cos_cutoff(f64::from(light.spot_cutoff)) as f32,
            attenuation: [
                light.constant_attenuation,
                light.linear_attenuation,
                light.quadratic_attenuation,
            ],
            spot_exponent: light.spot_exponent,
            flags,
            range,
            spot_cos_inner,
            shadow_slot: shadow_slot.map_or(-1, |s| s as i32),
            spot_sin2_cutoff: sin2_cutoff(f64::from(light.spot_cutoff)) as f32,
            spot_sin2_inner,
            _pad: [0.0; 2],
        }
    }
}

/// WGSL `Material`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct GpuMaterial {
    /// Emission.
    pub emission: [f32; 4],
    /// Ambient reflectance.
    pub ambient: [f32; 4],
    /// Diffuse reflectance (alpha is the surface's).
    pub diffuse: [f32; 4],
    /// Specular reflectance.
    pub specular: [f32; 4],
    /// Shininess.
    pub shininess: f32,
    /// Padding.
    pub pad: [f32; 3],
}
const _: () = assert!(size_of::<GpuMaterial>() == 80);

impl From<&Material> for GpuMaterial {
    fn from(m: &Material) -> Self {
        Self {
            emission: m.emission.to_array(),
            ambient: m.ambient.to_array(),
            diffuse: m.diffuse.to_array(),
            specular: m.specular.to_array(),
            shininess: m.shininess,
            pad: [0.0; 3],
        }
    }
}

/// WGSL `Frame`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct GpuFrame {
    /// Projection times view.
    pub clip_from_world: [[f32; 4]; 4],
    /// Eye position (w = 1).
    pub eye_position: [f32; 4],
    /// Unit vector towards the viewer.
    pub view_direction: [f32; 4],
    /// Global ambient light.
    pub global_ambient: [f32; 4],
    /// The shadow plane, normalised.
    pub ground_plane: [f32; 4],
    /// Number of lights in the frame's light buffer.
    pub light_count: u32,
    /// Number of shadow mask slots in use.
    pub shadow_count: u32,
    /// Distance from the shadow plane within which a fragment lies on it.
    pub plane_tolerance: f32,
    /// 1 where the shadow masks lie on the plane ([`crate::ShadowMasks::Plane`]), 0 where
    /// on the screen.
    pub plane_masks: u32,
    /// The rows taking a world point (w = 1) to plane-space mask texture coordinates.
    pub mask_uv: [[f32; 4]; 2],
}
const _: () = assert!(size_of::<GpuFrame>() == 176);

/// WGSL `Draw` (mesh.wgsl).
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct GpuDraw {
    /// Model matrix.
    pub world_from_local: [[f32; 4]; 4],
    /// Normal matrix columns (xyz).
    pub normal_matrix: [[f32; 4]; 3],
    /// Front material.
    pub front: GpuMaterial,
    /// Back material.
    pub back: GpuMaterial,
    /// glTF base colour factor (for per-texel metallic-roughness).
    pub base_color_factor: [f32; 4],
    /// Texture slot k's UV transform rows `2k, 2k+1`; `w` of row `2k` is the UV set.
    pub uv_transform: [[f32; 4]; 2 * TEXTURE_SLOTS],
    /// glTF metallic factor.
    pub metallic: f32,
    /// glTF roughness factor.
    pub roughness: f32,
    /// Alpha cutoff of MASK.
    pub alpha_cutoff: f32,
    /// `DRAW_*` flags.
    pub flags: u32,
    /// First entry of this draw's light list.
    pub light_offset: u32,
    /// Number of lights in the list.
    pub light_count: u32,
    /// glTF `normalTexture.scale`.
    pub normal_scale: f32,
    /// glTF `occlusionTexture.strength`.
    pub occlusion_strength: f32,
    /// Where each of the list's [`light_group`]s ends (from the list's start): group g
    /// is entries `ends[g - 1]..ends[g]`.
    pub light_group_ends: [u32; LIGHT_GROUPS],
}
const _: () = assert!(size_of::<GpuDraw>() == 496);

/// The groups of a draw's light list, in order: plain lights, lights with a specular
/// colour, spots, spots with a specular colour (mesh.wgsl loops over each apart, with
/// what its lights lack left out of the code).
pub const LIGHT_GROUPS: usize = 4;

/// Which of the [`LIGHT_GROUPS`] the light of `LIGHT_*` `flags` is in.
#[must_use]
pub fn light_group(flags: u32) -> usize {
    usize::from(flags & LIGHT_SPOT != 0) * 2 + usize::from(flags & LIGHT_SPECULAR != 0)
}

/// Byte stride between draws in the dynamic uniform buffer (a multiple of 256, the
/// largest `min_uniform_buffer_offset_alignment` wgpu allows).
pub const DRAW_STRIDE: u64 = 512;
const _: () = assert!(size_of::<GpuDraw>() as u64 <= DRAW_STRIDE);

/// The identity UV transform of every slot, UV set 0.
pub const IDENTITY_UV: [[f32; 4]; 2 * TEXTURE_SLOTS] = {
    let mut rows = [[0.0; 4]; 2 * TEXTURE_SLOTS];
    let mut k = 0;
    while k < TEXTURE_SLOTS {
        rows[2 * k] = [1.0, 0.0, 0.0, 0.0];
        rows[2 * k + 1] = [0.0, 1.0, 0.0, 0.0];
        k += 1;
    }
    rows
};

/// WGSL `ShadowPass` (shadow.wgsl).
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct GpuShadowPass {
    /// `clip_from_world * translate(origin) * shadow_matrix_about(origin)`.
    pub clip_from_rebased: [[f32; 4]; 4],
    /// The local origin.
    pub origin: [f32; 4],
    /// Plane in rebased coordinates, unit normal towards the light.
    pub plane: [f32; 4],
    /// Point light height above the plane, `f32::MAX` for directional lights.
    pub light_height: f32,
    /// Only points at least this high above the plane cast (those lying on it do not).
    pub min_height: f32,
    /// Padding.
    pub pad: [f32; 2],
}
const _: () = assert!(size_of::<GpuShadowPass>() == 112);

/// Byte stride between shadow passes in their dynamic uniform buffer.
pub const SHADOW_PASS_STRIDE: u64 = 256;

/// One interleaved vertex (mesh.wgsl `VertexIn`).
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct GpuVertex {
    /// Local position.
    pub position: [f32; 3],
    /// Local normal.
    pub normal: [f32; 3],
    /// TEXCOORD_0.
    pub uv0: [f32; 2],
    /// TEXCOORD_1.
    pub uv1: [f32; 2],
    /// COLOR_0 (white without).
    pub color: [f32; 4],
    /// TANGENT, xyz and the bitangent's sign (+x without).
    pub tangent: [f32; 4],
}
const _: () = assert!(size_of::<GpuVertex>() == 72);

/// Columns of a `Mat4` as WGSL's `mat4x4f`.
#[must_use]
pub fn mat4(m: Mat4) -> [[f32; 4]; 4] {
    m.to_cols_array_2d()
}

/// Columns of a normal matrix padded to `vec4f`.
#[must_use]
pub fn mat3_columns(m: Mat3) -> [[f32; 4]; 3] {
    [
        m.x_axis.extend(0.0).to_array(),
        m.y_axis.extend(0.0).to_array(),
        m.z_axis.extend(0.0).to_array(),
    ]
}

/// An f64 plane as `vec4f`.
#[must_use]
pub fn plane(p: DVec4) -> [f32; 4] {
    p.as_vec4().to_array()
}

/// `Vec4` to an array, for symmetry with the helpers above.
#[must_use]
pub fn vec4(v: Vec4) -> [f32; 4] {
    v.to_array()
}

#[cfg(test)]
mod capacity_tests {
    use super::UniformLightCapacity;

    #[test]
    fn uniform_light_capacity_follows_the_uniform_binding_limit() {
        assert_eq!(
            UniformLightCapacity::for_limits(&wgpu::Limits::default()),
            UniformLightCapacity::DEFAULT
        );
        // WebGL2-class devices bind 16 KiB of uniforms.
        let small = UniformLightCapacity::for_limits(&wgpu::Limits::downlevel_webgl2_defaults());
        assert_eq!((small.lights, small.entries), (128, 4096));
        assert!(small.light_bytes() <= 16_384 && small.entry_bytes() <= 16_384);
        let huge = wgpu::Limits {
            max_uniform_buffer_binding_size: 1 << 30,
            ..wgpu::Limits::default()
        };
        assert_eq!(
            UniformLightCapacity::for_limits(&huge),
            UniformLightCapacity::DEFAULT
        );
    }
}
