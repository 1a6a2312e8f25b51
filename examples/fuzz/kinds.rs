//! The fuzzer's special kinds (see `engine.rs`): the gearbox's Draco
//! streams as models of their own, and hostile paths where styles, scripts
//! and CSVs are expected.

#![allow(dead_code)]

use std::path::Path;

use serde_json::Value;

use super::engine::{mutate_bytes, mutate_json, Kind, Seed};

/// Primitives of the gearbox taken as seeds (the first ones, of different
/// sizes): enough variety in the streams, and each loads in milliseconds.
const DRACO_SEEDS: usize = 6;

/// Each of the gearbox's first Draco primitives as a model of its own: the
/// primitive's accessors (data-less, as the exporter wrote them), and its
/// stream as the only buffer, `draco.bin`.
pub fn draco_seeds(dir: &Path) -> Vec<Seed> {
    let (Ok(gltf), Ok(bin)) = (
        std::fs::read(dir.join("GearboxAssy.gltf")),
        std::fs::read(dir.join("GearboxAssy0.bin")),
    ) else {
        return Vec::new();
    };
    let Ok(j) = serde_json::from_slice::<Value>(&gltf) else {
        return Vec::new();
    };
    let mut out = Vec::new();
    let prims = j["meshes"]
        .as_array()
        .into_iter()
        .flatten()
        .flat_map(|m| m["primitives"].as_array().into_iter().flatten());
    for prim in prims {
        let ext = &prim["extensions"]["KHR_draco_mesh_compression"];
        let Some(view) = ext["bufferView"].as_u64().map(|v| &j["bufferViews"][v as usize]) else {
            continue;
        };
        let (off, len) = (
            view["byteOffset"].as_u64().unwrap_or(0) as usize,
            view["byteLength"].as_u64().unwrap_or(0) as usize,
        );
        let Some(stream) = bin.get(off..off + len) else {
            continue;
        };
        // The primitive's accessors renumbered from 0, without buffer views.
        let mut accessors = Vec::new();
        let mut renumber = |i: &Value| {
            let mut a = j["accessors"][i.as_u64().unwrap_or(0) as usize].clone();
            if let Some(o) = a.as_object_mut() {
                o.remove("bufferView");
                o.remove("byteOffset");
            }
            accessors.push(a);
            Value::from(accessors.len() - 1)
        };
        let mut p = prim.clone();
        if let Some(attrs) = p["attributes"].as_object_mut() {
            for v in attrs.values_mut() {
                *v = renumber(v);
            }
        }
        if let Some(i) = p.get_mut("indices") {
            *i = renumber(i);
        }
        p["extensions"]["KHR_draco_mesh_compression"]["bufferView"] = 0.into();
        let model = serde_json::json!({
            "asset": {"version": "2.0"},
            "extensionsUsed": ["KHR_draco_mesh_compression"],
            "extensionsRequired": ["KHR_draco_mesh_compression"],
            "scene": 0,
            "scenes": [{"nodes": [0]}],
            "nodes": [{"mesh": 0}],
            "meshes": [{"primitives": [p]}],
            "buffers": [{"uri": "draco.bin", "byteLength": len}],
            "bufferViews": [{"buffer": 0, "byteLength": len}],
            "accessors": accessors,
        });
        out.push(Seed {
            kind: Kind::Draco,
            label: format!("GearboxAssy-draco primitive {}", out.len()),
            files: vec![
                ("draco.gltf".into(), serde_json::to_vec(&model).unwrap_or_default()),
                ("draco.bin".into(), stream.to_vec()),
            ],
        });
        if out.len() == DRACO_SEEDS {
            break;
        }
    }
    out
}

/// A Draco case: most edits land in the stream's first bytes, where the
/// header and the connectivity counts lie (bit flips, bytes, varints of
/// huge counts, truncation); some anywhere in the stream; a few in the
/// glTF. The buffer's declared length follows the stream's.
pub fn mutate_draco(files: &mut [(String, Vec<u8>)], rng: &mut fastrand::Rng) {
    let [(_, gltf), (_, stream)] = files else {
        return;
    };
    match rng.u32(0..8) {
        0..=3 => {
            let head = stream.len().min(48);
            let mut h = stream[..head].to_vec();
            for _ in 0..1 + rng.usize(..3) {
                mutate_bytes(&mut h, rng);
            }
            stream.splice(..head, h);
        }
        4 | 5 => {
            // A 5-byte varint (the longest Draco reads) of a huge count.
            let v = [u32::MAX, 0x7fff_ffff, 1 << 30, 20_000_001, 1 << 24][rng.usize(..5)];
            let at = rng.usize(11..24).min(stream.len());
            let mut var = Vec::new();
            let mut x = v;
            for _ in 0..4 {
                var.push((x & 0x7f) as u8 | 0x80);
                x >>= 7;
            }
            var.push(x as u8);
            let end = (at + var.len()).min(stream.len());
            stream.splice(at..end, var);
        }
        6 => {
            for _ in 0..1 + rng.usize(..4) {
                mutate_bytes(stream, rng);
            }
        }
        _ => {
            if let Ok(mut v) = serde_json::from_slice::<Value>(gltf) {
                mutate_json(&mut v, rng);
                *gltf = serde_json::to_vec(&v).unwrap_or_default();
            }
            return;
        }
    }
    if let Ok(mut v) = serde_json::from_slice::<Value>(gltf) {
        v["buffers"][0]["byteLength"] = stream.len().into();
        v["bufferViews"][0]["byteLength"] = stream.len().into();
        *gltf = serde_json::to_vec(&v).unwrap_or_default();
    }
}

/// What a paths case puts where a file is expected, as `KIND WHAT SIZE`.
const PATHS_TARGETS: [&str; 3] = ["style", "script", "csv"];
const PATHS_HOSTILE: [&str; 11] = [
    "/dev/zero",
    "/dev/urandom",
    "/dev/null",
    "/dev/full",
    "/proc/self/mem",
    "/",
    "fifo",
    "sparse",
    "loop",
    "dangling",
    "chain-to-fifo",
];

pub fn paths_case(rng: &mut fastrand::Rng) -> String {
    let target = PATHS_TARGETS[rng.usize(..PATHS_TARGETS.len())];
    let what = PATHS_HOSTILE[rng.usize(..PATHS_HOSTILE.len())];
    // Sparse sizes around and far past the limits (16, 64, 256 MiB).
    let size = [
        0u64,
        1,
        16 << 20,
        (16 << 20) + 1,
        64 << 20,
        (256 << 20) + 1,
        1 << 31,
        1 << 40,
    ][rng.usize(..8)];
    format!("{target} {what} {size}")
}

/// Makes the case's hostile file beside `spec` and loads it as its kind.
pub fn run_paths_case(spec: &Path) -> bool {
    let text = std::fs::read_to_string(spec).unwrap_or_default();
    let mut parts = text.split_whitespace();
    let (Some(target), Some(what), Some(size)) = (parts.next(), parts.next(), parts.next()) else {
        return false;
    };
    let size: u64 = size.parse().unwrap_or(0);
    let dir = spec.parent().unwrap_or(Path::new("."));
    let input = dir.join(format!("input.{}", if target == "csv" { "csv" } else { "json" }));
    let fifo = |p: &Path| {
        rustix::fs::mknodat(
            rustix::fs::CWD,
            p,
            rustix::fs::FileType::Fifo,
            rustix::fs::Mode::from_raw_mode(0o600),
            0,
        )
        .is_ok()
    };
    let made = match what {
        "fifo" => fifo(&input),
        "sparse" => std::fs::File::create(&input).and_then(|f| f.set_len(size)).is_ok(),
        "loop" => input
            .file_name()
            .is_some_and(|name| std::os::unix::fs::symlink(name, &input).is_ok()),
        "dangling" => std::os::unix::fs::symlink("missing", &input).is_ok(),
        "chain-to-fifo" => {
            fifo(&dir.join("pipe"))
                && std::os::unix::fs::symlink("pipe", dir.join("link1")).is_ok()
                && std::os::unix::fs::symlink("link1", &input).is_ok()
        }
        device => std::os::unix::fs::symlink(device, &input).is_ok(),
    };
    if !made {
        return false;
    }
    match target {
        "style" => projtex::style::Style::load(&input).is_ok(),
        "script" => projtex::script::Script::load(&input).is_ok(),
        _ => projtex::bench::report::read_csv::<std::collections::HashMap<String, String>>(&input).is_ok(),
    }
}
