//! Accessor decoding with every offset checked against the buffer it reads (the `gltf`
//! crate's reader slices without checks and has panicked on malformed and quantized
//! files). Handles byte strides, normalized integer components (KHR_mesh_quantization),
//! sparse substitution and accessors without a buffer view.

use gltf::accessor::{DataType, Dimensions};

use crate::error::ImportError;

/// The bytes of every buffer by index, or why that buffer is unavailable.
pub(crate) type Buffers = [Result<Vec<u8>, String>];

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

/// One component as f32: floats as they are, integers normalized to [0, 1] or [-1, 1]
/// when `normalized`, else converted as integers.
fn decode(bytes: &[u8], t: DataType, normalized: bool) -> f32 {
    match t {
        DataType::F32 => f32::from_le_bytes([bytes[0], bytes[1], bytes[2], bytes[3]]),
        DataType::U8 => {
            let v = f32::from(bytes[0]);
            if normalized { v / 255.0 } else { v }
        }
        DataType::I8 => {
            let v = f32::from(bytes[0] as i8);
            if normalized { (v / 127.0).max(-1.0) } else { v }
        }
        DataType::U16 => {
            let v = f32::from(u16::from_le_bytes([bytes[0], bytes[1]]));
            if normalized { v / 65535.0 } else { v }
        }
        DataType::I16 => {
            let v = f32::from(i16::from_le_bytes([bytes[0], bytes[1]]));
            if normalized {
                (v / 32767.0).max(-1.0)
            } else {
                v
            }
        }
        DataType::U32 => u32::from_le_bytes([bytes[0], bytes[1], bytes[2], bytes[3]]) as f32,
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
    buffers: &'a Buffers,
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
    buffers: &Buffers,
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
    let mut out = vec![[0.0f32; N]; count];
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
        for (i, element) in out.iter_mut().enumerate() {
            let start = accessor.offset() + i * stride;
            for (k, c) in element.iter_mut().enumerate() {
                *c = decode(&bytes[start + k * size..], t, normalized);
            }
        }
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
        for j in 0..n {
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
            let start = values.offset() + j * element_size;
            for (k, c) in element.iter_mut().enumerate() {
                *c = decode(&value_bytes[start + k * size..], t, normalized);
            }
        }
    }
    if let Some(bad) = out.iter().flatten().find(|v| !v.is_finite()) {
        return Err(err(index, format!("contains the non-finite value {bad}")));
    }
    Ok(out)
}

/// Reads an index accessor (unsigned scalar).
pub(crate) fn read_indices(
    accessor: &gltf::Accessor<'_>,
    buffers: &Buffers,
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
    // Integers up to 2^24 are exact in f32; larger u32 indices are read exactly below.
    if accessor.data_type() == DataType::U32 && accessor.sparse().is_none() {
        let count = element_count(accessor, max_elements)?;
        let Some(view) = accessor.view() else {
            return Ok(vec![0; count]);
        };
        let bytes = view_bytes(&view, buffers, index)?;
        let stride = view.stride().unwrap_or(4);
        check_fits(
            index,
            "indices",
            count,
            4,
            accessor.offset(),
            stride,
            bytes.len(),
        )?;
        return Ok((0..count)
            .map(|i| {
                let at = accessor.offset() + i * stride;
                u32::from_le_bytes([bytes[at], bytes[at + 1], bytes[at + 2], bytes[at + 3]])
            })
            .collect());
    }
    Ok(read_floats::<1>(accessor, buffers, max_elements)?
        .into_iter()
        .map(|[v]| v as u32)
        .collect())
}
