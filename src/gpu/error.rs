//! Errors at the Vulkan boundary: a small enum, converted at each call site.

use ash::vk;

#[derive(Debug, thiserror::Error)]
pub enum GpuError {
    #[error("no Vulkan driver found: install one, e.g. the Debian package mesa-vulkan-drivers ({0})")]
    NoDriver(String),
    #[error(
        "the validation layer VK_LAYER_KHRONOS_validation is not installed: install the Debian package vulkan-validationlayers"
    )]
    NoValidationLayer,
    #[error("no usable Vulkan device: {0}")]
    NoDevice(String),
    #[error("{call} failed: {result}")]
    Vk { call: &'static str, result: vk::Result },
    #[error("GPU memory allocation for {what} failed: {message}")]
    Alloc { what: String, message: String },
    #[error("{0}")]
    Unsupported(String),
}

/// Names the failing call when a `vk::Result` becomes an error.
pub trait VkResultExt<T> {
    fn call(self, name: &'static str) -> Result<T, GpuError>;
}

impl<T> VkResultExt<T> for Result<T, vk::Result> {
    fn call(self, name: &'static str) -> Result<T, GpuError> {
        self.map_err(|result| GpuError::Vk { call: name, result })
    }
}

/// Failures the unit tests inject, to check that what was made before a
/// failing call is destroyed. A wrapper calls [`fault::check`] right
/// before a Vulkan call that can fail; outside tests it does nothing.
pub(crate) mod fault {
    use super::GpuError;

    #[cfg(test)]
    thread_local! {
        static FAIL: std::cell::Cell<Option<&'static str>> = const { std::cell::Cell::new(None) };
    }

    /// Makes the next check of `call` on this thread fail, as if the
    /// driver had run out of memory, without making the call.
    #[cfg(test)]
    pub fn fail_next(call: &'static str) {
        FAIL.set(Some(call));
    }

    #[cfg(test)]
    pub fn check(call: &'static str) -> Result<(), GpuError> {
        if FAIL.get() != Some(call) {
            return Ok(());
        }
        FAIL.set(None);
        Err(GpuError::Vk {
            call,
            result: ash::vk::Result::ERROR_OUT_OF_DEVICE_MEMORY,
        })
    }

    #[cfg(not(test))]
    #[inline(always)]
    pub fn check(_call: &'static str) -> Result<(), GpuError> {
        Ok(())
    }
}
