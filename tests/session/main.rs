//! Interactive sessions driven by scripts, on lavapipe with the validation
//! layer on: selection, drags, edits, undo and redo and the saved style;
//! the scene-wide settings as edits; and the soak of many frames and edits.
//! Each file is a module: `cargo test --release --test session soak::`
//! runs one.

#[path = "../common/mod.rs"]
mod common;

mod fuzz;
mod interaction;
mod scene_settings;
mod soak;
