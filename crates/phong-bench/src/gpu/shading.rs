//! The shading section: per-vertex against per-fragment shading of one lit sphere over
//! tessellations and resolutions.

use phong_render::workload::{LightKind, sphere_grid};
use phong_render::{GpuContext, Shading};

use super::{GridStudy, study_settings, triangles};
use crate::report::{ErrorUnit, Section};
use crate::{BenchError, Progress, Sizes, plot};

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
