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

mod accessor;
mod error;
pub mod inspect;
mod json;
pub mod light;
mod material;
mod share;
mod source;
pub use source::decode_texture;

use std::collections::HashSet;
use std::path::Path;

use glam::{Mat3, Mat4, Vec3, Vec4};
use phong_scene::{
    Bounds, Camera, Instance, Mesh, Primitive, Projection, PunctualKind, PunctualSource, Scene,
    SceneLight,
};

pub use error::ImportError;
pub use light::LightFit;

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
    /// Most lights.
    pub max_lights: usize,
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
            max_lights: 4096,
        }
    }
}

/// Options of an import.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ImportOptions {
    /// GL light colour per candela (point, spot) or lux (directional): see [`light`].
    pub exposure: f32,
    /// Give every imported light `Falloff::Gltf` (KHR's exact range window and smooth
    /// cone) instead of the fitted GL terms.
    pub gltf_falloff: bool,
    /// Resource bounds.
    pub limits: Limits,
}

impl Default for ImportOptions {
    fn default() -> Self {
        Self {
            exposure: 1.0,
            gltf_falloff: false,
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
    "KHR_lights_punctual",
    "KHR_materials_emissive_strength",
    "KHR_materials_pbrSpecularGlossiness",
    "KHR_materials_unlit",
    "KHR_texture_transform",
    "KHR_mesh_quantization",
];

/// Imports a `.gltf` or `.glb` file; relative URIs resolve against its folder.
///
/// A large GLB (over a MiB after its JSON) has its JSON chunk read first and parsed while
/// a helper thread (one for the process, started by the first import that needs it)
/// reads the whole file; the result is the same as [`import_slice`] of the file's bytes.
pub fn import_file(path: &Path, options: &ImportOptions) -> Result<Import, ImportError> {
    let limit = options.limits.max_file_bytes;
    let base = path
        .parent()
        .map_or_else(|| Path::new(".").to_path_buf(), Path::to_path_buf);
    // The helper thread reads the file while this thread parses, then shares the
    // conversion (see `convert_materials_and_meshes`). It is asked for only where it
    // takes part, so that a file read whole does not start its thread (and allocator
    // arena).
    let ahead =
        source::read_glb_json_ahead(path, limit).filter(|_| share::helper_thread().is_some());
    let Some(json) = ahead else {
        let bytes = source::read_file_bounded(path, limit)?;
        return import_owned(bytes, Some(&base), options);
    };
    // After the read, until the parse is done, the helper maps the materials it finds in
    // the JSON ahead of the parse (see `material::prefill_mappings`). Should the helper
    // not come to the read by the end of the parse, this thread reads the file itself.
    let read = share::SharedTasks::offer(
        ReadAhead {
            path: path.to_path_buf(),
            limit,
            json,
            parsed: std::sync::atomic::AtomicBool::new(false),
            mappings: std::sync::Mutex::default(),
        },
        1,
        |ahead, _| source::read_file_bounded(&ahead.path, ahead.limit),
        Some(|ahead| material::prefill_mappings(&ahead.json, &ahead.mappings, &ahead.parsed)),
        true,
    );
    let ahead = read.input();
    let mut warnings = Vec::new();
    let parsed_ahead = parse_json(&ahead.json, &mut warnings);
    ahead
        .parsed
        .store(true, std::sync::atomic::Ordering::Relaxed);
    let read_whole = read.finish().pop().expect("one task");
    let mappings = std::mem::take(
        &mut *ahead
            .mappings
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner),
    );
    let bytes = bytes::Bytes::from(read_whole?);
    // The container's errors come first, as in `import_slice`.
    let (json, blob) = source::split_glb(&bytes)?;
    let document = if json == ahead.json.as_slice() {
        parsed_ahead?
    } else {
        // The file changed between the two reads: the bytes read whole are the ones used.
        warnings.clear();
        parse_json(json, &mut warnings)?
    };
    let blob = blob.map(|b| bytes.slice_ref(b));
    import_document(document, blob, warnings, Some(&base), options, mappings)
}

/// What reading a GLB whole while its JSON is parsed shares with the helper thread.
struct ReadAhead {
    path: std::path::PathBuf,
    limit: u64,
    /// The JSON chunk, read ahead.
    json: Vec<u8>,
    /// Set once the JSON is parsed: the helper's material mappings stop.
    parsed: std::sync::atomic::AtomicBool,
    /// The mappings the helper made ahead of the parse.
    mappings: std::sync::Mutex<material::MappingCache>,
}

/// Opens a scene file: a phong scene `.json` (as `phong convert` and the viewer write it),
/// or else glTF / GLB through [`import_file`]. A scene JSON has no import report.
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
    let scene = Scene::from_json(&text).map_err(|e| ImportError::SceneJson {
        path: path.to_path_buf(),
        reason: e.to_string(),
    })?;
    Ok(Import {
        scene,
        report: ImportReport::default(),
    })
}

/// Imports glTF or GLB bytes; `base` is the folder relative URIs resolve against
/// (`None` refuses every external URI). A GLB's binary chunk is copied (the import shares
/// its buffers with a helper thread); [`import_file`] reads a file without that copy.
pub fn import_slice(
    bytes: &[u8],
    base: Option<&Path>,
    options: &ImportOptions,
) -> Result<Import, ImportError> {
    let (json, blob) = split_container(bytes)?;
    import_json(json, blob.map(bytes::Bytes::copy_from_slice), base, options)
}

/// [`import_slice`] of bytes this import owns, whose binary chunk it shares uncopied.
fn import_owned(
    bytes: Vec<u8>,
    base: Option<&Path>,
    options: &ImportOptions,
) -> Result<Import, ImportError> {
    let bytes = bytes::Bytes::from(bytes);
    let (json, blob) = split_container(&bytes)?;
    import_json(json, blob.map(|b| bytes.slice_ref(b)), base, options)
}

/// A GLB's JSON and binary chunks, or the whole of a `.gltf`'s bytes as its JSON.
fn split_container(bytes: &[u8]) -> Result<(&[u8], Option<&[u8]>), ImportError> {
    if bytes.starts_with(b"glTF") {
        source::split_glb(bytes)
    } else {
        Ok((bytes, None))
    }
}

/// The import of glTF JSON and the GLB binary chunk, if any, that came with it.
fn import_json(
    json: &[u8],
    blob: Option<bytes::Bytes>,
    base: Option<&Path>,
    options: &ImportOptions,
) -> Result<Import, ImportError> {
    let mut warnings = Vec::new();
    let document = parse_json(json, &mut warnings)?;
    import_document(
        document,
        blob,
        warnings,
        base,
        options,
        material::MappingCache::new(),
    )
}

/// The import of a parsed document whose GLB binary chunk, if any, is `blob`; `warnings`
/// are the parse's; `mappings`, material mappings already made (see
/// `material::prefill_mappings`).
fn import_document(
    document: gltf::Document,
    blob: Option<bytes::Bytes>,
    warnings: Vec<String>,
    base: Option<&Path>,
    options: &ImportOptions,
    mappings: material::MappingCache,
) -> Result<Import, ImportError> {
    let document = std::sync::Arc::new(document);
    let mut report = ImportReport {
        warnings,
        ..ImportReport::default()
    };
    let ignored: Vec<&str> = document
        .extensions_used()
        .filter(|e| !SUPPORTED_EXTENSIONS.contains(e))
        .collect();
    if !ignored.is_empty() {
        report
            .warnings
            .push(format!("ignored extensions: {}", ignored.join(", ")));
    }
    let buffers = source::load_buffers(&document, blob.as_ref(), base, &options.limits);
    let (images, image_facts) = source::load_images(
        &document,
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
        .map(|c| convert_camera(&document, &c, &mut placement_warnings))
        .collect();
    let sources: Vec<(Option<String>, PunctualSource, Option<phong_core::Light>)> = document
        .lights()
        .map(|lights| {
            lights
                .map(|l| {
                    (
                        l.name().map(str::to_owned),
                        punctual_source(&l),
                        phong_extra(l.extras(), "gl"),
                    )
                })
                .collect()
        })
        .unwrap_or_default();
    if sources.len() > options.limits.max_lights {
        return Err(ImportError::Limit {
            what: "the light count".to_owned(),
            value: sources.len() as u64,
            limit: options.limits.max_lights as u64,
        });
    }
    let mut light_placement: Vec<Option<Mat4>> = vec![None; sources.len()];
    let roots: Vec<gltf::Node<'_>> = match document
        .default_scene()
        .or_else(|| document.scenes().next())
    {
        Some(s) => s.nodes().collect(),
        None => {
            let children: HashSet<usize> = document
                .nodes()
                .flat_map(|n| n.children().map(|c| c.index()))
                .collect();
            document
                .nodes()
                .filter(|n| !children.contains(&n.index()))
                .collect()
        }
    };
    let mut visiting = HashSet::new();
    for root in roots {
        visit(
            &root,
            Mat4::IDENTITY,
            0,
            &mut visiting,
            &mut scene,
            &mut light_placement,
            &options.limits,
            &mut placement_warnings,
        )?;
    }
    let converted = convert_materials_and_meshes(ConvertInput::new(
        &document,
        buffers,
        &scene,
        image_facts,
        options,
        mappings,
    ));
    scene.materials = converted.materials;
    report.warnings.extend(converted.warnings);
    report.warnings.extend(placement_warnings);
    scene.meshes = converted.meshes;
    for (mesh, error) in converted.mesh_errors {
        if scene.instances.iter().any(|i| i.mesh == mesh) {
            return Err(error);
        }
        report.warnings.push(format!(
            "mesh {mesh} is not drawn by the scene and cannot be read: {error}"
        ));
    }
    for (i, ((name, source, saved), placement)) in
        sources.into_iter().zip(light_placement).enumerate()
    {
        if placement.is_none() {
            report.warnings.push(format!(
                "light {i}: no node places it; it is listed but disabled"
            ));
        }
        let (mut gl, fit) = light::gl_light(
            &source,
            placement.unwrap_or(Mat4::IDENTITY),
            options.exposure,
        );
        if options.gltf_falloff && !gl.is_directional() {
            let inner_cone = match source.kind {
                PunctualKind::Spot {
                    inner_cone_angle, ..
                } => inner_cone_angle
                    .to_degrees()
                    .clamp(0.0, gl.spot_cutoff.min(90.0)),
                _ => 0.0,
            };
            gl.falloff = phong_core::Falloff::Gltf {
                range: source.range.filter(|r| *r > 0.0),
                inner_cone,
            };
        }
        // GL values saved by phong (possibly edited) win over the mapping, when legal.
        if let Some(saved) = saved {
            match saved.validate() {
                Ok(()) => gl = saved,
                Err(e) => report
                    .warnings
                    .push(format!("light {i}: saved GL values ignored: {e}")),
            }
        }
        if let Some(range) = source.range {
            report.warnings.push(format!(
                "light {i}: range {range} has no GL form; the light is culled beyond it (falloff error over [0, range]: max {:.3}, RMS {:.3})",
                fit.range_max, fit.range_rms
            ));
        }
        scene.lights.push(SceneLight {
            name,
            gl,
            range: source.range,
            source: Some(source),
            enabled: placement.is_some(),
        });
        report.light_fits.push(fit);
    }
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
    scene.bounds = converted.bounds;
    scene.shadow_plane = scene.bounds.ground_plane();
    Ok(Import { scene, report })
}

/// What [`convert_materials_and_meshes`] gives.
struct Converted {
    materials: Vec<phong_scene::SceneMaterial>,
    meshes: Vec<Mesh>,
    /// The world bounds of every instance's used vertices.
    bounds: Bounds,
    /// Meshes that could not be read (an error only if the scene draws them).
    mesh_errors: Vec<(usize, ImportError)>,
    /// The materials' warnings, then the meshes', in file order.
    warnings: Vec<String>,
}

/// Scenes whose meshes have at least this many vertices in all, or that have several
/// materials, share the conversion with the helper thread; smaller ones are not worth
/// waking it (about 20 us on the 2-vCPU benchmark machines).
const PARALLEL_MIN_VERTICES: usize = 10_000;

/// What converting the materials and meshes reads, owned, so that the helper thread can
/// share the work without borrowing from the importing thread (see [`share`]).
struct ConvertInput {
    document: std::sync::Arc<gltf::Document>,
    buffers: Vec<Result<bytes::Bytes, String>>,
    images: material::ImageFacts,
    limits: Limits,
    /// Material mappings, shared by both threads' materials.
    mappings: std::sync::Mutex<material::MappingCache>,
    /// Mesh indices, largest first, so that the last mesh either thread takes is a small
    /// one.
    mesh_order: Vec<usize>,
    /// Per mesh, the world transforms of its instances (for the world bounds).
    placements: Vec<Vec<Mat4>>,
    /// Whether the work is worth sharing with the helper thread.
    parallel: bool,
}

impl ConvertInput {
    fn new(
        document: &std::sync::Arc<gltf::Document>,
        buffers: Vec<Result<bytes::Bytes, String>>,
        scene: &Scene,
        images: material::ImageFacts,
        options: &ImportOptions,
        mappings: material::MappingCache,
    ) -> Self {
        let mut placements: Vec<Vec<Mat4>> = vec![Vec::new(); document.meshes().len()];
        for instance in &scene.instances {
            if let Some(list) = placements.get_mut(instance.mesh) {
                list.push(instance.world_from_local);
            }
        }
        // A mesh's work, about: its indices (read and marked), its vertices (read) and
        // the vertices again per instance (the bounds).
        let count = |p: &gltf::Primitive<'_>, semantic| p.get(&semantic).map_or(0, |a| a.count());
        let work: Vec<usize> = document
            .meshes()
            .zip(&placements)
            .map(|(m, instances)| {
                m.primitives()
                    .map(|p| {
                        let vertices = count(&p, gltf::mesh::Semantic::Positions);
                        let indices = p.indices().map_or(vertices, |a| a.count());
                        indices + vertices * (1 + instances.len())
                    })
                    .sum()
            })
            .collect();
        let vertices: usize = document
            .meshes()
            .flat_map(|m| m.primitives())
            .map(|p| count(&p, gltf::mesh::Semantic::Positions))
            .sum();
        let mut mesh_order: Vec<usize> = (0..work.len()).collect();
        mesh_order.sort_by_key(|&i| std::cmp::Reverse(work[i]));
        Self {
            document: std::sync::Arc::clone(document),
            buffers,
            images,
            limits: options.limits,
            mappings: std::sync::Mutex::new(mappings),
            mesh_order,
            placements,
            parallel: vertices >= PARALLEL_MIN_VERTICES || document.materials().len() > 1,
        }
    }

    /// The number of tasks: every material, then every mesh.
    fn tasks(&self) -> usize {
        self.document.materials().len() + self.mesh_order.len()
    }

    /// Task `k`: material `k` (file order), then the meshes, largest first, each followed
    /// at once by the world bounds of its instances (its vertices still in the cache).
    fn run(&self, k: usize) -> ConvertedPiece {
        let mut warnings = Vec::new();
        let materials = self.document.materials().len();
        if k < materials {
            let material = self.document.materials().nth(k).expect("a material task");
            let converted =
                material::convert(&material, &self.images, &self.mappings, &mut warnings);
            return ConvertedPiece::Material(Box::new(converted), warnings);
        }
        let i = self.mesh_order[k - materials];
        let mesh = self.document.meshes().nth(i).expect("a mesh task");
        let result =
            convert_mesh(&mesh, &self.buffers, &self.limits, &mut warnings).map(|(mesh, used)| {
                let bounds = instances_bounds(&mesh, &used, &self.placements[i]);
                (mesh, bounds)
            });
        ConvertedPiece::Mesh(i, result, warnings)
    }
}

/// One task's result in [`convert_materials_and_meshes`], with its warnings.
enum ConvertedPiece {
    Material(Box<phong_scene::SceneMaterial>, Vec<String>),
    Mesh(
        usize,
        Result<(Mesh, Option<Bounds>), ImportError>,
        Vec<String>,
    ),
}

/// Maps the materials and converts the meshes. On large scenes the helper thread takes
/// part ([`share::SharedTasks`]): the materials first (their BRDF fits are pure
/// arithmetic), then the meshes, largest first, from the same list as this thread, so
/// that neither waits long for the other; results and warnings are put back in file
/// order.
fn convert_materials_and_meshes(input: ConvertInput) -> Converted {
    let (tasks, parallel) = (input.tasks(), input.parallel);
    let pieces =
        share::SharedTasks::offer(input, tasks, ConvertInput::run, None, parallel).finish();
    let mut converted = Converted {
        materials: Vec::new(),
        meshes: Vec::new(),
        bounds: Bounds::EMPTY,
        mesh_errors: Vec::new(),
        warnings: Vec::new(),
    };
    let mut meshes = Vec::new();
    for piece in pieces {
        match piece {
            ConvertedPiece::Material(material, warnings) => {
                converted.materials.push(*material);
                converted.warnings.extend(warnings);
            }
            ConvertedPiece::Mesh(i, result, warnings) => meshes.push((i, result, warnings)),
        }
    }
    meshes.sort_unstable_by_key(|(i, ..)| *i);
    converted.meshes.reserve_exact(meshes.len());
    for (i, result, warnings) in meshes {
        converted.warnings.extend(warnings);
        match result {
            Ok((mesh, bounds)) => {
                converted.meshes.push(mesh);
                if let Some(b) = bounds {
                    converted.bounds.add(b.min);
                    converted.bounds.add(b.max);
                }
            }
            Err(e) => {
                converted.meshes.push(Mesh::default());
                converted.mesh_errors.push((i, e));
            }
        }
    }
    converted
}

/// Parses glTF JSON (a GLB's JSON chunk or a whole `.gltf` file) into a validated
/// document. Animations and skins are dropped before the `gltf` crate
/// sees them: phong draws the rest pose, and the crate rejects animation channels
/// without a `node` (which KHR_animation_pointer allows).
fn parse_json(json: &[u8], warnings: &mut Vec<String>) -> Result<gltf::Document, ImportError> {
    let root = match clean_root(json) {
        Some(root) => root,
        None => fixed_root(json, warnings)?,
    };
    validate_root(root)
}

/// The typed root of glTF JSON that needs none of [`fixed_root`]'s repairs or checks (the
/// usual file), parsed straight from the text (see [`json`]); `None` for anything else, which
/// [`fixed_root`] then handles (and words the errors of) as before. Saves building a
/// `serde_json::Value` tree of the whole JSON first.
fn clean_root(json: &[u8]) -> Option<gltf::json::Root> {
    let root = json::typed_root(json)?;
    let accessors = root.accessors.len();
    let known = |i: &gltf::json::Index<gltf::json::Accessor>| i.value() < accessors;
    let clean = root
        .extensions_required
        .iter()
        .all(|e| SUPPORTED_EXTENSIONS.contains(&e.as_str()) && e != "KHR_mesh_quantization")
        && root.animations.is_empty()
        && root.skins.is_empty()
        && root.nodes.iter().all(|n| n.skin.is_none())
        && root.meshes.iter().flat_map(|m| &m.primitives).all(|p| {
            p.attributes
                .contains_key(&gltf::json::validation::Checked::Valid(
                    gltf::json::mesh::Semantic::Positions,
                ))
                && p.attributes.values().all(known)
                && p.indices.as_ref().is_none_or(known)
                && p.targets.iter().flatten().all(|t| {
                    [&t.positions, &t.normals, &t.tangents]
                        .into_iter()
                        .flatten()
                        .all(known)
                })
        })
        && check_node_graph(
            &root
                .nodes
                .iter()
                .map(|n| n.children.iter().flatten().map(|c| c.value()).collect())
                .collect::<Vec<Vec<usize>>>(),
        )
        .is_ok();
    clean.then_some(root)
}

/// The typed root of glTF JSON after the repairs glTF allows but the `gltf` crate does
/// not (with a warning for each) and the checks that keep its validation from
/// panicking, through a `serde_json::Value` tree.
fn fixed_root(json: &[u8], warnings: &mut Vec<String>) -> Result<gltf::json::Root, ImportError> {
    let parse_error = |e: &dyn std::fmt::Display| ImportError::Parse(e.to_string());
    let mut value: serde_json::Value = serde_json::from_slice(json).map_err(|e| parse_error(&e))?;
    if let Some(root) = value.as_object_mut() {
        if let Some(required) = root
            .get_mut("extensionsRequired")
            .and_then(serde_json::Value::as_array_mut)
        {
            for ext in required.iter() {
                let name = ext.as_str().unwrap_or_default();
                if !SUPPORTED_EXTENSIONS.contains(&name) {
                    return Err(ImportError::UnsupportedExtension(name.to_owned()));
                }
            }
            // Implemented here but unknown to the `gltf` crate, whose validation would
            // refuse it as required.
            required.retain(|e| e.as_str() != Some("KHR_mesh_quantization"));
        }
        // glTF allows a scene without `nodes`; the crate requires the field.
        if let Some(scenes) = root
            .get_mut("scenes")
            .and_then(serde_json::Value::as_array_mut)
        {
            for scene in scenes
                .iter_mut()
                .filter_map(serde_json::Value::as_object_mut)
            {
                scene
                    .entry("nodes")
                    .or_insert_with(|| serde_json::Value::Array(Vec::new()));
            }
        }
        // Primitives without POSITION draw nothing; the crate refuses them.
        if let Some(meshes) = root
            .get_mut("meshes")
            .and_then(serde_json::Value::as_array_mut)
        {
            for (m, mesh) in meshes.iter_mut().enumerate() {
                if let Some(primitives) = mesh
                    .get_mut("primitives")
                    .and_then(serde_json::Value::as_array_mut)
                {
                    let before = primitives.len();
                    primitives.retain(|p| {
                        p.get("attributes")
                            .and_then(|a| a.get("POSITION"))
                            .is_some()
                    });
                    if primitives.len() < before {
                        warnings.push(format!(
                            "mesh {m}: {} primitive(s) without POSITION dropped",
                            before - primitives.len()
                        ));
                    }
                }
            }
        }
        for key in ["animations", "skins"] {
            if root
                .remove(key)
                .is_some_and(|v| v.as_array().is_some_and(|a| !a.is_empty()))
            {
                warnings.push(format!("{key} ignored: phong draws the rest pose"));
            }
        }
        if let Some(nodes) = root
            .get_mut("nodes")
            .and_then(serde_json::Value::as_array_mut)
        {
            for node in nodes
                .iter_mut()
                .filter_map(serde_json::Value::as_object_mut)
            {
                node.remove("skin");
            }
        }
    }
    check_mesh_references(&value)?;
    check_node_graph(&node_children(&value))?;
    serde_json::from_value(value).map_err(|e| parse_error(&e))
}

/// The `gltf` crate's validation of `root`, and the document it makes.
fn validate_root(root: gltf::json::Root) -> Result<gltf::Document, ImportError> {
    // The crate's validation (what `Document::from_json` runs, called here on the root
    // in place so that the root needs no copy) has panicked on malformed files (an index
    // it did not check first); known cases are rejected above, and any other becomes an
    // error here.
    let mut errors = Vec::new();
    std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        use gltf::json::validation::Validate;
        root.validate(&root, gltf::json::Path::new, &mut |path, error| {
            errors.push((path(), error));
        });
    }))
    .map_err(|_| {
        ImportError::Parse(
            "the glTF validator failed on this file (malformed references)".to_owned(),
        )
    })?;
    // The crate rejects accessors with neither bufferView nor sparse, which glTF defines
    // as zeros (and which the accessor reader here reads as zeros): those findings are
    // dropped, and the document is valid when nothing else remains.
    let remaining: Vec<String> = errors
        .iter()
        .filter(|(path, error)| {
            !(matches!(error, gltf::json::validation::Error::Missing)
                && is_accessor_buffer_view(&path.to_string()))
        })
        .map(|(path, error)| format!("{path}: {error}"))
        .collect();
    if !remaining.is_empty() {
        return Err(ImportError::Parse(format!(
            "invalid glTF: {}",
            remaining.join("; ")
        )));
    }
    Ok(gltf::Document::from_json_without_validation(root))
}

/// Each node's children in glTF JSON (an index that is not a whole number counts as one
/// that does not exist).
fn node_children(value: &serde_json::Value) -> Vec<Vec<usize>> {
    let Some(nodes) = value.get("nodes").and_then(serde_json::Value::as_array) else {
        return Vec::new();
    };
    nodes
        .iter()
        .map(|n| {
            n.get("children")
                .and_then(serde_json::Value::as_array)
                .map(|c| {
                    c.iter()
                        .map(|v| v.as_u64().map_or(usize::MAX, |i| i as usize))
                        .collect()
                })
                .unwrap_or_default()
        })
        .collect()
}

/// Rejects a node graph (each node's `children`) with a cycle anywhere (not only under
/// the scene's roots) or a child index that does not exist.
fn check_node_graph(children: &[Vec<usize>]) -> Result<(), ImportError> {
    // Iterative depth-first search: 0 unvisited, 1 on the current path, 2 done.
    let mut state = vec![0u8; children.len()];
    for start in 0..children.len() {
        if state[start] != 0 {
            continue;
        }
        let mut stack = vec![(start, 0usize)];
        state[start] = 1;
        while let Some(&mut (node, ref mut next)) = stack.last_mut() {
            if let Some(&child) = children[node].get(*next) {
                *next += 1;
                match state.get(child) {
                    None => {
                        return Err(ImportError::Node {
                            node,
                            reason: format!("child {child} does not exist"),
                        });
                    }
                    Some(1) => {
                        return Err(ImportError::Node {
                            node: child,
                            reason: "it is its own ancestor (the node graph has a cycle)"
                                .to_owned(),
                        });
                    }
                    Some(0) => {
                        state[child] = 1;
                        stack.push((child, 0));
                    }
                    Some(_) => {}
                }
            } else {
                state[node] = 2;
                stack.pop();
            }
        }
    }
    Ok(())
}

/// Whether a validation path is `accessors[N].bufferView`.
fn is_accessor_buffer_view(path: &str) -> bool {
    path.strip_prefix("accessors[")
        .and_then(|rest| rest.strip_suffix("].bufferView"))
        .is_some_and(|n| !n.is_empty() && n.bytes().all(|b| b.is_ascii_digit()))
}

/// Rejects primitives whose accessor indices do not exist: the `gltf` crate's validation
/// indexes its accessors with them before checking.
fn check_mesh_references(value: &serde_json::Value) -> Result<(), ImportError> {
    let accessors = value
        .get("accessors")
        .and_then(serde_json::Value::as_array)
        .map_or(0, Vec::len);
    let Some(meshes) = value.get("meshes").and_then(serde_json::Value::as_array) else {
        return Ok(());
    };
    for (m, mesh) in meshes.iter().enumerate() {
        let Some(primitives) = mesh.get("primitives").and_then(serde_json::Value::as_array) else {
            continue;
        };
        for (p, primitive) in primitives.iter().enumerate() {
            let mut refs: Vec<(String, &serde_json::Value)> = Vec::new();
            if let Some(attributes) = primitive
                .get("attributes")
                .and_then(serde_json::Value::as_object)
            {
                refs.extend(
                    attributes
                        .iter()
                        .map(|(k, v)| (format!("attributes.{k}"), v)),
                );
            }
            if let Some(indices) = primitive.get("indices") {
                refs.push(("indices".to_owned(), indices));
            }
            if let Some(targets) = primitive
                .get("targets")
                .and_then(serde_json::Value::as_array)
            {
                for (t, target) in targets.iter().enumerate() {
                    if let Some(target) = target.as_object() {
                        refs.extend(target.iter().map(|(k, v)| (format!("targets[{t}].{k}"), v)));
                    }
                }
            }
            for (field, v) in refs {
                let index = v.as_u64().or_else(|| {
                    v.as_f64()
                        .filter(|f| f.fract() == 0.0 && *f >= 0.0)
                        .map(|f| f as u64)
                });
                if index.is_none_or(|i| i >= accessors as u64) {
                    return Err(ImportError::Parse(format!(
                        "meshes[{m}].primitives[{p}].{field}: {v} is not the index of one of the {accessors} accessors"
                    )));
                }
            }
        }
    }
    Ok(())
}

/// `extras.phong.<key>` of an element, as written by phong's glTF export.
pub(crate) fn phong_extra<T: serde::de::DeserializeOwned>(
    extras: &gltf::json::Extras,
    key: &str,
) -> Option<T> {
    let value: serde_json::Value = serde_json::from_str(extras.as_ref()?.get()).ok()?;
    serde_json::from_value(value.get("phong")?.get(key)?.clone()).ok()
}

fn punctual_source(light: &gltf::khr_lights_punctual::Light<'_>) -> PunctualSource {
    use gltf::khr_lights_punctual::Kind;
    PunctualSource {
        kind: match light.kind() {
            Kind::Directional => PunctualKind::Directional,
            Kind::Point => PunctualKind::Point,
            Kind::Spot {
                inner_cone_angle,
                outer_cone_angle,
            } => PunctualKind::Spot {
                inner_cone_angle,
                outer_cone_angle,
            },
        },
        color: light.color(),
        intensity: light.intensity(),
        range: light.range(),
    }
}

#[allow(clippy::too_many_arguments)]
fn visit(
    node: &gltf::Node<'_>,
    parent: Mat4,
    depth: usize,
    visiting: &mut HashSet<usize>,
    scene: &mut Scene,
    light_placement: &mut [Option<Mat4>],
    limits: &Limits,
    warnings: &mut Vec<String>,
) -> Result<(), ImportError> {
    let index = node.index();
    if depth >= limits.max_node_depth {
        return Err(ImportError::Node {
            node: index,
            reason: format!(
                "the hierarchy is deeper than {} levels",
                limits.max_node_depth
            ),
        });
    }
    if !visiting.insert(index) {
        return Err(ImportError::Node {
            node: index,
            reason: "it is its own ancestor (the node graph has a cycle)".to_owned(),
        });
    }
    let local = Mat4::from_cols_array_2d(&node.transform().matrix());
    let world = parent * local;
    if !world.is_finite() {
        return Err(ImportError::Node {
            node: index,
            reason: "its world transform is not finite".to_owned(),
        });
    }
    if let Some(mesh) = node.mesh() {
        let linear = Mat3::from_mat4(world);
        let det = linear.determinant();
        if det == 0.0 {
            warnings.push(format!(
                "node {index}: singular transform (zero scale); its mesh is flattened"
            ));
        }
        scene.instances.push(Instance {
            node: index,
            name: node.name().map(str::to_owned),
            mesh: mesh.index(),
            world_from_local: world,
            normal_matrix: if det == 0.0 {
                linear
            } else {
                linear.inverse().transpose()
            },
            flips_winding: det < 0.0,
        });
    }
    if let Some(camera) = node.camera()
        && let Some(slot) = scene.cameras.get_mut(camera.index())
    {
        if slot.placed {
            warnings.push(format!(
                "camera {}: placed by several nodes; node {index} adds another",
                camera.index()
            ));
            let placed = Camera {
                world_from_camera: world,
                ..slot.clone()
            };
            scene.cameras.push(placed);
        } else {
            slot.world_from_camera = world;
            slot.placed = true;
        }
    }
    if let Some(light) = node.light()
        && let Some(slot) = light_placement.get_mut(light.index())
    {
        if slot.is_some() {
            warnings.push(format!(
                "light {}: placed by several nodes; the first is used",
                light.index()
            ));
        } else {
            *slot = Some(world);
        }
    }
    for child in node.children() {
        visit(
            &child,
            world,
            depth + 1,
            visiting,
            scene,
            light_placement,
            limits,
            warnings,
        )?;
    }
    visiting.remove(&index);
    Ok(())
}

/// The projection a camera gets when its projection object is missing (the `gltf`
/// crate's accessor would panic): a 45 degree perspective, znear 0.01, no far plane.
const FALLBACK_PROJECTION: Projection = Projection::Perspective {
    yfov: std::f32::consts::FRAC_PI_4,
    aspect_ratio: None,
    znear: 0.01,
    zfar: None,
};

/// The camera from its JSON (read directly: `gltf::Camera::projection` unwraps a missing
/// `type` or projection object), unplaced. A missing projection gets
/// [`FALLBACK_PROJECTION`] and a warning.
fn convert_camera(
    document: &gltf::Document,
    camera: &gltf::Camera<'_>,
    warnings: &mut Vec<String>,
) -> Camera {
    use gltf::json::camera::Type;
    use gltf::json::validation::Checked;
    let json = &document.as_json().cameras[camera.index()];
    let projection = match (&json.type_, &json.perspective, &json.orthographic) {
        (Checked::Valid(Type::Perspective), Some(p), _) => Some(Projection::Perspective {
            yfov: p.yfov,
            aspect_ratio: p.aspect_ratio,
            znear: p.znear,
            zfar: p.zfar,
        }),
        (Checked::Valid(Type::Orthographic), _, Some(o)) => Some(Projection::Orthographic {
            xmag: o.xmag,
            ymag: o.ymag,
            znear: o.znear,
            zfar: o.zfar,
        }),
        _ => None,
    };
    let projection = projection.unwrap_or_else(|| {
        warnings.push(format!(
            "camera {}: its type has no matching perspective or orthographic object; \
             using a 45 degree perspective",
            camera.index()
        ));
        FALLBACK_PROJECTION
    });
    Camera {
        name: camera.name().map(str::to_owned),
        projection,
        world_from_camera: Mat4::IDENTITY,
        placed: false,
    }
}

/// The world bounds of the vertices `mesh` draws (`used`, per primitive) under every
/// one of the instance transforms `placements`; `None` when they draw nothing. Each used vertex is transformed
/// once per distinct linear part of the instances' transforms, not once per index nor
/// once per instance: instances that differ only in translation (a wheel's bolts, an
/// engine's valves) share the box of the rotated vertices, the translation added after.
/// That box is the one translating each vertex would give, bit for bit: the translation
/// is the transform's last addition, and rounding to nearest is monotonic.
fn instances_bounds(mesh: &Mesh, used: &[UsedVertices], placements: &[Mat4]) -> Option<Bounds> {
    let (mut lo, mut hi) = (glam::Vec3A::INFINITY, glam::Vec3A::NEG_INFINITY);
    let mut rotated_boxes: Vec<([u32; 9], (glam::Vec3A, glam::Vec3A))> = Vec::new();
    for world_from_local in placements {
        let world = glam::Affine3A::from_mat4(*world_from_local);
        let key = world.matrix3.to_cols_array().map(f32::to_bits);
        let (l, h) = match rotated_boxes.iter().find(|(k, _)| *k == key) {
            Some(&(_, rotated)) => rotated,
            None => {
                let rotated = rotated_box(mesh, used, &world.matrix3);
                rotated_boxes.push((key, rotated));
                rotated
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

/// The box of the vertices `mesh` draws (`used`, per primitive) under the linear map `m`.
fn rotated_box(mesh: &Mesh, used: &[UsedVertices], m: &glam::Mat3A) -> (glam::Vec3A, glam::Vec3A) {
    let (mut lo, mut hi) = (glam::Vec3A::INFINITY, glam::Vec3A::NEG_INFINITY);
    for (primitive, used) in mesh.primitives.iter().zip(used) {
        let (l, h) = match used {
            UsedVertices::All => transformed_box(m, &primitive.positions),
            UsedVertices::Some(mask) => {
                let (mut l, mut h) = (glam::Vec3A::INFINITY, glam::Vec3A::NEG_INFINITY);
                for (p, _) in primitive
                    .positions
                    .iter()
                    .zip(mask)
                    .filter(|(_, m)| **m != 0)
                {
                    let w = *m * glam::Vec3A::from_array(*p);
                    l = l.min(w);
                    h = h.max(w);
                }
                (l, h)
            }
        };
        lo = lo.min(l);
        hi = hi.max(h);
    }
    (lo, hi)
}

/// The box of `positions` under the linear map `m`, exactly as multiplying each point by
/// `m` and taking the componentwise min and max would give it (the same products and sums
/// in the same order), four points at a time in SIMD lanes.
fn transformed_box(m: &glam::Mat3A, positions: &[[f32; 3]]) -> (glam::Vec3A, glam::Vec3A) {
    let (quads, rest) = positions.as_chunks::<4>();
    let (mut lo, mut hi) = ([Vec4::INFINITY; 3], [Vec4::NEG_INFINITY; 3]);
    let rows = [
        (m.x_axis.x, m.y_axis.x, m.z_axis.x),
        (m.x_axis.y, m.y_axis.y, m.z_axis.y),
        (m.x_axis.z, m.y_axis.z, m.z_axis.z),
    ];
    for quad in quads {
        let (x, y, z) = lanes(quad);
        for (axis, &(a, b, c)) in rows.iter().enumerate() {
            let w = x * a + y * b + z * c;
            lo[axis] = lo[axis].min(w);
            hi[axis] = hi[axis].max(w);
        }
    }
    let mut l = glam::Vec3A::new(
        lo[0].min_element(),
        lo[1].min_element(),
        lo[2].min_element(),
    );
    let mut h = glam::Vec3A::new(
        hi[0].max_element(),
        hi[1].max_element(),
        hi[2].max_element(),
    );
    for p in rest {
        let w = *m * glam::Vec3A::from_array(*p);
        l = l.min(w);
        h = h.max(w);
    }
    (l, h)
}

/// Which of a primitive's vertices its indices refer to.
#[derive(Clone)]
enum UsedVertices {
    /// Every one (the common case: no mask to consult).
    All,
    /// Those marked non-zero.
    Some(Vec<u8>),
}

impl UsedVertices {
    /// From a mark per vertex (non-zero: used).
    fn from_marks(marks: Vec<u8>) -> Self {
        // Bytes, so that the search for an unmarked vertex is a memchr.
        if marks.contains(&0) {
            Self::Some(marks)
        } else {
            Self::All
        }
    }

    /// Which vertices the primitive's indices use.
    fn of(p: &Primitive) -> Self {
        Self::from_marks(mark_used(&p.indices, p.positions.len()).0)
    }
}

/// A mark per vertex of `n` (1: some index refers to it), and whether every index is
/// below `n` (those that are not mark nothing). One independent store per index: a bit
/// set's read-modify-write of the same word by neighbouring indices was measured twice
/// as slow.
///
/// Not inlined: inside `convert_primitive` the compiler kept the marks' pointer in a stack
/// slot and reloaded it after every byte store (which might alias it), twice as slow as
/// this function's own unrolled loop.
#[inline(never)]
fn mark_used(indices: &[u32], n: usize) -> (Vec<u8>, bool) {
    let mut marks = vec![0u8; n];
    let mut in_range = true;
    for &i in indices {
        match marks.get_mut(i as usize) {
            Some(m) => *m = 1,
            None => in_range = false,
        }
    }
    (marks, in_range)
}

/// The mesh and, per primitive, which of its vertices it draws.
fn convert_mesh(
    mesh: &gltf::Mesh<'_>,
    buffers: &accessor::Buffers,
    limits: &Limits,
    warnings: &mut Vec<String>,
) -> Result<(Mesh, Vec<UsedVertices>), ImportError> {
    let mut primitives = Vec::new();
    let mut used = Vec::new();
    for (pi, primitive) in mesh.primitives().enumerate() {
        if let Some((p, u)) =
            convert_primitive(mesh.index(), pi, &primitive, buffers, limits, warnings)?
        {
            primitives.push(p);
            used.push(u);
        }
    }
    let mesh = Mesh {
        name: mesh.name().map(str::to_owned),
        primitives,
    };
    Ok((mesh, used))
}

fn convert_primitive(
    mesh: usize,
    index: usize,
    primitive: &gltf::Primitive<'_>,
    buffers: &accessor::Buffers,
    limits: &Limits,
    warnings: &mut Vec<String>,
) -> Result<Option<(Primitive, UsedVertices)>, ImportError> {
    use gltf::mesh::{Mode, Semantic};
    let fail = |reason: String| ImportError::Primitive {
        mesh,
        primitive: index,
        reason,
    };
    let mode = primitive.mode();
    if matches!(
        mode,
        Mode::Points | Mode::Lines | Mode::LineLoop | Mode::LineStrip
    ) {
        warnings.push(format!(
            "mesh {mesh} primitive {index}: {mode:?} skipped (only surfaces are lit)"
        ));
        return Ok(None);
    }
    let max = limits.max_accessor_elements;
    let Some(position_accessor) = primitive.get(&Semantic::Positions) else {
        warnings.push(format!(
            "mesh {mesh} primitive {index}: no POSITION attribute, skipped"
        ));
        return Ok(None);
    };
    let positions = accessor::read_floats::<3>(&position_accessor, buffers, max)?;
    let n = positions.len();
    let same_length = |name: &str, len: usize| {
        if len == n {
            Ok(())
        } else {
            Err(fail(format!(
                "{name} has {len} elements but POSITION has {n}"
            )))
        }
    };
    let normals = match primitive.get(&Semantic::Normals) {
        Some(a) => {
            let v = accessor::read_floats::<3>(&a, buffers, max)?;
            same_length("NORMAL", v.len())?;
            Some(v)
        }
        None => None,
    };
    let mut tex_coords = Vec::new();
    for set in 0.. {
        let Some(a) = primitive.get(&Semantic::TexCoords(set)) else {
            break;
        };
        let v = accessor::read_floats::<2>(&a, buffers, max)?;
        same_length(&format!("TEXCOORD_{set}"), v.len())?;
        tex_coords.push(v);
    }
    let colors = match primitive.get(&Semantic::Colors(0)) {
        Some(a) => {
            let v: Vec<[f32; 4]> = match a.dimensions() {
                gltf::accessor::Dimensions::Vec3 => accessor::read_floats::<3>(&a, buffers, max)?
                    .into_iter()
                    .map(|[r, g, b]| [r, g, b, 1.0])
                    .collect(),
                _ => accessor::read_floats::<4>(&a, buffers, max)?,
            };
            same_length("COLOR_0", v.len())?;
            Some(v)
        }
        None => None,
    };
    let raw_indices: Vec<u32> = match primitive.indices() {
        Some(a) => accessor::read_indices(&a, buffers, max)?,
        None => (0..n as u32).collect(),
    };
    // One pass checks the indices and marks the vertices they use; the error names the
    // largest index.
    let (marks, in_range) = mark_used(&raw_indices, n);
    if !in_range {
        let largest = raw_indices.iter().fold(0, |m, &i| m.max(i));
        return Err(fail(format!(
            "index {largest} is out of range for {n} vertices"
        )));
    }
    // The triangles below use every index of the list, except a trailing partial
    // triangle or a list too short for one.
    let marks_hold = match mode {
        Mode::Triangles => raw_indices.len().is_multiple_of(3),
        _ => raw_indices.len() >= 3,
    };
    let mut indices = Vec::new();
    match mode {
        Mode::Triangles => {
            indices = raw_indices;
            indices.truncate(indices.len() / 3 * 3);
        }
        Mode::TriangleStrip => {
            for i in 0..raw_indices.len().saturating_sub(2) {
                let (a, b, c) = (raw_indices[i], raw_indices[i + 1], raw_indices[i + 2]);
                if i % 2 == 0 {
                    indices.extend_from_slice(&[a, b, c]);
                } else {
                    indices.extend_from_slice(&[b, a, c]);
                }
            }
        }
        Mode::TriangleFan => {
            for i in 0..raw_indices.len().saturating_sub(2) {
                indices.extend_from_slice(&[
                    raw_indices[i + 1],
                    raw_indices[i + 2],
                    raw_indices[0],
                ]);
            }
        }
        // Points and lines returned above.
        Mode::Points | Mode::Lines | Mode::LineLoop | Mode::LineStrip => {}
    }
    if indices.len() / 3 > limits.max_primitive_triangles {
        return Err(ImportError::Limit {
            what: format!("the triangle count of mesh {mesh} primitive {index}"),
            value: (indices.len() / 3) as u64,
            limit: limits.max_primitive_triangles as u64,
        });
    }
    let material = primitive.material().index();
    let mut out = Primitive {
        positions,
        normals: Vec::new(),
        tex_coords,
        colors,
        indices,
        material,
        generated_normals: false,
    };
    match normals {
        Some(mut normals) => {
            normalize_all(&mut normals);
            out.normals = normals;
        }
        None => flat_normals(&mut out),
    }
    let used = if out.generated_normals {
        // flat_normals gave every triangle its own three vertices.
        UsedVertices::All
    } else if marks_hold {
        UsedVertices::from_marks(marks)
    } else {
        UsedVertices::of(&out)
    };
    Ok(Some((out, used)))
}

/// The x, y and z components of four points, one point per lane.
#[inline(always)]
fn lanes(quad: &[[f32; 3]; 4]) -> (Vec4, Vec4, Vec4) {
    let [a, b, c, d] = *quad;
    (
        Vec4::new(a[0], b[0], c[0], d[0]),
        Vec4::new(a[1], b[1], c[1], d[1]),
        Vec4::new(a[2], b[2], c[2], d[2]),
    )
}

/// Squared lengths within this of 1 (lengths within about 2e-6 of 1, some 16 ulp)
/// count as unit: f32 normalisation itself leaves lengths off by up to an ulp or two,
/// exporters write normals normalised that well or better (2CylinderEngine: every one
/// within 1.5e-6 of unit squared length, half within 1.2e-7), and so small a deviation
/// changes n.l by less than the 1e-5 lighting error bound.
const UNIT_SQUARED_LENGTH_TOLERANCE: f32 = 4e-6;

/// Makes every normal unit length (zero stays zero, as `Vec3::normalize_or_zero`
/// gives), keeping those already unit within [`UNIT_SQUARED_LENGTH_TOLERANCE`] as they
/// are. Four normals at a time in SIMD lanes (glam's `Vec4`), the square root and
/// division only for a group with a normal that needs them.
fn normalize_all(normals: &mut [[f32; 3]]) {
    let (quads, rest) = normals.as_chunks_mut::<4>();
    for quad in quads {
        let (x, y, z) = lanes(quad);
        let squared = x * x + y * y + z * z;
        let unit = (squared - Vec4::ONE)
            .abs()
            .cmple(Vec4::splat(UNIT_SQUARED_LENGTH_TOLERANCE));
        if unit.all() {
            continue;
        }
        let recip = Vec4::ONE / squared.sqrt();
        // Finite and positive, else zero: normalize_or_zero's rule per lane.
        let usable = recip.is_finite_mask() & recip.cmpgt(Vec4::ZERO);
        let scaled = |c: Vec4| Vec4::select(unit, c, Vec4::select(usable, c * recip, Vec4::ZERO));
        let (x, y, z) = (scaled(x), scaled(y), scaled(z));
        *quad = [
            [x.x, y.x, z.x],
            [x.y, y.y, z.y],
            [x.z, y.z, z.z],
            [x.w, y.w, z.w],
        ];
    }
    for n in rest {
        let v = Vec3::from(*n);
        if (v.length_squared() - 1.0).abs() > UNIT_SQUARED_LENGTH_TOLERANCE {
            *n = v.normalize_or_zero().to_array();
        }
    }
}

/// Splits vertices per triangle and gives each the triangle's normal.
fn flat_normals(p: &mut Primitive) {
    let mut out = Primitive {
        material: p.material,
        generated_normals: true,
        tex_coords: vec![Vec::new(); p.tex_coords.len()],
        colors: p.colors.as_ref().map(|_| Vec::new()),
        ..Primitive::default()
    };
    for tri in p.indices.chunks_exact(3) {
        let [a, b, c] = [tri[0], tri[1], tri[2]].map(|i| Vec3::from(p.positions[i as usize]));
        let normal = (b - a).cross(c - a).normalize_or_zero().to_array();
        for &i in tri {
            let i = i as usize;
            out.indices.push(out.positions.len() as u32);
            out.positions.push(p.positions[i]);
            out.normals.push(normal);
            for (set, uv) in p.tex_coords.iter().enumerate() {
                out.tex_coords[set].push(uv[i]);
            }
            if let (Some(src), Some(dst)) = (&p.colors, &mut out.colors) {
                dst.push(src[i]);
            }
        }
    }
    *p = out;
}

#[cfg(test)]
#[path = "../../../tests/support/mod.rs"]
mod support;

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Quat;

    /// The JSON of a .gltf or .glb file.
    fn json_of(bytes: &[u8]) -> Vec<u8> {
        if bytes.starts_with(b"glTF") {
            source::split_glb(bytes).expect("GLB").0.to_vec()
        } else {
            bytes.to_vec()
        }
    }

    /// The read-ahead of `import_file` takes a GLB with more than a MiB after its JSON
    /// (2CylinderEngine, 1.8 MB) and gives its JSON chunk; a small GLB is read whole.
    #[test]
    fn large_glb_files_are_read_ahead_and_small_ones_whole() {
        let Some(shared) = support::shared_dir("the read-ahead test on real models") else {
            return;
        };
        let limit = Limits::default().max_file_bytes;
        let large = shared.join("gltf/real/2CylinderEngine/2CylinderEngine.glb");
        let json = source::read_glb_json_ahead(&large, limit).expect("read ahead");
        assert_eq!(json, json_of(&std::fs::read(&large).expect("read")));
        let small = shared.join("gltf/real/BoxTextured/glTF-Binary/BoxTextured.glb");
        assert!(std::fs::metadata(&small).expect("small GLB").len() < 1 << 20);
        assert_eq!(source::read_glb_json_ahead(&small, limit), None);
        // Nor a file over the size limit, which the whole-file read then refuses.
        assert_eq!(source::read_glb_json_ahead(&large, 1 << 20), None);
    }

    /// Material mappings made ahead of the parse (as the helper makes them while
    /// `import_file` parses a large GLB) change no result: each fixture and real model
    /// imports with every mapping of its JSON filled in first exactly as without.
    #[test]
    fn prefilled_mappings_change_no_import() {
        let mut files: Vec<std::path::PathBuf> =
            std::fs::read_dir(support::repo_root().join("assets/fixtures"))
                .expect("fixtures")
                .map(|e| e.expect("entry").path())
                .collect();
        if let Some(shared) = support::shared_dir("the prefill comparison on real models") {
            files.push(shared.join("gltf/real/2CylinderEngine/2CylinderEngine.glb"));
            files.push(shared.join("gltf/real/FlightHelmet/FlightHelmet.gltf"));
        }
        let options = ImportOptions::default();
        let mut prefilled = 0;
        for file in &files {
            let bytes = std::fs::read(file).expect("read");
            let base = file.parent();
            let plain = import_slice(&bytes, base, &options);
            let (json, blob) = split_container(&bytes).expect("GLB");
            let mappings = std::sync::Mutex::default();
            let stop = std::sync::atomic::AtomicBool::new(false);
            material::prefill_mappings(json, &mappings, &stop);
            let mappings = mappings.into_inner().expect("not poisoned");
            prefilled += mappings.len();
            let mut warnings = Vec::new();
            let blob = blob.map(bytes::Bytes::copy_from_slice);
            let ahead = parse_json(json, &mut warnings)
                .and_then(|d| import_document(d, blob, warnings, base, &options, mappings));
            match (plain, ahead) {
                (Ok(a), Ok(b)) => assert!(a == b, "{}", file.display()),
                (Err(a), Err(b)) => assert_eq!(a.to_string(), b.to_string()),
                (a, b) => panic!("{}: {:?} against {:?}", file.display(), a.err(), b.err()),
            }
        }
        assert!(
            prefilled >= files.len(),
            "only {prefilled} mappings were prefilled"
        );
    }

    /// A material with a metallic-roughness texture is mapped at its factors times the
    /// texture's mean blue (metallic) and green (roughness), the means taken of the
    /// decoded image the scene holds: FlightHelmet's textured materials.
    #[test]
    fn metallic_roughness_textures_map_at_their_mean() {
        let Some(shared) = support::shared_dir("the metallic-roughness texture means") else {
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
            let mapped =
                phong_scene::mapping::choose_metallic_roughness(base, metallic, roughness).1;
            assert_eq!(m.mapping_error, Some(mapped), "material {i}");
            checked += 1;
        }
        assert!(checked >= 3, "only {checked} textured materials");
    }

    /// With the helper thread held busy for the whole import, the engine (a large GLB:
    /// read ahead, its conversion shared) imports on this thread alone, without waiting
    /// for the helper, to the same scene and report as with it.
    #[test]
    fn an_import_does_not_wait_for_a_busy_helper() {
        let Some(shared) = support::shared_dir("the import beside a busy helper") else {
            return;
        };
        let file = shared.join("gltf/real/2CylinderEngine/2CylinderEngine.glb");
        let options = ImportOptions::default();
        let helped = import_file(&file, &options).expect("imports");
        let Some(release) = share::hold_helper() else {
            return;
        };
        let start = std::time::Instant::now();
        let alone = import_file(&file, &options);
        let took = start.elapsed();
        release.send(()).expect("the helper waits");
        assert!(alone.expect("imports") == helped);
        assert!(took < std::time::Duration::from_secs(30), "took {took:?}");
    }

    /// Where the direct typed parse takes a file, it gives the root the repairing path
    /// gives: over the real models and phong's own fixtures.
    #[test]
    fn the_direct_parse_agrees_with_the_repairing_one() {
        let mut files: Vec<std::path::PathBuf> = Vec::new();
        let fixtures = support::repo_root().join("assets/fixtures");
        files.extend(
            std::fs::read_dir(fixtures)
                .expect("fixtures")
                .map(|e| e.expect("entry").path()),
        );
        if let Some(shared) = support::shared_dir("the parse comparison on real models") {
            for model in std::fs::read_dir(shared.join("gltf/real")).expect("real models") {
                let model = model.expect("entry").path();
                for file in std::fs::read_dir(&model).into_iter().flatten().flatten() {
                    files.push(file.path());
                }
            }
        }
        let mut direct = 0;
        for file in files
            .iter()
            .filter(|f| f.extension().is_some_and(|e| e == "gltf" || e == "glb"))
        {
            let json = json_of(&std::fs::read(file).expect("read"));
            let Some(clean) = clean_root(&json) else {
                continue;
            };
            direct += 1;
            let fixed = fixed_root(&json, &mut Vec::new()).expect("a clean root also repairs");
            assert_eq!(
                serde_json::to_value(&clean).expect("serialise"),
                serde_json::to_value(&fixed).expect("serialise"),
                "{}",
                file.display()
            );
        }
        eprintln!("{direct} of {} files took the direct parse", files.len());
        assert!(direct >= 5, "only {direct} files took the direct parse");
    }

    /// Files that need a repair (or whose references would make the crate panic) go the
    /// repairing way.
    #[test]
    fn files_needing_repairs_or_checks_are_not_parsed_directly() {
        let base = r#"{"asset":{"version":"2.0"},"accessors":[{"count":3,"componentType":5126,"type":"VEC3"}],
            "meshes":[{"primitives":[{"attributes":{"POSITION":0}}]}],
            "nodes":[{"mesh":0}],"scenes":[{"nodes":[0]}]}"#;
        assert!(clean_root(base.as_bytes()).is_some());
        let variants = [
            base.replace(r#""scenes":[{"nodes":[0]}]"#, r#""scenes":[{}]"#),
            base.replace(r#""POSITION":0"#, r#""NORMAL":0"#),
            base.replace(r#""POSITION":0"#, r#""POSITION":7"#),
            base.replace(
                r#""nodes":[{"mesh":0}]"#,
                r#""nodes":[{"mesh":0,"children":[0]}]"#,
            ),
            base.replace(
                r#""asset""#,
                r#""extensionsRequired":["KHR_mesh_quantization"],"asset""#,
            ),
            base.replace(r#""asset""#, r#""skins":[{"joints":[0]}],"asset""#),
        ];
        for json in variants {
            assert!(clean_root(json.as_bytes()).is_none(), "{json}");
        }
    }

    /// Points spread over many magnitudes and signs, `n` of them (deterministic).
    fn spread_points(n: usize) -> Vec<[f32; 3]> {
        let mut state = 0x9e37_79b9_u32;
        let mut next = move || {
            state ^= state << 13;
            state ^= state >> 17;
            state ^= state << 5;
            (state as f32 / u32::MAX as f32 - 0.5) * 10f32.powi((state % 7) as i32 - 3)
        };
        (0..n).map(|_| [next(), next(), next()]).collect()
    }

    /// The four-lane box of the rotated points, translated, equals the per-point
    /// `transform_point3a` box bit for bit, for counts that leave a remainder for the
    /// scalar tail: what lets instances that differ in translation share one box.
    #[test]
    fn the_lane_box_translated_equals_the_per_point_box() {
        let world = glam::Affine3A::from_scale_rotation_translation(
            Vec3::new(2.5, -0.75, 1e3),
            Quat::from_euler(glam::EulerRot::XYZ, 0.3, -1.1, 2.0),
            Vec3::new(-1e4, 3.25, 7e-3),
        );
        for n in [0, 1, 3, 4, 5, 1023] {
            let points = spread_points(n);
            let (lo, hi) = transformed_box(&world.matrix3, &points);
            let (lo, hi) = (lo + world.translation, hi + world.translation);
            let (mut l, mut h) = (glam::Vec3A::INFINITY, glam::Vec3A::NEG_INFINITY);
            for p in &points {
                let w = world.transform_point3a(glam::Vec3A::from_array(*p));
                l = l.min(w);
                h = h.max(w);
            }
            assert_eq!((lo, hi), (l, h), "{n} points");
        }
    }

    /// Normals far from unit length (and zero) come out as `normalize_or_zero` makes
    /// them, in the lanes and in the tail alike; those within the tolerance stay as
    /// written.
    #[test]
    fn normals_are_made_unit_and_unit_ones_kept() {
        let nearly_unit = [0.6 * (1.0 + 1e-6), 0.8, 0.0];
        let inputs = [
            [0.0, 0.0, 2.0],
            [3.0, 4.0, 0.0],
            [0.0, 0.0, 0.0],
            nearly_unit,
            [1e-30, 0.0, 0.0],
            [0.0, 1.0 + 1e-3, 0.0],
            [1e30, 1e30, 0.0],
        ];
        // Every input in a lane and in the tail (7 = one group of four and three more).
        for shift in 0..inputs.len() {
            let mut normals = inputs;
            normals.rotate_left(shift);
            normalize_all(&mut normals);
            for (n, input) in normals.iter().zip(inputs.iter().cycle().skip(shift)) {
                let expected = if *input == nearly_unit {
                    *input
                } else {
                    Vec3::from(*input).normalize_or_zero().to_array()
                };
                assert_eq!(*n, expected, "input {input:?}, shift {shift}");
            }
        }
    }

    /// Instances that share a rotation (and one that does not) get, through the shared
    /// rotated box, the bounds that transforming every used vertex of every instance
    /// gives, bit for bit, the unused vertex of a masked primitive left out.
    #[test]
    fn shared_rotation_boxes_give_the_per_vertex_bounds() {
        let positions = spread_points(37);
        let mut masked_indices: Vec<u32> = (0..37).collect();
        masked_indices.retain(|&i| i != 5);
        let mesh = Mesh {
            name: None,
            primitives: vec![
                Primitive {
                    positions: positions.clone(),
                    indices: (0..36).collect(),
                    ..Primitive::default()
                },
                Primitive {
                    positions: positions.iter().map(|p| p.map(|c| c * 3.0)).collect(),
                    indices: masked_indices,
                    ..Primitive::default()
                },
            ],
        };
        let turn = Quat::from_euler(glam::EulerRot::XYZ, 0.7, 0.2, -1.3);
        let instance = |rotation, translation| Instance {
            node: 0,
            name: None,
            mesh: 0,
            world_from_local: Mat4::from_rotation_translation(rotation, translation),
            normal_matrix: Mat3::IDENTITY,
            flips_winding: false,
        };
        let instances = [
            instance(turn, Vec3::new(1e4, -3.5, 0.1)),
            instance(Quat::IDENTITY, Vec3::new(-2.0, 0.0, 7.25)),
            instance(turn, Vec3::new(-6e3, 1e-3, -0.0)),
        ];
        let used: Vec<UsedVertices> = mesh.primitives.iter().map(UsedVertices::of).collect();
        assert!(matches!(used[1], UsedVertices::Some(_)));
        let placements: Vec<Mat4> = instances.iter().map(|i| i.world_from_local).collect();
        let bounds = instances_bounds(&mesh, &used, &placements).expect("draws vertices");
        let (mut lo, mut hi) = (glam::Vec3A::INFINITY, glam::Vec3A::NEG_INFINITY);
        for instance in &instances {
            let world = glam::Affine3A::from_mat4(instance.world_from_local);
            for primitive in &mesh.primitives {
                for &i in &primitive.indices {
                    let p = glam::Vec3A::from_array(primitive.positions[i as usize]);
                    let w = world.transform_point3a(p);
                    lo = lo.min(w);
                    hi = hi.max(w);
                }
            }
        }
        assert_eq!((bounds.min, bounds.max), (lo.into(), hi.into()));
    }

    /// two instances: the bounds are those of the used vertices, transformed exactly.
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
        let mut scene = Scene::empty();
        scene.meshes.push(Mesh {
            name: None,
            primitives: vec![all_used, one_unused],
        });
        let instance = |world_from_local| Instance {
            node: 0,
            name: None,
            mesh: 0,
            world_from_local,
            normal_matrix: Mat3::IDENTITY,
            flips_winding: false,
        };
        scene.instances.push(instance(Mat4::IDENTITY));
        // A quarter turn about z (x -> y, y -> -x), then 10 along x.
        scene
            .instances
            .push(instance(Mat4::from_rotation_translation(
                Quat::from_rotation_z(std::f32::consts::FRAC_PI_2),
                Vec3::new(10.0, 0.0, 0.0),
            )));
        let mesh = &scene.meshes[0];
        let used: Vec<UsedVertices> = mesh.primitives.iter().map(UsedVertices::of).collect();
        let placements: Vec<Mat4> = scene.instances.iter().map(|i| i.world_from_local).collect();
        let bounds = instances_bounds(mesh, &used, &placements).expect("draws vertices");
        // Identity: x 0..1, y 0..2, z 0..3. Turned: x 10-2..10, y 0..1, z 0..3.
        assert!(
            bounds.min.abs_diff_eq(Vec3::new(0.0, 0.0, 0.0), 1e-5),
            "{bounds:?}"
        );
        assert!(
            bounds.max.abs_diff_eq(Vec3::new(10.0, 2.0, 3.0), 1e-5),
            "{bounds:?}"
        );
    }
}
