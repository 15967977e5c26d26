//! The bodies of phong's fuzz targets, one function per input phong reads. The
//! cargo-fuzz binaries in `fuzz_targets/` call them, and the main workspace's
//! `tests/fuzz_regressions.rs` replays every saved input (`fuzz/regressions/`) through
//! them, so a crash once found stays fixed. Each must never panic on any input, except
//! for the assertions that check what an accepted input promises.

// Callers are the fuzz binaries and the regression test; each uses a subset.
#![allow(dead_code)]

/// glTF JSON (or any bytes) through the whole importer, with no folder to read from.
pub fn gltf_json(data: &[u8]) {
    let _ = phong_gltf::import_slice(data, None, &phong_gltf::ImportOptions::default());
}

fn chunk(out: &mut Vec<u8>, kind: &[u8; 4], data: &[u8], pad: u8) {
    let padded = data.len().div_ceil(4) * 4;
    out.extend_from_slice(&(padded as u32).to_le_bytes());
    out.extend_from_slice(kind);
    out.extend_from_slice(data);
    out.resize(out.len() + padded - data.len(), pad);
}

/// GLB containers: inputs starting with the GLB magic go in as they are; anything else is
/// framed as a well-formed GLB (a JSON chunk and a BIN chunk split by the first two
/// bytes), so the fuzzer spends its time past the container checks too.
pub fn glb(data: &[u8]) {
    let options = phong_gltf::ImportOptions::default();
    if data.starts_with(b"glTF") || data.len() < 2 {
        let _ = phong_gltf::import_slice(data, None, &options);
        return;
    }
    let split = (usize::from(u16::from_le_bytes([data[0], data[1]])) + 2).min(data.len());
    let (json, bin) = (&data[2..split], &data[split..]);
    let mut glb = Vec::with_capacity(data.len() + 40);
    glb.extend_from_slice(b"glTF");
    glb.extend_from_slice(&2u32.to_le_bytes());
    glb.extend_from_slice(&0u32.to_le_bytes());
    chunk(&mut glb, b"JSON", json, b' ');
    if !bin.is_empty() {
        chunk(&mut glb, b"BIN\0", bin, 0);
    }
    let total = glb.len() as u32;
    glb[8..12].copy_from_slice(&total.to_le_bytes());
    let _ = phong_gltf::import_slice(&glb, None, &options);
}

/// The `phong eval` document, clamped and unclamped.
pub fn eval_json(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let _ = phong_eval::run(text, false);
    let _ = phong_eval::run(text, true);
}

/// The phong scene JSON, and everything that reads a scene: text that parses as a scene
/// is used as it is; any other bytes are taken apart by `arbitrary` into a
/// [`FuzzScene`], so that the fuzzer also reaches past the parser with scenes whose
/// every index, length and number it chooses. A scene that `Scene::validate` accepts
/// then goes through the renderer's CPU side (summary, views, frame plan, the vertex
/// interleaving of the upload), posing and deforming (every animation at a few times,
/// the bounds, the baked rest pose) and every converter, in memory; the scene JSON
/// written must read back and validate.
pub fn scene_json(data: &[u8]) {
    let scene = match std::str::from_utf8(data)
        .ok()
        .and_then(|text| phong_scene::Scene::from_json(text).ok())
    {
        Some(scene) => scene,
        None => match arbitrary::Unstructured::new(data).arbitrary::<FuzzScene>() {
            Ok(fuzz) => fuzz.scene(),
            Err(_) => return,
        },
    };
    if scene.validate(&phong_scene::SceneLimits::DEFAULT).is_err() {
        return;
    }
    use_scene(&scene);
}

/// What the renderer and the converters do with a valid scene, without a GPU or a disk.
fn use_scene(scene: &phong_scene::Scene) {
    use phong_render::plan::{SceneSummary, plan_frame};
    use phong_render::{CameraChoice, Orbit, RenderSettings, View};

    let summary = SceneSummary::new(scene);
    for choice in [
        CameraChoice::Orbit(Orbit::default()),
        CameraChoice::Scene(0),
    ] {
        let Ok(view) = View::new(scene, choice, 64, 48) else {
            continue;
        };
        let _ = plan_frame(scene, &summary, &view, &RenderSettings::for_scene(scene));
    }
    // A valid scene's samplers give a value of their width at any time.
    for channel in scene.animations.iter().flat_map(|a| &a.channels) {
        let sampler = &channel.sampler;
        for t in [-1.0, 0.0, 0.5, 1e9, f32::NAN, f32::INFINITY] {
            assert_eq!(sampler.sample(t).len(), sampler.components);
        }
    }
    for primitive in scene.meshes.iter().flat_map(|m| &m.primitives) {
        let vertices = phong_render::upload::interleave(primitive);
        assert_eq!(vertices.len(), primitive.positions.len());
    }
    // Posed at any time, a valid scene deforms every vertex it has and stays finite
    // where it was placed.
    if let Some(rest) = scene.rest_pose() {
        let _ = scene.animated_bounds();
        for animation in 0..scene.animations.len() {
            for t in [0.0, 0.5, 1e9] {
                let mut posed = scene.clone();
                let pose = posed.pose_at(animation, t).expect("a hierarchy");
                assert!(pose.worlds.iter().all(glam::Mat4::is_finite));
                for d in posed.deformed(&pose) {
                    let mesh = &posed.meshes[posed.instances[d.instance].mesh];
                    for (p, dp) in mesh.primitives.iter().zip(&d.primitives) {
                        assert_eq!(p.positions.len(), dp.positions.len());
                    }
                }
            }
        }
        let _ = scene.deformed_bounds(&rest);
        let baked = scene.with_deformation_baked(&rest);
        assert!(!baked.deforms());
    }
    for name in ["fuzz.obj", "fuzz.gltf", "fuzz.glb"] {
        // The OBJ is made as it is written: into memory here.
        if let Ok(files) = phong_convert::output_files(scene, std::path::Path::new(name)) {
            for file in &files {
                let _ = file.to_bytes();
            }
        }
    }
    // What phong writes it reads back: the scene JSON of a valid scene is one.
    let written = phong_convert::output_files(scene, std::path::Path::new("fuzz.json"))
        .expect("a valid scene converts to JSON");
    let bytes = written[0].to_bytes().expect("in memory");
    let text = std::str::from_utf8(&bytes).expect("UTF-8");
    let back = phong_scene::Scene::from_json(text).expect("the written JSON reads back");
    back.validate(&phong_scene::SceneLimits::DEFAULT)
        .expect("the written JSON is a valid scene");
}

/// A scene as the fuzzer builds it: small counts, every index and number its own (so
/// dangling indices, short arrays and non-finite values are all reachable).
#[derive(arbitrary::Arbitrary, Debug)]
pub struct FuzzScene {
    meshes: Vec<FuzzPrimitive>,
    instances: Vec<FuzzInstance>,
    materials: Vec<FuzzMaterial>,
    images: Vec<(u8, u8, u8)>,
    lights: Vec<FuzzLight>,
    cameras: Vec<(f32, f32, Option<f32>)>,
    shadow_plane: [f64; 4],
    exposure: f32,
    animations: Vec<FuzzSampler>,
    /// A node hierarchy: per placement, its parent (any index: later ones and dangling
    /// ones are reachable) and translation.
    placements: Option<Vec<(Option<u8>, [f32; 3])>>,
    /// Skins: joints (placement indices) and how many inverse bind matrices.
    skins: Vec<(Vec<u8>, u8)>,
}

/// One animation of one channel: keys of its own (times out of order, counts that do
/// not match, non-finite values all reachable) and the times it is sampled at.
#[derive(arbitrary::Arbitrary, Debug)]
struct FuzzSampler {
    interpolation: u8,
    times_s: Vec<f32>,
    components: u8,
    values: Vec<f32>,
    rotation: bool,
    sample_at_s: [f32; 3],
    /// The node it animates (`None`: a pointer) and which property.
    node: Option<(u8, u8)>,
    /// Which of [`POINTERS`] a pointer channel animates.
    pointer: u8,
}

/// KHR_animation_pointer targets the fuzzed channels animate: lights, materials,
/// cameras and meshes that may or may not exist.
const POINTERS: &[&str] = &[
    "/materials/0/alphaCutoff",
    "/materials/0/pbrMetallicRoughness/baseColorFactor",
    "/materials/1/extensions/KHR_materials_emissive_strength/emissiveStrength",
    "/materials/0/pbrMetallicRoughness/baseColorTexture/extensions/KHR_texture_transform/offset",
    "/extensions/KHR_lights_punctual/lights/0/color",
    "/extensions/KHR_lights_punctual/lights/0/spot/outerConeAngle",
    "/extensions/KHR_lights_punctual/lights/1/range",
    "/cameras/0/perspective/yfov",
    "/meshes/0/weights",
    "/materials/0/extensions/KHR_materials_iridescence/iridescenceFactor",
];

/// One mesh of one primitive.
#[derive(arbitrary::Arbitrary, Debug)]
struct FuzzPrimitive {
    positions: Vec<[f32; 3]>,
    /// Normals short of the positions by this many (0: as many).
    missing_normals: u8,
    indices: Vec<u16>,
    material: Option<u8>,
    uv_sets: u8,
    colors: bool,
    tangents: bool,
    /// Morph targets: how many, each displacing every vertex by this much (the
    /// count of displacements short by the second number).
    morph: Option<(u8, [f32; 3], u8)>,
    /// Skin bindings: influences a vertex, joints and weights (any lengths).
    skin: Option<(u8, Vec<u16>, Vec<f32>)>,
    weights: Vec<f32>,
}

#[derive(arbitrary::Arbitrary, Debug)]
struct FuzzInstance {
    mesh: u8,
    scale: [f32; 3],
    translation: [f32; 3],
    placement: Option<u8>,
    skin: Option<u8>,
}

#[derive(arbitrary::Arbitrary, Debug)]
struct FuzzMaterial {
    diffuse: [f32; 4],
    specular: [f32; 4],
    shininess: f32,
    texture: Option<u8>,
    two_sided: bool,
}

#[derive(arbitrary::Arbitrary, Debug)]
struct FuzzLight {
    position: [f32; 4],
    diffuse: [f32; 4],
    spot_direction: [f32; 3],
    spot_cutoff: f32,
    spot_exponent: f32,
    attenuation: [f32; 3],
    range: Option<f32>,
    enabled: bool,
}

impl FuzzScene {
    fn scene(self) -> phong_scene::Scene {
        use glam::{Mat3, Mat4, Vec3, Vec4};
        use phong_scene::{
            AlphaMode, ColorSpace, Image, Instance, MaterialSource, MaterialTextures, Mesh,
            Primitive, Projection, PunctualKind, PunctualSource, Scene, SceneLight, SceneMaterial,
            TextureRef, Wrap,
        };
        let mut scene = Scene::empty();
        for a in self.animations {
            use phong_scene::animation::{
                Animation, AnimationTarget, Channel, Interpolation, NodeProperty, Sampler,
            };
            let interpolation = match a.interpolation % 3 {
                0 => Interpolation::Step,
                1 => Interpolation::Linear,
                _ => Interpolation::CubicSpline,
            };
            let sampler = Sampler {
                interpolation,
                times_s: a.times_s,
                components: usize::from(a.components % 6),
                values: a.values,
                rotation: a.rotation,
            };
            // The fuzzer's own times, on keys that pass the check.
            if sampler.check().is_ok() {
                for t in a.sample_at_s {
                    assert_eq!(sampler.sample(t).len(), sampler.components);
                }
            }
            let target = match a.node {
                Some((node, property)) => AnimationTarget::Node {
                    node: usize::from(node),
                    property: match property % 4 {
                        0 => NodeProperty::Translation,
                        1 => NodeProperty::Rotation,
                        2 => NodeProperty::Scale,
                        _ => NodeProperty::Weights,
                    },
                },
                None => AnimationTarget::Pointer {
                    pointer: POINTERS[usize::from(a.pointer) % POINTERS.len()].to_owned(),
                },
            };
            scene.animations.push(Animation {
                name: None,
                channels: vec![Channel { target, sampler }],
            });
        }
        for p in self.meshes {
            let n = p.positions.len();
            let normals = n.saturating_sub(usize::from(p.missing_normals));
            let per_vertex = |value| vec![value; n];
            scene.meshes.push(Mesh {
                name: None,
                primitives: vec![Primitive {
                    normals: vec![[0.0, 0.0, 1.0]; normals],
                    tex_coords: (0..p.uv_sets.min(3))
                        .map(|_| per_vertex([0.5, 0.5]))
                        .collect(),
                    colors: p.colors.then(|| vec![[1.0, 0.5, 0.25, 1.0]; n]),
                    tangents: p.tangents.then(|| vec![[1.0, 0.0, 0.0, 1.0]; n]),
                    indices: p.indices.into_iter().map(u32::from).collect(),
                    material: p.material.map(usize::from),
                    generated_normals: false,
                    morph_targets: p.morph.map_or_else(Vec::new, |(count, delta, short)| {
                        let k = n.saturating_sub(usize::from(short));
                        (0..count.min(4))
                            .map(|_| phong_scene::deform::MorphTarget {
                                positions: vec![delta; k],
                                ..Default::default()
                            })
                            .collect()
                    }),
                    skin_weights: p.skin.map(|(influences, joints, weights)| {
                        phong_scene::deform::SkinWeights {
                            influences: usize::from(influences % 9),
                            joints,
                            weights,
                        }
                    }),
                    positions: p.positions,
                }],
                weights: p.weights,
            });
        }
        for (node, i) in self.instances.into_iter().enumerate() {
            let world = Mat4::from_scale_rotation_translation(
                Vec3::from(i.scale),
                glam::Quat::IDENTITY,
                Vec3::from(i.translation),
            );
            let linear = Mat3::from_mat4(world);
            scene.instances.push(Instance {
                node,
                name: None,
                mesh: usize::from(i.mesh),
                world_from_local: world,
                normal_matrix: linear.inverse().transpose(),
                flips_winding: linear.determinant() < 0.0,
                placement: i.placement.map(usize::from),
                skin: i.skin.map(usize::from),
            });
        }
        scene.hierarchy = self
            .placements
            .map(|placements| phong_scene::pose::Hierarchy {
                placements: placements
                    .into_iter()
                    .enumerate()
                    .map(|(node, (parent, t))| phong_scene::pose::Placement {
                        node,
                        parent: parent.map(usize::from),
                        rest: phong_scene::pose::LocalTransform::Trs {
                            translation: Vec3::from(t),
                            rotation: glam::Quat::IDENTITY,
                            scale: Vec3::ONE,
                        },
                    })
                    .collect(),
            });
        for (joints, matrices) in self.skins {
            scene.skins.push(phong_scene::deform::Skin {
                name: None,
                joints: joints.into_iter().map(usize::from).collect(),
                inverse_bind_matrices: vec![Mat4::IDENTITY; usize::from(matrices)],
            });
        }
        for m in self.materials {
            let gl = phong_core::Material {
                diffuse: Vec4::from(m.diffuse),
                specular: Vec4::from(m.specular),
                shininess: m.shininess,
                ..phong_core::Material::GL_DEFAULT
            };
            scene.materials.push(SceneMaterial {
                name: None,
                source: MaterialSource::MetallicRoughness {
                    base_color: m.diffuse,
                    metallic: 0.0,
                    roughness: 0.5,
                    emissive: [0.0; 3],
                    emissive_strength: 1.0,
                },
                phong: phong_core::Materials::both(gl),
                lit: true,
                alpha: AlphaMode::Opaque,
                double_sided: m.two_sided,
                textures: MaterialTextures {
                    base_color: m.texture.map(|image| TextureRef {
                        image: usize::from(image),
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
        }
        for (width, height, short) in self.images {
            let (width, height) = (u32::from(width % 17), u32::from(height % 17));
            let bytes = (width * height * 4) as usize;
            scene.images.push(Image {
                name: None,
                width,
                height,
                rgba8: vec![200; bytes.saturating_sub(usize::from(short % 2))],
            });
        }
        for (k, l) in self.lights.into_iter().enumerate() {
            let gl = phong_core::Light {
                position: Vec4::from(l.position),
                diffuse: Vec4::from(l.diffuse),
                spot_direction: Vec3::from(l.spot_direction),
                spot_cutoff: l.spot_cutoff,
                spot_exponent: l.spot_exponent,
                constant_attenuation: l.attenuation[0],
                linear_attenuation: l.attenuation[1],
                quadratic_attenuation: l.attenuation[2],
                ..phong_core::Light::gl_default(k)
            };
            let mut light = SceneLight::added(None, gl);
            light.enabled = l.enabled;
            light.source = l.range.map(|range| PunctualSource {
                kind: if l.enabled {
                    PunctualKind::Point
                } else {
                    PunctualKind::Spot {
                        inner_cone_angle: l.spot_exponent,
                        outer_cone_angle: l.spot_cutoff,
                    }
                },
                color: [1.0; 3],
                intensity: 1.0,
                range: Some(range),
            });
            // An imported light, which pointer channels name by its file index.
            light.file_light = light.source.map(|_| k);
            scene.lights.push(light);
        }
        for (yfov, znear, zfar) in self.cameras {
            scene.cameras.push(phong_scene::Camera {
                name: None,
                projection: Projection::Perspective {
                    yfov,
                    aspect_ratio: None,
                    znear,
                    zfar,
                },
                world_from_camera: Mat4::from_translation(Vec3::new(0.0, 0.0, 5.0)),
                placed: true,
                placement: None,
            });
        }
        for instance in &scene.instances {
            let Some(mesh) = scene.meshes.get(instance.mesh) else {
                continue;
            };
            for p in mesh.primitives.iter().flat_map(|p| &p.positions) {
                let world = instance.world_from_local.transform_point3(Vec3::from(*p));
                if world.is_finite() {
                    scene.bounds.add(world);
                }
            }
        }
        scene.shadow_plane = glam::DVec4::from_array(self.shadow_plane);
        scene.exposure = self.exposure;
        scene
    }
}

/// The light-edit JSON (`--lights`, the viewer), applied to a scene's default lights.
pub fn light_edits(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let Ok(edits) = phong_format::LightEdits::parse(text) else {
        return;
    };
    let mut scene = phong_scene::Scene::empty();
    scene.add_default_lights();
    let mut model = phong_core::LightModel::GL_DEFAULT;
    if scene.apply_light_edits(edits, &mut model).is_ok() {
        // What is accepted must be legal.
        model.validate().expect("accepted light model is legal");
        for l in &scene.lights {
            l.gl.validate().expect("accepted light is legal");
        }
    }
}

/// Texture decoding (PNG, JPEG) with the importer's bounds.
pub fn texture(data: &[u8]) {
    // A 1024x1024 budget: bigger claims take the same refusal path, and decoding stays
    // fast enough for the fuzzer to explore the decoders.
    let limits = phong_gltf::Limits {
        max_image_texels: 1 << 20,
        ..phong_gltf::Limits::default()
    };
    if let Ok((w, h, texels)) = phong_gltf::decode_texture(data, &limits) {
        assert_eq!(texels.len() as u64, u64::from(w) * u64::from(h) * 4);
        assert!(u64::from(w) * u64::from(h) <= limits.max_image_texels);
    }
}
