//! Synthetic scenes for benchmarks and reports: tessellated spheres on a grid, lit by any
//! number of lights of one kind.

use glam::{DVec4, Mat3, Mat4, Vec3, Vec4};
pub use phong_core::LightKind;
use phong_core::{Light, Material, Materials};
use phong_scene::{
    AlphaMode, Bounds, Instance, MaterialSource, MaterialTextures, Mesh, Primitive, Scene,
    SceneLight, SceneMaterial,
};

/// A UV sphere of radius 1 with `rings` x `segments` quads (2 triangles each).
#[must_use]
pub fn uv_sphere(rings: u32, segments: u32) -> Primitive {
    let rings = rings.max(2);
    let segments = segments.max(3);
    let mut positions = Vec::new();
    for r in 0..=rings {
        let theta = std::f32::consts::PI * r as f32 / rings as f32;
        for s in 0..=segments {
            let phi = std::f32::consts::TAU * s as f32 / segments as f32;
            positions.push([
                theta.sin() * phi.cos(),
                theta.cos(),
                theta.sin() * phi.sin(),
            ]);
        }
    }
    let mut indices = Vec::new();
    for r in 0..rings {
        for s in 0..segments {
            let a = r * (segments + 1) + s;
            let b = a + segments + 1;
            indices.extend([a, a + 1, b, a + 1, b + 1, b]);
        }
    }
    Primitive {
        normals: positions.clone(),
        positions,
        tex_coords: Vec::new(),
        colors: None,
        indices,
        material: Some(0),
        generated_normals: false,
        tangents: None,
        morph_targets: Vec::new(),
        skin_weights: None,
    }
}

/// `grid` x `grid` unit spheres of `rings` x `segments` on the plane y = 0 (spacing 2.5),
/// lit by `lights` lights of `kind` spread over the grid (point and spot lights
/// attenuated, spots pointing down with a 40 degree cone).
#[must_use]
pub fn sphere_grid(grid: u32, rings: u32, segments: u32, lights: usize, kind: LightKind) -> Scene {
    let grid = grid.max(1);
    let spacing = 2.5;
    let offset = (grid - 1) as f32 * spacing / 2.0;
    let mut bounds = Bounds::EMPTY;
    let mut instances = Vec::new();
    for j in 0..grid {
        for i in 0..grid {
            let center = Vec3::new(
                i as f32 * spacing - offset,
                1.0,
                j as f32 * spacing - offset,
            );
            bounds.add(center - Vec3::ONE);
            bounds.add(center + Vec3::ONE);
            instances.push(Instance {
                node: instances.len(),
                name: None,
                mesh: 0,
                world_from_local: Mat4::from_translation(center),
                normal_matrix: Mat3::IDENTITY,
                flips_winding: false,
                placement: None,
                skin: None,
            });
        }
    }
    let material = Material {
        emission: Vec4::new(0.0, 0.0, 0.0, 1.0),
        ambient: Vec4::new(0.3, 0.25, 0.2, 1.0),
        diffuse: Vec4::new(0.7, 0.5, 0.3, 1.0),
        specular: Vec4::new(0.5, 0.5, 0.5, 1.0),
        shininess: 32.0,
    };
    let extent = offset + spacing;
    let lights = (0..lights)
        .map(|k| {
            // A golden-angle spiral over the grid, 3 units up.
            let t = (k as f32 + 0.5) / lights as f32;
            let angle = k as f32 * 2.399_963;
            let radius = extent * t.sqrt();
            let p = Vec3::new(radius * angle.cos(), 3.0, radius * angle.sin());
            let colour = Vec4::new(0.9, 0.85, 0.8, 1.0) * (2.0 / lights as f32).min(1.0);
            let mut light = Light {
                diffuse: colour.with_w(1.0),
                specular: colour.with_w(1.0),
                ..Light::gl_default(1)
            };
            match kind {
                LightKind::Directional => {
                    light.position = (p - Vec3::new(0.0, -10.0, 0.0)).normalize().extend(0.0);
                }
                LightKind::Point | LightKind::Spot => {
                    light.position = p.extend(1.0);
                    light.constant_attenuation = 1.0;
                    light.quadratic_attenuation = 0.05;
                    if kind == LightKind::Spot {
                        light.spot_direction = Vec3::NEG_Y;
                        light.spot_cutoff = 40.0;
                        light.spot_exponent = 4.0;
                    }
                }
            }
            SceneLight::added(None, light)
        })
        .collect();
    Scene {
        meshes: vec![Mesh {
            name: Some("sphere".to_owned()),
            primitives: vec![uv_sphere(rings, segments)],
            weights: Vec::new(),
        }],
        instances,
        materials: vec![SceneMaterial {
            name: None,
            source: MaterialSource::MetallicRoughness {
                base_color: [0.7, 0.5, 0.3, 1.0],
                metallic: 0.0,
                roughness: 0.5,
                emissive: [0.0; 3],
                emissive_strength: 1.0,
            },
            phong: Materials::both(material),
            lit: true,
            alpha: AlphaMode::Opaque,
            double_sided: false,
            textures: MaterialTextures::default(),
            shininess_unclamped: None,
            mapping_error: None,
            metallic_roughness_mean: None,
        }],
        images: Vec::new(),
        cameras: Vec::new(),
        lights,
        shadow_plane: DVec4::new(0.0, 1.0, 0.0, 0.0),
        light_model: None,
        bounds,
        exposure: 1.0,
        not_imported: Vec::new(),
        animations: Vec::new(),
        hierarchy: None,
        skins: Vec::new(),
    }
}
