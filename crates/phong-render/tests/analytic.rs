//! The renderer against phong-core's f64 reference on scenes whose every pixel's position
//! and normal are known: a quad seen straight on through an orthographic camera (pixel
//! centres map to known points), a tessellated sphere (the pixel's triangle and
//! barycentric coordinates found on the CPU), and planar shadows against the silhouette
//! projected on the CPU by phong-core's shadow math.
//!
//! These need a GPU adapter (Mesa's lavapipe in CI, where a missing one fails them;
//! elsewhere they skip with a message).

use glam::{DVec3, DVec4, Mat3, Mat4, Vec3, Vec4};
use phong_core::{Falloff, Light, LightModel, Lighting, Material, Materials, PlanarShadow};
use phong_render::camera::View;
use phong_render::{Offscreen, RenderSettings, Shading};

mod gpu_support;
use gpu_support::context;
use phong_scene::mapping::{BrdfError, MappingChoice, MappingErrors, MaterialFit};
use phong_scene::{
    AlphaMode, Bounds, Instance, MaterialSource, MaterialTextures, Mesh, Primitive, Scene,
    SceneLight, SceneMaterial,
};

const SIZE: u32 = 64;

fn material(m: Material, double_sided: bool) -> SceneMaterial {
    SceneMaterial {
        name: None,
        source: MaterialSource::MetallicRoughness {
            base_color: [1.0; 4],
            metallic: 0.0,
            roughness: 1.0,
            emissive: [0.0; 3],
        },
        phong: Materials::both(m),
        lit: true,
        alpha: AlphaMode::Opaque,
        double_sided,
        textures: MaterialTextures::default(),
        shininess_unclamped: None,
        mapping_error: None,
    }
}

/// A scene of meshes (each at the identity transform) with one material each.
fn scene(meshes: Vec<Primitive>, materials: Vec<SceneMaterial>, lights: Vec<Light>) -> Scene {
    let mut bounds = Bounds::EMPTY;
    for p in &meshes {
        for v in &p.positions {
            bounds.add(Vec3::from_array(*v));
        }
    }
    let instances = (0..meshes.len())
        .map(|k| Instance {
            node: k,
            name: None,
            mesh: k,
            world_from_local: Mat4::IDENTITY,
            normal_matrix: Mat3::IDENTITY,
            flips_winding: false,
        })
        .collect();
    Scene {
        meshes: meshes
            .into_iter()
            .map(|p| Mesh {
                name: None,
                primitives: vec![p],
            })
            .collect(),
        instances,
        materials,
        images: Vec::new(),
        cameras: Vec::new(),
        lights: lights
            .into_iter()
            .map(|gl| SceneLight::added(None, gl))
            .collect(),
        shadow_plane: DVec4::new(0.0, 0.0, 1.0, 0.0),
        light_model: None,
        bounds,
        exposure: 1.0,
        not_imported: Vec::new(),
    }
}

/// The quad [-1, 1]^2 at height z, normal +z, tessellated n x n.
fn quad(z: f32, half: f32, n: u32, material: usize) -> Primitive {
    let mut positions = Vec::new();
    let mut indices = Vec::new();
    for j in 0..=n {
        for i in 0..=n {
            let x = -half + 2.0 * half * i as f32 / n as f32;
            let y = -half + 2.0 * half * j as f32 / n as f32;
            positions.push([x, y, z]);
        }
    }
    for j in 0..n {
        for i in 0..n {
            let a = j * (n + 1) + i;
            indices.extend([a, a + 1, a + n + 2, a, a + n + 2, a + n + 1]);
        }
    }
    Primitive {
        normals: vec![[0.0, 0.0, 1.0]; positions.len()],
        positions,
        tex_coords: Vec::new(),
        colors: None,
        indices,
        material: Some(material),
        generated_normals: false,
        tangents: None,
    }
}

/// Looking down -z from z = 5 (or up +z from z = -5) at [-1, 1]^2, orthographic.
fn top_view(from_below: bool) -> View {
    let (eye, up) = if from_below {
        (Vec3::new(0.0, 0.0, -5.0), Vec3::Y)
    } else {
        (Vec3::new(0.0, 0.0, 5.0), Vec3::Y)
    };
    View {
        view_from_world: glam::camera::rh::view::look_at_mat4(eye, Vec3::ZERO, up),
        clip_from_view: glam::camera::rh::proj::directx::orthographic(
            -1.0, 1.0, -1.0, 1.0, 0.1, 20.0,
        ),
        eye,
        orthographic: true,
    }
}

/// World point under the centre of pixel (i, j) at height z.
fn pixel_point(view: &View, i: u32, j: u32, z: f64) -> DVec3 {
    let ndc_x = -1.0 + (f64::from(i) + 0.5) * 2.0 / f64::from(SIZE);
    let ndc_y = 1.0 - (f64::from(j) + 0.5) * 2.0 / f64::from(SIZE);
    let world_from_view = view.view_from_world.as_dmat4().inverse();
    let p = world_from_view.transform_point3(DVec3::new(ndc_x, ndc_y, 0.0));
    DVec3::new(p.x, p.y, z)
}

fn settings(shading: Shading, model: LightModel) -> RenderSettings {
    RenderSettings {
        shading,
        light_model: model,
        shadows: false,
        show_ground: false,
        msaa: false,
        background: Vec4::ZERO,
        ..RenderSettings::default()
    }
}

fn eye_lighting(
    lights: &[Light],
    materials: Materials,
    model: LightModel,
    view: &View,
) -> Lighting {
    view.eye_lighting(lights, materials, model)
}

/// Expected 8-bit sRGB value of a linear colour.
fn encode_linear(c: DVec3) -> [f64; 3] {
    phong_render::renderer::expected_srgb8(c)
}

/// The reference's pixel value: clamp, colour sum, sRGB encoding, 8 bits.
fn encode(c: phong_core::SideColor) -> [f64; 3] {
    let c = c.clamped();
    encode_linear(c.primary.truncate() + c.secondary.truncate())
}

fn reference_at(lighting: &Lighting, view: &View, p: DVec3, n: DVec3, back: bool) -> [f64; 3] {
    let m = view.view_from_world.as_dmat4();
    let pe = m.transform_point3(p);
    let ne = m.transform_vector3(n);
    let v = phong_core::evaluate_vertex(lighting, pe, ne);
    encode(if back {
        v.back.expect("two-sided")
    } else {
        v.front
    })
}

/// Every pixel of the quad z = 0 (normal +z, seen from `view`) against the reference;
/// `back` compares with the back side.
fn compare_quad(
    image: &image::RgbaImage,
    lighting: &Lighting,
    view: &View,
    back: bool,
) -> Comparison {
    compare(image, |i, j| {
        Some(reference_at(
            lighting,
            view,
            pixel_point(view, i, j, 0.0),
            DVec3::Z,
            back,
        ))
    })
}

struct Comparison {
    covered: usize,
    max_error: f64,
    over_one: usize,
}

fn compare(
    image: &image::RgbaImage,
    mut expected: impl FnMut(u32, u32) -> Option<[f64; 3]>,
) -> Comparison {
    let mut c = Comparison {
        covered: 0,
        max_error: 0.0,
        over_one: 0,
    };

    for j in 0..SIZE {
        for i in 0..SIZE {
            let Some(e) = expected(i, j) else { continue };
            c.covered += 1;
            let px = image.get_pixel(i, j).0;
            let error = (0..3)
                .map(|k| (f64::from(px[k]) - e[k]).abs())
                .fold(0.0, f64::max);
            c.max_error = c.max_error.max(error);
            if error > 1.0 {
                c.over_one += 1;
            }
        }
    }
    // The measured error, shown with --nocapture.
    eprintln!("max error {:.3}/255 over {} pixels", c.max_error, c.covered);
    c
}

fn plastic() -> Material {
    Material {
        emission: Vec4::new(0.02, 0.0, 0.01, 1.0),
        ambient: Vec4::new(0.3, 0.2, 0.1, 1.0),
        diffuse: Vec4::new(0.7, 0.5, 0.3, 1.0),
        specular: Vec4::new(0.6, 0.6, 0.6, 1.0),
        shininess: 24.0,
    }
}

fn light_kinds() -> Vec<(&'static str, Light)> {
    let directional = Light {
        position: Vec4::new(0.3, -0.4, 1.0, 0.0),
        diffuse: Vec4::new(0.9, 0.8, 0.7, 1.0),
        specular: Vec4::ONE,
        ambient: Vec4::new(0.05, 0.05, 0.05, 1.0),
        ..Light::gl_default(1)
    };
    let point = Light {
        position: Vec4::new(-0.4, 0.3, 0.8, 1.0),
        diffuse: Vec4::new(1.0, 0.9, 0.8, 1.0),
        specular: Vec4::ONE,
        constant_attenuation: 0.5,
        linear_attenuation: 0.4,
        quadratic_attenuation: 0.6,
        ..Light::gl_default(1)
    };
    // The cone edge crosses the quad: cutoff 25 degrees from 1.2 above.
    let spot = Light {
        position: Vec4::new(0.1, 0.0, 1.2, 1.0),
        diffuse: Vec4::ONE,
        specular: Vec4::new(0.5, 0.5, 0.5, 1.0),
        spot_direction: Vec3::new(0.1, 0.05, -1.0),
        spot_cutoff: 25.0,
        spot_exponent: 6.0,
        ..Light::gl_default(1)
    };
    let gltf_spot = Light {
        falloff: Falloff::Gltf {
            range: Some(2.5),
            inner_cone: 12.0,
        },
        ..spot
    };
    // A 0.05 degree KHR cone from 1000 above: its edge crosses the quad. Subtracting
    // cosines within f32 rounding of 1 would lose the whole cone here.
    let narrow_gltf_spot = Light {
        position: Vec4::new(0.1, 0.0, 1000.0, 1.0),
        diffuse: Vec4::new(8e5, 8e5, 8e5, 1.0),
        specular: Vec4::new(0.0, 0.0, 0.0, 1.0),
        spot_direction: Vec3::new(0.0002, 0.0001, -1.0),
        spot_cutoff: 0.05,
        falloff: Falloff::Gltf {
            range: None,
            inner_cone: 0.02,
        },
        ..spot
    };
    // A 0.01 degree GL cone from 1000 above: cos(cutoff) rounds to 1 in f32, so only a
    // sin^2 test of the angle keeps the cone.
    let narrow_gl_spot = Light {
        position: Vec4::new(-0.1, 0.05, 1000.0, 1.0),
        diffuse: Vec4::ONE,
        specular: Vec4::new(0.0, 0.0, 0.0, 1.0),
        spot_direction: Vec3::new(0.0001, -0.0001, -1.0),
        spot_cutoff: 0.01,
        spot_exponent: 128.0,
        constant_attenuation: 1.0,
        linear_attenuation: 0.0,
        quadratic_attenuation: 0.0,
        ..spot
    };
    vec![
        ("directional", directional),
        ("narrow GL spot (0.01 degrees)", narrow_gl_spot),
        ("point with attenuation", point),
        ("spot (cone edge)", spot),
        ("spot with glTF falloff", gltf_spot),
        ("narrow glTF spot (0.05 degrees)", narrow_gltf_spot),
    ]
}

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
    let (image, report) = off
        .render_view(&s, &view, &ground_settings, SIZE, SIZE)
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
        "{wrong} pixels away from the outline disagree ({edge} on it)"
    );
    // Differences only along the outline: at most its length in pixels.
    eprintln!("shadow: {shadowed} pixels in the projected square, {edge} outline pixels differ");
    assert!(edge <= 40, "{edge} outline pixels differ");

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

/// 4 x 4 texels of distinct colours (sRGB-encoded bytes), row-major from the top.
fn checker_image() -> phong_scene::Image {
    let mut rgba8 = Vec::new();
    for j in 0..4u8 {
        for i in 0..4u8 {
            rgba8.extend([40 + 60 * i, 30 + 70 * j, 200 - 40 * i, 255]);
        }
    }
    phong_scene::Image {
        name: None,
        width: 4,
        height: 4,
        rgba8,
    }
}

fn srgb_decode(byte: u8) -> f64 {
    let c = f64::from(byte) / 255.0;
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

/// The quad with UVs (0, 0) at the top left to (1, 1) at the bottom right.
fn textured_quad() -> Primitive {
    let mut q = quad(0.0, 1.0, 1, 0);
    q.tex_coords = vec![
        q.positions
            .iter()
            .map(|p| [(p[0] + 1.0) / 2.0, (1.0 - p[1]) / 2.0])
            .collect(),
    ];
    q
}

fn texture_ref(transform: Option<phong_scene::TextureTransform>) -> phong_scene::TextureRef {
    phong_scene::TextureRef {
        image: 0,
        tex_coord: 0,
        color_space: phong_scene::ColorSpace::Srgb,
        wrap: [phong_scene::Wrap::Repeat; 2],
        linear_filter: false,
        transform,
    }
}

/// A base colour texture modulates the lit colour (GL_MODULATE) after sRGB decoding,
/// the specular sum is added after texturing, and KHR_texture_transform moves texels.
#[test]
fn textured_quad_modulates_the_lit_colour_texel_by_texel() {
    let Some(ctx) = context() else { return };
    let (_, light) = light_kinds()[0];
    let model = LightModel {
        separate_specular: true,
        ..LightModel::GL_DEFAULT
    };
    let view = top_view(false);
    let lighting = eye_lighting(&[light], Materials::both(plastic()), model, &view);
    let offset = phong_scene::TextureTransform {
        offset: [0.25, 0.5],
        rotation: 0.0,
        scale: [1.0, 1.0],
    };
    for transform in [None, Some(offset)] {
        let mut m = material(plastic(), false);
        m.textures.base_color = Some(texture_ref(transform));
        let mut s = scene(vec![textured_quad()], vec![m], vec![light]);
        s.images.push(checker_image());
        let image_data = checker_image();
        let mut off = Offscreen::with_context(ctx.clone(), &s).expect("upload");
        let (image, _) = off
            .render_view(&s, &view, &settings(Shading::Fragment, model), SIZE, SIZE)
            .expect("render");
        let c = compare(&image, |i, j| {
            let p = pixel_point(&view, i, j, 0.0);
            let (mut u, mut v) = ((p.x + 1.0) / 2.0, (1.0 - p.y) / 2.0);
            if let Some(t) = transform {
                u += f64::from(t.offset[0]);
                v += f64::from(t.offset[1]);
            }
            let (ti, tj) = (
                ((u.rem_euclid(1.0)) * 4.0).floor() as u32,
                ((v.rem_euclid(1.0)) * 4.0).floor() as u32,
            );
            let at = ((tj * 4 + ti) * 4) as usize;
            let texel = DVec3::new(
                srgb_decode(image_data.rgba8[at]),
                srgb_decode(image_data.rgba8[at + 1]),
                srgb_decode(image_data.rgba8[at + 2]),
            );
            let m = view.view_from_world.as_dmat4();
            let lit = phong_core::evaluate_vertex(
                &lighting,
                m.transform_point3(p),
                m.transform_vector3(DVec3::Z),
            )
            .front
            .clamped();
            Some(encode_linear(
                lit.primary.truncate() * texel + lit.secondary.truncate(),
            ))
        });
        assert!(
            c.over_one == 0,
            "transform {transform:?}: {} pixels over 1/255 (max {:.2})",
            c.over_one,
            c.max_error
        );
    }
}

/// A metallic-roughness texture maps each texel to Phong with the importer's closed form,
/// its specular bounded to [0, 1] under the displayed fit
/// (`phong_scene::mapping::texel_terms`): the renderer's WGSL copy agrees under both fits
/// (the texture's metals at low roughness have Ks up to 16 unbounded).
#[test]
fn metallic_roughness_texels_use_the_importers_mapping() {
    for fit in [MaterialFit::Displayed, MaterialFit::Radiance] {
        let Some(ctx) = context() else { return };
        metallic_roughness_texels_under(ctx, fit);
    }
}

fn metallic_roughness_texels_under(ctx: phong_render::GpuContext, fit: MaterialFit) {
    let (_, light) = light_kinds()[1];
    let base = [0.9f32, 0.6, 0.3, 1.0];
    let mut m = material(plastic(), false);
    m.source = MaterialSource::MetallicRoughness {
        base_color: base,
        metallic: 1.0,
        roughness: 1.0,
        emissive: [0.0; 3],
    };
    let used = match fit {
        MaterialFit::Displayed => MappingChoice::Displayed,
        MaterialFit::Radiance => MappingChoice::ClosedForm,
    };
    m.mapping_error = Some(MappingErrors {
        used,
        displayed: BrdfError::default(),
        closed_form: BrdfError::default(),
        fitted: BrdfError::default(),
        assimp: BrdfError::default(),
    });
    let mut mr = phong_scene::Image {
        name: None,
        width: 4,
        height: 4,
        rgba8: Vec::new(),
    };
    for j in 0..4u8 {
        for i in 0..4u8 {
            // green: roughness, blue: metallic.
            mr.rgba8.extend([0, 40 + 60 * i, 85 * j, 255]);
        }
    }
    let mut t = texture_ref(None);
    t.color_space = phong_scene::ColorSpace::Linear;
    m.textures.metallic_roughness = Some(t);
    let mut s = scene(vec![textured_quad()], vec![m], vec![light]);
    s.images.push(mr.clone());
    let mut off = Offscreen::with_context(ctx, &s).expect("upload");
    let view = top_view(false);
    let model = LightModel::GL_DEFAULT;
    let (image, _) = off
        .render_view(&s, &view, &settings(Shading::Fragment, model), SIZE, SIZE)
        .expect("render");
    let c = compare(&image, |i, j| {
        let p = pixel_point(&view, i, j, 0.0);
        let (u, v) = ((p.x + 1.0) / 2.0, (1.0 - p.y) / 2.0);
        let (ti, tj) = ((u * 4.0).floor() as usize, (v * 4.0).floor() as usize);
        let at = (tj * 4 + ti) * 4;
        let roughness = f32::from(mr.rgba8[at + 1]) / 255.0;
        let metallic = f32::from(mr.rgba8[at + 2]) / 255.0;
        let terms = phong_scene::mapping::texel_terms(
            Vec3::new(base[0], base[1], base[2]),
            metallic,
            roughness,
            fit,
        );
        // The material's own emission stays (the texture maps the reflectances only).
        let texel_material =
            phong_scene::mapping::gl_material(&terms, plastic().emission.truncate(), 1.0);
        let lighting = eye_lighting(&[light], Materials::both(texel_material), model, &view);
        Some(reference_at(&lighting, &view, p, DVec3::Z, false))
    });
    assert!(
        c.over_one == 0,
        "{fit:?}: {} pixels over 1/255 (max {:.2})",
        c.over_one,
        c.max_error
    );
}

fn lit_front(lighting: &Lighting, view: &View, p: DVec3) -> phong_core::SideColor {
    let m = view.view_from_world.as_dmat4();
    phong_core::evaluate_vertex(
        lighting,
        m.transform_point3(p),
        m.transform_vector3(DVec3::Z),
    )
    .front
    .clamped()
}

/// The checker texel under a pixel of the textured quad.
fn checker_texel(view: &View, i: u32, j: u32) -> [u8; 4] {
    let p = pixel_point(view, i, j, 0.0);
    let (u, v) = ((p.x + 1.0) / 2.0, (1.0 - p.y) / 2.0);
    let (ti, tj) = ((u * 4.0).floor() as usize, (v * 4.0).floor() as usize);
    let at = (tj * 4 + ti) * 4;
    let data = checker_image().rgba8;
    [data[at], data[at + 1], data[at + 2], data[at + 3]]
}

/// An emissive texture adds emission times the texel to the lit colour (no base
/// texture: nothing modulates).
#[test]
fn emissive_texture_adds_to_the_lit_colour() {
    let Some(ctx) = context() else { return };
    let (_, light) = light_kinds()[0];
    let mut lit = plastic();
    lit.emission = Vec4::new(0.3, 0.2, 0.1, 1.0);
    let mut m = material(lit, false);
    m.textures.emissive = Some(texture_ref(None));
    let mut s = scene(vec![textured_quad()], vec![m], vec![light]);
    s.images.push(checker_image());
    let mut off = Offscreen::with_context(ctx, &s).expect("upload");
    let view = top_view(false);
    let model = LightModel::GL_DEFAULT;
    let (image, _) = off
        .render_view(&s, &view, &settings(Shading::Fragment, model), SIZE, SIZE)
        .expect("render");
    // The reference without emission, plus emission x texel.
    let mut dark = lit;
    dark.emission = Vec4::new(0.0, 0.0, 0.0, 1.0);
    let lighting = eye_lighting(&[light], Materials::both(dark), model, &view);
    let c = compare(&image, |i, j| {
        let t = checker_texel(&view, i, j);
        let texel = DVec3::new(srgb_decode(t[0]), srgb_decode(t[1]), srgb_decode(t[2]));
        let l = lit_front(&lighting, &view, pixel_point(&view, i, j, 0.0));
        Some(encode_linear(
            l.primary.truncate() + lit.emission.truncate().as_dvec3() * texel,
        ))
    });
    assert!(
        c.over_one == 0,
        "{} pixels over 1/255 (max {:.2})",
        c.over_one,
        c.max_error
    );
}

/// Alpha MASK discards texels below the cutoff (the background shows); BLEND composites
/// back to front whatever the order of the scene's nodes.
#[test]
fn alpha_mask_discards_and_blend_sorts_back_to_front() {
    let Some(ctx) = context() else { return };
    let (_, light) = light_kinds()[0];
    let model = LightModel::GL_DEFAULT;
    let view = top_view(false);

    // MASK: texels with alpha 0 in a checker.
    let mut image_data = checker_image();
    for (k, px) in image_data.rgba8.chunks_mut(4).enumerate() {
        px[3] = if (k + k / 4) % 2 == 0 { 255 } else { 0 };
    }
    let mut m = material(plastic(), false);
    m.alpha = AlphaMode::Mask { cutoff: 0.5 };
    m.textures.base_color = Some(texture_ref(None));
    let mut s = scene(vec![textured_quad()], vec![m], vec![light]);
    s.images.push(image_data.clone());
    let mut off = Offscreen::with_context(ctx.clone(), &s).expect("upload");
    let (image, _) = off
        .render_view(&s, &view, &settings(Shading::Fragment, model), SIZE, SIZE)
        .expect("render");
    let mut discarded = 0;
    for j in 0..SIZE {
        for i in 0..SIZE {
            let p = pixel_point(&view, i, j, 0.0);
            let (u, v) = ((p.x + 1.0) / 2.0, (1.0 - p.y) / 2.0);
            let k = (v * 4.0).floor() as usize * 4 + (u * 4.0).floor() as usize;
            let transparent = image_data.rgba8[k * 4 + 3] == 0;
            let px = image.get_pixel(i, j).0;
            if transparent {
                discarded += 1;
                assert_eq!(px[..3], [0, 0, 0], "pixel ({i}, {j}) should be discarded");
            } else {
                assert!(px[..3] != [0, 0, 0], "pixel ({i}, {j}) was discarded");
            }
        }
    }
    assert_eq!(discarded, (SIZE * SIZE / 2) as usize);

    // BLEND: two half-transparent quads, the far one listed last.
    let blend = |colour: Vec4| {
        let mut m = material(
            Material {
                emission: colour.with_w(1.0),
                ambient: Vec4::new(0.0, 0.0, 0.0, 1.0),
                diffuse: Vec3::ZERO.extend(0.5),
                specular: Vec4::new(0.0, 0.0, 0.0, 1.0),
                shininess: 0.0,
            },
            false,
        );
        m.alpha = AlphaMode::Blend;
        m
    };
    let near = quad(0.5, 0.8, 1, 0);
    let far = quad(0.0, 1.0, 1, 1);
    let s = scene(
        vec![near, far],
        vec![
            blend(Vec4::new(1.0, 0.0, 0.0, 1.0)),
            blend(Vec4::new(0.0, 0.0, 1.0, 1.0)),
        ],
        vec![],
    );
    off.gpu_scene = off.renderer.upload(&off.ctx, &s).expect("upload");
    let plain = RenderSettings {
        light_model: LightModel {
            ambient: Vec4::ZERO,
            ..model
        },
        ..settings(Shading::Fragment, model)
    };
    let (image, report) = off
        .render_view(&s, &view, &plain, SIZE, SIZE)
        .expect("render");
    assert_eq!(report.draws, 2);
    // Blending happens on the encoded 8-bit values: far over black, then near over it.
    let centre = image.get_pixel(SIZE / 2, SIZE / 2).0;
    let far_over_black = (255.0 * 0.5_f64).round();
    let expected = [255.0 * 0.5, 0.0, far_over_black * 0.5];
    for k in 0..3 {
        assert!(
            (f64::from(centre[k]) - expected[k]).abs() <= 1.5,
            "centre {centre:?}, expected {expected:?}"
        );
    }
}

/// Vertex colours scale ambient and diffuse (glColorMaterial AMBIENT_AND_DIFFUSE).
#[test]
fn vertex_colours_scale_ambient_and_diffuse() {
    let Some(ctx) = context() else { return };
    let (_, light) = light_kinds()[1];
    let mut q = quad(0.0, 1.0, 1, 0);
    let colour = [0.2f32, 0.9, 0.5, 1.0];
    q.colors = Some(vec![colour; q.positions.len()]);
    let s = scene(vec![q], vec![material(plastic(), false)], vec![light]);
    let mut off = Offscreen::with_context(ctx, &s).expect("upload");
    let view = top_view(false);
    let model = LightModel::GL_DEFAULT;
    for shading in [Shading::Fragment, Shading::Vertex] {
        let (image, _) = off
            .render_view(&s, &view, &settings(shading, model), SIZE, SIZE)
            .expect("render");
        let c4 = Vec4::from_array(colour);
        let coloured = Material {
            ambient: (plastic().ambient.truncate() * c4.truncate()).extend(1.0),
            diffuse: plastic().diffuse * c4,
            ..plastic()
        };
        let lighting = eye_lighting(&[light], Materials::both(coloured), model, &view);
        if shading == Shading::Fragment {
            let c = compare_quad(&image, &lighting, &view, false);
            assert!(
                c.over_one == 0,
                "{} pixels over 1/255 (max {:.2})",
                c.over_one,
                c.max_error
            );
        } else {
            // Per vertex on two triangles: the corner pixels match the corner vertices'
            // colour within the interpolation over half a pixel.
            let corner = lit_front(&lighting, &view, pixel_point(&view, 0, SIZE - 1, 0.0));
            let want = encode_linear((corner.primary + corner.secondary).truncate());
            let got = image.get_pixel(0, SIZE - 1).0;
            for k in 0..3 {
                assert!(
                    (f64::from(got[k]) - want[k]).abs() < 3.0,
                    "{got:?} vs {want:?}"
                );
            }
        }
    }
}

/// A plane with a known normal texture (4 x 4 texels of tilted normals, scaled by
/// `normalTexture.scale`) and an occlusion texture, shaded per fragment, equals the f64
/// model at the perturbed normals (tangent +x, bitangent `cross(n, t) w` = +y, as glTF
/// defines the frame) with the ambient terms scaled by `1 + strength (texel - 1)`, within
/// the 1/255 of the other analytic tests.
#[test]
fn normal_and_occlusion_textures_match_the_reference_at_the_perturbed_normals() {
    let Some(ctx) = context() else { return };
    let (_, light) = light_kinds()[1];
    let (normal_scale, occlusion_strength) = (0.8f32, 0.5f32);
    let mut normals = phong_scene::Image {
        name: None,
        width: 4,
        height: 4,
        rgba8: Vec::new(),
    };
    let mut occlusion = normals.clone();
    for j in 0..4u8 {
        for i in 0..4u8 {
            // x and y tilted both ways, z towards the viewer.
            normals
                .rgba8
                .extend([40 + 58 * i, 215 - 58 * j, 200 + 15 * (i % 2), 255]);
            occlusion.rgba8.extend([30 + 70 * ((i + j) % 4), 0, 0, 255]);
        }
    }
    let mut m = material(plastic(), false);
    let linear = |image| phong_scene::TextureRef {
        image,
        color_space: phong_scene::ColorSpace::Linear,
        ..texture_ref(None)
    };
    m.textures.normal = Some(linear(0));
    m.textures.occlusion = Some(linear(1));
    m.textures.normal_scale = normal_scale;
    m.textures.occlusion_strength = occlusion_strength;
    let mut q = textured_quad();
    q.tangents = Some(vec![[1.0, 0.0, 0.0, 1.0]; q.positions.len()]);
    let mut s = scene(vec![q], vec![m], vec![light]);
    s.images.push(normals.clone());
    s.images.push(occlusion.clone());
    let mut off = Offscreen::with_context(ctx, &s).expect("upload");
    let view = top_view(false);
    let model = LightModel::GL_DEFAULT;
    let (image, _) = off
        .render_view(&s, &view, &settings(Shading::Fragment, model), SIZE, SIZE)
        .expect("render");
    let c = compare(&image, |i, j| {
        let p = pixel_point(&view, i, j, 0.0);
        let (u, v) = ((p.x + 1.0) / 2.0, (1.0 - p.y) / 2.0);
        let (ti, tj) = ((u * 4.0).floor() as usize, (v * 4.0).floor() as usize);
        let at = (tj * 4 + ti) * 4;
        let channel = |image: &phong_scene::Image, k: usize| f64::from(image.rgba8[at + k]) / 255.0;
        let scale = f64::from(normal_scale);
        let texel = DVec3::new(
            (channel(&normals, 0) * 2.0 - 1.0) * scale,
            (channel(&normals, 1) * 2.0 - 1.0) * scale,
            channel(&normals, 2) * 2.0 - 1.0,
        );
        let (t, b, n) = (DVec3::X, DVec3::Z.cross(DVec3::X), DVec3::Z);
        let perturbed = (t * texel.x + b * texel.y + n * texel.z).normalize();
        let ambient_scale = 1.0 + f64::from(occlusion_strength) * (channel(&occlusion, 0) - 1.0);
        let mut occluded = plastic();
        let ambient = (occluded.ambient.truncate().as_dvec3() * ambient_scale).as_vec3();
        occluded.ambient = ambient.extend(occluded.ambient.w);
        let lighting = eye_lighting(&[light], Materials::both(occluded), model, &view);
        Some(reference_at(&lighting, &view, p, perturbed, false))
    });
    assert!(
        c.over_one == 0,
        "{} pixels over 1/255 (max {:.2})",
        c.over_one,
        c.max_error
    );
    // The texture changes the picture: the unperturbed plane differs.
    let flat = compare(&image, |i, j| {
        let lighting = eye_lighting(&[light], Materials::both(plastic()), model, &view);
        Some(reference_at(
            &lighting,
            &view,
            pixel_point(&view, i, j, 0.0),
            DVec3::Z,
            false,
        ))
    });
    assert!(
        flat.over_one > flat.covered / 2,
        "{} of {}",
        flat.over_one,
        flat.covered
    );
}
