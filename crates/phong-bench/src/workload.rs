//! Deterministic benchmark workloads: the vertices and lights of Mesa's own
//! fixed-function benchmark (`tools/mesa_bench.py` of the shared tools), and a mix with
//! directional lights, so phong and Mesa are measured on comparable work.

use glam::{Vec3, Vec4};
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64Mcg;

use phong_core::{Light, LightModel, Lighting, Material, Materials, VertexArrays};

/// Which lights a benchmark lighting has.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LightMix {
    /// As `mesa_bench.py`: every light positional and attenuated `(1, 0.1, 0.02)`,
    /// odd-numbered ones spot lights (cutoff 45, exponent 10) aimed at the box centre.
    MesaBench,
    /// As [`LightMix::MesaBench`], but every fourth light (3, 7, ...) directional.
    Mixed,
}

/// Centre of the vertex box (eye space).
const BOX_CENTRE: Vec3 = Vec3::new(0.0, 0.0, -2.0);

/// `n_lights` lights around the vertex box, local viewer on, shininess 32, single colour,
/// two-sided as asked: the state `mesa_bench.py` draws with.
#[must_use]
pub fn benchmark_lighting(n_lights: usize, mix: LightMix, two_side: bool) -> Lighting {
    let lights = (0..n_lights)
        .map(|i| {
            let a = 2.0 * std::f32::consts::PI * (i as f32 + 0.5) / n_lights.max(1) as f32;
            let pos = Vec3::new(2.0 * a.cos(), 2.0 * a.sin(), 0.5);
            let spot = i % 2 == 1;
            let directional = mix == LightMix::Mixed && i % 4 == 3;
            Light {
                position: if directional {
                    pos.normalize().extend(0.0)
                } else {
                    pos.extend(1.0)
                },
                ambient: Vec4::new(0.05, 0.05, 0.05, 1.0),
                diffuse: Vec4::new(0.5, 0.5, 0.5, 1.0),
                specular: Vec4::new(0.6, 0.6, 0.6, 1.0),
                constant_attenuation: 1.0,
                linear_attenuation: 0.1,
                quadratic_attenuation: 0.02,
                spot_direction: (BOX_CENTRE - pos).normalize(),
                spot_exponent: if spot { 10.0 } else { 0.0 },
                spot_cutoff: if spot { 45.0 } else { 180.0 },
                falloff: phong_core::Falloff::Gl,
            }
        })
        .collect();
    Lighting {
        model: LightModel {
            ambient: Vec4::new(0.2, 0.2, 0.2, 1.0),
            local_viewer: true,
            two_side,
            separate_specular: false,
        },
        materials: Materials::both(Material {
            emission: Vec4::new(0.0, 0.0, 0.0, 1.0),
            ambient: Vec4::new(0.2, 0.2, 0.2, 1.0),
            diffuse: Vec4::new(0.8, 0.7, 0.6, 1.0),
            specular: Vec4::new(0.5, 0.5, 0.5, 1.0),
            shininess: 32.0,
        }),
        lights,
        normalize: false,
    }
}

/// `n` vertices uniform in the box `x, y in [-1, 1]`, `z in [-3, -1]` with uniformly
/// random unit normals, from a fixed seed.
#[must_use]
pub fn benchmark_vertices(n: usize, seed: u64) -> VertexArrays {
    let mut rng = Pcg64Mcg::seed_from_u64(seed);
    let mut arrays = VertexArrays::default();
    for axis in arrays.positions.iter_mut().chain(arrays.normals.iter_mut()) {
        axis.reserve(n);
    }
    for _ in 0..n {
        let p = Vec3::new(
            rng.random_range(-1.0..=1.0),
            rng.random_range(-1.0..=1.0),
            rng.random_range(-3.0..=-1.0),
        );
        let normal = loop {
            let v = Vec3::new(
                rng.random_range(-1.0..=1.0),
                rng.random_range(-1.0..=1.0),
                rng.random_range(-1.0..=1.0),
            );
            let len2 = v.length_squared();
            if len2 > 1e-4 && len2 <= 1.0 {
                break v / len2.sqrt();
            }
        };
        for k in 0..3 {
            arrays.positions[k].push(p[k]);
            arrays.normals[k].push(normal[k]);
        }
    }
    arrays
}
