//! What every consumer of a [`Scene`] (the renderer, the converters, the viewer) may rely
//! on: indices in range, attribute arrays as long as their positions, finite numbers,
//! legal GL parameters, and counts within [`SceneLimits`]. The glTF importer builds
//! scenes that satisfy it; a scene read from phong's JSON is checked with
//! [`Scene::validate`] before anything uses it, so that a hand-edited or hostile file
//! gets one error naming the field instead of a panic or a NaN picture.

use glam::{Mat3, Mat4};
use phong_core::{Plane, ValidationError};

use crate::{
    AlphaMode, Camera, Image, Instance, MaterialSource, MaterialTextures, Primitive, Projection,
    PunctualKind, PunctualSource, Scene, SceneLight, SceneMaterial, TextureRef,
};

/// Counts a scene may hold. Each bounds memory or time linearly: a light costs every
/// fragment; an instance costs its triangles and a draw (about 5 KB of draw records and
/// recorded commands with shadows on lavapipe, measured: a snapshot of 200,000
/// one-triangle instances peaked at 989 MB and 12 s), so 2^17 instances stay within
/// 1 GiB.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SceneLimits {
    /// Most lights (enabled or not).
    pub max_lights: usize,
    /// Most instances (meshes placed by nodes).
    pub max_instances: usize,
    /// Most triangles drawn, every instance counting its mesh's.
    pub max_drawn_triangles: u64,
}

impl SceneLimits {
    /// phong's defaults: 4,096 lights, 2^17 instances, 2^28 drawn triangles.
    pub const DEFAULT: Self = Self {
        max_lights: 4096,
        max_instances: 1 << 17,
        max_drawn_triangles: 1 << 28,
    };
}

impl Default for SceneLimits {
    fn default() -> Self {
        Self::DEFAULT
    }
}

/// A scene that breaks [`Scene::validate`]'s rules: `path` names the field in the scene
/// JSON's names (`meshes[2].primitives[0].indices[7]`).
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{path}: {problem}")]
pub struct SceneError {
    /// The offending field.
    pub path: String,
    /// What is wrong with it.
    pub problem: String,
}

impl SceneError {
    fn new(path: impl Into<String>, problem: impl Into<String>) -> Self {
        Self {
            path: path.into(),
            problem: problem.into(),
        }
    }
}

impl From<ValidationError> for SceneError {
    fn from(e: ValidationError) -> Self {
        let path = e.path().to_owned();
        let full = e.to_string();
        let problem = full
            .strip_prefix(&format!("{path}: "))
            .unwrap_or(&full)
            .to_owned();
        Self { path, problem }
    }
}

type Checked = Result<(), SceneError>;

impl Scene {
    /// Checks the whole scene against the rules above and `limits`; the first problem
    /// found is returned.
    pub fn validate(&self, limits: &SceneLimits) -> Checked {
        check_count("lights", self.lights.len(), limits.max_lights)?;
        check_count("instances", self.instances.len(), limits.max_instances)?;
        for (m, mesh) in self.meshes.iter().enumerate() {
            for (p, primitive) in mesh.primitives.iter().enumerate() {
                check_primitive(
                    &format!("meshes[{m}].primitives[{p}]"),
                    primitive,
                    self.materials.len(),
                )?;
            }
        }
        // The largest coordinate of each mesh, so that each instance's world positions
        // can be bounded without transforming them.
        let extents: Vec<f64> = self
            .meshes
            .iter()
            .map(|m| {
                m.primitives
                    .iter()
                    .flat_map(|p| p.positions.iter().flatten())
                    .fold(0.0f64, |e, &c| e.max(f64::from(c.abs())))
            })
            .collect();
        let mut drawn: u64 = 0;
        for (i, instance) in self.instances.iter().enumerate() {
            check_instance(&format!("instances[{i}]"), instance, self.meshes.len())?;
            check_world_extent(&format!("instances[{i}]"), instance, extents[instance.mesh])?;
            let triangles = self.meshes[instance.mesh].triangle_count() as u64;
            drawn = drawn.saturating_add(triangles);
            if drawn > limits.max_drawn_triangles {
                return Err(SceneError::new(
                    format!("instances[{i}]"),
                    format!(
                        "the instances so far draw {drawn} triangles, over the limit of {}",
                        limits.max_drawn_triangles
                    ),
                ));
            }
        }
        for (k, material) in self.materials.iter().enumerate() {
            check_material(&format!("materials[{k}]"), material, self.images.len())?;
        }
        for (k, image) in self.images.iter().enumerate() {
            check_image(&format!("images[{k}]"), image)?;
        }
        for (c, camera) in self.cameras.iter().enumerate() {
            check_camera(&format!("cameras[{c}]"), camera)?;
        }
        for (l, light) in self.lights.iter().enumerate() {
            check_light(&format!("lights[{l}]"), light)?;
        }
        for (a, animation) in self.animations.iter().enumerate() {
            for (c, channel) in animation.channels.iter().enumerate() {
                channel
                    .check()
                    .map_err(|e| SceneError::new(format!("animations[{a}].channels[{c}]"), e))?;
            }
        }
        check_deformation(self)?;
        if let Some(hierarchy) = &self.hierarchy {
            hierarchy
                .check(self)
                .map_err(|(path, problem)| SceneError::new(path, problem))?;
        }
        Plane::new(self.shadow_plane)
            .map_err(|e| SceneError::new("shadow_plane", e.to_string()))?;
        if let Some(model) = &self.light_model {
            model
                .validate()
                .map_err(|e| SceneError::from(e.within("light_model")))?;
        }
        if !self.bounds.is_empty() {
            check_finite("bounds.min", &self.bounds.min.to_array())?;
            check_finite("bounds.max", &self.bounds.max.to_array())?;
        }
        if !crate::exposure::is_exposure(self.exposure) {
            let (low, high) = crate::exposure::EXPOSURE_RANGE;
            return Err(SceneError::new(
                "exposure",
                format!("{} is not within [{low:e}, {high:e}]", self.exposure),
            ));
        }
        Ok(())
    }
}

/// Mesh weights, skins and the instances they deform: finite weights and matrices, a
/// matrix per joint, joints among the hierarchy's placements, skins that exist.
fn check_deformation(scene: &Scene) -> Checked {
    for (m, mesh) in scene.meshes.iter().enumerate() {
        check_finite(&format!("meshes[{m}].weights"), &mesh.weights)?;
    }
    let placements = scene.hierarchy.as_ref().map_or(0, |h| h.placements.len());
    for (s, skin) in scene.skins.iter().enumerate() {
        if skin.inverse_bind_matrices.len() != skin.joints.len() {
            return Err(SceneError::new(
                format!("skins[{s}].inverse_bind_matrices"),
                format!(
                    "has {} matrices for {} joints",
                    skin.inverse_bind_matrices.len(),
                    skin.joints.len()
                ),
            ));
        }
        for (j, m) in skin.inverse_bind_matrices.iter().enumerate() {
            check_matrix(&format!("skins[{s}].inverse_bind_matrices[{j}]"), m)?;
        }
        if let Some(j) = skin.joints.iter().position(|&p| p >= placements) {
            return Err(SceneError::new(
                format!("skins[{s}].joints[{j}]"),
                format!("names no placement of the hierarchy ({placements} placements)"),
            ));
        }
    }
    for (i, instance) in scene.instances.iter().enumerate() {
        check_index(
            &format!("instances[{i}].skin"),
            instance.skin,
            scene.skins.len(),
            "skins",
        )?;
    }
    Ok(())
}

fn check_count(path: &str, count: usize, limit: usize) -> Checked {
    if count > limit {
        return Err(SceneError::new(
            path,
            format!("{count} is over the limit of {limit}"),
        ));
    }
    Ok(())
}

/// The first non-finite component of `values`, named by index.
fn check_finite(path: &str, values: &[f32]) -> Checked {
    match values.iter().position(|v| !v.is_finite()) {
        Some(i) => Err(SceneError::new(
            format!("{path}[{i}]"),
            format!("{} is not a finite number", values[i]),
        )),
        None => Ok(()),
    }
}

/// Every element of a per-vertex array finite, and the array as long as the positions.
fn check_attribute<const N: usize>(path: &str, values: &[[f32; N]], vertices: usize) -> Checked {
    if values.len() != vertices {
        return Err(SceneError::new(
            path,
            format!(
                "holds {} elements but the primitive has {vertices} positions",
                values.len()
            ),
        ));
    }
    for (v, value) in values.iter().enumerate() {
        check_finite(&format!("{path}[{v}]"), value)?;
    }
    Ok(())
}

fn check_primitive(path: &str, primitive: &Primitive, materials: usize) -> Checked {
    let vertices = primitive.positions.len();
    check_attribute(&format!("{path}.positions"), &primitive.positions, vertices)?;
    check_attribute(&format!("{path}.normals"), &primitive.normals, vertices)?;
    for (set, coords) in primitive.tex_coords.iter().enumerate() {
        check_attribute(&format!("{path}.tex_coords[{set}]"), coords, vertices)?;
    }
    if let Some(colors) = &primitive.colors {
        check_attribute(&format!("{path}.colors"), colors, vertices)?;
    }
    if let Some(tangents) = &primitive.tangents {
        check_attribute(&format!("{path}.tangents"), tangents, vertices)?;
    }
    for (t, target) in primitive.morph_targets.iter().enumerate() {
        let lists = [
            ("positions", &target.positions),
            ("normals", &target.normals),
            ("tangents", &target.tangents),
        ];
        for (name, list) in lists {
            if !list.is_empty() {
                check_attribute(&format!("{path}.morph_targets[{t}].{name}"), list, vertices)?;
            }
        }
    }
    if let Some(skin) = &primitive.skin_weights {
        let at = format!("{path}.skin_weights");
        if skin.influences == 0 || !skin.influences.is_multiple_of(4) {
            return Err(SceneError::new(
                format!("{at}.influences"),
                format!("{} is not a positive multiple of 4", skin.influences),
            ));
        }
        let expected = vertices.saturating_mul(skin.influences);
        for (name, len) in [
            ("joints", skin.joints.len()),
            ("weights", skin.weights.len()),
        ] {
            if len != expected {
                return Err(SceneError::new(
                    format!("{at}.{name}"),
                    format!(
                        "has {len} entries, {expected} expected ({} a vertex)",
                        skin.influences
                    ),
                ));
            }
        }
        check_finite(&format!("{at}.weights"), &skin.weights)?;
    }
    if !primitive.indices.len().is_multiple_of(3) {
        return Err(SceneError::new(
            format!("{path}.indices"),
            format!(
                "holds {} indices, not a whole number of triangles",
                primitive.indices.len()
            ),
        ));
    }
    if let Some(i) = primitive
        .indices
        .iter()
        .position(|&v| v as usize >= vertices)
    {
        return Err(SceneError::new(
            format!("{path}.indices[{i}]"),
            format!(
                "vertex {} does not exist (the primitive has {vertices} positions)",
                primitive.indices[i]
            ),
        ));
    }
    check_index(
        &format!("{path}.material"),
        primitive.material,
        materials,
        "materials",
    )
}

/// An optional index into a list of `len` elements called `list`.
fn check_index(path: &str, index: Option<usize>, len: usize, list: &str) -> Checked {
    match index {
        Some(i) if i >= len => Err(SceneError::new(
            path,
            format!("{i} does not exist (the scene has {len} {list})"),
        )),
        _ => Ok(()),
    }
}

fn check_matrix(path: &str, matrix: &Mat4) -> Checked {
    check_finite(path, &matrix.to_cols_array())
}

fn check_instance(path: &str, instance: &Instance, meshes: usize) -> Checked {
    check_index(
        &format!("{path}.mesh"),
        Some(instance.mesh),
        meshes,
        "meshes",
    )?;
    check_matrix(
        &format!("{path}.world_from_local"),
        &instance.world_from_local,
    )?;
    check_finite(
        &format!("{path}.normal_matrix"),
        &Mat3::to_cols_array(&instance.normal_matrix),
    )
}

/// Every world position of `instance` (whose mesh's coordinates are at most `extent`
/// in magnitude) within `f32`'s range: a finite matrix of 3e38 would still take them to
/// infinity, and converters write world positions.
fn check_world_extent(path: &str, instance: &Instance, extent: f64) -> Checked {
    let m = instance.world_from_local.as_dmat4();
    for row in 0..3 {
        let r = m.row(row);
        let bound = (r.x.abs() + r.y.abs() + r.z.abs()) * extent + r.w.abs();
        if bound > f64::from(f32::MAX) {
            return Err(SceneError::new(
                format!("{path}.world_from_local"),
                format!(
                    "takes its mesh's positions (up to {extent:e}) as far as {bound:e}, past \
                     single precision's {:e}",
                    f32::MAX
                ),
            ));
        }
    }
    Ok(())
}

fn check_material(path: &str, material: &SceneMaterial, images: usize) -> Checked {
    material
        .phong
        .validate()
        .map_err(|e| SceneError::from(e.within(&format!("{path}.phong"))))?;
    let source = format!("{path}.source");
    match material.source {
        MaterialSource::MetallicRoughness {
            base_color,
            metallic,
            roughness,
            emissive,
            emissive_strength,
        } => {
            check_finite(&format!("{source}.base_color"), &base_color)?;
            check_finite(&format!("{source}.metallic"), &[metallic])?;
            check_finite(&format!("{source}.roughness"), &[roughness])?;
            check_finite(&format!("{source}.emissive"), &emissive)?;
            check_finite(&format!("{source}.emissive_strength"), &[emissive_strength])?;
        }
        MaterialSource::SpecularGlossiness {
            diffuse,
            specular,
            glossiness,
            emissive,
            emissive_strength,
        } => {
            check_finite(&format!("{source}.diffuse"), &diffuse)?;
            check_finite(&format!("{source}.specular"), &specular)?;
            check_finite(&format!("{source}.glossiness"), &[glossiness])?;
            check_finite(&format!("{source}.emissive"), &emissive)?;
            check_finite(&format!("{source}.emissive_strength"), &[emissive_strength])?;
        }
        MaterialSource::Unlit { base_color } => {
            check_finite(&format!("{source}.base_color"), &base_color)?;
        }
    }
    if let AlphaMode::Mask { cutoff } = material.alpha {
        check_finite(&format!("{path}.alpha.cutoff"), &[cutoff])?;
    }
    check_textures(&format!("{path}.textures"), &material.textures, images)
}

fn check_textures(path: &str, textures: &MaterialTextures, images: usize) -> Checked {
    let slots = [
        ("base_color", textures.base_color),
        ("emissive", textures.emissive),
        ("metallic_roughness", textures.metallic_roughness),
        ("normal", textures.normal),
        ("occlusion", textures.occlusion),
    ];
    for (slot, texture) in slots {
        if let Some(texture) = texture {
            check_texture(&format!("{path}.{slot}"), &texture, images)?;
        }
    }
    check_finite(&format!("{path}.normal_scale"), &[textures.normal_scale])?;
    check_finite(
        &format!("{path}.occlusion_strength"),
        &[textures.occlusion_strength],
    )
}

fn check_texture(path: &str, texture: &TextureRef, images: usize) -> Checked {
    check_index(
        &format!("{path}.image"),
        Some(texture.image),
        images,
        "images",
    )?;
    if let Some(t) = texture.transform {
        let transform = format!("{path}.transform");
        check_finite(&format!("{transform}.offset"), &t.offset)?;
        check_finite(&format!("{transform}.rotation"), &[t.rotation])?;
        check_finite(&format!("{transform}.scale"), &t.scale)?;
    }
    Ok(())
}

fn check_image(path: &str, image: &Image) -> Checked {
    let expected = u64::from(image.width) * u64::from(image.height) * 4;
    if image.width == 0 || image.height == 0 || image.rgba8.len() as u64 != expected {
        return Err(SceneError::new(
            format!("{path}.rgba8"),
            format!(
                "holds {} bytes, but a {} x {} RGBA8 image needs {expected} (and both sides \
                 must be at least 1)",
                image.rgba8.len(),
                image.width,
                image.height
            ),
        ));
    }
    Ok(())
}

/// A positive finite number.
fn check_positive(path: &str, value: f32) -> Checked {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(SceneError::new(
            path,
            format!("{value} is not a positive finite number"),
        ))
    }
}

fn check_camera(path: &str, camera: &Camera) -> Checked {
    check_matrix(
        &format!("{path}.world_from_camera"),
        &camera.world_from_camera,
    )?;
    camera.projection.validate().map_err(|e| SceneError {
        path: format!("{path}.{}", e.path),
        problem: e.problem,
    })
}

impl Projection {
    /// Checks that the projection can project: a field of view in (0, pi), positive
    /// near planes (orthographic: non-negative), far planes past them, non-zero
    /// magnifications. Paths start at `projection`.
    pub fn validate(&self) -> Checked {
        let projection = "projection";
        match *self {
            Projection::Perspective {
                yfov,
                aspect_ratio,
                znear,
                zfar,
            } => {
                check_positive(&format!("{projection}.yfov"), yfov)?;
                if yfov >= std::f32::consts::PI {
                    return Err(SceneError::new(
                        format!("{projection}.yfov"),
                        format!("{yfov} radians is not below pi"),
                    ));
                }
                if let Some(aspect) = aspect_ratio {
                    check_positive(&format!("{projection}.aspect_ratio"), aspect)?;
                }
                check_positive(&format!("{projection}.znear"), znear)?;
                if let Some(zfar) = zfar {
                    check_far(projection, znear, zfar)?;
                }
            }
            Projection::Orthographic {
                xmag,
                ymag,
                znear,
                zfar,
            } => {
                check_finite(&format!("{projection}.xmag"), &[xmag])?;
                check_finite(&format!("{projection}.ymag"), &[ymag])?;
                if xmag == 0.0 || ymag == 0.0 {
                    return Err(SceneError::new(
                        projection,
                        "xmag and ymag must not be zero",
                    ));
                }
                if !(znear.is_finite() && znear >= 0.0) {
                    return Err(SceneError::new(
                        format!("{projection}.znear"),
                        format!("{znear} is not a non-negative finite number"),
                    ));
                }
                check_far(projection, znear, zfar)?;
            }
        }
        Ok(())
    }
}

fn check_far(projection: &str, znear: f32, zfar: f32) -> Checked {
    if zfar.is_finite() && zfar > znear {
        Ok(())
    } else {
        Err(SceneError::new(
            format!("{projection}.zfar"),
            format!("{zfar} is not a finite number past znear ({znear})"),
        ))
    }
}

fn check_light(path: &str, light: &SceneLight) -> Checked {
    light
        .gl
        .validate()
        .map_err(|e| SceneError::from(e.within(&format!("{path}.gl"))))?;
    if let Some(source) = &light.source {
        check_source(&format!("{path}.source"), source)?;
    }
    Ok(())
}

fn check_source(path: &str, source: &PunctualSource) -> Checked {
    check_finite(&format!("{path}.color"), &source.color)?;
    if !(source.intensity.is_finite() && source.intensity >= 0.0) {
        return Err(SceneError::new(
            format!("{path}.intensity"),
            format!("{} is not a non-negative finite number", source.intensity),
        ));
    }
    if let Some(range) = source.range {
        check_positive(&format!("{path}.range"), range)?;
    }
    if let PunctualKind::Spot {
        inner_cone_angle,
        outer_cone_angle,
    } = source.kind
    {
        check_finite(
            &format!("{path}.kind.inner_cone_angle"),
            &[inner_cone_angle],
        )?;
        check_finite(
            &format!("{path}.kind.outer_cone_angle"),
            &[outer_cone_angle],
        )?;
    }
    Ok(())
}
