//! Buffers: from a base64 data URI, the GLB binary chunk, or a file named by
//! a relative URI inside the model's folder. A URI with a scheme (`file:`,
//! `http:`, a drive letter) or an absolute path is refused, percent escapes
//! are decoded before the path is confined (so `%2e%2e/` is `../`), only
//! regular files are opened and at most `byteLength` bytes are read.
//!
//! glTF images are never opened: projtex draws no textures.

use std::path::Path;

use base64::Engine as _;

use super::checks::MAX_BUFFER_BYTES;
use super::Problem;
use crate::confine::{ConfineError, Folder};

pub fn load_buffers(root: &gltf_json::Root, base: &Path, bin: Option<&[u8]>) -> Result<Vec<Vec<u8>>, Problem> {
    // The model's folder, opened once when a buffer is a file: every
    // buffer is opened beneath this handle, so swapping a sub-folder for a
    // symlink while the model loads cannot redirect a read.
    let folder = std::cell::OnceCell::new();
    root.buffers
        .iter()
        .enumerate()
        .map(|(k, b)| load_buffer(k, b, base, &folder, bin))
        .collect()
}

fn load_buffer(
    k: usize,
    buffer: &gltf_json::Buffer,
    base: &Path,
    folder: &std::cell::OnceCell<Folder>,
    bin: Option<&[u8]>,
) -> Result<Vec<u8>, Problem> {
    let len = buffer.byte_length.0;
    if len > MAX_BUFFER_BYTES {
        return Err(Problem::Limit {
            what: format!("buffers[{k}].byteLength is {len} bytes"),
            limit: MAX_BUFFER_BYTES,
        });
    }
    // Fits: MAX_BUFFER_BYTES is below usize::MAX on every target this builds for.
    let want = len as usize;
    let Some(uri) = &buffer.uri else {
        let chunk = match (k, bin) {
            (0, Some(b)) => b,
            _ => {
                return Err(Problem::Buffers(format!(
                    "buffers[{k}] has no uri and is not the GLB binary chunk"
                )))
            }
        };
        // The chunk may be padded by up to 3 bytes past byteLength.
        return chunk.get(..want).map(<[u8]>::to_vec).ok_or_else(|| {
            Problem::Buffers(format!(
                "buffers[{k}].byteLength is {len} but the GLB binary chunk has {} bytes",
                chunk.len()
            ))
        });
    };
    let at = |what: String| Problem::Buffers(format!("buffers[{k}].uri {}: {what}", shown(uri)));
    if let Some(rest) = uri.strip_prefix("data:") {
        let data = decode_data_uri(rest).map_err(at)?;
        if data.len() < want {
            return Err(at(format!("holds {} bytes, fewer than byteLength {len}", data.len())));
        }
        let mut data = data;
        data.truncate(want);
        return Ok(data);
    }
    let path = relative_path(uri).map_err(at)?;
    let refused = |e: ConfineError| match e {
        ConfineError::Io(source) => Problem::BufferFile {
            what: format!("buffers[{k}].uri {}", shown(uri)),
            source,
        },
        e => at(confine_message(e)),
    };
    let folder = match folder.get() {
        Some(f) => f,
        None => {
            let f = Folder::open(base).map_err(refused)?;
            folder.get_or_init(|| f)
        }
    };
    folder
        .open_file(Path::new(&path))
        .and_then(|f| f.read_prefix(len))
        .map_err(refused)
}

fn confine_message(e: ConfineError) -> String {
    match e {
        ConfineError::Outside { root } => format!(
            "leads outside the model's folder {} (files beside the model only)",
            root.display()
        ),
        ConfineError::Absolute { .. } => "is an absolute path; only paths relative to the model are read".into(),
        other => other.to_string(),
    }
}

/// The URI as quoted in messages: at most 120 characters, control
/// characters escaped.
fn shown(uri: &str) -> String {
    let mut s: String = uri.chars().take(120).collect::<String>().escape_debug().collect();
    if uri.chars().count() > 120 {
        s.push('…');
    }
    format!("\"{s}\"")
}

/// A relative URI reference turned into a path: no scheme, no absolute
/// path, percent escapes decoded to valid UTF-8 with no NUL.
pub fn relative_path(uri: &str) -> Result<String, String> {
    if let Some(colon) = uri.find(':') {
        let scheme = uri.get(..colon).unwrap_or_default();
        let is_scheme = !scheme.is_empty()
            && scheme.chars().all(|c| c.is_ascii_alphanumeric() || "+-.".contains(c))
            && !scheme.contains('/');
        if is_scheme {
            return Err(format!(
                "URIs with a scheme ({scheme}:) are not read; only paths relative to the model and data URIs"
            ));
        }
    }
    let decoded = percent_encoding::percent_decode_str(uri)
        .decode_utf8()
        .map_err(|_| "percent-decodes to bytes that are not UTF-8".to_string())?;
    if decoded.contains('\0') {
        return Err("percent-decodes to a NUL byte".into());
    }
    if decoded.starts_with('/') || decoded.starts_with('\\') {
        return Err("is an absolute path; only paths relative to the model are read".into());
    }
    if decoded.is_empty() {
        return Err("is empty".into());
    }
    Ok(decoded.into_owned())
}

/// The payload of a `data:` URI (after the scheme). Only base64 payloads
/// carry binary data in glTF.
fn decode_data_uri(rest: &str) -> Result<Vec<u8>, String> {
    let (meta, payload) = rest
        .split_once(',')
        .ok_or("is a data URI without a comma before its payload")?;
    if !meta.ends_with(";base64") {
        return Err("is a data URI that is not base64-encoded".into());
    }
    let engine = base64::engine::GeneralPurpose::new(
        &base64::alphabet::STANDARD,
        base64::engine::GeneralPurposeConfig::new()
            .with_decode_padding_mode(base64::engine::DecodePaddingMode::Indifferent)
            .with_decode_allow_trailing_bits(true),
    );
    engine
        .decode(payload.trim_end())
        .map_err(|e| format!("has an invalid base64 payload: {e}"))
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    #[test]
    fn uris_are_relative_paths_or_refused() {
        assert_eq!(relative_path("a%20b.bin").unwrap(), "a b.bin");
        assert_eq!(relative_path("%2e%2e/x.bin").unwrap(), "../x.bin");
        assert!(relative_path("file:///etc/passwd").unwrap_err().contains("file:"));
        assert!(relative_path("http://example/x.bin").unwrap_err().contains("http:"));
        assert!(relative_path("C:\\models\\x.bin").unwrap_err().contains("C:"));
        assert!(relative_path("/etc/passwd").unwrap_err().contains("absolute"));
        assert!(relative_path("%2Fetc%2Fpasswd").unwrap_err().contains("absolute"));
        assert!(relative_path("%FF%FE.bin").unwrap_err().contains("UTF-8"));
        assert!(relative_path("a%00.bin").unwrap_err().contains("NUL"));
        assert_eq!(
            decode_data_uri("application/octet-stream;base64,AAECAw").unwrap(),
            vec![0, 1, 2, 3]
        );
        assert!(decode_data_uri("text/plain,hello").is_err());
        assert!(shown(&"x".repeat(500)).ends_with("…\""));
    }
}
