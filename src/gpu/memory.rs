//! How much GPU memory is free, asked before anything large is allocated,
//! so that a frame, a resize or an export that does not fit is refused
//! with the size it needs instead of failing somewhere in the driver.
//!
//! Where the device has VK_EXT_memory_budget, the free memory of its
//! largest device-local heap is the driver's budget less its usage (which
//! counts other processes). Without it, it is the heap's size less what
//! this device has allocated. On a CPU device (lavapipe) device memory is
//! this process's memory, so the address space left under `ulimit -v`
//! bounds it too, less a reserve for the driver's own allocations (its
//! shader compiler and threads), which fail far less gracefully.
//! `PROJTEX_MEMORY_LIMIT` (bytes, or with a K, M or G suffix) caps what
//! projtex plans with, to leave room for other programs or to try the
//! refusals.

use ash::vk;

use super::{Device, GpuError};

/// Address space kept for the driver on a CPU device: llvmpipe compiles
/// shaders and starts threads while a frame is set up.
pub const ADDRESS_SPACE_RESERVE: u64 = 16 << 20;

/// Allocations below this size are not checked one by one: they are what
/// the driver's own bookkeeping costs, and the frame's estimate covers
/// them.
pub const CHECK_FROM_BYTES: u64 = 1 << 20;

/// Where the free memory figure comes from, for messages.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BudgetSource {
    /// VK_EXT_memory_budget: the driver's budget less its usage.
    MemoryBudget,
    /// The heap's size less what this device allocated.
    HeapSize,
    /// The address space left under `ulimit -v` (a CPU device).
    AddressSpace,
    /// `PROJTEX_MEMORY_LIMIT`.
    Limit,
}

impl BudgetSource {
    pub fn describe(self) -> &'static str {
        match self {
            BudgetSource::MemoryBudget => "its memory budget (VK_EXT_memory_budget)",
            BudgetSource::HeapSize => "its largest heap less what projtex allocated",
            BudgetSource::AddressSpace => "the address space left under ulimit -v",
            BudgetSource::Limit => "PROJTEX_MEMORY_LIMIT",
        }
    }
}

/// The device's free memory at one moment.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Budget {
    pub free: u64,
    pub source: BudgetSource,
}

impl Device {
    /// Free memory now (see the module's comment).
    pub fn memory_budget(&self) -> Budget {
        let used = self.lifetimes.allocated_bytes();
        let mut b = self.heap_budget(used);
        if self.properties.device_type == vk::PhysicalDeviceType::CPU {
            if let Some(left) = address_space_left() {
                let left = left.saturating_sub(ADDRESS_SPACE_RESERVE);
                if left < b.free {
                    b.free = left;
                    b.source = BudgetSource::AddressSpace;
                }
            }
        }
        if let Some(limit) = limit_from_env() {
            let left = limit.saturating_sub(used);
            if left < b.free {
                b.free = left;
                b.source = BudgetSource::Limit;
            }
        }
        b
    }

    fn heap_budget(&self, used: u64) -> Budget {
        let mut budget = vk::PhysicalDeviceMemoryBudgetPropertiesEXT::default();
        let mut props = vk::PhysicalDeviceMemoryProperties2::default();
        if self.memory_budget_ext {
            props = props.push_next(&mut budget);
        }
        // SAFETY: a query on a live physical device; the chained struct
        // (when chained) belongs to an extension enabled on this device,
        // and both outlive the call.
        unsafe {
            self.instance
                .raw
                .get_physical_device_memory_properties2(self.physical, &mut props)
        };
        let m = props.memory_properties;
        let heaps = m.memory_heaps.get(..m.memory_heap_count as usize).unwrap_or_default();
        let Some((k, heap)) = heaps
            .iter()
            .enumerate()
            .filter(|(_, h)| h.flags.contains(vk::MemoryHeapFlags::DEVICE_LOCAL))
            .max_by_key(|(_, h)| h.size)
        else {
            return Budget {
                free: 0,
                source: BudgetSource::HeapSize,
            };
        };
        if self.memory_budget_ext {
            let (b, u) = (budget.heap_budget[k], budget.heap_usage[k]);
            log::debug!(
                "memory budget of heap {k}: {b} bytes, {u} used, {} in the heap",
                heap.size
            );
            if b > 0 {
                return Budget {
                    free: b.saturating_sub(u),
                    source: BudgetSource::MemoryBudget,
                };
            }
        }
        Budget {
            free: heap.size.saturating_sub(used),
            source: BudgetSource::HeapSize,
        }
    }

    /// Refuses `bytes` for `what` when they are more than is free.
    pub fn check_fits(&self, what: &str, bytes: u64) -> Result<(), GpuError> {
        let b = self.memory_budget();
        if bytes <= b.free {
            return Ok(());
        }
        Err(GpuError::OverBudget {
            what: what.to_owned(),
            needed: bytes,
            free: b.free,
            device: self.name.clone(),
            basis: b.source.describe(),
        })
    }
}

pub use crate::host_memory::{address_space_left, shown};

/// `PROJTEX_MEMORY_LIMIT`: bytes, or a number with a K, M or G suffix
/// (powers of 1024).
fn limit_from_env() -> Option<u64> {
    parse_size(&std::env::var("PROJTEX_MEMORY_LIMIT").ok()?)
}

pub fn parse_size(s: &str) -> Option<u64> {
    let s = s.trim();
    let (digits, shift) = match s.char_indices().last()? {
        (i, 'k' | 'K') => (&s[..i], 10),
        (i, 'm' | 'M') => (&s[..i], 20),
        (i, 'g' | 'G') => (&s[..i], 30),
        _ => (s, 0),
    };
    digits.trim().parse::<u64>().ok()?.checked_mul(1 << shift)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_parse_with_suffixes() {
        assert_eq!(parse_size("1024"), Some(1024));
        assert_eq!(parse_size("64M"), Some(64 << 20));
        assert_eq!(parse_size("2g"), Some(2 << 30));
        assert_eq!(parse_size(" 3 K "), Some(3 << 10));
        assert_eq!(parse_size("x"), None);
        assert_eq!(parse_size(""), None);
        assert_eq!(parse_size("99999999999999999999G"), None);
    }
}
