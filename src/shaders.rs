//! SPIR-V of every shader variant, compiled by build.rs from `shaders/`.
include!(concat!(env!("OUT_DIR"), "/shaders.rs"));
