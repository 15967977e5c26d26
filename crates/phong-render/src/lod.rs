//! Simplified geometry for previews (GPU-free): for scenes with many triangles, a
//! second index buffer per primitive that draws about [`PREVIEW_TRIANGLE_BUDGET`]
//! triangles in all, made with meshoptimizer's edge-collapse simplifier (the `meshopt`
//! crate) over the primitive's own vertices.
//!
//! On a CPU rasteriser a frame of a large scene is bound by its triangles (each shadow
//! pass draws them all again), so the viewer draws its moving previews with these and
//! the full geometry once the view rests. Snapshots and full-quality frames never use
//! them ([`RenderSettings::preview_geometry`](crate::RenderSettings::preview_geometry)).

use phong_scene::{Primitive, Scene};

/// About how many triangles (over all instances) a preview draws.
pub const PREVIEW_TRIANGLE_BUDGET: usize = 20_000;

/// Below this share of the scene's triangles simplification is worth it; a scene that
/// would keep more draws its full geometry in previews too.
const MIN_USEFUL_RATIO: f64 = 0.5;

/// Primitives with fewer triangles are left whole (the saving is small and the shape
/// would suffer most).
const MIN_TRIANGLES: usize = 256;

/// The largest deviation the simplifier may introduce, relative to the primitive's
/// extent (meshoptimizer's `target_error`): 2 % keeps silhouettes and shadows
/// recognisable at preview resolution.
const MAX_RELATIVE_ERROR: f32 = 0.02;

/// Simplified indices per mesh, per primitive (`None`: the primitive is drawn whole).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct PreviewLod {
    /// Indices into the primitive's own vertices, a triangle list.
    pub indices: Vec<Vec<Option<Vec<u32>>>>,
}

impl PreviewLod {
    /// Triangles a preview of `scene` draws with this level of detail (over all
    /// instances).
    #[must_use]
    pub fn triangles_drawn(&self, scene: &Scene) -> usize {
        scene
            .instances
            .iter()
            .filter_map(|instance| {
                let mesh = scene.meshes.get(instance.mesh)?;
                let lod = self.indices.get(instance.mesh);
                Some(
                    mesh.primitives
                        .iter()
                        .enumerate()
                        .map(
                            |(k, p)| match lod.and_then(|l| l.get(k)).and_then(Option::as_ref) {
                                Some(indices) => indices.len() / 3,
                                None => p.indices.len() / 3,
                            },
                        )
                        .sum::<usize>(),
                )
            })
            .sum()
    }
}

/// The preview level of detail of `scene`: empty (everything whole) when the scene
/// draws at most twice [`PREVIEW_TRIANGLE_BUDGET`] triangles.
#[must_use]
pub fn preview_lod(scene: &Scene) -> PreviewLod {
    let drawn: usize = scene
        .instances
        .iter()
        .filter_map(|i| scene.meshes.get(i.mesh))
        .map(phong_scene::Mesh::triangle_count)
        .sum();
    let ratio = PREVIEW_TRIANGLE_BUDGET as f64 / drawn.max(1) as f64;
    if ratio > MIN_USEFUL_RATIO {
        return PreviewLod::default();
    }
    PreviewLod {
        indices: scene
            .meshes
            .iter()
            .map(|mesh| mesh.primitives.iter().map(|p| simplify(p, ratio)).collect())
            .collect(),
    }
}

/// `primitive`'s triangles reduced to about `ratio` of their number, or `None` when it
/// is left whole (too small, or nothing to gain).
fn simplify(primitive: &Primitive, ratio: f64) -> Option<Vec<u32>> {
    let triangles = primitive.indices.len() / 3;
    if triangles < MIN_TRIANGLES
        || !primitive.indices.len().is_multiple_of(3)
        || primitive
            .indices
            .iter()
            .any(|&i| i as usize >= primitive.positions.len())
        || primitive.positions.iter().flatten().any(|c| !c.is_finite())
    {
        return None;
    }
    let adapter = meshopt::VertexDataAdapter::new(
        bytemuck::cast_slice(&primitive.positions),
        size_of::<[f32; 3]>(),
        0,
    )
    .ok()?;
    let target = ((triangles as f64 * ratio).ceil() as usize).max(1) * 3;
    let simplified = meshopt::simplify(
        &primitive.indices,
        &adapter,
        target,
        MAX_RELATIVE_ERROR,
        meshopt::SimplifyOptions::None,
        None,
    );
    (!simplified.is_empty() && simplified.len() < primitive.indices.len()).then_some(simplified)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::workload::{LightKind, sphere_grid};

    #[test]
    fn small_scenes_are_left_whole() {
        let scene = sphere_grid(2, 12, 24, 1, LightKind::Directional);
        assert!(
            scene
                .meshes
                .iter()
                .map(|m| m.triangle_count())
                .sum::<usize>()
                < 2 * PREVIEW_TRIANGLE_BUDGET
        );
        assert_eq!(preview_lod(&scene), PreviewLod::default());
    }

    #[test]
    fn large_scenes_come_near_the_budget_with_valid_indices() {
        // 36 spheres of 9,216 triangles: 331,776 triangles drawn.
        let scene = sphere_grid(6, 48, 96, 1, LightKind::Directional);
        let lod = preview_lod(&scene);
        let drawn = lod.triangles_drawn(&scene);
        assert!(
            (PREVIEW_TRIANGLE_BUDGET / 2..=PREVIEW_TRIANGLE_BUDGET * 3 / 2).contains(&drawn),
            "{drawn} triangles for a budget of {PREVIEW_TRIANGLE_BUDGET}"
        );
        for (mesh, lods) in scene.meshes.iter().zip(&lod.indices) {
            for (primitive, indices) in mesh.primitives.iter().zip(lods) {
                let indices = indices.as_ref().expect("each sphere is simplified");
                assert_eq!(indices.len() % 3, 0);
                assert!(
                    indices
                        .iter()
                        .all(|&i| (i as usize) < primitive.positions.len())
                );
            }
        }
    }

    #[test]
    fn broken_primitives_are_left_whole() {
        let scene = sphere_grid(6, 48, 96, 1, LightKind::Directional);
        let mut primitive = scene.meshes[0].primitives[0].clone();
        primitive.positions[5] = [f32::NAN, 0.0, 0.0];
        assert_eq!(simplify(&primitive, 0.1), None);
        let mut primitive = scene.meshes[0].primitives[0].clone();
        primitive.indices[7] = u32::MAX;
        assert_eq!(simplify(&primitive, 0.1), None);
    }
}
