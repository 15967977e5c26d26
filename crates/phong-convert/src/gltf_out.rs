//! glTF 2.0 output: meshes, materials (their source model, and the GL material under
//! `extras.phong.gl`), PNG textures, cameras, instances and KHR_lights_punctual lights
//! (their source values, and the GL light under `extras.phong.gl`); the root's
//! `extras.phong` keeps the shadow plane, the exposure, an edited light model and what
//! the scene's own file held that could not be carried (`not_carried`).

use base64::Engine;
use glam::{Mat4, Quat, Vec3};
use phong_scene::{AlphaMode, MaterialSource, Projection, PunctualKind, Scene, TextureRef, Wrap};
use serde_json::{Value, json};

use crate::{ConvertError, png};

mod animated;
pub(crate) use animated::keeps_animations;

/// One binary buffer with its views and accessors.
#[derive(Default)]
struct Builder {
    bin: Vec<u8>,
    views: Vec<Value>,
    accessors: Vec<Value>,
}

impl Builder {
    fn view(&mut self, bytes: &[u8], target: Option<u32>) -> usize {
        while !self.bin.len().is_multiple_of(4) {
            self.bin.push(0);
        }
        let mut view =
            json!({"buffer": 0, "byteOffset": self.bin.len(), "byteLength": bytes.len()});
        if let Some(t) = target {
            view["target"] = json!(t);
        }
        self.bin.extend_from_slice(bytes);
        self.views.push(view);
        self.views.len() - 1
    }

    /// Vertex attribute floats.
    fn floats<const N: usize>(&mut self, data: &[[f32; N]], kind: &str, bounds: bool) -> usize {
        self.accessor(data, kind, bounds, Some(34962))
    }

    /// An accessor of floats in a view of its own (with `target`, if any), with its
    /// `min` and `max` when `bounds`.
    fn accessor<const N: usize>(
        &mut self,
        data: &[[f32; N]],
        kind: &str,
        bounds: bool,
        target: Option<u32>,
    ) -> usize {
        let bytes: Vec<u8> = data
            .iter()
            .flatten()
            .flat_map(|f| f.to_le_bytes())
            .collect();
        let view = self.view(&bytes, target);
        let mut accessor =
            json!({"bufferView": view, "componentType": 5126, "count": data.len(), "type": kind});
        if bounds && !data.is_empty() {
            let mut min = [f32::INFINITY; N];
            let mut max = [f32::NEG_INFINITY; N];
            for v in data {
                for k in 0..N {
                    min[k] = min[k].min(v[k]);
                    max[k] = max[k].max(v[k]);
                }
            }
            accessor["min"] = json!(min.to_vec());
            accessor["max"] = json!(max.to_vec());
        }
        self.accessors.push(accessor);
        self.accessors.len() - 1
    }

    /// JOINTS_n: unsigned shorts.
    fn joints(&mut self, data: &[[u16; 4]]) -> usize {
        let bytes: Vec<u8> = data
            .iter()
            .flatten()
            .flat_map(|j| j.to_le_bytes())
            .collect();
        let view = self.view(&bytes, Some(34962));
        self.accessors.push(
            json!({"bufferView": view, "componentType": 5123, "count": data.len(), "type": "VEC4"}),
        );
        self.accessors.len() - 1
    }

    fn indices(&mut self, data: &[u32]) -> usize {
        let bytes: Vec<u8> = data.iter().flat_map(|i| i.to_le_bytes()).collect();
        let view = self.view(&bytes, Some(34963));
        self.accessors.push(json!({"bufferView": view, "componentType": 5125, "count": data.len(), "type": "SCALAR"}));
        self.accessors.len() - 1
    }
}

fn wrap(w: Wrap) -> u32 {
    match w {
        Wrap::Repeat => 10497,
        Wrap::MirroredRepeat => 33648,
        Wrap::ClampToEdge => 33071,
    }
}

/// Emissive factor and KHR_materials_emissive_strength for a linear emission.
fn emissive(e: [f32; 3]) -> (Value, Option<f32>) {
    let max = e.iter().copied().fold(0.0f32, f32::max);
    if max > 1.0 {
        (json!([e[0] / max, e[1] / max, e[2] / max]), Some(max))
    } else {
        (json!(e), None)
    }
}

/// Adds an extension name to `extensionsUsed` once.
fn use_ext(name: &'static str, list: &mut Vec<&'static str>) {
    if !list.contains(&name) {
        list.push(name);
    }
}

fn matrix(m: &Mat4) -> Value {
    json!(m.to_cols_array())
}

/// The node transform of a light: at its position, local -z along its direction.
fn light_transform(light: &phong_core::Light) -> Mat4 {
    let p = light.position;
    let (origin, direction) = if p.w == 0.0 {
        (Vec3::ZERO, -p.truncate().normalize_or(Vec3::Z))
    } else {
        (
            p.truncate() / p.w,
            light.spot_direction.normalize_or(Vec3::NEG_Z),
        )
    };
    Mat4::from_rotation_translation(Quat::from_rotation_arc(Vec3::NEG_Z, direction), origin)
}

fn document(scene: &Scene, embed_uri: bool) -> Result<(Value, Vec<u8>), ConvertError> {
    let mut b = Builder::default();
    let keeps = keeps_animations(scene);
    let mut extensions_used: Vec<&str> = Vec::new();

    let images: Vec<Value> = (0..scene.images.len())
        .map(|i| {
            let bytes = png(scene, i)?;
            let view = b.view(&bytes, None);
            let mut image = json!({"bufferView": view, "mimeType": "image/png"});
            if let Some(name) = &scene.images[i].name {
                image["name"] = json!(name);
            }
            Ok(image)
        })
        .collect::<Result<_, ConvertError>>()?;
    let mut samplers: Vec<Value> = Vec::new();
    let mut textures: Vec<Value> = Vec::new();
    let mut texture_info = |t: &TextureRef, list: &mut Vec<&'static str>| -> Value {
        samplers.push(json!({"magFilter": if t.linear_filter { 9729 } else { 9728 }, "wrapS": wrap(t.wrap[0]), "wrapT": wrap(t.wrap[1])}));
        textures.push(json!({"source": t.image, "sampler": samplers.len() - 1}));
        let mut info = json!({"index": textures.len() - 1, "texCoord": t.tex_coord});
        if let Some(tr) = t.transform {
            use_ext("KHR_texture_transform", list);
            info["extensions"] = json!({"KHR_texture_transform": {"offset": tr.offset, "rotation": tr.rotation, "scale": tr.scale}});
        }
        info
    };

    let materials: Vec<Value> = scene
        .materials
        .iter()
        .map(|m| {
            let mut out = json!({"doubleSided": m.double_sided});
            if let Some(name) = &m.name {
                out["name"] = json!(name);
            }
            let mut ext = serde_json::Map::new();
            let base_texture = m.textures.base_color.map(|t| texture_info(&t, &mut extensions_used));
            match m.source {
                MaterialSource::MetallicRoughness { base_color, metallic, roughness, .. } => {
                    let mut pbr = json!({"baseColorFactor": base_color, "metallicFactor": metallic, "roughnessFactor": roughness});
                    if let Some(t) = base_texture {
                        pbr["baseColorTexture"] = t;
                    }
                    if let Some(t) = m.textures.metallic_roughness {
                        pbr["metallicRoughnessTexture"] = texture_info(&t, &mut extensions_used);
                    }
                    out["pbrMetallicRoughness"] = pbr;
                    let (factor, strength) = emissive(m.source.emission());
                    out["emissiveFactor"] = factor;
                    if let Some(s) = strength {
                        use_ext("KHR_materials_emissive_strength", &mut extensions_used);
                        ext.insert("KHR_materials_emissive_strength".into(), json!({"emissiveStrength": s}));
                    }
                }
                MaterialSource::SpecularGlossiness { diffuse, specular, glossiness, .. } => {
                    use_ext("KHR_materials_pbrSpecularGlossiness", &mut extensions_used);
                    let mut sg = json!({"diffuseFactor": diffuse, "specularFactor": specular, "glossinessFactor": glossiness});
                    if let Some(t) = base_texture {
                        sg["diffuseTexture"] = t;
                    }
                    ext.insert("KHR_materials_pbrSpecularGlossiness".into(), sg);
                    let (factor, strength) = emissive(m.source.emission());
                    out["emissiveFactor"] = factor;
                    if let Some(s) = strength {
                        use_ext("KHR_materials_emissive_strength", &mut extensions_used);
                        ext.insert("KHR_materials_emissive_strength".into(), json!({"emissiveStrength": s}));
                    }
                }
                MaterialSource::Unlit { base_color } => {
                    use_ext("KHR_materials_unlit", &mut extensions_used);
                    let mut pbr = json!({"baseColorFactor": base_color, "metallicFactor": 0.0, "roughnessFactor": 1.0});
                    if let Some(t) = base_texture {
                        pbr["baseColorTexture"] = t;
                    }
                    out["pbrMetallicRoughness"] = pbr;
                    ext.insert("KHR_materials_unlit".into(), json!({}));
                }
            }
            if let Some(t) = m.textures.emissive {
                out["emissiveTexture"] = texture_info(&t, &mut extensions_used);
            }
            if let Some(t) = m.textures.normal {
                out["normalTexture"] = json!({"index": texture_info(&t, &mut extensions_used)["index"], "texCoord": t.tex_coord});
            }
            if let Some(t) = m.textures.occlusion {
                out["occlusionTexture"] = json!({"index": texture_info(&t, &mut extensions_used)["index"], "texCoord": t.tex_coord});
            }
            match m.alpha {
                AlphaMode::Opaque => {}
                AlphaMode::Mask { cutoff } => {
                    out["alphaMode"] = json!("MASK");
                    out["alphaCutoff"] = json!(cutoff);
                }
                AlphaMode::Blend => out["alphaMode"] = json!("BLEND"),
            }
            if !ext.is_empty() {
                out["extensions"] = Value::Object(ext);
            }
            out["extras"] = json!({"phong": {"gl": m.phong.front, "lit": m.lit}});
            out
        })
        .collect();

    let meshes: Vec<Value> = scene
        .meshes
        .iter()
        .map(|mesh| {
            let primitives: Vec<Value> = mesh
                .primitives
                .iter()
                .map(|p| {
                    let mut attributes = serde_json::Map::new();
                    attributes.insert("POSITION".into(), json!(b.floats(&p.positions, "VEC3", true)));
                    if p.normals.len() == p.positions.len() {
                        attributes.insert("NORMAL".into(), json!(b.floats(&p.normals, "VEC3", false)));
                    }
                    for (set, uv) in p.tex_coords.iter().enumerate() {
                        attributes.insert(format!("TEXCOORD_{set}"), json!(b.floats(uv, "VEC2", false)));
                    }
                    if let Some(colors) = &p.colors {
                        attributes.insert("COLOR_0".into(), json!(b.floats(colors, "VEC4", false)));
                    }
                    if keeps && let Some(skin) = &p.skin_weights {
                        animated::skin_attributes(&mut b, skin, &mut attributes);
                    }
                    let mut out = json!({"attributes": attributes, "indices": b.indices(&p.indices), "mode": 4});
                    if let Some(m) = p.material {
                        out["material"] = json!(m);
                    }
                    if let Some(targets) = animated::morph_targets(&mut b, p).filter(|_| keeps) {
                        out["targets"] = targets;
                    }
                    out
                })
                .collect();
            let mut out = json!({"primitives": primitives});
            if keeps && !mesh.weights.is_empty() {
                out["weights"] = json!(mesh.weights);
            }
            if let Some(name) = &mesh.name {
                out["name"] = json!(name);
            }
            out
        })
        .collect();

    // A scene that keeps its animations is written as its hierarchy, one node a
    // placement, with its meshes, cameras and lights on their nodes; any other is flat.
    let hierarchy = scene.hierarchy.as_ref().filter(|_| keeps);
    let mut nodes: Vec<Value> = hierarchy.map(animated::placement_nodes).unwrap_or_default();
    for instance in &scene.instances {
        let node = match instance.placement.filter(|_| keeps) {
            Some(p) => {
                let at = animated::attach(&mut nodes, p, "mesh", json!(instance.mesh));
                if let Some(skin) = instance.skin {
                    nodes[at]["skin"] = json!(skin);
                }
                at
            }
            None => {
                nodes.push(
                    json!({"mesh": instance.mesh, "matrix": matrix(&instance.world_from_local)}),
                );
                nodes.len() - 1
            }
        };
        if let Some(name) = &instance.name {
            nodes[node]["name"] = json!(name);
        }
    }
    let cameras: Vec<Value> = scene
        .cameras
        .iter()
        .enumerate()
        .map(|(i, c)| {
            if let Some(p) = c.placement.filter(|_| keeps) {
                animated::attach(&mut nodes, p, "camera", json!(i));
            } else if c.placed {
                let mut node = json!({"camera": i, "matrix": matrix(&c.world_from_camera)});
                if let Some(name) = &c.name {
                    node["name"] = json!(name);
                }
                nodes.push(node);
            }
            let mut out = match c.projection {
                Projection::Perspective { yfov, aspect_ratio, znear, zfar } => {
                    let mut p = json!({"yfov": yfov, "znear": znear});
                    if let Some(a) = aspect_ratio {
                        p["aspectRatio"] = json!(a);
                    }
                    if let Some(f) = zfar {
                        p["zfar"] = json!(f);
                    }
                    json!({"type": "perspective", "perspective": p})
                }
                Projection::Orthographic { xmag, ymag, znear, zfar } => {
                    json!({"type": "orthographic", "orthographic": {"xmag": xmag, "ymag": ymag, "znear": znear, "zfar": zfar}})
                }
            };
            if let Some(name) = &c.name {
                out["name"] = json!(name);
            }
            out
        })
        .collect();
    let lights: Vec<Value> = scene
        .lights
        .iter()
        .enumerate()
        .map(|(i, l)| {
            let gl = &l.gl;
            let mut out = match l.source {
                Some(s) => {
                    let mut out = json!({"color": s.color, "intensity": s.intensity});
                    match s.kind {
                        PunctualKind::Directional => out["type"] = json!("directional"),
                        PunctualKind::Point => out["type"] = json!("point"),
                        PunctualKind::Spot { inner_cone_angle, outer_cone_angle } => {
                            out["type"] = json!("spot");
                            out["spot"] = json!({"innerConeAngle": inner_cone_angle, "outerConeAngle": outer_cone_angle});
                        }
                    }
                    if let Some(r) = s.range {
                        out["range"] = json!(r);
                    }
                    out
                }
                // A light made in phong: its diffuse colour at intensity 1, its cone.
                None => {
                    let kind = if gl.is_directional() { "directional" } else if gl.is_spot() { "spot" } else { "point" };
                    let mut out = json!({"type": kind, "color": gl.diffuse.truncate().to_array(), "intensity": 1.0});
                    if gl.is_spot() && !gl.is_directional() {
                        let outer = gl.spot_cutoff.to_radians();
                        out["spot"] = json!({"innerConeAngle": 0.0, "outerConeAngle": outer});
                    }
                    out
                }
            };
            if let Some(name) = &l.name {
                out["name"] = json!(name);
            }
            out["extras"] = json!({"phong": {"gl": gl, "enabled": l.enabled}});
            if !l.casts_shadows {
                out["extras"]["phong"]["casts_shadows"] = json!(false);
            }
            let extension = json!({"KHR_lights_punctual": {"light": i}});
            match l.placement.filter(|_| keeps && l.enabled) {
                Some(p) => {
                    animated::attach(&mut nodes, p, "extensions", extension);
                }
                None if l.enabled => nodes.push(json!({"matrix": matrix(&light_transform(gl)), "extensions": extension})),
                None => {}
            }
            out
        })
        .collect();

    let scene_nodes: Vec<usize> = match hierarchy {
        Some(h) => animated::roots(h, &nodes),
        None => (0..nodes.len()).collect(),
    };
    let skins = if keeps {
        animated::skins(&mut b, scene)
    } else {
        Vec::new()
    };
    let (animations, channels_left_out) = if keeps {
        animated::animations(&mut b, scene)
    } else {
        (Vec::new(), Vec::new())
    };
    let mut root = json!({
        "asset": {"version": "2.0", "generator": "phong"},
        "scene": 0,
        "scenes": [{"nodes": scene_nodes}],
        "nodes": nodes,
        "extras": {"phong": {
            "shadow_plane": scene.shadow_plane.to_array(),
            "exposure": scene.exposure,
        }},
    });
    if let Some(model) = &scene.light_model {
        root["extras"]["phong"]["light_model"] = json!(model);
    }
    let mut not_carried = crate::not_carried(scene, crate::Format::Gltf);
    not_carried.extend(channels_left_out);
    if !not_carried.is_empty() {
        root["extras"]["phong"]["not_carried"] = json!(not_carried);
    }
    fn put(root: &mut Value, key: &str, v: Vec<Value>) {
        if !v.is_empty() {
            root[key] = Value::Array(v);
        }
    }
    put(&mut root, "meshes", meshes);
    put(&mut root, "materials", materials);
    put(&mut root, "cameras", cameras);
    put(&mut root, "images", images);
    put(&mut root, "samplers", samplers);
    put(&mut root, "textures", textures);
    put(&mut root, "skins", skins);
    if !animations.is_empty() {
        if animations
            .iter()
            .any(|a| a.to_string().contains("KHR_animation_pointer"))
        {
            use_ext("KHR_animation_pointer", &mut extensions_used);
        }
        put(&mut root, "animations", animations);
    }
    if !lights.is_empty() {
        use_ext("KHR_lights_punctual", &mut extensions_used);
        root["extensions"] = json!({"KHR_lights_punctual": {"lights": lights}});
    }
    while b.bin.len() % 4 != 0 {
        b.bin.push(0);
    }
    put(&mut root, "accessors", b.accessors);
    put(&mut root, "bufferViews", b.views);
    if !b.bin.is_empty() {
        let mut buffer = json!({"byteLength": b.bin.len()});
        if embed_uri {
            let data = base64::engine::general_purpose::STANDARD.encode(&b.bin);
            buffer["uri"] = json!(format!("data:application/octet-stream;base64,{data}"));
        }
        root["buffers"] = json!([buffer]);
    }
    if !extensions_used.is_empty() {
        root["extensionsUsed"] = json!(extensions_used);
    }
    Ok((root, b.bin))
}

/// A self-contained `.gltf` (buffer as a data URI).
pub(crate) fn gltf(scene: &Scene) -> Result<Vec<u8>, ConvertError> {
    let (root, _) = document(scene, true)?;
    let mut text = serde_json::to_string_pretty(&root).unwrap_or_default();
    text.push('\n');
    Ok(text.into_bytes())
}

/// A `.glb`: header, JSON chunk (space-padded), BIN chunk (zero-padded).
pub(crate) fn glb(scene: &Scene) -> Result<Vec<u8>, ConvertError> {
    let (root, bin) = document(scene, false)?;
    let mut json = serde_json::to_vec(&root).unwrap_or_default();
    while json.len() % 4 != 0 {
        json.push(b' ');
    }
    let total = 12 + 8 + json.len() + if bin.is_empty() { 0 } else { 8 + bin.len() };
    let mut out = Vec::with_capacity(total);
    out.extend_from_slice(b"glTF");
    out.extend_from_slice(&2u32.to_le_bytes());
    out.extend_from_slice(&(total as u32).to_le_bytes());
    out.extend_from_slice(&(json.len() as u32).to_le_bytes());
    out.extend_from_slice(&0x4E4F_534Au32.to_le_bytes());
    out.extend_from_slice(&json);
    if !bin.is_empty() {
        out.extend_from_slice(&(bin.len() as u32).to_le_bytes());
        out.extend_from_slice(&0x004E_4942u32.to_le_bytes());
        out.extend_from_slice(&bin);
    }
    Ok(out)
}
