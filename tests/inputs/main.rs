//! What comes in from outside, with no Vulkan device in this process: the
//! `projtex` binary as a user runs it (flags, scripts, `--segment`),
//! hostile and fuzzed files, the shader build's errors, and the stability
//! grid on the CPU's f32 mirror. Each file is a module: `cargo test
//! --release --test inputs cli::` runs one.

#[path = "../common/mod.rs"]
mod common;

mod cli;
mod confine_race;
mod fuzz_smoke;
mod hostile_inputs;
mod hostile_paths;
mod memory_limits;
mod script_cli;
mod segment;
mod shader_errors;
mod stability_cpu;
