//! Buffers with their memory.

use std::sync::Arc;

use ash::vk;
use gpu_allocator::vulkan::Allocation;
use gpu_allocator::MemoryLocation;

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
    allocation: Option<Allocation>,
    device: Arc<Device>,
}

impl Buffer {
    pub fn new(device: &Arc<Device>, desc: BufferDesc, name: &str) -> Result<Self, GpuError> {
        let info = vk::BufferCreateInfo::default()
            .size(desc.size.max(4))
            .usage(desc.usage)
            .sharing_mode(vk::SharingMode::EXCLUSIVE);
        // SAFETY: valid create info; the handle is owned right below.
        let raw = unsafe { device.raw.create_buffer(&info, None) }.call("vkCreateBuffer")?;
        let mut buffer = Self {
            raw,
            desc,
            allocation: None,
            device: device.clone(),
        };
        device.set_name(raw, name);
        // SAFETY: `raw` is a live buffer of this device.
        let req = unsafe { device.raw.get_buffer_memory_requirements(raw) };
        let alloc = device.allocate(name, req, desc.location, true)?;
        // SAFETY: fresh allocation that satisfies `req`; bound once.
        unsafe { device.raw.bind_buffer_memory(raw, alloc.memory(), alloc.offset()) }.call("vkBindBufferMemory")?;
        buffer.allocation = Some(alloc);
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
        b.write(0, bytes);
        Ok(b)
    }

    /// The mapped bytes of a host-visible buffer.
    pub fn mapped(&self) -> &[u8] {
        let a = self.allocation.as_ref().expect("buffers are bound at creation");
        &a.mapped_slice().expect("only host-visible buffers are mapped")[..self.desc.size as usize]
    }

    pub fn write(&mut self, offset: usize, bytes: &[u8]) {
        let size = self.desc.size as usize;
        let a = self.allocation.as_mut().expect("buffers are bound at creation");
        let m = a.mapped_slice_mut().expect("only host-visible buffers are written");
        m[offset..offset + bytes.len()].copy_from_slice(&bytes[..bytes.len().min(size - offset)]);
    }
}

impl Drop for Buffer {
    fn drop(&mut self) {
        // SAFETY: the GPU is done with it (frames wait on their fence).
        unsafe { self.device.raw.destroy_buffer(self.raw, None) };
        if let Some(a) = self.allocation.take() {
            self.device.free(a);
        }
    }
}
