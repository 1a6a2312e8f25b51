//! Hostile and unusual files, generated here in a temporary folder: every
//! case of "untrusted files" with the exact error or behaviour expected.
//! A case that used to panic, hang or read outside the model's folder must
//! now give a clean error naming the file and the offending key or URI.

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use base64::Engine as _;
use serde_json::{json, Value};

use crate::common::{assert_clean_failure, projtex, stderr, temp_dir};

/// A glTF document under construction: one binary buffer with views and
/// accessors appended as needed.
#[derive(Default)]
struct Doc {
    bin: Vec<u8>,
    views: Vec<Value>,
    accessors: Vec<Value>,
}

impl Doc {
    fn add(&mut self, bytes: &[u8], mut accessor: Value) -> usize {
        while self.bin.len() % 4 != 0 {
            self.bin.push(0);
        }
        self.views
            .push(json!({"buffer": 0, "byteOffset": self.bin.len(), "byteLength": bytes.len()}));
        self.bin.extend_from_slice(bytes);
        accessor["bufferView"] = json!(self.views.len() - 1);
        self.accessors.push(accessor);
        self.accessors.len() - 1
    }

    fn positions(&mut self, p: &[[f32; 3]]) -> usize {
        let bytes: Vec<u8> = p.iter().flatten().flat_map(|f| f.to_le_bytes()).collect();
        self.add(&bytes, json!({"componentType": 5126, "count": p.len(), "type": "VEC3"}))
    }

    fn indices(&mut self, i: &[u16]) -> usize {
        let bytes: Vec<u8> = i.iter().flat_map(|v| v.to_le_bytes()).collect();
        self.add(
            &bytes,
            json!({"componentType": 5123, "count": i.len(), "type": "SCALAR"}),
        )
    }

    /// The document with `rest` merged in, the buffer as a data URI.
    fn finish(self, rest: Value) -> Value {
        let mut v = json!({
            "asset": {"version": "2.0"},
            "buffers": [{
                "byteLength": self.bin.len(),
                "uri": format!("data:application/octet-stream;base64,{}",
                    base64::engine::general_purpose::STANDARD.encode(&self.bin)),
            }],
            "bufferViews": self.views,
            "accessors": self.accessors,
        });
        for (k, x) in rest.as_object().unwrap() {
            v[k] = x.clone();
        }
        v
    }
}

const TRIANGLE: [[f32; 3]; 3] = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]];

/// One triangle mesh (mesh 0) drawn by node 0 of scene 0.
fn triangle_scene(node: Value) -> Value {
    let mut d = Doc::default();
    let p = d.positions(&TRIANGLE);
    let i = d.indices(&[0, 1, 2]);
    let mut n = node;
    n["mesh"] = json!(0);
    d.finish(json!({
        "scene": 0,
        "scenes": [{"nodes": [0]}],
        "nodes": [n],
        "meshes": [{"primitives": [{"attributes": {"POSITION": p}, "indices": i}]}],
    }))
}

fn write(dir: &Path, name: &str, v: &Value) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, serde_json::to_vec(v).unwrap()).unwrap();
    p
}

fn load(p: &Path) -> Result<projtex::scene::Scene, String> {
    let r = std::panic::catch_unwind(|| projtex::app::load_scene(Some(p)).map_err(|e| format!("{e:#}")));
    r.unwrap_or_else(|_| panic!("{}: the loader panicked", p.display()))
}

fn load_err(p: &Path) -> String {
    match load(p) {
        Ok(s) => panic!(
            "{}: loaded {} object(s) with bounds {:?}..{:?}; expected an error",
            p.display(),
            s.objects.len(),
            s.aabb.min,
            s.aabb.max
        ),
        Err(e) => e,
    }
}

/// Asserts `e` names the file and contains every needle.
fn assert_names(e: &str, file: &Path, needles: &[&str]) {
    let name = file.file_name().unwrap().to_string_lossy();
    assert!(e.contains(&*name), "error lacks the file name {name}: {e}");
    for n in needles {
        assert!(e.contains(n), "error lacks {n:?}: {e}");
    }
}

/// A model whose single buffer has `uri` and `byte_length`, drawing the
/// buffer's first 36 bytes as a triangle.
fn external_buffer_model(uri: &str, byte_length: u64) -> Value {
    json!({
        "asset": {"version": "2.0"},
        "scene": 0,
        "scenes": [{"nodes": [0]}],
        "nodes": [{"mesh": 0}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}],
        "buffers": [{"uri": uri, "byteLength": byte_length}],
        "bufferViews": [{"buffer": 0, "byteLength": 36}],
        "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3"}],
    })
}

fn triangle_bytes() -> Vec<u8> {
    TRIANGLE.iter().flatten().flat_map(|f| f.to_le_bytes()).collect()
}

#[test]
fn buffer_uris_cannot_leave_the_models_folder() {
    let d = temp_dir("hostile-uris");
    let models = d.join("models");
    std::fs::create_dir_all(models.join("sub")).unwrap();
    // Valid positions outside the folder: a loader that reads them loads.
    std::fs::write(d.join("secret.bin"), triangle_bytes()).unwrap();
    std::os::unix::fs::symlink("../secret.bin", models.join("link.bin")).unwrap();
    std::os::unix::fs::symlink("..", models.join("up")).unwrap();
    let secret_abs = std::fs::canonicalize(d.join("secret.bin")).unwrap();
    let outside = "leads outside the model's folder";
    let absolute = "is an absolute path";
    let cases: Vec<(String, &str)> = vec![
        ("../secret.bin".into(), outside),
        ("../../../../../../../../etc/passwd".into(), outside),
        ("sub/../../secret.bin".into(), outside),
        ("%2e%2e/secret.bin".into(), outside),
        ("%2E%2E%2Fsecret.bin".into(), outside),
        ("link.bin".into(), outside),
        ("up/secret.bin".into(), outside),
        ("/etc/passwd".into(), absolute),
        (secret_abs.display().to_string(), absolute),
        ("%2Fetc%2Fpasswd".into(), absolute),
        ("file:///etc/passwd".into(), "URIs with a scheme (file:) are not read"),
        (format!("file://{}", secret_abs.display()), "URIs with a scheme (file:)"),
        ("http://localhost/x.bin".into(), "URIs with a scheme (http:)"),
        ("%FF%FE.bin".into(), "percent-decodes to bytes that are not UTF-8"),
        ("a%00.bin".into(), "percent-decodes to a NUL byte"),
    ];
    for (uri, why) in &cases {
        let f = write(&models, "m.gltf", &external_buffer_model(uri, 36));
        let e = load_err(&f);
        assert_names(&e, &f, &[&format!("buffers[0].uri \"{}\"", uri.escape_debug()), why]);
    }
    // The same bytes inside the folder load, through a symlink too.
    std::fs::write(models.join("ok.bin"), triangle_bytes()).unwrap();
    std::os::unix::fs::symlink("ok.bin", models.join("ok_link.bin")).unwrap();
    for uri in ["ok.bin", "sub/../ok.bin", "ok_link.bin", "%6Fk.bin"] {
        let f = write(&models, "m.gltf", &external_buffer_model(uri, 36));
        assert_eq!(load(&f).unwrap().objects.len(), 1, "{uri}");
    }
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn only_regular_files_are_read_and_never_past_byte_length() {
    let d = temp_dir("hostile-files");
    std::os::unix::fs::symlink("/dev/zero", d.join("zero.bin")).unwrap();
    std::os::unix::fs::symlink("/dev", d.join("dev")).unwrap();
    std::fs::create_dir_all(d.join("folder.bin")).unwrap();
    assert!(std::process::Command::new("mkfifo")
        .arg(d.join("fifo.bin"))
        .status()
        .unwrap()
        .success());
    std::fs::write(d.join("short.bin"), [0u8; 3]).unwrap();
    let mut long = triangle_bytes();
    long.extend([0xffu8; 1000]);
    std::fs::write(d.join("long.bin"), &long).unwrap();
    let cases: &[(&str, u64, &[&str])] = &[
        ("/dev/zero", 36, &["\"/dev/zero\"", "absolute"]),
        ("zero.bin", 36, &["\"zero.bin\"", "leads outside"]),
        ("dev/zero", 36, &["\"dev/zero\"", "leads outside"]),
        ("fifo.bin", 36, &["\"fifo.bin\"", "is a FIFO, not a regular file"]),
        (
            "folder.bin",
            36,
            &["\"folder.bin\"", "is a directory, not a regular file"],
        ),
        (
            "short.bin",
            36,
            &["\"short.bin\"", "has 3 bytes, fewer than the 36 the file declares"],
        ),
        (
            "long.bin",
            1 << 40,
            &["buffers[0].byteLength is 1099511627776 bytes", "limit 2147483648"],
        ),
        ("missing.bin", 36, &["\"missing.bin\"", "No such file"]),
    ];
    for (uri, len, needles) in cases {
        let f = write(&d, "m.gltf", &external_buffer_model(uri, *len));
        let t = Instant::now();
        let e = load_err(&f);
        assert!(t.elapsed() < Duration::from_secs(5), "{uri}: took {:?}", t.elapsed());
        assert_names(&e, &f, needles);
    }
    // A longer file is read only up to byteLength (the 0xff tail would be
    // NaN positions if it were used).
    let f = write(&d, "m.gltf", &external_buffer_model("long.bin", 36));
    let s = load(&f).unwrap();
    assert_eq!((s.objects.len(), s.stats.dropped_vertices), (1, 0));
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn node_graphs_that_multiply_instances_are_refused_by_node() {
    let d = temp_dir("hostile-graph");
    // Node i lists node i+1 twice: 2^40 instances if walked as written.
    let mut nodes: Vec<Value> = (0..40).map(|i| json!({"children": [i + 1, i + 1]})).collect();
    nodes.push(json!({"mesh": 0}));
    let mut v = triangle_scene(json!({}));
    v["nodes"] = json!(nodes);
    let f = write(&d, "doubling.gltf", &v);
    assert!(std::fs::metadata(&f).unwrap().len() < 2048);
    let t = Instant::now();
    assert_names(
        &load_err(&f),
        &f,
        &["nodes[1] is listed twice among the children of nodes[0]"],
    );
    assert!(t.elapsed() < Duration::from_secs(2));
    // Two parents, a cycle, a self-parent.
    let graphs: &[(Value, Value, &str)] = &[
        (
            json!([{"children": [2]}, {"children": [2]}, {"mesh": 0}]),
            json!([0, 1]),
            "nodes[2] has two parents, nodes[0] and nodes[1]",
        ),
        (
            json!([{"children": [1]}, {"children": [0], "mesh": 0}]),
            json!([0]),
            "is its own ancestor",
        ),
        (
            json!([{"children": [0], "mesh": 0}]),
            json!([0]),
            "nodes[0] lists itself as a child",
        ),
        (
            json!([{"children": [1]}, {"mesh": 0}]),
            json!([1]),
            "scenes[0].nodes[0]: nodes[1] is a child of nodes[0], so it cannot be a scene root",
        ),
    ];
    for (nodes, roots, want) in graphs {
        let mut v = triangle_scene(json!({}));
        v["nodes"] = nodes.clone();
        v["scenes"] = json!([{"nodes": roots}]);
        let f = write(&d, "graph.gltf", &v);
        assert_names(&load_err(&f), &f, &[want]);
    }
    // A scene listing node 0 a million times.
    let mut v = triangle_scene(json!({}));
    v["scenes"] = json!([{"nodes": vec![0; 1_000_000]}]);
    let f = write(&d, "million.gltf", &v);
    let t = Instant::now();
    assert_names(
        &load_err(&f),
        &f,
        &["scenes[0].nodes[1]: nodes[0] is listed more than once as a root"],
    );
    assert!(t.elapsed() < Duration::from_secs(5));
    // A chain 100,000 nodes deep is a valid tree: walked without recursion.
    let n = 100_000;
    let mut nodes: Vec<Value> = (0..n - 1).map(|i| json!({"children": [i + 1]})).collect();
    nodes.push(json!({"mesh": 0, "translation": [5, 0, 0]}));
    let mut v = triangle_scene(json!({}));
    v["nodes"] = json!(nodes);
    let f = write(&d, "deep.gltf", &v);
    let s = load(&f).unwrap();
    assert_eq!(s.objects.len(), 1);
    assert_eq!(s.objects[0].aabb.min.x, 5.0);
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn sizes_are_checked_before_allocation() {
    let d = temp_dir("hostile-sizes");
    let check = |v: &Value, needles: &[&str]| {
        let f = write(&d, "m.gltf", v);
        let t = Instant::now();
        assert_names(&load_err(&f), &f, needles);
        assert!(
            t.elapsed() < Duration::from_secs(2),
            "{needles:?} took {:?}",
            t.elapsed()
        );
    };
    let base = triangle_scene(json!({}));
    // Accessor ranges: overflowing and out-of-view counts and offsets.
    let mut v = base.clone();
    v["accessors"][0]["count"] = json!(1u64 << 62);
    check(
        &v,
        &[
            "the scene has 4611686018427387904 vertices (summed over instances)",
            "limit 20000000",
        ],
    );
    let mut v = base.clone();
    v["accessors"][0]["count"] = json!(4);
    check(
        &v,
        &[
            "accessors[0]",
            "4 element(s) of 12 bytes every 12 from byte 0 need 48 bytes, but its bufferView has 36",
        ],
    );
    let mut v = base.clone();
    v["accessors"][0]["byteOffset"] = json!(u64::MAX);
    check(&v, &["accessors[0]", "more than 2^64"]);
    let mut v = base.clone();
    v["bufferViews"][0]["byteOffset"] = json!(u64::MAX - 4);
    check(&v, &["bufferViews[0] spans bytes", "overflow"]);
    let mut v = base.clone();
    v["bufferViews"][0]["byteStride"] = json!(4);
    check(&v, &["byteStride 4 is smaller than one element (12 bytes)"]);
    let mut v = base.clone();
    v["meshes"][0]["primitives"][0]["attributes"]["POSITION"] = json!(99);
    check(&v, &["refers to accessors[99], but the file has 2 accessors"]);
    // Budgets from accessor counts: data-less accessors claim huge counts.
    let mut v = base.clone();
    v["accessors"]
        .as_array_mut()
        .unwrap()
        .push(json!({"componentType": 5125, "count": 90_000_000u64, "type": "SCALAR"}));
    v["meshes"][0]["primitives"][0]["indices"] = json!(2);
    check(
        &v,
        &[
            "the scene has 30000000 triangles (summed over instances)",
            "limit 20000000",
        ],
    );
    let mut v = base.clone();
    v["accessors"][0] = json!({"componentType": 5126, "count": 30_000_000u64, "type": "VEC3"});
    check(&v, &["the scene has 30000000 vertices", "limit 20000000"]);
    // GPU instances count as objects.
    let mut v = base.clone();
    v["accessors"]
        .as_array_mut()
        .unwrap()
        .push(json!({"componentType": 5126, "count": 2_000_000u64, "type": "VEC3"}));
    v["nodes"][0]["extensions"] = json!({"EXT_mesh_gpu_instancing": {"attributes": {"TRANSLATION": 2}}});
    check(
        &v,
        &[
            "nodes[0].extensions.EXT_mesh_gpu_instancing has 2000000 instances",
            "limit 1000000",
        ],
    );
    // A mesh shared by many nodes multiplies its triangles.
    let mut v = base.clone();
    v["accessors"]
        .as_array_mut()
        .unwrap()
        .push(json!({"componentType": 5125, "count": 3_000_000u64, "type": "SCALAR"}));
    v["meshes"][0]["primitives"][0]["indices"] = json!(2);
    v["nodes"] = json!(vec![json!({"mesh": 0}); 21]);
    v["scenes"] = json!([{"nodes": (0..21).collect::<Vec<_>>()}]);
    check(&v, &["the scene has 21000000 triangles"]);
    // GLB containers: declared lengths are checked, not trusted.
    let mut glb = b"glTF".to_vec();
    glb.extend(2u32.to_le_bytes());
    glb.extend(4u32.to_le_bytes());
    let f = d.join("short.glb");
    std::fs::write(&f, &glb).unwrap();
    assert_names(&load_err(&f), &f, &["GLB header declares 4 bytes, but the file has 12"]);
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn non_finite_geometry_is_dropped_and_counted() {
    let d = temp_dir("hostile-nan");
    // Two triangles sharing an edge; vertex 3 is NaN: one triangle drops.
    let mut doc = Doc::default();
    let p = doc.positions(&[
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [f32::NAN, 1.0, 0.0],
        [f32::INFINITY, 0.0, 0.0],
    ]);
    let i = doc.indices(&[0, 1, 2, 1, 3, 2, 0, 4, 1]);
    let v = doc.finish(json!({
        "scene": 0,
        "scenes": [{"nodes": [0, 1]}],
        "nodes": [
            {"mesh": 0, "name": "partly_nan"},
            // JSON has no NaN; a matrix scaling by 1e38 puts every vertex
            // but the origin beyond the coordinate limit.
            {"mesh": 0, "name": "huge_matrix", "matrix": [1e38, 0, 0, 0, 0, 1e38, 0, 0, 0, 0, 1e38, 0, 0, 0, 0, 1]},
        ],
        "meshes": [{"primitives": [{"attributes": {"POSITION": p}, "indices": i}]}],
    }));
    let f = write(&d, "nan.gltf", &v);
    let s = load(&f).unwrap();
    assert_eq!(s.objects.len(), 1);
    assert_eq!(s.objects[0].name, "partly_nan");
    // Vertices 3 and 4 of the first instance; all but vertex 0 of the
    // scaled one (1e38 is beyond the coordinate limit).
    assert_eq!(s.stats.dropped_vertices, 2 + 4);
    assert_eq!(s.stats.dropped_triangles, 2 + 3);
    assert_eq!(s.stats.skipped_objects, 1);
    assert_eq!(s.stats.triangles, 1);
    assert!(s.aabb.min.is_finite() && s.aabb.max.is_finite());
    // The counts reach `info --json`, and the warning stderr.
    let o = projtex(&d, &["info", f.to_str().unwrap(), "--json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let j: Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(
        (&j["dropped_vertices"], &j["dropped_triangles"], &j["skipped_objects"]),
        (&json!(6), &json!(5), &json!(1))
    );
    let e = stderr(&o);
    assert!(
        e.contains("dropped 6 vertex instance(s) with non-finite positions") && e.contains("5 triangle(s)"),
        "{e}"
    );
    assert!(e.contains("skipped 1 object(s) left with no triangles"), "{e}");
    // Nothing usable at all: a clean error.
    let f = write(&d, "all.gltf", &triangle_scene(json!({"translation": [1e38, 0, 0]})));
    assert_names(&load_err(&f), &f, &["the scene has no triangles to draw"]);
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn gpu_instancing_makes_one_object_per_instance() {
    let d = temp_dir("instancing");
    let mut doc = Doc::default();
    // A unit cube, as in the SimpleInstancing sample: 5×5×5 instances.
    let corners: Vec<[f32; 3]> = (0..8)
        .map(|k| {
            [
                (k & 1) as f32 - 0.5,
                ((k >> 1) & 1) as f32 - 0.5,
                ((k >> 2) & 1) as f32 - 0.5,
            ]
        })
        .collect();
    let p = doc.positions(&corners);
    let faces: [u16; 36] = [
        0, 2, 1, 1, 2, 3, 4, 5, 6, 5, 7, 6, 0, 1, 4, 1, 5, 4, 2, 6, 3, 3, 6, 7, 0, 4, 2, 2, 4, 6, 1, 3, 5, 3, 7, 5,
    ];
    let i = doc.indices(&faces);
    let mut t = Vec::new();
    for x in 0..5 {
        for y in 0..5 {
            for z in 0..5 {
                t.push([x as f32 * 3.0, y as f32 * 3.0, z as f32 * 3.0]);
            }
        }
    }
    let tb: Vec<u8> = t.iter().flatten().flat_map(|f| f.to_le_bytes()).collect();
    let ta = doc.add(&tb, json!({"componentType": 5126, "count": 125, "type": "VEC3"}));
    // Rotations as normalized shorts (identity: w = 32767), scales as floats.
    let rb: Vec<u8> = (0..125)
        .flat_map(|_| [0i16, 0, 0, 32767])
        .flat_map(i16::to_le_bytes)
        .collect();
    let ra = doc.add(
        &rb,
        json!({"componentType": 5122, "normalized": true, "count": 125, "type": "VEC4"}),
    );
    let sb: Vec<u8> = (0..125)
        .flat_map(|k| [1.0f32 + (k % 2) as f32; 3])
        .flat_map(f32::to_le_bytes)
        .collect();
    let sa = doc.add(&sb, json!({"componentType": 5126, "count": 125, "type": "VEC3"}));
    let v = doc.finish(json!({
        "extensionsUsed": ["EXT_mesh_gpu_instancing"],
        "extensionsRequired": ["EXT_mesh_gpu_instancing"],
        "scene": 0,
        "scenes": [{"nodes": [0]}],
        "nodes": [{"mesh": 0, "name": "box", "translation": [100, 0, 0],
            "extensions": {"EXT_mesh_gpu_instancing": {"attributes": {"TRANSLATION": ta, "ROTATION": ra, "SCALE": sa}}}}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": p}, "indices": i}]}],
    }));
    let f = write(&d, "instancing.gltf", &v);
    let s = load(&f).unwrap();
    assert_eq!(s.objects.len(), 125);
    assert_eq!(s.stats.triangles, 125 * 12);
    assert!(s.objects.iter().all(|o| o.name == "box"));
    for (k, o) in s.objects.iter().enumerate() {
        let want = glam::DVec3::new(100.0 + t[k][0] as f64, t[k][1] as f64, t[k][2] as f64);
        let half = 0.5 * (1.0 + (k % 2) as f64);
        assert!((o.aabb.centre() - want).abs().max_element() < 1e-9, "instance {k}");
        assert!(
            (o.aabb.size() - glam::DVec3::splat(2.0 * half)).abs().max_element() < 1e-4,
            "instance {k}"
        );
    }
    assert!(
        s.notes.iter().any(|n| n.contains("EXT_mesh_gpu_instancing")),
        "{:?}",
        s.notes
    );
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn exporters_extensions_are_accepted_or_refused_by_name() {
    let d = temp_dir("extensions");
    for ext in [
        "KHR_materials_clearcoat",
        "KHR_materials_unlit",
        "KHR_materials_pbrSpecularGlossiness",
        "KHR_materials_iridescence",
        "KHR_materials_transmission",
        "KHR_texture_transform",
        "KHR_texture_basisu",
    ] {
        let mut v = triangle_scene(json!({}));
        v["extensionsUsed"] = json!([ext]);
        v["extensionsRequired"] = json!([ext]);
        v["materials"] = json!([{"extensions": {ext: {"clearcoatFactor": 1.0}}}]);
        v["meshes"][0]["primitives"][0]["material"] = json!(0);
        let f = write(&d, "ext.gltf", &v);
        let s = load(&f).unwrap_or_else(|e| panic!("{ext}: {e}"));
        assert!(
            s.notes.contains(&format!(
                "required extension {ext} accepted: it does not change geometry"
            )),
            "{ext}: {:?}",
            s.notes
        );
    }
    for (ext, hint) in [("EXT_meshopt_compression", "meshopt"), ("VENDOR_made_up", "")] {
        let mut v = triangle_scene(json!({}));
        v["extensionsRequired"] = json!([ext]);
        let f = write(&d, "ext.gltf", &v);
        assert_names(
            &load_err(&f),
            &f,
            &[
                &format!("requires the extension {ext}, which projtex does not support"),
                hint,
            ],
        );
    }
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn quantized_meshes_are_dequantized_as_the_spec_says() {
    let d = temp_dir("quantization");
    let mut doc = Doc::default();
    // Normalized unsigned shorts: 65535 is 1.0; the node scale of 10 then
    // gives 10 units. Plain bytes are their integer value.
    let pu16: Vec<u8> = [[0u16, 0, 0], [65535, 0, 0], [0, 65535, 0], [0, 0, 0]]
        .iter()
        .flatten()
        .flat_map(|v| v.to_le_bytes())
        .collect();
    let pn = doc.add(
        &pu16,
        json!({"componentType": 5123, "normalized": true, "count": 4, "type": "VEC3"}),
    );
    let pi8: Vec<u8> = [[0i8, 0, 0], [-3, 0, 0], [0, 5, 0], [0, 0, 0]]
        .iter()
        .flatten()
        .map(|&v| v as u8)
        .collect();
    // Byte elements are padded to 4 bytes per element, as glTF requires.
    let pi8: Vec<u8> = pi8.chunks(3).flat_map(|c| [c[0], c[1], c[2], 0]).collect();
    let pb = doc.add(&pi8, json!({"componentType": 5120, "count": 4, "type": "VEC3"}));
    doc.views.last_mut().unwrap()["byteStride"] = json!(4);
    let nb: Vec<u8> = [[0i8, 0, 127, 0]; 4].iter().flatten().map(|&v| v as u8).collect();
    let na = doc.add(
        &nb,
        json!({"componentType": 5120, "normalized": true, "count": 4, "type": "VEC3"}),
    );
    doc.views.last_mut().unwrap()["byteStride"] = json!(4);
    let i = doc.indices(&[0, 1, 2]);
    let v = doc.finish(json!({
        "extensionsUsed": ["KHR_mesh_quantization"],
        "extensionsRequired": ["KHR_mesh_quantization"],
        "scene": 0,
        "scenes": [{"nodes": [0, 1]}],
        "nodes": [{"mesh": 0, "scale": [10, 10, 10]}, {"mesh": 1}],
        "meshes": [
            {"primitives": [{"attributes": {"POSITION": pn, "NORMAL": na}, "indices": i}]},
            {"primitives": [{"attributes": {"POSITION": pb}, "indices": i}]},
        ],
    }));
    let f = write(&d, "quantized.gltf", &v);
    let s = load(&f).unwrap();
    assert_eq!(s.objects.len(), 2);
    let a = &s.objects[0].aabb;
    assert_eq!((a.min.to_array(), a.max.to_array()), ([0.0; 3], [10.0, 10.0, 0.0]));
    let b = &s.objects[1].aabb;
    assert_eq!(
        (b.min.to_array(), b.max.to_array()),
        ([-3.0, 0.0, 0.0], [0.0, 5.0, 0.0])
    );
    let first = s.objects[0].first_vertex as usize;
    assert_eq!(s.normals[first], [0.0, 0.0, 1.0]);
    // A float accessor marked normalized, or 32-bit integer positions, are
    // not glTF.
    let mut bad = v.clone();
    bad["accessors"][pn]["componentType"] = json!(5125);
    let f = write(&d, "bad.gltf", &bad);
    assert_names(
        &load_err(&f),
        &f,
        &["normalized U32 Vec3, which glTF does not allow for Position"],
    );
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn files_without_a_default_scene_show_scene_zero_or_every_root() {
    let d = temp_dir("no-scene");
    let mut v = triangle_scene(json!({"name": "a"}));
    v["nodes"] = json!([{"mesh": 0, "name": "a"}, {"mesh": 0, "name": "b", "translation": [5, 0, 0]}]);
    v.as_object_mut().unwrap().remove("scene");
    v["scenes"] = json!([{"nodes": [1]}, {"nodes": [0]}]);
    let f = write(&d, "noscene.gltf", &v);
    let s = load(&f).unwrap();
    assert_eq!(s.objects.iter().map(|o| o.name.as_str()).collect::<Vec<_>>(), ["b"]);
    assert!(s
        .notes
        .contains(&"the file names no default scene: scene 0 is shown".to_string()));
    v.as_object_mut().unwrap().remove("scenes");
    let f = write(&d, "noscenes.gltf", &v);
    let s = load(&f).unwrap();
    assert_eq!(
        s.objects.iter().map(|o| o.name.as_str()).collect::<Vec<_>>(),
        ["a", "b"]
    );
    assert!(s
        .notes
        .contains(&"the file has no scenes: every root node is shown".to_string()));
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn out_writes_through_symlinks_and_refuses_special_files() {
    let d = temp_dir("hostile-out");
    std::fs::create_dir_all(d.join("real")).unwrap();
    std::fs::write(d.join("real/image.png"), b"old").unwrap();
    std::os::unix::fs::symlink("real/image.png", d.join("link.png")).unwrap();
    let args = |out: &str| -> Vec<String> {
        ["render", "--out", out, "--width", "32", "--height", "24"]
            .iter()
            .map(|s| s.to_string())
            .collect()
    };
    let run = |out: &str| {
        let a = args(out);
        projtex(&d, &a.iter().map(String::as_str).collect::<Vec<_>>())
    };
    let o = run("link.png");
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(std::fs::symlink_metadata(d.join("link.png"))
        .unwrap()
        .file_type()
        .is_symlink());
    assert!(std::fs::read(d.join("real/image.png")).unwrap().starts_with(b"\x89PNG"));
    assert!(std::fs::read_dir(&d)
        .unwrap()
        .chain(std::fs::read_dir(d.join("real")).unwrap())
        .all(|e| { !e.unwrap().file_name().to_string_lossy().contains(".tmp-") }));
    assert!(std::process::Command::new("mkfifo")
        .arg(d.join("fifo.png"))
        .status()
        .unwrap()
        .success());
    std::fs::create_dir_all(d.join("folder.png")).unwrap();
    for (out, kind) in [("fifo.png", "a FIFO"), ("folder.png", "a directory")] {
        let t = Instant::now();
        let o = run(out);
        assert!(t.elapsed() < Duration::from_secs(60));
        assert_clean_failure(&o, &[out, kind, "refusing to replace it"]);
    }
    use std::os::unix::fs::FileTypeExt;
    assert!(std::fs::metadata(d.join("fifo.png")).unwrap().file_type().is_fifo());
    assert!(std::fs::metadata(d.join("folder.png")).unwrap().is_dir());
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn style_transfer_images_stay_inside_the_styles_folder() {
    let d = temp_dir("hostile-style");
    let styles = d.join("styles");
    std::fs::create_dir_all(&styles).unwrap();
    let ramp = image::GrayImage::from_fn(8, 1, |x, _| image::Luma([x as u8 * 30]));
    ramp.save(d.join("outside.png")).unwrap();
    ramp.save(styles.join("ramp.png")).unwrap();
    std::os::unix::fs::symlink("../outside.png", styles.join("link.png")).unwrap();
    assert!(std::process::Command::new("mkfifo")
        .arg(styles.join("fifo.png"))
        .status()
        .unwrap()
        .success());
    image::GrayImage::new(1 << 24, 1).save(styles.join("wide.png")).unwrap();
    let outside_abs = std::fs::canonicalize(d.join("outside.png")).unwrap();
    let cases: Vec<(String, &str)> = vec![
        ("../outside.png".into(), "leads outside"),
        ("link.png".into(), "leads outside"),
        (outside_abs.display().to_string(), "is an absolute path"),
        ("fifo.png".into(), "is a FIFO, not a regular file"),
        ("wide.png".into(), "is 16777216×1 pixels; at most 65536×4096"),
    ];
    for (image, why) in &cases {
        let f = styles.join("style.json");
        std::fs::write(&f, json!({"defaults": {"transfer": {"image": image}}}).to_string()).unwrap();
        let t = Instant::now();
        let e = match projtex::app::load_style(Some(&f)) {
            Ok(_) => panic!("{image}: loaded"),
            Err(e) => format!("{e:#}"),
        };
        assert!(t.elapsed() < Duration::from_secs(5));
        assert_names(&e, &f, &["defaults.transfer.image", why]);
    }
    let f = styles.join("style.json");
    std::fs::write(&f, json!({"defaults": {"transfer": {"image": "ramp.png"}}}).to_string()).unwrap();
    assert!(projtex::app::load_style(Some(&f)).is_ok());
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn script_outputs_stay_inside_the_out_folder() {
    let d = temp_dir("hostile-script");
    let out = d.join("out");
    std::fs::create_dir_all(&out).unwrap();
    std::os::unix::fs::symlink("..", out.join("up")).unwrap();
    let escape = d.join("escape.png");
    let cases: Vec<(Value, &str)> = vec![
        (json!({"type": "screenshot", "path": "../escape.png"}), "leads outside"),
        (json!({"type": "screenshot", "path": "up/escape.png"}), "leads outside"),
        (
            json!({"type": "screenshot", "path": escape.display().to_string()}),
            "is an absolute path",
        ),
        (json!({"type": "save_style", "path": "../escape.json"}), "leads outside"),
    ];
    for (event, why) in &cases {
        let script = d.join("s.json");
        std::fs::write(&script, json!({"viewport": [32, 24], "events": [event]}).to_string()).unwrap();
        let o = projtex(&d, &["render", "--script", "s.json", "--out", "out/final.png"]);
        assert_clean_failure(&o, &["s.json", "events[0]", why]);
        assert!(!escape.exists() && !d.join("escape.json").exists());
        assert!(!out.join("final.png").exists(), "nothing is written on failure");
    }
    std::fs::remove_dir_all(&d).ok();
}
