//! GPU shading against an analytic f64 reference: per-vertex against per-fragment over
//! sphere tessellations, specialised against generic pipelines, light culling
//! thresholds, and exact glTF falloff against the GL fit.
//!
//! The scenes are grids of unit spheres seen straight from above through an
//! orthographic camera, so the exact surface under every pixel centre is known in
//! closed form (a ray-sphere intersection): the reference is phong-core's f64 lighting
//! of the true sphere there, clamped and sRGB-encoded. The error of a rendering thus
//! includes everything that makes it differ from the smooth sphere: the tessellation,
//! the interpolation, and the shader's single precision. Pixels within two pixels of a
//! sphere's tessellated outline are left out (the rasteriser's coverage, not the
//! lighting, decides them).

use glam::{DVec3, Vec3, Vec4};
use phong_core::{Light, LightModel, Lighting};
use phong_render::renderer::expected_srgb8;
use phong_render::workload::{LightKind, sphere_grid};
use phong_render::{AntiAliasing, GpuContext, Offscreen, RenderSettings, Shading, View};
use phong_scene::Scene;
use rayon::prelude::*;

use crate::report::Row;
use crate::stats::{ErrorAccumulator, ErrorSummary};
use crate::timing::measure;
use crate::{BenchError, Progress, Sizes};

pub mod antialiasing;
mod pipelines;
mod shading;
mod shadow_masks;

pub use antialiasing::antialiasing_section;
pub use pipelines::pipeline_section;
pub use shading::shading_section;
pub use shadow_masks::shadow_masks_section;

/// Centre spacing of [`sphere_grid`]'s spheres.
const SPACING: f64 = 2.5;

/// A top-down orthographic view of a `grid` x `grid` sphere grid at `width` x `height`.
#[must_use]
pub fn top_view(grid: u32, width: u32, height: u32) -> View {
    let half = (f64::from(grid.max(1) - 1) * SPACING / 2.0 + 1.0) * 1.05;
    let aspect = f64::from(width.max(1)) / f64::from(height.max(1));
    let (hw, hh) = if aspect >= 1.0 {
        (half * aspect, half)
    } else {
        (half, half / aspect)
    };
    let eye = Vec3::new(0.0, 10.0, 0.0);
    View {
        view_from_world: glam::camera::rh::view::look_at_mat4(eye, Vec3::ZERO, Vec3::NEG_Z),
        clip_from_view: glam::camera::rh::proj::directx::orthographic(
            -hw as f32, hw as f32, -hh as f32, hh as f32, 0.1, 20.0,
        ),
        eye,
        orthographic: true,
    }
}

/// The sphere under pixel `(i, j)` of `view`: the exact surface point and normal.
fn sphere_hit(
    view: &View,
    grid: u32,
    size: (u32, u32),
    i: u32,
    j: u32,
) -> Option<(DVec3, DVec3, f64)> {
    let ndc = DVec3::new(
        -1.0 + (f64::from(i) + 0.5) * 2.0 / f64::from(size.0),
        1.0 - (f64::from(j) + 0.5) * 2.0 / f64::from(size.1),
        0.5,
    );
    let world_from_clip = view.clip_from_world().as_dmat4().inverse();
    let p = world_from_clip.project_point3(ndc);
    let offset = f64::from(grid.max(1) - 1) * SPACING / 2.0;
    let cell = |v: f64| {
        ((v + offset) / SPACING)
            .round()
            .clamp(0.0, f64::from(grid - 1))
    };
    let centre = DVec3::new(
        cell(p.x) * SPACING - offset,
        1.0,
        cell(p.z) * SPACING - offset,
    );
    let r2 = (p.x - centre.x).powi(2) + (p.z - centre.z).powi(2);
    if r2 >= 1.0 {
        return None;
    }
    let q = DVec3::new(p.x, centre.y + (1.0 - r2).sqrt(), p.z);
    Some((q, q - centre, r2.sqrt()))
}

/// Radius of the tessellated outline seen from above: the widest ring's polygon's
/// inscribed circle.
fn outline_radius(rings: u32, segments: u32) -> f64 {
    let rings = rings.max(2);
    let widest = (0..=rings)
        .map(|r| (std::f64::consts::PI * f64::from(r) / f64::from(rings)).sin())
        .fold(0.0, f64::max);
    widest * (std::f64::consts::PI / f64::from(segments.max(3))).cos()
}

/// The reference image of a sphere grid: per pixel the expected 8-bit sRGB value and the
/// radial distance from its sphere's axis, `None` off the spheres.
pub struct ReferenceImage {
    size: (u32, u32),
    /// Pixel scale in world units.
    pixel: f64,
    pixels: Vec<Option<([f64; 3], f64)>>,
}

impl ReferenceImage {
    /// Evaluates `lighting` (eye space, from [`View::eye_lighting`]) on the exact spheres.
    #[must_use]
    pub fn new(view: &View, lighting: &Lighting, grid: u32, size: (u32, u32)) -> Self {
        let m = view.view_from_world.as_dmat4();
        let pixels = (0..size.0 * size.1)
            .into_par_iter()
            .map(|k| {
                let (i, j) = (k % size.0, k / size.0);
                let (q, n, r) = sphere_hit(view, grid, size, i, j)?;
                let c = phong_core::evaluate_vertex(
                    lighting,
                    m.transform_point3(q),
                    m.transform_vector3(n),
                )
                .front
                .clamped();
                Some((
                    expected_srgb8(c.primary.truncate() + c.secondary.truncate()),
                    r,
                ))
            })
            .collect();
        let half_height = 1.0 / f64::from(view.clip_from_view.y_axis.y);
        Self {
            size,
            pixel: 2.0 * half_height / f64::from(size.1),
            pixels,
        }
    }

    /// Error of `image` (colour units, the largest channel difference per pixel) over the
    /// pixels inside the outline of a sphere tessellated with `rings` x `segments`.
    #[must_use]
    pub fn compare(&self, image: &image::RgbaImage, rings: u32, segments: u32) -> ErrorSummary {
        let limit = outline_radius(rings, segments) - 2.0 * self.pixel;
        let width = self.size.0;
        self.pixels
            .par_iter()
            .enumerate()
            .filter_map(|(k, p)| {
                let (expected, r) = (*p)?;
                if r > limit {
                    return None;
                }
                let px = image.get_pixel(k as u32 % width, k as u32 / width).0;
                let e = (0..3)
                    .map(|c| (f64::from(px[c]) - expected[c]).abs())
                    .fold(0.0, f64::max);
                Some(e / 255.0)
            })
            .fold(ErrorAccumulator::default, |mut a, e| {
                a.add(e);
                a
            })
            .reduce(ErrorAccumulator::default, ErrorAccumulator::merge)
            .summary()
    }
}

/// Plain rendering settings of the studies: no ground, shadows or multisampling.
#[must_use]
pub fn study_settings(shading: Shading) -> RenderSettings {
    RenderSettings {
        shading,
        shadows: false,
        show_ground: false,
        antialiasing: AntiAliasing::None,
        background: Vec4::ZERO,
        ..RenderSettings::default()
    }
}

/// The lighting of `scene` (its enabled lights and first material, GL's default without
/// one) in `view`'s eye space.
#[must_use]
pub fn scene_lighting(scene: &Scene, view: &View, model: LightModel) -> Lighting {
    let lights: Vec<Light> = scene
        .lights
        .iter()
        .filter(|l| l.enabled)
        .map(|l| l.gl)
        .collect();
    let materials = scene.materials.first().map_or(
        phong_core::Materials::both(phong_core::Material::GL_DEFAULT),
        |m| m.phong,
    );
    view.eye_lighting(&lights, materials, model)
}

/// Renders `scene` from `view` `runs` times (after a warm-up) and once more read back.
/// Each timed frame is whole: the shadow masks the renderer would keep from the frame
/// before are forgotten first.
pub fn timed_render(
    off: &mut Offscreen,
    scene: &Scene,
    view: &View,
    settings: &RenderSettings,
    size: (u32, u32),
    runs: usize,
) -> Result<(crate::timing::Timing, image::RgbaImage), BenchError> {
    let (timing, _) = measure(runs, || {
        off.renderer.forget_shadow_masks();
        off.render_and_wait(scene, view, settings, size.0, size.1)
    })?;
    let (image, _) = off.render_view(scene, view, settings, size.0, size.1)?;
    Ok((timing, image))
}

/// A real model as the snapshot defaults draw it: with the default key and fill lights
/// where it has none, seen by the default orbit at `size`, uploaded.
pub fn real_model_view(
    ctx: &GpuContext,
    scene: &Scene,
    size: (u32, u32),
) -> Result<(Scene, View, Offscreen), BenchError> {
    let mut scene = scene.clone();
    scene.add_default_lights();
    let view = View::new(
        &scene,
        phong_render::CameraChoice::Orbit(phong_render::Orbit::default()),
        size.0,
        size.1,
    )?;
    let off = Offscreen::with_context(ctx.clone(), &scene)?;
    Ok((scene, view, off))
}

/// One measurement of a sphere-grid rendering against its reference.
pub struct GridMeasurement {
    /// Frame times.
    pub timing: crate::timing::Timing,
    /// Error against the analytic reference.
    pub error: ErrorSummary,
}

impl GridMeasurement {
    /// The measurement as a report row.
    #[must_use]
    pub fn row(&self, case: impl Into<String>, variant: impl Into<String>) -> Row {
        let mut row = Row::new(case, variant);
        row.time = Some(self.timing);
        row.error = Some(self.error);
        row
    }
}

/// A `grid` x `grid` sphere grid seen from above at `size` pixels, with the analytic
/// reference of the lighting that is right for it.
pub struct GridStudy {
    size: (u32, u32),
    view: View,
    reference: ReferenceImage,
}

impl GridStudy {
    /// The study whose reference is `lit`'s lights and first material (GL's default
    /// light model).
    #[must_use]
    pub fn new(lit: &Scene, grid: u32, size: (u32, u32)) -> Self {
        let view = top_view(grid, size.0, size.1);
        let reference = ReferenceImage::new(
            &view,
            &scene_lighting(lit, &view, LightModel::GL_DEFAULT),
            grid,
            size,
        );
        Self {
            size,
            view,
            reference,
        }
    }

    /// Renders `scene` (spheres tessellated `rings` x `segments`) with `settings`,
    /// timed over `runs`, and compares it with the reference.
    pub fn measure(
        &self,
        ctx: &GpuContext,
        scene: &Scene,
        (rings, segments): (u32, u32),
        settings: &RenderSettings,
        runs: usize,
    ) -> Result<GridMeasurement, BenchError> {
        let mut off = Offscreen::with_context(ctx.clone(), scene)?;
        let (timing, image) = timed_render(&mut off, scene, &self.view, settings, self.size, runs)?;
        Ok(GridMeasurement {
            timing,
            error: self.reference.compare(&image, rings, segments),
        })
    }
}

fn triangles(level: (u32, u32)) -> u64 {
    2 * u64::from(level.0) * u64::from(level.1)
}

/// A sphere grid lit by `lights` with every sphere's material as in [`sphere_grid`].
#[must_use]
pub fn grid_with_lights(
    grid: u32,
    level: (u32, u32),
    lights: Vec<phong_scene::SceneLight>,
) -> Scene {
    let mut scene = sphere_grid(grid, level.0, level.1, 0, LightKind::Point);
    scene.lights = lights;
    scene
}

/// Renders a grid lit by `fitted` and by `exact` lights, both compared with the f64
/// reference of the `exact` lights: the error the GL fit adds and the cost of the exact
/// terms on the GPU.
pub fn falloff_rows(
    ctx: &GpuContext,
    sizes: &Sizes,
    case: &str,
    fitted: Vec<phong_scene::SceneLight>,
    exact: Vec<phong_scene::SceneLight>,
    progress: &mut dyn Progress,
) -> Result<Vec<Row>, BenchError> {
    let size = sizes.frame;
    // 16,384 triangles a sphere: per fragment, the tessellation alone then stays near
    // 1/255 (the shading section), so the falloff's own error shows.
    let (grid, level) = (4, (64, 128));
    let exact_scene = grid_with_lights(grid, level, exact);
    let study = GridStudy::new(&exact_scene, grid, size);
    let mut rows = Vec::new();
    for (variant, scene) in [
        (
            "GL fit (cos^e, inverse square + a0)",
            grid_with_lights(grid, level, fitted),
        ),
        ("exact KHR falloff in the shader", exact_scene.clone()),
    ] {
        progress.step(&format!("GPU falloff: {case}, {variant}"));
        let m = study.measure(
            ctx,
            &scene,
            level,
            &study_settings(Shading::Fragment),
            sizes.gpu_runs,
        )?;
        rows.push(m.row(format!("{case}, GPU {}x{}", size.0, size.1), variant));
    }
    Ok(rows)
}
