//! GLSL to SPIR-V with naga, shared by build.rs and the tests that check
//! its error messages. `#include "file"` is expanded textually (naga's GLSL
//! frontend has none), with a line map so errors name the original file and
//! line.

use std::path::Path;

/// Expanded source plus, for each expanded line, its origin (file, line).
pub fn expand(
    dir: &Path,
    file: &str,
    depth: usize,
    out: &mut String,
    map: &mut Vec<(String, usize)>,
) -> Result<(), String> {
    if depth > 8 {
        return Err(format!("{file}: #include nested too deeply (a cycle?)"));
    }
    let text = std::fs::read_to_string(dir.join(file)).map_err(|e| format!("{file}: cannot read: {e}"))?;
    for (k, line) in text.lines().enumerate() {
        if let Some(rest) = line.trim_start().strip_prefix("#include") {
            let name = rest.trim().trim_matches('"');
            if std::env::var_os("CARGO_MANIFEST_DIR").is_some() && std::env::var_os("OUT_DIR").is_some() {
                println!("cargo:rerun-if-changed={}", dir.join(name).display());
            }
            expand(dir, name, depth + 1, out, map).map_err(|e| format!("{e}\n  included from {file}:{}", k + 1))?;
        } else {
            out.push_str(line);
            out.push('\n');
            map.push((file.to_owned(), k + 1));
        }
    }
    Ok(())
}

pub fn compile(dir: &Path, file: &str, defines: &[&str]) -> Result<Vec<u32>, String> {
    let stage = match Path::new(file).extension().and_then(|e| e.to_str()) {
        Some("vert") => naga::ShaderStage::Vertex,
        Some("frag") => naga::ShaderStage::Fragment,
        Some("comp") => naga::ShaderStage::Compute,
        other => return Err(format!("{file}: unknown shader stage extension {other:?}")),
    };
    let mut src = String::new();
    let mut map = Vec::new();
    expand(dir, file, 0, &mut src, &mut map)?;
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
