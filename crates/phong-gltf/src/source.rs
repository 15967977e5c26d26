//! Bytes from outside the JSON: the GLB binary chunk, data URIs and files beside the
//! glTF, each bounded and each URI confined to the glTF's folder.

use std::io::Read;
use std::path::{Component, Path, PathBuf};

use base64::Engine;
use phong_scene::Image;

use crate::Limits;
use crate::accessor::{BufferBytes, Buffers};
use crate::error::ImportError;
use crate::material::ImageFacts;

/// Reads a whole file, refusing one larger than `limit` bytes, and anything that is not
/// a regular file before opening it: opening a FIFO blocks until a writer comes (for
/// ever), and a device such as `/dev/zero` never ends.
pub(crate) fn read_file_bounded(path: &Path, limit: u64) -> Result<Vec<u8>, ImportError> {
    let io = |source| ImportError::Io {
        path: path.to_path_buf(),
        source,
    };
    if !std::fs::metadata(path).map_err(io)?.is_file() {
        return Err(io(std::io::Error::new(
            std::io::ErrorKind::InvalidInput,
            "not a regular file (a FIFO, device or folder is not read)",
        )));
    }
    let file = std::fs::File::open(path).map_err(io)?;
    let len = file.metadata().map_err(io)?.len();
    if len > limit {
        return Err(ImportError::Limit {
            what: format!("the size of {}", path.display()),
            value: len,
            limit,
        });
    }
    let mut bytes = Vec::with_capacity(len as usize);
    file.take(limit + 1).read_to_end(&mut bytes).map_err(io)?;
    if bytes.len() as u64 > limit {
        return Err(ImportError::Limit {
            what: format!("the size of {}", path.display()),
            value: bytes.len() as u64,
            limit,
        });
    }
    Ok(bytes)
}

/// The chunk type of a GLB's JSON chunk ("JSON", little-endian).
const GLB_JSON_CHUNK: u32 = 0x4E4F_534A;

/// The chunk type of a GLB's binary chunk ("BIN\0", little-endian).
const GLB_BIN_CHUNK: u32 = 0x004E_4942;

/// Splits a GLB container (glTF 2.0 binary, version 2) into its JSON chunk and optional
/// BIN chunk, checking every length: the header's total against the bytes, each chunk
/// against what remains, 4-byte alignment, JSON first, BIN (if any) second.
pub(crate) fn split_glb(bytes: &[u8]) -> Result<(&[u8], Option<&[u8]>), ImportError> {
    let bad = |reason: String| ImportError::Parse(format!("GLB container: {reason}"));
    let word = |at: usize| -> Option<u32> {
        bytes
            .get(at..at + 4)
            .map(|b| u32::from_le_bytes([b[0], b[1], b[2], b[3]]))
    };
    let (Some(version), Some(total)) = (word(4), word(8)) else {
        return Err(bad("shorter than its 12-byte header".to_owned()));
    };
    if version != 2 {
        return Err(bad(format!("version {version}, only 2 is glTF 2.0")));
    }
    if total as usize != bytes.len() {
        return Err(bad(format!(
            "header declares {total} bytes, the file has {}",
            bytes.len()
        )));
    }
    let mut at = 12;
    let mut json = None;
    let mut bin = None;
    let mut chunk = 0;
    while at < bytes.len() {
        let (Some(length), Some(kind)) = (word(at), word(at + 4)) else {
            return Err(bad(format!("chunk header at byte {at} is cut off")));
        };
        let length = length as usize;
        let start = at + 8;
        let end = start
            .checked_add(length)
            .filter(|&e| e <= bytes.len())
            .ok_or_else(|| {
                bad(format!(
                    "chunk at byte {at} declares {length} bytes, past the end"
                ))
            })?;
        if !length.is_multiple_of(4) {
            return Err(bad(format!(
                "chunk at byte {at} has length {length}, not a multiple of 4"
            )));
        }
        match kind {
            GLB_JSON_CHUNK if json.is_none() && at == 12 => json = Some(&bytes[start..end]),
            // The BIN chunk, if any, is the second.
            GLB_BIN_CHUNK if chunk == 1 => bin = Some(&bytes[start..end]),
            GLB_JSON_CHUNK | GLB_BIN_CHUNK => {
                return Err(bad(format!("unexpected or duplicate chunk at byte {at}")));
            }
            _ => {} // unknown chunk types are skipped, as the specification says
        }
        at = end;
        chunk += 1;
    }
    let json = json.ok_or_else(|| bad("no JSON chunk".to_owned()))?;
    if json.is_empty() {
        return Err(bad("empty JSON chunk".to_owned()));
    }
    Ok((json, bin))
}

/// What a URI refers to.
enum Resolved {
    /// Decoded `data:` URI contents.
    Data(Vec<u8>),
    /// A file inside the base folder.
    File(PathBuf),
}

/// Resolves a glTF URI: `data:` URIs are decoded; relative paths (percent-decoded)
/// must stay inside `base`, with no `..`, root or drive, and no symbolic link out.
fn resolve(
    uri: &str,
    base: Option<&Path>,
    what: &'static str,
    index: usize,
) -> Result<Resolved, ImportError> {
    let refuse = |reason: &'static str| ImportError::UriRefused {
        what,
        index,
        uri: uri.chars().take(200).collect(),
        reason,
    };
    if let Some(rest) = uri.strip_prefix("data:") {
        let (header, payload) = rest
            .split_once(',')
            .ok_or_else(|| refuse("a data URI without a comma"))?;
        let bytes = if header.ends_with(";base64") {
            base64::engine::general_purpose::STANDARD
                .decode(payload.trim())
                .map_err(|_| refuse("a data URI whose base64 is malformed"))?
        } else {
            percent_encoding::percent_decode_str(payload).collect()
        };
        return Ok(Resolved::Data(bytes));
    }
    if uri.contains("://")
        || uri
            .split_once(':')
            .is_some_and(|(scheme, _)| scheme.len() > 1 && !scheme.contains('/'))
    {
        return Err(refuse("only relative paths and data: URIs are read"));
    }
    let decoded = percent_encoding::percent_decode_str(uri)
        .decode_utf8()
        .map_err(|_| refuse("percent-encoding does not decode to UTF-8"))?;
    let relative = Path::new(decoded.as_ref());
    for component in relative.components() {
        match component {
            Component::Normal(_) | Component::CurDir => {}
            Component::ParentDir => return Err(refuse("it leaves the glTF's folder (..)")),
            Component::RootDir | Component::Prefix(_) => {
                return Err(refuse("it is an absolute path"));
            }
        }
    }
    let base = base.ok_or_else(|| refuse("the glTF was not read from a folder"))?;
    let path = base.join(relative);
    // A symbolic link may still point out of the folder.
    if let (Ok(real), Ok(real_base)) = (path.canonicalize(), base.canonicalize())
        && !real.starts_with(&real_base)
    {
        return Err(refuse("a symbolic link leads out of the glTF's folder"));
    }
    Ok(Resolved::File(path))
}

/// The files beside the glTF that its buffers and images name (each once, in the order
/// first named): what the import reads, and so what no output may write over. URIs that
/// are refused or are `data:` name none.
pub(crate) fn referenced_files(document: &gltf::Document, base: Option<&Path>) -> Vec<PathBuf> {
    let json = document.as_json();
    let buffers = json.buffers.iter().map(|b| ("buffer", b.uri.as_deref()));
    let images = json.images.iter().map(|i| ("image", i.uri.as_deref()));
    let mut files: Vec<PathBuf> = Vec::new();
    for (index, (what, uri)) in buffers.chain(images).enumerate() {
        let Some(uri) = uri.filter(|u| !u.starts_with("data:")) else {
            continue;
        };
        if let Ok(Resolved::File(path)) = resolve(uri, base, what, index)
            && !files.contains(&path)
        {
            files.push(path);
        }
    }
    files
}

/// Every buffer's bytes, each at least as long as its declared `byteLength`, or why it
/// is unavailable: the error is raised only when an accessor or image reads that buffer,
/// so a broken buffer nothing uses does not stop the import. A file that several
/// buffers name is read once and shared (a few hundred buffers naming one 20 MB file
/// would otherwise hold gigabytes).
pub(crate) fn load_buffers<'a>(
    document: &gltf::Document,
    blob: Option<&'a [u8]>,
    base: Option<&Path>,
    limits: &Limits,
) -> Vec<Result<BufferBytes<'a>, String>> {
    let mut files_read: std::collections::HashMap<PathBuf, std::sync::Arc<Vec<u8>>> =
        std::collections::HashMap::new();
    document
        .buffers()
        .map(|buffer| {
            let index = buffer.index();
            let bytes: BufferBytes<'a> = match buffer.source() {
                gltf::buffer::Source::Bin => BufferBytes::Borrowed(blob.ok_or_else(|| {
                    format!("buffer {index}: refers to the GLB binary chunk, but the file has none")
                })?),
                gltf::buffer::Source::Uri(uri) => {
                    match resolve(uri, base, "buffer", index).map_err(|e| e.to_string())? {
                        Resolved::Data(bytes) => BufferBytes::Shared(std::sync::Arc::new(bytes)),
                        Resolved::File(path) => {
                            if let Some(bytes) = files_read.get(&path) {
                                BufferBytes::Shared(bytes.clone())
                            } else {
                                let bytes = std::sync::Arc::new(
                                    read_file_bounded(&path, limits.max_file_bytes)
                                        .map_err(|e| format!("buffer {index}: {e}"))?,
                                );
                                files_read.insert(path, bytes.clone());
                                BufferBytes::Shared(bytes)
                            }
                        }
                    }
                }
            };
            if bytes.len() < buffer.length() {
                return Err(format!(
                    "buffer {index}: holds {} bytes but declares byteLength {}",
                    bytes.len(),
                    buffer.length()
                ));
            }
            Ok(bytes)
        })
        .collect()
}

/// An image decoded to RGBA8 (width, height, texels), or why it could not be.
type Decoded = Result<(u32, u32, Vec<u8>), String>;

/// Decodes every image; one that is missing, refused, too large or undecodable is
/// replaced by a 1x1 white image with a warning (materials then drop nothing, and the
/// texture modulates by 1).
///
/// Each image may take what is left of the file's total texel budget, in file order:
/// the sizes are read from the headers first, then the admitted images decoded in
/// parallel, one per core at a time, so that at most that many encoded files are held
/// at once.
pub(crate) fn load_images(
    document: &gltf::Document,
    buffers: &Buffers<'_>,
    base: Option<&Path>,
    limits: &Limits,
    warnings: &mut Vec<String>,
) -> (Vec<Image>, ImageFacts) {
    let mut remaining = limits.max_total_image_texels;
    let images: Vec<gltf::Image<'_>> = document.images().collect();
    let needs_mean = crate::material::metallic_roughness_images(document);
    // The core count (cgroup files are read for it) only where there is work to share.
    let window = if images.len() > 1 {
        std::thread::available_parallelism().map_or(1, std::num::NonZero::get)
    } else {
        1
    };
    let mut out = Vec::with_capacity(images.len());
    let mut means = Vec::with_capacity(images.len());
    for chunk in images.chunks(window) {
        // Sources and sizes in file order, each image's limit what is left of the total.
        let admitted: Vec<(Limits, Result<Vec<u8>, String>)> = chunk
            .iter()
            .map(|image| {
                let image_limits = Limits {
                    max_image_texels: limits.max_image_texels.min(remaining),
                    ..*limits
                };
                let bytes = encoded_image(document, image, buffers, base, &image_limits).and_then(
                    |bytes| {
                        let (width, height) = texture_size(&bytes, &image_limits)?;
                        remaining = remaining.saturating_sub(u64::from(width) * u64::from(height));
                        Ok(bytes)
                    },
                );
                (image_limits, bytes)
            })
            .collect();
        // Each image decoded, and where a metallic-roughness texture uses it, its
        // channel means taken at once, on the same thread.
        let decode = |(image, (image_limits, bytes)): (
            &gltf::Image<'_>,
            &(Limits, Result<Vec<u8>, String>),
        )| {
            let decoded = bytes
                .as_ref()
                .map_err(Clone::clone)
                .and_then(|bytes| decode_texture(bytes, image_limits));
            let mean = match &decoded {
                Ok((_, _, rgba8)) if needs_mean[image.index()] => {
                    Some(crate::material::mean_green_blue(rgba8))
                }
                _ => None,
            };
            (decoded, mean)
        };
        // Scoped threads, not a pool: nothing is left running once the images are done.
        let decoded: Vec<(Decoded, Option<(f32, f32)>)> = std::thread::scope(|scope| {
            let mut work = chunk.iter().zip(&admitted);
            let first = work.next()?;
            let others: Vec<_> = work.map(|a| scope.spawn(move || decode(a))).collect();
            let mut decoded = vec![decode(first)];
            for other in others {
                decoded.push(
                    other
                        .join()
                        .unwrap_or_else(|panic| std::panic::resume_unwind(panic)),
                );
            }
            Some(decoded)
        })
        .unwrap_or_default();
        for ((image, (image_limits, _)), (result, mean)) in chunk.iter().zip(&admitted).zip(decoded)
        {
            let loaded = image_or_white(document, image, image_limits, limits, result, warnings);
            // The white stand-in's means, where the decode gave none.
            means.push(mean.or_else(|| {
                needs_mean[image.index()].then(|| crate::material::mean_green_blue(&loaded.rgba8))
            }));
            out.push(loaded);
        }
    }
    (
        out,
        ImageFacts {
            mean_green_blue: means,
        },
    )
}

/// The decoded image, or for a failure a 1x1 white one and a warning naming the image
/// and the reason.
fn image_or_white(
    document: &gltf::Document,
    image: &gltf::Image<'_>,
    image_limits: &Limits,
    limits: &Limits,
    result: Decoded,
    warnings: &mut Vec<String>,
) -> Image {
    let index = image.index();
    let uri = document.as_json().images[index].uri.as_deref();
    let name = image
        .name()
        .map(str::to_owned)
        .or_else(|| uri.filter(|u| !u.starts_with("data:")).map(str::to_owned));
    match result {
        Ok((width, height, rgba8)) => Image {
            name,
            width,
            height,
            rgba8,
        },
        Err(reason) => {
            let reason = if image_limits.max_image_texels < limits.max_image_texels {
                format!(
                    "{reason} (what is left of the file's total of {} texels)",
                    limits.max_total_image_texels
                )
            } else {
                reason
            };
            let label = match &name {
                Some(n) => format!("image {index} ({n})"),
                None => format!("image {index}"),
            };
            warnings.push(format!("{label}: {reason}; a white texel is used instead"));
            Image {
                name,
                width: 1,
                height: 1,
                rgba8: vec![255; 4],
            }
        }
    }
}

/// The encoded bytes of an image (from its buffer view, data URI or file).
fn encoded_image(
    document: &gltf::Document,
    image: &gltf::Image<'_>,
    buffers: &Buffers<'_>,
    base: Option<&Path>,
    limits: &Limits,
) -> Result<Vec<u8>, String> {
    // Read the source from the JSON: `gltf::Image::source` unwraps a missing mimeType or uri.
    let json = &document.as_json().images[image.index()];
    let bytes: Vec<u8> = if let Some(view_index) = json.buffer_view.as_ref() {
        let view = document
            .views()
            .nth(view_index.value())
            .ok_or("its bufferView does not exist")?;
        let buffer = buffers
            .get(view.buffer().index())
            .ok_or("its buffer view names a missing buffer")?
            .as_ref()
            .map_err(Clone::clone)?;
        let end = view
            .offset()
            .checked_add(view.length())
            .filter(|&e| e <= buffer.len());
        match end {
            Some(end) => buffer[view.offset()..end].to_vec(),
            None => {
                return Err(format!(
                    "buffer view {} runs past the end of its buffer",
                    view.index()
                ));
            }
        }
    } else if let Some(uri) = json.uri.as_deref() {
        match resolve(uri, base, "image", image.index()).map_err(|e| e.to_string())? {
            Resolved::Data(bytes) => bytes,
            Resolved::File(path) => {
                read_file_bounded(&path, limits.max_file_bytes).map_err(|e| e.to_string())?
            }
        }
    } else {
        return Err("it has neither a uri nor a bufferView".to_owned());
    };
    Ok(bytes)
}

/// The width and height in an encoded texture's header, refused over
/// `limits.max_image_texels`, or when decoding it would take more bytes than the RGBA8
/// image of that many texels ([`decode_bytes_limit`]): a 16-bit texel takes up to 8.
fn texture_size(bytes: &[u8], limits: &Limits) -> Result<(u32, u32), String> {
    use image::ImageDecoder as _;
    let decoder = bounded_reader(bytes, limits)?
        .into_decoder()
        .map_err(|e| format!("cannot decode it: {e}"))?;
    let (width, height) = decoder.dimensions();
    if u64::from(width) * u64::from(height) > limits.max_image_texels {
        return Err(format!(
            "{width}x{height} texels is over the limit of {}",
            limits.max_image_texels
        ));
    }
    let decode_bytes = decoder.total_bytes();
    if decode_bytes > decode_bytes_limit(limits) {
        return Err(format!(
            "{width}x{height} texels of {:?} take {decode_bytes} bytes to decode, over the limit of {} \
             (4 bytes for each of the {} texels an image may have)",
            decoder.color_type(),
            decode_bytes_limit(limits),
            limits.max_image_texels
        ));
    }
    Ok((width, height))
}

/// The most bytes one image's decoder may allocate: 4 per texel of the image limit, so
/// that a 16-bit image costs no more memory than an 8-bit one may.
fn decode_bytes_limit(limits: &Limits) -> u64 {
    limits.max_image_texels.saturating_mul(4)
}

/// A reader of encoded image `bytes` (format guessed from the content) whose
/// allocations are bounded by `limits`.
fn bounded_reader<'a>(
    bytes: &'a [u8],
    limits: &Limits,
) -> Result<image::ImageReader<std::io::Cursor<&'a [u8]>>, String> {
    let mut reader = image::ImageReader::new(std::io::Cursor::new(bytes))
        .with_guessed_format()
        .map_err(|e| format!("cannot read its format: {e}"))?;
    let mut image_limits = image::Limits::default();
    let side = u32::try_from(limits.max_image_texels).unwrap_or(u32::MAX);
    image_limits.max_image_width = Some(side.min(1 << 16));
    image_limits.max_image_height = Some(side.min(1 << 16));
    image_limits.max_alloc = Some(decode_bytes_limit(limits));
    reader.limits(image_limits);
    Ok(reader)
}

/// Decodes an encoded texture (PNG or JPEG) to RGBA8: width, height, texels. The header's
/// size is checked against `limits.max_image_texels` before anything is decoded, and the
/// decoder's allocations are bounded to 4 bytes a texel of that limit, so a hostile image
/// costs at most about `8 * max_image_texels` bytes (the decode and its RGBA8 copy).
pub fn decode_texture(bytes: &[u8], limits: &Limits) -> Result<(u32, u32, Vec<u8>), String> {
    texture_size(bytes, limits)?;
    let decoded = bounded_reader(bytes, limits)?
        .decode()
        .map_err(|e| format!("cannot decode it: {e}"))?;
    let rgba = decoded.into_rgba8();
    Ok((rgba.width(), rgba.height(), rgba.into_raw()))
}
