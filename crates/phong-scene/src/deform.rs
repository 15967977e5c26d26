//! Meshes deformed by morph targets and skins (glTF 2.0 sections 3.7.2.2 and 3.7.3),
//! on the CPU: the vertices of each instance that a pose deforms, ready to upload.
//!
//! Morphing comes first: a target's displacements are added in proportion to its weight
//! (the node's animated weights, else the mesh's defaults), normals and tangents
//! renormalised. Skinning then places each vertex by the weighted sum of its joints'
//! matrices, `world(joint) * inverse_bind_matrix`, with weights normalised to sum 1;
//! normals go through that sum's inverse transpose. The results are in the instance's
//! own frame (the skinned world positions taken back through the inverse of its world
//! transform), so that a draw places them by `world_from_local` as it places any mesh;
//! the node's own transform therefore does not move a skinned mesh, as glTF requires.

use glam::{Mat3, Mat4, Vec3, Vec4};
use serde::{Deserialize, Serialize};

use crate::pose::Pose;
use crate::{Bounds, Instance, Primitive, Scene};

/// One morph target of a primitive: displacements per vertex (each list empty, or as
/// long as the primitive's positions).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct MorphTarget {
    /// Position displacements.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub positions: Vec<[f32; 3]>,
    /// Normal displacements.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub normals: Vec<[f32; 3]>,
    /// Tangent displacements (xyz; the sign stays).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub tangents: Vec<[f32; 3]>,
}

/// The joints each vertex of a primitive is bound to, `influences` a vertex: glTF's
/// JOINTS_n and WEIGHTS_n sets side by side (4 a set).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct SkinWeights {
    /// Joints and weights a vertex (a multiple of 4).
    pub influences: usize,
    /// Indices into the skin's joints, `influences` a vertex.
    pub joints: Vec<u16>,
    /// Their weights, `influences` a vertex, normalised to sum 1 (a vertex whose
    /// weights are all 0 is left where it is).
    pub weights: Vec<f32>,
}

/// A skin: the joints that move a mesh, and the matrices that take the mesh into each
/// joint's frame at bind time.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Skin {
    /// Name from the file.
    pub name: Option<String>,
    /// Per joint, its node's placement in [`Scene::hierarchy`].
    pub joints: Vec<usize>,
    /// Per joint, its inverse bind matrix (identity where the file gives none).
    pub inverse_bind_matrices: Vec<Mat4>,
}

/// An instance's primitives as a pose deforms them, in the instance's own frame.
#[derive(Clone, Debug, PartialEq)]
pub struct DeformedInstance {
    /// Index into [`Scene::instances`].
    pub instance: usize,
    /// Per primitive of its mesh.
    pub primitives: Vec<DeformedPrimitive>,
}

/// A primitive's deformed vertices (as many as its positions).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct DeformedPrimitive {
    /// Positions.
    pub positions: Vec<[f32; 3]>,
    /// Unit normals.
    pub normals: Vec<[f32; 3]>,
    /// Tangents, where the primitive has them.
    pub tangents: Option<Vec<[f32; 4]>>,
}

impl Scene {
    /// Whether any instance is deformed: skinned, or its mesh has morph targets.
    #[must_use]
    pub fn deforms(&self) -> bool {
        self.instances.iter().any(|i| self.is_deformed(i))
    }

    /// Whether `instance` is deformed: skinned, or its mesh has morph targets.
    #[must_use]
    pub fn is_deformed(&self, instance: &Instance) -> bool {
        instance.skin.is_some() || self.meshes.get(instance.mesh).is_some_and(has_targets)
    }

    /// The vertices of every deformed instance (see [`Scene::deforms`]) at `pose` (from
    /// this scene's hierarchy, with the instances placed as it places them).
    #[must_use]
    pub fn deformed(&self, pose: &Pose) -> Vec<DeformedInstance> {
        (0..self.instances.len())
            .filter_map(|i| self.deform_instance(i, self.instances[i].world_from_local, pose))
            .collect()
    }

    /// Per instance, the world position of every vertex it draws at `pose` (which the
    /// scene must be posed by): deformed instances' vertices as `pose` deforms them,
    /// the others' as their meshes give them.
    #[must_use]
    pub fn drawn_positions(&self, pose: &Pose) -> Vec<Vec<Vec3>> {
        let deformed = self.deformed(pose);
        self.instances
            .iter()
            .enumerate()
            .map(|(i, instance)| {
                let local: Vec<[f32; 3]> = match deformed.iter().find(|d| d.instance == i) {
                    Some(d) => d
                        .primitives
                        .iter()
                        .flat_map(|p| p.positions.clone())
                        .collect(),
                    None => self
                        .meshes
                        .get(instance.mesh)
                        .into_iter()
                        .flat_map(|m| &m.primitives)
                        .flat_map(|p| p.positions.clone())
                        .collect(),
                };
                local
                    .into_iter()
                    .map(|p| instance.world_from_local.transform_point3(Vec3::from(p)))
                    .collect()
            })
            .collect()
    }

    /// The world box of every deformed instance's vertices at `pose`, each instance
    /// placed where `pose` puts it (the scene itself need not be posed).
    #[must_use]
    pub fn deformed_bounds(&self, pose: &Pose) -> Bounds {
        let mut bounds = Bounds::EMPTY;
        for (i, instance) in self.instances.iter().enumerate() {
            let world = instance
                .placement
                .and_then(|p| pose.worlds.get(p))
                .copied()
                .unwrap_or(instance.world_from_local);
            let Some(deformed) = self.deform_instance(i, world, pose) else {
                continue;
            };
            for p in deformed.primitives.iter().flat_map(|p| &p.positions) {
                let w = world.transform_point3(Vec3::from(*p));
                if w.is_finite() {
                    bounds.add(w);
                }
            }
        }
        bounds
    }

    /// Instance `index` deformed at `pose`, in the frame of `world_from_local` (its
    /// world transform at that pose); `None` if nothing deforms it.
    fn deform_instance(
        &self,
        index: usize,
        world_from_local: Mat4,
        pose: &Pose,
    ) -> Option<DeformedInstance> {
        let instance = &self.instances[index];
        let mesh = self.meshes.get(instance.mesh)?;
        let skin = instance.skin.and_then(|s| self.skins.get(s));
        if skin.is_none() && !has_targets(mesh) {
            return None;
        }
        let weights = pose
            .weights
            .get(instance.node)
            .and_then(Option::as_ref)
            .unwrap_or(&mesh.weights);
        // Per joint: world(joint) * inverse bind, taken into the instance's frame.
        let local_from_world = if world_from_local.determinant() == 0.0 {
            Mat4::IDENTITY
        } else {
            world_from_local.inverse()
        };
        let joints: Option<Vec<Mat4>> = skin.map(|skin| {
            skin.joints
                .iter()
                .zip(&skin.inverse_bind_matrices)
                .map(|(&p, ibm)| {
                    let world = pose.worlds.get(p).copied().unwrap_or(Mat4::IDENTITY);
                    local_from_world * world * *ibm
                })
                .collect()
        });
        let primitives = mesh
            .primitives
            .iter()
            .map(|p| deform_primitive(p, weights, joints.as_deref()))
            .collect();
        Some(DeformedInstance {
            instance: index,
            primitives,
        })
    }

    /// The scene with its deformation at `pose` baked in: each deformed instance draws
    /// a mesh of its deformed vertices (its own mesh, replaced, where no other instance
    /// draws it; a copy otherwise), with no skin or morph targets left. For formats
    /// that cannot carry skins (OBJ, and phong's glTF export for now).
    #[must_use]
    pub fn with_deformation_baked(&self, pose: &Pose) -> Scene {
        let mut out = self.clone();
        for d in self.deformed(pose) {
            let source = self.instances[d.instance].mesh;
            let shared = self.instances.iter().filter(|i| i.mesh == source).count() > 1;
            let mut mesh = self.meshes[source].clone();
            mesh.weights.clear();
            for (p, dp) in mesh.primitives.iter_mut().zip(d.primitives) {
                p.positions = dp.positions;
                p.normals = dp.normals;
                p.tangents = dp.tangents;
                p.morph_targets.clear();
                p.skin_weights = None;
            }
            let target = if shared {
                out.meshes.push(mesh);
                out.meshes.len() - 1
            } else {
                out.meshes[source] = mesh;
                source
            };
            out.instances[d.instance].mesh = target;
            out.instances[d.instance].skin = None;
        }
        out.skins.clear();
        out
    }
}

/// Whether a mesh has morph targets.
fn has_targets(mesh: &crate::Mesh) -> bool {
    mesh.primitives.iter().any(|p| !p.morph_targets.is_empty())
}

/// One primitive morphed by `weights` (missing weights are 0) and skinned by `joints`
/// (`None`: not skinned).
fn deform_primitive(p: &Primitive, weights: &[f32], joints: Option<&[Mat4]>) -> DeformedPrimitive {
    let mut positions = p.positions.clone();
    let mut normals = p.normals.clone();
    let mut tangents = p.tangents.clone();
    for (target, &w) in p.morph_targets.iter().zip(weights) {
        if w == 0.0 {
            continue;
        }
        add_scaled(&mut positions, &target.positions, w);
        add_scaled(&mut normals, &target.normals, w);
        if let Some(tangents) = &mut tangents {
            for (t, d) in tangents.iter_mut().zip(&target.tangents) {
                for c in 0..3 {
                    t[c] += w * d[c];
                }
            }
        }
    }
    if let (Some(joints), Some(skin)) = (joints, &p.skin_weights) {
        let n = skin.influences.max(1);
        let bindings = skin
            .joints
            .chunks_exact(n)
            .zip(skin.weights.chunks_exact(n));
        for (v, (position, (ids, weights))) in positions.iter_mut().zip(bindings).enumerate() {
            let mut m = Mat4::ZERO;
            for (&joint, &weight) in ids.iter().zip(weights) {
                if weight != 0.0
                    && let Some(j) = joints.get(usize::from(joint))
                {
                    m += *j * weight;
                }
            }
            if m == Mat4::ZERO {
                continue;
            }
            *position = m.transform_point3(Vec3::from(*position)).to_array();
            let linear = Mat3::from_mat4(m);
            if let Some(n) = normals.get_mut(v) {
                let inverse_transpose = if linear.determinant() == 0.0 {
                    linear
                } else {
                    linear.inverse().transpose()
                };
                *n = (inverse_transpose * Vec3::from(*n)).to_array();
            }
            if let Some(t) = tangents.as_mut().and_then(|t| t.get_mut(v)) {
                let xyz = linear * Vec3::new(t[0], t[1], t[2]);
                *t = xyz.extend(t[3]).to_array();
            }
        }
    }
    if p.generated_normals {
        // Flat normals (each triangle its own vertices): made again from the deformed
        // triangles.
        for tri in p.indices.chunks_exact(3) {
            let corner =
                |i: u32| Vec3::from(positions.get(i as usize).copied().unwrap_or_default());
            let [a, b, c] = [tri[0], tri[1], tri[2]].map(corner);
            let normal = (b - a).cross(c - a).normalize_or_zero().to_array();
            for &i in tri {
                if let Some(n) = normals.get_mut(i as usize) {
                    *n = normal;
                }
            }
        }
    }
    for n in &mut normals {
        *n = Vec3::from(*n).normalize_or(Vec3::Z).to_array();
    }
    if let Some(tangents) = &mut tangents {
        for t in tangents.iter_mut() {
            let xyz = Vec3::new(t[0], t[1], t[2]).normalize_or(Vec3::X);
            *t = Vec4::from((xyz, t[3])).to_array();
        }
    }
    DeformedPrimitive {
        positions,
        normals,
        tangents,
    }
}

/// `values[i] += scale * deltas[i]` where both exist.
fn add_scaled(values: &mut [[f32; 3]], deltas: &[[f32; 3]], scale: f32) {
    for (v, d) in values.iter_mut().zip(deltas) {
        for c in 0..3 {
            v[c] += scale * d[c];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::pose::{Hierarchy, LocalTransform, Placement};
    use crate::{Instance, Mesh};
    use glam::{Mat3, Quat};

    /// One triangle at x = 1..2 on a node at rest; joint 0 at the origin, joint 1 a
    /// node moved up by 1; vertex 0 bound to joint 0, vertex 1 to joint 1, vertex 2
    /// half to each; one morph target moving every vertex +z by 1, weight 0.5.
    fn skinned() -> Scene {
        let mut scene = Scene::empty();
        let trs = |t: Vec3| LocalTransform::Trs {
            translation: t,
            rotation: Quat::IDENTITY,
            scale: Vec3::ONE,
        };
        scene.hierarchy = Some(Hierarchy {
            placements: vec![
                Placement {
                    node: 0,
                    parent: None,
                    rest: trs(Vec3::ZERO),
                },
                Placement {
                    node: 1,
                    parent: None,
                    rest: trs(Vec3::ZERO),
                },
                Placement {
                    node: 2,
                    parent: None,
                    rest: trs(Vec3::Y),
                },
            ],
        });
        scene.meshes.push(Mesh {
            name: None,
            primitives: vec![Primitive {
                positions: vec![[1.0, 0.0, 0.0], [2.0, 0.0, 0.0], [1.0, 1.0, 0.0]],
                normals: vec![[0.0, 0.0, 1.0]; 3],
                indices: vec![0, 1, 2],
                morph_targets: vec![MorphTarget {
                    positions: vec![[0.0, 0.0, 1.0]; 3],
                    ..MorphTarget::default()
                }],
                skin_weights: Some(SkinWeights {
                    influences: 4,
                    joints: vec![0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0],
                    weights: vec![1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.5, 0.5, 0.0, 0.0],
                }),
                ..Primitive::default()
            }],
            weights: vec![0.5],
        });
        scene.skins.push(Skin {
            name: None,
            joints: vec![1, 2],
            inverse_bind_matrices: vec![Mat4::IDENTITY; 2],
        });
        scene.instances.push(Instance {
            node: 0,
            name: None,
            mesh: 0,
            world_from_local: Mat4::from_translation(Vec3::new(5.0, 0.0, 0.0)),
            normal_matrix: Mat3::IDENTITY,
            flips_winding: false,
            placement: Some(0),
            skin: Some(0),
        });
        scene
    }

    #[test]
    fn morphing_then_skinning_places_each_vertex_by_its_joints() {
        let scene = skinned();
        let rest = scene.rest_pose().expect("a hierarchy");
        let deformed = scene.deformed(&rest);
        assert_eq!(deformed.len(), 1);
        let world = scene.instances[0].world_from_local;
        let drawn: Vec<Vec3> = deformed[0].primitives[0]
            .positions
            .iter()
            .map(|p| world.transform_point3(Vec3::from(*p)))
            .collect();
        // Morphed +0.5 z, then: vertex 0 by joint 0 (identity), vertex 1 by joint 1 (+1
        // y), vertex 2 half of each (+0.5 y). The node's own translation (x + 5) does
        // not move a skinned mesh.
        let want = [
            Vec3::new(1.0, 0.0, 0.5),
            Vec3::new(2.0, 1.0, 0.5),
            Vec3::new(1.0, 1.5, 0.5),
        ];
        for (got, want) in drawn.iter().zip(want) {
            assert!(got.abs_diff_eq(want, 1e-6), "{got} against {want}");
        }
        assert!(scene.deforms());
        let bounds = scene.deformed_bounds(&rest);
        assert!(bounds.max.abs_diff_eq(Vec3::new(2.0, 1.5, 0.5), 1e-6));
    }

    #[test]
    fn baking_leaves_a_plain_mesh_that_draws_the_same() {
        let scene = skinned();
        let rest = scene.rest_pose().expect("a hierarchy");
        let want = scene.deformed(&rest)[0].primitives[0].positions.clone();
        let baked = scene.with_deformation_baked(&rest);
        assert!(!baked.deforms());
        assert_eq!(
            baked.meshes.len(),
            1,
            "the only instance's mesh is replaced"
        );
        assert_eq!(baked.meshes[0].primitives[0].positions, want);
        assert!(baked.skins.is_empty() && baked.instances[0].skin.is_none());
    }

    #[test]
    fn unbound_vertices_stay_and_flat_normals_follow_the_deformation() {
        let mut scene = skinned();
        let p = &mut scene.meshes[0].primitives[0];
        p.generated_normals = true;
        // Vertex 2 has no weight: it is left where the morph put it.
        let skin = p.skin_weights.as_mut().expect("skin");
        skin.weights[8..10].copy_from_slice(&[0.0, 0.0]);
        let rest = scene.rest_pose().expect("a hierarchy");
        let d = &scene.deformed(&rest)[0].primitives[0];
        let world = scene.instances[0].world_from_local;
        let v2 = world.transform_point3(Vec3::from(d.positions[2]));
        assert!(v2.abs_diff_eq(Vec3::new(6.0, 1.0, 0.5), 1e-6), "{v2}");
        // The triangle turned: its generated normal is its new one, not +z.
        let [a, b, c] = [0, 1, 2].map(|i| Vec3::from(d.positions[i]));
        let want = (b - a).cross(c - a).normalize();
        assert!(Vec3::from(d.normals[0]).abs_diff_eq(want, 1e-6));
        assert!(want.z < 0.99);
    }
}
