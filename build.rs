//! Compiles every GLSL shader in `shaders/` to SPIR-V 1.5 with naga, once
//! per variant (variants are sets of defines), and writes `shaders.rs` into
//! OUT_DIR with a table of every variant.
//!
//! `#include` handling and error locations live in build/shader_compiler.rs.
//! When `spirv-val` is on PATH every module must pass it: naga's own
//! validator lets some invalid SPIR-V through.

#[path = "build/shader_compiler.rs"]
mod shader_compiler;

#[path = "build/draco.rs"]
mod draco;

use std::collections::BTreeSet;
use std::fmt::Write as _;
use std::path::PathBuf;
use std::process::Command;

/// (source file, program name, optional features). Every combination of a
/// program's features is compiled as one variant, so a feature that a scene
/// does not use is compiled out by `#ifdef`; the renderer asks for exactly
/// the features its settings need. `"A|B|C"` is a group of mutually
/// exclusive features: none or one of them.
const PROGRAMS: &[(&str, &str, &[&str])] = &[
    ("gbuffer.vert", "gbuffer_vert", &["VERTEX_NORMALS", "INDIRECT"]),
    (
        "gbuffer.frag",
        "gbuffer_frag",
        &[
            "TRANSFER",
            "NORMALS|PACKED_NORMALS|PACKED_INTENSITY",
            "PAPER_LISTING",
            "ANALYTIC_CURVE",
            "PHONG|CEL|GOOCH",
            "COLOR",
            "INDIRECT",
            "TEXTURE",
            "CONTOURS",
        ],
    ),
    ("enhance_blur.comp", "blur", &["FROM_DEPTH", "MSAA"]),
    ("enhance.comp", "enhance", &["EDGES", "UNSHARP", "MSAA"]),
    ("display.comp", "display", &["ENHANCE", "HIGHLIGHT", "MSAA", "COLOR"]),
    (
        "enhance_fused.comp",
        "enhance_fused",
        &[
            "EDGES",
            "UNSHARP",
            "HIGHLIGHT",
            "COLOR",
            "FACTOR",
            "TILE_32X8|TILE_8X8|TILE_64X4",
        ],
    ),
    (
        "enhance_rows.comp",
        "blur_rows",
        &["RADIUS_3|RADIUS_6|RADIUS_9|RADIUS_12"],
    ),
    (
        "enhance_columns.comp",
        "enhance_columns",
        &[
            "EDGES",
            "UNSHARP",
            "HIGHLIGHT",
            "COLOR",
            "FACTOR",
            "PACKED_INTENSITY",
            "RADIUS_3|RADIUS_6|RADIUS_9|RADIUS_12",
        ],
    ),
    ("omega_eval.comp", "omega_eval", &["PAPER_LISTING"]),
    ("overhead.vert", "overhead_vert", &["UBO", "SSBO"]),
    ("overhead.frag", "overhead_frag", &["UBO", "SSBO"]),
    ("overhead_floor.vert", "overhead_floor_vert", &[]),
    ("overhead_floor.frag", "overhead_floor_frag", &[]),
];

fn main() {
    draco::build();
    let dir = PathBuf::from("shaders");
    let out = PathBuf::from(std::env::var("OUT_DIR").expect("cargo sets OUT_DIR"));
    println!("cargo:rerun-if-changed=shaders");
    println!("cargo:rerun-if-env-changed=PATH");
    let mut sources = BTreeSet::new();
    for entry in std::fs::read_dir(&dir).expect("shaders/ exists") {
        let p = entry.expect("readable shaders/").path();
        println!("cargo:rerun-if-changed={}", p.display());
        sources.insert(p);
    }
    let spirv_val = which("spirv-val");
    let mut table = String::new();
    let mut failures = Vec::new();
    for &(file, program, features) in PROGRAMS {
        assert!(
            sources.contains(&dir.join(file)),
            "build.rs lists {file}, which is not in shaders/"
        );
        let mut blobs = Vec::new();
        let groups: Vec<Vec<&str>> = features.iter().map(|g| g.split('|').collect()).collect();
        let variants: usize = groups.iter().map(|g| g.len() + 1).product();
        for mask in 0..variants {
            // Mixed radix: digit 0 of a group is "none", digit k its k-th option.
            let mut rest = mask;
            let mut defines = Vec::new();
            for g in &groups {
                let digit = rest % (g.len() + 1);
                rest /= g.len() + 1;
                if digit > 0 {
                    defines.push(g[digit - 1]);
                }
            }
            let spv = out.join(format!("{program}_{mask}.spv"));
            match shader_compiler::compile(&dir, file, &defines) {
                Ok(words) => {
                    let bytes: Vec<u8> = words.iter().flat_map(|w| w.to_le_bytes()).collect();
                    std::fs::write(&spv, &bytes).expect("OUT_DIR is writable");
                    if let Some(val) = &spirv_val {
                        let o = Command::new(val)
                            .args(["--target-env", "vulkan1.2"])
                            .arg(&spv)
                            .output()
                            .expect("spirv-val runs");
                        if !o.status.success() {
                            failures.push(format!(
                                "{file} (defines {defines:?}): spirv-val rejects the module:\n{}{}",
                                String::from_utf8_lossy(&o.stdout),
                                String::from_utf8_lossy(&o.stderr)
                            ));
                        }
                    }
                }
                Err(e) => failures.push(e),
            }
            blobs.push(format!(
                "include_bytes!(concat!(env!(\"OUT_DIR\"), \"/{program}_{mask}.spv\"))"
            ));
        }
        writeln!(table, "    (\"{program}\", &{features:?}, &[{}]),", blobs.join(", ")).unwrap();
    }
    if !failures.is_empty() {
        for f in &failures {
            eprintln!("{f}\n");
        }
        panic!(
            "{} shader variant(s) failed to compile; see the messages above",
            failures.len()
        );
    }
    let rust = format!(
        "// Generated by build.rs from shaders/: SPIR-V 1.5, one module per program and feature set.\n\
         /// (program, feature groups, modules indexed by the mixed-radix number of enabled features).\n\
         pub type Program = (&'static str, &'static [&'static str], &'static [&'static [u8]]);\n\
         pub static PROGRAMS: &[Program] = &[\n{table}];\n"
    );
    std::fs::write(out.join("shaders.rs"), rust).expect("OUT_DIR is writable");
}

fn which(tool: &str) -> Option<PathBuf> {
    std::env::var_os("PATH").and_then(|paths| {
        std::env::split_paths(&paths)
            .map(|p| p.join(tool))
            .find(|p| p.is_file())
    })
}
