//! Tangents for normal textures, generated with MikkTSpace (the glTF convention: "When
//! tangents are not specified, client implementations SHOULD calculate tangents using
//! default MikkTSpace algorithms") by the `bevy_mikktspace` crate.

use phong_scene::{Primitive, Scene};

/// A primitive's triangles as MikkTSpace reads them, and the tangents it writes, per
/// vertex (a vertex shared by triangles takes the last one written, as Bevy does).
struct Triangles<'a> {
    primitive: &'a Primitive,
    tex_coords: &'a [[f32; 2]],
    tangents: Vec<[f32; 4]>,
}

impl Triangles<'_> {
    fn vertex(&self, face: usize, vert: usize) -> usize {
        self.primitive.indices[face * 3 + vert] as usize
    }
}

impl bevy_mikktspace::Geometry for Triangles<'_> {
    fn num_faces(&self) -> usize {
        self.primitive.indices.len() / 3
    }

    fn num_vertices_of_face(&self, _face: usize) -> usize {
        3
    }

    fn position(&self, face: usize, vert: usize) -> [f32; 3] {
        self.primitive.positions[self.vertex(face, vert)]
    }

    fn normal(&self, face: usize, vert: usize) -> [f32; 3] {
        self.primitive.normals[self.vertex(face, vert)]
    }

    /// glTF's v runs down the image, MikkTSpace's (OpenGL's) up: flipped, so that the
    /// bitangent points up the image, as glTF's normal textures (+Y up) and exporters'
    /// own tangents have it (the test against FlightHelmet's checks the sign).
    fn tex_coord(&self, face: usize, vert: usize) -> [f32; 2] {
        let [u, v] = self.tex_coords[self.vertex(face, vert)];
        [u, 1.0 - v]
    }

    fn set_tangent(
        &mut self,
        tangent_space: Option<bevy_mikktspace::TangentSpace>,
        face: usize,
        vert: usize,
    ) {
        let vertex = self.vertex(face, vert);
        if let Some(space) = tangent_space {
            self.tangents[vertex] = space.tangent_encoded();
        }
    }
}

/// Tangents of `primitive` from its positions, normals and texture coordinates `set`;
/// `None` when it lacks them (every index is in range: the importer checked).
fn generate(primitive: &Primitive, set: usize) -> Option<Vec<[f32; 4]>> {
    let tex_coords = primitive.tex_coords.get(set)?;
    let n = primitive.positions.len();
    if primitive.normals.len() != n || tex_coords.len() != n {
        return None;
    }
    let mut triangles = Triangles {
        primitive,
        tex_coords,
        // A vertex MikkTSpace leaves alone (degenerate) keeps +x.
        tangents: vec![[1.0, 0.0, 0.0, 1.0]; n],
    };
    bevy_mikktspace::generate_tangents(&mut triangles).ok()?;
    Some(triangles.tangents)
}

/// Gives every primitive whose material has a normal texture tangents, where the file
/// gave none; warns, naming the primitive, where that cannot be done (no texture
/// coordinates of the texture's set), which leaves the primitive lit with its normals.
pub(crate) fn add_missing(scene: &mut Scene, warnings: &mut Vec<String>) {
    let materials = &scene.materials;
    for (mi, mesh) in scene.meshes.iter_mut().enumerate() {
        for (pi, primitive) in mesh.primitives.iter_mut().enumerate() {
            let Some(normal) = primitive
                .material
                .and_then(|m| materials.get(m))
                .and_then(|m| m.textures.normal)
            else {
                continue;
            };
            if primitive.tangents.is_some() {
                continue;
            }
            primitive.tangents = generate(primitive, normal.tex_coord as usize);
            if primitive.tangents.is_none() {
                warnings.push(format!(
                    "mesh {mi} primitive {pi}: no tangents can be made (no TEXCOORD_{} for its normal texture); lit without the normal texture",
                    normal.tex_coord
                ));
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// FlightHelmet carries its own tangents (Blender's MikkTSpace): tangents generated
    /// here from its positions, normals and texture coordinates agree with them, the
    /// bitangent's sign included, so files without tangents get the same frame.
    #[test]
    fn generated_tangents_agree_with_an_exporters() {
        let Some(shared) = phong_test_support::shared_dir("the tangent comparison") else {
            return;
        };
        let file = shared.join("gltf/real/FlightHelmet/FlightHelmet.gltf");
        let import = crate::import_file(&file, &crate::ImportOptions::default()).expect("imports");
        let (mut vertices, mut same_sign, mut aligned) = (0usize, 0usize, 0usize);
        for primitive in import.scene.meshes.iter().flat_map(|m| &m.primitives) {
            let Some(theirs) = &primitive.tangents else {
                continue;
            };
            let ours = generate(primitive, 0).expect("generated");
            for (a, b) in ours.iter().zip(theirs) {
                vertices += 1;
                same_sign += usize::from((a[3] < 0.0) == (b[3] < 0.0));
                let dot = glam::Vec3::from_slice(a).dot(glam::Vec3::from_slice(b));
                aligned += usize::from(dot > 0.9);
            }
        }
        assert!(vertices > 10_000, "{vertices} vertices with tangents");
        let share = |n: usize| n as f64 / vertices as f64;
        eprintln!(
            "{vertices} vertices: same sign {:.4}, within 26 degrees {:.4}",
            share(same_sign),
            share(aligned)
        );
        assert!(share(same_sign) > 0.99, "{}", share(same_sign));
        assert!(share(aligned) > 0.95, "{}", share(aligned));
    }

    /// A quad whose u runs along +x and v down -y (glTF's texture coordinates, image
    /// rows downwards) gets tangent +x and bitangent +y; primitives of a material with a normal texture
    /// and no TEXCOORD of its set are named in a warning and left without tangents.
    #[test]
    fn a_flat_quad_gets_its_u_direction_and_missing_uvs_are_said() {
        let quad = Primitive {
            positions: vec![
                [-1.0, -1.0, 0.0],
                [1.0, -1.0, 0.0],
                [1.0, 1.0, 0.0],
                [-1.0, 1.0, 0.0],
            ],
            normals: vec![[0.0, 0.0, 1.0]; 4],
            tex_coords: vec![vec![[0.0, 1.0], [1.0, 1.0], [1.0, 0.0], [0.0, 0.0]]],
            indices: vec![0, 1, 2, 0, 2, 3],
            material: Some(0),
            ..Primitive::default()
        };
        let tangents = generate(&quad, 0).expect("generated");
        // Tangent +x, bitangent cross(+z, +x) * w = +y: up the image, as v decreases.
        for t in &tangents {
            assert!(
                (glam::Vec3::from_slice(t) - glam::Vec3::X).length() < 1e-5,
                "{t:?}"
            );
            assert_eq!(t[3], 1.0, "{t:?}");
        }
        assert_eq!(generate(&quad, 1), None);
        let mut scene = Scene::default();
        let mut material = phong_scene::SceneMaterial {
            name: None,
            source: phong_scene::MaterialSource::Unlit {
                base_color: [1.0; 4],
            },
            phong: phong_core::Materials::both(phong_core::Material::GL_DEFAULT),
            lit: true,
            alpha: phong_scene::AlphaMode::Opaque,
            double_sided: false,
            textures: phong_scene::MaterialTextures::default(),
            shininess_unclamped: None,
            mapping_error: None,
            metallic_roughness_mean: None,
        };
        material.textures.normal = Some(phong_scene::TextureRef {
            image: 0,
            tex_coord: 1,
            color_space: phong_scene::ColorSpace::Linear,
            wrap: [phong_scene::Wrap::Repeat; 2],
            linear_filter: true,
            transform: None,
        });
        scene.materials.push(material);
        scene.meshes.push(phong_scene::Mesh {
            name: None,
            primitives: vec![quad],
            weights: Vec::new(),
        });
        let mut warnings = Vec::new();
        add_missing(&mut scene, &mut warnings);
        assert_eq!(scene.meshes[0].primitives[0].tangents, None);
        assert_eq!(warnings.len(), 1, "{warnings:?}");
        assert!(warnings[0].contains("mesh 0 primitive 0") && warnings[0].contains("TEXCOORD_1"));
    }
}
