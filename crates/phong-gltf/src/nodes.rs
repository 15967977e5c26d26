//! The node hierarchy: world transforms, mesh instances, and where cameras and lights
//! are placed; and the cameras themselves.

use std::collections::HashSet;

use glam::{Mat3, Mat4};
use phong_scene::{Camera, Instance, Projection, Scene};

use crate::Limits;
use crate::error::ImportError;

/// What walking the node hierarchy fills in and checks against.
struct Walk<'a> {
    /// The nodes on the path from the root to the current one (a cycle guard).
    visiting: HashSet<usize>,
    /// Gets the instances; its cameras (from [`convert_camera`]) get their placement.
    scene: &'a mut Scene,
    /// Per light of the file, the world transform of the first node that places it.
    light_placement: &'a mut [Option<Mat4>],
    limits: &'a Limits,
    warnings: &'a mut Vec<String>,
}

/// Walks the default scene (else the first; a file without scenes: every root node),
/// adding an instance per node with a mesh to `scene`, placing its cameras (a camera
/// placed by several nodes is repeated) and the file's lights (the first node wins).
/// Returns, per light of the file, its world transform, `None` where no node places it.
pub(crate) fn place(
    document: &gltf::Document,
    scene: &mut Scene,
    lights: usize,
    limits: &Limits,
    warnings: &mut Vec<String>,
) -> Result<Vec<Option<Mat4>>, ImportError> {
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
    let mut walk = Walk {
        visiting: HashSet::new(),
        scene,
        light_placement: &mut light_placement,
        limits,
        warnings,
    };
    for root in roots {
        visit(&mut walk, &root, Mat4::IDENTITY, 0)?;
    }
    Ok(light_placement)
}

/// Places `node` under `parent` (at `depth`), then its children.
fn visit(
    walk: &mut Walk<'_>,
    node: &gltf::Node<'_>,
    parent: Mat4,
    depth: usize,
) -> Result<(), ImportError> {
    let Walk {
        visiting,
        scene,
        light_placement,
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
        visit(walk, &child, world, depth + 1)?;
    }
    walk.visiting.remove(&index);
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
