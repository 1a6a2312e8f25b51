//! The Vulkan layer: each handle is owned by a wrapper from the moment it
//! exists, and every wrapper keeps the device alive through an `Arc`, so
//! destruction order follows ownership and nothing leaks.

pub mod barrier;
pub mod buffer;
pub mod capture;
pub mod commands;
pub mod device;
pub mod error;
pub mod handles;
pub mod image;
pub mod instance;
pub mod lifetime;
pub mod memory;
#[cfg(test)]
mod ownership_tests;
pub mod pipeline;
pub mod render_pass;
pub mod statistics;
pub mod surface;
pub mod swapchain;
pub mod timestamps;

pub use buffer::{Buffer, BufferDesc};
pub use device::{Calibration, Device, Profiling};
pub use error::{GpuError, VkResultExt};
pub use image::{Image, ImageDesc};
pub use instance::{Instance, ValidationLog};
