//! glTF meshes to phong meshes: every primitive a triangle list (strips and fans
//! unrolled) with unit normals (flat ones generated where the file has none), its
//! attributes read through [`crate::accessor`] and checked against each other.

use glam::Vec3;
use phong_scene::deform::{MorphTarget, SkinWeights};
use phong_scene::{Mesh, Primitive};

use crate::Limits;
use crate::error::ImportError;

mod deformation;
mod vertices;

use deformation::{morph_targets, skin_weights};
pub(crate) use vertices::VertexReader;

/// The bytes the converted geometry of one import may take: every accessor read is
/// admitted against what is left before it is decoded, and every converted primitive
/// spent from it, so that a small file cannot make phong allocate without bound (an
/// accessor of 2^27 zeros with no buffer view, one accessor read by a thousand
/// primitives).
pub(crate) struct GeometryBudget {
    limit: u64,
    left: u64,
}

impl GeometryBudget {
    /// A budget of `limit` bytes.
    pub(crate) fn new(limit: u64) -> Self {
        Self { limit, left: limit }
    }

    fn over(&self, what: String, bytes: u64) -> ImportError {
        ImportError::Limit {
            what: format!(
                "the bytes of geometry converted with {what} (what is left of the file's budget: {})",
                self.left
            ),
            value: bytes,
            limit: self.limit,
        }
    }

    /// Refuses reading `accessor` as `floats` 4-byte values per element when that is
    /// more than what is left; spends nothing.
    fn admit(&self, accessor: &gltf::Accessor<'_>, floats: u64) -> Result<(), ImportError> {
        let bytes = (accessor.count() as u64).saturating_mul(floats * 4);
        if bytes > self.left {
            return Err(self.over(format!("accessor {}", accessor.index()), bytes));
        }
        Ok(())
    }

    /// Spends `bytes` on `what`, refusing them when they are more than what is left.
    fn spend(&mut self, bytes: u64, what: impl FnOnce() -> String) -> Result<(), ImportError> {
        if bytes > self.left {
            return Err(self.over(what(), bytes));
        }
        self.left -= bytes;
        Ok(())
    }
}

/// The bytes one vertex of `p` holds (position, normal and its other attributes).
fn vertex_bytes(p: &Primitive) -> u64 {
    (24 + 8 * p.tex_coords.len()
        + if p.colors.is_some() { 16 } else { 0 }
        + if p.tangents.is_some() { 16 } else { 0 }) as u64
}

/// The bytes a converted primitive holds.
fn primitive_bytes(p: &Primitive) -> u64 {
    p.positions.len() as u64 * vertex_bytes(p) + p.indices.len() as u64 * 4
}

/// The mesh, each primitive holding only the vertices it draws.
pub(crate) fn convert_mesh(
    mesh: &gltf::Mesh<'_>,
    reader: &mut VertexReader<'_, '_>,
    limits: &Limits,
    budget: &mut GeometryBudget,
    warnings: &mut Vec<String>,
) -> Result<Mesh, ImportError> {
    let mut primitives = Vec::new();
    for (pi, primitive) in mesh.primitives().enumerate() {
        let at = (mesh.index(), pi);
        if let Some(p) = convert_primitive(at, &primitive, reader, limits, budget, warnings)? {
            primitives.push(p);
        }
    }
    let targets = primitives
        .iter()
        .map(|p| p.morph_targets.len())
        .max()
        .unwrap_or(0);
    let mut weights: Vec<f32> = mesh.weights().unwrap_or_default().to_vec();
    if targets > 0 && weights.len() != targets {
        if !weights.is_empty() {
            warnings.push(format!(
                "mesh {}: {} default weights for {targets} morph targets; the missing are 0",
                mesh.index(),
                weights.len()
            ));
        }
        weights.resize(targets, 0.0);
    }
    if let Some(bad) = weights.iter_mut().find(|w| !w.is_finite()) {
        warnings.push(format!(
            "mesh {}: a default morph weight {bad} is not finite; 0 is used",
            mesh.index()
        ));
        weights
            .iter_mut()
            .filter(|w| !w.is_finite())
            .for_each(|w| *w = 0.0);
    }
    Ok(Mesh {
        name: mesh.name().map(str::to_owned),
        primitives,
        weights,
    })
}

/// Triangle-list indices of `raw` drawn as `mode` (strips and fans unrolled, a trailing
/// partial triangle dropped).
fn triangle_list(mode: gltf::mesh::Mode, raw: Vec<u32>) -> Vec<u32> {
    use gltf::mesh::Mode;
    let mut indices = Vec::new();
    match mode {
        Mode::Triangles => {
            indices = raw;
            indices.truncate(indices.len() / 3 * 3);
        }
        Mode::TriangleStrip => {
            for i in 0..raw.len().saturating_sub(2) {
                let (a, b, c) = (raw[i], raw[i + 1], raw[i + 2]);
                if i % 2 == 0 {
                    indices.extend_from_slice(&[a, b, c]);
                } else {
                    indices.extend_from_slice(&[b, a, c]);
                }
            }
        }
        Mode::TriangleFan => {
            for i in 0..raw.len().saturating_sub(2) {
                indices.extend_from_slice(&[raw[i + 1], raw[i + 2], raw[0]]);
            }
        }
        // Points and lines are not surfaces: the caller skips them.
        Mode::Points | Mode::Lines | Mode::LineLoop | Mode::LineStrip => {}
    }
    indices
}

/// One primitive as a triangle list with unit normals, holding only the vertices its
/// triangles use; `None` (with a warning) for a primitive phong does not light (points,
/// lines) or one without positions or with none.
fn convert_primitive(
    (mesh, index): (usize, usize),
    primitive: &gltf::Primitive<'_>,
    reader: &mut VertexReader<'_, '_>,
    limits: &Limits,
    budget: &mut GeometryBudget,
    warnings: &mut Vec<String>,
) -> Result<Option<Primitive>, ImportError> {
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
    let Some(position_accessor) = primitive.get(&Semantic::Positions) else {
        warnings.push(format!(
            "mesh {mesh} primitive {index}: no POSITION attribute, skipped"
        ));
        return Ok(None);
    };
    let positions = reader.read::<3>(&position_accessor, budget)?;
    let n = positions.len();
    if n == 0 {
        // glTF asks for a count of at least 1; such a primitive draws nothing, and the
        // glTF phong writes has no empty buffer to place it in.
        warnings.push(format!(
            "mesh {mesh} primitive {index}: POSITION has no elements, skipped"
        ));
        return Ok(None);
    }
    let raw_indices: Vec<u32> = match primitive.indices() {
        Some(a) => reader.read_indices(&a, budget)?,
        None => (0..n as u32).collect(),
    };
    if let Some(&largest) = raw_indices.iter().max().filter(|&&i| i as usize >= n) {
        return Err(fail(format!(
            "index {largest} is out of range for {n} vertices"
        )));
    }
    let mut indices = triangle_list(mode, raw_indices);
    if indices.len() / 3 > limits.max_primitive_triangles {
        return Err(ImportError::Limit {
            what: format!("the triangle count of mesh {mesh} primitive {index}"),
            value: (indices.len() / 3) as u64,
            limit: limits.max_primitive_triangles as u64,
        });
    }
    let kept = vertices::keep_used(&mut indices, n);
    let kept = kept.as_deref();
    // Every other per-vertex attribute: as many elements as POSITION, then the kept ones.
    let attribute = |name: &str, len: usize| {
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
            let v = reader.read::<3>(&a, budget)?;
            attribute("NORMAL", v.len())?;
            Some(v.keep(kept))
        }
        None => None,
    };
    // Tangents belong to the file's normals: with generated (flat) normals they are
    // generated too.
    let tangents = match (&normals, primitive.get(&Semantic::Tangents)) {
        (Some(_), Some(a)) => {
            let v = reader.read::<4>(&a, budget)?;
            attribute("TANGENT", v.len())?;
            Some(v.keep(kept))
        }
        _ => None,
    };
    let mut tex_coords = Vec::new();
    for set in 0.. {
        let Some(a) = primitive.get(&Semantic::TexCoords(set)) else {
            break;
        };
        let v = reader.read::<2>(&a, budget)?;
        attribute(&format!("TEXCOORD_{set}"), v.len())?;
        let mut v = v.keep(kept);
        let limit = crate::material::MAX_TEXTURE_TRANSFORM;
        if v.iter().flatten().any(|c| c.abs() > limit) {
            // With a transform's scale and offset (as large), the coordinates stay
            // finite in the shader.
            warnings.push(format!(
                "mesh {mesh} primitive {index}: TEXCOORD_{set} has coordinates past \
                 ±{limit:e}; they are clamped there"
            ));
            v.iter_mut()
                .flatten()
                .for_each(|c| *c = c.clamp(-limit, limit));
        }
        tex_coords.push(v);
    }
    let colors = match primitive.get(&Semantic::Colors(0)) {
        Some(a) => {
            let v: Vec<[f32; 4]> = match a.dimensions() {
                gltf::accessor::Dimensions::Vec3 => {
                    let v = reader.read::<3>(&a, budget)?;
                    attribute("COLOR_0", v.len())?;
                    v.keep(kept)
                        .into_iter()
                        .map(|[r, g, b]| [r, g, b, 1.0])
                        .collect()
                }
                _ => {
                    let v = reader.read::<4>(&a, budget)?;
                    attribute("COLOR_0", v.len())?;
                    v.keep(kept)
                }
            };
            Some(v)
        }
        None => None,
    };
    let morph_targets = morph_targets(primitive, reader, kept, budget, &attribute)?;
    let skin_weights = skin_weights(primitive, reader, kept, budget, &attribute)?;
    let material = primitive.material().index();
    let mut out = Primitive {
        positions: positions.keep(kept),
        normals: Vec::new(),
        tex_coords,
        colors,
        indices,
        material,
        generated_normals: false,
        tangents,
        morph_targets,
        skin_weights,
    };
    let what = || format!("mesh {mesh} primitive {index}");
    match normals {
        Some(mut normals) => {
            normalize_all(&mut normals);
            out.normals = normals;
        }
        None => {
            // Flat normals give every triangle its own three vertices.
            let split = out.indices.len() as u64 * (vertex_bytes(&out) + 4);
            if split > budget.left {
                return Err(budget.over(what(), split));
            }
            flat_normals(&mut out);
        }
    }
    budget.spend(primitive_bytes(&out), what)?;
    Ok(Some(out))
}

/// Which of a primitive's vertices its indices refer to.
#[derive(Clone)]
pub(crate) enum UsedVertices {
    /// Every one (the common case: no mask to consult).
    All,
    /// Those marked non-zero.
    Some(Vec<u8>),
}

impl UsedVertices {
    /// From a mark per vertex (non-zero: used).
    fn from_marks(marks: Vec<u8>) -> Self {
        if marks.contains(&0) {
            Self::Some(marks)
        } else {
            Self::All
        }
    }

    /// Which vertices the primitive's indices use.
    pub(crate) fn of(p: &Primitive) -> Self {
        Self::from_marks(mark_used(&p.indices, p.positions.len()))
    }
}

/// A mark per vertex of `n` (1: some index refers to it; an index past `n` marks
/// nothing).
fn mark_used(indices: &[u32], n: usize) -> Vec<u8> {
    let mut marks = vec![0u8; n];
    for &i in indices {
        if let Some(m) = marks.get_mut(i as usize) {
            *m = 1;
        }
    }
    marks
}

/// Squared lengths within this of 1 (lengths within about 2e-6 of 1, some 16 ulp)
/// count as unit: f32 normalisation itself leaves lengths off by up to an ulp or two,
/// exporters write normals normalised that well or better (2CylinderEngine: every one
/// within 1.5e-6 of unit squared length, half within 1.2e-7), and so small a deviation
/// changes n.l by less than the 1e-5 lighting error bound.
const UNIT_SQUARED_LENGTH_TOLERANCE: f32 = 4e-6;

/// Makes every normal unit length (zero stays zero, as `Vec3::normalize_or_zero`
/// gives), keeping those already unit within [`UNIT_SQUARED_LENGTH_TOLERANCE`] as they
/// are.
fn normalize_all(normals: &mut [[f32; 3]]) {
    for n in normals {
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
    // Morph displacements and skin bindings follow their vertices (the targets'
    // normals do not apply to generated ones: the deformation regenerates them).
    out.morph_targets = p
        .morph_targets
        .iter()
        .map(|t| MorphTarget {
            positions: p
                .indices
                .iter()
                .filter_map(|&i| t.positions.get(i as usize).copied())
                .collect(),
            ..MorphTarget::default()
        })
        .collect();
    out.skin_weights = p.skin_weights.as_ref().map(|s| {
        let n = s.influences;
        let pick = |i: &u32| (*i as usize * n)..(*i as usize * n + n);
        SkinWeights {
            influences: n,
            joints: p
                .indices
                .iter()
                .flat_map(|i| s.joints[pick(i)].to_vec())
                .collect(),
            weights: p
                .indices
                .iter()
                .flat_map(|i| s.weights[pick(i)].to_vec())
                .collect(),
        }
    });
    *p = out;
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Normals far from unit length (and zero) come out as `normalize_or_zero` makes
    /// them; those within the tolerance stay as written.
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
        let mut normals = inputs;
        normalize_all(&mut normals);
        for (n, input) in normals.iter().zip(&inputs) {
            let expected = if *input == nearly_unit {
                *input
            } else {
                Vec3::from(*input).normalize_or_zero().to_array()
            };
            assert_eq!(*n, expected, "input {input:?}");
        }
    }

    /// Every index marks its vertex; one out of range marks nothing.
    #[test]
    fn used_vertices_are_those_the_indices_name() {
        assert_eq!(mark_used(&[0, 2, 2], 4), vec![1, 0, 1, 0]);
        assert_eq!(mark_used(&[0, 9], 2), vec![1, 0]);
        assert!(matches!(
            UsedVertices::from_marks(vec![1, 1]),
            UsedVertices::All
        ));
        assert!(matches!(
            UsedVertices::from_marks(vec![1, 0]),
            UsedVertices::Some(_)
        ));
    }
}
