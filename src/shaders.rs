//! SPIR-V of every shader variant, compiled by build.rs from `shaders/`.
//! A variant is a set of defines that changes the shader's interface; what
//! varies per scene is the specialization word given at pipeline creation
//! (src/render/interface.rs).

/// One program and the define sets build.rs compiled it with.
pub struct Program {
    pub name: &'static str,
    /// The feature groups build.rs combines (`"A|B"`: one or none of them).
    pub features: &'static [&'static str],
    pub variants: &'static [(&'static [&'static str], &'static [u8])],
}

mod generated {
    use super::Program;
    include!(concat!(env!("OUT_DIR"), "/shaders.rs"));
}

/// Every program, for the benches that report module counts and the test
/// that validates every module.
pub fn programs() -> &'static [Program] {
    generated::PROGRAMS
}

/// The module of `program` compiled with exactly the defines in `enabled`
/// (any order). Asking for a program or define set that build.rs does not
/// compile is a bug in the caller, not an input error.
pub fn variant(program: &str, enabled: &[&str]) -> &'static [u8] {
    let p = programs()
        .iter()
        .find(|p| p.name == program)
        .unwrap_or_else(|| panic!("no shader program {program:?}"));
    let same = |defines: &[&str]| defines.len() == enabled.len() && defines.iter().all(|d| enabled.contains(d));
    match p.variants.iter().find(|(defines, _)| same(defines)) {
        Some((_, module)) => module,
        None => panic!(
            "{program} has no variant {enabled:?}: its groups are {:?}, of which build.rs compiles {} combinations",
            p.features,
            p.variants.len()
        ),
    }
}

/// Builds a define list from (name, wanted) pairs.
pub fn features<'a>(flags: &[(&'a str, bool)]) -> Vec<&'a str> {
    flags.iter().filter(|(_, on)| *on).map(|(f, _)| *f).collect()
}

/// Modules and their bytes over every program.
pub fn totals() -> (usize, usize) {
    programs()
        .iter()
        .flat_map(|p| p.variants.iter())
        .fold((0, 0), |(n, bytes), (_, m)| (n + 1, bytes + m.len()))
}

#[cfg(test)]
mod tests {
    #[test]
    fn variants_are_distinct_per_define_set() {
        let a = super::variant("gbuffer_frag", &[]);
        let b = super::variant("gbuffer_frag", &["COLOR"]);
        let c = super::variant("gbuffer_frag", &["NORMALS", "COLOR"]);
        let d = super::variant("gbuffer_frag", &["COLOR", "NORMALS"]);
        assert_ne!(a, b);
        assert_ne!(b, c);
        assert_eq!(c, d, "order does not matter");
    }

    #[test]
    #[should_panic(expected = "has no variant")]
    fn excluded_combinations_are_not_compiled() {
        super::variant("gbuffer_frag", &["PACKED_INTENSITY", "COLOR"]);
    }

    #[test]
    fn every_variant_is_spirv_and_the_budget_holds() {
        for p in super::programs() {
            for (defines, m) in p.variants {
                assert_eq!(&m[..4], &[0x03, 0x02, 0x23, 0x07], "{} {defines:?}", p.name);
            }
        }
        // The limits of the shader build; `projtex bench shaders` prints
        // the counts.
        let (modules, bytes) = super::totals();
        assert!(modules <= crate::bench::shaders::MAX_MODULES, "{modules} modules");
        assert!(
            bytes <= crate::bench::shaders::MAX_SPIRV_BYTES,
            "{bytes} bytes of SPIR-V"
        );
    }

    /// naga's own validator lets some invalid SPIR-V through; spirv-val
    /// (Debian's spirv-tools, installed in CI) does not. Off PATH it is
    /// skipped with a message, except in CI.
    #[test]
    fn every_module_passes_spirv_val() {
        let on_path = std::env::var_os("PATH")
            .map(|paths| std::env::split_paths(&paths).any(|p| p.join("spirv-val").is_file()))
            .unwrap_or(false);
        if !on_path {
            assert!(std::env::var_os("CI").is_none(), "CI needs spirv-val (spirv-tools)");
            eprintln!("spirv-val is not on PATH: the SPIR-V modules are not validated");
            return;
        }
        let dir = std::env::temp_dir().join(format!("projtex-spirv-val-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let mut failures = Vec::new();
        for p in super::programs() {
            for (k, (defines, module)) in p.variants.iter().enumerate() {
                let path = dir.join(format!("{}_{k}.spv", p.name));
                std::fs::write(&path, module).unwrap();
                let o = std::process::Command::new("spirv-val")
                    .args(["--target-env", "vulkan1.2"])
                    .arg(&path)
                    .output()
                    .expect("spirv-val runs");
                if !o.status.success() {
                    failures.push(format!(
                        "{} {defines:?}: {}{}",
                        p.name,
                        String::from_utf8_lossy(&o.stdout),
                        String::from_utf8_lossy(&o.stderr)
                    ));
                }
            }
        }
        std::fs::remove_dir_all(&dir).ok();
        assert!(failures.is_empty(), "spirv-val rejects:\n{}", failures.join("\n"));
    }
}
