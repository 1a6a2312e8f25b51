//! Picking a physical device and opening the logical device, its queue and
//! its memory allocator.

use std::ffi::CString;
use std::mem::ManuallyDrop;
use std::sync::{Arc, Mutex};

use ash::vk;
use gpu_allocator::vulkan::{Allocation, AllocationCreateDesc, AllocationScheme, Allocator, AllocatorCreateDesc};
use gpu_allocator::MemoryLocation;

use super::surface::Surface;
use super::{GpuError, Instance, VkResultExt};

pub struct Device {
    pub raw: ash::Device,
    pub instance: Arc<Instance>,
    pub physical: vk::PhysicalDevice,
    pub properties: vk::PhysicalDeviceProperties,
    pub name: String,
    pub driver: String,
    pub queue: vk::Queue,
    pub queue_family: u32,
    /// Nanoseconds per timestamp tick; `None` when the queue has no timestamps.
    pub timestamp_period_ns: Option<f64>,
    /// The optional features that were enabled: only the two that indirect
    /// multi-draws need (`multi_draw_indirect`, `draw_indirect_first_instance`),
    /// where the device has them.
    pub features: vk::PhysicalDeviceFeatures,
    /// Whether `shaderDrawParameters` (gl_BaseInstance, gl_DrawID) is on,
    /// which the renderer's indirect draws read.
    pub shader_draw_parameters: bool,
    allocator: ManuallyDrop<Mutex<Allocator>>,
    debug: Option<ash::ext::debug_utils::Device>,
    pub(super) lifetimes: super::lifetime::Lifetimes,
}

/// Preference when no device is named: real GPUs first, lavapipe last.
fn type_rank(t: vk::PhysicalDeviceType) -> u32 {
    match t {
        vk::PhysicalDeviceType::DISCRETE_GPU => 0,
        vk::PhysicalDeviceType::INTEGRATED_GPU => 1,
        vk::PhysicalDeviceType::VIRTUAL_GPU => 2,
        vk::PhysicalDeviceType::CPU => 3,
        _ => 4,
    }
}

impl Device {
    /// Opens a device: the one whose name contains `want` (case-insensitive)
    /// if given, else the most capable one that has a graphics+compute queue.
    pub fn new(instance: Arc<Instance>, want: Option<&str>) -> Result<Arc<Self>, GpuError> {
        Self::open(instance, want, None)
    }

    /// Like [`Device::new`], for a device that presents to `surface`: its
    /// queue family must be able to, and VK_KHR_swapchain is enabled.
    pub fn presenting(instance: Arc<Instance>, want: Option<&str>, surface: &Surface) -> Result<Arc<Self>, GpuError> {
        Self::open(instance, want, Some(surface))
    }

    fn open(instance: Arc<Instance>, want: Option<&str>, surface: Option<&Surface>) -> Result<Arc<Self>, GpuError> {
        // SAFETY: queries on a live instance.
        let physicals = unsafe { instance.raw.enumerate_physical_devices() }.call("vkEnumeratePhysicalDevices")?;
        let mut candidates = Vec::new();
        for pd in physicals {
            // SAFETY: `pd` comes from this instance.
            let props = unsafe { instance.raw.get_physical_device_properties(pd) };
            let name = props
                .device_name_as_c_str()
                .map(|c| c.to_string_lossy().into_owned())
                .unwrap_or_default();
            // SAFETY: as above.
            let families = unsafe { instance.raw.get_physical_device_queue_family_properties(pd) };
            let family = families.iter().position(|f| {
                f.queue_flags
                    .contains(vk::QueueFlags::GRAPHICS | vk::QueueFlags::COMPUTE)
            });
            let presents = match (surface, family) {
                (Some(sf), Some(k)) => sf.can_present(pd, k as u32) && has_swapchain_extension(&instance, pd),
                _ => true,
            };
            if let (Some(family), true) = (family, presents) {
                candidates.push((pd, props, name, family as u32, families[family].timestamp_valid_bits));
            }
        }
        let names: Vec<String> = candidates.iter().map(|c| c.2.clone()).collect();
        let chosen = match want {
            Some(w) => {
                let w = w.to_lowercase();
                candidates
                    .into_iter()
                    .find(|c| c.2.to_lowercase().contains(&w))
                    .ok_or_else(|| {
                        GpuError::NoDevice(format!("no device matches --device {w:?}; available: {names:?}"))
                    })?
            }
            None => candidates
                .into_iter()
                .min_by_key(|c| type_rank(c.1.device_type))
                .ok_or_else(|| {
                    GpuError::NoDevice(if surface.is_some() {
                        "no device with a graphics and compute queue that can present to the window".into()
                    } else {
                        "no device with a graphics and compute queue".into()
                    })
                })?,
        };
        let (physical, properties, name, queue_family, ts_bits) = chosen;
        if properties.api_version < vk::API_VERSION_1_2 {
            return Err(GpuError::MissingFeature {
                on: name,
                feature: format!(
                    "Vulkan 1.2, which projtex needs (it supports {}.{})",
                    vk::api_version_major(properties.api_version),
                    vk::api_version_minor(properties.api_version)
                ),
            });
        }
        let priorities = [1.0f32];
        let queue_info = [vk::DeviceQueueCreateInfo::default()
            .queue_family_index(queue_family)
            .queue_priorities(&priorities)];
        // SAFETY: `physical` comes from this instance.
        let supported = unsafe { instance.raw.get_physical_device_features(physical) };
        // Enabling a feature changes nothing for code that does not use it.
        let features = vk::PhysicalDeviceFeatures {
            multi_draw_indirect: supported.multi_draw_indirect,
            draw_indirect_first_instance: supported.draw_indirect_first_instance,
            ..Default::default()
        };
        let extensions = match surface {
            Some(_) => vec![ash::khr::swapchain::NAME.as_ptr()],
            None => Vec::new(),
        };
        let mut v11_supported = vk::PhysicalDeviceVulkan11Features::default();
        let mut f2 = vk::PhysicalDeviceFeatures2::default().push_next(&mut v11_supported);
        // SAFETY: core 1.1 query on a 1.2 device.
        unsafe { instance.raw.get_physical_device_features2(physical, &mut f2) };
        let shader_draw_parameters = v11_supported.shader_draw_parameters == vk::TRUE;
        let mut v11 = vk::PhysicalDeviceVulkan11Features::default().shader_draw_parameters(shader_draw_parameters);
        let info = vk::DeviceCreateInfo::default()
            .queue_create_infos(&queue_info)
            .enabled_extension_names(&extensions)
            .enabled_features(&features)
            .push_next(&mut v11);
        // SAFETY: `info` points at locals alive for the call.
        let raw = unsafe { instance.raw.create_device(physical, &info, None) }.call("vkCreateDevice")?;
        // SAFETY: the family was requested with one queue above.
        let queue = unsafe { raw.get_device_queue(queue_family, 0) };
        let mut driver_props = vk::PhysicalDeviceDriverProperties::default();
        let mut props2 = vk::PhysicalDeviceProperties2::default().push_next(&mut driver_props);
        // SAFETY: core 1.1 query on a 1.2 device.
        unsafe { instance.raw.get_physical_device_properties2(physical, &mut props2) };
        let driver = format!(
            "{} {}",
            driver_props
                .driver_name_as_c_str()
                .map(|c| c.to_string_lossy().into_owned())
                .unwrap_or_default(),
            driver_props
                .driver_info_as_c_str()
                .map(|c| c.to_string_lossy().into_owned())
                .unwrap_or_default()
        );
        let allocator = Allocator::new(&AllocatorCreateDesc {
            instance: instance.raw.clone(),
            device: raw.clone(),
            physical_device: physical,
            debug_settings: Default::default(),
            buffer_device_address: false,
            allocation_sizes: Default::default(),
        });
        let allocator = match allocator {
            Ok(a) => a,
            Err(e) => {
                // SAFETY: nothing was created from the device yet.
                unsafe { raw.destroy_device(None) };
                return Err(GpuError::Alloc {
                    what: "the allocator".into(),
                    message: e.to_string(),
                });
            }
        };
        let debug = instance
            .debug_utils
            .then(|| ash::ext::debug_utils::Device::new(&instance.raw, &raw));
        let timestamp_period_ns = (ts_bits > 0).then_some(properties.limits.timestamp_period as f64);
        let device = Arc::new(Self {
            raw,
            instance,
            physical,
            properties,
            name,
            driver: driver.trim().to_owned(),
            queue,
            queue_family,
            timestamp_period_ns,
            features,
            shader_draw_parameters,
            allocator: ManuallyDrop::new(Mutex::new(allocator)),
            debug,
            lifetimes: Default::default(),
        });
        device.set_name(device.queue, "main queue");
        Ok(device)
    }

    /// Names an object for captures and validation messages (no-op without
    /// VK_EXT_debug_utils).
    pub fn set_name<H: vk::Handle>(&self, handle: H, name: &str) {
        if let Some(d) = &self.debug {
            let Ok(name) = CString::new(name) else { return };
            let info = vk::DebugUtilsObjectNameInfoEXT::default()
                .object_handle(handle)
                .object_name(&name);
            // SAFETY: `handle` belongs to this device; a failed name is harmless.
            let _ = unsafe { d.set_debug_utils_object_name(&info) };
        }
    }

    /// Opens a labelled region in a command buffer (one per pass).
    pub fn begin_label(&self, cmd: vk::CommandBuffer, name: &str) {
        if let Some(d) = &self.debug {
            let Ok(name) = CString::new(name) else { return };
            let label = vk::DebugUtilsLabelEXT::default().label_name(&name);
            // SAFETY: `cmd` is recording.
            unsafe { d.cmd_begin_debug_utils_label(cmd, &label) };
        }
    }

    pub fn end_label(&self, cmd: vk::CommandBuffer) {
        if let Some(d) = &self.debug {
            // SAFETY: paired with `begin_label` on the same recording `cmd`.
            unsafe { d.cmd_end_debug_utils_label(cmd) };
        }
    }

    pub fn allocate(
        &self,
        name: &str,
        requirements: vk::MemoryRequirements,
        location: MemoryLocation,
        linear: bool,
    ) -> Result<Allocation, GpuError> {
        let mut a = self.allocator.lock().map_err(|_| GpuError::Alloc {
            what: name.into(),
            message: "allocator lock poisoned".into(),
        })?;
        a.allocate(&AllocationCreateDesc {
            name,
            requirements,
            location,
            linear,
            allocation_scheme: AllocationScheme::GpuAllocatorManaged,
        })
        .map_err(|e| GpuError::Alloc {
            what: name.into(),
            message: e.to_string(),
        })
    }

    pub(super) fn allocator_report(&self) -> (usize, u64) {
        self.allocator.lock().map_or((0, 0), |a| {
            let r = a.generate_report();
            (r.allocations.len(), r.total_allocated_bytes)
        })
    }

    pub fn free(&self, allocation: Allocation) {
        if let Ok(mut a) = self.allocator.lock() {
            if let Err(e) = a.free(allocation) {
                log::error!("freeing GPU memory failed: {e}");
            }
        }
    }

    pub fn wait_idle(&self) -> Result<(), GpuError> {
        // SAFETY: the device is alive.
        unsafe { self.raw.device_wait_idle() }.call("vkDeviceWaitIdle")
    }

    /// One indirect call can issue many draws, each with its own firstInstance.
    pub fn multi_draw_indirect(&self) -> bool {
        self.features.multi_draw_indirect == vk::TRUE && self.features.draw_indirect_first_instance == vk::TRUE
    }

    /// What the renderer's indirect draws need: many draws per call, each
    /// with its own firstInstance, read as gl_BaseInstance.
    pub fn indirect_draws(&self) -> bool {
        self.multi_draw_indirect() && self.shader_draw_parameters
    }

    pub fn is_lavapipe(&self) -> bool {
        self.name.contains("llvmpipe")
    }

    /// The size of the largest device-local memory heap: what one frame's
    /// images must fit in.
    pub fn largest_heap_bytes(&self) -> u64 {
        // SAFETY: a plain query on a live physical device.
        let m = unsafe { self.instance.raw.get_physical_device_memory_properties(self.physical) };
        m.memory_heaps[..m.memory_heap_count as usize]
            .iter()
            .filter(|h| h.flags.contains(vk::MemoryHeapFlags::DEVICE_LOCAL))
            .map(|h| h.size)
            .max()
            .unwrap_or(0)
    }
}

fn has_swapchain_extension(instance: &Instance, pd: vk::PhysicalDevice) -> bool {
    // SAFETY: `pd` comes from this instance.
    let exts = unsafe { instance.raw.enumerate_device_extension_properties(pd) }.unwrap_or_default();
    exts.iter()
        .any(|e| e.extension_name_as_c_str() == Ok(ash::khr::swapchain::NAME))
}

impl Drop for Device {
    fn drop(&mut self) {
        // SAFETY: every object created from this device holds an Arc to it,
        // so all of them are gone; the allocator frees its blocks before the
        // device goes.
        unsafe {
            let _ = self.raw.device_wait_idle();
            self.destroy_retired(u64::MAX);
            ManuallyDrop::drop(&mut self.allocator);
            self.raw.destroy_device(None);
        }
    }
}
