//! The file itself: read whole (a regular file of bounded size), split into
//! JSON and binary chunk when it is a GLB, parsed with gltf-json's schema,
//! and its required extensions checked against what projtex handles.

use std::path::Path;

use super::checks::MAX_FILE_BYTES;
use super::LoadError;
use crate::confine::{read_bounded, ConfineError, ReadError};

/// Required extensions that change nothing about geometry: materials,
/// textures, lights, metadata. projtex reads positions, normals, indices,
/// node transforms and the node graph, and none of these touch them.
pub const GEOMETRY_NEUTRAL: &[&str] = &[
    "KHR_texture_transform",
    "KHR_texture_basisu",
    "EXT_texture_webp",
    "EXT_texture_avif",
    "KHR_materials_anisotropy",
    "KHR_materials_clearcoat",
    "KHR_materials_diffuse_transmission",
    "KHR_materials_dispersion",
    "KHR_materials_emissive_strength",
    "KHR_materials_ior",
    "KHR_materials_iridescence",
    "KHR_materials_pbrSpecularGlossiness",
    "KHR_materials_sheen",
    "KHR_materials_specular",
    "KHR_materials_transmission",
    "KHR_materials_unlit",
    "KHR_materials_variants",
    "KHR_materials_volume",
    "KHR_lights_punctual",
    "EXT_lights_image_based",
    "KHR_xmp_json_ld",
];

/// Required extensions that change geometry and that this loader decodes.
pub const DECODED: &[&str] = &[
    "KHR_mesh_quantization",
    "EXT_mesh_gpu_instancing",
    "KHR_draco_mesh_compression",
];

pub struct File {
    pub root: gltf_json::Root,
    /// The GLB binary chunk, if any.
    pub bin: Option<Vec<u8>>,
}

pub fn read(path: &Path) -> Result<File, LoadError> {
    let bytes = read_bounded(path, MAX_FILE_BYTES).map_err(|e| match e {
        ReadError::TooLarge { len, limit } => LoadError::Limit {
            path: path.to_owned(),
            what: format!("the file has {len} bytes"),
            limit,
        },
        ReadError::Confine(ConfineError::Io(source)) => LoadError::Read {
            path: path.to_owned(),
            source,
        },
        ReadError::Confine(why) => LoadError::Refused {
            path: path.to_owned(),
            why,
        },
    })?;
    let parse = |message: String| LoadError::Parse {
        path: path.to_owned(),
        message,
    };
    let (json, bin) = if bytes.starts_with(b"glTF") {
        let (json, bin) = split_glb(&bytes).map_err(parse)?;
        (json, bin.map(<[u8]>::to_vec))
    } else {
        (&bytes[..], None)
    };
    let root: gltf_json::Root = serde_json::from_slice(json).map_err(|e| parse(e.to_string()))?;
    Ok(File { root, bin })
}

/// Splits a GLB container into its JSON chunk and optional BIN chunk. The
/// gltf crate's splitter subtracts the header size from the declared
/// length unchecked, so a declared length below 12 underflows; this one
/// checks every length against the bytes that are there.
pub fn split_glb(data: &[u8]) -> Result<(&[u8], Option<&[u8]>), String> {
    let u32_at = |at: usize| -> Option<u32> {
        let b = data.get(at..at.checked_add(4)?)?;
        Some(u32::from_le_bytes([*b.first()?, *b.get(1)?, *b.get(2)?, *b.get(3)?]))
    };
    let version = u32_at(4).ok_or("GLB header is shorter than 12 bytes")?;
    if version != 2 {
        return Err(format!("GLB version {version}; only version 2 is read"));
    }
    let declared = u32_at(8).ok_or("GLB header is shorter than 12 bytes")? as usize;
    if declared < 12 || declared > data.len() {
        return Err(format!(
            "GLB header declares {declared} bytes, but the file has {} (and the header alone is 12)",
            data.len()
        ));
    }
    let data = data.get(..declared).ok_or("GLB length")?;
    let mut at = 12usize;
    let mut json = None;
    let mut bin = None;
    while at < data.len() {
        let len = u32_at(at).ok_or_else(|| format!("GLB chunk header at byte {at} is cut off"))? as usize;
        let kind = u32_at(at + 4).ok_or_else(|| format!("GLB chunk header at byte {at} is cut off"))?;
        let start = at + 8;
        let end = start
            .checked_add(len)
            .filter(|&e| e <= data.len())
            .ok_or_else(|| format!("GLB chunk at byte {at} declares {len} bytes past the end of the file"))?;
        let body = data.get(start..end).ok_or("GLB chunk")?;
        match (&kind.to_le_bytes(), json.is_some()) {
            (b"JSON", false) => json = Some(body),
            (b"JSON", true) => return Err("GLB has a second JSON chunk".into()),
            (b"BIN\0", true) if bin.is_none() => bin = Some(body),
            (b"BIN\0", _) => return Err("GLB BIN chunk must be the single chunk after JSON".into()),
            // Unknown chunk types are to be ignored, as the spec says.
            _ if json.is_some() => {}
            _ => return Err("GLB's first chunk is not JSON".into()),
        }
        // Chunks are 4-byte aligned; a writer that forgot the padding at
        // the very end is tolerated.
        at = end.checked_add(3).map_or(data.len(), |e| e & !3);
    }
    Ok((json.ok_or("GLB has no JSON chunk")?, bin))
}

/// Accepts required extensions that leave geometry alone or that are
/// decoded, with a note each; refuses any other by name.
pub fn check_extensions(path: &Path, root: &gltf_json::Root) -> Result<Vec<String>, LoadError> {
    let mut notes = Vec::new();
    for ext in &root.extensions_required {
        if GEOMETRY_NEUTRAL.contains(&ext.as_str()) {
            notes.push(format!(
                "required extension {ext} accepted: it does not change geometry"
            ));
        } else if DECODED.contains(&ext.as_str()) {
            notes.push(format!("required extension {ext} decoded"));
        } else {
            let hint = match ext.as_str() {
                "EXT_meshopt_compression" => {
                    " (meshopt-compressed buffers are not decoded; re-export without it or with Draco)"
                }
                _ => "",
            };
            return Err(LoadError::Extension {
                path: path.to_owned(),
                extension: ext.clone(),
                hint,
            });
        }
    }
    Ok(notes)
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, clippy::indexing_slicing)]
    use super::*;

    fn glb(json: &[u8], bin: Option<&[u8]>, declared: Option<u32>) -> Vec<u8> {
        let mut out = b"glTF".to_vec();
        out.extend(2u32.to_le_bytes());
        out.extend([0; 4]);
        let pad = |v: &mut Vec<u8>, b: u8| {
            while v.len() % 4 != 0 {
                v.push(b)
            }
        };
        let mut j = json.to_vec();
        pad(&mut j, b' ');
        out.extend((j.len() as u32).to_le_bytes());
        out.extend(b"JSON");
        out.extend(&j);
        if let Some(b) = bin {
            let mut b = b.to_vec();
            pad(&mut b, 0);
            out.extend((b.len() as u32).to_le_bytes());
            out.extend(b"BIN\0");
            out.extend(&b);
        }
        let n = declared.unwrap_or(out.len() as u32);
        out[8..12].copy_from_slice(&n.to_le_bytes());
        out
    }

    #[test]
    fn glb_chunks_are_split_with_every_length_checked() {
        let g = glb(b"{}", Some(b"abc"), None);
        let (j, b) = split_glb(&g).unwrap();
        assert_eq!(j, b"{}  ");
        assert_eq!(b.unwrap(), b"abc\0");
        for declared in [0, 11, 4096] {
            let e = split_glb(&glb(b"{}", None, Some(declared))).unwrap_err();
            assert!(e.contains("declares"), "{e}");
        }
        let mut cut = glb(b"{}", Some(b"abc"), None);
        cut[12..16].copy_from_slice(&u32::MAX.to_le_bytes());
        assert!(split_glb(&cut).is_err());
        assert!(split_glb(b"glTF").is_err());
    }
}
