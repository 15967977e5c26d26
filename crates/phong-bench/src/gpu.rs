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
use phong_render::{GpuContext, Offscreen, RenderSettings, Shading, View};
use phong_scene::Scene;
use rayon::prelude::*;

use crate::report::{ErrorUnit, Row, Section};
use crate::stats::{ErrorAccumulator, ErrorSummary};
use crate::timing::measure;
use crate::{BenchError, Progress, Sizes, plot};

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
        msaa: false,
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

/// Per-vertex against per-fragment shading of one lit sphere over the tessellations of
/// `sizes`, at each resolution.
pub fn shading_section(
    ctx: &GpuContext,
    sizes: &Sizes,
    progress: &mut dyn Progress,
) -> Result<Section, BenchError> {
    let mut rows = Vec::new();
    let mut plots = Vec::new();
    for &size in &sizes.resolutions {
        let study = GridStudy::new(&sphere_grid(1, 4, 8, 1, LightKind::Point), 1, size);
        let mut curves: [Vec<(f64, f64)>; 2] = [Vec::new(), Vec::new()];
        let mut times: [Vec<(f64, f64)>; 2] = [Vec::new(), Vec::new()];
        for &level in &sizes.sphere_levels {
            let scene = sphere_grid(1, level.0, level.1, 1, LightKind::Point);
            for (k, shading) in [Shading::Vertex, Shading::Fragment].into_iter().enumerate() {
                let name = if shading == Shading::Vertex {
                    "per vertex"
                } else {
                    "per fragment"
                };
                progress.step(&format!(
                    "GPU shading: {} triangles {name} at {}x{}",
                    triangles(level),
                    size.0,
                    size.1
                ));
                let m =
                    study.measure(ctx, &scene, level, &study_settings(shading), sizes.gpu_runs)?;
                let mut row = m.row(
                    format!("sphere at {}x{}", size.0, size.1),
                    format!("{name}, {} triangles", triangles(level)),
                );
                row.parameter = Some(triangles(level) as f64);
                curves[k].push((triangles(level) as f64, m.error.max));
                times[k].push((m.timing.median_s, m.error.max));
                rows.push(row);
            }
        }
        let crossing = |curve: &[(f64, f64)]| {
            curve
                .iter()
                .find(|p| p.1 <= crate::stats::ONE_STEP)
                .map(|p| format!("{:.0}", p.0))
                .unwrap_or_else(|| "not reached".to_owned())
        };
        plots.push(plot::Plot {
            file_stem: format!("shading_error_{}x{}", size.0, size.1),
            title: format!(
                "Sphere at {}x{}: max error against triangles (1/255 first reached: vertex {}, fragment {})",
                size.0,
                size.1,
                crossing(&curves[0]),
                crossing(&curves[1])
            ),
            x_label: "triangles".to_owned(),
            y_label: "max error against the exact sphere (colour units)".to_owned(),
            series: vec![
                plot::Series::line("per vertex (Gouraud)", curves[0].clone()),
                plot::Series::line("per fragment (Phong)", curves[1].clone()),
            ],
            guides: vec![(crate::stats::ONE_STEP, "1/255".to_owned())],
        });
        plots.push(plot::Plot {
            file_stem: format!("shading_time_vs_error_{}x{}", size.0, size.1),
            title: format!(
                "Sphere at {}x{}: frame time against max error",
                size.0, size.1
            ),
            x_label: "frame time (s)".to_owned(),
            y_label: "max error (colour units)".to_owned(),
            series: vec![
                plot::Series::line("per vertex", times[0].clone()),
                plot::Series::line("per fragment", times[1].clone()),
                plot::Series::line(
                    "Pareto front",
                    crate::pareto_front(&[times[0].clone(), times[1].clone()].concat()),
                ),
            ],
            guides: vec![(crate::stats::ONE_STEP, "1/255".to_owned())],
        });
    }
    let mut findings = String::from("Measured in this run:\n\n");
    for plot in plots
        .iter()
        .filter(|p| p.file_stem.starts_with("shading_error"))
    {
        let first = |k: usize| {
            plot.series[k]
                .points
                .iter()
                .find(|p| p.1 <= crate::stats::ONE_STEP)
                .map_or_else(
                    || "no tessellation measured".to_owned(),
                    |p| format!("{:.0} triangles", p.0),
                )
        };
        findings.push_str(&format!(
            "- {}: the max error first falls to 1/255 at {} per vertex and at {} per fragment.\n",
            plot.file_stem.trim_start_matches("shading_error_"),
            first(0),
            first(1)
        ));
    }
    Ok(Section {
        findings,
        id: "gpu-shading",
        title: "GPU shading: per vertex against per fragment".to_owned(),
        text: "One unit sphere (UV-tessellated, 2 x rings x segments triangles), one \
               attenuated point light with a specular highlight (shininess 32), seen from \
               above through an orthographic camera; no multisampling. Error: per pixel, \
               the largest channel difference from the f64 reference of the exact sphere \
               (clamped, sRGB-encoded), over the pixels inside the tessellated outline. \
               Times are whole frames (render and wait) on the adapter named above."
            .to_owned(),
        error_unit: ErrorUnit::Colour,
        rows,
        plots,
        ..Section::default()
    })
}

/// Specialised against generic pipelines, and light culling thresholds, on sphere grids
/// with many lights.
pub fn pipeline_section(
    ctx: &GpuContext,
    sizes: &Sizes,
    real: &[(String, Scene)],
    progress: &mut dyn Progress,
) -> Result<(Section, Section), BenchError> {
    let size = sizes.frame;
    let grid = 6;
    let level = (24, 48);
    let mut spec_rows = Vec::new();
    for (kind, lights) in [
        (LightKind::Point, 8),
        (LightKind::Spot, 8),
        (LightKind::Directional, 64),
    ] {
        let scene = sphere_grid(grid, level.0, level.1, lights, kind);
        let study = GridStudy::new(&scene, grid, size);
        for specialize in [true, false] {
            let variant = if specialize { "specialised" } else { "generic" };
            progress.step(&format!(
                "GPU pipelines: {lights} {kind:?} lights, {variant}"
            ));
            let settings = RenderSettings {
                specialize,
                ..study_settings(Shading::Fragment)
            };
            let m = study.measure(ctx, &scene, level, &settings, sizes.gpu_runs)?;
            spec_rows.push(m.row(
                format!(
                    "6x6 spheres, {lights} {kind:?} lights, {}x{}",
                    size.0, size.1
                ),
                variant,
            ));
        }
    }
    for (name, scene) in real {
        let mut scene = scene.clone();
        scene.add_default_lights();
        let view = View::new(
            &scene,
            phong_render::CameraChoice::Orbit(phong_render::Orbit::default()),
            size.0,
            size.1,
        )?;
        let mut off = Offscreen::with_context(ctx.clone(), &scene)?;
        let mut images = Vec::new();
        for specialize in [true, false] {
            let variant = if specialize { "specialised" } else { "generic" };
            progress.step(&format!("GPU pipelines: {name}, {variant}"));
            let settings = RenderSettings {
                specialize,
                ..RenderSettings::for_scene(&scene)
            };
            let (t, image) =
                timed_render(&mut off, &scene, &view, &settings, size, sizes.gpu_runs)?;
            let mut row = Row::new(
                format!("{name}, snapshot settings, {}x{}", size.0, size.1),
                variant,
            );
            row.time = Some(t);
            images.push(image);
            spec_rows.push(row);
        }
        let diff: ErrorAccumulator = images[0]
            .pixels()
            .zip(images[1].pixels())
            .map(|(a, b)| {
                (0..3)
                    .map(|c| f64::from(a.0[c].abs_diff(b.0[c])) / 255.0)
                    .fold(0.0, f64::max)
            })
            .collect();
        if let Some(row) = spec_rows.last_mut() {
            row.error = Some(diff.summary());
            row.note = "error: against the specialised image (no f64 reference for a real mesh)"
                .to_owned();
        }
    }
    let mut specialisation = Section {
        id: "gpu-specialisation",
        title: "GPU: specialised against generic pipelines".to_owned(),
        text: "Specialised pipelines leave out what a scene does not use (light kinds, \
               attenuation, cones, specular terms, textures) through WGSL override \
               constants; the generic pipeline evaluates everything. Sphere grids: per \
               fragment, error against the analytic f64 reference as in the shading \
               section. Real models: the `phong snapshot` defaults (per fragment, shadows, \
               ground, 4x MSAA) with the default key and fill lights added."
            .to_owned(),
        error_unit: ErrorUnit::Colour,
        rows: spec_rows,
        ..Section::default()
    };
    let mut findings = String::from("Measured in this run:\n\n");
    for case in crate::cases(&specialisation) {
        let row = |v: &str| crate::find_row(&specialisation, &case, v);
        if let Some(ratio) = crate::time_ratio(row("generic"), row("specialised")) {
            findings.push_str(&format!(
                "- {case}: the generic pipeline takes {ratio:.2}x the specialised one's frame time.\n"
            ));
        }
    }
    specialisation.findings = findings;
    specialisation.plots.push(crate::pareto_plot(
        &specialisation,
        "specialisation_time_vs_error",
        "Specialised and generic pipelines: frame time against max error",
        |r| r.time.map(|t| t.median_s),
        "frame time (s)",
        crate::GroupBy::Case,
    ));

    // Culling thresholds: many weak attenuated lights over the grid.
    let mut cull_rows = Vec::new();
    let lights = 64;
    let scene = sphere_grid(grid, level.0, level.1, lights, LightKind::Point);
    let study = GridStudy::new(&scene, grid, size);
    let mut points = Vec::new();
    for steps in [0.0f32, 0.05, 0.25, 1.0, 4.0, 16.0] {
        progress.step(&format!("GPU light culling: threshold {steps}/255"));
        let settings = RenderSettings {
            cull_threshold: steps / 255.0,
            ..study_settings(Shading::Fragment)
        };
        let m = study.measure(ctx, &scene, level, &settings, sizes.gpu_runs)?;
        let mut row = m.row(
            format!("6x6 spheres, {lights} point lights, {}x{}", size.0, size.1),
            format!("threshold {steps}/255"),
        );
        row.parameter = Some(f64::from(steps));
        points.push((m.timing.median_s, m.error.max));
        cull_rows.push(row);
    }
    let mut culling = Section {
        id: "gpu-culling",
        title: "GPU: light culling thresholds".to_owned(),
        text: "Each draw skips the lights whose largest possible contribution to the \
               object's bounding sphere is below the threshold (0: only lights that \
               provably contribute nothing, beyond a range or outside a cone). 64 point \
               lights attenuated (1, 0, 0.05) over a 6 x 6 sphere grid; per fragment; \
               error against the analytic f64 reference with every light."
            .to_owned(),
        error_unit: ErrorUnit::Colour,
        rows: cull_rows,
        ..Section::default()
    };
    let exact = culling.rows.first().and_then(|r| r.time);
    let best = culling
        .rows
        .iter()
        .filter(|r| r.error.is_some_and(|e| e.max <= crate::stats::ONE_STEP))
        .filter_map(|r| Some((r, r.time?)))
        .min_by(|a, b| a.1.median_s.total_cmp(&b.1.median_s));
    if let (Some(exact), Some((row, time))) = (exact, best) {
        // Overlapping run ranges: the saving is not told apart from the machine's noise.
        let distinct = time.max_s < exact.min_s;
        culling.findings = format!(
            "Measured in this run: the fastest threshold whose max error stays within 1/255 \
             is {} at {:.0}% of the exact frame time ({}). Each culled light may add up to \
             the threshold, so with many lights the error grows well past it.",
            row.variant.trim_start_matches("threshold "),
            100.0 * time.median_s / exact.median_s,
            if distinct {
                "every run faster than every exact run"
            } else {
                "the runs' ranges overlap: not told apart from the noise of this machine"
            }
        );
    }
    culling.plots.push(crate::pareto_plot(
        &culling,
        "culling_time_vs_error",
        "Light culling: frame time against max error",
        |r| r.time.map(|t| t.median_s),
        "frame time (s)",
        crate::GroupBy::Case,
    ));
    Ok((specialisation, culling))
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
