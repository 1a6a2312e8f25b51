//! A window's Vulkan surface (VK_KHR_surface), and what it supports.

use std::sync::Arc;

use ash::vk;
use raw_window_handle::{RawDisplayHandle, RawWindowHandle};

use super::{GpuError, Instance, VkResultExt};

pub struct Surface {
    pub raw: vk::SurfaceKHR,
    pub loader: ash::khr::surface::Instance,
    /// Kept so the instance outlives the surface.
    instance: Arc<Instance>,
}

/// What the surface offers a swapchain on one device.
#[derive(Clone, Debug)]
pub struct SurfaceSupport {
    pub capabilities: vk::SurfaceCapabilitiesKHR,
    pub formats: Vec<vk::SurfaceFormatKHR>,
    pub present_modes: Vec<vk::PresentModeKHR>,
}

impl Surface {
    /// A surface for a window. `instance` must have been made with
    /// [`Instance::with_surfaces`] for the same display.
    ///
    /// # Safety
    /// The window and display behind the handles must stay alive until the
    /// surface is dropped.
    pub unsafe fn new(
        instance: &Arc<Instance>,
        display: RawDisplayHandle,
        window: RawWindowHandle,
    ) -> Result<Arc<Self>, GpuError> {
        if !instance.surfaces {
            return Err(GpuError::Misuse("the instance was made without surface extensions"));
        }
        // SAFETY: the caller keeps the window alive; the instance has the
        // extensions the handles need (checked above).
        let raw = unsafe { ash_window::create_surface(&instance.entry, &instance.raw, display, window, None) }
            .call("vkCreate*SurfaceKHR")?;
        Ok(Arc::new(Self {
            raw,
            loader: ash::khr::surface::Instance::new(&instance.entry, &instance.raw),
            instance: instance.clone(),
        }))
    }

    /// Whether queue family `family` of `pd` can present to this surface.
    pub fn can_present(&self, pd: vk::PhysicalDevice, family: u32) -> bool {
        // SAFETY: `pd` comes from the surface's instance.
        unsafe { self.loader.get_physical_device_surface_support(pd, family, self.raw) }.unwrap_or(false)
    }

    pub fn support(&self, pd: vk::PhysicalDevice) -> Result<SurfaceSupport, GpuError> {
        // SAFETY: plain queries; `pd` comes from the surface's instance.
        unsafe {
            Ok(SurfaceSupport {
                capabilities: self
                    .loader
                    .get_physical_device_surface_capabilities(pd, self.raw)
                    .call("vkGetPhysicalDeviceSurfaceCapabilitiesKHR")?,
                formats: self
                    .loader
                    .get_physical_device_surface_formats(pd, self.raw)
                    .call("vkGetPhysicalDeviceSurfaceFormatsKHR")?,
                present_modes: self
                    .loader
                    .get_physical_device_surface_present_modes(pd, self.raw)
                    .call("vkGetPhysicalDeviceSurfacePresentModesKHR")?,
            })
        }
    }

    pub fn instance(&self) -> &Arc<Instance> {
        &self.instance
    }
}

impl Drop for Surface {
    fn drop(&mut self) {
        // SAFETY: every swapchain made from the surface holds an Arc to it,
        // so all are gone; the instance is alive (we hold it).
        unsafe { self.loader.destroy_surface(self.raw, None) }
    }
}
