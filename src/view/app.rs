//! The window's event handler: it owns the window, the Vulkan objects that
//! present to it and the session, routes input to the panel or the
//! session, and draws a frame only when something changed.
//!
//! - `quit`: the quit prompt's answers and the autosave on a signal.
//! - `trace`: the test trace and the resource counts it carries.

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::Arc;
use std::time::{Duration, Instant};

use anyhow::{Context, Result};
use glam::DVec2;
use raw_window_handle::{HasDisplayHandle, HasWindowHandle, RawWindowHandle};
use winit::application::ApplicationHandler;
use winit::dpi::PhysicalSize;
use winit::event::{ElementState, WindowEvent};
use winit::event_loop::{ActiveEventLoop, ControlFlow};
use winit::keyboard::{Key as WKey, NamedKey};
use winit::platform::modifier_supplement::KeyEventExtModifierSupplement;
use winit::window::{Window, WindowId};

mod capture;
mod quit;
mod start;
mod trace;

use super::figure::{self, ExportRequest};
use super::input::{Input, Translator};
use super::panel::{self, Action, PanelInfo, PanelState, PANEL_POINTS};
use super::present::{Drawn, Presenter, SceneImage, UiFrame};
use super::status::{FrameStats, Layout};
use super::{winit_map, ViewArgs};
use crate::app::{load_scene_segmented, FrameCapture, RenderJob};
use crate::camera::Orbit;
use crate::framing::ProjectionKind;
use crate::gpu::barrier::Access;
use crate::gpu::surface::Surface;
use crate::gpu::{Device, Instance, ValidationLog};
use crate::interact::{Event, SceneSettings, Session};
use crate::look::ObjectStyle;
use crate::render::FrameRequest;
use crate::scene::{default_scene::default_scene, Scene};
use crate::style::Style;

pub struct App {
    args: ViewArgs,
    style: Style,
    trace: bool,
    live: Option<Live>,
    validation: Option<Arc<ValidationLog>>,
    fatal: Option<anyhow::Error>,
    /// The signal that ended the loop, if one did.
    signal: Option<i32>,
}

impl App {
    pub fn new(args: ViewArgs, style: Style) -> Self {
        Self {
            args,
            style,
            trace: std::env::var_os("PROJTEX_VIEW_TRACE").is_some_and(|v| v == "1"),
            live: None,
            validation: None,
            fatal: None,
            signal: None,
        }
    }

    /// After the event loop: the exit code, with validation counted once
    /// everything is destroyed (leaks are reported then).
    pub fn finish(mut self) -> Result<ExitCode> {
        if let Some(live) = self.live.take() {
            live.close();
        }
        if let Some(e) = self.fatal.take() {
            return Err(e);
        }
        // As a shell reports a process that a signal ended.
        if let Some(sig) = self.signal {
            return Ok(ExitCode::from(128 + sig.clamp(0, 127) as u8));
        }
        if let Some(log) = &self.validation {
            let (errors, warnings) = (log.errors(), log.warnings());
            eprintln!("validation: {errors} error(s), {warnings} warning(s)");
            if errors > 0 {
                return Ok(ExitCode::from(3));
            }
        }
        Ok(ExitCode::SUCCESS)
    }

    fn fail(&mut self, event_loop: &ActiveEventLoop, e: anyhow::Error) {
        self.fatal.get_or_insert(e);
        event_loop.exit();
    }
}

impl ApplicationHandler<i32> for App {
    /// A signal (src/view/mod.rs): unsaved edits go to the autosave, then
    /// the loop ends.
    fn user_event(&mut self, event_loop: &ActiveEventLoop, sig: i32) {
        self.signal = Some(sig);
        if let Some(live) = self.live.as_mut() {
            live.autosave(crate::view::prompts::signal_name(sig));
        }
        event_loop.exit();
    }

    fn resumed(&mut self, event_loop: &ActiveEventLoop) {
        if self.live.is_some() || self.fatal.is_some() {
            return;
        }
        match Live::start(event_loop, &self.args, self.style.clone(), self.trace) {
            Ok(live) => {
                self.validation = live.validation.clone();
                live.window.request_redraw();
                self.live = Some(live);
            }
            Err(e) => self.fail(event_loop, e),
        }
    }

    fn window_event(&mut self, event_loop: &ActiveEventLoop, _id: WindowId, event: WindowEvent) {
        let Some(live) = self.live.as_mut() else { return };
        if let Err(e) = live.window_event(event_loop, event) {
            // What the window cannot go on from (a lost device, a frame
            // that failed part way): the edits are kept first.
            live.autosave(&format!("{e:#}"));
            self.fail(event_loop, e);
        }
    }

    fn about_to_wait(&mut self, event_loop: &ActiveEventLoop) {
        let Some(live) = self.live.as_mut() else { return };
        // What an edit retired goes as soon as the frames in flight are
        // done, idle or not; the next frame shows the counts.
        // Fences are polled only while something waits.
        if live.device.retired_pending() > 0 {
            match live.presenter.collect() {
                Ok(true) => {
                    let t = Instant::now() + Duration::from_millis(10);
                    live.wake_at = Some(live.wake_at.map_or(t, |w| w.min(t)));
                }
                Ok(false) => live.window.request_redraw(),
                Err(e) => return self.fail(event_loop, e),
            }
        }
        // Asleep until the next event, or until egui wants to repaint.
        match live.wake_at {
            Some(t) if t <= Instant::now() => {
                live.wake_at = None;
                live.window.request_redraw();
                event_loop.set_control_flow(ControlFlow::Wait);
            }
            Some(t) => event_loop.set_control_flow(ControlFlow::WaitUntil(t)),
            None => event_loop.set_control_flow(ControlFlow::Wait),
        }
    }

    fn exiting(&mut self, _event_loop: &ActiveEventLoop) {
        if let Some(live) = self.live.take() {
            live.close();
        }
    }
}

/// Everything that lives while the window is open. Fields drop in order:
/// the presenter and session before the surface and device they use, and
/// the window last.
struct Live {
    egui_state: egui_winit::State,
    egui: egui::Context,
    presenter: Presenter,
    session: Session,
    _surface: Arc<Surface>,
    device: Arc<Device>,
    validation: Option<Arc<ValidationLog>>,
    translator: Translator,
    panel: PanelState,
    panel_shown: bool,
    layout: Layout,
    /// The session changed since the last scene frame.
    dirty: bool,
    /// A size the session refused to render at (not enough memory).
    refused_extent: Option<[u32; 2]>,
    /// The renderer output's last access (see `SceneImage::last`).
    output_last: Access,
    /// Frames the session had rendered when the output was last shown.
    session_frames: u64,
    stats: FrameStats,
    /// The settings as last saved (or loaded): unsaved edits differ.
    saved: (Vec<ObjectStyle>, SceneSettings),
    wake_at: Option<Instant>,
    /// Samples per pixel of the frame drawn once the window is idle (1: the
    /// live frame is that frame).
    still_samples: u32,
    /// When the anti-aliased frame is due: [`STILL_AFTER`] after the last
    /// live frame.
    still_due: Option<Instant>,
    /// The running export, if any.
    export: Option<figure::ExportJob>,
    /// The quit prompt is shown (a quit with unsaved edits).
    prompt: bool,
    /// The prompt was answered: the loop ends after this frame.
    quit: bool,
    /// An autosave newer than the style, offered until answered.
    autosave: Option<(PathBuf, Style)>,
    /// Whether the window has the keyboard focus (keys arrive only then).
    focused: bool,
    trace: bool,
    capture: capture::WindowCapture,
    /// `--segment`, for files opened later.
    segment: Option<crate::scene::segment::Mode>,
    window_id: u64,
    window: Arc<Window>,
}

/// How long the window must be idle before it draws the anti-aliased
/// frame: longer than the gaps between a drag's events.
const STILL_AFTER: Duration = Duration::from_millis(250);

fn layout(window: [u32; 2], panel: bool, pixels_per_point: f32) -> Layout {
    let panel_px = if panel {
        (PANEL_POINTS * pixels_per_point).round() as u32
    } else {
        0
    };
    Layout {
        window,
        image: [0, 0, window[0].saturating_sub(panel_px), window[1]],
        panel,
    }
}

fn snapshot(s: &Session) -> (Vec<ObjectStyle>, SceneSettings) {
    (s.object_styles().to_vec(), s.scene_settings())
}

fn size_of(s: PhysicalSize<u32>) -> [u32; 2] {
    [s.width, s.height]
}

impl Live {
    fn set_title(&self) {
        self.window
            .set_title(&format!("projtex — {}", self.session.scene().name));
    }

    fn unsaved(&self) -> bool {
        snapshot(&self.session) != self.saved
    }

    fn report(&mut self, e: anyhow::Error) {
        let text = format!("{e:#}");
        log::warn!("{text}");
        self.panel.message = Some((text, true));
    }

    fn session_event(&mut self, e: &Event) {
        if let Err(err) = self.session.handle(e) {
            self.report(err);
        }
        self.dirty = true;
    }

    fn window_event(&mut self, event_loop: &ActiveEventLoop, event: WindowEvent) -> Result<()> {
        match &event {
            WindowEvent::CloseRequested => {
                self.request_quit(event_loop);
                return Ok(());
            }
            WindowEvent::RedrawRequested => {
                self.redraw()?;
                if self.quit {
                    event_loop.exit();
                }
                return Ok(());
            }
            WindowEvent::Resized(_) | WindowEvent::ScaleFactorChanged { .. } => {
                let _ = self.egui_state.on_window_event(&self.window, &event);
                self.window.request_redraw();
                return Ok(());
            }
            WindowEvent::Occluded(false) => {
                self.window.request_redraw();
                return Ok(());
            }
            WindowEvent::DroppedFile(p) => {
                self.open_scene(p);
                self.window.request_redraw();
                return Ok(());
            }
            WindowEvent::Focused(focused) => {
                self.focused = *focused;
                if !focused {
                    for e in self.translator.release_all() {
                        self.session_event(&e);
                    }
                }
                self.window.request_redraw();
            }
            WindowEvent::KeyboardInput { event: k, .. } if k.state == ElementState::Pressed => {
                let m = self.translator.modifiers();
                let typing = self.egui.text_edit_focused();
                match k.key_without_modifiers() {
                    WKey::Character(c) if m.ctrl && c.eq_ignore_ascii_case("q") => {
                        self.request_quit(event_loop);
                        return Ok(());
                    }
                    WKey::Character(c) if m.ctrl && c.eq_ignore_ascii_case("s") && !typing => {
                        let p = PathBuf::from(self.panel.save_path.trim());
                        self.save(&p);
                        self.window.request_redraw();
                        return Ok(());
                    }
                    WKey::Named(NamedKey::F12) => {
                        self.request_capture();
                        return Ok(());
                    }
                    // Tab shows and hides the panel; egui never sees it,
                    // so it moves no keyboard focus.
                    WKey::Named(NamedKey::Tab) if !typing => {
                        self.panel_shown = !self.panel_shown;
                        self.window.request_redraw();
                        return Ok(());
                    }
                    _ => {}
                }
            }
            _ => {}
        }
        let response = self.egui_state.on_window_event(&self.window, &event);
        if response.repaint {
            self.window.request_redraw();
        }
        let Some(input) = winit_map::input(&event) else {
            return Ok(());
        };
        let in_image = |p: Option<DVec2>, l: &Layout| {
            p.is_some_and(|p| {
                let [x, y, w, h] = l.image.map(|v| v as f64);
                p.x >= x && p.y >= y && p.x < x + w && p.y < y + h
            })
        };
        let gesture = self.translator.in_gesture();
        let to_session = match &input {
            Input::CursorMoved(_) | Input::Modifiers(_) => true,
            Input::Button { pressed: false, .. } => true,
            // By where the pointer is now, not by egui's hover state, which
            // is the last frame's: a pointer that jumps from the panel onto
            // a part and presses at once must reach the part. egui keeps a
            // press only while it holds a drag of its own.
            Input::Button { pressed: true, .. } | Input::Wheel(_) => {
                gesture || (!self.egui.egui_is_using_pointer() && in_image(self.translator.cursor(), &self.layout))
            }
            Input::Key(_) => !self.egui.text_edit_focused(),
        };
        // While the quit prompt is up, only moves reach the session.
        let to_session = to_session && (!self.prompt || matches!(input, Input::CursorMoved(_) | Input::Modifiers(_)));
        if !to_session {
            return Ok(());
        }
        let moved = matches!(input, Input::CursorMoved(_));
        let bare_move = moved && !gesture;
        // A press may render (to pick) and a selection change replaces the
        // display pass and its output image: the device's deletion queue
        // keeps the old image until the frames in flight are done with it.
        let events = self.translator.translate(&input, Instant::now());
        for e in &events {
            log::debug!("session event {e:?}");
            if let Err(err) = self.session.handle(e) {
                self.report(err);
            }
        }
        if !events.is_empty() && !bare_move {
            // Moves without a gesture change nothing; the rest may.
            self.dirty = true;
            self.window.request_redraw();
        }
        Ok(())
    }

    fn open_scene(&mut self, path: &Path) {
        let ext = path.extension().and_then(|e| e.to_str()).map(str::to_lowercase);
        if !matches!(ext.as_deref(), Some("gltf" | "glb")) {
            self.report(anyhow::anyhow!(
                "{}: only .gltf and .glb files can be opened",
                path.display()
            ));
            return;
        }
        let opened = load_scene_segmented(Some(path), self.segment).and_then(|scene| {
            let extent = [self.layout.image[2], self.layout.image[3]];
            start::new_session(
                &self.device,
                self.validation.clone(),
                scene,
                Style::default(),
                extent,
                (None, None),
                self.capture.available(),
            )
        });
        match opened {
            Ok(s) => {
                self.session = s;
                self.saved = snapshot(&self.session);
                self.translator = Translator::new(DVec2::new(self.layout.image[0] as f64, self.layout.image[1] as f64));
                let stem = path
                    .file_stem()
                    .map_or("scene".into(), |s| s.to_string_lossy().into_owned());
                self.panel.save_path = format!("{stem}-style.json");
                self.panel.message = Some((format!("opened {}", path.display()), false));
                self.output_last = Access::Nothing;
                self.session_frames = 0;
                self.dirty = true;
                self.set_title();
            }
            // The previous scene stays.
            Err(e) => self.report(e.context(format!("cannot open {}", path.display()))),
        }
    }

    fn save(&mut self, path: &Path) {
        if path.as_os_str().is_empty() {
            self.report(anyhow::anyhow!("type a file name to save the style to"));
            return;
        }
        match self.session.save_style(path) {
            Ok(()) => {
                self.saved = snapshot(&self.session);
                eprintln!("wrote {}", path.display());
                self.panel.message = Some((format!("saved {}", path.display()), false));
            }
            Err(e) => self.report(e),
        }
    }

    /// Starts an export after checking its size against the device; one at
    /// a time.
    fn export(&mut self, r: ExportRequest) -> Result<()> {
        if self.export.is_some() {
            anyhow::bail!("an export is running already");
        }
        figure::check(&self.device, &r)?;
        self.export = Some(figure::start(&self.session, r)?);
        Ok(())
    }

    /// Reports a finished export; while one runs, the window repaints its
    /// progress line.
    fn poll_export(&mut self) {
        match self.export.take() {
            Some(j) if j.finished() => {
                match j.join() {
                    Ok(p) => self.panel.message = Some((format!("exported {}", p.display()), false)),
                    Err(e) => self.report(e),
                }
                // The panel shows the outcome on the next frame.
                self.window.request_redraw();
            }
            Some(j) => {
                self.export = Some(j);
                let t = Instant::now() + Duration::from_millis(200);
                self.wake_at = Some(self.wake_at.map_or(t, |w| w.min(t)));
            }
            None => {}
        }
    }

    fn apply(&mut self, a: Action) {
        let r = match a {
            Action::Event(e) => self.session.handle(&e),
            Action::SetObjects(ids, patch) => self.session.set_objects(&ids, &patch),
            Action::ResetSelected => self.session.reset_selected(),
            Action::Scene(settings) => {
                let samples = settings.display.samples;
                let r = self.session.set_scene_settings(settings);
                // The idle frame follows a sample count set in the panel.
                if let (Ok(()), Some(n)) = (&r, samples) {
                    self.still_samples = n;
                }
                r
            }
            Action::Save(p) => {
                self.save(&p);
                Ok(())
            }
            Action::Export(r) => self.export(r),
            Action::View(view) => {
                self.session.set_view(view);
                Ok(())
            }
            Action::Capture => {
                self.request_capture();
                Ok(())
            }
            Action::Autosave(restore) => {
                let offered = self.autosave.take();
                match offered {
                    Some((path, style)) if restore => self.session.restore(&style).map(|()| {
                        self.panel.message = Some((format!("restored {}", path.display()), false));
                    }),
                    _ => Ok(()),
                }
            }
        };
        if let Err(e) = r {
            self.report(e);
        }
        self.dirty = true;
    }

    /// One frame: the panel, the scene if it changed, then the window.
    fn redraw(&mut self) -> Result<()> {
        let started = Instant::now();
        let size = size_of(self.window.inner_size());
        self.presenter.resize(size);
        if self.presenter.minimised() {
            return Ok(());
        }
        let _frame = crate::trace::span("window frame");
        self.begin_capture();
        let ppp = self.window.scale_factor() as f32;
        let raw = self.egui_state.take_egui_input(&self.window);
        let mut actions = Vec::new();
        let info = PanelInfo {
            stats: &self.stats,
            device: &self.device.name,
            unsaved: self.unsaved(),
            exporting: self.export.as_ref().map(|j| j.line()),
            autosave: self.autosave.as_ref().map(|a| a.0.as_path()),
            can_capture: self.capture.available(),
        };
        let (session, panel_state, shown) = (&self.session, &mut self.panel, self.panel_shown);
        let prompt = self.prompt;
        let mut answer = None;
        // Drawn this frame, by the panel or the prompt (either may be absent).
        panel_state.widgets.clear();
        let full = self.egui.run_ui(raw, |ui| {
            if shown {
                egui::Panel::right("panel")
                    .resizable(false)
                    .exact_size(PANEL_POINTS)
                    .show(ui, |ui| actions = panel::show(ui, session, &info, panel_state));
            }
            if prompt {
                let path = panel_state.save_path.clone();
                answer = super::prompts::quit_prompt(ui.ctx(), &path, panel_state);
            }
        });
        self.egui_state
            .handle_platform_output(&self.window, full.platform_output);
        let acted = !actions.is_empty() || answer.is_some();
        if acted {
            let t = Instant::now();
            for a in actions {
                self.apply(a);
            }
            self.stats.edit_ms = Some(t.elapsed().as_secs_f64() * 1e3);
        }
        if let Some(c) = answer {
            self.answer_prompt(c);
        }

        let lay = layout(size, self.panel_shown, ppp);
        let extent = [lay.image[2], lay.image[3]];
        if lay.image != self.layout.image {
            self.translator
                .set_origin(DVec2::new(lay.image[0] as f64, lay.image[1] as f64));
            self.dirty = true;
        }
        self.layout = lay;
        let has_image = extent[0] > 0 && extent[1] > 0;
        // A size that was refused (it does not fit in GPU memory) is not
        // tried again until the window changes size; the previous size
        // stays, its image drawn clipped or with a margin.
        if has_image && extent != self.session.extent() && self.refused_extent != Some(extent) {
            match self.session.resize(extent) {
                Ok(()) => {
                    self.refused_extent = None;
                    self.output_last = Access::Nothing;
                }
                Err(e) => {
                    self.refused_extent = Some(extent);
                    self.report(e.context(format!(
                        "kept {}×{}",
                        self.session.extent()[0],
                        self.session.extent()[1]
                    )));
                }
            }
        }
        if has_image && self.dirty {
            self.session.drop_still();
            let out = self.session.render(FrameRequest::default())?;
            self.stats.passes = out.passes;
            self.stats.scene_frames += 1;
            self.dirty = false;
            self.still_due = (self.still_samples > 1).then(|| Instant::now() + STILL_AFTER);
        }
        let now = Instant::now();
        if has_image && self.still_due.is_some_and(|t| t <= now) && !self.translator.in_gesture() {
            self.still_due = None;
            match self.session.render_still(self.still_samples) {
                Ok(()) => self.output_last = Access::ComputeStorageWrite,
                Err(e) => {
                    // Shown once; the live frame stays.
                    self.still_samples = 1;
                    self.report(e);
                }
            }
        }
        // Picking renders too: whoever rendered last, the display pass
        // wrote the output since it was last shown.
        let rendered = self.session.stats().frames;
        if rendered != self.session_frames {
            self.session_frames = rendered;
            self.output_last = Access::ComputeStorageWrite;
        }

        let primitives = self.egui.tessellate(full.shapes, full.pixels_per_point);
        self.presenter.ui.upload(&full.textures_delta)?;
        let scene = (has_image && self.output_last != Access::Nothing).then(|| SceneImage {
            image: self.session.output(),
            at: [self.layout.image[0], self.layout.image[1]],
        });
        let drawn = self.presenter.draw(
            scene,
            UiFrame {
                primitives: &primitives,
                pixels_per_point: full.pixels_per_point,
            },
        )?;
        self.presenter.ui.free(&full.textures_delta)?;
        match drawn {
            Drawn::Presented { ui_ms } => {
                if has_image && self.output_last != Access::Nothing {
                    self.output_last = Access::TransferRead;
                }
                self.end_capture();
                self.stats.cpu_ms = started.elapsed().as_secs_f64() * 1e3;
                self.stats.presented(Instant::now(), ui_ms);
                if self.trace {
                    self.print_trace();
                }
            }
            // Made again, and drawn again at once.
            Drawn::OutOfDate => self.window.request_redraw(),
            Drawn::Minimised => {}
        }

        let delay = full
            .viewport_output
            .get(&egui::ViewportId::ROOT)
            .map_or(Duration::MAX, |v| v.repaint_delay);
        if acted || delay.is_zero() {
            self.window.request_redraw();
        } else if delay < Duration::from_secs(3600) {
            self.wake_at = Some(Instant::now() + delay);
        }
        if let Some(t) = self.still_due {
            self.wake_at = Some(self.wake_at.map_or(t, |w| w.min(t)));
        }
        self.poll_export();
        Ok(())
    }
}
