//! projtex: per-object projective gradient shading of technical 3D models
//! (Lux, Trapp, Semmo, Döllner 2013) on raw Vulkan.

#![warn(unsafe_op_in_unsafe_fn)]

pub mod accuracy;
pub mod app;
pub mod bench;
pub mod camera;
pub mod color_ramp;
pub mod confine;
pub mod framing;
pub mod gpu;
pub mod interact;
pub mod legend;
pub mod look;
pub mod math;
pub mod output;
pub mod projected_texture;
pub mod render;
pub mod scene;
pub mod script;
pub mod shaders;
pub mod shading;
pub mod style;
pub mod transfer;
pub mod view;
