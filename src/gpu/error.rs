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
