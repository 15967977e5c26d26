//! How to render: shading mode, light model, shadows, colour output.

use glam::Vec4;
use phong_core::{LightModel, Material};
use phong_scene::Scene;

use crate::context::GpuContext;

/// Where the lighting equation is evaluated.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Shading {
    /// At the vertices, colours interpolated (Gouraud: what fixed-function OpenGL does).
    Vertex,
    /// At every fragment, normals interpolated (Phong shading).
    #[default]
    Fragment,
}

/// How lighting results become pixel values.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum ColorOutput {
    /// Lighting in linear space, sRGB-encoded output, sRGB textures decoded.
    #[default]
    Srgb,
    /// The legacy OpenGL look: lighting results and texels used as stored, no encoding.
    LegacyGl,
}

/// Which buffers the shaders read the lights and the draws' light lists from.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum LightBuffers {
    /// Uniform buffers when the frame's lights and light lists fit them (256 lights and
    /// 16,384 entries with wgpu's default limits:
    /// [`UniformLightCapacity`](crate::gpu_types::UniformLightCapacity)), storage buffers
    /// otherwise. CPU drivers load a storage buffer lane by lane; on lavapipe a 1080p
    /// frame of 2CylinderEngine without MSAA and shadows took 95 instead of 210 ms
    /// (docs/PERFORMANCE.md).
    #[default]
    Auto,
    /// Always storage buffers (no limit on the number of lights), for comparison: the
    /// pixels are the same.
    Storage,
}

/// How edges are anti-aliased.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum AntiAliasing {
    /// The adapter kind's choice ([`AntiAliasing::default_for`]).
    #[default]
    Auto,
    /// 4x multisampling (none where the adapter cannot multisample).
    Msaa4,
    /// FXAA after the frame ([`crate::fxaa`]): a post-process pass over the frame's
    /// texture, drawn with one sample a pixel.
    Fxaa,
    /// None: one sample a pixel.
    None,
}

impl AntiAliasing {
    /// The largest mean error over edge pixels, against a 16x-supersampled reference,
    /// that the CPU adapters' default (FXAA) may have (16/255, one sixteenth of full
    /// scale): `phong bench` checks it on the bundled scene and the real models, and a
    /// test on the bundled scene (docs/ACCURACY.md, "Anti-aliasing").
    pub const CPU_DEFAULT_EDGE_ERROR_BOUND: f64 = 16.0 / 255.0;

    /// What [`AntiAliasing::Auto`] is on an adapter of this kind: FXAA on a CPU adapter
    /// (lavapipe, llvmpipe, WARP), where multisampling costs most (docs/ACCURACY.md
    /// times both on the real models), within
    /// [`AntiAliasing::CPU_DEFAULT_EDGE_ERROR_BOUND`]; 4x MSAA, the most accurate, on
    /// any GPU.
    #[must_use]
    pub fn default_for(device_type: wgpu::DeviceType) -> Self {
        match device_type {
            wgpu::DeviceType::Cpu => Self::Fxaa,
            _ => Self::Msaa4,
        }
    }

    /// The choice this makes on `ctx`'s adapter: never `Auto`, and `None` for `Msaa4`
    /// where the adapter cannot multisample.
    #[must_use]
    pub fn resolve(self, ctx: &GpuContext) -> Self {
        match self {
            Self::Auto => Self::default_for(ctx.adapter_info.device_type).resolve(ctx),
            Self::Msaa4 if !ctx.msaa_supported => Self::None,
            other => other,
        }
    }

    /// Samples a pixel of the frame's targets on `ctx`'s adapter.
    #[must_use]
    pub fn samples(self, ctx: &GpuContext) -> u32 {
        if self.resolve(ctx) == Self::Msaa4 {
            4
        } else {
            1
        }
    }

    /// Its name in reports and on the command line.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Self::Auto => "auto",
            Self::Msaa4 => "4x MSAA",
            Self::Fxaa => "FXAA",
            Self::None => "none",
        }
    }
}

/// Where the shadow masks are drawn, which decides when they must be drawn again.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum ShadowMasks {
    /// In screen space, one mask texel a pixel: exact (the shadow polygons' coverage of
    /// each pixel centre), drawn again whenever the camera moves. Snapshots use it.
    #[default]
    Screen,
    /// On the shadow plane, over the ground's square at [`PLANE_MASK_TEXELS`] a side,
    /// sampled bilinearly: kept while only the camera moves (an orbit redraws no shadow),
    /// and exact but within a texel of a shadow's edge (docs/ACCURACY.md, "Shadow
    /// masks"). The viewer's full-quality frames use it. Shadows that fall outside the
    /// square are not drawn.
    Plane,
    /// Plane-space masks where every shadow of the frame is already there (only the
    /// camera moved since they were drawn), else screen-space ones: the viewer's
    /// previews, which reuse the full-quality frame's masks while orbiting and must not
    /// wait for plane-space masks to be drawn while a light is dragged.
    PlaneWhereKept,
}

/// The most texels a side of a plane-space shadow mask ([`ShadowMasks::Plane`]): 16 MiB
/// a layer of four lights. A frame takes as many as its view needs
/// ([`plane_mask_side`](crate::plan::plane_mask_side)).
pub const PLANE_MASK_TEXELS: u32 = 2048;

/// The material of the ground drawn on the shadow plane.
pub const GROUND_MATERIAL: Material = Material {
    emission: Vec4::new(0.0, 0.0, 0.0, 1.0),
    ambient: Vec4::new(0.6, 0.6, 0.6, 1.0),
    diffuse: Vec4::new(0.6, 0.6, 0.6, 1.0),
    specular: Vec4::new(0.0, 0.0, 0.0, 1.0),
    shininess: 0.0,
};

/// Most lights that cast shadows in one frame (the brightest at the scene's centre win;
/// the rest still light the scene and are reported).
pub const MAX_SHADOW_LIGHTS: usize = 32;

/// Everything about a frame except the scene and the camera.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RenderSettings {
    /// Per-vertex or per-fragment lighting.
    pub shading: Shading,
    /// Global ambient, local viewer, two-sided lighting, separate specular.
    pub light_model: LightModel,
    /// Draw planar projected shadows on the shadow plane.
    pub shadows: bool,
    /// Where the shadow masks are drawn.
    pub shadow_masks: ShadowMasks,
    /// Draw the ground (the finite piece of the shadow plane under the scene).
    pub show_ground: bool,
    /// The ground's material.
    pub ground_material: Material,
    /// Half the ground's side as a multiple of the scene's bounding radius.
    pub ground_scale: f32,
    /// sRGB or the legacy GL look.
    pub color: ColorOutput,
    /// Specialise pipelines to what the scene uses (`false`: one generic pipeline, for
    /// comparison; the pixels are the same).
    pub specialize: bool,
    /// Anti-aliasing. FXAA is drawn by whoever owns the frame's texture
    /// ([`crate::snapshot::render_to_texture`], the viewer); [`crate::Renderer::render`]
    /// itself draws it as one sample a pixel.
    pub antialiasing: AntiAliasing,
    /// Uniform or storage buffers for the lights (the same pixels either way).
    pub light_buffers: LightBuffers,
    /// Draw the simplified geometry the scene was given for previews
    /// ([`GpuScene::add_preview_lod`](crate::upload::GpuScene::add_preview_lod)), where
    /// it has any: the viewer's moving previews. Off for snapshots and full quality.
    pub preview_geometry: bool,
    /// Background colour, linear RGBA.
    pub background: Vec4,
    /// Lights whose largest possible contribution to an object is below this are skipped
    /// for its draw (0: only lights that provably contribute nothing are skipped).
    pub cull_threshold: f32,
}

impl Default for RenderSettings {
    fn default() -> Self {
        Self {
            shading: Shading::Fragment,
            light_model: LightModel::GL_DEFAULT,
            shadows: true,
            shadow_masks: ShadowMasks::Screen,
            show_ground: true,
            ground_material: GROUND_MATERIAL,
            ground_scale: 2.0,
            color: ColorOutput::Srgb,
            specialize: true,
            antialiasing: AntiAliasing::Auto,
            light_buffers: LightBuffers::Auto,
            preview_geometry: false,
            background: Vec4::new(0.05, 0.05, 0.06, 1.0),
            cull_threshold: 0.0,
        }
    }
}

impl RenderSettings {
    /// The defaults for `scene`: its own light model where it has one, else two-sided
    /// lighting when any material is double-sided (so that glTF's double-sided surfaces
    /// are lit from both sides).
    #[must_use]
    pub fn for_scene(scene: &Scene) -> Self {
        let mut settings = Self::default();
        match scene.light_model {
            Some(model) => settings.light_model = model,
            None => settings.light_model.two_side = scene.materials.iter().any(|m| m.double_sided),
        }
        settings
    }
}
