//! `Scene::validate`: a scene JSON that breaks a rule gets one error naming the field
//! (the hostile cases of robustness issue II), and a legal one passes.

use glam::{Mat3, Mat4, Vec4};
use phong_core::{Light, Material, Materials};
use phong_scene::{
    AlphaMode, ColorSpace, Image, Instance, MaterialSource, MaterialTextures, Mesh, Primitive,
    Projection, Scene, SceneLimits, SceneMaterial, TextureRef, Wrap,
};

/// One textured triangle, drawn once, lit by the default rig, with a camera.
fn legal() -> Scene {
    let mut scene = Scene::empty();
    scene.meshes.push(Mesh {
        name: None,
        primitives: vec![Primitive {
            positions: vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]],
            normals: vec![[0.0, 0.0, 1.0]; 3],
            tex_coords: vec![vec![[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]]],
            colors: None,
            indices: vec![0, 1, 2],
            material: Some(0),
            generated_normals: false,
            tangents: None,
            morph_targets: Vec::new(),
            skin_weights: None,
        }],
        weights: Vec::new(),
    });
    scene.instances.push(Instance {
        node: 0,
        name: None,
        mesh: 0,
        world_from_local: Mat4::IDENTITY,
        normal_matrix: Mat3::IDENTITY,
        flips_winding: false,
        placement: None,
        skin: None,
    });
    scene.images.push(Image {
        name: None,
        width: 1,
        height: 1,
        rgba8: vec![255; 4],
    });
    scene.materials.push(SceneMaterial {
        name: None,
        source: MaterialSource::MetallicRoughness {
            base_color: [1.0; 4],
            metallic: 0.0,
            roughness: 0.5,
            emissive: [0.0; 3],
            emissive_strength: 1.0,
        },
        phong: Materials::both(Material::GL_DEFAULT),
        lit: true,
        alpha: AlphaMode::Opaque,
        double_sided: false,
        textures: MaterialTextures {
            base_color: Some(TextureRef {
                image: 0,
                tex_coord: 0,
                color_space: ColorSpace::Srgb,
                wrap: [Wrap::Repeat; 2],
                linear_filter: true,
                transform: None,
            }),
            ..MaterialTextures::default()
        },
        shininess_unclamped: None,
        mapping_error: None,
        metallic_roughness_mean: None,
    });
    scene.cameras.push(phong_scene::Camera {
        name: None,
        projection: Projection::Perspective {
            yfov: 0.8,
            aspect_ratio: None,
            znear: 0.1,
            zfar: Some(100.0),
        },
        world_from_camera: Mat4::IDENTITY,
        placed: true,
        placement: None,
    });
    scene.add_default_lights();
    scene.bounds.add(glam::Vec3::ZERO);
    scene.bounds.add(glam::Vec3::ONE);
    scene
}

/// The error of `scene`, which must be refused.
fn refused(scene: &Scene) -> String {
    scene
        .validate(&SceneLimits::DEFAULT)
        .expect_err("refused")
        .to_string()
}

/// Asserts `scene` is refused with an error that starts with `path` and says `words`.
fn assert_refused(scene: &Scene, path: &str, words: &str) {
    let message = refused(scene);
    assert!(
        message.starts_with(&format!("{path}: ")) && message.contains(words),
        "expected '{path}: ...{words}...', got '{message}'"
    );
}

#[test]
fn a_legal_scene_passes_and_survives_its_json() {
    let scene = legal();
    scene.validate(&SceneLimits::DEFAULT).expect("legal");
    let back = Scene::from_json(&scene.to_json().expect("json")).expect("reads back");
    back.validate(&SceneLimits::DEFAULT)
        .expect("legal after JSON");
}

/// A scene with nothing drawn (empty bounds, whose infinities JSON cannot hold) is
/// written without its bounds and reads back with them empty: the scene_json fuzzer's
/// first find.
#[test]
fn an_empty_scene_survives_its_json() {
    let mut scene = Scene::empty();
    scene.add_default_lights();
    let text = scene.to_json().expect("json");
    assert!(!text.contains("bounds"), "{text}");
    let back = Scene::from_json(&text).expect("reads back");
    assert!(back.bounds.is_empty());
    back.validate(&SceneLimits::DEFAULT).expect("legal");
}

#[test]
fn dangling_indices_name_the_field() {
    let mut scene = legal();
    scene.meshes[0].primitives[0].indices[2] = 100_000_000;
    assert_refused(
        &scene,
        "meshes[0].primitives[0].indices[2]",
        "vertex 100000000 does not exist (the primitive has 3 positions)",
    );

    let mut scene = legal();
    scene.meshes[0].primitives[0].material = Some(7);
    assert_refused(
        &scene,
        "meshes[0].primitives[0].material",
        "7 does not exist",
    );

    let mut scene = legal();
    scene.instances[0].mesh = 3;
    assert_refused(&scene, "instances[0].mesh", "the scene has 1 meshes");

    let mut scene = legal();
    if let Some(t) = scene.materials[0].textures.base_color.as_mut() {
        t.image = 5;
    }
    assert_refused(
        &scene,
        "materials[0].textures.base_color.image",
        "5 does not exist (the scene has 1 images)",
    );

    let mut scene = legal();
    scene.meshes[0].primitives[0].indices.pop();
    assert_refused(
        &scene,
        "meshes[0].primitives[0].indices",
        "not a whole number of triangles",
    );
}

#[test]
fn short_attribute_arrays_are_refused() {
    let mut scene = legal();
    scene.meshes[0].primitives[0].normals.pop();
    assert_refused(
        &scene,
        "meshes[0].primitives[0].normals",
        "holds 2 elements but the primitive has 3 positions",
    );
    let mut scene = legal();
    scene.meshes[0].primitives[0].tex_coords[0].push([0.0, 0.0]);
    assert_refused(&scene, "meshes[0].primitives[0].tex_coords[0]", "holds 4");
    let mut scene = legal();
    scene.images[0].rgba8.pop();
    assert_refused(&scene, "images[0].rgba8", "holds 3 bytes");
}

#[test]
fn out_of_range_and_non_finite_parameters_are_refused() {
    for shininess in [1e9, -5.0] {
        let mut scene = legal();
        scene.materials[0].phong.front.shininess = shininess;
        assert_refused(
            &scene,
            "materials[0].phong.front.shininess",
            "is outside [0, 128]",
        );
    }
    let mut scene = legal();
    scene.meshes[0].primitives[0].positions[1] = [f32::INFINITY; 3];
    assert_refused(
        &scene,
        "meshes[0].primitives[0].positions[1][0]",
        "inf is not a finite number",
    );
    let mut scene = legal();
    scene.instances[0].world_from_local.w_axis.x = f32::NAN;
    assert_refused(&scene, "instances[0].world_from_local[12]", "not a finite");
    let mut scene = legal();
    scene.lights[0].gl.diffuse = Vec4::new(f32::INFINITY, 0.0, 0.0, 1.0);
    assert_refused(&scene, "lights[0].gl.diffuse[0]", "not a finite number");
    let mut scene = legal();
    scene.lights[0].gl.spot_cutoff = 120.0;
    assert_refused(&scene, "lights[0].gl.spot_cutoff", "is outside");
    let mut scene = legal();
    scene.shadow_plane = glam::DVec4::ZERO;
    assert_refused(&scene, "shadow_plane", "zero normal");
    let mut scene = legal();
    scene.exposure = 0.0;
    assert_refused(&scene, "exposure", "is not within");
}

#[test]
fn cameras_that_cannot_project_are_refused() {
    let perspective = |yfov, znear| Projection::Perspective {
        yfov,
        aspect_ratio: None,
        znear,
        zfar: None,
    };
    for (projection, field) in [
        (perspective(-0.5, 0.1), "yfov"),
        (perspective(4.0, 0.1), "yfov"),
        (perspective(0.8, -1.0), "znear"),
        (perspective(0.8, 0.0), "znear"),
    ] {
        let mut scene = legal();
        scene.cameras[0].projection = projection;
        let message = refused(&scene);
        assert!(
            message.starts_with(&format!("cameras[0].projection.{field}: ")),
            "{message}"
        );
    }
    let mut scene = legal();
    scene.cameras[0].projection = Projection::Orthographic {
        xmag: 1.0,
        ymag: 1.0,
        znear: 2.0,
        zfar: 1.0,
    };
    assert_refused(&scene, "cameras[0].projection.zfar", "past znear");
}

#[test]
fn counts_over_the_limits_are_refused() {
    let limits = SceneLimits {
        max_lights: 1,
        ..SceneLimits::DEFAULT
    };
    let message = legal()
        .validate(&limits)
        .expect_err("two lights")
        .to_string();
    assert_eq!(message, "lights: 2 is over the limit of 1");

    let mut scene = legal();
    let instance = scene.instances[0].clone();
    scene.instances = vec![instance; 5];
    let limits = SceneLimits {
        max_drawn_triangles: 4,
        ..SceneLimits::DEFAULT
    };
    let message = scene
        .validate(&limits)
        .expect_err("5 triangles")
        .to_string();
    assert!(
        message.starts_with("instances[4]: ") && message.contains("over the limit of 4"),
        "{message}"
    );
    let limits = SceneLimits {
        max_instances: 4,
        ..SceneLimits::DEFAULT
    };
    let message = scene
        .validate(&limits)
        .expect_err("5 instances")
        .to_string();
    assert_eq!(message, "instances: 5 is over the limit of 4");

    // A draw per primitive of each instance's mesh; primitives over all meshes.
    let primitive = scene.meshes[0].primitives[0].clone();
    scene.meshes[0].primitives = vec![primitive; 3];
    let limits = SceneLimits {
        max_draws: 14,
        ..SceneLimits::DEFAULT
    };
    let message = scene.validate(&limits).expect_err("15 draws").to_string();
    assert_eq!(
        message,
        "instances[4]: the instances so far make 15 draws (a draw per primitive), over the \
         limit of 14"
    );
    let limits = SceneLimits {
        max_primitives: 2,
        ..SceneLimits::DEFAULT
    };
    let message = scene
        .validate(&limits)
        .expect_err("3 primitives")
        .to_string();
    assert_eq!(message, "meshes[*].primitives: 3 is over the limit of 2");
}

/// A primitive without vertices is refused (the importer skips such glTF primitives),
/// so that nothing phong writes has an empty buffer.
#[test]
fn a_primitive_without_vertices_is_refused() {
    let mut scene = legal();
    let primitive = &mut scene.meshes[0].primitives[0];
    primitive.positions.clear();
    primitive.normals.clear();
    primitive.tex_coords.clear();
    primitive.indices.clear();
    let message = scene
        .validate(&SceneLimits::DEFAULT)
        .expect_err("empty")
        .to_string();
    assert_eq!(
        message,
        "meshes[0].primitives[0].positions: is empty: a primitive has at least one vertex"
    );
}

#[test]
fn a_light_added_with_its_defaults_is_legal() {
    let mut scene = legal();
    scene
        .lights
        .push(phong_scene::SceneLight::added(None, Light::gl_default(1)));
    scene.validate(&SceneLimits::DEFAULT).expect("legal");
}
