//! Tests of the Draco header reader: the gearbox's streams against its
//! accessors, every prefix, hand-made streams, hostile headers, flips.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::indexing_slicing)]

use super::*;
use serde_json::Value;
use std::path::{Path, PathBuf};

// ---------- model access ----------
fn models_dir() -> PathBuf {
    std::env::var_os("PROJTEX_MODELS")
        .map(PathBuf::from)
        .unwrap_or_else(|| Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/models"))
}

struct Prim {
    mesh: usize,
    view: usize,
    index_count: u64,
    position_count: u64,
}

struct Model {
    bin: Vec<u8>,
    views: Vec<(usize, usize)>, // (offset, length)
    prims: Vec<Prim>,
    node_meshes: Vec<usize>,
}

fn load() -> Option<Model> {
    let dir = models_dir().join("GearboxAssy-draco");
    if !dir.is_dir() {
        assert!(std::env::var_os("CI").is_none(), "{} is missing", dir.display());
        eprintln!("skipped: {} is missing", dir.display());
        return None;
    }
    let gltf = std::fs::read(dir.join("GearboxAssy.gltf")).expect("read GearboxAssy.gltf");
    let bin = std::fs::read(dir.join("GearboxAssy0.bin")).expect("read GearboxAssy0.bin");
    let j: Value = serde_json::from_slice(&gltf).expect("GearboxAssy.gltf is JSON");
    let num = |v: &Value| v.as_u64().expect("a count");
    let views = j["bufferViews"]
        .as_array()
        .expect("bufferViews")
        .iter()
        .map(|v| {
            (
                v.get("byteOffset").map_or(0, num) as usize,
                num(&v["byteLength"]) as usize,
            )
        })
        .collect();
    let count = |i: &Value| num(&j["accessors"][num(i) as usize]["count"]);
    let mut prims = Vec::new();
    for (mi, m) in j["meshes"].as_array().expect("meshes").iter().enumerate() {
        for p in m["primitives"].as_array().expect("primitives") {
            let Some(d) = p.get("extensions").and_then(|e| e.get("KHR_draco_mesh_compression")) else {
                continue;
            };
            prims.push(Prim {
                mesh: mi,
                view: num(&d["bufferView"]) as usize,
                index_count: count(&p["indices"]),
                position_count: count(&p["attributes"]["POSITION"]),
            });
        }
    }
    let node_meshes = j["nodes"]
        .as_array()
        .expect("nodes")
        .iter()
        .filter_map(|n| n.get("mesh").and_then(Value::as_u64).map(|m| m as usize))
        .collect();
    Some(Model {
        bin,
        views,
        prims,
        node_meshes,
    })
}

fn view(m: &Model, i: usize) -> &[u8] {
    let (o, l) = m.views[i];
    &m.bin[o..o + l]
}

fn distinct_views(m: &Model) -> Vec<usize> {
    let mut v: Vec<usize> = m.prims.iter().map(|p| p.view).collect();
    v.sort();
    v.dedup();
    v
}

// ---------- (1) real data ----------
#[test]
fn gearbox_counts() {
    let Some(m) = load() else { return };
    assert_eq!(m.prims.len(), 42);
    let mut sum_faces = 0u64;
    let mut sum_points = 0u64;
    let mut sum_gltf_points = 0u64;
    let mut points_mismatch = 0u32;
    let mut per_mesh_faces = vec![0u64; m.prims.iter().map(|p| p.mesh + 1).max().unwrap()];
    for (k, p) in m.prims.iter().enumerate() {
        let h = read(view(&m, p.view)).unwrap_or_else(|e| panic!("prim {} view {}: {}", k, p.view, e));
        println!(
            "prim {:2} mesh {:2} view {:2}: v{}.{} type {} method {} trav {} faces {:6} points {:6} \
                 max_points {:6} syms {:6} splits {:3} attr {} topo {:3} conn {:6} meta {} | gltf idx/3 {:6} pos {:6}",
            k,
            p.mesh,
            p.view,
            h.major,
            h.minor,
            h.encoder_type,
            h.method,
            h.traversal,
            h.faces,
            h.points,
            h.max_points,
            h.symbols,
            h.split_symbols,
            h.attribute_data,
            h.topology_splits,
            h.connectivity_size,
            h.metadata_len,
            p.index_count / 3,
            p.position_count
        );
        assert_eq!(h.encoder_type, 1);
        assert!(h.faces > 0 && h.points > 0);
        assert!(h.points <= h.faces * 3);
        assert!(h.max_points >= h.points);
        assert!(h.bytes_read as usize <= view(&m, p.view).len());
        // The glTF accessors describe the decoded result: exact face count,
        // point count within the declared bound.
        assert_eq!(h.faces * 3, p.index_count, "prim {}", k);
        assert!(p.position_count <= h.max_points, "prim {}", k);
        if h.points != p.position_count {
            points_mismatch += 1;
        }
        sum_faces += h.faces;
        sum_points += h.points;
        sum_gltf_points += p.position_count;
        per_mesh_faces[p.mesh] += h.faces;
    }
    let inst_faces: u64 = m.node_meshes.iter().map(|&mi| per_mesh_faces[mi]).sum();
    println!(
            "primitives {} distinct views {} sum faces {} sum points {} (glTF POSITION counts {}, {} primitives differ) | {} mesh nodes, instanced faces {}",
            m.prims.len(),
            distinct_views(&m).len(),
            sum_faces,
            sum_points,
            sum_gltf_points,
            points_mismatch,
            m.node_meshes.len(),
            inst_faces
        );
    assert_eq!(sum_faces, 409_264);
    assert_eq!(m.node_meshes.len(), 95);
    assert_eq!(inst_faces, 646_064);
}

// ---------- (2) every prefix ----------
#[test]
fn every_prefix() {
    let Some(m) = load() else { return };
    for vi in distinct_views(&m) {
        let full = view(&m, vi);
        let h = read(full).unwrap();
        for len in 0..full.len() {
            let r = read(&full[..len]);
            if (len as u64) < h.bytes_read {
                // Either a read runs off the end, or (before 2.2) the
                // decoder's own check that the edgebreaker connectivity
                // size fits in what is left fails first.
                let e = r.expect_err("short prefix must fail");
                assert!(
                    e.contains("cut short") || e.contains("does not fit"),
                    "view {} len {}: {}",
                    vi,
                    len,
                    e
                );
            } else {
                assert_eq!(r.as_ref(), Ok(&h), "view {} len {}", vi, len);
            }
        }
    }
}

// ---------- hand-made streams ----------
fn hdr(major: u8, minor: u8, ty: u8, method: u8, flags: u16) -> Vec<u8> {
    let mut v = b"DRACO".to_vec();
    v.extend_from_slice(&[major, minor, ty, method]);
    v.extend_from_slice(&flags.to_le_bytes());
    v
}

fn varint(mut x: u32, out: &mut Vec<u8>) {
    loop {
        let b = (x & 0x7f) as u8;
        x >>= 7;
        if x == 0 {
            out.push(b);
            return;
        }
        out.push(b | 0x80);
    }
}

fn eb22(enc: u32, faces: u32, attr: u8, syms: u32, splits: u32, topo: u32) -> Vec<u8> {
    let mut v = hdr(2, 2, 1, 1, 0);
    v.push(0); // standard traversal
    varint(enc, &mut v);
    varint(faces, &mut v);
    v.push(attr);
    varint(syms, &mut v);
    varint(splits, &mut v);
    varint(topo, &mut v);
    v
}

#[test]
fn valid_synthetic_streams() {
    // Edgebreaker 2.2.
    let h = read(&eb22(100, 150, 0, 120, 3, 2)).unwrap();
    assert_eq!(
        (h.faces, h.points, h.symbols, h.split_symbols, h.topology_splits),
        (150, 100, 120, 3, 2)
    );
    assert_eq!(h.max_points, 103);
    let h = read(&eb22(100, 150, 2, 120, 3, 2)).unwrap();
    assert_eq!(h.max_points, 450);

    // Sequential 2.2 (varints) with room for the indices.
    let mut v = hdr(2, 2, 1, 0, 0);
    varint(300, &mut v);
    varint(200, &mut v);
    v.push(1);
    v.resize(v.len() + 900, 0);
    let h = read(&v).unwrap();
    assert_eq!((h.faces, h.points, h.index_method), (300, 200, 1));

    // Sequential 1.2 (fixed u32).
    let mut v = hdr(1, 2, 1, 0, 0);
    v.extend_from_slice(&4u32.to_le_bytes());
    v.extend_from_slice(&6u32.to_le_bytes());
    v.push(0);
    v.resize(v.len() + 12, 0);
    let h = read(&v).unwrap();
    assert_eq!((h.faces, h.points), (4, 6));

    // Edgebreaker 1.2 (fixed u32, topology splits behind the traversal data).
    let mut v = hdr(1, 2, 1, 1, 0);
    v.push(2); // valence traversal
    for x in [7u32, 10, 12] {
        v.extend_from_slice(&x.to_le_bytes()); // new verts, enc verts, faces
    }
    v.push(1);
    for x in [10u32, 1, 5] {
        v.extend_from_slice(&x.to_le_bytes()); // symbols, splits, connectivity size
    }
    v.extend_from_slice(&[0xaa; 5]);
    v.extend_from_slice(&3u32.to_le_bytes());
    let h = read(&v).unwrap();
    assert_eq!(
        (
            h.new_vertices,
            h.encoded_vertices,
            h.faces,
            h.symbols,
            h.split_symbols,
            h.connectivity_size,
            h.topology_splits
        ),
        (7, 10, 12, 10, 1, 5, 3)
    );
    assert_eq!(h.bytes_read as usize, v.len());
    assert!(read(&v[..v.len() - 1]).is_err());

    // Edgebreaker 2.1 with a metadata block (attribute metadata with an
    // entry, geometry metadata with two nested sub-metadata).
    let mut v = hdr(2, 1, 1, 1, 0x8000);
    let meta_start = v.len();
    v.push(1); // num_att_metadata
    v.push(5); // att_unique_id
    v.extend_from_slice(&[1, 3, b'k', b'e', b'y', 2, 9, 9, 0]); // 1 entry, 0 subs
    v.extend_from_slice(&[0, 1]); // geometry: 0 entries, 1 sub
    v.extend_from_slice(&[1, b'a', 1, 1, b'x', 1, 7, 1]); // sub "a": 1 entry, 1 sub
    v.extend_from_slice(&[0, 0, 0]); // sub "": 0 entries, 0 subs
    let meta_len = v.len() - meta_start;
    v.push(0); // traversal
    varint(0, &mut v); // new vertices
    varint(30, &mut v); // encoded vertices
    varint(40, &mut v); // faces
    v.push(0); // attribute data (u8)
    varint(35, &mut v); // symbols
    varint(2, &mut v); // split symbols
    varint(4, &mut v); // connectivity size
    v.extend_from_slice(&[0; 4]);
    v.push(1); // topology splits
    let h = read(&v).unwrap();
    assert_eq!(h.metadata_len as usize, meta_len);
    assert_eq!(
        (
            h.encoded_vertices,
            h.faces,
            h.attribute_data,
            h.symbols,
            h.split_symbols
        ),
        (30, 40, 0, 35, 2)
    );
    assert_eq!((h.connectivity_size, h.topology_splits), (4, 1));

    // Metadata flag on a 1.2 stream is ignored, as in the decoder.
    let mut v = hdr(1, 2, 1, 0, 0x8000);
    v.extend_from_slice(&1u32.to_le_bytes());
    v.extend_from_slice(&3u32.to_le_bytes());
    v.push(1);
    v.resize(v.len() + 3, 0);
    assert_eq!(read(&v).unwrap().metadata_len, 0);

    // Point clouds, kd-tree and sequential, up to version 2.3.
    let mut v = hdr(2, 3, 0, 1, 0);
    v.extend_from_slice(&1234i32.to_le_bytes());
    let h = read(&v).unwrap();
    assert_eq!((h.faces, h.points), (0, 1234));
    let mut v = hdr(2, 3, 0, 0, 0);
    v.extend_from_slice(&(-1i32).to_le_bytes());
    assert_eq!(read(&v).unwrap().points, 0xffff_ffff);
}

// ---------- (3) hostile headers ----------
#[test]
fn hostile_headers() {
    let err = |v: &[u8]| read(v).expect_err(&format!("{:?} should fail", v));
    assert!(err(b"").contains("cut short"));
    assert!(err(b"DRA").contains("cut short"));
    assert!(err(b"draco\x02\x02\x01\x01\0\0").contains("no DRACO magic"));
    assert!(err(b"glTF").contains("no DRACO magic"));
    assert!(err(&hdr(99, 0, 1, 1, 0)).contains("version 99.0"));
    assert!(err(&hdr(9, 1, 1, 1, 0)).contains("version 9.1 is not supported"));
    assert!(err(&hdr(0, 9, 1, 1, 0)).contains("version 0.9"));
    assert!(err(&hdr(2, 3, 1, 1, 0)).contains("version 2.3")); // 2.3 is point-cloud only
    assert!(err(&hdr(2, 2, 2, 0, 0)).contains("encoder type 2"));
    assert!(err(&hdr(2, 2, 1, 7, 0)).contains("method 7"));
    assert!(err(&hdr(2, 2, 1, 1, 0)).contains("cut short at byte 11"));

    // Varint with six bytes.
    let mut v = hdr(2, 2, 1, 1, 0);
    v.extend_from_slice(&[0, 0xff, 0xff, 0xff, 0xff, 0xff, 0x01]);
    assert!(err(&v).contains("varint longer than 5 bytes"));
    // Huge (but 5-byte) face counts.
    assert!(err(&eb22(10, 0xffff_ffff, 0, 10, 0, 0)).contains("decoder limit"));
    assert!(err(&eb22(10, 1_000_000_000, 0, 10, 0, 0)).contains("4/3"));
    assert!(err(&eb22(10, 10, 0, 11, 0, 0)).contains("symbols exceed"));
    assert!(err(&eb22(31, 10, 0, 10, 0, 0)).contains("vertices exceed"));
    assert!(err(&eb22(30, 10, 0, 10, 11, 0)).contains("split symbols exceed"));
    assert!(err(&eb22(30, 10, 0, 10, 1, 11)).contains("topology splits"));
    // Bad traversal type.
    let mut v = eb22(3, 1, 0, 1, 0, 0);
    v[11] = 3;
    assert!(err(&v).contains("traversal type 3"));
    // Sequential faces that cannot fit in the buffer.
    let mut v = hdr(2, 2, 1, 0, 0);
    varint(1_000_000, &mut v);
    varint(3, &mut v);
    v.push(0);
    assert!(err(&v).contains("cannot fit"));
    // Sequential points > 3 * faces.
    let mut v = hdr(2, 2, 1, 0, 0);
    varint(1, &mut v);
    varint(4, &mut v);
    v.resize(v.len() + 10, 0);
    assert!(err(&v).contains("points exceed"));
    // Edgebreaker 2.0 connectivity size past the end.
    let mut v = hdr(2, 0, 1, 1, 0);
    v.extend_from_slice(&[0, 0, 3, 1, 0, 1, 0]);
    varint(1_000_000, &mut v);
    assert!(err(&v).contains("connectivity size"));
    // Metadata: too many sub-metadata, zero-size entry, entry past the end,
    // nesting deeper than 1000.
    let mut v = hdr(2, 2, 1, 1, 0x8000);
    v.extend_from_slice(&[0, 0]);
    varint(0x7fff_ffff, &mut v);
    assert!(err(&v).contains("sub-metadata"));
    let mut v = hdr(2, 2, 1, 1, 0x8000);
    v.extend_from_slice(&[0, 1, 1, b'a', 0, 0, 0, 0, 0, 0, 0, 0]);
    assert!(err(&v).contains("zero size"));
    let mut v = hdr(2, 2, 1, 1, 0x8000);
    v.extend_from_slice(&[0, 1, 1, b'a']);
    varint(4_000_000_000, &mut v);
    assert!(err(&v).contains("does not fit"));
    let mut v = hdr(2, 2, 1, 1, 0x8000);
    v.extend_from_slice(&[0, 0, 1]); // root: no entries, one sub
    for _ in 0..1002 {
        v.extend_from_slice(&[0, 0, 1]); // unnamed sub, no entries, one sub
    }
    v.extend_from_slice(&[0; 8]);
    assert!(err(&v).contains("nested deeper"));
    // Metadata that runs off the end.
    let mut v = hdr(2, 2, 1, 1, 0x8000);
    v.extend_from_slice(&[3, 1]);
    assert!(err(&v).contains("metadata block is cut short"));
    // Negative kd-tree point count.
    let mut v = hdr(2, 3, 0, 1, 0);
    v.extend_from_slice(&(-5i32).to_le_bytes());
    assert!(err(&v).contains("negative"));
}

/// The decoder itself does not bound edgebreaker face counts by the stream
/// size: a 20-byte stream declaring a billion faces gets past its checks
/// and makes it allocate the corner table (24 bytes per face) right away.
/// `read` returns such counts as `Ok`; the caller has to cap them.
#[test]
fn absurd_counts_the_decoder_accepts_are_reported() {
    let v = eb22(1_000_000_000, 1_000_000_000, 0, 1_000_000_000, 0, 0);
    assert!(v.len() < 32);
    let h = read(&v).unwrap();
    assert_eq!(
        (h.faces, h.points, h.max_points),
        (1_000_000_000, 1_000_000_000, 1_000_000_000)
    );
    let v = eb22(
        0xffff_ffff,
        MAX_FACES as u32,
        255,
        MAX_FACES as u32,
        MAX_FACES as u32 / 2,
        0,
    );
    assert!(read(&v).unwrap_err().contains("vertex slots"));
    let v = eb22(100, MAX_FACES as u32, 255, MAX_FACES as u32, 0, 0);
    assert_eq!(read(&v).unwrap().max_points, MAX_FACES * 3);
}

// ---------- (4) random corruption ----------
#[test]
fn random_flips_never_panic() {
    let Some(m) = load() else { return };
    let views = distinct_views(&m);
    let mut s: u64 = 0x9e37_79b9_7f4a_7c15;
    let mut next = move || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        s
    };
    let (mut ok, mut errs) = (0u32, 0u32);
    for case in 0..10_000u32 {
        let vi = views[(next() % views.len() as u64) as usize];
        let mut buf = view(&m, vi).to_vec();
        let flips = 1 + next() % 8;
        for _ in 0..flips {
            // Half of the flips land in the first 48 bytes, where the headers are.
            let span = if next() % 2 == 0 { buf.len().min(48) } else { buf.len() };
            let at = (next() % span as u64) as usize;
            buf[at] ^= (next() % 255 + 1) as u8;
        }
        if case % 4 == 0 {
            // Sometimes also set the metadata flag or truncate.
            buf[10] |= 0x80;
        }
        if case % 7 == 0 {
            let len = (next() % buf.len() as u64) as usize;
            buf.truncate(len);
        }
        match read(&buf) {
            Ok(h) => {
                ok += 1;
                assert!(h.bytes_read as usize <= buf.len());
                assert!(h.faces <= MAX_FACES);
            }
            Err(e) => {
                errs += 1;
                assert!(!e.is_empty());
            }
        }
    }
    // Purely random tails behind valid headers.
    for case in 0..10_000u32 {
        let mut v = hdr(
            1 + (case % 2) as u8,
            (case % 4) as u8,
            (case % 3 % 2) as u8,
            (case / 3 % 2) as u8,
            if case % 5 == 0 { 0x8000 } else { 0 },
        );
        let n = next() % 64;
        for _ in 0..n {
            v.push(next() as u8);
        }
        let _ = read(&v);
    }
    println!("random flips: {} ok, {} err", ok, errs);
}
