//! The lightings and vertices the GL-term and cone studies share, and their comparison
//! of the batch evaluator with the f64 reference.

use glam::{DVec3, Vec3, Vec4};
use phong_core::{BatchEvaluator, Light, LightModel, Lighting, Material, Materials};

/// One light on `material`, no global ambient.
pub(super) fn single_light(light: Light, material: Material) -> Lighting {
    Lighting {
        model: LightModel {
            ambient: Vec4::new(0.0, 0.0, 0.0, 1.0),
            ..LightModel::GL_DEFAULT
        },
        materials: Materials::both(material),
        lights: vec![light],
        normalize: false,
    }
}

pub(super) const BLACK: Vec4 = Vec4::new(0.0, 0.0, 0.0, 1.0);

/// A white material with only a diffuse term.
pub(super) const DIFFUSE_ONLY: Material = Material {
    ambient: BLACK,
    diffuse: Vec4::ONE,
    specular: BLACK,
    ..Material::GL_DEFAULT
};

/// The vertex at angle `theta` (radians) from the -z axis on the unit sphere around the
/// origin, its normal facing the origin (in f32).
pub(super) fn facing_origin(theta: f64) -> (Vec3, Vec3) {
    let p = DVec3::new(theta.sin(), 0.0, -theta.cos()).as_vec3();
    (p, -p)
}

/// The largest clamped colour difference between the batch evaluator and the reference.
pub(super) fn max_clamped_error(lighting: &Lighting, vertices: &[(Vec3, Vec3)]) -> f64 {
    batch_and_reference(lighting, vertices)
        .into_iter()
        .map(|(g, w)| (g.clamp(0.0, 1.0) - w.clamp(0.0, 1.0)).abs())
        .fold(0.0, f64::max)
}

/// Evaluates `lighting` at `(p, n)` with the batch evaluator (unclamped) and the f64
/// reference; returns both front primary colours' red channels.
pub(super) fn batch_and_reference(
    lighting: &Lighting,
    vertices: &[(Vec3, Vec3)],
) -> Vec<(f64, f64)> {
    let evaluator = BatchEvaluator::with_options(
        lighting,
        phong_core::BatchOptions {
            clamp: false,
            specialize: true,
            parallel: false,
        },
    )
    .expect("legal lighting");
    let arrays = phong_core::VertexArrays::from_vertices(vertices);
    let out = evaluator.evaluate(&arrays.batch()).expect("lengths");
    vertices
        .iter()
        .enumerate()
        .map(|(i, &(p, n))| {
            let want = phong_core::evaluate_vertex(lighting, p.as_dvec3(), n.as_dvec3());
            (f64::from(out.front(i)[0]), want.front.primary.x)
        })
        .collect()
}
