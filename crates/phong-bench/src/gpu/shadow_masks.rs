//! Shadow masks as a trade-off: screen-space masks (exact at every pixel, drawn again at
//! every camera move) against plane-space ones (drawn once on the ground's square, kept
//! while only the camera moves), timed over an orbit and measured against the 16x
//! reference of the anti-aliasing section.

use phong_render::{
    AntiAliasing, CameraChoice, GpuContext, Offscreen, Orbit, RenderSettings, ShadowMasks, View,
};
use phong_scene::Scene;

use super::antialiasing::{REFERENCE_FACTOR, Reference, aa_error};
use crate::report::{ErrorUnit, Row, Section};
use crate::timing::measure;
use crate::{BenchError, Progress, Sizes};

/// The viewer's benchmark lights for FlightHelmet (docs/PERFORMANCE.md): eight lights, so
/// eight shadow masks.
const EIGHT_LIGHTS: &str =
    include_str!("../../../../assets/examples/flight-helmet-eight-lights.json");

/// `real` and, where FlightHelmet is among them, FlightHelmet with [`EIGHT_LIGHTS`].
fn cases(real: &[(String, Scene)]) -> Result<Vec<(String, Scene)>, BenchError> {
    let mut cases = real.to_vec();
    if let Some((_, helmet)) = real.iter().find(|(name, _)| name == "FlightHelmet") {
        let edits = phong_format::LightEdits::parse(EIGHT_LIGHTS)
            .map_err(|e| BenchError::Setup(format!("the eight-light edits: {e}")))?;
        let mut lit = helmet.clone();
        // The edits hold lights only: the light model they might change is not used.
        let mut light_model = phong_core::LightModel::GL_DEFAULT;
        lit.apply_light_edits(edits, &mut light_model)
            .map_err(|e| BenchError::Setup(format!("the eight-light edits: {e}")))?;
        cases.push(("FlightHelmet with eight lights".to_owned(), lit));
    }
    Ok(cases)
}

/// Degrees the orbit turns between timed frames (the viewer's scripted orbit's step).
const ORBIT_STEP_DEG: f32 = 2.0;

/// The default orbit turned by `yaw_deg`, at `size`.
fn orbit_view(scene: &Scene, yaw_deg: f32, size: (u32, u32)) -> Result<View, BenchError> {
    let orbit = Orbit::default();
    let turned = Orbit {
        yaw_deg: orbit.yaw_deg + yaw_deg,
        ..orbit
    };
    Ok(View::new(
        scene,
        CameraChoice::Orbit(turned),
        size.0,
        size.1,
    )?)
}

/// Frames of an orbit with `settings`, the masks kept from frame to frame as the viewer
/// keeps them: each timed frame turns the camera by [`ORBIT_STEP_DEG`].
fn orbit_timing(
    off: &mut Offscreen,
    scene: &Scene,
    settings: &RenderSettings,
    size: (u32, u32),
    runs: usize,
) -> Result<crate::timing::Timing, BenchError> {
    let mut frame = 0_u16;
    let (timing, ()) = measure(runs, || -> Result<(), BenchError> {
        frame += 1;
        let view = orbit_view(scene, ORBIT_STEP_DEG * f32::from(frame), size)?;
        off.render_and_wait(scene, &view, settings, size.0, size.1)?;
        Ok(())
    })?;
    Ok(timing)
}

/// Screen-space and plane-space masks on the bundled scene, the real models and
/// FlightHelmet with eight lights at the snapshot defaults (the default key and fill
/// lights where a model has none): the time
/// of a frame while the camera orbits, of one that must draw every mask again (a light
/// moved), the error against the 16x reference, and how far the two choices' images lie
/// apart.
pub fn shadow_masks_section(
    ctx: &GpuContext,
    sizes: &Sizes,
    real: &[(String, Scene)],
    progress: &mut dyn Progress,
) -> Result<Section, BenchError> {
    let size = sizes.frame;
    let mut rows = Vec::new();
    let mut findings = String::from("Measured in this run:\n\n");
    for (name, scene) in cases(real)? {
        progress.step(&format!("Shadow masks: {name}"));
        let (scene, view, mut off) = super::real_model_view(ctx, &scene, size)?;
        let plain = RenderSettings::for_scene(&scene);
        let (big, _) = off.render_view(
            &scene,
            &view,
            &RenderSettings {
                antialiasing: AntiAliasing::None,
                ..plain
            },
            size.0 * REFERENCE_FACTOR,
            size.1 * REFERENCE_FACTOR,
        )?;
        let reference = Reference::from_supersampled(&big, REFERENCE_FACTOR);
        let case = format!("{name}, {}x{}", size.0, size.1);
        let mut images = Vec::new();
        let mut orbit_medians = Vec::new();
        for (masks, label) in [
            (ShadowMasks::Screen, "screen (exact)"),
            (ShadowMasks::Plane, "plane"),
        ] {
            let settings = RenderSettings {
                shadow_masks: masks,
                ..plain
            };
            let orbit = orbit_timing(&mut off, &scene, &settings, size, sizes.gpu_runs)?;
            let (redrawn, image) =
                super::timed_render(&mut off, &scene, &view, &settings, size, sizes.gpu_runs)?;
            let error = aa_error(&image, &reference);
            // The side the view's plane masks took (the frame again, its masks kept).
            let (_, report) = off.render_view(&scene, &view, &settings, size.0, size.1)?;
            let mask_side = report
                .plane_mask_texels
                .map_or_else(String::new, |side| format!("{side} texels a side; "));
            let mut row = Row::new(case.clone(), format!("{label}, orbiting"));
            row.time = Some(orbit);
            row.error = Some(error.all.summary());
            row.note = format!(
                "{mask_side}every mask drawn again: {:.1} ms; mean {:.2}/255; edge pixels ({:.1}%): mean {:.1}/255",
                redrawn.median_s * 1e3,
                error.mean * 255.0,
                error.edge_fraction * 100.0,
                error.edge_mean * 255.0
            );
            rows.push(row);
            orbit_medians.push(orbit.median_s);
            images.push(image);
        }
        if let ([screen, plane], [screen_s, plane_s]) = (&images[..], &orbit_medians[..]) {
            let (differing, largest) = difference(screen, plane);
            findings.push_str(&format!(
                "- {case}: an orbiting frame with plane-space masks takes {:.2}x the time of \
                 one with screen-space masks; {:.3}% of the pixels differ between the two by \
                 more than 1/255, by {largest}/255 at most (shadow edges: bilinear against \
                 per-pixel).\n",
                plane_s / screen_s,
                differing * 100.0,
            ));
        }
    }
    findings.push_str(
        "\nSnapshots use screen-space masks (exact); the viewer's full-quality frames use \
         plane-space ones, which an orbit keeps; its previews read those while they hold \
         (only the camera moved) and else draw screen-space masks of the simplified geometry.\n",
    );
    Ok(Section {
        id: "shadow-masks",
        title: "Shadow masks: screen space against the plane".to_owned(),
        text: format!(
            "Screen-space masks hold one texel a pixel: exact at pixel centres, drawn again \
             whenever the camera moves. Plane-space masks cover the ground's square with as \
             many texels a side as the view needs for a texel to be at most a pixel where it \
             sees the square (up to {}; the note gives the side), sampled bilinearly, and are \
             kept until a light or the geometry changes or the view needs finer ones. Each choice is timed over frames of an orbit ({ORBIT_STEP_DEG} degrees \
             a frame, the masks kept from frame to frame as the viewer keeps them; the note \
             gives a frame that draws every mask again) and measured against the \
             anti-aliasing section's 16x reference (screen-space masks at {REFERENCE_FACTOR}x \
             the width and height, box-filtered). The snapshot defaults otherwise \
             (per fragment, ground, `--aa auto`).",
            phong_render::settings::PLANE_MASK_TEXELS
        ),
        error_unit: ErrorUnit::Colour,
        rows,
        findings,
        ..Section::default()
    })
}

/// The share of pixels whose largest channel differs by more than one 8-bit step, and
/// the largest difference in steps.
fn difference(a: &image::RgbaImage, b: &image::RgbaImage) -> (f64, u8) {
    let mut differing = 0_usize;
    let mut largest = 0_u8;
    for (p, q) in a.pixels().zip(b.pixels()) {
        let d = (0..3).map(|c| p.0[c].abs_diff(q.0[c])).max().unwrap_or(0);
        largest = largest.max(d);
        differing += usize::from(d > 1);
    }
    (
        differing as f64 / (a.width() * a.height()).max(1) as f64,
        largest,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    /// One pixel of four differs by 2 steps, another by 1 (not counted): a quarter, 2.
    #[test]
    fn difference_counts_pixels_past_one_step() {
        let a = image::RgbaImage::from_pixel(2, 2, image::Rgba([10, 10, 10, 255]));
        let mut b = a.clone();
        b.put_pixel(0, 0, image::Rgba([12, 10, 10, 255]));
        b.put_pixel(1, 1, image::Rgba([10, 11, 10, 255]));
        assert_eq!(difference(&a, &b), (0.25, 2));
    }
}
