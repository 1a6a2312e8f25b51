//! Owners for the Vulkan handles that need nothing but a destroy call.
//!
//! Where a handle has a plain create call, `create` makes it and wraps it
//! in one step: no raw handle is ever held where an error could return
//! before its owner exists.

use std::sync::Arc;

use ash::vk;

use super::error::fault;
use super::{Device, GpuError, VkResultExt};

macro_rules! owned_handle {
    ($(#[$doc:meta])* $name:ident, $vk:ty, $destroy:ident) => {
        $(#[$doc])*
        pub struct $name {
            pub raw: $vk,
            device: Arc<Device>,
        }

        impl $name {
            /// Takes ownership of a freshly created handle and names it.
            pub fn from_raw(device: &Arc<Device>, raw: $vk, name: &str) -> Self {
                device.set_name(raw, name);
                device.lifetimes.created(1);
                Self { raw, device: device.clone() }
            }
        }

        impl Drop for $name {
            fn drop(&mut self) {
                // SAFETY: the handle was created from `device`, and its users
                // finished with it (frames wait on their fence before drop).
                unsafe { self.device.raw.$destroy(self.raw, None) }
                self.device.lifetimes.destroyed(1);
            }
        }
    };
}

/// `create` for a handle whose create call takes one create info.
macro_rules! create_fn {
    ($name:ident, $info:ident, $create:ident, $call:literal) => {
        impl $name {
            /// Creates one, owned from the moment it exists.
            ///
            /// # Safety
            ///
            /// `info` must be valid for this device as
            #[doc = concat!("`", $call, "`")]
            /// requires: every handle it names alive and of this device.
            pub unsafe fn create(device: &Arc<Device>, info: &vk::$info<'_>, name: &str) -> Result<Self, GpuError> {
                fault::check($call)?;
                // SAFETY: the caller vouches for `info`; the handle is owned
                // on the next line.
                let raw = unsafe { device.raw.$create(info, None) }.call($call)?;
                Ok(Self::from_raw(device, raw, name))
            }
        }
    };
}

owned_handle!(Sampler, vk::Sampler, destroy_sampler);
owned_handle!(RenderPass, vk::RenderPass, destroy_render_pass);
owned_handle!(Framebuffer, vk::Framebuffer, destroy_framebuffer);
owned_handle!(PipelineLayout, vk::PipelineLayout, destroy_pipeline_layout);
owned_handle!(Pipeline, vk::Pipeline, destroy_pipeline);
owned_handle!(
    DescriptorSetLayout,
    vk::DescriptorSetLayout,
    destroy_descriptor_set_layout
);
owned_handle!(
    /// Sets allocated from the pool are freed with it.
    DescriptorPool,
    vk::DescriptorPool,
    destroy_descriptor_pool
);
owned_handle!(CommandPool, vk::CommandPool, destroy_command_pool);
owned_handle!(Fence, vk::Fence, destroy_fence);
owned_handle!(Semaphore, vk::Semaphore, destroy_semaphore);
owned_handle!(ImageView, vk::ImageView, destroy_image_view);
owned_handle!(QueryPool, vk::QueryPool, destroy_query_pool);
owned_handle!(ShaderModule, vk::ShaderModule, destroy_shader_module);

create_fn!(Sampler, SamplerCreateInfo, create_sampler, "vkCreateSampler");
create_fn!(
    RenderPass,
    RenderPassCreateInfo,
    create_render_pass,
    "vkCreateRenderPass"
);
create_fn!(
    Framebuffer,
    FramebufferCreateInfo,
    create_framebuffer,
    "vkCreateFramebuffer"
);
create_fn!(
    PipelineLayout,
    PipelineLayoutCreateInfo,
    create_pipeline_layout,
    "vkCreatePipelineLayout"
);
create_fn!(
    DescriptorSetLayout,
    DescriptorSetLayoutCreateInfo,
    create_descriptor_set_layout,
    "vkCreateDescriptorSetLayout"
);
create_fn!(
    DescriptorPool,
    DescriptorPoolCreateInfo,
    create_descriptor_pool,
    "vkCreateDescriptorPool"
);
create_fn!(
    CommandPool,
    CommandPoolCreateInfo,
    create_command_pool,
    "vkCreateCommandPool"
);
create_fn!(Fence, FenceCreateInfo, create_fence, "vkCreateFence");
create_fn!(Semaphore, SemaphoreCreateInfo, create_semaphore, "vkCreateSemaphore");
create_fn!(ImageView, ImageViewCreateInfo, create_image_view, "vkCreateImageView");
create_fn!(QueryPool, QueryPoolCreateInfo, create_query_pool, "vkCreateQueryPool");
create_fn!(
    ShaderModule,
    ShaderModuleCreateInfo,
    create_shader_module,
    "vkCreateShaderModule"
);
