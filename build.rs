//! Compiles every GLSL shader in `shaders/` to SPIR-V 1.5 with naga, once
//! per variant, and writes `shaders.rs` into OUT_DIR with a table of every
//! variant. Variants are sets of defines, kept for what changes a shader's
//! interface (targets and their formats, bindings, vertex inputs) or a
//! bound that must be constant (workgroup size, register windows); what
//! varies per scene or pipeline is a bit of the specialization word
//! instead (src/render/interface.rs), which the driver folds.
//!
//! The GLSL headers of src/render/interface.rs are written to OUT_DIR first
//! and found by `#include` after `shaders/`. `#include` handling and error
//! locations live in build/shader_compiler.rs. spirv-val runs over every
//! module in a unit test (src/shaders.rs), not on every build.

#[allow(dead_code)] // compile() is for the tests that include this file
#[path = "build/shader_compiler.rs"]
mod shader_compiler;

#[path = "build/draco.rs"]
mod draco;

#[allow(dead_code)]
#[path = "src/render/interface.rs"]
mod interface;

use std::collections::BTreeSet;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

const _: () = assert!(interface::SPEC_SENTINEL == shader_compiler::SPEC_SENTINEL);

/// One shader program and its variants.
struct Program {
    file: &'static str,
    name: &'static str,
    /// Every combination of these is a variant; `"A|B|C"` is a group of
    /// mutually exclusive defines: none or one of them.
    features: &'static [&'static str],
    /// (a, b): a variant with `a` must have `b` (a combination the
    /// renderer never asks for is not compiled).
    requires: &'static [(&'static str, &'static str)],
    /// (a, b): no variant has both.
    excludes: &'static [(&'static str, &'static str)],
    /// Every variant has at least one of these (none: no such rule).
    any_of: &'static [&'static str],
}

const RADII: &str = "RADIUS_3|RADIUS_6|RADIUS_9|RADIUS_12";

const PROGRAMS: &[Program] = &[
    Program {
        file: "gbuffer.vert",
        name: "gbuffer_vert",
        features: &["VERTEX_NORMALS", "INDIRECT"],
        requires: &[],
        excludes: &[],
        any_of: &[],
    },
    Program {
        file: "gbuffer.frag",
        name: "gbuffer_frag",
        features: &["NORMALS|PACKED_NORMALS|PACKED_INTENSITY", "COLOR", "INDIRECT"],
        requires: &[],
        // The packed intensity is one half: never a colour.
        excludes: &[("PACKED_INTENSITY", "COLOR")],
        any_of: &[],
    },
    Program {
        file: "enhance_blur.comp",
        name: "blur",
        features: &["FROM_DEPTH", "MSAA"],
        requires: &[("MSAA", "FROM_DEPTH")],
        excludes: &[],
        any_of: &[],
    },
    Program {
        file: "enhance.comp",
        name: "enhance",
        features: &["EDGES", "UNSHARP", "MSAA"],
        requires: &[],
        excludes: &[],
        // Without either there is no enhancement to compute.
        any_of: &["EDGES", "UNSHARP"],
    },
    Program {
        file: "display.comp",
        name: "display",
        features: &["ENHANCE", "MSAA"],
        requires: &[],
        excludes: &[],
        any_of: &[],
    },
    Program {
        file: "enhance_fused.comp",
        name: "enhance_fused",
        features: &["EDGES", "UNSHARP", "TILE_32X8"],
        requires: &[],
        excludes: &[],
        // Without either there is no enhancement to compute.
        any_of: &["EDGES", "UNSHARP"],
    },
    Program {
        file: "enhance_rows.comp",
        name: "blur_rows",
        features: &[RADII],
        requires: &[],
        excludes: &[],
        any_of: &[],
    },
    Program {
        file: "enhance_columns.comp",
        name: "enhance_columns",
        features: &["EDGES", "UNSHARP", "PACKED_INTENSITY", RADII],
        // The packed target holds the intensity only with edges; the
        // window's radius matters only to the blur.
        requires: &[
            ("PACKED_INTENSITY", "EDGES"),
            ("RADIUS_3", "UNSHARP"),
            ("RADIUS_6", "UNSHARP"),
            ("RADIUS_9", "UNSHARP"),
            ("RADIUS_12", "UNSHARP"),
        ],
        excludes: &[],
        // Without either there is no enhancement to compute.
        any_of: &["EDGES", "UNSHARP"],
    },
    Program {
        file: "omega_eval.comp",
        name: "omega_eval",
        features: &[],
        requires: &[],
        excludes: &[],
        any_of: &[],
    },
    Program {
        file: "overhead.vert",
        name: "overhead_vert",
        features: &["UBO|SSBO"],
        requires: &[],
        excludes: &[],
        any_of: &[],
    },
    Program {
        file: "overhead.frag",
        name: "overhead_frag",
        features: &["UBO|SSBO"],
        requires: &[],
        excludes: &[],
        any_of: &[],
    },
    Program {
        file: "overhead_floor.vert",
        name: "overhead_floor_vert",
        features: &[],
        requires: &[],
        excludes: &[],
        any_of: &[],
    },
    Program {
        file: "overhead_floor.frag",
        name: "overhead_floor_frag",
        features: &[],
        requires: &[],
        excludes: &[],
        any_of: &[],
    },
];

impl Program {
    /// Every allowed define set, in a fixed order.
    fn variants(&self) -> Vec<Vec<&'static str>> {
        let groups: Vec<Vec<&str>> = self.features.iter().map(|g| g.split('|').collect()).collect();
        let count: usize = groups.iter().map(|g| g.len() + 1).product();
        let mut out = Vec::new();
        for mask in 0..count {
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
            let has = |d: &str| defines.contains(&d);
            let allowed = self.requires.iter().all(|(a, b)| !has(a) || has(b))
                && self.excludes.iter().all(|(a, b)| !(has(a) && has(b)))
                && (self.any_of.is_empty() || self.any_of.iter().any(|d| has(d)));
            if allowed {
                out.push(defines);
            }
        }
        out
    }
}

fn main() {
    draco::build();
    let dir = PathBuf::from("shaders");
    let out = PathBuf::from(std::env::var("OUT_DIR").expect("cargo sets OUT_DIR"));
    println!("cargo:rerun-if-changed=shaders");
    println!("cargo:rerun-if-changed=src/render/interface.rs");
    let generated = out.join("glsl");
    std::fs::create_dir_all(&generated).expect("OUT_DIR is writable");
    for i in interface::ALL {
        write_if_changed(
            &generated.join(format!("{}_interface.glsl", i.name)),
            &interface::glsl_header(i),
        );
    }
    let mut sources = BTreeSet::new();
    for entry in std::fs::read_dir(&dir).expect("shaders/ exists") {
        let p = entry.expect("readable shaders/").path();
        println!("cargo:rerun-if-changed={}", p.display());
        sources.insert(p);
    }
    let include_dirs = [dir.as_path(), generated.as_path()];
    let mut table = String::new();
    let mut failures = Vec::new();
    for program in PROGRAMS {
        let (file, name) = (program.file, program.name);
        assert!(
            sources.contains(&dir.join(file)),
            "build.rs lists {file}, which is not in shaders/"
        );
        let mut entries = Vec::new();
        for (k, defines) in program.variants().iter().enumerate() {
            let spv = out.join(format!("{name}_{k}.spv"));
            match shader_compiler::compile_from(&include_dirs, file, defines)
                .and_then(|mut words| shader_compiler::promote_spec_constant(&mut words).map(|_| words))
            {
                Ok(words) => {
                    let bytes: Vec<u8> = words.iter().flat_map(|w| w.to_le_bytes()).collect();
                    std::fs::write(&spv, &bytes).expect("OUT_DIR is writable");
                }
                Err(e) => failures.push(format!("{file} (defines {defines:?}): {e}")),
            }
            entries.push(format!(
                "(&{defines:?}, include_bytes!(concat!(env!(\"OUT_DIR\"), \"/{name}_{k}.spv\")))"
            ));
        }
        writeln!(
            table,
            "    Program {{ name: \"{name}\", features: &{:?}, variants: &[{}] }},",
            program.features,
            entries.join(", ")
        )
        .unwrap();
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
        "// Generated by build.rs from shaders/: SPIR-V 1.5, one module per program and define set.\n\
         pub static PROGRAMS: &[Program] = &[\n{table}];\n"
    );
    write_if_changed(&out.join("shaders.rs"), &rust);
}

/// Leaves an unchanged file alone, so that its timestamp does not trigger
/// rebuilds.
fn write_if_changed(path: &Path, text: &str) {
    if std::fs::read_to_string(path).ok().as_deref() != Some(text) {
        std::fs::write(path, text).expect("OUT_DIR is writable");
    }
}
