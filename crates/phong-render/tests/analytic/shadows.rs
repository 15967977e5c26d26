//! Planar shadows against the CPU projection, a floor in the shadow plane, the ground.

use super::*;

/// Whether `p` lies in the shadow that `shadow` casts of the square of half side `half`
/// centred at (x, y) at height z, parallel to the plane z = 0 (its projection is a
/// square: scaled by h / (h - z) about the light's foot).
fn in_projected_square(
    shadow: &PlanarShadow,
    p: DVec3,
    (x, y, z, half): (f32, f32, f32, f32),
) -> bool {
    let [lo, hi] = [(-1.0, -1.0), (1.0, 1.0)].map(|(a, b)| {
        shadow
            .project(DVec3::new(
                f64::from(x) + a * f64::from(half),
                f64::from(y) + b * f64::from(half),
                f64::from(z),
            ))
            .expect("casts")
    });
    p.x > lo.x && p.x < hi.x && p.y > lo.y && p.y < hi.y
}

/// Whether `p` is under the caster square of half side `half` at (x, y), with a margin
/// for its antialiased edge (seen from above, the caster hides the plane there).
fn under_caster(p: DVec3, (x, y, half): (f32, f32, f32)) -> bool {
    (p.x - f64::from(x)).abs() <= f64::from(half) + 0.04
        && (p.y - f64::from(y)).abs() <= f64::from(half) + 0.04
}

/// How many pixels of `a` that `counted` picks differ from `b`'s by more than 1 in a
/// channel.
fn pixels_differing(
    a: &image::RgbaImage,
    b: &image::RgbaImage,
    counted: impl Fn(&image::Rgba<u8>) -> bool,
) -> usize {
    a.pixels()
        .zip(b.pixels())
        .filter(|(u, v)| counted(u) && u.0.iter().zip(v.0).any(|(c, d)| c.abs_diff(d) > 1))
        .count()
}

/// Whether a pixel's step from `p` (seen by `top_view`) crosses the outline of `inside`:
/// there the coverage of a pixel may go either way.
fn near_outline(p: DVec3, inside: impl Fn(DVec3) -> bool) -> bool {
    [(-1.0, 0.0), (1.0, 0.0), (0.0, -1.0), (0.0, 1.0)]
        .iter()
        .any(|(a, b)| inside(p + DVec3::new(*a, *b, 0.0) * (2.0 / f64::from(SIZE))) != inside(p))
}

/// Whether a step of up to `steps` pixels from `p` crosses the outline of `inside`.
fn within_steps_of_outline(p: DVec3, steps: u32, inside: impl Fn(DVec3) -> bool) -> bool {
    (1..=steps).any(|t| near_outline(p, |q| inside(p + (q - p) * f64::from(t))))
}

/// The shadow of a floating square equals its silhouette projected by phong-core's
/// matrix; a caster above the light casts none; overlapping casters darken once.
#[test]
fn shadows_match_the_cpu_projection() {
    let Some(ctx) = context() else { return };
    let light = Light {
        position: Vec4::new(0.5, 0.3, 2.0, 1.0),
        diffuse: Vec4::new(0.8, 0.8, 0.8, 1.0),
        ambient: Vec4::new(0.1, 0.1, 0.1, 1.0),
        ..Light::gl_default(1)
    };
    let caster = |x: f32, y: f32, z: f32, half: f32| {
        let mut q = quad(z, half, 1, 0);
        for p in &mut q.positions {
            p[0] += x;
            p[1] += y;
        }
        q
    };
    let ground_settings = RenderSettings {
        shadows: true,
        show_ground: true,
        ground_scale: 40.0,
        ..settings(Shading::Fragment, LightModel::GL_DEFAULT)
    };
    let view = top_view(false);
    let shadow = PlanarShadow::new(DVec4::new(0.0, 0.0, 1.0, 0.0), light.position.as_dvec4())
        .expect("light above the plane");
    let in_shadow = |p: DVec3, x: f32, y: f32, z: f32, half: f32| {
        in_projected_square(&shadow, p, (x, y, z, half))
    };
    let ground_pixel = |image: &image::RgbaImage, i: u32, j: u32| image.get_pixel(i, j).0[0];

    // One caster, small and high enough that its shadow lies beside it.
    let (x, y, z, half) = (-0.35, -0.2, 0.8, 0.15);
    let s = scene(
        vec![caster(x, y, z, half)],
        vec![material(plastic(), true)],
        vec![light],
    );
    let mut off = Offscreen::with_context(ctx, &s).expect("upload");
    // Screen-space masks, exact at pixel centres, and plane-space ones, whose texels
    // (17/2048 wide on this ground) are smaller than the pixels' step that the outline
    // test allows.
    for masks in [ShadowMasks::Screen, ShadowMasks::Plane] {
        let mask_settings = RenderSettings {
            shadow_masks: masks,
            ..ground_settings
        };
        let (image, report) = off
            .render_view(&s, &view, &mask_settings, SIZE, SIZE)
            .expect("render");
        assert_eq!(report.shadow_lights, 1);
        let (mut shadowed, mut wrong, mut edge) = (0, 0, 0);
        for j in 0..SIZE {
            for i in 0..SIZE {
                let p = pixel_point(&view, i, j, 0.0);
                if under_caster(p, (x, y, half)) {
                    continue;
                }
                let expected = in_shadow(p, x, y, z, half);
                // Lit and shadowed ground differ by far more than 40/255 here.
                let unshadowed = ground_lit(&light, p, &view);
                let observed = f64::from(ground_pixel(&image, i, j));
                let is_dark = observed < unshadowed - 40.0;
                if expected {
                    shadowed += 1;
                }
                if expected != is_dark {
                    if near_outline(p, |q| in_shadow(q, x, y, z, half)) {
                        edge += 1;
                    } else {
                        wrong += 1;
                    }
                }
            }
        }
        assert!(
            shadowed > 40,
            "the test shadow covers only {shadowed} pixels"
        );
        assert_eq!(
            wrong, 0,
            "{masks:?} masks: {wrong} pixels away from the outline disagree ({edge} on it)"
        );
        // Differences only along the outline: at most its length in pixels.
        eprintln!(
            "{masks:?} masks: {shadowed} pixels in the projected square, {edge} outline pixels differ"
        );
        assert!(edge <= 40, "{masks:?} masks: {edge} outline pixels differ");
    }

    // Above the light: no shadow at all.
    let high = scene(
        vec![caster(-0.35, -0.2, 2.5, 0.15)],
        vec![material(plastic(), true)],
        vec![light],
    );
    off.gpu_scene = off.renderer.upload(&off.ctx, &high).expect("upload");
    let (with, _) = off
        .render_view(&high, &view, &ground_settings, SIZE, SIZE)
        .expect("render");
    let without_settings = RenderSettings {
        shadows: false,
        ..ground_settings
    };
    let (without, _) = off
        .render_view(&high, &view, &without_settings, SIZE, SIZE)
        .expect("render");
    assert!(
        with == without,
        "a caster above the light changed the image"
    );

    // Two overlapping casters: the overlap is exactly as dark as either alone.
    let two = scene(
        vec![
            caster(-0.35, -0.2, 0.8, 0.15),
            caster(-0.25, -0.1, 0.7, 0.15),
        ],
        vec![material(plastic(), true)],
        vec![light],
    );
    off.gpu_scene = off.renderer.upload(&off.ctx, &two).expect("upload");
    let (image, _) = off
        .render_view(&two, &view, &ground_settings, SIZE, SIZE)
        .expect("render");
    let mut shades = std::collections::BTreeSet::new();
    for j in 0..SIZE {
        for i in 0..SIZE {
            let p = pixel_point(&view, i, j, 0.0);
            let a = in_shadow(p, -0.35, -0.2, 0.8, 0.15);
            let b = in_shadow(p, -0.25, -0.1, 0.7, 0.15);
            let on_casters = (p.x + 0.3).abs() < 0.25 && (p.y + 0.15).abs() < 0.25;
            if a && b && !on_casters {
                shades.insert(ground_pixel(&image, i, j));
            }
        }
    }
    // Shadowed ground shows only the ambient term, the same everywhere.
    assert!(!shades.is_empty(), "no overlap pixels");
    assert!(
        shades.len() == 1,
        "overlap shades {shades:?}: overlapping casters darkened twice"
    );
}

/// Six lights fill two mask layers (the second half used), which the ground reads once
/// each: every ground pixel away from a shadow outline is within 1/255 of the reference
/// lit by each light whose projected square does not cover it, and by only the ambient
/// term of each whose square does. A light read from the wrong layer or channel puts
/// its shadow where another light's falls.
#[test]
fn each_of_six_lights_shadows_the_ground_where_its_projection_falls() {
    let Some(ctx) = context() else { return };
    let lights: Vec<Light> = (0..6)
        .map(|k| {
            let angle = f64::from(k) * std::f64::consts::TAU / 6.0;
            Light {
                position: Vec4::new(
                    (0.6 * angle.cos()) as f32,
                    (0.6 * angle.sin()) as f32,
                    1.5 + 0.1 * k as f32,
                    1.0,
                ),
                diffuse: Vec4::new(0.12, 0.12, 0.12, 1.0) * (1.0 + 0.1 * k as f32),
                ambient: Vec4::new(0.01, 0.01, 0.01, 1.0),
                ..Light::gl_default(1)
            }
        })
        .collect();
    let caster = (0.0, 0.0, 0.6, 0.15);
    let mut q = quad(caster.2, caster.3, 1, 0);
    for p in &mut q.positions {
        p[0] += caster.0;
        p[1] += caster.1;
    }
    let s = scene(vec![q], vec![material(plastic(), true)], lights.clone());
    let mut off = Offscreen::with_context(ctx, &s).expect("upload");
    let view = top_view(false);
    let shadows: Vec<PlanarShadow> = lights
        .iter()
        .map(|l| {
            PlanarShadow::new(DVec4::new(0.0, 0.0, 1.0, 0.0), l.position.as_dvec4())
                .expect("light above the plane")
        })
        .collect();
    for masks in [ShadowMasks::Screen, ShadowMasks::Plane] {
        let ground_settings = RenderSettings {
            shadows: true,
            show_ground: true,
            ground_scale: 40.0,
            shadow_masks: masks,
            ..settings(Shading::Fragment, LightModel::GL_DEFAULT)
        };
        let (image, report) = off
            .render_view(&s, &view, &ground_settings, SIZE, SIZE)
            .expect("render");
        assert_eq!(report.shadow_lights, 6);
        let (mut compared, mut wrong, mut shadowed) = (0, Vec::new(), [0; 6]);
        for j in 0..SIZE {
            for i in 0..SIZE {
                let p = pixel_point(&view, i, j, 0.0);
                let (x, y, _, half) = caster;
                let inside = |k: usize, q: DVec3| in_projected_square(&shadows[k], q, caster);
                // Plane-space masks are filtered over two texels of about a pixel each.
                let steps = if masks == ShadowMasks::Screen { 1 } else { 2 };
                let near = |k: usize| within_steps_of_outline(p, steps, |q| inside(k, q));
                if under_caster(p, (x, y, half)) || (0..6).any(near) {
                    continue;
                }
                let lit: Vec<Light> = (0..6)
                    .map(|k| {
                        let mut l = lights[k];
                        if inside(k, p) {
                            shadowed[k] += 1;
                            l.diffuse = Vec4::new(0.0, 0.0, 0.0, 1.0);
                            l.specular = Vec4::new(0.0, 0.0, 0.0, 1.0);
                        }
                        l
                    })
                    .collect();
                let lighting = eye_lighting(
                    &lit,
                    Materials::both(phong_render::settings::GROUND_MATERIAL),
                    LightModel::GL_DEFAULT,
                    &view,
                );
                let expected = reference_at(&lighting, &view, p, DVec3::Z, false);
                let observed = image.get_pixel(i, j).0;
                compared += 1;
                if (0..3).any(|c| (f64::from(observed[c]) - expected[c]).abs() > 1.0) {
                    wrong.push((i, j, observed, expected));
                }
            }
        }
        assert!(
            compared > 1000,
            "{masks:?}: only {compared} pixels compared"
        );
        assert!(
            shadowed.iter().all(|&n| n > 20),
            "{masks:?}: pixels in each light's shadow: {shadowed:?}"
        );
        assert!(
            wrong.is_empty(),
            "{masks:?}: {} of {compared} ground pixels off the reference, e.g. {:?}",
            wrong.len(),
            &wrong[..wrong.len().min(4)]
        );
    }
}

/// A floor of the scene's own lying on the shadow plane (here 1e-4 above it, within the
/// plane's tolerance) shows the shadows as the ground does, in both shading modes: every
/// floor pixel away from the outline is within 1/255 of the reference lit without the
/// light's direct terms inside the projected square and with them outside; and the floor
/// itself casts nothing.
#[test]
fn a_floor_on_the_shadow_plane_receives_the_shadows() {
    let Some(ctx) = context() else { return };
    let light = Light {
        position: Vec4::new(0.5, 0.3, 2.0, 1.0),
        diffuse: Vec4::new(0.8, 0.8, 0.8, 1.0),
        specular: Vec4::new(0.5, 0.5, 0.5, 1.0),
        ambient: Vec4::new(0.1, 0.1, 0.1, 1.0),
        ..Light::gl_default(1)
    };
    let floor_z = 1e-4f32;
    let (x, y, z, half) = (-0.35, -0.2, 0.8, 0.15);
    let mut caster = quad(z, half, 1, 1);
    for p in &mut caster.positions {
        p[0] += x;
        p[1] += y;
    }
    let floor = || quad(floor_z, 1.0, 4, 0);
    let materials = || vec![material(plastic(), true), material(plastic(), true)];
    let s = scene(vec![floor(), caster], materials(), vec![light]);
    let tolerance = phong_render::plan::plane_tolerance(&s.bounds, s.shadow_plane);
    assert!(
        tolerance > floor_z,
        "tolerance {tolerance} does not cover the floor's {floor_z}"
    );
    let view = top_view(false);
    let shadow = PlanarShadow::new(s.shadow_plane, light.position.as_dvec4()).expect("above");
    let in_shadow = |p: DVec3| in_projected_square(&shadow, p, (x, y, z, half));
    let lit = eye_lighting(
        &[light],
        Materials::both(plastic()),
        LightModel::GL_DEFAULT,
        &view,
    );
    let unlit_light = Light {
        diffuse: Vec4::new(0.0, 0.0, 0.0, 1.0),
        specular: Vec4::new(0.0, 0.0, 0.0, 1.0),
        ..light
    };
    let shadowed = eye_lighting(
        &[unlit_light],
        Materials::both(plastic()),
        LightModel::GL_DEFAULT,
        &view,
    );
    let mut off = Offscreen::with_context(ctx, &s).expect("upload");
    for shading in [Shading::Fragment, Shading::Vertex] {
        let with_shadows = RenderSettings {
            shadows: true,
            ..settings(shading, LightModel::GL_DEFAULT)
        };
        let (image, report) = off
            .render_view(&s, &view, &with_shadows, SIZE, SIZE)
            .expect("render");
        assert_eq!(report.shadow_lights, 1);
        let (mut dark, mut edge, mut worst) = (0, 0, 0.0f64);
        for j in 0..SIZE {
            for i in 0..SIZE {
                let p = pixel_point(&view, i, j, f64::from(floor_z));
                let on_caster = under_caster(p, (x, y, half));
                let near_edge = near_outline(p, in_shadow);
                if on_caster || near_edge {
                    edge += usize::from(near_edge && !on_caster);
                    continue;
                }
                let expected = if in_shadow(p) {
                    dark += 1;
                    reference_at(&shadowed, &view, p, DVec3::Z, false)
                } else {
                    reference_at(&lit, &view, p, DVec3::Z, false)
                };
                let observed = image.get_pixel(i, j).0;
                for c in 0..3 {
                    worst = worst.max((f64::from(observed[c]) - expected[c]).abs());
                }
            }
        }
        eprintln!(
            "{shading:?}: {dark} floor pixels in shadow, {edge} on the outline left out, worst {worst}"
        );
        assert!(dark > 40, "{shading:?}: only {dark} shadowed floor pixels");
        assert!(
            worst <= 1.0,
            "{shading:?}: a floor pixel is {worst}/255 off the reference"
        );
    }

    // The floor alone casts nothing onto itself.
    let alone = scene(vec![floor()], materials(), vec![light]);
    off.gpu_scene = off.renderer.upload(&off.ctx, &alone).expect("upload");
    let base = settings(Shading::Fragment, LightModel::GL_DEFAULT);
    let (with, _) = off
        .render_view(
            &alone,
            &view,
            &RenderSettings {
                shadows: true,
                ..base
            },
            SIZE,
            SIZE,
        )
        .expect("render");
    let (without, _) = off
        .render_view(&alone, &view, &base, SIZE, SIZE)
        .expect("render");
    let differing = pixels_differing(&with, &without, |_| true);
    assert_eq!(
        differing, 0,
        "the floor shadowed itself in {differing} pixels"
    );
}

/// The ground never shows through a floor of the scene's own lying exactly in its
/// plane (z-fighting): seen at an angle, every pixel the floor covers is the same with
/// and without the ground.
#[test]
fn the_ground_stays_behind_a_floor_in_its_plane() {
    let Some(ctx) = context() else { return };
    let light = Light {
        position: Vec4::new(0.5, 0.3, 2.0, 1.0),
        ..Light::gl_default(1)
    };
    let s = scene(
        vec![quad(0.0, 1.0, 7, 0)],
        vec![material(plastic(), true)],
        vec![light],
    );
    let eye = Vec3::new(0.4, -2.6, 0.9);
    let view = View {
        view_from_world: glam::camera::rh::view::look_at_mat4(eye, Vec3::ZERO, Vec3::Z),
        clip_from_view: glam::camera::rh::proj::directx::perspective(0.8, 1.0, 0.1, 100.0),
        eye,
        orthographic: false,
    };
    let mut off = Offscreen::with_context(ctx, &s).expect("upload");
    let base = RenderSettings {
        ground_scale: 40.0,
        ..settings(Shading::Fragment, LightModel::GL_DEFAULT)
    };
    let size = 2 * SIZE;
    let (without, _) = off
        .render_view(&s, &view, &base, size, size)
        .expect("render");
    let (with, _) = off
        .render_view(
            &s,
            &view,
            &RenderSettings {
                show_ground: true,
                ..base
            },
            size,
            size,
        )
        .expect("render");
    // Background pixels (alpha 0) are those the floor does not cover.
    let on_floor = |p: &image::Rgba<u8>| p.0[3] != 0;
    let covered = without.pixels().filter(|p| on_floor(p)).count();
    let differing = pixels_differing(&without, &with, on_floor);
    assert!(covered > 2000, "the floor covers only {covered} pixels");
    assert_eq!(
        differing, 0,
        "the ground shows through the floor in {differing} of {covered} pixels"
    );
}

/// The red channel of the unshadowed ground at `p` (GL default light model, the
/// renderer's ground material), 8-bit sRGB.
fn ground_lit(light: &Light, p: DVec3, view: &View) -> f64 {
    let lighting = eye_lighting(
        &[*light],
        Materials::both(phong_render::settings::GROUND_MATERIAL),
        LightModel::GL_DEFAULT,
        view,
    );
    reference_at(&lighting, view, p, DVec3::Z, false)[0]
}
