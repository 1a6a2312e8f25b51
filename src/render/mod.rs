//! The frame of the paper's Algorithm 1: G-buffer pass, enhancement pass,
//! display pass, each in its own file, tied together by `renderer.rs`.

pub mod bound_set;
pub mod contours;
pub mod display_pass;
pub mod enhance_fused;
pub mod enhance_pass;
pub mod frame_memory;
pub mod frame_statistics;
pub mod frame_trace;
pub mod gbuffer_pass;
pub mod geometry;
pub mod gpu_types;
pub mod half;
pub mod image_array;
pub mod interface;
pub mod object_feed;
pub mod omega_probe;
pub mod readback;
pub mod renderer;
pub mod settings;
pub mod targets;
pub mod transfer_array;
pub mod transfer_plan;

pub use renderer::{DispatchTiming, FrameOutput, FrameRequest, PassTiming, Renderer};
pub use settings::RenderSettings;
