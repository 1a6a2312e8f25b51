//! `KHR_draco_mesh_compression` through the reference decoder: Debian's
//! libdraco (`libdraco-dev`) behind a small C shim (`draco_shim.cpp`,
//! built by build.rs with the `cc` crate). Built without the library, a
//! Draco primitive is refused by name.
//!
//! The decoder reads sizes from the stream itself; what comes out is
//! checked against the primitive's accessors (which the walk's budget has
//! already bounded) before it is copied.

use super::accessors;
use super::Problem;

pub const NAME: &str = "KHR_draco_mesh_compression";

pub struct Decoded {
    pub positions: Vec<[f64; 3]>,
    pub normals: Option<Vec<[f64; 3]>>,
    pub indices: Vec<u32>,
}

/// The extension object of a primitive: its buffer view and the Draco
/// attribute ids of POSITION and NORMAL.
pub struct Compressed {
    view: usize,
    position: u32,
    normal: Option<u32>,
}

pub fn of_primitive(prim: &gltf_json::mesh::Primitive, what: &str) -> Result<Option<Compressed>, Problem> {
    let Some(ext) = prim.extensions.as_ref().and_then(|e| e.others.get(NAME)) else {
        return Ok(None);
    };
    let at = |k: &str| format!("{what}.extensions.{NAME}{k}");
    let bad = |k: &str| Problem::Malformed(format!("{} is missing or not a valid index", at(k)));
    let view = ext
        .get("bufferView")
        .and_then(serde_json::Value::as_u64)
        .and_then(|v| usize::try_from(v).ok())
        .ok_or_else(|| bad(".bufferView"))?;
    let attrs = ext.get("attributes").ok_or_else(|| bad(".attributes"))?;
    let id = |k: &str| attrs.get(k).map(|v| v.as_u64().and_then(|i| u32::try_from(i).ok()));
    let position = id("POSITION").flatten().ok_or_else(|| bad(".attributes.POSITION"))?;
    let normal = match id("NORMAL") {
        None => None,
        Some(Some(n)) => Some(n),
        Some(None) => return Err(bad(".attributes.NORMAL")),
    };
    Ok(Some(Compressed { view, position, normal }))
}

impl Compressed {
    /// Decodes the primitive.
    pub fn decode(&self, root: &gltf_json::Root, buffers: &[Vec<u8>], what: &str) -> Result<Decoded, Problem> {
        let at = format!("{what}.extensions.{NAME}");
        let bytes = super::checks::view_bytes(root, buffers, self.view, &format!("{at}.bufferView"))?;
        check_header(bytes, &at)?;
        let mesh = ffi::Mesh::decode(bytes).map_err(|e| Problem::Malformed(format!("{at}: Draco: {e}")))?;
        // Exporters' accessor counts are what the encoder was given; the
        // decoder may split or merge points, so the decoded counts are only
        // held to the limits, and the walk counts what is placed.
        let points = u64::from(mesh.num_points());
        let faces = u64::from(mesh.num_faces());
        super::checks::limit(
            format!("{at}: decoded {points} points"),
            points,
            super::checks::MAX_VERTICES,
        )?;
        super::checks::limit(
            format!("{at}: decoded {faces} triangles"),
            faces,
            super::checks::MAX_TRIANGLES,
        )?;
        let attr = |id: u32, name: &str| {
            mesh.attribute3(id)
                .map_err(|e| Problem::Malformed(format!("{at}.attributes.{name} (Draco id {id}): {e}")))
        };
        let positions = attr(self.position, "POSITION")?;
        let normals = self.normal.map(|id| attr(id, "NORMAL")).transpose()?;
        Ok(Decoded {
            positions,
            normals,
            indices: mesh.faces(),
        })
    }
}

/// Triangles per byte of a Draco stream beyond which it is refused before
/// decoding. The decoder allocates about 32 bytes per declared triangle
/// before it reads a symbol, and an edgebreaker stream of 30 bytes can
/// declare a billion; the gearbox's streams carry at most 0.7 per byte,
/// and a perfectly regular grid compresses to a few dozen.
pub const MAX_FACES_PER_BYTE: u64 = 256;

/// Attribute connectivity sets (one per attribute with seams) a stream
/// may declare; each costs a corner table of 12 bytes per triangle.
pub const MAX_ATTRIBUTE_SETS: u64 = 32;

/// Reads the stream's header and connectivity header and holds the counts
/// the decoder allocates from to the named limits, before the decoder runs.
fn check_header(bytes: &[u8], at: &str) -> Result<(), Problem> {
    let h = super::draco_header::read(bytes).map_err(|e| Problem::Malformed(format!("{at}: Draco: {e}")))?;
    if h.encoder_type != 1 {
        return Err(Problem::Malformed(format!(
            "{at}: Draco: the stream is a point cloud, not a triangle mesh"
        )));
    }
    let checks = super::checks::limit(
        format!("{at}: the Draco header declares {} triangles", h.faces),
        h.faces,
        super::checks::MAX_TRIANGLES,
    )
    .and_then(|()| {
        super::checks::limit(
            format!("{at}: the Draco header declares up to {} points", h.max_points),
            h.max_points,
            super::checks::MAX_VERTICES,
        )
    })
    .and_then(|()| {
        super::checks::limit(
            format!(
                "{at}: the Draco header declares {} attribute connectivity sets",
                h.attribute_data
            ),
            u64::from(h.attribute_data),
            MAX_ATTRIBUTE_SETS,
        )
    });
    checks?;
    let len = bytes.len() as u64;
    if h.faces > MAX_FACES_PER_BYTE.saturating_mul(len) {
        return Err(Problem::Limit {
            what: format!(
                "{at}: the Draco header declares {} triangles in a stream of {len} bytes, more than {MAX_FACES_PER_BYTE} per byte",
                h.faces
            ),
            limit: MAX_FACES_PER_BYTE.saturating_mul(len),
        });
    }
    Ok(())
}

/// The POSITION accessor's count of a Draco primitive: the vertex count
/// the file declares, reported in the statistics like any other.
pub fn declared_vertices(root: &gltf_json::Root, position: usize, what: &str) -> Result<u64, Problem> {
    Ok(
        accessors::accessor(root, position, &format!("{what}.attributes.POSITION"))?
            .count
            .0,
    )
}

#[cfg(projtex_draco)]
mod ffi {
    use std::ffi::{c_char, c_int};

    #[repr(C)]
    struct RawMesh {
        _private: [u8; 0],
    }

    extern "C" {
        fn projtex_draco_decode(data: *const u8, len: usize, err: *mut c_char, err_len: usize) -> *mut RawMesh;
        fn projtex_draco_free(m: *mut RawMesh);
        fn projtex_draco_num_points(m: *const RawMesh) -> u32;
        fn projtex_draco_num_faces(m: *const RawMesh) -> u32;
        fn projtex_draco_faces(m: *const RawMesh, out: *mut u32, out_len: usize) -> c_int;
        fn projtex_draco_attribute(m: *const RawMesh, id: u32, components: u32, out: *mut f32, out_len: usize)
            -> c_int;
    }

    /// A decoded mesh owned by the shim; freed on drop.
    pub struct Mesh(std::ptr::NonNull<RawMesh>);

    impl Mesh {
        pub fn decode(bytes: &[u8]) -> Result<Self, String> {
            let mut err = [0 as c_char; 256];
            // SAFETY: `bytes` is valid for `bytes.len()` reads for the call;
            // `err` is writable for its length; the shim catches every C++
            // exception and writes a NUL-terminated message within `err_len`.
            let raw = unsafe { projtex_draco_decode(bytes.as_ptr(), bytes.len(), err.as_mut_ptr(), err.len()) };
            std::ptr::NonNull::new(raw).map(Mesh).ok_or_else(|| {
                let msg: Vec<u8> = err.iter().take_while(|&&c| c != 0).map(|&c| c as u8).collect();
                let msg = String::from_utf8_lossy(&msg).into_owned();
                if msg.is_empty() {
                    "the data is not a valid Draco mesh".into()
                } else {
                    msg
                }
            })
        }

        pub fn num_points(&self) -> u32 {
            // SAFETY: the pointer came from a successful decode and is live until drop.
            unsafe { projtex_draco_num_points(self.0.as_ptr()) }
        }

        pub fn num_faces(&self) -> u32 {
            // SAFETY: as in `num_points`.
            unsafe { projtex_draco_num_faces(self.0.as_ptr()) }
        }

        pub fn faces(&self) -> Vec<u32> {
            let mut out = vec![0u32; self.num_faces() as usize * 3];
            // SAFETY: `out` is writable for `out.len()` values, which the
            // shim checks against the face count before writing.
            let rc = unsafe { projtex_draco_faces(self.0.as_ptr(), out.as_mut_ptr(), out.len()) };
            if rc != 0 {
                out.clear();
            }
            out
        }

        pub fn attribute3(&self, id: u32) -> Result<Vec<[f64; 3]>, String> {
            let n = self.num_points() as usize;
            let mut out = vec![0f32; n * 3];
            // SAFETY: `out` is writable for `out.len()` floats, which the
            // shim checks against points × components before writing.
            let rc = unsafe { projtex_draco_attribute(self.0.as_ptr(), id, 3, out.as_mut_ptr(), out.len()) };
            match rc {
                0 => Ok(out
                    .chunks_exact(3)
                    .map(|c| match c {
                        [x, y, z] => [*x as f64, *y as f64, *z as f64],
                        _ => [f64::NAN; 3],
                    })
                    .collect()),
                1 => Err("the Draco mesh has no attribute with this id".into()),
                2 => Err("the attribute does not have 3 components".into()),
                _ => Err("the attribute's values cannot be converted to floats".into()),
            }
        }
    }

    impl Drop for Mesh {
        fn drop(&mut self) {
            // SAFETY: the pointer came from `projtex_draco_decode` and is
            // freed exactly once, here.
            unsafe { projtex_draco_free(self.0.as_ptr()) }
        }
    }
}

#[cfg(not(projtex_draco))]
mod ffi {
    /// Stands in when projtex was built without libdraco.
    pub enum Mesh {}

    impl Mesh {
        pub fn decode(_: &[u8]) -> Result<Self, String> {
            Err("projtex was built without the Draco decoder (install libdraco-dev and rebuild)".into())
        }
        pub fn num_points(&self) -> u32 {
            match *self {}
        }
        pub fn num_faces(&self) -> u32 {
            match *self {}
        }
        pub fn faces(&self) -> Vec<u32> {
            match *self {}
        }
        pub fn attribute3(&self, _: u32) -> Result<Vec<[f64; 3]>, String> {
            match *self {}
        }
    }
}

#[cfg(all(test, projtex_draco))]
mod tests {
    #![allow(clippy::unwrap_used, clippy::expect_used, clippy::indexing_slicing)]
    use super::*;

    /// The exporter wrote each POSITION accessor's min and max from the
    /// uncompressed positions; the decoded positions must span the same box
    /// up to Draco's quantization, whose step is relative to the largest
    /// extent of the mesh.
    #[test]
    fn decoded_positions_span_the_exporters_bounds() {
        let dir = std::env::var_os("PROJTEX_MODELS")
            .map(std::path::PathBuf::from)
            .unwrap_or_else(|| std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/models"));
        let path = dir.join("GearboxAssy-draco/GearboxAssy.gltf");
        if !path.is_file() {
            assert!(std::env::var_os("CI").is_none(), "{} is missing", path.display());
            eprintln!("skipped: {} is missing", path.display());
            return;
        }
        let file = super::super::container::read(&path).unwrap();
        let buffers = super::super::uris::load_buffers(&file.root, path.parent().unwrap(), None).unwrap();
        let mut checked = 0;
        for (m, mesh) in file.root.meshes.iter().enumerate() {
            for (p, prim) in mesh.primitives.iter().enumerate() {
                let what = format!("meshes[{m}].primitives[{p}]");
                let Some(c) = of_primitive(prim, &what).unwrap() else {
                    continue;
                };
                let d = c.decode(&file.root, &buffers, &what).unwrap();
                let pos = prim
                    .attributes
                    .get(&gltf_json::validation::Checked::Valid(
                        gltf_json::mesh::Semantic::Positions,
                    ))
                    .unwrap()
                    .value();
                let acc = &file.root.accessors[pos];
                let bound = |v: &Option<serde_json::Value>| -> Vec<f64> {
                    v.as_ref()
                        .unwrap()
                        .as_array()
                        .unwrap()
                        .iter()
                        .map(|x| x.as_f64().unwrap())
                        .collect()
                };
                let (lo, hi) = (bound(&acc.min), bound(&acc.max));
                let extent = (0..3).map(|k| (hi[k] - lo[k]).abs()).fold(1e-6, f64::max);
                for k in 0..3 {
                    let got_lo = d.positions.iter().map(|v| v[k]).fold(f64::INFINITY, f64::min);
                    let got_hi = d.positions.iter().map(|v| v[k]).fold(f64::NEG_INFINITY, f64::max);
                    let tol = 1e-3 * extent;
                    assert!(
                        (got_lo - lo[k]).abs() <= tol && (got_hi - hi[k]).abs() <= tol,
                        "{what} axis {k}: decoded {got_lo}..{got_hi}, exporter {}..{}",
                        lo[k],
                        hi[k]
                    );
                }
                assert!(d.indices.iter().all(|&i| (i as usize) < d.positions.len()));
                checked += 1;
            }
        }
        assert_eq!(checked, file.root.meshes.len());
    }
}
