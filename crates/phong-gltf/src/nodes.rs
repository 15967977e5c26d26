//! The node hierarchy: world transforms, mesh instances, and where cameras and lights
//! are placed; and the cameras themselves.

use std::collections::HashSet;

use glam::{Mat4, Quat, Vec3};
use phong_scene::pose::{Hierarchy, LocalTransform, Placement};
use phong_scene::{Camera, Instance, Projection, Scene};

use crate::Limits;
use crate::error::ImportError;

/// What walking the node hierarchy fills in and checks against.
struct Walk<'a> {
    /// The nodes on the path from the root to the current one (a cycle guard).
    visiting: HashSet<usize>,
    /// Gets the instances; its cameras (from [`convert_camera`]) get their placement.
    scene: &'a mut Scene,
    /// Per light of the file, the first node that places it.
    light_placement: &'a mut [Option<LightPlacement>],
    /// The placements so far, when the scene keeps its hierarchy.
    hierarchy: Option<Hierarchy>,
    limits: &'a Limits,
    warnings: &'a mut Vec<String>,
}

/// Where a node places a light of the file.
#[derive(Clone, Copy)]
pub(crate) struct LightPlacement {
    /// Light to world.
    pub(crate) world_from_light: Mat4,
    /// The node's place in the scene's hierarchy, when it keeps one.
    pub(crate) placement: Option<usize>,
}

/// Walks the default scene (else the first; a file without scenes: every root node),
/// adding an instance per node with a mesh to `scene`, placing its cameras (a camera
/// placed by several nodes is repeated) and the file's lights (the first node wins),
/// and keeping the hierarchy in `scene.hierarchy` when `keep_hierarchy` (a file with
/// animations). Returns, per light of the file, where it is placed, `None` where no
/// node places it.
pub(crate) fn place(
    document: &gltf::Document,
    scene: &mut Scene,
    lights: usize,
    keep_hierarchy: bool,
    limits: &Limits,
    warnings: &mut Vec<String>,
) -> Result<Vec<Option<LightPlacement>>, ImportError> {
    let mut light_placement = vec![None; lights];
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
    check_expansion(document, &roots, limits)?;
    let mut walk = Walk {
        visiting: HashSet::new(),
        scene,
        light_placement: &mut light_placement,
        hierarchy: keep_hierarchy.then(Hierarchy::default),
        limits,
        warnings,
    };
    for root in roots {
        visit(&mut walk, &root, Mat4::IDENTITY, None, 0)?;
    }
    walk.scene.hierarchy = walk.hierarchy;
    Ok(light_placement)
}

/// What expanding a node's subtree makes: a node reached by several paths (a file may
/// share nodes between parents) is counted once per path. Saturating, so a small file
/// whose sharing doubles at each of 60 levels counts 2^60 and not a wrapped number.
#[derive(Clone, Copy, Default)]
struct Expansion {
    /// Nodes visited.
    visits: u64,
    /// Mesh instances.
    instances: u64,
    /// Triangles those instances draw.
    triangles: u64,
    /// Draws those instances make: a draw per primitive of each instance's mesh.
    draws: u64,
}

impl Expansion {
    fn add(self, other: Self) -> Self {
        Self {
            visits: self.visits.saturating_add(other.visits),
            instances: self.instances.saturating_add(other.instances),
            triangles: self.triangles.saturating_add(other.triangles),
            draws: self.draws.saturating_add(other.draws),
        }
    }
}

/// Refuses meshes and a hierarchy whose expansion would pass `limits.scene` before
/// anything is decoded or expanded: the primitives of all meshes, the instances, the
/// triangles and draws they make, and the node visits (at most the node count plus the
/// instance limit, so that shared nodes without meshes cannot make the walk itself take
/// forever). Each node's subtree is counted once (memoised), so this costs one pass
/// over the nodes and their children.
fn check_expansion(
    document: &gltf::Document,
    roots: &[gltf::Node<'_>],
    limits: &Limits,
) -> Result<(), ImportError> {
    let scene = &limits.scene;
    let primitives: usize = document.meshes().map(|m| m.primitives().len()).sum();
    if primitives > scene.max_primitives {
        return Err(ImportError::Limit {
            what: "the primitive count of the meshes".to_owned(),
            value: primitives as u64,
            limit: scene.max_primitives as u64,
        });
    }
    // Per mesh, its triangles and primitives.
    let mesh_triangles: Vec<(u64, u64)> = document
        .meshes()
        .map(|m| (estimated_triangles(&m), m.primitives().len() as u64))
        .collect();
    let mut memo: Vec<Option<Expansion>> = vec![None; document.nodes().len()];
    let mut on_path = vec![false; memo.len()];
    let mut total = Expansion::default();
    for root in roots {
        total = total.add(expansion(
            root,
            &mesh_triangles,
            &mut memo,
            &mut on_path,
            0,
            limits,
        ));
    }
    let visit_limit = (document.nodes().len() as u64).saturating_add(scene.max_instances as u64);
    let over = |what: &str, value: u64, limit: u64| ImportError::Limit {
        what: format!("the {what} of the node hierarchy (shared nodes count once per path)"),
        value,
        limit,
    };
    if total.instances > scene.max_instances as u64 {
        return Err(over(
            "mesh instances",
            total.instances,
            scene.max_instances as u64,
        ));
    }
    if total.triangles > scene.max_drawn_triangles {
        return Err(over(
            "drawn triangles",
            total.triangles,
            scene.max_drawn_triangles,
        ));
    }
    if total.draws > scene.max_draws {
        return Err(over(
            "draws (a draw per primitive of each instance)",
            total.draws,
            scene.max_draws,
        ));
    }
    if total.visits > visit_limit {
        return Err(over("node visits", total.visits, visit_limit));
    }
    Ok(())
}

/// [`Expansion`] of `node`'s subtree, memoised per node; a cycle or a hierarchy deeper
/// than the limit stops the count there (the walk then reports it by name).
fn expansion(
    node: &gltf::Node<'_>,
    mesh_triangles: &[(u64, u64)],
    memo: &mut [Option<Expansion>],
    on_path: &mut [bool],
    depth: usize,
    limits: &Limits,
) -> Expansion {
    let index = node.index();
    if let Some(known) = memo[index] {
        return known;
    }
    if on_path[index] || depth >= limits.max_node_depth {
        // Reported with its reason by the walk, which meets it on the same path.
        return Expansion::default();
    }
    on_path[index] = true;
    let mut own = Expansion {
        visits: 1,
        ..Expansion::default()
    };
    if let Some(mesh) = node.mesh() {
        own.instances = 1;
        (own.triangles, own.draws) = mesh_triangles.get(mesh.index()).copied().unwrap_or((0, 0));
    }
    for child in node.children() {
        own = own.add(expansion(
            &child,
            mesh_triangles,
            memo,
            on_path,
            depth + 1,
            limits,
        ));
    }
    on_path[index] = false;
    memo[index] = Some(own);
    own
}

/// The triangles a mesh will have, from its accessors' counts (nothing is decoded):
/// a list's third, a strip's or fan's count less two; points and lines none.
fn estimated_triangles(mesh: &gltf::Mesh<'_>) -> u64 {
    use gltf::mesh::Mode;
    mesh.primitives()
        .map(|p| {
            let count = p
                .indices()
                .or_else(|| p.get(&gltf::Semantic::Positions))
                .map_or(0, |a| a.count() as u64);
            match p.mode() {
                Mode::Triangles => count / 3,
                Mode::TriangleStrip | Mode::TriangleFan => count.saturating_sub(2),
                _ => 0,
            }
        })
        .fold(0, u64::saturating_add)
}

/// Places `node` under `parent` (the parent's world transform and its placement, at
/// `depth`), then its children.
fn visit(
    walk: &mut Walk<'_>,
    node: &gltf::Node<'_>,
    parent: Mat4,
    parent_placement: Option<usize>,
    depth: usize,
) -> Result<(), ImportError> {
    let Walk {
        visiting,
        scene,
        light_placement,
        hierarchy,
        limits,
        warnings,
    } = walk;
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
    let placement = hierarchy.as_mut().map(|h| {
        h.placements.push(Placement {
            node: index,
            parent: parent_placement,
            rest: local_transform(node),
        });
        h.placements.len() - 1
    });
    if let Some(mesh) = node.mesh() {
        let mut instance = Instance {
            node: index,
            name: node.name().map(str::to_owned),
            mesh: mesh.index(),
            world_from_local: world,
            normal_matrix: glam::Mat3::IDENTITY,
            flips_winding: false,
            placement,
            skin: None,
        };
        instance.set_world(world);
        if glam::Mat3::from_mat4(world).determinant() == 0.0 {
            warnings.push(format!(
                "node {index}: singular transform (zero scale); its mesh is flattened"
            ));
        }
        scene.instances.push(instance);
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
                placement,
                ..slot.clone()
            };
            scene.cameras.push(placed);
        } else {
            slot.world_from_camera = world;
            slot.placed = true;
            slot.placement = placement;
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
            *slot = Some(LightPlacement {
                world_from_light: world,
                placement,
            });
        }
    }
    for child in node.children() {
        visit(walk, &child, world, placement, depth + 1)?;
    }
    walk.visiting.remove(&index);
    Ok(())
}

/// A node's local transform as the file gives it: T, R and S, or a matrix.
fn local_transform(node: &gltf::Node<'_>) -> LocalTransform {
    match node.transform() {
        gltf::scene::Transform::Matrix { matrix } => LocalTransform::Matrix {
            matrix: Mat4::from_cols_array_2d(&matrix),
        },
        gltf::scene::Transform::Decomposed {
            translation,
            rotation,
            scale,
        } => LocalTransform::Trs {
            translation: Vec3::from(translation),
            rotation: Quat::from_array(rotation),
            scale: Vec3::from(scale),
        },
    }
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
/// [`FALLBACK_PROJECTION`] and a warning, as does one that cannot project
/// ([`Projection::validate`]: a negative field of view or near plane, say).
pub(crate) fn convert_camera(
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
    let projection = match projection.map(|p| p.validate().map(|()| p)) {
        Some(Ok(p)) => p,
        Some(Err(e)) => {
            warnings.push(format!(
                "camera {}: {e}: it cannot project; using a 45 degree perspective",
                camera.index()
            ));
            FALLBACK_PROJECTION
        }
        None => {
            warnings.push(format!(
                "camera {}: its type has no matching perspective or orthographic object; \
                 using a 45 degree perspective",
                camera.index()
            ));
            FALLBACK_PROJECTION
        }
    };
    Camera {
        name: camera.name().map(str::to_owned),
        projection,
        world_from_camera: Mat4::IDENTITY,
        placed: false,
        placement: None,
    }
}
