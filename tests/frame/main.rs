//! Frames rendered through the library on lavapipe with the validation
//! layer on, each checked against its f64 reference or against another way
//! of rendering it: the G-buffer and the enhancement pass, the stability
//! grid on the shader, extreme geometry and depth ranges, orthographic
//! views, bands, contours, ramps and textures, the frame's resources, the
//! object feeds and the overhead bench's paths, the shared models, and the
//! pipeline statistics of `--stats`.
//! One binary (one link of the crate and its shaders); each file is a
//! module: `cargo test --release --test frame contours::` runs one.

#[path = "../common/mod.rs"]
mod common;

mod capture;
mod contours;
mod depth_range;
mod enhance_paths;
mod frame_resources;
mod gpu_frame;
mod models;
mod object_feed;
mod orthographic;
mod overhead_bench;
mod projector_extremes;
mod ramps_textures;
mod stability_gpu;
mod statistics;
mod trace;
