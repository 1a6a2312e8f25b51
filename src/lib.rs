//! projtex: per-object projective gradient shading of technical 3D models
//! (Lux, Trapp, Semmo, Döllner 2013) on raw Vulkan.
//!
//! The modules in layers, each using only those in the layers before it
//! (tests aside):
//!
//! 1. Foundations, which use nothing of the crate: `math`, `shading`,
//!    `color_ramp`, `confine`, `shaders` (the compiled SPIR-V), `trace`
//!    (timeline spans) and `gpu` (the Vulkan layer, which knows no pass).
//! 2. Data on those: `camera` (math), `scene` (math, confine), `output`
//!    and `image_file` (confine).
//! 3. `transfer` (color_ramp, image_file), `projected_texture`
//!    (image_file, math), `framing` (camera, scene).
//! 4. `look`: what a frame looks like, free of any file format.
//! 5. `render`: the passes and the renderer (gpu, scene, look, camera);
//!    beside it `legend`, the scale legend drawn into a finished image
//!    (camera, look).
//! 6. On the renderer: `timing` (the medians of a render's frames),
//!    `accuracy` (its read-backs against the f64 reference) and `style`,
//!    the file format (which also checks sample counts against
//!    `render::settings`).
//! 7. `app`: what the CLI does, as library functions.
//! 8. On `app`: `interact` (the editing session), then `script` and `view`
//!    (both drive a session), and `bench`, which only the binary and the
//!    benchmarks' own files use.

#![warn(unsafe_op_in_unsafe_fn)]

// Listed in the order of the layers above.
pub mod color_ramp;
pub mod confine;
pub mod gpu;
pub mod host_memory;
pub mod math;
pub mod shaders;
pub mod shading;
pub mod trace;

pub mod camera;
pub mod image_file;
pub mod output;
pub mod scene;

pub mod framing;
pub mod projected_texture;
pub mod transfer;

pub mod look;

pub mod legend;
pub mod render;

pub mod accuracy;
pub mod style;
pub mod timing;

pub mod app;

pub mod bench;
pub mod interact;
pub mod script;
pub mod view;
