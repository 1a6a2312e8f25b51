//! The address space this process may still use under `ulimit -v`
//! (`RLIMIT_AS`). An allocation past it makes Rust abort, so work whose
//! memory is known before it starts (a model's geometry, a CPU device's
//! frame) is held to it first and refused with a message instead.

/// The address space this process may still map; `None` without a limit.
pub fn address_space_left() -> Option<u64> {
    let limit = rustix::process::getrlimit(rustix::process::Resource::As).current?;
    // The first field of statm is the mapped size in pages.
    let statm = std::fs::read_to_string("/proc/self/statm").ok()?;
    let pages: u64 = statm.split_whitespace().next()?.parse().ok()?;
    let page = rustix::param::page_size() as u64;
    Some(limit.saturating_sub(pages.saturating_mul(page)))
}

/// Kept free beyond what a check asks for: what follows the checked work
/// (a model's bounding volumes, its listing, the allocator's slack) is not
/// estimated one by one. Measured: the shared models load under limits
/// this much above their estimate, and abort below (docs/reliability.md).
pub const HEADROOM: u64 = 48 << 20;

/// Refuses `bytes` of memory for `what` when they and [`HEADROOM`] are
/// more than the address space left.
pub fn check(what: &str, bytes: u64) -> Result<(), String> {
    match address_space_left() {
        Some(left) if bytes.saturating_add(HEADROOM) > left => Err(format!(
            "{what} needs about {} of memory, but {} of address space is left (ulimit -v)",
            shown(bytes),
            shown(left)
        )),
        _ => Ok(()),
    }
}

/// Bytes as a person reads them: `12.6 MB`, `2.1 GB`.
pub fn shown(bytes: u64) -> String {
    let b = bytes as f64;
    if b >= 1e9 {
        format!("{:.1} GB", b / 1e9)
    } else if b >= 1e6 {
        format!("{:.1} MB", b / 1e6)
    } else {
        format!("{:.1} kB", b / 1e3)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_address_space_left_is_below_the_limit() {
        match rustix::process::getrlimit(rustix::process::Resource::As).current {
            None => {
                assert_eq!(address_space_left(), None);
                assert!(check("anything", u64::MAX).is_ok());
            }
            Some(l) => assert!(address_space_left().is_some_and(|left| left < l)),
        }
        assert_eq!(shown(12_600_000), "12.6 MB");
        assert_eq!(shown(2_100_000_000), "2.1 GB");
    }
}
