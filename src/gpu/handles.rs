//! Owners for the Vulkan handles that need nothing but a destroy call.

use std::sync::Arc;

use ash::vk;

use super::Device;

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
