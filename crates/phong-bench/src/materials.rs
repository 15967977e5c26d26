//! Material mapping: glTF metallic-roughness to Phong by the closed form, by the
//! least-squares fits of the shininess (to the radiance, and to the displayed colour:
//! phong's default), and by assimp's `1000 (1 - r)^2`, each measured against the glTF
//! reference BRDF over the importer's grid of light and view directions
//! (`phong_scene::mapping`) on both measures, and timed per material.

use glam::Vec3;
use phong_scene::mapping::{
    BrdfError, MappingChoice, MaterialFit, assimp_terms, fit_metallic_roughness,
    from_metallic_roughness, map_metallic_roughness,
};
use phong_scene::{MaterialSource, Scene};

use crate::report::{ErrorUnit, Row, Section};
use crate::stats::{ErrorSummary, ONE_STEP};
use crate::timing::measure;
use crate::{BenchError, Progress, Sizes};

/// A metallic-roughness material to map.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MrMaterial {
    /// Linear base colour.
    pub base_color: Vec3,
    /// Metallic factor.
    pub metallic: f32,
    /// Roughness factor.
    pub roughness: f32,
}

/// Groups of materials: dielectric and metal grids (three base colours, roughness 0.1 to
/// 0.9), and the factors of every metallic-roughness material of each real model.
#[must_use]
pub fn groups(real: &[(String, Scene)]) -> Vec<(String, Vec<MrMaterial>)> {
    let colours = [
        Vec3::new(0.8, 0.8, 0.8),
        Vec3::new(0.8, 0.1, 0.1),
        Vec3::new(1.0, 0.77, 0.34),
    ];
    let grid = |metallic: f32| {
        colours
            .iter()
            .flat_map(|&c| {
                [0.1f32, 0.3, 0.5, 0.7, 0.9].map(|roughness| MrMaterial {
                    base_color: c,
                    metallic,
                    roughness,
                })
            })
            .collect::<Vec<_>>()
    };
    let mut groups = vec![
        ("grid: dielectrics (metallic 0)".to_owned(), grid(0.0)),
        ("grid: metals (metallic 1)".to_owned(), grid(1.0)),
    ];
    for (name, scene) in real {
        let materials: Vec<MrMaterial> = scene
            .materials
            .iter()
            .filter_map(|m| match m.source {
                MaterialSource::MetallicRoughness {
                    base_color,
                    metallic,
                    roughness,
                    ..
                } => Some(MrMaterial {
                    base_color: Vec3::new(base_color[0], base_color[1], base_color[2]),
                    metallic,
                    roughness,
                }),
                _ => None,
            })
            .collect();
        if !materials.is_empty() {
            groups.push((
                format!("{name} ({} materials, factors)", materials.len()),
                materials,
            ));
        }
    }
    groups
}

/// Aggregate over materials: the largest max, the RMS of the RMS errors, and the
/// fraction of materials whose RMS error exceeds 1/255; of the displayed colours when
/// `displayed`, else of the radiance.
fn aggregate(errors: &[BrdfError], displayed: bool) -> ErrorSummary {
    let n = errors.len().max(1) as f64;
    let measure = |e: &BrdfError| {
        if displayed {
            (e.displayed_rms, e.displayed_max)
        } else {
            (e.rms, e.max)
        }
    };
    ErrorSummary {
        max: errors.iter().map(|e| measure(e).1).fold(0.0, f64::max),
        rms: (errors.iter().map(|e| measure(e).0.powi(2)).sum::<f64>() / n).sqrt(),
        over_one_step: errors.iter().filter(|e| measure(e).0 > ONE_STEP).count() as f64 / n,
        count: errors.len(),
    }
}

/// The material mapping section.
pub fn section(
    sizes: &Sizes,
    real: &[(String, Scene)],
    progress: &mut dyn Progress,
) -> Result<Section, BenchError> {
    let mut rows = Vec::new();
    for (group, materials) in groups(real) {
        progress.step(&format!("Material mapping: {group}"));
        let errors: Vec<_> = materials
            .iter()
            .map(|m| {
                map_metallic_roughness(m.base_color, m.metallic, m.roughness, MaterialFit::Radiance)
                    .1
            })
            .collect();
        let per_material = |t: crate::timing::Timing| crate::timing::Timing {
            median_s: t.median_s / materials.len() as f64,
            min_s: t.min_s / materials.len() as f64,
            max_s: t.max_s / materials.len() as f64,
            runs: t.runs,
        };
        let time = |terms: &dyn Fn(&MrMaterial) -> f32| {
            measure(sizes.runs, || {
                Ok::<_, BenchError>(std::hint::black_box(
                    materials.iter().map(terms).sum::<f32>(),
                ))
            })
            .map(|(t, _)| t)
        };
        let closed =
            time(&|m| from_metallic_roughness(m.base_color, m.metallic, m.roughness).shininess)?;
        let fitted = time(&|m| {
            fit_metallic_roughness(m.base_color, m.metallic, m.roughness)
                .terms
                .shininess
        })?;
        let assimp = time(&|m| assimp_terms(m.base_color, m.roughness).shininess)?;
        let mapped = |fit| {
            time(&move |m: &MrMaterial| {
                map_metallic_roughness(m.base_color, m.metallic, m.roughness, fit)
                    .0
                    .shininess
            })
        };
        let radiance_choice = mapped(MaterialFit::Radiance)?;
        let displayed_fit = mapped(MaterialFit::Displayed)?;
        let chosen: Vec<BrdfError> = errors.iter().map(|e| e.of_used()).collect();
        let fitted_count = errors
            .iter()
            .filter(|e| e.used == MappingChoice::Fitted)
            .count();
        let candidates = [
            (
                "closed form",
                closed,
                errors.iter().map(|e| e.closed_form).collect::<Vec<_>>(),
                String::new(),
            ),
            (
                "radiance fit",
                fitted,
                errors.iter().map(|e| e.fitted).collect(),
                String::new(),
            ),
            (
                "assimp 1000 (1 - r)^2",
                assimp,
                errors.iter().map(|e| e.assimp).collect(),
                String::new(),
            ),
            (
                "radiance choice (the better of closed form and fit; --material-fit radiance)",
                radiance_choice,
                chosen,
                format!("fit chosen for {fitted_count} of {}", materials.len()),
            ),
            (
                "displayed fit (phong's default)",
                displayed_fit,
                errors.iter().map(|e| e.displayed).collect(),
                String::new(),
            ),
        ];
        for displayed in [false, true] {
            for (variant, time, errs, note) in &candidates {
                let measure = if displayed { "displayed" } else { "radiance" };
                let mut row = Row::new(&group, format!("{variant}, {measure} error"));
                row.time = Some(per_material(*time));
                row.error = Some(aggregate(errs, displayed));
                row.note.clone_from(note);
                rows.push(row);
            }
        }
    }
    let mut section = Section {
        id: "materials",
        title: "Material mapping against the glTF reference BRDF".to_owned(),
        text: "Each mapping's Phong colour (diffuse n.l plus specular (n.h)^shininess under \
               a unit white light) against the glTF 2.0 reference BRDF times pi n.l, over \
               the importer's 33 x 33 grid of light and view directions (polar angles up \
               to 60 degrees), linear RGB, on two measures: the radiance, unclamped (the \
               reference's highlight of smooth materials far exceeds 1), and the \
               displayed colour (both clamped to [0, 1], as a display shows them). \
               Per group: max is the largest difference of \
               any material, RMS the RMS over materials of each material's RMS error. \
               Times are per material. Real models: the materials' factors (their \
               textures modulate these per texel)."
            .to_owned(),
        error_unit: ErrorUnit::Plain,
        rows,
        ..Section::default()
    };
    let mut findings = String::from("Measured in this run (lowest RMS error per group):\n\n");
    for case in crate::cases(&section) {
        for measure in ["radiance error", "displayed error"] {
            let best = section
                .rows
                .iter()
                .filter(|r| r.case == case && r.variant.ends_with(measure))
                .filter(|r| !r.variant.starts_with("radiance choice"))
                .filter_map(|r| Some((r, r.error?.rms)))
                .min_by(|a, b| a.1.total_cmp(&b.1));
            if let Some((row, rms)) = best {
                findings.push_str(&format!("- {case}: {} (RMS {rms:.3e}).\n", row.variant));
            }
        }
    }
    section.findings = findings;
    section.plots.push(crate::pareto_plot(
        &section,
        "materials_time_vs_error",
        "Material mappings: time per material against max error",
        |r| r.time.map(|t| t.median_s),
        "seconds per material",
        crate::GroupBy::Variant,
    ));
    if let Some(plot) = section.plots.last_mut() {
        plot.y_label = "max error (linear RGB, unclamped)".to_owned();
        plot.guides.clear();
    }
    Ok(section)
}
