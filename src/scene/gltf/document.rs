//! Opening a glTF 2.0 file (`.gltf` with external or embedded buffers, or binary `.glb`):
//! the parsed document and its buffers, with every failure an error naming the file.

use crate::error::{Error, Result};
use std::path::{Path, PathBuf};

/// A glTF file's JSON document and buffer contents.
pub struct Document {
    /// The file it was read from (named in every message).
    pub file: PathBuf,
    /// The parsed, validated document.
    pub doc: gltf::Document,
    /// Contents of every buffer, in order.
    pub buffers: Vec<Vec<u8>>,
}

impl std::fmt::Debug for Document {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Document({})", self.file.display())
    }
}

/// Extensions a file may require: the renderer reads them (the material ones it cannot
/// fully reproduce are named in warnings).
const REQUIRED_OK: &[&str] = &[
    "KHR_mesh_quantization",
    "KHR_lights_punctual",
    "KHR_materials_specular",
    "KHR_materials_emissive_strength",
    "KHR_texture_transform",
];

/// The GLB header's magic number, "glTF".
const GLB_MAGIC: &[u8; 4] = b"glTF";

/// Checks a GLB's 12-byte header before the `gltf` crate sees it (it would subtract the
/// header size from a declared length smaller than it).
fn check_glb_header(data: &[u8], file: &Path) -> Result<()> {
    if data.len() < 20 {
        return Err(Error::file(file, format!("truncated GLB: {} bytes, less than a header and a chunk", data.len())));
    }
    let version = u32::from_le_bytes([data[4], data[5], data[6], data[7]]);
    let length = u32::from_le_bytes([data[8], data[9], data[10], data[11]]) as usize;
    if version != 2 {
        return Err(Error::file(file, format!("GLB version {version}: only glTF 2.0 is supported")));
    }
    if length < 20 || length > data.len() {
        return Err(Error::file(
            file,
            format!("truncated GLB: the header declares {length} bytes, the file has {}", data.len()),
        ));
    }
    Ok(())
}

/// What the crate's validation skips and its readers then unwrap (gltf-json 1.4.1): animation
/// channels' targets (only their sampler is checked), and an image's source (neither a uri nor
/// a bufferView, or a bufferView without a mimeType).
fn check_what_validation_skips(root: &gltf::json::Root, file: &Path) -> Result<()> {
    for (i, image) in root.images.iter().enumerate() {
        if image.buffer_view.is_some() && image.mime_type.is_none() {
            return Err(Error::file(file, format!("image {i} is in a bufferView but has no mimeType")));
        }
        if image.buffer_view.is_none() && image.uri.is_none() {
            return Err(Error::file(file, format!("image {i} has neither a uri nor a bufferView")));
        }
    }
    for (a, animation) in root.animations.iter().enumerate() {
        for (c, channel) in animation.channels.iter().enumerate() {
            let target = &channel.target;
            if target.node.value() >= root.nodes.len() {
                return Err(Error::file(
                    file,
                    format!("animation {a} channel {c}: target node {} does not exist", target.node.value()),
                ));
            }
            if let gltf::json::validation::Checked::Invalid = target.path {
                return Err(Error::file(
                    file,
                    format!("animation {a} channel {c}: unknown target path (translation, rotation, scale or weights)"),
                ));
            }
        }
    }
    Ok(())
}

impl Document {
    /// Reads and validates `file` and loads its buffers (external `.bin` files are resolved
    /// against its folder; data URIs are decoded).
    pub fn open(file: &Path) -> Result<Self> {
        let data = std::fs::read(file).map_err(|e| Error::file(file, format!("cannot read: {e}")))?;
        if data.starts_with(GLB_MAGIC) {
            check_glb_header(&data, file)?;
        }
        // The crate is not written to be fed hostile files; a panic inside it is still a bad
        // file, not a crash.
        let parsed = std::panic::catch_unwind(|| gltf::Gltf::from_slice_without_validation(&data))
            .map_err(|_| Error::file(file, "malformed glTF (the parser gave up)"))?
            .map_err(|e| Error::file(file, format!("not a valid glTF 2.0 file: {e}")))?;
        let gltf::Gltf { document, blob } = parsed;
        // The crate's validation refuses required extensions it has no feature for, among
        // them KHR_mesh_quantization, which is only about accessor types (read here): check
        // the required list against what this reader supports, then validate the rest.
        let mut root = document.into_json();
        for ext in std::mem::take(&mut root.extensions_required) {
            if !REQUIRED_OK.contains(&ext.as_str()) {
                return Err(Error::file(file, format!("requires the extension {ext}, which dynadog does not support")));
            }
        }
        check_what_validation_skips(&root, file)?;
        let document = std::panic::catch_unwind(|| gltf::Document::from_json(root))
            .map_err(|_| Error::file(file, "malformed glTF (validation gave up)"))?
            .map_err(|e| Error::file(file, format!("not a valid glTF 2.0 file: {e}")))?;
        let base = file.parent().unwrap_or_else(|| Path::new("."));
        let buffers = std::panic::catch_unwind(|| gltf::import_buffers(&document, Some(base), blob))
            .map_err(|_| Error::file(file, "malformed glTF buffers"))?
            .map_err(|e| Error::file(file, format!("cannot load buffers: {e}")))?;
        Ok(Self { file: file.to_path_buf(), doc: document, buffers: buffers.into_iter().map(|b| b.0).collect() })
    }

    /// An error about this file.
    pub fn error(&self, message: impl Into<String>) -> Error {
        Error::file(&self.file, message)
    }

    /// The encoded bytes of image `image` (a buffer view, a data URI or a file next to the
    /// glTF).
    pub fn image_bytes(&self, image: &gltf::Image) -> Result<Vec<u8>> {
        let what = format!("image {}", image.index());
        match image.source() {
            gltf::image::Source::View { view, .. } => {
                let buffer = self
                    .buffers
                    .get(view.buffer().index())
                    .ok_or_else(|| self.error(format!("{what}: its bufferView names a missing buffer")))?;
                let end = view.offset().checked_add(view.length()).filter(|&e| e <= buffer.len());
                match end {
                    Some(end) => Ok(buffer[view.offset()..end].to_vec()),
                    None => Err(self.error(format!("{what}: its bufferView runs past the end of the buffer"))),
                }
            }
            gltf::image::Source::Uri { uri, .. } => {
                if let Some(rest) = uri.strip_prefix("data:") {
                    let (_, payload) = rest
                        .split_once(";base64,")
                        .ok_or_else(|| self.error(format!("{what}: only base64 data URIs are supported")))?;
                    use base64::Engine;
                    base64::engine::general_purpose::STANDARD
                        .decode(payload)
                        .map_err(|e| self.error(format!("{what}: bad base64 data: {e}")))
                } else {
                    let path = self.file.parent().unwrap_or_else(|| Path::new(".")).join(percent_decode(uri));
                    std::fs::read(&path)
                        .map_err(|e| self.error(format!("{what}: cannot read \"{}\": {e}", path.display())))
                }
            }
        }
    }
}

/// Decodes %XX escapes in a relative URI (glTF URIs are RFC 3986; file names with spaces
/// arrive as %20).
fn percent_decode(uri: &str) -> String {
    let bytes = uri.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'%'
            && i + 2 < bytes.len()
            && let Some(v) = std::str::from_utf8(&bytes[i + 1..i + 3]).ok().and_then(|h| u8::from_str_radix(h, 16).ok())
        {
            out.push(v);
            i += 3;
        } else {
            out.push(bytes[i]);
            i += 1;
        }
    }
    String::from_utf8_lossy(&out).into_owned()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn uris_are_percent_decoded() {
        assert_eq!(percent_decode("my%20dog.png"), "my dog.png");
        assert_eq!(percent_decode("plain.png"), "plain.png");
        assert_eq!(percent_decode("bad%2"), "bad%2");
    }

    #[test]
    fn truncated_glb_headers_are_refused() {
        let p = Path::new("x.glb");
        assert!(check_glb_header(b"glTF", p).unwrap_err().message.contains("truncated"));
        let mut h = b"glTF".to_vec();
        h.extend(2u32.to_le_bytes());
        h.extend(4u32.to_le_bytes()); // shorter than the header itself
        h.extend([0u8; 12]);
        assert!(check_glb_header(&h, p).unwrap_err().message.contains("declares 4 bytes"));
        h[8..12].copy_from_slice(&1000u32.to_le_bytes());
        assert!(check_glb_header(&h, p).unwrap_err().message.contains("declares 1000 bytes"));
    }
}
