//! Lit quads and a sphere against the reference: every light kind, both sides, per
//! vertex and per fragment, and the pipeline and light-buffer variants.

use super::*;

/// Per-fragment shading of a quad under each light kind, several light models: every
/// pixel within 1/255 of the reference.
#[test]
fn per_fragment_quad_matches_the_reference_under_each_light_kind() {
    let Some(ctx) = context() else { return };
    let models = [
        LightModel::GL_DEFAULT,
        LightModel {
            local_viewer: true,
            separate_specular: true,
            ambient: Vec4::new(0.1, 0.1, 0.15, 1.0),
            two_side: false,
        },
    ];
    let mut offscreen: Option<Offscreen> = None;
    for (name, light) in light_kinds() {
        let s = scene(
            vec![quad(0.0, 1.0, 1, 0)],
            vec![material(plastic(), false)],
            vec![light],
        );
        let off = match offscreen.take() {
            Some(mut o) => {
                o.gpu_scene = o.renderer.upload(&o.ctx, &s).expect("upload");
                o
            }
            None => Offscreen::with_context(ctx.clone(), &s).expect("upload"),
        };
        let mut off = off;
        for model in models {
            let view = top_view(false);
            let (image, _) = off
                .render_view(&s, &view, &settings(Shading::Fragment, model), SIZE, SIZE)
                .expect("render");
            let lighting = eye_lighting(&[light], Materials::both(plastic()), model, &view);
            let c = compare_quad(&image, &lighting, &view, false);
            assert_eq!(c.covered, (SIZE * SIZE) as usize);
            assert!(
                c.over_one == 0,
                "{name}, {model:?}: {} of {} pixels over 1/255 (max {:.2}/255)",
                c.over_one,
                c.covered,
                c.max_error
            );
        }
        offscreen = Some(off);
    }
}

/// Two-sided lighting: the quad seen from below shows the back material lit with the
/// negated normal; without two-sided lighting (and a double-sided material) the front
/// material with the normal as given, as OpenGL does.
#[test]
fn back_faces_use_the_back_material_and_the_flipped_normal() {
    let Some(ctx) = context() else { return };
    let light = Light {
        position: Vec4::new(0.2, 0.3, -1.0, 1.0),
        diffuse: Vec4::ONE,
        specular: Vec4::ONE,
        ..Light::gl_default(1)
    };
    let back = Material {
        diffuse: Vec4::new(0.1, 0.6, 0.9, 1.0),
        ..plastic()
    };
    let mut m = material(plastic(), true);
    m.phong.back = back;
    let s = scene(vec![quad(0.0, 1.0, 1, 0)], vec![m], vec![light]);
    let mut off = Offscreen::with_context(ctx, &s).expect("upload");
    let view = top_view(true);
    for two_side in [true, false] {
        let model = LightModel {
            two_side,
            ..LightModel::GL_DEFAULT
        };
        let (image, _) = off
            .render_view(&s, &view, &settings(Shading::Fragment, model), SIZE, SIZE)
            .expect("render");
        let lighting = eye_lighting(
            &[light],
            Materials {
                front: plastic(),
                back,
            },
            model,
            &view,
        );
        let c = compare_quad(&image, &lighting, &view, two_side);
        assert!(
            c.over_one == 0,
            "two_side {two_side}: {} pixels over 1/255 (max {:.2})",
            c.over_one,
            c.max_error
        );
    }
}

/// Per-vertex shading equals the reference evaluated at the vertices, clamped, and
/// interpolated across each triangle (orthographic: linear in screen space).
#[test]
fn per_vertex_quad_interpolates_the_reference_at_the_vertices() {
    let Some(ctx) = context() else { return };
    let n = 4;
    let (_, light) = light_kinds()[1];
    let s = scene(
        vec![quad(0.0, 1.0, n, 0)],
        vec![material(plastic(), false)],
        vec![light],
    );
    let mut off = Offscreen::with_context(ctx, &s).expect("upload");
    let view = top_view(false);
    let model = LightModel::GL_DEFAULT;
    let (image, _) = off
        .render_view(&s, &view, &settings(Shading::Vertex, model), SIZE, SIZE)
        .expect("render");
    let lighting = eye_lighting(&[light], Materials::both(plastic()), model, &view);
    let m = view.view_from_world.as_dmat4();
    let vertex_colour = |x: f64, y: f64| {
        let v = phong_core::evaluate_vertex(
            &lighting,
            m.transform_point3(DVec3::new(x, y, 0.0)),
            m.transform_vector3(DVec3::Z),
        )
        .front
        .clamped();
        (v.primary + v.secondary).truncate()
    };
    let cell = 2.0 / f64::from(n);
    let c = compare(&image, |i, j| {
        let p = pixel_point(&view, i, j, 0.0);
        // The grid cell and the triangle (a, a+1, a+n+2) or (a, a+n+2, a+n+1).
        let (ci, cj) = (((p.x + 1.0) / cell).floor(), ((p.y + 1.0) / cell).floor());
        let (x0, y0) = (-1.0 + ci * cell, -1.0 + cj * cell);
        let (u, v) = ((p.x - x0) / cell, (p.y - y0) / cell);
        let c00 = vertex_colour(x0, y0);
        let c10 = vertex_colour(x0 + cell, y0);
        let c11 = vertex_colour(x0 + cell, y0 + cell);
        let c01 = vertex_colour(x0, y0 + cell);
        let linear = if u >= v {
            c00 * (1.0 - u) + c10 * (u - v) + c11 * v
        } else {
            c00 * (1.0 - v) + c01 * (v - u) + c11 * u
        };
        Some(encode_linear(linear))
    });
    assert!(
        c.over_one == 0,
        "{} pixels over 1/255 (max {:.2})",
        c.over_one,
        c.max_error
    );
}

/// An offscreen renderer with `s` uploaded: `earlier`'s device and pipelines when there
/// is one (creating them is the slow part on lavapipe), else new ones on `ctx`.
fn offscreen_for(
    earlier: Option<Offscreen>,
    ctx: &phong_render::GpuContext,
    s: &Scene,
) -> Offscreen {
    match earlier {
        Some(mut o) => {
            o.gpu_scene = o.renderer.upload(&o.ctx, s).expect("upload");
            o
        }
        None => Offscreen::with_context(ctx.clone(), s).expect("upload"),
    }
}

/// The specialised pipelines give exactly the pixels of the one generic pipeline.
#[test]
fn specialised_and_generic_pipelines_agree_exactly() {
    let Some(ctx) = context() else { return };
    let lights: Vec<Light> = light_kinds().into_iter().map(|(_, l)| l).collect();
    let mut off: Option<Offscreen> = None;
    for subset in [&lights[..1], &lights[1..2], &lights[2..3], &lights[..]] {
        let s = scene(
            vec![quad(0.0, 1.0, 3, 0)],
            vec![material(plastic(), false)],
            subset.to_vec(),
        );
        let mut o = offscreen_for(off.take(), &ctx, &s);
        for shading in [Shading::Fragment, Shading::Vertex] {
            let view = top_view(false);
            let base = settings(shading, LightModel::GL_DEFAULT);
            let (special, report) = o.render_view(&s, &view, &base, SIZE, SIZE).expect("render");
            let generic = RenderSettings {
                specialize: false,
                ..base
            };
            let (general, _) = o
                .render_view(&s, &view, &generic, SIZE, SIZE)
                .expect("render");
            assert!(
                special == general,
                "{} lights, {shading:?}: specialised {:?} differs from generic",
                subset.len(),
                report.specialization
            );
        }
        off = Some(o);
    }
}

/// A material with lighting off has an empty light list: under a bright light, every
/// pixel is its emission alone (the loop over the list runs no light at all).
#[test]
fn unlit_materials_show_their_emission_alone() {
    let Some(ctx) = context() else { return };
    let emission = Vec4::new(0.2, 0.4, 0.6, 1.0);
    let mut unlit = material(
        Material {
            emission,
            ambient: Vec4::new(0.0, 0.0, 0.0, 1.0),
            ..plastic()
        },
        false,
    );
    unlit.lit = false;
    let lights: Vec<Light> = light_kinds().into_iter().map(|(_, l)| l).collect();
    let s = scene(vec![quad(0.0, 1.0, 1, 0)], vec![unlit], lights);
    let mut o = offscreen_for(None, &ctx, &s);
    let expected = encode_linear(emission.truncate().as_dvec3());
    for shading in [Shading::Fragment, Shading::Vertex] {
        let (image, _) = o
            .render_view(
                &s,
                &top_view(false),
                &settings(shading, LightModel::GL_DEFAULT),
                SIZE,
                SIZE,
            )
            .expect("render");
        let off: Vec<_> = image
            .pixels()
            .filter(|p| (0..3).any(|c| (f64::from(p.0[c]) - expected[c]).abs() > 1.0))
            .collect();
        assert!(
            off.is_empty(),
            "{shading:?}: {} pixels differ from the emission {expected:?}, e.g. {:?}",
            off.len(),
            off.first()
        );
    }
}

/// Lights read from uniform buffers (the default where they fit) and from storage buffers
/// give the same pixels, in both shading modes, on lit geometry and on the shadowed
/// ground; a frame with more lights than the uniform buffer holds reads storage buffers.
#[test]
fn uniform_and_storage_light_buffers_agree_exactly() {
    use phong_render::LightBuffers;
    use phong_render::gpu_types::UniformLightCapacity;
    let Some(ctx) = context() else { return };
    let capacity = UniformLightCapacity::for_limits(&ctx.device.limits()).lights;
    let kinds: Vec<Light> = light_kinds().into_iter().map(|(_, l)| l).collect();
    // Beyond the capacity: the kinds repeated, dimmed so that the sum stays in range.
    let many: Vec<Light> = (0..=capacity)
        .map(|k| {
            let mut light = kinds[k % kinds.len()];
            light.diffuse *= 0.01;
            light.specular *= 0.01;
            light
        })
        .collect();
    let mut off: Option<Offscreen> = None;
    for (lights, expect_uniform) in [(kinds, true), (many, false)] {
        let mut s = scene(
            vec![quad(0.3, 0.4, 3, 0), quad(0.0, 1.0, 3, 0)],
            vec![material(plastic(), true)],
            lights,
        );
        s.shadow_plane = DVec4::new(0.0, 0.0, 1.0, 0.2);
        let mut o = offscreen_for(off.take(), &ctx, &s);
        for shading in [Shading::Fragment, Shading::Vertex] {
            let view = top_view(false);
            let auto = RenderSettings {
                shadows: true,
                show_ground: true,
                ..settings(shading, LightModel::GL_DEFAULT)
            };
            let (uniform, report) = o.render_view(&s, &view, &auto, SIZE, SIZE).expect("render");
            assert_eq!(
                report.uniform_lights, expect_uniform,
                "{} lights",
                report.lights
            );
            assert!(report.shadow_lights > 0, "the ground shows shadows");
            let storage_settings = RenderSettings {
                light_buffers: LightBuffers::Storage,
                ..auto
            };
            let (storage, report) = o
                .render_view(&s, &view, &storage_settings, SIZE, SIZE)
                .expect("render");
            assert!(!report.uniform_lights);
            assert!(
                uniform == storage,
                "{} lights, {shading:?}: {} pixels differ between uniform and storage buffers",
                report.lights,
                phong_render::snapshot::differing_pixels(&uniform, &storage, 0)
            );
        }
        off = Some(o);
    }
}

/// A tessellated sphere, per fragment: each pixel against the reference at the point and
/// interpolated normal of the triangle it shows (found on the CPU).
#[test]
fn per_fragment_sphere_matches_the_reference() {
    let Some(ctx) = context() else { return };
    let (rings, segments) = (12u32, 24u32);
    let mut sphere = phong_render::workload::uv_sphere(rings, segments);
    for p in &mut sphere.positions {
        *p = p.map(|c| c * 0.9);
    }
    let (positions, indices) = (sphere.positions.clone(), sphere.indices.clone());
    for (name, light) in light_kinds() {
        let s = scene(
            vec![sphere.clone()],
            vec![material(plastic(), false)],
            vec![light],
        );
        let mut off = Offscreen::with_context(ctx.clone(), &s).expect("upload");
        let view = top_view(false);
        let model = LightModel::GL_DEFAULT;
        let (image, _) = off
            .render_view(&s, &view, &settings(Shading::Fragment, model), SIZE, SIZE)
            .expect("render");
        let lighting = eye_lighting(&[light], Materials::both(plastic()), model, &view);
        let tris: Vec<[DVec3; 3]> = indices
            .chunks(3)
            .map(|t| [0, 1, 2].map(|k| Vec3::from_array(positions[t[k] as usize]).as_dvec3()))
            .collect();
        let mut silhouette = 0;
        let c = compare(&image, |i, j| {
            let p = pixel_point(&view, i, j, 0.0);
            // The front-most triangle under the pixel centre (looking down -z).
            let mut best: Option<(f64, DVec3, DVec3)> = None;
            for t in &tris {
                let [a, b, cc] = *t;
                let d = (b.x - a.x) * (cc.y - a.y) - (cc.x - a.x) * (b.y - a.y);
                if d <= 0.0 {
                    continue;
                }
                let w1 = ((p.x - a.x) * (cc.y - a.y) - (cc.x - a.x) * (p.y - a.y)) / d;
                let w2 = ((b.x - a.x) * (p.y - a.y) - (p.x - a.x) * (b.y - a.y)) / d;
                let w0 = 1.0 - w1 - w2;
                if w0 < 0.0 || w1 < 0.0 || w2 < 0.0 {
                    continue;
                }
                let q = a * w0 + b * w1 + cc * w2;
                let n = a.normalize() * w0 + b.normalize() * w1 + cc.normalize() * w2;
                if best.is_none_or(|(z, _, _)| q.z > z) {
                    best = Some((q.z, q, n));
                }
            }
            let (_, q, n) = best?;
            // Pixels whose centre is within a pixel of the outline may be covered
            // differently by the rasteriser's edge rules; they are counted apart.
            let r = (q.x * q.x + q.y * q.y).sqrt();
            if r > 0.9 * (std::f64::consts::PI / f64::from(segments)).cos() - 2.0 / f64::from(SIZE)
            {
                silhouette += 1;
                return None;
            }
            Some(reference_at(&lighting, &view, q, n, false))
        });
        assert!(
            c.covered > 2000,
            "{name}: only {} pixels compared",
            c.covered
        );
        assert!(
            c.over_one == 0,
            "{name}: {} of {} pixels over 1/255 (max {:.2}); {silhouette} silhouette pixels excluded",
            c.over_one,
            c.covered,
            c.max_error
        );
    }
}
