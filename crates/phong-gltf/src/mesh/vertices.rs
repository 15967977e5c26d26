//! Per-vertex accessors read for the primitives of one import: an accessor that several
//! primitives read (Blender writes one per mesh, shared by its materials' primitives) is
//! decoded once and held until its last reader has taken its vertices, and each
//! primitive keeps only the vertices its triangles use. So converted geometry grows with
//! what the primitives draw, and decoding with the distinct accessors, not with how
//! often a file names them.

use std::collections::HashMap;
use std::rc::Rc;

use super::GeometryBudget;
use crate::accessor;
use crate::error::ImportError;

/// Decodes per-vertex accessors, each that several primitives read only once.
pub(crate) struct VertexReader<'a, 'b> {
    buffers: &'a accessor::Buffers<'b>,
    max_elements: usize,
    /// Reads still to come, per accessor that more than one primitive attribute names.
    reads_left: HashMap<usize, usize>,
    /// Decoded shared accessors (flattened components) until their last read.
    decoded: HashMap<usize, Rc<Vec<f32>>>,
}

/// The elements of one accessor: decoded for this read alone, or shared with others.
pub(crate) enum Decoded<const N: usize> {
    Own(Vec<[f32; N]>),
    Shared(Rc<Vec<f32>>),
}

impl<const N: usize> Decoded<N> {
    /// The elements.
    pub(crate) fn as_slice(&self) -> &[[f32; N]] {
        match self {
            Decoded::Own(v) => v,
            Decoded::Shared(flat) => flat.as_chunks::<N>().0,
        }
    }

    /// The element count.
    pub(crate) fn len(&self) -> usize {
        self.as_slice().len()
    }

    /// The elements `kept` names, in its order (every element for `None`).
    pub(crate) fn keep(self, kept: Option<&[u32]>) -> Vec<[f32; N]> {
        match (self, kept) {
            (Decoded::Own(v), None) => v,
            (shared @ Decoded::Shared(_), None) => shared.as_slice().to_vec(),
            (all, Some(kept)) => {
                let all = all.as_slice();
                kept.iter().map(|&i| all[i as usize]).collect()
            }
        }
    }
}

impl<'a, 'b> VertexReader<'a, 'b> {
    /// A reader for the primitives of `document`, counting how often each accessor is
    /// named as a vertex attribute (morph targets' too).
    pub(crate) fn new(
        document: &gltf::Document,
        buffers: &'a accessor::Buffers<'b>,
        max_elements: usize,
    ) -> Self {
        let mut reads: HashMap<usize, usize> = HashMap::new();
        for primitive in document.meshes().flat_map(|m| m.primitives()) {
            let targets = primitive.morph_targets().flat_map(|t| {
                [t.positions(), t.normals(), t.tangents()]
                    .into_iter()
                    .flatten()
            });
            for a in primitive.attributes().map(|(_, a)| a).chain(targets) {
                *reads.entry(a.index()).or_default() += 1;
            }
        }
        reads.retain(|_, n| *n > 1);
        Self {
            buffers,
            max_elements,
            reads_left: reads,
            decoded: HashMap::new(),
        }
    }

    /// The elements of `a`, `N` floats each (its component count), admitted against
    /// `budget` before decoding; a shared accessor's decoded copy is spent from it.
    pub(crate) fn read<const N: usize>(
        &mut self,
        a: &gltf::Accessor<'_>,
        budget: &mut GeometryBudget,
    ) -> Result<Decoded<N>, ImportError> {
        let index = a.index();
        let Some(left) = self.reads_left.get_mut(&index) else {
            budget.admit(a, N as u64)?;
            return accessor::read_floats::<N>(a, self.buffers, self.max_elements)
                .map(Decoded::Own);
        };
        *left -= 1;
        let last = *left == 0;
        let flat = match self.decoded.get(&index) {
            Some(flat) => Rc::clone(flat),
            None => {
                budget.admit(a, N as u64)?;
                let v = accessor::read_floats::<N>(a, self.buffers, self.max_elements)?;
                let flat = Rc::new(v.into_flattened());
                budget.spend(flat.len() as u64 * 4, || {
                    format!("accessor {index}, which several primitives share")
                })?;
                self.decoded.insert(index, Rc::clone(&flat));
                flat
            }
        };
        if last {
            self.reads_left.remove(&index);
            self.decoded.remove(&index);
        }
        Ok(Decoded::Shared(flat))
    }

    /// The indices `a` holds (each primitive reads its own: they are spent from the
    /// budget as the primitive's).
    pub(crate) fn read_indices(
        &self,
        a: &gltf::Accessor<'_>,
        budget: &GeometryBudget,
    ) -> Result<Vec<u32>, ImportError> {
        budget.admit(a, 1)?;
        accessor::read_indices(a, self.buffers, self.max_elements)
    }
}

/// The vertices of `n` that `indices` use (each below `n`), when some are unused: their
/// old indices in order, with `indices` renumbered to them. `None` (nothing changed)
/// when all are used. Linear in `n` only where the indices are as many: a primitive that
/// draws a few vertices of a shared million costs what it draws.
pub(crate) fn keep_used(indices: &mut [u32], n: usize) -> Option<Vec<u32>> {
    if indices.len() < n / 8 {
        let mut kept = indices.to_vec();
        kept.sort_unstable();
        kept.dedup();
        for i in indices.iter_mut() {
            *i = kept.partition_point(|&k| k < *i) as u32;
        }
        return Some(kept);
    }
    let mut new_index = vec![u32::MAX; n];
    for &i in indices.iter() {
        new_index[i as usize] = 0;
    }
    if !new_index.contains(&u32::MAX) {
        return None;
    }
    let mut kept = Vec::new();
    for (old, slot) in new_index.iter_mut().enumerate() {
        if *slot == 0 {
            *slot = kept.len() as u32;
            kept.push(old as u32);
        }
    }
    for i in indices.iter_mut() {
        *i = new_index[*i as usize];
    }
    Some(kept)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::accessor;

    /// Unused vertices are dropped and the indices renumbered, in the vertices' order.
    #[test]
    fn only_the_used_vertices_are_kept() {
        let mut indices = vec![4, 2, 4, 0];
        assert_eq!(keep_used(&mut indices, 6), Some(vec![0, 2, 4]));
        assert_eq!(indices, vec![2, 1, 2, 0]);
        let mut all = vec![1, 0, 2];
        assert_eq!(keep_used(&mut all, 3), None);
        assert_eq!(all, vec![1, 0, 2]);
        // A few vertices of many (the sorted path) come out alike.
        let mut few = vec![900, 7, 900, 40];
        assert_eq!(keep_used(&mut few, 1000), Some(vec![7, 40, 900]));
        assert_eq!(few, vec![2, 0, 2, 1]);
    }

    /// An accessor two primitives name is decoded once: both reads get the same decoded
    /// elements, spent from the budget once, and the reader lets go of them after the
    /// last; an accessor one primitive names is decoded for it alone.
    #[test]
    fn a_shared_accessor_is_decoded_once_and_released_after_its_last_read() {
        let json = r#"{"asset": {"version": "2.0"},
            "accessors": [{"componentType": 5126, "count": 4, "type": "VEC3"},
                          {"componentType": 5126, "count": 4, "type": "VEC3"}],
            "meshes": [{"primitives": [{"attributes": {"POSITION": 0}},
                                       {"attributes": {"POSITION": 0, "NORMAL": 1}}]}]}"#;
        let document = gltf::Gltf::from_slice_without_validation(json.as_bytes())
            .expect("parses")
            .document;
        let buffers: Vec<Result<accessor::BufferBytes<'_>, String>> = Vec::new();
        let mut reader = VertexReader::new(&document, &buffers, 1 << 20);
        let mut budget = GeometryBudget::new(1 << 20);
        let shared = document.accessors().next().expect("accessor 0");
        let own = document.accessors().nth(1).expect("accessor 1");
        let first = reader.read::<3>(&shared, &mut budget).expect("reads");
        assert_eq!(
            budget.left,
            (1 << 20) - 48,
            "the shared decode is spent once"
        );
        assert_eq!(reader.decoded.len(), 1);
        let second = reader.read::<3>(&shared, &mut budget).expect("reads");
        match (&first, &second) {
            (Decoded::Shared(a), Decoded::Shared(b)) => assert!(Rc::ptr_eq(a, b)),
            _ => panic!("both reads share one decode"),
        }
        assert!(reader.decoded.is_empty(), "released after the last read");
        assert_eq!(budget.left, (1 << 20) - 48);
        assert!(matches!(
            reader.read::<3>(&own, &mut budget).expect("reads"),
            Decoded::Own(_)
        ));
    }

    /// Keeping picks the named elements of an own or a shared decode alike.
    #[test]
    fn keeping_picks_the_named_elements() {
        let own = Decoded::Own(vec![[1.0, 2.0], [3.0, 4.0], [5.0, 6.0]]);
        assert_eq!(own.keep(Some(&[2, 0])), vec![[5.0, 6.0], [1.0, 2.0]]);
        let shared: Decoded<2> = Decoded::Shared(Rc::new(vec![1.0, 2.0, 3.0, 4.0]));
        assert_eq!(shared.len(), 2);
        assert_eq!(shared.keep(None), vec![[1.0, 2.0], [3.0, 4.0]]);
    }
}
