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
    // Mixed radix over the groups, as build.rs numbers them.
    let mut index = 0usize;
    let mut weight = 1usize;
    let mut matched = 0;
    for group in features.iter() {
        let options: Vec<&str> = group.split('|').collect();
        let chosen: Vec<usize> = options
            .iter()
            .enumerate()
            .filter(|(_, o)| enabled.contains(o))
            .map(|(k, _)| k)
            .collect();
        assert!(
            chosen.len() <= 1,
            "{program}: {group} are mutually exclusive, got {enabled:?}"
        );
        if let Some(k) = chosen.first() {
            index += (k + 1) * weight;
            matched += 1;
        }
        weight *= options.len() + 1;
    }
    assert_eq!(
        matched,
        enabled.len(),
        "{program} lacks one of the features {enabled:?} (it has {features:?})"
    );
    modules[index]
}

/// Builds a feature list from (name, wanted) pairs.
pub fn features<'a>(flags: &[(&'a str, bool)]) -> Vec<&'a str> {
    flags.iter().filter(|(_, on)| *on).map(|(f, _)| *f).collect()
}

#[cfg(test)]
mod tests {
    #[test]
    fn variants_are_distinct_per_feature_set() {
        let a = super::variant("gbuffer_frag", &[]);
        let b = super::variant("gbuffer_frag", &["PHONG"]);
        let c = super::variant("gbuffer_frag", &["GOOCH", "COLOR"]);
        let d = super::variant("gbuffer_frag", &["COLOR", "GOOCH"]);
        assert_ne!(a, b);
        assert_ne!(b, c);
        assert_eq!(c, d, "order does not matter");
    }

    #[test]
    #[should_panic(expected = "mutually exclusive")]
    fn exclusive_features_cannot_combine() {
        super::variant("gbuffer_frag", &["PHONG", "CEL"]);
    }

    #[test]
    fn every_variant_is_spirv() {
        for (name, _, modules) in super::generated::PROGRAMS {
            for (mask, m) in modules.iter().enumerate() {
                assert_eq!(&m[..4], &[0x03, 0x02, 0x23, 0x07], "{name} variant {mask}");
            }
        }
    }
}
