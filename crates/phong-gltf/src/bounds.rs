//! The world bounds of what a scene draws: the vertices its indices use, under every
//! instance's transform.

use glam::{Affine3A, Mat3A, Mat4, Vec3A};
use phong_scene::{Bounds, Mesh, Scene};

use crate::mesh::UsedVertices;

/// The world bounds of the vertices `mesh` draws (`used`, per primitive) under every
/// one of the instance transforms `placements`; `None` when they draw nothing.
///
/// Instances that differ only in translation (an engine's bolts and valves) share one
/// box of the vertices under their common linear part, the translation added after: the
/// box that transforming every vertex gives, bit for bit, since the translation is the
/// transform's last addition and rounding is monotonic.
pub(crate) fn instances_bounds(
    mesh: &Mesh,
    used: &[UsedVertices],
    placements: &[Mat4],
) -> Option<Bounds> {
    let (mut lo, mut hi) = (Vec3A::INFINITY, Vec3A::NEG_INFINITY);
    let mut linear_boxes: Vec<(Mat3A, (Vec3A, Vec3A))> = Vec::new();
    for world_from_local in placements {
        let world = Affine3A::from_mat4(*world_from_local);
        let same = |m: &Mat3A| {
            m.to_cols_array().map(f32::to_bits) == world.matrix3.to_cols_array().map(f32::to_bits)
        };
        let (l, h) = match linear_boxes.iter().find(|(m, _)| same(m)) {
            Some(&(_, found)) => found,
            None => {
                let made = linear_box(mesh, used, &world.matrix3);
                linear_boxes.push((world.matrix3, made));
                made
            }
        };
        lo = lo.min(l + world.translation);
        hi = hi.max(h + world.translation);
    }
    lo.cmple(hi).all().then(|| Bounds {
        min: lo.into(),
        max: hi.into(),
    })
}

/// The world bounds of what the instances that nothing deforms draw (skinned and morphed
/// ones are bounded by their deformed vertices instead; [`Scene::deformed_bounds`]).
pub(crate) fn undeformed_bounds(scene: &Scene) -> Bounds {
    let mut bounds = Bounds::EMPTY;
    for (m, mesh) in scene.meshes.iter().enumerate() {
        let placements: Vec<Mat4> = scene
            .instances
            .iter()
            .filter(|i| i.mesh == m && !scene.is_deformed(i))
            .map(|i| i.world_from_local)
            .collect();
        if placements.is_empty() {
            continue;
        }
        let used: Vec<UsedVertices> = mesh.primitives.iter().map(UsedVertices::of).collect();
        if let Some(b) = instances_bounds(mesh, &used, &placements) {
            bounds.add(b.min);
            bounds.add(b.max);
        }
    }
    bounds
}

/// The box of the vertices `mesh` draws (`used`, per primitive) under the linear map `m`.
fn linear_box(mesh: &Mesh, used: &[UsedVertices], m: &Mat3A) -> (Vec3A, Vec3A) {
    let (mut lo, mut hi) = (Vec3A::INFINITY, Vec3A::NEG_INFINITY);
    for (primitive, used) in mesh.primitives.iter().zip(used) {
        let drawn = primitive
            .positions
            .iter()
            .enumerate()
            .filter(|(i, _)| match used {
                UsedVertices::All => true,
                UsedVertices::Some(marks) => marks[*i] != 0,
            });
        for (_, p) in drawn {
            let w = *m * Vec3A::from_array(*p);
            lo = lo.min(w);
            hi = hi.max(w);
        }
    }
    (lo, hi)
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::{Mat3, Quat, Vec3};
    use phong_scene::{Instance, Primitive};

    /// Two instances: the bounds are those of the used vertices (an unused far vertex
    /// left out), transformed exactly.
    #[test]
    fn world_bounds_count_used_vertices_of_every_instance() {
        let all_used = Primitive {
            positions: vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 2.0, 0.0]],
            indices: vec![0, 1, 2],
            ..Primitive::default()
        };
        let one_unused = Primitive {
            positions: vec![
                [0.0, 0.0, 0.0],
                [100.0, 100.0, 100.0],
                [0.0, 0.0, 3.0],
                [1.0, 0.0, 0.0],
            ],
            indices: vec![0, 2, 3],
            ..Primitive::default()
        };
        let mesh = Mesh {
            name: None,
            primitives: vec![all_used, one_unused],
            weights: Vec::new(),
        };
        let instance = |world_from_local| Instance {
            node: 0,
            name: None,
            mesh: 0,
            world_from_local,
            normal_matrix: Mat3::IDENTITY,
            flips_winding: false,
            placement: None,
            skin: None,
        };
        // A quarter turn about z (x -> y, y -> -x), then 10 along x.
        let instances = [
            instance(Mat4::IDENTITY),
            instance(Mat4::from_rotation_translation(
                Quat::from_rotation_z(std::f32::consts::FRAC_PI_2),
                Vec3::new(10.0, 0.0, 0.0),
            )),
        ];
        let used: Vec<UsedVertices> = mesh.primitives.iter().map(UsedVertices::of).collect();
        assert!(matches!(used[1], UsedVertices::Some(_)));
        let placements: Vec<Mat4> = instances.iter().map(|i| i.world_from_local).collect();
        let bounds = instances_bounds(&mesh, &used, &placements).expect("draws vertices");
        // Identity: x 0..1, y 0..2, z 0..3. Turned: x 10-2..10, y 0..1, z 0..3.
        assert!(bounds.min.abs_diff_eq(Vec3::ZERO, 1e-5), "{bounds:?}");
        assert!(
            bounds.max.abs_diff_eq(Vec3::new(10.0, 2.0, 3.0), 1e-5),
            "{bounds:?}"
        );
        assert_eq!(instances_bounds(&mesh, &used, &[]), None);
    }

    /// Instances that share a rotation (and one that does not) get, through the shared
    /// box, the bounds that transforming every used vertex of every instance gives, bit
    /// for bit.
    #[test]
    fn shared_linear_boxes_give_the_per_vertex_bounds() {
        // Points spread over many magnitudes and signs (deterministic).
        let mut state = 0x9e37_79b9_u32;
        let mut next = move || {
            state ^= state << 13;
            state ^= state >> 17;
            state ^= state << 5;
            (state as f32 / u32::MAX as f32 - 0.5) * 10f32.powi((state % 7) as i32 - 3)
        };
        let positions: Vec<[f32; 3]> = (0..37).map(|_| [next(), next(), next()]).collect();
        let mesh = Mesh {
            name: None,
            primitives: vec![Primitive {
                positions,
                indices: (0..36).collect(),
                ..Primitive::default()
            }],
            weights: Vec::new(),
        };
        let turn = Quat::from_euler(glam::EulerRot::XYZ, 0.7, 0.2, -1.3);
        let placements = [
            Mat4::from_rotation_translation(turn, Vec3::new(1e4, -3.5, 0.1)),
            Mat4::from_rotation_translation(Quat::IDENTITY, Vec3::new(-2.0, 0.0, 7.25)),
            Mat4::from_rotation_translation(turn, Vec3::new(-6e3, 1e-3, -0.0)),
        ];
        let used: Vec<UsedVertices> = mesh.primitives.iter().map(UsedVertices::of).collect();
        let bounds = instances_bounds(&mesh, &used, &placements).expect("draws vertices");
        let (mut lo, mut hi) = (Vec3A::INFINITY, Vec3A::NEG_INFINITY);
        for placement in &placements {
            let world = Affine3A::from_mat4(*placement);
            for &i in &mesh.primitives[0].indices {
                let w = world
                    .transform_point3a(Vec3A::from_array(mesh.primitives[0].positions[i as usize]));
                lo = lo.min(w);
                hi = hi.max(w);
            }
        }
        assert_eq!((bounds.min, bounds.max), (lo.into(), hi.into()));
    }
}
