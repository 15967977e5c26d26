//! Accessor decoding with every offset checked against the buffer it reads (the `gltf`
//! crate's reader slices without checks and has panicked on malformed and quantized
//! files). Handles byte strides, normalized integer components (KHR_mesh_quantization),
//! sparse substitution and accessors without a buffer view.

use gltf::accessor::{DataType, Dimensions};

use crate::error::ImportError;

/// The bytes of every buffer by index, or why that buffer is unavailable.
pub(crate) type Buffers<'a> = [Result<BufferBytes<'a>, String>];

/// A buffer's bytes: the GLB binary chunk borrowed from the file's bytes, or bytes read
/// or decoded for it, shared, so that a file several buffers name is held once.
#[derive(Clone)]
pub(crate) enum BufferBytes<'a> {
    /// The GLB's binary chunk.
    Borrowed(&'a [u8]),
    /// A file's bytes or a data URI's.
    /// (an `Arc` of the `Vec` read, so that sharing copies nothing).
    Shared(std::sync::Arc<Vec<u8>>),
}

/// The bytes the buffers hold, each file or chunk counted once however many buffers
/// share it (what the geometry budget grows with: sharing must not grow it).
pub(crate) fn held_bytes(buffers: &Buffers<'_>) -> u64 {
    let mut seen = std::collections::HashSet::new();
    let mut held = 0u64;
    for bytes in buffers.iter().flatten() {
        if seen.insert(bytes.as_ptr()) {
            held = held.saturating_add(bytes.len() as u64);
        }
    }
    held
}

impl std::ops::Deref for BufferBytes<'_> {
    type Target = [u8];

    fn deref(&self) -> &[u8] {
        match self {
            BufferBytes::Borrowed(bytes) => bytes,
            BufferBytes::Shared(bytes) => bytes,
        }
    }
}

fn component_size(t: DataType) -> usize {
    match t {
        DataType::I8 | DataType::U8 => 1,
        DataType::I16 | DataType::U16 => 2,
        DataType::U32 | DataType::F32 => 4,
    }
}

fn component_count(d: Dimensions) -> usize {
    match d {
        Dimensions::Scalar => 1,
        Dimensions::Vec2 => 2,
        Dimensions::Vec3 => 3,
        Dimensions::Vec4 | Dimensions::Mat2 => 4,
        Dimensions::Mat3 => 9,
        Dimensions::Mat4 => 16,
    }
}

/// Appends `count` elements of `N` components of `SIZE` bytes to `out`, element `i` at
/// `offset + i * stride` of `bytes` (checked by the caller), each component by `convert`.
/// Tightly packed elements (the usual layout) go through one pass over fixed-size chunks,
/// which the compiler vectorises.
#[inline(always)]
fn fill<const N: usize, const SIZE: usize>(
    out: &mut Vec<[f32; N]>,
    bytes: &[u8],
    offset: usize,
    stride: usize,
    count: usize,
    convert: impl Fn([u8; SIZE]) -> f32,
) {
    let element = |raw: &[[u8; SIZE]]| {
        let mut e = [0.0f32; N];
        for (c, component) in e.iter_mut().zip(raw) {
            *c = convert(*component);
        }
        e
    };
    if stride == N * SIZE {
        let (components, _) = bytes[offset..offset + count * stride].as_chunks::<SIZE>();
        out.extend(components.chunks_exact(N).map(element));
    } else {
        out.extend((0..count).map(|i| {
            let start = offset + i * stride;
            element(bytes[start..start + N * SIZE].as_chunks::<SIZE>().0)
        }));
    }
}

/// Appends `count` decoded elements to `out` (see [`fill`]) with the component type
/// chosen once: floats as they are, integers normalized to [0, 1] or [-1, 1] when
/// `normalized`, else converted as integers.
fn decode_into<const N: usize>(
    out: &mut Vec<[f32; N]>,
    bytes: &[u8],
    (offset, stride, count): (usize, usize, usize),
    t: DataType,
    normalized: bool,
) {
    match (t, normalized) {
        (DataType::F32, _) => {
            // Tightly packed little-endian floats are the element arrays' bytes as they
            // stand: one copy instead of a conversion per component, when the slice is
            // aligned for f32 (glTF aligns accessors to their components), else `fill`
            // component by component.
            let packed = (stride == N * 4 && cfg!(target_endian = "little"))
                .then(|| {
                    bytemuck::try_cast_slice::<u8, f32>(&bytes[offset..offset + count * stride])
                        .ok()
                })
                .flatten();
            match packed {
                Some(floats) => out.extend_from_slice(floats.as_chunks::<N>().0),
                None => fill(out, bytes, offset, stride, count, f32::from_le_bytes),
            }
        }
        (DataType::U8, false) => fill(out, bytes, offset, stride, count, |[b]: [u8; 1]| {
            f32::from(b)
        }),
        (DataType::U8, true) => fill(out, bytes, offset, stride, count, |[b]: [u8; 1]| {
            f32::from(b) / 255.0
        }),
        (DataType::I8, false) => fill(out, bytes, offset, stride, count, |[b]: [u8; 1]| {
            f32::from(b as i8)
        }),
        (DataType::I8, true) => fill(out, bytes, offset, stride, count, |[b]: [u8; 1]| {
            (f32::from(b as i8) / 127.0).max(-1.0)
        }),
        (DataType::U16, false) => fill(out, bytes, offset, stride, count, |b| {
            f32::from(u16::from_le_bytes(b))
        }),
        (DataType::U16, true) => fill(out, bytes, offset, stride, count, |b| {
            f32::from(u16::from_le_bytes(b)) / 65535.0
        }),
        (DataType::I16, false) => fill(out, bytes, offset, stride, count, |b| {
            f32::from(i16::from_le_bytes(b))
        }),
        (DataType::I16, true) => fill(out, bytes, offset, stride, count, |b| {
            (f32::from(i16::from_le_bytes(b)) / 32767.0).max(-1.0)
        }),
        (DataType::U32, _) => fill(out, bytes, offset, stride, count, |b| {
            u32::from_le_bytes(b) as f32
        }),
    }
}

fn err(index: usize, reason: impl Into<String>) -> ImportError {
    ImportError::Accessor {
        index,
        reason: reason.into(),
    }
}

/// The bytes of a buffer view, checked against its buffer.
fn view_bytes<'a>(
    view: &gltf::buffer::View<'_>,
    buffers: &'a Buffers<'_>,
    accessor: usize,
) -> Result<&'a [u8], ImportError> {
    let buffer = buffers
        .get(view.buffer().index())
        .ok_or_else(|| {
            err(
                accessor,
                format!("buffer view {} names a missing buffer", view.index()),
            )
        })?
        .as_ref()
        .map_err(|reason| err(accessor, reason.clone()))?;
    let end = view.offset().checked_add(view.length());
    match end {
        Some(end) if end <= buffer.len() => Ok(&buffer[view.offset()..end]),
        _ => Err(err(
            accessor,
            format!(
                "buffer view {} (offset {}, length {}) runs past the end of buffer {} ({} bytes)",
                view.index(),
                view.offset(),
                view.length(),
                view.buffer().index(),
                buffer.len()
            ),
        )),
    }
}

/// Checks that `count` elements of `element_size` bytes at `offset` with `stride` fit in
/// `len` bytes.
fn check_fits(
    accessor: usize,
    what: &str,
    count: usize,
    element_size: usize,
    offset: usize,
    stride: usize,
    len: usize,
) -> Result<(), ImportError> {
    if count == 0 {
        return Ok(());
    }
    let last = (count - 1)
        .checked_mul(stride)
        .and_then(|v| v.checked_add(offset))
        .and_then(|v| v.checked_add(element_size));
    match last {
        Some(end) if end <= len => Ok(()),
        _ => Err(err(
            accessor,
            format!(
                "{what}: {count} elements of {element_size} bytes (stride {stride}, offset {offset}) do not fit in {len} bytes"
            ),
        )),
    }
}

/// The accessor's element count, refused above `max_elements`.
fn element_count(accessor: &gltf::Accessor<'_>, max_elements: usize) -> Result<usize, ImportError> {
    let count = accessor.count();
    if count > max_elements {
        return Err(ImportError::Limit {
            what: format!("the element count of accessor {}", accessor.index()),
            value: count as u64,
            limit: max_elements as u64,
        });
    }
    Ok(count)
}

/// Reads an accessor as `N` floats per element (`N` must be its component count).
pub(crate) fn read_floats<const N: usize>(
    accessor: &gltf::Accessor<'_>,
    buffers: &Buffers<'_>,
    max_elements: usize,
) -> Result<Vec<[f32; N]>, ImportError> {
    let index = accessor.index();
    let t = accessor.data_type();
    let components = component_count(accessor.dimensions());
    if components != N {
        return Err(err(
            index,
            format!("has {components} components, {N} expected"),
        ));
    }
    let count = element_count(accessor, max_elements)?;
    let size = component_size(t);
    let element_size = size * N;
    let normalized = accessor.normalized();
    let mut out = Vec::with_capacity(count);
    if let Some(view) = accessor.view() {
        let bytes = view_bytes(&view, buffers, index)?;
        let stride = view.stride().unwrap_or(element_size);
        if stride < element_size {
            return Err(err(
                index,
                format!("byte stride {stride} is smaller than its element size {element_size}"),
            ));
        }
        check_fits(
            index,
            "data",
            count,
            element_size,
            accessor.offset(),
            stride,
            bytes.len(),
        )?;
        decode_into(
            &mut out,
            bytes,
            (accessor.offset(), stride, count),
            t,
            normalized,
        );
    } else {
        // No buffer view: zeros (sparse substitution may follow).
        out.resize(count, [0.0; N]);
    }
    if let Some(sparse) = accessor.sparse() {
        let n = sparse.count();
        if n > count {
            return Err(err(
                index,
                format!("sparse count {n} exceeds the accessor count {count}"),
            ));
        }
        let indices = sparse.indices();
        let index_bytes = view_bytes(&indices.view(), buffers, index)?;
        let index_size = match indices.index_type() {
            gltf::accessor::sparse::IndexType::U8 => 1,
            gltf::accessor::sparse::IndexType::U16 => 2,
            gltf::accessor::sparse::IndexType::U32 => 4,
        };
        check_fits(
            index,
            "sparse indices",
            n,
            index_size,
            indices.offset(),
            index_size,
            index_bytes.len(),
        )?;
        let values = sparse.values();
        let value_bytes = view_bytes(&values.view(), buffers, index)?;
        check_fits(
            index,
            "sparse values",
            n,
            element_size,
            values.offset(),
            element_size,
            value_bytes.len(),
        )?;
        let mut substitutes = Vec::with_capacity(n);
        decode_into(
            &mut substitutes,
            value_bytes,
            (values.offset(), element_size, n),
            t,
            normalized,
        );
        for (j, substitute) in substitutes.into_iter().enumerate() {
            let at = indices.offset() + j * index_size;
            let target = match index_size {
                1 => usize::from(index_bytes[at]),
                2 => usize::from(u16::from_le_bytes([index_bytes[at], index_bytes[at + 1]])),
                _ => u32::from_le_bytes([
                    index_bytes[at],
                    index_bytes[at + 1],
                    index_bytes[at + 2],
                    index_bytes[at + 3],
                ]) as usize,
            };
            let element = out.get_mut(target).ok_or_else(|| {
                err(
                    index,
                    format!("sparse index {target} is out of range for {count} elements"),
                )
            })?;
            *element = substitute;
        }
    }
    // A branch-free pass over the exponent bits (vectorised), the search only on failure.
    let any_non_finite = out.as_flattened().iter().fold(false, |any, v| {
        any | (v.to_bits() & 0x7f80_0000 == 0x7f80_0000)
    });
    if any_non_finite && let Some(bad) = out.iter().flatten().find(|v| !v.is_finite()) {
        return Err(err(index, format!("contains the non-finite value {bad}")));
    }
    Ok(out)
}

/// `count` integers of `SIZE` bytes from `bytes` at `offset`, `stride` apart (checked by
/// the caller); tightly packed ones (every index accessor the glTF spec allows) in one
/// pass over fixed-size chunks, which the compiler vectorises.
fn integers<const SIZE: usize>(
    bytes: &[u8],
    offset: usize,
    stride: usize,
    count: usize,
    convert: impl Fn([u8; SIZE]) -> u32,
) -> Vec<u32> {
    if stride == SIZE {
        let (words, _) = bytes[offset..offset + count * SIZE].as_chunks::<SIZE>();
        words.iter().map(|w| convert(*w)).collect()
    } else {
        (0..count)
            .map(|i| {
                let at = offset + i * stride;
                let (word, _) = bytes[at..at + SIZE].as_chunks::<SIZE>();
                convert(word[0])
            })
            .collect()
    }
}

/// Reads an index accessor (unsigned scalar).
pub(crate) fn read_indices(
    accessor: &gltf::Accessor<'_>,
    buffers: &Buffers<'_>,
    max_elements: usize,
) -> Result<Vec<u32>, ImportError> {
    let index = accessor.index();
    match accessor.data_type() {
        DataType::U8 | DataType::U16 | DataType::U32 => {}
        other => {
            return Err(err(
                index,
                format!("index component type {other:?} is not unsigned"),
            ));
        }
    }
    if accessor.normalized() {
        return Err(err(index, "indices must not be normalized"));
    }
    // Without sparse substitution, read in the integer type itself (exact for every u32).
    if accessor.sparse().is_none() {
        let count = element_count(accessor, max_elements)?;
        let Some(view) = accessor.view() else {
            return Ok(vec![0; count]);
        };
        let bytes = view_bytes(&view, buffers, index)?;
        let size = component_size(accessor.data_type());
        let stride = view.stride().unwrap_or(size);
        check_fits(
            index,
            "indices",
            count,
            size,
            accessor.offset(),
            stride,
            bytes.len(),
        )?;
        return Ok(match size {
            1 => integers::<1>(bytes, accessor.offset(), stride, count, |[b]| u32::from(b)),
            2 => integers::<2>(bytes, accessor.offset(), stride, count, |b| {
                u32::from(u16::from_le_bytes(b))
            }),
            _ => integers::<4>(bytes, accessor.offset(), stride, count, u32::from_le_bytes),
        });
    }
    // Sparse indices go through the general reader: exact up to 2^24.
    Ok(read_floats::<1>(accessor, buffers, max_elements)?
        .into_iter()
        .map(|[v]| v as u32)
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Packed floats decode to the same elements whether their bytes are aligned for f32
    /// (copied whole) or not (converted one by one), and strided ones too.
    #[test]
    fn packed_floats_decode_alike_at_any_alignment() {
        let values: Vec<f32> = (0..12).map(|i| i as f32 * 0.5 - 2.0).collect();
        let expected: Vec<[f32; 3]> = values.as_chunks::<3>().0.to_vec();
        let raw: Vec<u8> = values.iter().flat_map(|v| v.to_le_bytes()).collect();
        for shift in 0..4 {
            let mut bytes = vec![0xAA; shift];
            bytes.extend_from_slice(&raw);
            let mut out = Vec::new();
            decode_into::<3>(&mut out, &bytes, (shift, 12, 4), DataType::F32, false);
            assert_eq!(out, expected, "offset {shift}");
        }
        // Strided: each element followed by 4 bytes of something else.
        let strided: Vec<u8> = raw
            .chunks(12)
            .flat_map(|e| e.iter().copied().chain([0xFF; 4]))
            .collect();
        let mut out = Vec::new();
        decode_into::<3>(&mut out, &strided, (0, 16, 4), DataType::F32, false);
        assert_eq!(out, expected);
    }
}
