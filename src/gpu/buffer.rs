//! Buffers with their memory.

use std::sync::Arc;

use ash::vk;
use gpu_allocator::vulkan::Allocation;
use gpu_allocator::MemoryLocation;

use super::error::fault;
use super::{Device, GpuError, VkResultExt};

#[derive(Clone, Copy, Debug)]
pub struct BufferDesc {
    pub size: u64,
    pub usage: vk::BufferUsageFlags,
    pub location: MemoryLocation,
}

impl BufferDesc {
    pub fn new_gpu_only(size: u64, usage: vk::BufferUsageFlags) -> Self {
        Self {
            size,
            usage,
            location: MemoryLocation::GpuOnly,
        }
    }

    /// Host-visible, written by the CPU each frame or once for a copy.
    pub fn new_upload(size: u64, usage: vk::BufferUsageFlags) -> Self {
        Self {
            size,
            usage,
            location: MemoryLocation::CpuToGpu,
        }
    }

    /// Host-visible, read by the CPU after a copy.
    pub fn new_readback(size: u64) -> Self {
        Self {
            size,
            usage: vk::BufferUsageFlags::TRANSFER_DST,
            location: MemoryLocation::GpuToCpu,
        }
    }
}

pub struct Buffer {
    pub raw: vk::Buffer,
    pub desc: BufferDesc,
    name: String,
    allocation: Option<Allocation>,
    device: Arc<Device>,
}

impl Buffer {
    pub fn new(device: &Arc<Device>, desc: BufferDesc, name: &str) -> Result<Self, GpuError> {
        let info = vk::BufferCreateInfo::default()
            .size(desc.size.max(4))
            .usage(desc.usage)
            .sharing_mode(vk::SharingMode::EXCLUSIVE);
        fault::check("vkCreateBuffer")?;
        // SAFETY: valid create info; `buffer` owns the handle right below.
        let raw = unsafe { device.raw.create_buffer(&info, None) }.call("vkCreateBuffer")?;
        device.lifetimes.created(1);
        // From here every early return drops `buffer`, which destroys the
        // buffer and frees its memory.
        let mut buffer = Self {
            raw,
            desc,
            name: name.to_owned(),
            allocation: None,
            device: device.clone(),
        };
        device.set_name(raw, name);
        // SAFETY: `raw` is a live buffer of this device.
        let req = unsafe { device.raw.get_buffer_memory_requirements(raw) };
        let alloc = buffer
            .allocation
            .insert(device.allocate(name, req, desc.location, true)?);
        // SAFETY: only bound below, with its offset; the drop destroys the
        // buffer before it frees the allocation.
        let (memory, offset) = (unsafe { alloc.memory() }, alloc.offset());
        fault::check("vkBindBufferMemory")?;
        // SAFETY: fresh allocation that satisfies `req`; bound once.
        unsafe { device.raw.bind_buffer_memory(raw, memory, offset) }.call("vkBindBufferMemory")?;
        Ok(buffer)
    }

    /// A host-visible buffer filled with `bytes`.
    pub fn with_data(
        device: &Arc<Device>,
        bytes: &[u8],
        usage: vk::BufferUsageFlags,
        name: &str,
    ) -> Result<Self, GpuError> {
        let mut b = Self::new(device, BufferDesc::new_upload(bytes.len() as u64, usage), name)?;
        b.write(0, bytes)?;
        Ok(b)
    }

    pub fn name(&self) -> &str {
        &self.name
    }

    /// The mapped bytes of a host-visible buffer.
    pub fn mapped(&self) -> &[u8] {
        let a = self.allocation.as_ref().expect("buffers are bound at creation");
        &a.mapped_slice().expect("only host-visible buffers are mapped")[..self.desc.size as usize]
    }

    /// Copies `bytes` to `offset` of a host-visible buffer. A write that
    /// does not fit, or to a buffer the host cannot see, is an error and
    /// changes nothing.
    pub fn write(&mut self, offset: usize, bytes: &[u8]) -> Result<(), GpuError> {
        let range = write_range(self.desc.size, offset, bytes.len()).ok_or_else(|| GpuError::Overflow {
            what: "a write",
            bytes: bytes.len() as u64,
            offset: offset as u64,
            buffer: self.name.clone(),
            size: self.desc.size,
        })?;
        let mapped = self.allocation.as_mut().and_then(|a| a.mapped_slice_mut());
        let Some(m) = mapped else {
            return Err(
                GpuError::Misuse("a buffer that is not host-visible cannot be written from the CPU")
                    .for_named("buffer", &self.name),
            );
        };
        m[range].copy_from_slice(bytes);
        Ok(())
    }
}

/// The bytes a write of `len` at `offset` covers, where they lie inside a
/// buffer of `size` bytes.
fn write_range(size: u64, offset: usize, len: usize) -> Option<std::ops::Range<usize>> {
    let end = offset.checked_add(len)?;
    (end as u64 <= size).then_some(offset..end)
}

impl Drop for Buffer {
    fn drop(&mut self) {
        let (raw, allocation) = (self.raw, self.allocation.take());
        self.device.retire(Box::new(move |d: &Device| {
            // SAFETY: no submitted work uses the buffer any more (see
            // `Image`'s drop).
            unsafe { d.raw.destroy_buffer(raw, None) };
            d.lifetimes.destroyed(1);
            if let Some(a) = allocation {
                d.free(a);
            }
        }));
    }
}

#[cfg(test)]
mod tests {
    use super::write_range;

    #[test]
    fn writes_must_fit() {
        assert_eq!(write_range(16, 0, 16), Some(0..16));
        assert_eq!(write_range(16, 12, 4), Some(12..16));
        assert_eq!(write_range(16, 16, 0), Some(16..16));
        assert_eq!(write_range(16, 0, 17), None);
        assert_eq!(write_range(16, 12, 8), None);
        assert_eq!(write_range(16, 17, 0), None);
        assert_eq!(write_range(16, usize::MAX, 2), None);
    }
}
