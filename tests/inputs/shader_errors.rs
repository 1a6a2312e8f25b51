//! The shader build names the file and line of an error, also inside an
//! included file, and expands includes.

#[path = "../../build/shader_compiler.rs"]
#[allow(dead_code)]
mod shader_compiler;

use std::path::PathBuf;

fn temp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("projtex-shaders-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn error_names_file_and_line() {
    let d = temp_dir("direct");
    std::fs::write(
        d.join("bad.frag"),
        "#version 450\nlayout(location = 0) out vec4 c;\nvoid main() {\n    c = vec4(undefined_thing);\n}\n",
    )
    .unwrap();
    let e = shader_compiler::compile(&d, "bad.frag", &[]).unwrap_err();
    assert!(e.contains("bad.frag:4"), "{e}");
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn error_inside_include_names_the_included_file() {
    let d = temp_dir("include");
    std::fs::write(d.join("lib.glsl"), "float f(float x) {\n    return x +;\n}\n").unwrap();
    std::fs::write(
        d.join("main.frag"),
        "#version 450\n#include \"lib.glsl\"\nlayout(location = 0) out vec4 c;\nvoid main() { c = vec4(f(1.0)); }\n",
    )
    .unwrap();
    let e = shader_compiler::compile(&d, "main.frag", &[]).unwrap_err();
    assert!(e.contains("lib.glsl:2"), "{e}");
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn defines_select_variants() {
    let d = temp_dir("defines");
    std::fs::write(
        d.join("v.frag"),
        "#version 450\nlayout(location = 0) out vec4 c;\nvoid main() {\n#ifdef FEATURE\n    c = vec4(1.0);\n#else\n    c = vec4(broken);\n#endif\n}\n",
    )
    .unwrap();
    assert!(shader_compiler::compile(&d, "v.frag", &[]).is_err());
    let words = shader_compiler::compile(&d, "v.frag", &["FEATURE"]).unwrap();
    assert_eq!(words[0], 0x0723_0203, "SPIR-V magic");
    assert_eq!(words[1], 0x0001_0500, "SPIR-V 1.5");
    std::fs::remove_dir_all(&d).ok();
}
