//! `projtex view`: the interactive authoring window. A winit window with a
//! Vulkan swapchain shows the session's frames; mouse and keyboard input
//! become the same `interact::Event`s that replay scripts use, and the
//! widget panel edits through the same session edits.
//!
//! - `input`: window input → session events (pure, unit-tested).
//! - `winit_map`: winit's event types → `input::Input`.
//! - `present`: blit + panel + present, frames in flight.
//! - `ui_pass`: egui's meshes on the GPU.
//! - `panel`: the widget panel; `style_controls`: its ramp, texture,
//!   band, contour and scene-wide controls.
//! - `figure`: the panel's views and Export PNG, and the export's thread.
//! - `prompts`: the quit prompt, the autosave on signals and its offer.
//! - `status`: frame rate, per-pass times, resources and the test trace.
//! - `app`: the event loop's handler.

mod app;
mod figure;
pub mod input;
mod panel;
mod present;
mod prompts;
mod status;
mod style_controls;
mod ui_pass;
mod winit_map;

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Result;

use crate::gpu::swapchain::PresentMode;

/// What `projtex view` prints, and exits 1 with, where no window can open.
pub const NO_DISPLAY: &str = "no display: `projtex view` needs a window system; use `projtex render` for images";

#[derive(Clone, Debug)]
pub struct ViewArgs {
    pub scene: Option<PathBuf>,
    pub style: Option<PathBuf>,
    /// The window's inner size in pixels.
    pub size: [u32; 2],
    pub device: Option<String>,
    pub present: PresentMode,
    pub validate: bool,
    /// `--segment`: split objects after loading (opened files too).
    pub segment: Option<crate::scene::segment::Mode>,
    /// `--camera` or `--view`: the start-up direction and zoom.
    pub orbit: Option<crate::camera::Orbit>,
    /// `--projection`: the start-up projection.
    pub projection: Option<crate::framing::ProjectionKind>,
    /// `--samples`: what the idle window draws with (the style's, else
    /// `render`'s default, where `None`).
    pub samples: Option<u32>,
    /// `--capture`: where F12 writes RenderDoc captures.
    pub capture: Option<PathBuf>,
}

/// Opens the window and runs until it is closed. Exit codes: 0, 1 without
/// a display (or on a fatal error), 3 when `--validate` counted errors.
pub fn run(args: ViewArgs) -> Result<ExitCode> {
    if args.size[0] == 0 || args.size[1] == 0 {
        anyhow::bail!("--width and --height must be at least 1");
    }
    // The style is read before the window opens, so a broken file fails
    // like it does for `projtex render`. A path that does not exist yet is
    // where a new style will be saved.
    let style = match &args.style {
        Some(p) if p.exists() => crate::style::Style::load(p)?,
        _ => crate::style::Style::default(),
    };
    let event_loop = match winit::event_loop::EventLoop::<i32>::with_user_event().build() {
        Ok(l) => l,
        Err(e) => {
            log::info!("no window system: {e}");
            eprintln!("{NO_DISPLAY}");
            return Ok(ExitCode::from(1));
        }
    };
    event_loop.set_control_flow(winit::event_loop::ControlFlow::Wait);
    forward_signals(event_loop.create_proxy())?;
    let mut handler = app::App::new(args, style);
    event_loop.run_app(&mut handler)?;
    handler.finish()
}

/// SIGTERM, SIGINT and SIGHUP become events of the loop, which autosaves
/// unsaved edits before it exits (src/view/prompts.rs): a handler of its
/// own could not reach the session safely.
fn forward_signals(proxy: winit::event_loop::EventLoopProxy<i32>) -> Result<()> {
    use signal_hook::consts::{SIGHUP, SIGINT, SIGTERM};
    let mut signals = signal_hook::iterator::Signals::new([SIGTERM, SIGINT, SIGHUP])?;
    std::thread::Builder::new().name("signals".into()).spawn(move || {
        for sig in signals.forever() {
            if proxy.send_event(sig).is_err() {
                break;
            }
        }
    })?;
    Ok(())
}
