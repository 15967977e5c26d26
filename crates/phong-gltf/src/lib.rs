//! # phong-gltf
//!
//! Imports glTF 2.0 (`.gltf` with external or data-URI buffers and images, `.glb`) into
//! a [`phong_scene::Scene`], with an [`ImportReport`] of everything approximated,
//! clamped, generated or ignored.
//!
//! The `gltf` crate parses and validates the document; buffers, images and accessors are
//! read here, with every offset checked and every resource bounded by [`Limits`]:
//! no input makes the import panic, hang or allocate without bound.
//!
//! Decisions (each tested):
//! - Triangle strips and fans become triangle lists; points and lines are skipped with a
//!   warning (the GL lighting model lights surfaces).
//! - Primitives without normals get flat normals, as the glTF specification requires
//!   (vertices are split per triangle); a degenerate triangle gets a zero normal, which
//!   lights nothing but ambient and emission.
//! - The default scene is imported, else the first; a file without scenes imports every
//!   root node.
//! - URIs may not leave the glTF's folder: absolute paths, `..`, and any scheme other
//!   than `data:` are refused. A missing or undecodable image is a warning: the material
//!   drops that texture. A missing buffer is an error.
//! - Lights that no node places are listed but disabled (they have no position).
//! - A file with animations, skins or morph targets keeps its node hierarchy
//!   ([`phong_scene::pose`]), so that it can be posed; a bad channel or skin is skipped
//!   with a warning and the rest still loads.
//!
//! The import reads like the specification, one module a step: `parse` (JSON to a
//! validated document), `source` (buffers and images), `nodes` (the hierarchy:
//! instances, cameras and where lights are), `material`, `mesh` (through `accessor`;
//! morph targets and skin weights too), `bounds`, [`light`], `animation`, `skin`,
//! `tangents` (MikkTSpace, for normal textures), `extras` (what phong's own export
//! saved, read back), and last the exposure. Only the image decode runs on several threads (a texture takes
//! milliseconds); everything else is sequential.

mod accessor;
mod animation;
mod bounds;
mod error;
mod extras;
pub mod inspect;
mod light;
mod material;
mod mesh;
mod nodes;
mod parse;
mod skin;
mod source;
mod tangents;
pub use source::decode_texture;

use std::path::Path;

use phong_scene::exposure::{Exposure, ExposureUsed};
use phong_scene::mapping::MaterialFit;
use phong_scene::{Bounds, Mesh, Scene, SceneLimits};

pub use error::ImportError;
pub use phong_scene::mapping::light::LightFit;

/// Bounds on what one import may use.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Limits {
    /// Largest file (glTF, GLB or external buffer) read, in bytes.
    pub max_file_bytes: u64,
    /// Largest element count of one accessor.
    pub max_accessor_elements: usize,
    /// Largest image, in texels.
    pub max_image_texels: u64,
    /// Most texels of all a file's images together (each decoded image costs 4 bytes a
    /// texel: this bounds the memory and time a file's textures take).
    pub max_total_image_texels: u64,
    /// Deepest node hierarchy.
    pub max_node_depth: usize,
    /// Most triangles in one primitive after conversion.
    pub max_primitive_triangles: usize,
    /// Bytes the converted geometry may take beyond twice the bytes of the file's
    /// buffers (a file's real data may convert to about twice its size; what it only
    /// claims, such as accessors of zeros without a buffer view, may not).
    pub max_geometry_bytes: u64,
    /// Most lights, instances and drawn triangles: what every scene must keep to
    /// (counted before the node hierarchy is expanded).
    pub scene: SceneLimits,
}

impl Default for Limits {
    fn default() -> Self {
        Self {
            max_file_bytes: 2 << 30,
            max_accessor_elements: 1 << 27,
            max_image_texels: 1 << 26,
            max_total_image_texels: 1 << 27,
            max_node_depth: 512,
            max_primitive_triangles: 1 << 26,
            max_geometry_bytes: 1 << 27,
            scene: SceneLimits::DEFAULT,
        }
    }
}

/// Options of an import.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ImportOptions {
    /// GL light colour per candela (point, spot) or lux (directional): chosen from the
    /// scene's lights by default ([`phong_scene::exposure`]).
    pub exposure: Exposure,
    /// Give every imported light `Falloff::Gltf` (KHR's exact range window and smooth
    /// cone) instead of the fitted GL terms.
    pub gltf_falloff: bool,
    /// What lit materials' GL terms are fitted to (the displayed colour by default).
    pub material_fit: MaterialFit,
    /// Resource bounds.
    pub limits: Limits,
}

impl Default for ImportOptions {
    fn default() -> Self {
        Self {
            exposure: Exposure::Auto,
            gltf_falloff: false,
            material_fit: MaterialFit::Displayed,
            limits: Limits::default(),
        }
    }
}

/// Everything the import approximated, clamped, generated or ignored.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ImportReport {
    /// One line per issue, naming the element.
    pub warnings: Vec<String>,
    /// Per scene light (same order as `Scene::lights`), its fit errors.
    pub light_fits: Vec<LightFit>,
    /// The exposure the scene's lights were given, and why.
    pub exposure: ExposureUsed,
    /// Every file the import read or names: the scene's own file first (for a file
    /// import), then the buffers and images beside it. Outputs must not write over any.
    pub files_read: Vec<std::path::PathBuf>,
}

/// A scene and its report.
#[derive(Clone, Debug, PartialEq)]
pub struct Import {
    /// The scene.
    pub scene: Scene,
    /// The report.
    pub report: ImportReport,
}

/// Extensions phong implements (accepted in `extensionsRequired`).
pub const SUPPORTED_EXTENSIONS: &[&str] = &[
    "KHR_animation_pointer",
    "KHR_lights_punctual",
    "KHR_materials_emissive_strength",
    "KHR_materials_pbrSpecularGlossiness",
    "KHR_materials_unlit",
    "KHR_texture_transform",
    "KHR_mesh_quantization",
];

/// Imports a `.gltf` or `.glb` file; relative URIs resolve against its folder.
pub fn import_file(path: &Path, options: &ImportOptions) -> Result<Import, ImportError> {
    let base = path
        .parent()
        .map_or_else(|| Path::new(".").to_path_buf(), Path::to_path_buf);
    let bytes = source::read_file_bounded(path, options.limits.max_file_bytes)?;
    let mut import = import_slice(&bytes, Some(&base), options)?;
    import.report.files_read.insert(0, path.to_path_buf());
    Ok(import)
}

/// Opens a scene file: a phong scene `.json` (as `phong convert` and the viewer write it),
/// or else glTF / GLB through [`import_file`]. A scene JSON is checked with
/// [`Scene::validate`] against `options.limits.scene`; its report has no warnings; it
/// keeps the exposure it was saved at unless `options` give one.
pub fn open_scene(path: &Path, options: &ImportOptions) -> Result<Import, ImportError> {
    let is_json = path
        .extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| e.eq_ignore_ascii_case("json"));
    if !is_json {
        return import_file(path, options);
    }
    let bytes = source::read_file_bounded(path, options.limits.max_file_bytes)?;
    let text = String::from_utf8(bytes).map_err(|e| ImportError::SceneJson {
        path: path.to_path_buf(),
        reason: format!("not UTF-8 text: {e}"),
    })?;
    let invalid = |reason: String| ImportError::SceneJson {
        path: path.to_path_buf(),
        reason,
    };
    let mut scene = Scene::from_json(&text).map_err(|e| invalid(e.to_string()))?;
    scene
        .validate(&options.limits.scene)
        .map_err(|e| invalid(e.to_string()))?;
    let exposure = phong_scene::exposure::expose(&mut scene, options.exposure, true);
    Ok(Import {
        scene,
        report: ImportReport {
            exposure,
            files_read: vec![path.to_path_buf()],
            ..ImportReport::default()
        },
    })
}

/// Imports glTF or GLB bytes; `base` is the folder relative URIs resolve against
/// (`None` refuses every external URI).
pub fn import_slice(
    bytes: &[u8],
    base: Option<&Path>,
    options: &ImportOptions,
) -> Result<Import, ImportError> {
    let (json, blob) = split_container(bytes)?;
    let mut warnings = Vec::new();
    let parsed = parse::parse_json(json, &mut warnings)?;
    import_document(&parsed, blob, warnings, base, options)
}

/// A GLB's JSON and binary chunks, or the whole of a `.gltf`'s bytes as its JSON.
fn split_container(bytes: &[u8]) -> Result<(&[u8], Option<&[u8]>), ImportError> {
    if bytes.starts_with(b"glTF") {
        source::split_glb(bytes)
    } else {
        Ok((bytes, None))
    }
}

/// The import of a parsed document whose GLB binary chunk, if any, is `blob`; `warnings`
/// are the parse's.
fn import_document(
    parsed: &parse::Parsed,
    blob: Option<&[u8]>,
    warnings: Vec<String>,
    base: Option<&Path>,
    options: &ImportOptions,
) -> Result<Import, ImportError> {
    let document = &parsed.document;
    let mut report = ImportReport {
        warnings,
        files_read: source::referenced_files(document, base),
        ..ImportReport::default()
    };
    let not_imported = ignored_extensions(document);
    report.warnings.extend(not_imported.iter().cloned());
    let buffers = source::load_buffers(document, blob, base, &options.limits);
    let (images, image_facts) = source::load_images(
        document,
        &buffers,
        base,
        &options.limits,
        &mut report.warnings,
    );
    let mut scene = Scene {
        images,
        ..Scene::default()
    };
    // Every camera and light of the file, placed ones updated by the traversal below.
    // These come before the materials and meshes, since the meshes' world bounds need
    // the instances, but their warnings are reported after those of the meshes.
    let mut placement_warnings = Vec::new();
    scene.cameras = document
        .cameras()
        .map(|c| nodes::convert_camera(document, &c, &mut placement_warnings))
        .collect();
    let sources = light::sources(document);
    if sources.len() > options.limits.scene.max_lights {
        return Err(ImportError::Limit {
            what: "the light count".to_owned(),
            value: sources.len() as u64,
            limit: options.limits.scene.max_lights as u64,
        });
    }
    let light_placement = nodes::place(
        document,
        &mut scene,
        sources.len(),
        keeps_hierarchy(parsed),
        &options.limits,
        &mut placement_warnings,
    )?;
    scene.materials = document
        .materials()
        .map(|m| material::convert(&m, &image_facts, options.material_fit, &mut report.warnings))
        .collect();
    report.warnings.extend(unused_images(&scene));
    let (meshes, bounds, unreadable) =
        convert_meshes(document, &buffers, &scene, options, &mut report.warnings);
    scene.meshes = meshes;
    report.warnings.extend(placement_warnings);
    for (mesh, error) in unreadable {
        if scene.instances.iter().any(|i| i.mesh == mesh) {
            return Err(error);
        }
        report.warnings.push(format!(
            "mesh {mesh} is not drawn by the scene and cannot be read: {error}"
        ));
    }
    // The lights are made at the exposure the file was saved at (1 for other files), so
    // that GL values phong saved and fresh ones agree; the chosen one is applied last.
    let saved_exposure = extras::saved_exposure(document, &mut report.warnings);
    scene.exposure = saved_exposure.unwrap_or(1.0);
    for (i, (source, placement)) in sources.into_iter().zip(light_placement).enumerate() {
        let (light, fit) = light::scene_light(
            i,
            source,
            placement,
            scene.exposure,
            options,
            &mut report.warnings,
        );
        scene.lights.push(light);
        report.light_fits.push(fit);
    }
    scene.animations = animation::convert(
        parsed.taken_out.animations.as_ref(),
        document,
        &buffers,
        &options.limits,
        &mut report.warnings,
    );
    tangents::add_missing(&mut scene, &mut report.warnings);
    for (i, m) in scene.materials.iter().enumerate() {
        if let Some(n) = m.shininess_unclamped {
            report.warnings.push(format!(
                "material {i}: shininess {n:.1} from its roughness clamped to OpenGL's 128"
            ));
        }
    }
    for (mi, mesh) in scene.meshes.iter().enumerate() {
        for (pi, p) in mesh.primitives.iter().enumerate() {
            if p.generated_normals {
                report.warnings.push(format!(
                    "mesh {mi} primitive {pi}: no normals, flat normals generated"
                ));
            }
        }
    }
    skin::convert(
        &parsed.taken_out,
        document,
        &buffers,
        options.limits.max_accessor_elements,
        &mut scene,
        &mut report.warnings,
    );
    scene.bounds = if scene.deforms() {
        bounds::undeformed_bounds(&scene)
    } else {
        bounds
    };
    if scene.animations.is_empty() && !scene.deforms() {
        // Nothing moves or deforms: no hierarchy, and no skin (none is applied).
        scene.hierarchy = None;
        scene.skins.clear();
    } else {
        // Frames and grounds the whole of every animation and the deformed rest pose,
        // not only the meshes as the file gives them.
        let mut more = scene.animated_bounds();
        if let Some(rest) = scene.rest_pose() {
            let deformed = scene.deformed_bounds(&rest);
            if !deformed.is_empty() {
                more.add(deformed.min);
                more.add(deformed.max);
            }
        }
        if !more.is_empty() {
            scene.bounds.add(more.min);
            scene.bounds.add(more.max);
        }
    }
    scene.shadow_plane = extras::saved_shadow_plane(document, &mut report.warnings)
        .unwrap_or_else(|| scene.bounds.ground_plane());
    scene.light_model = extras::saved_light_model(document, &mut report.warnings);
    // What an earlier conversion could not carry is still missing from this file.
    scene.not_imported =
        extras::phong_extra::<Vec<String>>(&document.as_json().extras, "not_carried")
            .unwrap_or_default();
    scene.not_imported.extend(not_imported);
    report.exposure =
        phong_scene::exposure::expose(&mut scene, options.exposure, saved_exposure.is_some());
    // What the import built keeps the rules a scene file is checked against; a break
    // here (node scales that take positions past f32) is the file's, named as such.
    scene.validate(&options.limits.scene)?;
    Ok(Import { scene, report })
}

/// Whether the scene keeps its node hierarchy: a file with animations, skins or morph
/// targets, which move or deform what the nodes place.
fn keeps_hierarchy(parsed: &parse::Parsed) -> bool {
    parsed.taken_out.animations.is_some()
        || parsed.taken_out.skins.is_some()
        || parsed
            .document
            .meshes()
            .any(|m| m.primitives().any(|p| p.morph_targets().len() > 0))
}

/// A warning for each decoded image that no material uses (decoded for nothing; often a
/// texture the exporter left behind).
fn unused_images(scene: &Scene) -> Vec<String> {
    let mut used = vec![false; scene.images.len()];
    for m in &scene.materials {
        let t = &m.textures;
        for texture in [
            &t.base_color,
            &t.emissive,
            &t.metallic_roughness,
            &t.normal,
            &t.occlusion,
        ]
        .into_iter()
        .flatten()
        {
            if let Some(slot) = used.get_mut(texture.image) {
                *slot = true;
            }
        }
    }
    used.iter()
        .enumerate()
        .filter(|(_, used)| !**used)
        .map(|(i, _)| {
            let name = scene.images[i].name.as_deref().unwrap_or("unnamed");
            format!("image {i} ({name}) is used by no material")
        })
        .collect()
}

/// One warning per extension the file uses that phong does not implement, naming the
/// materials that carry it (`extensionsUsed`, and any material extension not listed
/// there).
fn ignored_extensions(document: &gltf::Document) -> Vec<String> {
    let mut materials_of = std::collections::BTreeMap::<String, Vec<String>>::new();
    for name in document
        .extensions_used()
        .filter(|e| !SUPPORTED_EXTENSIONS.contains(e))
    {
        materials_of.entry(name.to_owned()).or_default();
    }
    for m in document.materials() {
        let label = match m.name() {
            Some(name) => format!("{} \"{name}\"", m.index().unwrap_or(0)),
            None => m.index().unwrap_or(0).to_string(),
        };
        for key in m.extensions().into_iter().flat_map(|e| e.keys()) {
            if !material::MAPPED.contains(&key.as_str()) {
                materials_of
                    .entry(key.clone())
                    .or_default()
                    .push(label.clone());
            }
        }
    }
    materials_of
        .into_iter()
        .map(|(extension, materials)| match materials.len() {
            0 => format!("ignored extension {extension} (not implemented)"),
            1 => format!(
                "ignored extension {extension}, in material {}",
                materials[0]
            ),
            n => format!(
                "ignored extension {extension}, in {n} materials: {}",
                materials.join(", ")
            ),
        })
        .collect()
}

/// A mesh that could not be read, and why (an error only if the scene draws it).
type Unreadable = (usize, ImportError);

/// Every mesh of the file (an unreadable one empty, and listed), and the world bounds of
/// what the scene's instances draw of them.
fn convert_meshes(
    document: &gltf::Document,
    buffers: &accessor::Buffers<'_>,
    scene: &Scene,
    options: &ImportOptions,
    warnings: &mut Vec<String>,
) -> (Vec<Mesh>, Bounds, Vec<Unreadable>) {
    let mut meshes = Vec::with_capacity(document.meshes().len());
    let mut bounds = Bounds::EMPTY;
    let mut unreadable = Vec::new();
    let held = accessor::held_bytes(buffers);
    let mut budget = mesh::GeometryBudget::new(
        options
            .limits
            .max_geometry_bytes
            .saturating_add(held.saturating_mul(2)),
    );
    let mut reader =
        mesh::VertexReader::new(document, buffers, options.limits.max_accessor_elements);
    for mesh in document.meshes() {
        let index = mesh.index();
        match mesh::convert_mesh(&mesh, &mut reader, &options.limits, &mut budget, warnings) {
            Ok(mesh) => {
                // Each primitive holds only the vertices it draws.
                let used = vec![mesh::UsedVertices::All; mesh.primitives.len()];
                let placements: Vec<glam::Mat4> = scene
                    .instances
                    .iter()
                    .filter(|i| i.mesh == index)
                    .map(|i| i.world_from_local)
                    .collect();
                if let Some(b) = bounds::instances_bounds(&mesh, &used, &placements) {
                    bounds.add(b.min);
                    bounds.add(b.max);
                }
                meshes.push(mesh);
            }
            Err(e) => {
                meshes.push(Mesh::default());
                unreadable.push((index, e));
            }
        }
    }
    (meshes, bounds, unreadable)
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec4;

    /// A material with a metallic-roughness texture is mapped at its factors times the
    /// texture's mean blue (metallic) and green (roughness), the means taken of the
    /// decoded image the scene holds: FlightHelmet's textured materials.
    #[test]
    fn metallic_roughness_textures_map_at_their_mean() {
        let Some(shared) = phong_test_support::shared_dir("the metallic-roughness texture means")
        else {
            return;
        };
        let file = shared.join("gltf/real/FlightHelmet/FlightHelmet.gltf");
        let import = import_file(&file, &ImportOptions::default()).expect("imports");
        let mut checked = 0;
        for (i, m) in import.scene.materials.iter().enumerate() {
            let Some(texture) = m.textures.metallic_roughness else {
                continue;
            };
            let phong_scene::MaterialSource::MetallicRoughness {
                base_color,
                metallic,
                roughness,
                ..
            } = m.source
            else {
                panic!("material {i}: not metallic-roughness");
            };
            let (g, b) = material::mean_green_blue(&import.scene.images[texture.image].rgba8);
            let (metallic, roughness) = (metallic * b, roughness * g);
            let expected = format!(
                "material {i}: GL values use the mean of its metallic-roughness texture (metallic {metallic:.3}, roughness {roughness:.3})"
            );
            assert!(import.report.warnings.contains(&expected), "{expected}");
            let base = Vec4::from(base_color).truncate();
            let mapped = phong_scene::mapping::map_metallic_roughness(
                base,
                metallic,
                roughness,
                MaterialFit::Displayed,
            )
            .1;
            assert_eq!(m.mapping_error, Some(mapped), "material {i}");
            // The mean's GL material is displayable, as every default mapping is.
            for colour in [
                m.phong.front.ambient,
                m.phong.front.diffuse,
                m.phong.front.specular,
            ] {
                let c = colour.truncate();
                assert!(
                    c.min_element() >= 0.0 && c.max_element() <= 1.0,
                    "material {i}: {c}"
                );
            }
            checked += 1;
        }
        assert!(checked >= 3, "only {checked} textured materials");
    }
}
