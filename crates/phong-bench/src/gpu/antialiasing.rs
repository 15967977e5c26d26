//! Anti-aliasing as a trade-off: each choice phong offers (4x MSAA, FXAA, none) timed, and
//! its error measured against a 16x-supersampled reference of the same view.
//!
//! The reference is the same scene and view rendered without multisampling at 4x the
//! width and height, each 4 x 4 block box-filtered into one pixel: 16 samples a pixel
//! on an ordered grid. It averages in the same encoded 8-bit space as the 4x MSAA
//! resolve (the colour target is `Rgba8Unorm`, sRGB-encoded by the shader), so that the
//! error measures coverage, not a colour space. Edge pixels are those whose 16 samples
//! spread over more than [`EDGE_CONTRAST_STEPS`] 8-bit steps: the pixels an edge (of a
//! silhouette, a shadow, a texture's discontinuity) crosses, where anti-aliasing
//! matters; elsewhere every choice gives the same colour up to shading-rate differences.

use phong_render::{AntiAliasing, GpuContext, Offscreen, RenderSettings, View};
use phong_scene::Scene;

use super::{real_model_view, timed_render};
use crate::report::{ErrorUnit, Row, Section};
use crate::stats::ErrorAccumulator;
use crate::timing::Timing;
use crate::{BenchError, Progress, Sizes};

/// Samples per pixel side of the reference (16 a pixel).
pub const REFERENCE_FACTOR: u32 = 4;

/// The spread of a pixel's reference samples, in 8-bit steps of some channel, past which
/// it is an edge pixel: a discontinuity, not the shading's gradient across the pixel
/// (a few steps at most at these sizes).
pub const EDGE_CONTRAST_STEPS: u8 = 16;

/// A reference image: per pixel the mean of its samples (0 to 1 per channel, in the
/// encoded 8-bit scale) and whether it is an edge pixel ([`EDGE_CONTRAST_STEPS`]).
pub struct Reference {
    width: u32,
    height: u32,
    mean: Vec<[f64; 3]>,
    edge: Vec<bool>,
}

impl Reference {
    /// Box-filters `image`, rendered at `factor` times the width and height, into
    /// pixels. Sizes that are not a multiple of `factor` drop the partial blocks.
    #[must_use]
    pub fn from_supersampled(image: &image::RgbaImage, factor: u32) -> Self {
        let factor = factor.max(1);
        let (width, height) = (image.width() / factor, image.height() / factor);
        let samples = f64::from(factor * factor);
        let mut mean = Vec::with_capacity((width * height) as usize);
        let mut edge = Vec::with_capacity((width * height) as usize);
        for y in 0..height {
            for x in 0..width {
                let mut sum = [0.0; 3];
                let (mut low, mut high) = ([u8::MAX; 3], [0_u8; 3]);
                for sy in 0..factor {
                    for sx in 0..factor {
                        let p = image.get_pixel(x * factor + sx, y * factor + sy).0;
                        for c in 0..3 {
                            sum[c] += f64::from(p[c]) / 255.0;
                            low[c] = low[c].min(p[c]);
                            high[c] = high[c].max(p[c]);
                        }
                    }
                }
                mean.push(sum.map(|s| s / samples));
                edge.push((0..3).any(|c| high[c] - low[c] > EDGE_CONTRAST_STEPS));
            }
        }
        Self {
            width,
            height,
            mean,
            edge,
        }
    }
}

/// The error of an image against a [`Reference`]: per pixel the largest channel error,
/// in units of full scale (1/255 is one 8-bit step).
#[derive(Clone, Copy, Debug, Default)]
pub struct AaError {
    /// Every pixel.
    pub all: ErrorAccumulator,
    /// Mean over every pixel.
    pub mean: f64,
    /// Mean over the edge pixels.
    pub edge_mean: f64,
    /// Largest over the edge pixels.
    pub edge_max: f64,
    /// The fraction of pixels that are edge pixels.
    pub edge_fraction: f64,
}

/// Measures `image` against `reference` (of the same size; a different size compares
/// the common part).
#[must_use]
pub fn aa_error(image: &image::RgbaImage, reference: &Reference) -> AaError {
    let (width, height) = (
        image.width().min(reference.width),
        image.height().min(reference.height),
    );
    let mut all = ErrorAccumulator::default();
    let (mut sum, mut edge_sum, mut edge_max, mut edges) = (0.0, 0.0, 0.0_f64, 0_usize);
    for y in 0..height {
        for x in 0..width {
            let i = (y * reference.width + x) as usize;
            let p = image.get_pixel(x, y).0;
            let error = (0..3)
                .map(|c| (f64::from(p[c]) / 255.0 - reference.mean[i][c]).abs())
                .fold(0.0, f64::max);
            all.add(error);
            sum += error;
            if reference.edge[i] {
                edge_sum += error;
                edge_max = edge_max.max(error);
                edges += 1;
            }
        }
    }
    let pixels = (width * height).max(1) as f64;
    AaError {
        all,
        mean: sum / pixels,
        edge_mean: edge_sum / edges.max(1) as f64,
        edge_max,
        edge_fraction: edges as f64 / pixels,
    }
}

/// The choices measured, in the report's order.
const CHOICES: [AntiAliasing; 3] = [AntiAliasing::Msaa4, AntiAliasing::Fxaa, AntiAliasing::None];

/// One choice on one view: its frame time and its error against the 16x reference.
pub struct AaMeasurement {
    /// The choice.
    pub choice: AntiAliasing,
    /// Frame times.
    pub time: Timing,
    /// Error against the reference.
    pub error: AaError,
}

/// Each of [`CHOICES`] on `scene` (uploaded on `off`) seen through `view` at `size` at the
/// snapshot defaults, timed over `runs` frames and measured against its 16x reference.
pub fn measure_choices(
    off: &mut Offscreen,
    scene: &Scene,
    view: &View,
    size: (u32, u32),
    runs: usize,
) -> Result<Vec<AaMeasurement>, BenchError> {
    let plain = RenderSettings::for_scene(scene);
    let (big, _) = off.render_view(
        scene,
        view,
        &RenderSettings {
            antialiasing: AntiAliasing::None,
            ..plain
        },
        size.0 * REFERENCE_FACTOR,
        size.1 * REFERENCE_FACTOR,
    )?;
    let reference = Reference::from_supersampled(&big, REFERENCE_FACTOR);
    CHOICES
        .iter()
        .map(|&choice| {
            let settings = RenderSettings {
                antialiasing: choice,
                ..plain
            };
            let (time, image) = timed_render(off, scene, view, &settings, size, runs)?;
            Ok(AaMeasurement {
                choice,
                time,
                error: aa_error(&image, &reference),
            })
        })
        .collect()
}

/// 4x MSAA, FXAA and none on the bundled scene and the real models, at the snapshot
/// defaults (per fragment, shadows, ground, the default key and fill lights where a
/// model has no lights): frame time, and error against the 16x reference; and whether
/// the CPU adapters' default keeps its bound on each.
pub fn antialiasing_section(
    ctx: &GpuContext,
    sizes: &Sizes,
    real: &[(String, Scene)],
    progress: &mut dyn Progress,
) -> Result<Section, BenchError> {
    let size = sizes.frame;
    let mut rows = Vec::new();
    let mut findings = String::from("Measured in this run:\n\n");
    let mut worst_fxaa_edge = 0.0_f64;
    for (name, scene) in real {
        progress.step(&format!("Anti-aliasing: {name}"));
        let (scene, view, mut off) = real_model_view(ctx, scene, size)?;
        let case = format!("{name}, {}x{}", size.0, size.1);
        let measured = measure_choices(&mut off, &scene, &view, size, sizes.gpu_runs)?;
        for m in &measured {
            let mut row = Row::new(case.clone(), m.choice.name());
            row.time = Some(m.time);
            row.error = Some(m.error.all.summary());
            row.note = format!(
                "mean {:.2}/255; edge pixels ({:.1}%): mean {:.1}/255, max {:.0}/255",
                m.error.mean * 255.0,
                m.error.edge_fraction * 100.0,
                m.error.edge_mean * 255.0,
                m.error.edge_max * 255.0
            );
            rows.push(row);
        }
        if let [msaa, fxaa, none] = &measured[..] {
            worst_fxaa_edge = worst_fxaa_edge.max(fxaa.error.edge_mean);
            findings.push_str(&format!(
                "- {case}: FXAA takes {:.2}x and no anti-aliasing {:.2}x the time of 4x \
                 MSAA; the mean error over edge pixels is {:.1}/255 with 4x MSAA, {:.1}/255 \
                 with FXAA, {:.1}/255 with none.\n",
                fxaa.time.median_s / msaa.time.median_s,
                none.time.median_s / msaa.time.median_s,
                msaa.error.edge_mean * 255.0,
                fxaa.error.edge_mean * 255.0,
                none.error.edge_mean * 255.0
            ));
        }
    }
    let bound = AntiAliasing::CPU_DEFAULT_EDGE_ERROR_BOUND;
    findings.push_str(&format!(
        "\nThe default (`--aa auto`) is FXAA on a CPU adapter, where multisampling \
         costs most (the times above), as long as FXAA's mean error over edge \
         pixels stays within {:.0}/255; 4x MSAA, the most accurate choice, on a GPU. \
         This run's adapter is {}: `auto` draws {}. FXAA's largest mean edge error \
         here is {:.1}/255: {}.\n",
        bound * 255.0,
        ctx.adapter_description(),
        AntiAliasing::Auto.resolve(ctx).name(),
        worst_fxaa_edge * 255.0,
        if worst_fxaa_edge <= bound {
            "within the bound, so the CPU default holds"
        } else {
            "PAST THE BOUND: the CPU default should be 4x MSAA"
        }
    ));
    Ok(Section {
        id: "antialiasing",
        title: "Anti-aliasing: 4x MSAA, FXAA and none".to_owned(),
        text: format!(
            "Each choice renders the same view; the reference is that view rendered without \
             multisampling at {REFERENCE_FACTOR}x the width and height and box-filtered: 16 \
             samples a pixel, averaged in the same encoded 8-bit space as the 4x MSAA \
             resolve. Errors are per pixel, the largest channel's; edge pixels are those \
             whose 16 reference samples spread over more than {EDGE_CONTRAST_STEPS} 8-bit \
             steps in a channel (silhouettes, shadow and ground edges, texture \
             discontinuities), the others differ by shading gradients only. The snapshot defaults (per fragment, shadows, \
             ground), with the default key and fill lights where a model has none."
        ),
        error_unit: ErrorUnit::Colour,
        rows,
        findings,
        ..Section::default()
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The edge: the half-plane below `y = SLOPE * x + OFFSET` (pixel units, y down) is
    /// white, the rest black.
    const SLOPE: f64 = 0.37;
    const OFFSET: f64 = 3.3;
    const SIZE: u32 = 24;

    fn inside(x: f64, y: f64) -> bool {
        y > SLOPE * x + OFFSET
    }

    /// The exact coverage of pixel `(px, py)`: the integral over the pixel's width of
    /// the covered part of each vertical line (piecewise linear in x, integrated by the
    /// midpoint rule on 4096 strips: exact to 1e-7 for a line).
    fn coverage(px: u32, py: u32) -> f64 {
        let strips = 4096;
        let (x0, y0) = (f64::from(px), f64::from(py));
        (0..strips)
            .map(|k| {
                let x = x0 + (f64::from(k) + 0.5) / f64::from(strips);
                // The covered part of [y0, y0 + 1] is where y > the line.
                (y0 + 1.0 - (SLOPE * x + OFFSET).clamp(y0, y0 + 1.0)) / f64::from(strips)
            })
            .sum()
    }

    /// The edge point-sampled at `factor` x `factor` sample centres a pixel.
    fn sampled(factor: u32) -> image::RgbaImage {
        image::RgbaImage::from_fn(SIZE * factor, SIZE * factor, |x, y| {
            let (sx, sy) = (
                (f64::from(x) + 0.5) / f64::from(factor),
                (f64::from(y) + 0.5) / f64::from(factor),
            );
            if inside(sx, sy) {
                image::Rgba([255, 255, 255, 255])
            } else {
                image::Rgba([0, 0, 0, 255])
            }
        })
    }

    #[test]
    fn the_measure_of_an_analytic_edge_matches_its_exact_coverage() {
        // A fine reference (64 x 64 samples a pixel) is the exact coverage to within
        // the sampling's discrepancy, 2/64 on a straight edge.
        let fine = Reference::from_supersampled(&sampled(64), 64);
        let mut exact_edges = 0;
        for py in 0..SIZE {
            for px in 0..SIZE {
                let i = (py * SIZE + px) as usize;
                let c = coverage(px, py);
                assert!(
                    (fine.mean[i][0] - c).abs() <= 2.0 / 64.0,
                    "({px}, {py}): {c}"
                );
                // The samples differ exactly where the edge crosses the pixel.
                if c > 0.01 && c < 0.99 {
                    exact_edges += 1;
                    assert!(fine.edge[i], "({px}, {py}) is crossed, coverage {c}");
                } else if c == 0.0 || c == 1.0 {
                    assert!(!fine.edge[i], "({px}, {py}) is not crossed");
                }
            }
        }
        assert!(exact_edges >= SIZE as usize, "{exact_edges} crossed pixels");

        // An aliased image (one sample at each pixel's centre) is wrong on edge pixels
        // by |centre sample - coverage|, and right elsewhere: the measure gives the
        // mean and the max of that, computed here from the exact coverage.
        let aliased = sampled(1);
        let error = aa_error(&aliased, &fine);
        let (mut sum, mut max, mut count) = (0.0, 0.0_f64, 0);
        for py in 0..SIZE {
            for px in 0..SIZE {
                if !fine.edge[(py * SIZE + px) as usize] {
                    continue;
                }
                let centre = if inside(f64::from(px) + 0.5, f64::from(py) + 0.5) {
                    1.0
                } else {
                    0.0
                };
                let e = (centre - coverage(px, py)).abs();
                sum += e;
                max = max.max(e);
                count += 1;
            }
        }
        let tolerance = 2.0 / 64.0;
        assert!((error.edge_mean - sum / f64::from(count)).abs() <= tolerance);
        assert!((error.edge_max - max).abs() <= tolerance);
        assert!(error.edge_mean > 0.15, "aliasing is visible: {error:?}");
        let pixels = f64::from(SIZE * SIZE);
        assert!((error.edge_fraction - f64::from(count) / pixels).abs() < 1e-12);
        // Off the edge the aliased image is exact, so the mean over all pixels is the
        // edge mean diluted.
        assert!((error.mean - error.edge_mean * error.edge_fraction).abs() < 1e-12);

        // The 16x reference of the same edge is within a quarter of exact (each of its
        // 4 columns of samples counts its covered length to within one sample of 4),
        // and an image equal to it up to 8-bit rounding measures half a step at most.
        let reference = Reference::from_supersampled(&sampled(REFERENCE_FACTOR), REFERENCE_FACTOR);
        for py in 0..SIZE {
            for px in 0..SIZE {
                let i = (py * SIZE + px) as usize;
                assert!((reference.mean[i][0] - coverage(px, py)).abs() <= 0.25 + 2.0 / 64.0);
            }
        }
        let quantised = image::RgbaImage::from_fn(SIZE, SIZE, |x, y| {
            let v = (reference.mean[(y * SIZE + x) as usize][0] * 255.0).round() as u8;
            image::Rgba([v, v, v, 255])
        });
        let own = aa_error(&quantised, &reference);
        assert!(own.all.summary().max <= 0.5 / 255.0 + 1e-12, "{own:?}");
    }
}
