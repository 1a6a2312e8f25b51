//! The mutation fuzzer's engine, shared by `examples/fuzz` (timed
//! campaigns) and `tests/inputs/fuzz_smoke.rs` (a bounded count in the suite).
//!
//! Each case is a seeded mutation of a seed input (a shared model with its
//! buffer, a style, a script): byte-level edits of one of its files, or
//! edits of its JSON structure. A child process loads the case, with a
//! memory cap; the parent fails the case on a panic, an abort or a signal,
//! a run past the time limit, or the memory cap being hit.

#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use serde_json::Value;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    Model,
    /// One Draco primitive of the gearbox as a model of its own, mutated
    /// where the stream's header and connectivity counts lie.
    Draco,
    Style,
    Script,
    /// A hostile file where a style, a script or a CSV is expected: a
    /// symlink to a device, a FIFO, a huge sparse file, a loop.
    Paths,
}

impl Kind {
    pub const ALL: [Kind; 5] = [Kind::Model, Kind::Draco, Kind::Style, Kind::Script, Kind::Paths];

    pub fn name(self) -> &'static str {
        match self {
            Kind::Model => "model",
            Kind::Draco => "draco",
            Kind::Style => "style",
            Kind::Script => "script",
            Kind::Paths => "paths",
        }
    }

    pub fn parse(s: &str) -> Option<Kind> {
        Kind::ALL.into_iter().find(|k| k.name() == s)
    }
}

/// One input: its files (the first is the one loaded) by name.
#[derive(Clone)]
pub struct Seed {
    pub kind: Kind,
    pub label: String,
    pub files: Vec<(String, Vec<u8>)>,
}

fn read_seed(kind: Kind, label: &str, dir: &Path, names: &[&str]) -> Option<Seed> {
    let files = names
        .iter()
        .map(|n| std::fs::read(dir.join(n)).ok().map(|b| (n.to_string(), b)))
        .collect::<Option<Vec<_>>>()?;
    Some(Seed {
        kind,
        label: label.into(),
        files,
    })
}

/// Seeds of one kind. Models: a small test file, its GLB form, and the
/// shared models small enough to load many times a second (the engine,
/// the Draco gearbox, the truck). Styles and scripts: the docs' own.
pub fn seeds(kind: Kind, repo: &Path, models: Option<&Path>) -> Vec<Seed> {
    let mut out = Vec::new();
    match kind {
        Kind::Model => {
            out.extend(read_seed(
                kind,
                "two_triangles",
                &repo.join("tests/data"),
                &["two_triangles.gltf"],
            ));
            if let Some(s) = out.first().cloned() {
                out.push(Seed {
                    label: "two_triangles.glb".into(),
                    files: vec![("m.glb".into(), to_glb(&s.files[0].1))],
                    ..s
                });
            }
            if let Some(m) = models {
                for (label, dir, names) in [
                    (
                        "2CylinderEngine",
                        "2CylinderEngine",
                        &["2CylinderEngine.gltf", "2CylinderEngine0.bin"][..],
                    ),
                    (
                        "GearboxAssy-draco",
                        "GearboxAssy-draco",
                        &["GearboxAssy.gltf", "GearboxAssy0.bin"][..],
                    ),
                    (
                        "OpenMATERIAL_truck",
                        "OpenMATERIAL_truck",
                        &["truck_example.gltf", "truck_example.bin"][..],
                    ),
                ] {
                    out.extend(read_seed(kind, label, &m.join(dir), names));
                }
            }
        }
        Kind::Draco => {
            if let Some(m) = models {
                out.extend(super::kinds::draco_seeds(&m.join("GearboxAssy-draco")));
            }
        }
        Kind::Style => {
            for name in [
                "shading-mixed.json",
                "bounds-aabb.json",
                "bounds-oobb-symmetric.json",
                "interaction/manipulated-style.json",
            ] {
                out.extend(read_seed(kind, name, &repo.join("docs"), &[name]));
            }
            // A style with an image transfer function, and its image.
            let ramp = image::GrayImage::from_fn(16, 2, |x, _| image::Luma([(x * 17) as u8]));
            let mut png = Vec::new();
            if ramp
                .write_to(&mut std::io::Cursor::new(&mut png), image::ImageFormat::Png)
                .is_ok()
            {
                out.push(Seed {
                    kind,
                    label: "image-transfer".into(),
                    files: vec![
                        (
                            "style.json".into(),
                            br#"{"defaults":{"transfer":{"image":"ramp.png"},"gradient":{"q":4}}}"#.to_vec(),
                        ),
                        ("ramp.png".into(), png),
                    ],
                });
            }
        }
        Kind::Paths => out.push(Seed {
            kind,
            label: "hostile paths".into(),
            files: vec![("case.paths".into(), Vec::new())],
        }),
        Kind::Script => {
            for name in ["gradient.json", "manipulate.json", "select.json"] {
                out.extend(read_seed(kind, name, &repo.join("docs/scripts"), &[name]));
            }
        }
    }
    // Names inside the case folder: the loaded file keeps its extension.
    for s in &mut out {
        if let Some((name, _)) = s.files.first_mut() {
            if !name.contains('.') {
                name.push_str(".json");
            }
            let short = name.rsplit('/').next().unwrap_or_default().to_string();
            *name = short;
        }
    }
    out
}

/// The same glTF as a GLB: JSON chunk only (buffers stay data URIs).
pub fn to_glb(json: &[u8]) -> Vec<u8> {
    let mut j = json.to_vec();
    while j.len() % 4 != 0 {
        j.push(b' ');
    }
    let mut out = b"glTF".to_vec();
    out.extend(2u32.to_le_bytes());
    out.extend(((12 + 8 + j.len()) as u32).to_le_bytes());
    out.extend((j.len() as u32).to_le_bytes());
    out.extend(b"JSON");
    out.extend(j);
    out
}

const INTERESTING_U: &[u64] = &[
    0,
    1,
    2,
    3,
    4,
    7,
    8,
    255,
    256,
    65535,
    65536,
    1 << 31,
    1 << 32,
    1 << 53,
    u64::MAX,
];
const INTERESTING_F: &[f64] = &[-1.0, 0.5, 1e-300, 1e30, 1e38, 3.5e38, 1e308, -1e308, -0.0];
const INTERESTING_S: &[&str] = &[
    "",
    "../x.bin",
    "/dev/zero",
    "%FF%FE.bin",
    "%2e%2e/%2e%2e/etc/passwd",
    "file:///etc/passwd",
    "data:application/octet-stream;base64,AAAA",
    "data:,",
    "SCALAR",
    "VEC4",
    "MAT4",
    "NaN",
    "none",
    "smooth",
    "oobb",
    "\u{0}",
];

/// A fresh JSON value of a random kind, sometimes large or deep.
fn random_value(rng: &mut fastrand::Rng, depth: u32) -> Value {
    match rng.u32(0..10) {
        0 => Value::Null,
        1 => Value::Bool(rng.bool()),
        2 => Value::from(INTERESTING_U[rng.usize(..INTERESTING_U.len())]),
        3 => Value::from(-(rng.i64(0..1 << 40))),
        4 => serde_json::Number::from_f64(INTERESTING_F[rng.usize(..INTERESTING_F.len())])
            .map_or(Value::Null, Value::Number),
        5 => Value::from(INTERESTING_S[rng.usize(..INTERESTING_S.len())]),
        6 if depth < 4 => Value::Array((0..rng.usize(0..5)).map(|_| random_value(rng, depth + 1)).collect()),
        7 if depth < 4 => Value::Object(
            (0..rng.usize(0..4))
                .map(|_| {
                    (
                        INTERESTING_S[rng.usize(..INTERESTING_S.len())].to_string(),
                        random_value(rng, depth + 1),
                    )
                })
                .collect(),
        ),
        8 => Value::from(rng.f64() * 10.0),
        _ => Value::from(rng.u64(0..100)),
    }
}

/// Paths to every value in the tree (as indices and keys).
fn value_paths(v: &Value, path: &mut Vec<Value>, out: &mut Vec<Vec<Value>>) {
    out.push(path.clone());
    match v {
        Value::Array(a) => {
            for (k, x) in a.iter().enumerate() {
                path.push(Value::from(k));
                value_paths(x, path, out);
                path.pop();
            }
        }
        Value::Object(m) => {
            for (k, x) in m {
                path.push(Value::from(k.as_str()));
                value_paths(x, path, out);
                path.pop();
            }
        }
        _ => {}
    }
}

fn at_mut<'a>(v: &'a mut Value, path: &[Value]) -> Option<&'a mut Value> {
    let mut cur = v;
    for p in path {
        cur = match p {
            Value::Number(n) => cur.get_mut(n.as_u64()? as usize)?,
            Value::String(s) => cur.get_mut(s.as_str())?,
            _ => return None,
        };
    }
    Some(cur)
}

/// One structural edit: replace a value, nudge a number, delete or
/// duplicate an element, copy a subtree elsewhere, or nest deeply.
pub fn mutate_json(v: &mut Value, rng: &mut fastrand::Rng) {
    let mut paths = Vec::new();
    value_paths(v, &mut Vec::new(), &mut paths);
    let Some(path) = paths.get(rng.usize(..paths.len().max(1))).cloned() else {
        return;
    };
    let donor = paths
        .get(rng.usize(..paths.len().max(1)))
        .and_then(|p| at_mut(&mut v.clone(), p).map(|x| x.clone()));
    let Some(target) = at_mut(v, &path) else { return };
    match rng.u32(0..12) {
        // Same type, hostile value: what a schema check lets through.
        8..=11 => {
            *target = match target {
                Value::Number(_) => match rng.u32(0..3) {
                    0 => Value::from(INTERESTING_U[rng.usize(..INTERESTING_U.len())]),
                    1 => Value::from(-rng.i64(1..1 << 33)),
                    _ => serde_json::Number::from_f64(INTERESTING_F[rng.usize(..INTERESTING_F.len())])
                        .map_or(Value::Null, Value::Number),
                },
                Value::String(_) => Value::from(INTERESTING_S[rng.usize(..INTERESTING_S.len())]),
                Value::Bool(b) => Value::Bool(!*b),
                _ => random_value(rng, 0),
            }
        }
        0 | 1 => *target = random_value(rng, 0),
        2 => {
            if let Some(n) = target.as_f64() {
                let f = [n + 1.0, n - 1.0, n * 2.0, -n, n * 1e10, n / 3.0][rng.usize(..6)];
                *target = if target.is_u64() || target.is_i64() {
                    Value::from(f as i64)
                } else {
                    serde_json::Number::from_f64(f).map_or(Value::Null, Value::Number)
                };
            } else {
                *target = random_value(rng, 0);
            }
        }
        3 => match target {
            Value::Array(a) if !a.is_empty() => {
                a.remove(rng.usize(..a.len()));
            }
            Value::Object(m) if !m.is_empty() => {
                let k = m.keys().nth(rng.usize(..m.len())).cloned().unwrap_or_default();
                m.remove(&k);
            }
            _ => *target = Value::Null,
        },
        4 => match target {
            Value::Array(a) if !a.is_empty() => {
                let x = a[rng.usize(..a.len())].clone();
                for _ in 0..rng.usize(1..50) {
                    a.push(x.clone());
                }
            }
            _ => *target = Value::Array(vec![target.clone(), target.clone()]),
        },
        5 => {
            if let Some(d) = donor {
                *target = d;
            }
        }
        6 => {
            let mut x = target.clone();
            for _ in 0..rng.usize(1..200) {
                x = Value::Array(vec![x]);
            }
            *target = x;
        }
        7 => {
            if let Value::Object(m) = target {
                m.insert(
                    INTERESTING_S[rng.usize(..INTERESTING_S.len())].to_string(),
                    random_value(rng, 0),
                );
            } else {
                *target = random_value(rng, 0);
            }
        }
        _ => {}
    }
}

/// Byte edits: flips, interesting bytes, runs, truncation, insertion,
/// duplication of a range.
pub fn mutate_bytes(b: &mut Vec<u8>, rng: &mut fastrand::Rng) {
    if b.is_empty() {
        b.push(rng.u8(..));
        return;
    }
    let at = rng.usize(..b.len());
    match rng.u32(0..7) {
        0 => b[at] ^= 1 << rng.u32(0..8),
        1 => b[at] = [0u8, 0xff, 0x7f, 0x80, b'"', b'\\', b'{', b'9'][rng.usize(..8)],
        2 => {
            let v = rng.u8(..);
            let n = rng.usize(1..64).min(b.len() - at);
            b[at..at + n].fill(v);
        }
        3 => b.truncate(at),
        4 => {
            let n = rng.usize(1..32);
            let ins: Vec<u8> = (0..n).map(|_| rng.u8(..)).collect();
            b.splice(at..at, ins);
        }
        5 => {
            let n = rng.usize(1..256).min(b.len() - at);
            let copy = b[at..at + n].to_vec();
            let to = rng.usize(..=b.len());
            b.splice(to..to, copy);
        }
        _ => {
            // A little-endian u32 of an interesting size, where a length
            // or count may lie.
            let v = [0u32, 1, 11, 12, 0x7fff_ffff, u32::MAX, 1 << 24][rng.usize(..7)];
            let n = 4.min(b.len() - at);
            b[at..at + n].copy_from_slice(&v.to_le_bytes()[..n]);
        }
    }
}

/// The files of case number `index` from `seed` (deterministic in both).
/// Half the cases edit the loaded file's JSON (so that most still parse
/// and reach the checks behind the parser), a third edit the bytes of a
/// companion file (a buffer, a Draco stream, an image), the rest the bytes
/// of the loaded file.
pub fn mutate(seed: &Seed, base_seed: u64, index: u64) -> Vec<(String, Vec<u8>)> {
    let mut rng = fastrand::Rng::with_seed(base_seed ^ index.wrapping_mul(0x9e37_79b9_7f4a_7c15));
    let mut files = seed.files.clone();
    if seed.kind == Kind::Draco {
        super::kinds::mutate_draco(&mut files, &mut rng);
        return files;
    }
    if seed.kind == Kind::Paths {
        return vec![("case.paths".into(), super::kinds::paths_case(&mut rng).into_bytes())];
    }
    let strategy = rng.u32(0..6);
    let json = if strategy < 3 && !files[0].1.starts_with(b"glTF") {
        serde_json::from_slice::<Value>(&files[0].1).ok()
    } else {
        None
    };
    if let Some(mut v) = json {
        for _ in 0..1 + rng.usize(..2) {
            mutate_json(&mut v, &mut rng);
        }
        files[0].1 = serde_json::to_vec(&v).unwrap_or_default();
    } else if strategy < 5 && files.len() > 1 {
        let f = rng.usize(1..files.len());
        for _ in 0..1 + rng.usize(..4) {
            mutate_bytes(&mut files[f].1, &mut rng);
        }
    } else {
        for _ in 0..1 + rng.usize(..3) {
            mutate_bytes(&mut files[0].1, &mut rng);
        }
    }
    files
}

/// Exit code of a child whose case was refused with a clean error.
pub const REFUSED: i32 = 2;

/// What the child does with a case: load it the way the CLI would.
/// Errors are fine; only a panic, abort or hang fails. Returns whether
/// the case was accepted.
pub fn run_target(kind: Kind, path: &Path) -> bool {
    match kind {
        Kind::Model | Kind::Draco => projtex::app::load_scene(Some(path))
            .map(|s| projtex::app::info_json(&s))
            .is_ok(),
        Kind::Style => projtex::app::load_style(Some(path))
            .map(|style| style.resolve(&projtex::scene::default_scene::default_scene()).is_ok())
            .unwrap_or(false),
        Kind::Script => projtex::script::Script::load(path).is_ok(),
        Kind::Paths => super::kinds::run_paths_case(path),
    }
}

/// Caps the address space of this process (the child), so that an
/// allocation past the cap fails (and aborts) instead of swapping.
pub fn cap_memory(bytes: u64) {
    let lim = libc::rlimit {
        rlim_cur: bytes,
        rlim_max: bytes,
    };
    // SAFETY: setrlimit reads the struct we pass and changes only this
    // process's limits; a failure is reported by the return value.
    let rc = unsafe { libc::setrlimit(libc::RLIMIT_AS, &lim) };
    if rc != 0 {
        eprintln!("fuzz child: setrlimit failed; running without a memory cap");
    }
}

#[derive(Debug)]
pub enum Outcome {
    /// Accepted (true) or refused with a clean error (false).
    Ok(bool),
    Failed(String),
}

/// Runs `cmd` (a child that loads one case) with a time limit.
pub fn run_child(mut cmd: Command, timeout: Duration) -> Outcome {
    cmd.stdin(Stdio::null()).stdout(Stdio::null()).stderr(Stdio::piped());
    let mut child = match cmd.spawn() {
        Ok(c) => c,
        Err(e) => return Outcome::Failed(format!("cannot start the child: {e}")),
    };
    // Drain stderr on a thread so a chatty child cannot block on a full pipe.
    let mut err = child.stderr.take();
    let reader = std::thread::spawn(move || {
        let mut s = Vec::new();
        if let Some(e) = err.as_mut() {
            use std::io::Read;
            let _ = e.take(64 * 1024).read_to_end(&mut s);
        }
        String::from_utf8_lossy(&s).into_owned()
    });
    let start = Instant::now();
    let status = loop {
        match child.try_wait() {
            Ok(Some(s)) => break Some(s),
            Ok(None) if start.elapsed() > timeout => {
                let _ = child.kill();
                let _ = child.wait();
                break None;
            }
            Ok(None) => std::thread::sleep(Duration::from_millis(2)),
            Err(e) => return Outcome::Failed(format!("cannot wait for the child: {e}")),
        }
    };
    let stderr = reader.join().unwrap_or_default();
    let tail = |s: &str| {
        s.lines()
            .rev()
            .take(12)
            .collect::<Vec<_>>()
            .into_iter()
            .rev()
            .collect::<Vec<_>>()
            .join("\n")
    };
    match status {
        None => Outcome::Failed(format!("hang: still running after {timeout:?}")),
        Some(s) if s.success() => Outcome::Ok(true),
        Some(s) if s.code() == Some(REFUSED) => Outcome::Ok(false),
        Some(s) => {
            use std::os::unix::process::ExitStatusExt;
            let what = if stderr.contains("memory allocation of") {
                "memory beyond the cap".to_string()
            } else if stderr.contains("panicked") {
                "panic".to_string()
            } else if let Some(sig) = s.signal() {
                format!("killed by signal {sig}")
            } else {
                format!("exit code {:?}", s.code())
            };
            Outcome::Failed(format!("{what}\n{}", tail(&stderr)))
        }
    }
}

/// Writes a case's files into `dir` and returns the loaded file's path.
pub fn write_case(dir: &Path, files: &[(String, Vec<u8>)]) -> std::io::Result<PathBuf> {
    std::fs::create_dir_all(dir)?;
    for (name, bytes) in files {
        std::fs::write(dir.join(name), bytes)?;
    }
    Ok(dir.join(&files[0].0))
}

pub struct Campaign {
    pub kind: Kind,
    pub cases: u64,
    /// Cases that loaded (the rest were refused or failed).
    pub accepted: u64,
    pub failures: Vec<(String, u64, String, PathBuf)>,
    pub elapsed: Duration,
}

/// What one campaign runs: cases `first..` of one kind until `count`
/// cases or `time` have passed; failing cases are kept under `keep`.
pub struct Plan<'a> {
    pub kind: Kind,
    pub seeds: &'a [Seed],
    pub base_seed: u64,
    pub first: u64,
    pub count: Option<u64>,
    pub time: Option<Duration>,
    /// Time limit of one case.
    pub timeout: Duration,
    pub work: &'a Path,
    pub keep: &'a Path,
}

/// Runs a plan; `child(kind, path)` builds the command that loads one case.
pub fn campaign(plan: &Plan, child: &dyn Fn(Kind, &Path) -> Command) -> Campaign {
    let start = Instant::now();
    let kind = plan.kind;
    let mut c = Campaign {
        kind,
        cases: 0,
        accepted: 0,
        failures: Vec::new(),
        elapsed: Duration::ZERO,
    };
    if plan.seeds.is_empty() {
        return c;
    }
    let case_dir = plan.work.join(format!("case-{}", kind.name()));
    for index in plan.first.. {
        let done = plan.count.is_some_and(|n| index >= plan.first + n);
        if done || plan.time.is_some_and(|t| start.elapsed() >= t) {
            break;
        }
        let seed = &plan.seeds[(index % plan.seeds.len() as u64) as usize];
        let files = mutate(seed, plan.base_seed, index);
        let _ = std::fs::remove_dir_all(&case_dir);
        let Ok(path) = write_case(&case_dir, &files) else {
            continue;
        };
        c.cases += 1;
        match run_child(child(kind, &path), plan.timeout) {
            Outcome::Ok(accepted) => c.accepted += u64::from(accepted),
            Outcome::Failed(why) => {
                let dest = plan.keep.join(format!("{}-{}-{index}", kind.name(), plan.base_seed));
                let _ = write_case(&dest, &files);
                c.failures.push((seed.label.clone(), index, why, dest));
            }
        }
    }
    let _ = std::fs::remove_dir_all(&case_dir);
    c.elapsed = start.elapsed();
    c
}
