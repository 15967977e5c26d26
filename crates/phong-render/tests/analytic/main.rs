//! The renderer against phong-core's f64 reference on scenes whose every pixel's position
//! and normal are known: a quad seen straight on through an orthographic camera (pixel
//! centres map to known points), a tessellated sphere (the pixel's triangle and
//! barycentric coordinates found on the CPU), and planar shadows against the silhouette
//! projected on the CPU by phong-core's shadow math.
//!
//! This file holds the scenes, the views and the comparison; `lighting.rs` the lit
//! quads and sphere (every light kind, both sides, per vertex, the pipeline variants),
//! `shadows.rs` the planar shadows, `textures.rs` the texture slots, alpha modes and
//! vertex colours.
//!
//! These need a GPU adapter (Mesa's lavapipe in CI, where a missing one fails them;
//! elsewhere they skip with a message).

use glam::{DVec3, DVec4, Mat3, Mat4, Vec3, Vec4};
use phong_core::{Falloff, Light, LightModel, Lighting, Material, Materials, PlanarShadow};
use phong_render::camera::View;
use phong_render::{AntiAliasing, Offscreen, RenderSettings, Shading, ShadowMasks};

#[path = "../gpu_support/mod.rs"]
mod gpu_support;
mod lighting;
mod shadows;
mod textures;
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
            emissive_strength: 1.0,
        },
        phong: Materials::both(m),
        lit: true,
        alpha: AlphaMode::Opaque,
        double_sided,
        textures: MaterialTextures::default(),
        shininess_unclamped: None,
        mapping_error: None,
        metallic_roughness_mean: None,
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
            placement: None,
            skin: None,
        })
        .collect();
    Scene {
        meshes: meshes
            .into_iter()
            .map(|p| Mesh {
                name: None,
                primitives: vec![p],
                weights: Vec::new(),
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
        animations: Vec::new(),
        hierarchy: None,
        skins: Vec::new(),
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
        morph_targets: Vec::new(),
        skin_weights: None,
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
        antialiasing: AntiAliasing::None,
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
