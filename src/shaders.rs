//! SPIR-V of every shader variant, compiled by build.rs from `shaders/`.

mod generated {
    include!(concat!(env!("OUT_DIR"), "/shaders.rs"));
}

/// The module of `program` compiled with exactly the features in `enabled`
/// (any order). Asking for a program or feature that build.rs does not
/// compile is a bug in the caller, not an input error.
pub fn variant(program: &str, enabled: &[&str]) -> &'static [u8] {
    let (_, features, modules) = generated::PROGRAMS
        .iter()
        .find(|(name, _, _)| *name == program)
        .unwrap_or_else(|| panic!("no shader program {program:?}"));
    let mut mask = 0usize;
    for e in enabled {
        let bit = features
            .iter()
            .position(|f| f == e)
            .unwrap_or_else(|| panic!("{program} has no feature {e}"));
        mask |= 1 << bit;
    }
    modules[mask]
}

/// Builds a feature list from (name, wanted) pairs.
pub fn features<'a>(flags: &[(&'a str, bool)]) -> Vec<&'a str> {
    flags.iter().filter(|(_, on)| *on).map(|(f, _)| *f).collect()
}

#[cfg(test)]
mod tests {
    #[test]
    fn every_variant_is_spirv() {
        for (name, _, modules) in super::generated::PROGRAMS {
            for (mask, m) in modules.iter().enumerate() {
                assert_eq!(&m[..4], &[0x03, 0x02, 0x23, 0x07], "{name} variant {mask}");
            }
        }
    }
}
