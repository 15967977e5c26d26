//! Simplified geometry for previews (GPU-free): for scenes with many triangles, two more
//! index buffers per primitive, made with meshoptimizer's edge-collapse simplifier (the
//! `meshopt` crate) over the primitive's own vertices: one for the lit scene (about
//! [`PREVIEW_TRIANGLE_BUDGET`] triangles over all instances) and a coarser one for the
//! shadow passes (about [`PREVIEW_SHADOW_TRIANGLE_BUDGET`]), since a shadow on the ground
//! shows only an outline.
//!
//! On a CPU rasteriser a frame of a large scene is bound by its triangles (each shadow
//! pass draws them all again), so the viewer draws its moving previews with these and
//! the full geometry once the view rests. Snapshots and full-quality frames never use
//! them ([`RenderSettings::preview_geometry`](crate::RenderSettings::preview_geometry)).

use phong_scene::{Primitive, Scene};

/// About how many triangles (over all instances) a preview's lit scene draws.
pub const PREVIEW_TRIANGLE_BUDGET: usize = 20_000;

/// About how many triangles (over all instances) each shadow pass of a preview draws.
pub const PREVIEW_SHADOW_TRIANGLE_BUDGET: usize = 5_000;

/// Below this share of the scene's triangles simplification is worth it; a scene that
/// would keep more draws its full geometry in previews too.
const MIN_USEFUL_RATIO: f64 = 0.5;

/// Primitives with fewer triangles are left whole (the saving is small and the shape
/// would suffer most).
const MIN_TRIANGLES: usize = 256;

/// The largest deviation the simplifier may introduce, relative to the primitive's
/// extent (meshoptimizer's `target_error`): 2 % keeps the lit shapes recognisable at
/// preview resolution, 4 % the shadows' outlines.
const MAX_RELATIVE_ERROR: f32 = 0.02;
const MAX_RELATIVE_SHADOW_ERROR: f32 = 0.04;

/// One primitive's simplified triangle lists (indices into its own vertices).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct PrimitiveLod {
    /// What a preview's lit scene draws.
    pub lit: Vec<u32>,
    /// What a preview's shadow passes draw (at most as many triangles as `lit`).
    pub shadow: Vec<u32>,
}

/// Simplified geometry per mesh, per primitive (`None`: the primitive is drawn whole).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct PreviewLod {
    /// Per mesh, per primitive.
    pub primitives: Vec<Vec<Option<PrimitiveLod>>>,
}

impl PreviewLod {
    /// Triangles a preview of `scene` draws with this level of detail over all
    /// instances: in the lit scene, and in each shadow pass.
    #[must_use]
    pub fn triangles_drawn(&self, scene: &Scene) -> (usize, usize) {
        let mut drawn = (0, 0);
        for instance in &scene.instances {
            let Some(mesh) = scene.meshes.get(instance.mesh) else {
                continue;
            };
            let lods = self.primitives.get(instance.mesh);
            for (k, p) in mesh.primitives.iter().enumerate() {
                match lods.and_then(|l| l.get(k)).and_then(Option::as_ref) {
                    Some(lod) => {
                        drawn.0 += lod.lit.len() / 3;
                        drawn.1 += lod.shadow.len() / 3;
                    }
                    None => {
                        drawn.0 += p.indices.len() / 3;
                        drawn.1 += p.indices.len() / 3;
                    }
                }
            }
        }
        drawn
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
    let shadow_ratio = PREVIEW_SHADOW_TRIANGLE_BUDGET as f64 / drawn.max(1) as f64;
    PreviewLod {
        primitives: scene
            .meshes
            .iter()
            .map(|mesh| {
                mesh.primitives
                    .iter()
                    .map(|p| {
                        let lit = simplify(p, &p.indices, ratio, MAX_RELATIVE_ERROR)?;
                        // The shadow level from the lit one: fewer triangles to collapse.
                        let shadow =
                            simplify(p, &lit, shadow_ratio / ratio, MAX_RELATIVE_SHADOW_ERROR)
                                .unwrap_or_else(|| lit.clone());
                        Some(PrimitiveLod { lit, shadow })
                    })
                    .collect()
            })
            .collect(),
    }
}

/// `indices` (a triangle list over `primitive`'s vertices) reduced to about `ratio` of
/// their triangles, or `None` when left whole (too small, broken, or nothing to gain).
fn simplify(primitive: &Primitive, indices: &[u32], ratio: f64, error: f32) -> Option<Vec<u32>> {
    let triangles = indices.len() / 3;
    if triangles < MIN_TRIANGLES
        || !indices.len().is_multiple_of(3)
        || indices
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
        indices,
        &adapter,
        target,
        error,
        meshopt::SimplifyOptions::None,
        None,
    );
    (!simplified.is_empty() && simplified.len() < indices.len()).then_some(simplified)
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
        let (lit, shadow) = lod.triangles_drawn(&scene);
        assert!(
            (PREVIEW_TRIANGLE_BUDGET / 2..=PREVIEW_TRIANGLE_BUDGET * 3 / 2).contains(&lit),
            "{lit} triangles for a budget of {PREVIEW_TRIANGLE_BUDGET}"
        );
        // The shadow level is coarser, as far as its error bound lets it go (a sphere
        // of a few hundred triangles stops before the budget).
        assert!(
            shadow >= PREVIEW_SHADOW_TRIANGLE_BUDGET / 2 && shadow < lit,
            "{shadow} shadow triangles against {lit} lit"
        );
        for (mesh, lods) in scene.meshes.iter().zip(&lod.primitives) {
            for (primitive, lod) in mesh.primitives.iter().zip(lods) {
                let lod = lod.as_ref().expect("each sphere is simplified");
                for indices in [&lod.lit, &lod.shadow] {
                    assert_eq!(indices.len() % 3, 0);
                    assert!(
                        indices
                            .iter()
                            .all(|&i| (i as usize) < primitive.positions.len())
                    );
                }
            }
        }
    }

    #[test]
    fn broken_primitives_are_left_whole() {
        let scene = sphere_grid(6, 48, 96, 1, LightKind::Directional);
        let mut primitive = scene.meshes[0].primitives[0].clone();
        primitive.positions[5] = [f32::NAN, 0.0, 0.0];
        assert_eq!(simplify(&primitive, &primitive.indices, 0.1, 0.02), None);
        let mut primitive = scene.meshes[0].primitives[0].clone();
        primitive.indices[7] = u32::MAX;
        assert_eq!(simplify(&primitive, &primitive.indices, 0.1, 0.02), None);
    }
}
