//! GLSL to SPIR-V with naga, shared by build.rs and the tests that check
//! its error messages. `#include "file"` is expanded textually (naga's GLSL
//! frontend has none), with a line map so errors name the original file and
//! line.

use std::path::Path;

/// Expanded source plus, for each expanded line, its origin (file, line).
pub fn expand(
    dirs: &[&Path],
    file: &str,
    depth: usize,
    out: &mut String,
    map: &mut Vec<(String, usize)>,
) -> Result<(), String> {
    if depth > 8 {
        return Err(format!("{file}: #include nested too deeply (a cycle?)"));
    }
    // The first directory that has the file: shaders/, then generated headers.
    let path = dirs
        .iter()
        .map(|d| d.join(file))
        .find(|p| p.is_file())
        .unwrap_or_else(|| dirs[0].join(file));
    let text = std::fs::read_to_string(&path).map_err(|e| format!("{file}: cannot read: {e}"))?;
    for (k, line) in text.lines().enumerate() {
        if let Some(rest) = line.trim_start().strip_prefix("#include") {
            let name = rest.trim().trim_matches('"');
            if std::env::var_os("CARGO_MANIFEST_DIR").is_some() && std::env::var_os("OUT_DIR").is_some() {
                if let Some(p) = dirs.iter().map(|d| d.join(name)).find(|p| p.is_file()) {
                    println!("cargo:rerun-if-changed={}", p.display());
                }
            }
            expand(dirs, name, depth + 1, out, map).map_err(|e| format!("{e}\n  included from {file}:{}", k + 1))?;
        } else {
            out.push_str(line);
            out.push('\n');
            map.push((file.to_owned(), k + 1));
        }
    }
    Ok(())
}

pub fn compile(dir: &Path, file: &str, defines: &[&str]) -> Result<Vec<u32>, String> {
    compile_from(&[dir], file, defines)
}

/// `file` from the first of `dirs`; includes are looked up in each in turn.
pub fn compile_from(dirs: &[&Path], file: &str, defines: &[&str]) -> Result<Vec<u32>, String> {
    let dir = dirs[0];
    let stage = match Path::new(file).extension().and_then(|e| e.to_str()) {
        Some("vert") => naga::ShaderStage::Vertex,
        Some("frag") => naga::ShaderStage::Fragment,
        Some("comp") => naga::ShaderStage::Compute,
        other => return Err(format!("{file}: unknown shader stage extension {other:?}")),
    };
    let mut src = String::new();
    let mut map = Vec::new();
    expand(dirs, file, 0, &mut src, &mut map)?;
    let locate = |offset: usize| -> String {
        let line = src[..offset.min(src.len())].matches('\n').count();
        match map.get(line) {
            Some((f, l)) => format!("{}:{l}", dir.join(f).display()),
            None => dir.join(file).display().to_string(),
        }
    };
    let mut options = naga::front::glsl::Options::from(stage);
    for d in defines {
        options.defines.insert((*d).to_owned(), "1".to_owned());
    }
    let module = naga::front::glsl::Frontend::default()
        .parse(&options, &src)
        .map_err(|errs| {
            errs.errors
                .iter()
                .map(|e| {
                    let at = e
                        .meta
                        .to_range()
                        .map(|r| locate(r.start))
                        .unwrap_or_else(|| dir.join(file).display().to_string());
                    format!("{at}: error: {} (variant defines {defines:?})", e.kind)
                })
                .collect::<Vec<_>>()
                .join("\n")
        })?;
    let info = naga::valid::Validator::new(naga::valid::ValidationFlags::all(), naga::valid::Capabilities::all())
        .validate(&module)
        .map_err(|e| {
            let at = e
                .spans()
                .next()
                .and_then(|(s, _)| s.to_range())
                .map(|r| locate(r.start));
            format!(
                "{}: validation error: {} (variant defines {defines:?})",
                at.unwrap_or_else(|| dir.join(file).display().to_string()),
                e.emit_to_string(&src)
            )
        })?;
    // Every writer option is set here on purpose: naga's defaults flip Y
    // (ADJUST_COORDINATE_SPACE) and target SPIR-V 1.0.
    let spv_options = naga::back::spv::Options {
        lang_version: (1, 5),
        flags: naga::back::spv::WriterFlags::empty(),
        fake_missing_bindings: true,
        binding_map: Default::default(),
        capabilities: None,
        bounds_check_policies: Default::default(),
        zero_initialize_workgroup_memory: naga::back::spv::ZeroInitializeWorkgroupMemoryMode::None,
        force_loop_bounding: false,
        ray_query_initialization_tracking: false,
        trace_ray_argument_validation: false,
        use_storage_input_output_16: false,
        debug_info: None,
        task_dispatch_limits: None,
        mesh_shader_primitive_indices_clamp: false,
        emit_int_div_checks: true,
    };
    let pipeline = naga::back::spv::PipelineOptions {
        shader_stage: stage,
        entry_point: "main".into(),
    };
    naga::back::spv::write_vec(&module, &info, &spv_options, Some(&pipeline))
        .map_err(|e| format!("{}: SPIR-V output failed: {e}", dir.join(file).display()))
}

/// The initial value of the one global that shaders read their
/// specialization word from (`uint spec_features`, declared by the
/// headers of src/render/interface.rs). naga 30 cannot write spec constants, and
/// any `const` it folds away; a private global's initializer it keeps as
/// one OpConstant of this value, which `promote_spec_constant` turns into
/// `OpSpecConstant 0` with SpecId 0. The driver then folds the word and
/// drops every branch it switches off, as for a `#define`.
pub const SPEC_SENTINEL: u32 = 0x5EC0_F00D;

const OP_CONSTANT: u32 = 43;
const OP_SPEC_CONSTANT: u32 = 50;
const OP_DECORATE: u32 = 71;
const DECORATION_SPEC_ID: u32 = 1;

/// Returns whether the module had the sentinel (a shader that never reads
/// the word has none). Two constants of the sentinel's value would be
/// ambiguous, so that is an error.
pub fn promote_spec_constant(words: &mut Vec<u32>) -> Result<bool, String> {
    let mut at = 5;
    let mut found = Vec::new();
    let mut first_type = None;
    while at < words.len() {
        let (count, op) = ((words[at] >> 16) as usize, words[at] & 0xffff);
        if count == 0 || at + count > words.len() {
            return Err("malformed SPIR-V from naga".into());
        }
        if (19..=39).contains(&op) && first_type.is_none() {
            first_type = Some(at);
        }
        if op == OP_CONSTANT && count == 4 && words[at + 3] == SPEC_SENTINEL {
            found.push(at);
        }
        at += count;
    }
    match found.as_slice() {
        [] => Ok(false),
        &[c] => {
            let id = words[c + 2];
            words[c] = (4 << 16) | OP_SPEC_CONSTANT;
            words[c + 3] = 0;
            let before = first_type.ok_or("SPIR-V without types")?;
            words.splice(before..before, [(4 << 16) | OP_DECORATE, id, DECORATION_SPEC_ID, 0]);
            Ok(true)
        }
        _ => Err(format!("{} constants equal the specialization sentinel", found.len())),
    }
}
