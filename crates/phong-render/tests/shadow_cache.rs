//! Shadow masks kept between frames: the renderer redraws only the mask channels whose
//! shadow changed (a light moved, the camera moved, the geometry changed), and every
//! frame equals what a fresh renderer draws for the same scene.

mod gpu_support;

use glam::Vec4;
use gpu_support::context;
use phong_render::camera::View;
use phong_render::workload::{LightKind, sphere_grid};
use phong_render::{CameraChoice, Offscreen, Orbit, RenderSettings, ShadowMasks};
use phong_scene::Scene;

const WIDTH: u32 = 128;
const HEIGHT: u32 = 96;

fn view_of(scene: &Scene, yaw: f32) -> View {
    let orbit = Orbit {
        yaw_deg: yaw,
        ..Orbit::default()
    };
    View::new(scene, CameraChoice::Orbit(orbit), WIDTH, HEIGHT).expect("view")
}

#[test]
fn kept_shadow_masks_match_a_fresh_renderer() {
    let Some(ctx) = context() else { return };
    // Six point lights: two mask layers, the second half used.
    let base = sphere_grid(2, 12, 24, 6, LightKind::Point);
    let settings = RenderSettings::default();
    let mut kept = Offscreen::with_context(ctx.clone(), &base).expect("upload");

    let mut moved = base.clone();
    moved.lights[1].gl.position += Vec4::new(0.7, 0.0, -0.4, 0.0);
    let mut recoloured = moved.clone();
    recoloured.lights[4].gl.diffuse = Vec4::new(0.1, 0.9, 0.2, 1.0);
    let mut fewer = recoloured.clone();
    fewer.lights.remove(2);
    let mut four = fewer.clone();
    four.lights.truncate(4);
    // Each step against the previous frame of the same renderer: the same frame again
    // (every channel kept), one light moved (one channel of layer 0 redrawn, the rest
    // kept), a colour changed (no shadow changes), a light removed (the slots after it
    // shift), down to one layer, a camera turn (everything redrawn), and back.
    // The last number: shadows the step must draw again.
    let steps: [(&str, &Scene, f32, usize); 8] = [
        ("first frame", &base, 30.0, 6),
        ("the same frame again", &base, 30.0, 0),
        ("light 1 moved", &moved, 30.0, 1),
        ("light 4 recoloured", &recoloured, 30.0, 0),
        // Lights 3, 4, 5 move to slots 2, 3 (layer 0, beside kept 0 and 1) and 4.
        ("light 2 removed", &fewer, 30.0, 3),
        ("four lights left", &four, 30.0, 4),
        ("camera turned", &four, 75.0, 4),
        ("back to the start", &base, 30.0, 6),
    ];
    for (name, scene, yaw, redrawn) in steps {
        let view = view_of(scene, yaw);
        let (image, report) = kept
            .render_view(scene, &view, &settings, WIDTH, HEIGHT)
            .expect("render");
        let mut fresh = Offscreen::with_context(ctx.clone(), scene).expect("upload");
        let (expected, _) = fresh
            .render_view(scene, &view, &settings, WIDTH, HEIGHT)
            .expect("render");
        assert_eq!(report.shadows_redrawn, redrawn, "{name}: shadows redrawn");
        if name == "the same frame again" {
            kept.renderer.forget_shadow_masks();
            let (_, again) = kept
                .render_view(scene, &view, &settings, WIDTH, HEIGHT)
                .expect("render");
            assert_eq!(again.shadows_redrawn, 6, "forgotten masks are drawn again");
        }
        assert!(
            image == expected,
            "{name}: the renderer that kept its masks drew another image than a fresh one"
        );
    }
}

/// Plane-space masks survive camera moves: turning the camera redraws no shadow, a moved
/// light redraws its own, a preview of another size in between loses none, and every
/// frame equals what a fresh renderer draws.
#[test]
fn plane_masks_are_kept_while_the_camera_moves() {
    let Some(ctx) = context() else { return };
    let base = sphere_grid(2, 12, 24, 6, LightKind::Point);
    let settings = RenderSettings {
        shadow_masks: ShadowMasks::Plane,
        ..RenderSettings::default()
    };
    let mut kept = Offscreen::with_context(ctx.clone(), &base).expect("upload");
    let mut moved = base.clone();
    moved.lights[1].gl.position += Vec4::new(0.7, 0.0, -0.4, 0.0);
    let steps: [(&str, &Scene, f32, usize); 5] = [
        ("first frame", &base, 30.0, 6),
        ("camera turned", &base, 75.0, 0),
        ("camera turned again", &base, 160.0, 0),
        ("light 1 moved", &moved, 160.0, 1),
        ("camera back", &moved, 30.0, 0),
    ];
    for (name, scene, yaw, redrawn) in steps {
        let view = view_of(scene, yaw);
        let (image, report) = kept
            .render_view(scene, &view, &settings, WIDTH, HEIGHT)
            .expect("render");
        assert_eq!(report.shadows_redrawn, redrawn, "{name}: shadows redrawn");
        let mut fresh = Offscreen::with_context(ctx.clone(), scene).expect("upload");
        let (expected, _) = fresh
            .render_view(scene, &view, &settings, WIDTH, HEIGHT)
            .expect("render");
        assert!(
            image == expected,
            "{name}: the renderer that kept its plane masks drew another image than a fresh one"
        );
        // A screen-space preview at half the size: its own masks, the plane's kept.
        let preview = RenderSettings {
            shadow_masks: ShadowMasks::Screen,
            ..settings
        };
        let small = view_of(scene, yaw + 10.0);
        kept.render_view(scene, &small, &preview, WIDTH / 2, HEIGHT / 2)
            .expect("preview");
    }
}

/// Previews with [`ShadowMasks::PlaneWhereKept`]: after a full-quality frame with plane
/// masks, a preview of a turned camera (simplified lit geometry) reuses them and draws no
/// shadow, as a fresh plane-space frame draws it; once a light moved, it draws
/// screen-space masks instead, as a fresh screen-space preview does.
#[test]
fn previews_reuse_plane_masks_only_while_they_hold() {
    let Some(ctx) = context() else { return };
    let base = sphere_grid(2, 12, 24, 6, LightKind::Point);
    let full = RenderSettings {
        shadow_masks: ShadowMasks::Plane,
        ..RenderSettings::default()
    };
    let preview = RenderSettings {
        shadow_masks: ShadowMasks::PlaneWhereKept,
        preview_geometry: true,
        ..RenderSettings::default()
    };
    let mut kept = Offscreen::with_context(ctx.clone(), &base).expect("upload");
    // At the previews' size, so that a fresh preview's plane masks have as many texels
    // (a larger view would draw finer ones, which the previews would keep).
    let (_, first) = kept
        .render_view(&base, &view_of(&base, 30.0), &full, WIDTH / 2, HEIGHT / 2)
        .expect("render");
    assert_eq!(first.shadows_redrawn, 6);

    let fresh_image = |scene: &Scene, settings: &RenderSettings, view: &View| {
        let mut fresh = Offscreen::with_context(ctx.clone(), scene).expect("upload");
        fresh
            .render_view(scene, view, settings, WIDTH / 2, HEIGHT / 2)
            .expect("render")
    };
    let turned = view_of(&base, 60.0);
    let (image, report) = kept
        .render_view(&base, &turned, &preview, WIDTH / 2, HEIGHT / 2)
        .expect("preview");
    assert!(report.plane_mask_texels.is_some());
    assert_eq!(report.shadows_redrawn, 0, "the plane masks are reused");
    let plane_preview = RenderSettings {
        shadow_masks: ShadowMasks::Plane,
        ..preview
    };
    let (fresh, fresh_report) = fresh_image(&base, &plane_preview, &turned);
    assert_eq!(fresh_report.plane_mask_texels, report.plane_mask_texels);
    assert!(image == fresh);

    let mut moved = base.clone();
    moved.lights[1].gl.position += Vec4::new(0.7, 0.0, -0.4, 0.0);
    let (image, report) = kept
        .render_view(&moved, &turned, &preview, WIDTH / 2, HEIGHT / 2)
        .expect("preview");
    assert!(report.plane_mask_texels.is_none());
    assert_eq!(
        report.shadows_redrawn, 6,
        "screen-space masks, none drawn before at this size"
    );
    let screen_preview = RenderSettings {
        shadow_masks: ShadowMasks::Screen,
        ..preview
    };
    let (expected, fresh_report) = fresh_image(&moved, &screen_preview, &turned);
    assert!(fresh_report.plane_mask_texels.is_none());
    assert!(image == expected);
}

/// Plane-space masks are as fine as the view needs: more texels close up and at a larger
/// size, the fewest from far away. Zooming out keeps finer masks that still hold (no
/// shadow drawn); zooming in past them draws every shadow again, finer.
#[test]
fn plane_masks_fit_the_view_and_grow_only_when_needed() {
    let Some(ctx) = context() else { return };
    let scene = sphere_grid(2, 12, 24, 2, LightKind::Point);
    let settings = RenderSettings {
        shadow_masks: ShadowMasks::Plane,
        ..RenderSettings::default()
    };
    let (width, height) = (640, 480);
    let at = |distance: f32| {
        let orbit = Orbit {
            distance,
            ..Orbit::default()
        };
        View::new(&scene, CameraChoice::Orbit(orbit), width, height).expect("view")
    };
    let side_of_fresh = |view: &View| {
        let mut fresh = Offscreen::with_context(ctx.clone(), &scene).expect("upload");
        let (_, report) = fresh
            .render_view(&scene, view, &settings, width, height)
            .expect("render");
        report.plane_mask_texels.expect("plane masks")
    };
    let (near, far) = (at(0.6), at(8.0));
    let (near_side, far_side) = (side_of_fresh(&near), side_of_fresh(&far));
    assert!(far_side < near_side, "far {far_side}, near {near_side}");
    assert_eq!(far_side, phong_render::plan::MIN_PLANE_MASK_TEXELS);

    let mut kept = Offscreen::with_context(ctx.clone(), &scene).expect("upload");
    let (_, first) = kept
        .render_view(&scene, &far, &settings, width, height)
        .expect("render");
    assert_eq!(
        (first.plane_mask_texels, first.shadows_redrawn),
        (Some(far_side), 2)
    );
    let (_, closer) = kept
        .render_view(&scene, &near, &settings, width, height)
        .expect("render");
    assert_eq!(
        (closer.plane_mask_texels, closer.shadows_redrawn),
        (Some(near_side), 2),
        "zooming in draws finer masks"
    );
    let (_, back) = kept
        .render_view(&scene, &far, &settings, width, height)
        .expect("render");
    assert_eq!(
        (back.plane_mask_texels, back.shadows_redrawn),
        (Some(near_side), 0),
        "zooming out keeps the finer masks"
    );
}
