//! The simplified geometry of the viewer's previews: drawn only when asked for, close to
//! the full image, and without effect on a scene that has none.

mod gpu_support;

use gpu_support::context;
use phong_render::camera::View;
use phong_render::lod::{PREVIEW_TRIANGLE_BUDGET, preview_lod};
use phong_render::snapshot::differing_pixels;
use phong_render::workload::{LightKind, sphere_grid};
use phong_render::{CameraChoice, Offscreen, Orbit, RenderSettings};

const WIDTH: u32 = 160;
const HEIGHT: u32 = 120;

#[test]
fn previews_draw_the_simplified_geometry_only_when_asked() {
    let Some(ctx) = context() else { return };
    // 9 spheres of 18,432 triangles, with shadows: far over the preview budget.
    let scene = sphere_grid(3, 96, 96, 2, LightKind::Directional);
    let lod = preview_lod(&scene);
    let (lit, shadow) = lod.triangles_drawn(&scene);
    assert!(
        lit <= PREVIEW_TRIANGLE_BUDGET * 3 / 2 && shadow <= lit,
        "preview draws {lit} triangles, {shadow} per shadow pass"
    );
    let mut off = Offscreen::with_context(ctx, &scene).expect("upload");
    let view =
        View::new(&scene, CameraChoice::Orbit(Orbit::default()), WIDTH, HEIGHT).expect("view");
    let full = RenderSettings::default();
    let preview = RenderSettings {
        preview_geometry: true,
        ..full
    };
    let (reference, _) = off
        .render_view(&scene, &view, &full, WIDTH, HEIGHT)
        .expect("render");
    // Without simplified geometry uploaded, a preview draws the full geometry.
    let (same, _) = off
        .render_view(&scene, &view, &preview, WIDTH, HEIGHT)
        .expect("render");
    assert!(
        same == reference,
        "preview without simplified geometry differs"
    );

    off.gpu_scene.add_preview_lod(&off.ctx, &scene, &lod);
    let (still_full, _) = off
        .render_view(&scene, &view, &full, WIDTH, HEIGHT)
        .expect("render");
    assert!(
        still_full == reference,
        "full quality changed once a preview geometry was uploaded"
    );
    let (simplified, _) = off
        .render_view(&scene, &view, &preview, WIDTH, HEIGHT)
        .expect("render");
    let differing = differing_pixels(&reference, &simplified, 8);
    // Measured on lavapipe: the facets of the simplified spheres move shading and
    // outlines by a little; 69 of 19,200 pixels differ by more than 8/255.
    println!(
        "simplified preview: {differing} of {} pixels differ",
        WIDTH * HEIGHT
    );
    assert!(
        differing > 0,
        "the preview did not draw the simplified geometry"
    );
    assert!(
        differing < (WIDTH * HEIGHT / 20) as usize,
        "{differing} pixels differ between the preview and the full geometry"
    );
}
