//! glTF 2.0 loading from files nobody here wrote. The JSON is parsed with
//! gltf-json (its schema, none of its extension validation); containers,
//! buffers, accessors and the node graph are read by this module with every
//! size checked before memory is allocated, and every URI confined to the
//! model's folder. Every mesh-carrying node instance becomes one object.
//!
//! - `container`: the file itself, GLB chunks, required extensions;
//! - `uris`: buffers from data URIs, the GLB chunk or files beside the model;
//! - `checks`: the node graph, accessor ranges, limits;
//! - `accessors`: typed reads, with `KHR_mesh_quantization` dequantized;
//! - `instancing`: `EXT_mesh_gpu_instancing`;
//! - `draco`: `KHR_draco_mesh_compression` through the reference decoder;
//! - `walk`: the scene's instances, their geometry, non-finite vertices.

#![deny(clippy::unwrap_used, clippy::expect_used, clippy::indexing_slicing)]

mod accessors;
mod checks;
mod container;
mod draco;
mod draco_header;
mod instancing;
mod uris;
mod walk;

use std::path::{Path, PathBuf};

pub use checks::{MAX_FILE_BYTES, MAX_OBJECTS, MAX_TRIANGLES, MAX_VERTICES};
pub use walk::triangle_list;

use super::Scene;

#[derive(Debug, thiserror::Error)]
pub enum LoadError {
    #[error("{path}: cannot read")]
    Read {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("{path}: cannot read: the path {why}")]
    Refused {
        path: PathBuf,
        why: crate::confine::ConfineError,
    },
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
    /// A buffer's file that cannot be read; `what` names the buffer.
    #[error("{path}: cannot load buffers: {what}")]
    BufferFile {
        path: PathBuf,
        what: String,
        #[source]
        source: std::io::Error,
    },
    #[error("{path}: {what}")]
    Malformed { path: PathBuf, what: String },
    #[error("{path}: {what} (limit {limit}; see docs/reliability.md)")]
    Limit { path: PathBuf, what: String, limit: u64 },
    #[error("{path}: the scene has no triangles to draw")]
    Empty { path: PathBuf },
    /// Not enough memory for what the file holds (see `host_memory`).
    #[error("{path}: {what}")]
    Memory { path: PathBuf, what: String },
}

/// A problem found inside the file, before the file's name is attached.
#[derive(Debug)]
pub(crate) enum Problem {
    Malformed(String),
    Limit { what: String, limit: u64 },
    Buffers(String),
    BufferFile { what: String, source: std::io::Error },
    Memory(String),
}

impl Problem {
    fn at(self, path: &Path) -> LoadError {
        let path = path.to_owned();
        match self {
            Problem::Malformed(what) => LoadError::Malformed { path, what },
            Problem::Limit { what, limit } => LoadError::Limit { path, what, limit },
            Problem::Buffers(message) => LoadError::Buffers { path, message },
            Problem::BufferFile { what, source } => LoadError::BufferFile { path, what, source },
            Problem::Memory(what) => LoadError::Memory { path, what },
        }
    }
}

impl From<String> for Problem {
    fn from(s: String) -> Self {
        Problem::Malformed(s)
    }
}

/// Loads a `.gltf` or `.glb` file.
pub fn load(path: &Path) -> Result<Scene, LoadError> {
    let file = container::read(path)?;
    let mut notes = container::check_extensions(path, &file.root)?;
    let base = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let buffers = uris::load_buffers(&file.root, base, file.bin.as_deref()).map_err(|p| p.at(path))?;
    let graph = checks::NodeGraph::new(&file.root).map_err(|p| p.at(path))?;
    let name = path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    let loaded = walk::build(&file.root, &buffers, &graph, name, &mut notes).map_err(|p| p.at(path))?;
    let warn = |what: String| log::warn!("{}: {what}", path.display());
    let s = &loaded.stats;
    if s.skipped_primitives > 0 {
        warn(format!(
            "skipped {} primitive(s) that are not triangles (points or lines)",
            s.skipped_primitives
        ));
    }
    if s.dropped_vertices > 0 {
        warn(format!(
            "dropped {} vertex instance(s) with non-finite positions (NaN, infinity or beyond ±{:e}) \
             and the {} triangle(s) touching them",
            s.dropped_vertices,
            walk::MAX_COORDINATE,
            s.dropped_triangles
        ));
    }
    if s.skipped_objects > 0 {
        warn(format!(
            "skipped {} object(s) left with no triangles to draw",
            s.skipped_objects
        ));
    }
    if loaded.objects.is_empty() {
        return Err(LoadError::Empty { path: path.to_owned() });
    }
    Ok(loaded)
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, clippy::expect_used, clippy::indexing_slicing)]
    use super::*;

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
        assert!(e.contains("missing_buffer.gltf") && e.contains("nope.bin"), "{e}");
        let unknown = dir.join("unknown.gltf");
        std::fs::write(
            &unknown,
            br#"{"asset":{"version":"2.0"},"extensionsUsed":["EXT_meshopt_compression"],"extensionsRequired":["EXT_meshopt_compression"]}"#,
        )
        .unwrap();
        let e = load(&unknown).unwrap_err().to_string();
        assert!(e.contains("EXT_meshopt_compression"), "{e}");
        std::fs::remove_dir_all(&dir).ok();
    }
}

/// Mutation tests: every number, string and reference of a small valid file is
/// replaced by hostile values; loading must return Ok or Err, never panic.
#[cfg(test)]
mod robustness {
    #![allow(clippy::unwrap_used, clippy::expect_used, clippy::indexing_slicing)]
    use super::*;
    use serde_json::Value;

    fn leaves(v: &Value, path: &mut Vec<String>, out: &mut Vec<Vec<String>>) {
        match v {
            Value::Number(_) | Value::String(_) => out.push(path.clone()),
            Value::Array(a) => {
                for (k, x) in a.iter().enumerate() {
                    path.push(k.to_string());
                    leaves(x, path, out);
                    path.pop();
                }
            }
            Value::Object(m) => {
                for (k, x) in m {
                    path.push(k.clone());
                    leaves(x, path, out);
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
    fn hostile_values_never_panic() {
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
        leaves(&base, &mut Vec::new(), &mut paths);
        let hostile = [
            Value::from(-1),
            Value::from(0),
            Value::from(1),
            Value::from(7),
            Value::from(u32::MAX),
            Value::from(u64::MAX),
            Value::from(1e30),
            Value::from("VEC2"),
            Value::from("SCALAR"),
            Value::from("data:application/octet-stream;base64,AAAA"),
            Value::from("missing.bin"),
            Value::from("%FF%FE.bin"),
            Value::from("/dev/zero"),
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
