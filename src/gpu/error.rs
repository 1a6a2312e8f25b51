//! Errors at the Vulkan boundary and of the renderer built on it: a small
//! enum, converted at each call site. Each variant is one kind of failure,
//! with the values a message needs as fields: a limit of the device, a
//! feature it lacks, a caller's misuse, or something the renderer was
//! built without.

use ash::vk;

use super::barrier::Access;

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
    /// More memory asked for than the device has free (see `gpu::memory`).
    #[error(
        "{what} needs {} of GPU memory, but {device} has {} free ({basis})",
        super::memory::shown(*needed), super::memory::shown(*free)
    )]
    OverBudget {
        what: String,
        needed: u64,
        free: u64,
        device: String,
        /// Where the free figure comes from.
        basis: &'static str,
    },
    /// A request beyond one of the device's limits.
    #[error("{what}: {asked} asked, the device allows at most {limit}")]
    DeviceLimit { what: &'static str, limit: u64, asked: u64 },
    /// A request beyond one of projtex's own limits.
    #[error("{asked} {what}: a scene may use at most {limit}")]
    Limit { what: &'static str, limit: u64, asked: u64 },
    /// The device, the driver or the window lacks what is needed.
    #[error("{on} lacks {feature}")]
    MissingFeature { on: String, feature: String },
    /// A request the API does not allow: a bug in the caller.
    #[error("{0}")]
    Misuse(&'static str),
    /// A value the API does not take: a bug in the caller.
    #[error("{what} {value} is not allowed: expected {expected}")]
    Invalid {
        what: &'static str,
        value: u64,
        expected: &'static str,
    },
    #[error("{what} has {len} values, not {expected}")]
    WrongLength {
        what: &'static str,
        len: u64,
        expected: u64,
    },
    #[error("{what} {}×{} has no pixels", extent[0], extent[1])]
    NoPixels { what: &'static str, extent: [u32; 2] },
    #[error("{what} {index} is out of range: {count} exist")]
    OutOfRange { what: &'static str, index: u64, count: u64 },
    /// A frame asked of a renderer built for another setting.
    #[error("{what} {asked} was asked of a renderer built for {built}")]
    BuiltFor {
        what: &'static str,
        asked: String,
        built: String,
    },
    /// A feature the renderer was built without, which it cannot gain
    /// without being built again.
    #[error("this renderer was built without {0}")]
    NotBuilt(&'static str),
    #[error("this renderer has no {0} pipeline")]
    NoPipeline(&'static str),
    #[error("transfer function {0} has no texture layer")]
    NoTextureLayer(usize),
    #[error(
        "{what} of {}×{} texels at ({}, {}) lies outside image {image:?} ({}×{})",
        size[0], size[1], at[0], at[1], extent[0], extent[1]
    )]
    OutsideImage {
        what: &'static str,
        at: [u32; 2],
        size: [u32; 2],
        image: String,
        extent: [u32; 2],
    },
    #[error("{what} of {bytes} bytes at offset {offset} overflows buffer {buffer:?} of {size} bytes")]
    Overflow {
        what: &'static str,
        bytes: u64,
        offset: u64,
        buffer: String,
        size: u64,
    },
    /// SPIR-V that cannot be read: build.rs validates every module, so
    /// this is a build fault.
    #[error("shader {shader}: invalid SPIR-V")]
    InvalidSpirv { shader: String, source: std::io::Error },
    #[error("no {what} is known for format {format:?}")]
    UnknownFormat { what: &'static str, format: vk::Format },
    #[error("the read-back of {image:?} holds {values} values, not one per pixel of {}×{}", extent[0], extent[1])]
    ReadbackSize {
        image: String,
        values: u64,
        extent: [u32; 2],
    },
    #[error("{what} {image:?} was left in {access:?}, which the render pass does not wait for")]
    LeftIn {
        what: &'static str,
        image: String,
        access: Access,
    },
    /// An error about one object of the scene. The inner error is part
    /// of the message rather than a source, so that every way of printing
    /// it names the object and says what is wrong.
    #[error("object {index}: {error}")]
    Object { index: usize, error: Box<GpuError> },
    /// An error about one named image or buffer (see [`GpuError::Object`]).
    #[error("{kind} {name:?}: {error}")]
    Named {
        kind: &'static str,
        name: String,
        error: Box<GpuError>,
    },
}

impl GpuError {
    /// This error, as one about object `index` of the scene.
    pub fn for_object(self, index: usize) -> Self {
        Self::Object {
            index,
            error: Box::new(self),
        }
    }

    /// This error, as one about the `kind` (image, buffer) called `name`.
    pub fn for_named(self, kind: &'static str, name: &str) -> Self {
        Self::Named {
            kind,
            name: name.to_owned(),
            error: Box::new(self),
        }
    }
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
    use ash::vk;

    #[cfg(test)]
    thread_local! {
        static FAIL: std::cell::Cell<Option<(&'static str, vk::Result)>> = const { std::cell::Cell::new(None) };
    }

    /// Makes the next check of `call` on this thread fail, as if the
    /// driver had run out of memory, without making the call.
    #[cfg(test)]
    pub fn fail_next(call: &'static str) {
        fail_next_with(call, vk::Result::ERROR_OUT_OF_DEVICE_MEMORY);
    }

    /// Makes the next check of `call` fail with `result` (a lost device).
    #[cfg(test)]
    pub fn fail_next_with(call: &'static str, result: vk::Result) {
        FAIL.set(Some((call, result)));
    }

    #[cfg(test)]
    pub fn check(call: &'static str) -> Result<(), GpuError> {
        match FAIL.get() {
            Some((c, result)) if c == call => {
                FAIL.set(None);
                Err(GpuError::Vk { call, result })
            }
            _ => Ok(()),
        }
    }

    #[cfg(not(test))]
    #[inline(always)]
    pub fn check(_call: &'static str) -> Result<(), GpuError> {
        Ok(())
    }
}
