//! glTF 2.0 loading: the default scene's node hierarchy walked with
//! transforms composed in f64; every mesh-carrying node instance becomes one
//! object.

use std::path::{Path, PathBuf};

use glam::{DMat3, DMat4, DQuat, DVec3};
use gltf::mesh::Mode;

use super::builder::{Primitive, SceneBuilder};
use super::Scene;

/// Required extensions that change nothing about geometry: accepted with a note.
const GEOMETRY_NEUTRAL: &[&str] = &[
    "KHR_texture_transform",
    "KHR_materials_clearcoat",
    "KHR_materials_transmission",
    "KHR_materials_sheen",
    "KHR_materials_specular",
    "KHR_materials_ior",
    "KHR_materials_volume",
    "KHR_materials_emissive_strength",
    "KHR_materials_unlit",
    "KHR_materials_pbrSpecularGlossiness",
    "KHR_materials_variants",
    "KHR_texture_basisu",
    "KHR_lights_punctual",
];

/// Node hierarchies deeper than this are treated as malformed (cycles are
/// invalid glTF, but a file must not be able to hang the loader).
const MAX_NODE_DEPTH: usize = 256;

#[derive(Debug, thiserror::Error)]
pub enum LoadError {
    #[error("{path}: cannot read: {source}")]
    Read { path: PathBuf, source: std::io::Error },
    #[error("{path}: not a valid glTF 2.0 file: {message}")]
    Parse { path: PathBuf, message: String },
    #[error("{path}: requires the extension {extension}, which projtex does not support{hint}")]
    Extension {
        path: PathBuf,
        extension: String,
        hint: &'static str,
    },
    #[error("{path}: cannot load buffers: {message}")]
    Buffers { path: PathBuf, message: String },
    #[error("{path}: {what}")]
    Malformed { path: PathBuf, what: String },
    #[error("{path}: the scene has no triangles to draw")]
    Empty { path: PathBuf },
}

/// Loads a `.gltf` or `.glb` file.
pub fn load(path: &Path) -> Result<Scene, LoadError> {
    let bytes = std::fs::read(path).map_err(|source| LoadError::Read {
        path: path.to_owned(),
        source,
    })?;
    let parse_err = |e: gltf::Error| LoadError::Parse {
        path: path.to_owned(),
        message: e.to_string(),
    };
    // Extensions first, so a Draco file is refused by name rather than by a
    // generic validation error.
    let unchecked = gltf::Gltf::from_slice_without_validation(&bytes).map_err(parse_err)?;
    let mut notes = Vec::new();
    for ext in unchecked.document.extensions_required() {
        if GEOMETRY_NEUTRAL.contains(&ext) {
            notes.push(format!(
                "required extension {ext} accepted: it does not change geometry"
            ));
        } else {
            let hint = if ext == "KHR_draco_mesh_compression" {
                " (Draco-compressed meshes are not decoded; re-export the model without Draco compression)"
            } else {
                ""
            };
            return Err(LoadError::Extension {
                path: path.to_owned(),
                extension: ext.to_owned(),
                hint,
            });
        }
    }
    // gltf-json's validator indexes accessors before checking the index
    // (it panics on a dangling POSITION reference), so check references first.
    check_references(unchecked.document.as_json()).map_err(|what| LoadError::Malformed {
        path: path.to_owned(),
        what,
    })?;
    drop(unchecked);
    let gltf = gltf::Gltf::from_slice(&bytes).map_err(parse_err)?;
    let base = path.parent().unwrap_or(Path::new("."));
    let buffers =
        gltf::import_buffers(&gltf.document, Some(base), gltf.blob.clone()).map_err(|e| LoadError::Buffers {
            path: path.to_owned(),
            message: e.to_string(),
        })?;
    let malformed = |what: String| LoadError::Malformed {
        path: path.to_owned(),
        what,
    };
    check_accessors(&gltf.document, &buffers).map_err(malformed)?;

    let name = path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    let mut builder = SceneBuilder::new(name);
    builder.notes = notes;
    let scene = gltf
        .document
        .default_scene()
        .or_else(|| gltf.document.scenes().next())
        .ok_or_else(|| malformed("the file has no scene".into()))?;
    for node in scene.nodes() {
        walk(&node, DMat4::IDENTITY, 0, &buffers, &mut builder).map_err(malformed)?;
    }
    if builder.skipped_primitives > 0 {
        let n = builder.skipped_primitives;
        log::warn!(
            "{}: skipped {n} primitive(s) that are not triangles (points or lines)",
            path.display()
        );
        builder.notes.push(format!("skipped {n} non-triangle primitive(s)"));
    }
    if builder.object_count() == 0 {
        return Err(LoadError::Empty { path: path.to_owned() });
    }
    Ok(builder.build())
}

fn local_transform(node: &gltf::Node) -> DMat4 {
    match node.transform() {
        gltf::scene::Transform::Matrix { matrix } => DMat4::from_cols_array_2d(&matrix.map(|c| c.map(f64::from))),
        gltf::scene::Transform::Decomposed {
            translation,
            rotation,
            scale,
        } => {
            let r = DQuat::from_array(rotation.map(f64::from)).normalize();
            DMat4::from_scale_rotation_translation(
                DVec3::from_array(scale.map(f64::from)),
                r,
                DVec3::from_array(translation.map(f64::from)),
            )
        }
    }
}

fn walk(
    node: &gltf::Node,
    parent: DMat4,
    depth: usize,
    buffers: &[gltf::buffer::Data],
    builder: &mut SceneBuilder,
) -> Result<(), String> {
    if depth > MAX_NODE_DEPTH {
        return Err(format!(
            "node hierarchy deeper than {MAX_NODE_DEPTH} levels (a cycle?) at node {}",
            node.index()
        ));
    }
    let world = parent * local_transform(node);
    if let Some(mesh) = node.mesh() {
        let mut prims = Vec::new();
        for prim in mesh.primitives() {
            match read_primitive(&prim, &world, buffers)? {
                Some(p) => prims.push(p),
                None => builder.skipped_primitives += 1,
            }
        }
        let name = node
            .name()
            .map(str::to_owned)
            .or_else(|| mesh.name().map(str::to_owned))
            .unwrap_or_else(|| format!("node_{}", node.index()));
        builder.add_object(name, Some(node.index()), prims);
    }
    for child in node.children() {
        walk(&child, world, depth + 1, buffers, builder)?;
    }
    Ok(())
}

/// Reads one primitive as a world-space triangle list; `None` for modes
/// that have no triangles.
fn read_primitive(
    prim: &gltf::Primitive,
    world: &DMat4,
    buffers: &[gltf::buffer::Data],
) -> Result<Option<Primitive>, String> {
    let mode = prim.mode();
    if !matches!(mode, Mode::Triangles | Mode::TriangleStrip | Mode::TriangleFan) {
        return Ok(None);
    }
    check_attribute_types(prim)?;
    let reader = prim.reader(|b| buffers.get(b.index()).map(|d| &d.0[..]));
    let positions: Vec<DVec3> = reader
        .read_positions()
        .ok_or_else(|| format!("mesh primitive {} has no POSITION attribute", prim.index()))?
        .map(|p| world.transform_point3(DVec3::from_array(p.map(f64::from))))
        .collect();
    let n = positions.len() as u32;
    let raw: Vec<u32> = match reader.read_indices() {
        Some(ix) => ix.into_u32().collect(),
        None => (0..n).collect(),
    };
    if let Some(bad) = raw.iter().find(|&&i| i >= n) {
        return Err(format!(
            "mesh primitive {}: index {bad} out of range (vertex count {n})",
            prim.index()
        ));
    }
    let indices = triangle_list(mode, &raw);
    let normal_matrix = DMat3::from_mat4(*world).inverse().transpose();
    let normals = if normal_matrix.is_finite() {
        reader.read_normals().map(|it| {
            it.map(|v| (normal_matrix * DVec3::from_array(v.map(f64::from))).normalize_or_zero())
                .collect::<Vec<_>>()
        })
    } else {
        None
    };
    Ok(Some(Primitive {
        source_vertices: positions.len() as u64,
        positions,
        normals,
        indices,
    }))
}

/// The reader trusts accessor types (a float index accessor reaches an
/// `unreachable!`), so the types this loader reads are checked first.
fn check_attribute_types(prim: &gltf::Primitive) -> Result<(), String> {
    use gltf::accessor::{DataType, Dimensions};
    use gltf::Semantic;
    let at = |what: &str| format!("mesh primitive {}: {what}", prim.index());
    for (sem, acc) in prim.attributes() {
        let want_vec3_float = matches!(sem, Semantic::Positions | Semantic::Normals);
        if want_vec3_float
            && (acc.data_type() != DataType::F32 || acc.dimensions() != Dimensions::Vec3 || acc.normalized())
        {
            return Err(at(&format!(
                "{sem:?} accessor {} is {:?} {:?}; expected float VEC3 (quantized meshes are not supported)",
                acc.index(),
                acc.data_type(),
                acc.dimensions()
            )));
        }
    }
    if let Some(acc) = prim.indices() {
        if !matches!(acc.data_type(), DataType::U8 | DataType::U16 | DataType::U32)
            || acc.dimensions() != Dimensions::Scalar
        {
            return Err(at(&format!(
                "index accessor {} is {:?} {:?}; expected unsigned SCALAR",
                acc.index(),
                acc.data_type(),
                acc.dimensions()
            )));
        }
    }
    Ok(())
}

/// Converts strips and fans to lists; drops degenerate leftovers.
pub fn triangle_list(mode: Mode, idx: &[u32]) -> Vec<u32> {
    match mode {
        Mode::TriangleStrip => (2..idx.len())
            .flat_map(|k| {
                // Every other triangle is flipped to keep the winding.
                if k % 2 == 0 {
                    [idx[k - 2], idx[k - 1], idx[k]]
                } else {
                    [idx[k - 1], idx[k - 2], idx[k]]
                }
            })
            .collect(),
        Mode::TriangleFan => (2..idx.len()).flat_map(|k| [idx[0], idx[k - 1], idx[k]]).collect(),
        _ => idx[..idx.len() / 3 * 3].to_vec(),
    }
}

/// Accessor references of every primitive point at existing accessors.
fn check_references(root: &gltf::json::Root) -> Result<(), String> {
    let n = root.accessors.len();
    for (m, mesh) in root.meshes.iter().enumerate() {
        for (p, prim) in mesh.primitives.iter().enumerate() {
            let refs = prim
                .attributes
                .iter()
                .map(|(k, v)| (format!("attributes.{k:?}"), v.value()));
            let refs = refs.chain(prim.indices.iter().map(|i| ("indices".to_owned(), i.value())));
            for (what, idx) in refs {
                if idx >= n {
                    return Err(format!(
                        "meshes[{m}].primitives[{p}].{what} refers to accessor {idx}, but the file has {n} accessor(s)"
                    ));
                }
            }
        }
    }
    Ok(())
}

/// Every accessor must lie inside its view and every view inside its buffer;
/// the reader trusts both.
fn check_accessors(doc: &gltf::Document, buffers: &[gltf::buffer::Data]) -> Result<(), String> {
    for view in doc.views() {
        let len = buffers.get(view.buffer().index()).map_or(0, |b| b.0.len());
        if view.offset() + view.length() > len {
            return Err(format!(
                "bufferViews[{}] reaches byte {} but buffer {} has {len} bytes",
                view.index(),
                view.offset() + view.length(),
                view.buffer().index()
            ));
        }
    }
    for acc in doc.accessors() {
        if acc.count() == 0 {
            return Err(format!(
                "accessors[{}] has count 0 (glTF requires at least 1)",
                acc.index()
            ));
        }
        let Some(view) = acc.view() else { continue };
        let stride = view.stride().unwrap_or(acc.size());
        let end = acc.offset() + (acc.count() - 1) * stride + acc.size();
        if end > view.length() {
            return Err(format!(
                "accessors[{}] needs {end} bytes but bufferViews[{}] has {}",
                acc.index(),
                view.index(),
                view.length()
            ));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn strips_and_fans_become_lists() {
        assert_eq!(
            triangle_list(Mode::TriangleStrip, &[0, 1, 2, 3]),
            vec![0, 1, 2, 2, 1, 3]
        );
        assert_eq!(triangle_list(Mode::TriangleFan, &[0, 1, 2, 3]), vec![0, 1, 2, 0, 2, 3]);
        assert_eq!(triangle_list(Mode::Triangles, &[0, 1, 2, 3]), vec![0, 1, 2]);
        assert!(triangle_list(Mode::TriangleStrip, &[0, 1]).is_empty());
    }

    #[test]
    fn malformed_files_give_errors_naming_the_file() {
        let dir = std::env::temp_dir().join(format!("projtex-gltf-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let bad = dir.join("bad.gltf");
        std::fs::write(&bad, b"{ not json").unwrap();
        let e = load(&bad).unwrap_err().to_string();
        assert!(e.contains("bad.gltf") && e.contains("not a valid glTF"), "{e}");
        let missing = dir.join("missing_buffer.gltf");
        std::fs::write(
            &missing,
            br#"{"asset":{"version":"2.0"},"buffers":[{"uri":"nope.bin","byteLength":12}],"scenes":[{"nodes":[]}],"scene":0}"#,
        )
        .unwrap();
        let e = load(&missing).unwrap_err().to_string();
        assert!(e.contains("missing_buffer.gltf"), "{e}");
        let draco = dir.join("draco.gltf");
        std::fs::write(
            &draco,
            br#"{"asset":{"version":"2.0"},"extensionsUsed":["KHR_draco_mesh_compression"],"extensionsRequired":["KHR_draco_mesh_compression"]}"#,
        )
        .unwrap();
        let e = load(&draco).unwrap_err().to_string();
        assert!(e.contains("KHR_draco_mesh_compression"), "{e}");
        std::fs::remove_dir_all(&dir).ok();
    }
}

/// Mutation tests: every number, string and reference of a small valid file is
/// replaced by hostile values; loading must return Ok or Err, never panic.
#[cfg(test)]
mod robustness {
    use super::*;
    use serde_json::Value;

    fn numbers(v: &Value, path: &mut Vec<String>, out: &mut Vec<Vec<String>>) {
        match v {
            Value::Number(_) | Value::String(_) => out.push(path.clone()),
            Value::Array(a) => {
                for (k, x) in a.iter().enumerate() {
                    path.push(k.to_string());
                    numbers(x, path, out);
                    path.pop();
                }
            }
            Value::Object(m) => {
                for (k, x) in m {
                    path.push(k.clone());
                    numbers(x, path, out);
                    path.pop();
                }
            }
            _ => {}
        }
    }

    fn set(v: &mut Value, path: &[String], new: Value) {
        let mut cur = v;
        for p in path {
            cur = match cur {
                Value::Array(a) => &mut a[p.parse::<usize>().unwrap()],
                Value::Object(m) => m.get_mut(p).unwrap(),
                _ => unreachable!(),
            };
        }
        *cur = new;
    }

    #[test]
    fn hostile_numbers_never_panic() {
        let base: Value = serde_json::from_str(include_str!(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/tests/data/two_triangles.gltf"
        )))
        .unwrap();
        let dir = std::env::temp_dir().join(format!("projtex-mutate-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let file = dir.join("m.gltf");
        std::fs::write(&file, base.to_string()).unwrap();
        let ok = load(&file).expect("the unmutated file loads");
        assert_eq!(ok.objects.len(), 2);
        assert_eq!(ok.stats.triangles, 2);
        let mut paths = Vec::new();
        numbers(&base, &mut Vec::new(), &mut paths);
        let hostile = [
            Value::from(-1),
            Value::from(0),
            Value::from(1),
            Value::from(7),
            Value::from(u32::MAX),
            Value::from(1e30),
            Value::from("VEC2"),
            Value::from("SCALAR"),
            Value::from("data:application/octet-stream;base64,AAAA"),
            Value::from("missing.bin"),
        ];
        let mut cases = 0;
        for p in &paths {
            for h in &hostile {
                let mut v = base.clone();
                set(&mut v, p, h.clone());
                std::fs::write(&file, v.to_string()).unwrap();
                let r = std::panic::catch_unwind(|| load(&file).map(|s| s.objects.len()));
                assert!(r.is_ok(), "panicked with {} = {h}", p.join("."));
                cases += 1;
            }
        }
        assert!(cases > 100);
        std::fs::remove_dir_all(&dir).ok();
    }
}
