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
    /// The queue's valid timestamp bits (0 without timestamps).
    pub timestamp_bits: u32,
    /// Which of the profiling features asked for at creation are on.
    pub profiling: Profiling,
    /// VK_EXT_calibrated_timestamps, enabled only for traces and only where
    /// the device relates its clock to CLOCK_MONOTONIC.
    calibration: Option<ash::ext::calibrated_timestamps::Device>,
    /// The optional features that were enabled: only the two that indirect
    /// multi-draws need (`multi_draw_indirect`, `draw_indirect_first_instance`),
    /// where the device has them.
    pub features: vk::PhysicalDeviceFeatures,
    /// Whether `shaderDrawParameters` (gl_BaseInstance, gl_DrawID) is on,
    /// which the renderer's indirect draws read.
    pub shader_draw_parameters: bool,
    /// VK_EXT_memory_budget is enabled: [`Device::memory_budget`] asks the
    /// driver.
    pub(super) memory_budget_ext: bool,
    allocator: ManuallyDrop<Mutex<Allocator>>,
    debug: Option<ash::ext::debug_utils::Device>,
    pub(super) lifetimes: super::lifetime::Lifetimes,
}

/// Profiling capabilities, enabled at creation only when asked for: a
/// device opened without them has no query feature or extension more.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Profiling {
    /// `pipelineStatisticsQuery` (`--stats`); asking for it on a device
    /// without it fails.
    pub statistics: bool,
    /// VK_EXT_calibrated_timestamps (`--trace`), where the device has it
    /// with the CLOCK_MONOTONIC domain; traces align at the submission
    /// otherwise.
    pub calibrated_timestamps: bool,
}

/// One reading of the device's timestamp clock and CLOCK_MONOTONIC taken
/// together (`vkGetCalibratedTimestampsEXT`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Calibration {
    pub device_ticks: u64,
    pub host_ns: u64,
    /// The driver's bound on the two readings' distance, in ns.
    pub max_deviation_ns: u64,
}

/// A physical device with a graphics+compute queue family (that can
/// present, where a window asks): what picking one learns of it.
struct Candidate {
    physical: vk::PhysicalDevice,
    properties: vk::PhysicalDeviceProperties,
    name: String,
    queue_family: u32,
    /// Of the queue family's timestamps; 0 when it has none.
    timestamp_bits: u32,
}

/// The devices projtex could run on.
fn candidates(instance: &Instance, surface: Option<&Surface>) -> Result<Vec<Candidate>, GpuError> {
    // SAFETY: queries on a live instance.
    let physicals = unsafe { instance.raw.enumerate_physical_devices() }.call("vkEnumeratePhysicalDevices")?;
    let mut found = Vec::new();
    for physical in physicals {
        // SAFETY: `physical` comes from this instance.
        let properties = unsafe { instance.raw.get_physical_device_properties(physical) };
        let name = properties
            .device_name_as_c_str()
            .map(|c| c.to_string_lossy().into_owned())
            .unwrap_or_default();
        // SAFETY: as above.
        let families = unsafe { instance.raw.get_physical_device_queue_family_properties(physical) };
        let Some(family) = families.iter().position(|f| {
            f.queue_flags
                .contains(vk::QueueFlags::GRAPHICS | vk::QueueFlags::COMPUTE)
        }) else {
            continue;
        };
        let presents = surface
            .is_none_or(|sf| sf.can_present(physical, family as u32) && has_swapchain_extension(instance, physical));
        if presents {
            found.push(Candidate {
                physical,
                properties,
                name,
                queue_family: family as u32,
                timestamp_bits: families[family].timestamp_valid_bits,
            });
        }
    }
    Ok(found)
}

/// The device whose name contains `want` (case-insensitive) if given, else
/// the most capable candidate; it must support Vulkan 1.2.
fn pick(instance: &Instance, want: Option<&str>, surface: Option<&Surface>) -> Result<Candidate, GpuError> {
    let candidates = candidates(instance, surface)?;
    let names: Vec<String> = candidates.iter().map(|c| c.name.clone()).collect();
    let chosen = match want {
        Some(w) => {
            let w = w.to_lowercase();
            candidates
                .into_iter()
                .find(|c| c.name.to_lowercase().contains(&w))
                .ok_or_else(|| GpuError::NoDevice(format!("no device matches --device {w:?}; available: {names:?}")))?
        }
        None => candidates
            .into_iter()
            .min_by_key(|c| type_rank(c.properties.device_type))
            .ok_or_else(|| {
                GpuError::NoDevice(if surface.is_some() {
                    "no device with a graphics and compute queue that can present to the window".into()
                } else {
                    "no device with a graphics and compute queue".into()
                })
            })?,
    };
    let version = chosen.properties.api_version;
    if version < vk::API_VERSION_1_2 {
        return Err(GpuError::MissingFeature {
            on: chosen.name,
            feature: format!(
                "Vulkan 1.2, which projtex needs (it supports {}.{})",
                vk::api_version_major(version),
                vk::api_version_minor(version)
            ),
        });
    }
    Ok(chosen)
}

/// The optional features to enable: those of the two that indirect
/// multi-draws need which the device has, and whether it has
/// `shaderDrawParameters`. Enabling a feature changes nothing for code that
/// does not use it.
fn optional_features(instance: &Instance, physical: vk::PhysicalDevice) -> (vk::PhysicalDeviceFeatures, bool) {
    // SAFETY: `physical` comes from this instance.
    let supported = unsafe { instance.raw.get_physical_device_features(physical) };
    let features = vk::PhysicalDeviceFeatures {
        multi_draw_indirect: supported.multi_draw_indirect,
        draw_indirect_first_instance: supported.draw_indirect_first_instance,
        ..Default::default()
    };
    let mut v11 = vk::PhysicalDeviceVulkan11Features::default();
    let mut f2 = vk::PhysicalDeviceFeatures2::default().push_next(&mut v11);
    // SAFETY: core 1.1 query on a 1.2 device.
    unsafe { instance.raw.get_physical_device_features2(physical, &mut f2) };
    (features, v11.shader_draw_parameters == vk::TRUE)
}

/// The driver's name and version text, e.g. "llvmpipe Mesa 22.3.6".
fn driver_name(instance: &Instance, physical: vk::PhysicalDevice) -> String {
    let mut driver = vk::PhysicalDeviceDriverProperties::default();
    let mut props2 = vk::PhysicalDeviceProperties2::default().push_next(&mut driver);
    // SAFETY: core 1.1 query on a 1.2 device.
    unsafe { instance.raw.get_physical_device_properties2(physical, &mut props2) };
    let text = |c: Result<&std::ffi::CStr, _>| c.map(|c| c.to_string_lossy().into_owned()).unwrap_or_default();
    format!(
        "{} {}",
        text(driver.driver_name_as_c_str()),
        text(driver.driver_info_as_c_str())
    )
    .trim()
    .to_owned()
}

/// A logical device between its creation and its `Device`: destroyed if
/// opening fails on the way.
struct OpenedDevice(Option<ash::Device>);

impl OpenedDevice {
    fn get(&self) -> &ash::Device {
        self.0.as_ref().expect("held until into_inner")
    }

    fn into_inner(mut self) -> ash::Device {
        self.0.take().expect("held until into_inner")
    }
}

impl Drop for OpenedDevice {
    fn drop(&mut self) {
        if let Some(d) = self.0.take() {
            // SAFETY: nothing was created from the device yet.
            unsafe { d.destroy_device(None) };
        }
    }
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
        Self::open(instance, want, None, Profiling::default())
    }

    /// [`Device::new`] with the profiling features asked for.
    pub fn profiled(instance: Arc<Instance>, want: Option<&str>, profiling: Profiling) -> Result<Arc<Self>, GpuError> {
        Self::open(instance, want, None, profiling)
    }

    /// Like [`Device::profiled`], for a device that presents to `surface`:
    /// its queue family must be able to, and VK_KHR_swapchain is enabled.
    pub fn presenting(
        instance: Arc<Instance>,
        want: Option<&str>,
        surface: &Surface,
        profiling: Profiling,
    ) -> Result<Arc<Self>, GpuError> {
        Self::open(instance, want, Some(surface), profiling)
    }

    fn open(
        instance: Arc<Instance>,
        want: Option<&str>,
        surface: Option<&Surface>,
        profiling: Profiling,
    ) -> Result<Arc<Self>, GpuError> {
        let chosen = pick(&instance, want, surface)?;
        Self::create(instance, chosen, surface.is_some(), profiling)
    }

    /// Opens the logical device of `c` with its one queue and the memory
    /// allocator; `presents` enables VK_KHR_swapchain.
    fn create(instance: Arc<Instance>, c: Candidate, presents: bool, asked: Profiling) -> Result<Arc<Self>, GpuError> {
        let priorities = [1.0f32];
        let queue_info = [vk::DeviceQueueCreateInfo::default()
            .queue_family_index(c.queue_family)
            .queue_priorities(&priorities)];
        let (mut features, shader_draw_parameters) = optional_features(&instance, c.physical);
        let profiling = profiling_support(&instance, &c, asked)?;
        features.pipeline_statistics_query = profiling.statistics.into();
        let mut extensions = match presents {
            true => vec![ash::khr::swapchain::NAME.as_ptr()],
            false => Vec::new(),
        };
        if profiling.calibrated_timestamps {
            extensions.push(ash::ext::calibrated_timestamps::NAME.as_ptr());
        }
        // A query only: what is free is asked before large allocations.
        let memory_budget_ext = has_device_extension(&instance, c.physical, ash::ext::memory_budget::NAME);
        if memory_budget_ext {
            extensions.push(ash::ext::memory_budget::NAME.as_ptr());
        }
        let mut v11 = vk::PhysicalDeviceVulkan11Features::default().shader_draw_parameters(shader_draw_parameters);
        let info = vk::DeviceCreateInfo::default()
            .queue_create_infos(&queue_info)
            .enabled_extension_names(&extensions)
            .enabled_features(&features)
            .push_next(&mut v11);
        // SAFETY: `info` points at locals alive for the call; the guard owns
        // the device until `Self` does.
        let raw = OpenedDevice(Some(
            unsafe { instance.raw.create_device(c.physical, &info, None) }.call("vkCreateDevice")?,
        ));
        let allocator = Allocator::new(&AllocatorCreateDesc {
            instance: instance.raw.clone(),
            device: raw.get().clone(),
            physical_device: c.physical,
            debug_settings: Default::default(),
            buffer_device_address: false,
            // On a CPU device each block is memory of this process: blocks
            // that start small and grow keep what is mapped close to what
            // is used, and so the budget's figures true (see gpu::memory).
            allocation_sizes: match c.properties.device_type {
                vk::PhysicalDeviceType::CPU => gpu_allocator::AllocationSizes::new(4 << 20, 4 << 20)
                    .with_max_device_memblock_size(256 << 20)
                    .with_max_host_memblock_size(64 << 20),
                _ => Default::default(),
            },
        })
        .map_err(|e| GpuError::Alloc {
            what: "the allocator".into(),
            message: e.to_string(),
        })?;
        let raw = raw.into_inner();
        // SAFETY: the family was requested with one queue above.
        let queue = unsafe { raw.get_device_queue(c.queue_family, 0) };
        let debug = instance
            .debug_utils
            .then(|| ash::ext::debug_utils::Device::new(&instance.raw, &raw));
        let calibration = profiling
            .calibrated_timestamps
            .then(|| ash::ext::calibrated_timestamps::Device::new(&instance.raw, &raw));
        let device = Arc::new(Self {
            raw,
            driver: driver_name(&instance, c.physical),
            physical: c.physical,
            timestamp_period_ns: (c.timestamp_bits > 0).then_some(c.properties.limits.timestamp_period as f64),
            timestamp_bits: c.timestamp_bits,
            profiling,
            calibration,
            properties: c.properties,
            name: c.name,
            instance,
            queue,
            queue_family: c.queue_family,
            features,
            shader_draw_parameters,
            memory_budget_ext,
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
        if requirements.size >= super::memory::CHECK_FROM_BYTES {
            self.check_fits(name, requirements.size)?;
        }
        let mut a = self.allocator.lock().map_err(|_| GpuError::Alloc {
            what: name.into(),
            message: "allocator lock poisoned".into(),
        })?;
        let allocation = a
            .allocate(&AllocationCreateDesc {
                name,
                requirements,
                location,
                linear,
                allocation_scheme: AllocationScheme::GpuAllocatorManaged,
            })
            .map_err(|e| GpuError::Alloc {
                what: format!("{name} ({})", super::memory::shown(requirements.size)),
                message: e.to_string(),
            })?;
        self.lifetimes.allocated(allocation.size(), false);
        Ok(allocation)
    }

    /// Live allocations (the allocator's count) and their bytes as asked
    /// for.
    pub(super) fn allocator_report(&self) -> (usize, u64) {
        let count = self
            .allocator
            .lock()
            .map_or(0, |a| a.generate_report().allocations.len());
        (count, self.lifetimes.allocated_bytes())
    }

    pub fn free(&self, allocation: Allocation) {
        self.lifetimes.allocated(allocation.size(), true);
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

    /// The device clock and CLOCK_MONOTONIC read together; `None` without
    /// calibrated timestamps.
    pub fn calibrate(&self) -> Result<Option<Calibration>, GpuError> {
        let Some(loader) = &self.calibration else {
            return Ok(None);
        };
        let info = [
            vk::CalibratedTimestampInfoEXT::default().time_domain(vk::TimeDomainEXT::DEVICE),
            vk::CalibratedTimestampInfoEXT::default().time_domain(vk::TimeDomainEXT::CLOCK_MONOTONIC),
        ];
        // SAFETY: the extension is enabled on this device and both domains
        // are calibrateable (`profiling_support`).
        let (values, max_deviation_ns) =
            unsafe { loader.get_calibrated_timestamps(&info) }.call("vkGetCalibratedTimestampsEXT")?;
        Ok(Some(Calibration {
            device_ticks: values[0],
            host_ns: values[1],
            max_deviation_ns,
        }))
    }

    pub fn is_lavapipe(&self) -> bool {
        self.name.contains("llvmpipe")
    }
}

/// What of `asked` the candidate can have: statistics must be there when
/// asked for; calibrated timestamps are dropped where the device lacks the
/// extension, timestamps, or the CLOCK_MONOTONIC domain.
fn profiling_support(instance: &Instance, c: &Candidate, asked: Profiling) -> Result<Profiling, GpuError> {
    // SAFETY: `c.physical` comes from this instance.
    let supported = unsafe { instance.raw.get_physical_device_features(c.physical) };
    if asked.statistics && supported.pipeline_statistics_query != vk::TRUE {
        return Err(GpuError::MissingFeature {
            on: c.name.clone(),
            feature: "pipeline statistics queries (pipelineStatisticsQuery), which --stats reads".into(),
        });
    }
    let calibrated = asked.calibrated_timestamps
        && c.timestamp_bits > 0
        && has_device_extension(instance, c.physical, ash::ext::calibrated_timestamps::NAME)
        && {
            let loader = ash::ext::calibrated_timestamps::Instance::new(&instance.entry, &instance.raw);
            // SAFETY: the extension is present on this physical device.
            let domains =
                unsafe { loader.get_physical_device_calibrateable_time_domains(c.physical) }.unwrap_or_default();
            domains.contains(&vk::TimeDomainEXT::DEVICE) && domains.contains(&vk::TimeDomainEXT::CLOCK_MONOTONIC)
        };
    Ok(Profiling {
        statistics: asked.statistics,
        calibrated_timestamps: calibrated,
    })
}

fn has_device_extension(instance: &Instance, pd: vk::PhysicalDevice, name: &std::ffi::CStr) -> bool {
    // SAFETY: `pd` comes from this instance.
    let exts = unsafe { instance.raw.enumerate_device_extension_properties(pd) }.unwrap_or_default();
    exts.iter().any(|e| e.extension_name_as_c_str() == Ok(name))
}

fn has_swapchain_extension(instance: &Instance, pd: vk::PhysicalDevice) -> bool {
    has_device_extension(instance, pd, ash::khr::swapchain::NAME)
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
