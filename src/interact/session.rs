//! A session: one scene, its style and feature sets, a camera, a selection
//! and a live renderer, driven by [`Session::handle`]. A window and the
//! replay scripts feed it the same events.
//!
//! Gestures (left button unless stated):
//! - double click on an object: toggle it in the selection (the object
//!   added becomes the reference); on empty canvas: clear the selection;
//! - press on a selected object: it becomes the reference. Released
//!   without moving (a click) on the object that already was the reference,
//!   in anchor mode: the anchor is centred under the cursor. Dragged: the
//!   current mode's manipulation, for every selected object, one undo step;
//! - drag from anywhere else: a selection stroke with the current tool
//!   (box, circle, lasso); no modifier replaces the selection, Shift adds,
//!   Ctrl removes;
//! - right drag: orbit; middle drag: pan; wheel: zoom;
//! - keys: `a`, `s`, `d`, `p` pick the anchor, scale, direction and
//!   projector modes; `b`, `c`, `l` the box, circle and lasso tools; `f`
//!   fits the view; `o` switches between perspective and orthographic,
//!   keeping the framing; `1` to `9` snap to the named views in
//!   [`NAMED_VIEW_KEYS`]' order (front, back, right, left, top, bottom,
//!   iso, dimetric, trimetric); Ctrl+Z undoes, Ctrl+Y and Ctrl+Shift+Z
//!   redo; Escape cancels a drag.
//!
//! Edits touch only the edited objects' feature sets: their push
//! constants are recomputed on the CPU, and a new curve or image goes into
//! one free layer of the transfer array, the only upload an edit makes. The
//! renderer is built with [`SPARE_TRANSFER_LAYERS`] unused layers for that;
//! only when all are in use is it rebuilt (counted in [`SessionStats`]).

use std::path::Path;
use std::sync::Arc;

use anyhow::{anyhow, bail, Context, Result};
use glam::{DVec2, DVec3};

use super::camera_control::{self, project};
use super::edits::{compact, Edit, History, Placement, TransferSlots};
use super::events::{Button, Event, Key, Modifiers, Step};
use super::manipulation::Mode;
use super::picking;
use super::selection::{SelectionSet, StrokeTool};
use crate::app::{RenderJob, RenderReport};
use crate::camera::Camera;
use crate::framing::{NamedView, ViewSpec};
use crate::gpu::{Device, Instance, ValidationLog};
use crate::look::{ObjectStyle, Resolved};
use crate::render::renderer::UploadStats;
use crate::render::settings::{CurveEval, OmegaEval};
use crate::render::{FrameOutput, FrameRequest, RenderSettings, Renderer};
use crate::scene::Bounds;
use crate::scene::Scene;
use crate::style::{Selector, Style};
use crate::timing::FrameSeries;
use crate::transfer::{Interpolation, TransferFn};
use restyle::check_patch;

mod gestures;

use gestures::Gesture;
pub use gestures::{Trace, CLICK_SLOP_PX, ORBIT_DEG_PER_PX};
mod restyle;
mod window;

/// Unused transfer-array layers a session's renderer is built with.
pub const SPARE_TRANSFER_LAYERS: usize = 4;
/// Zoom factor per wheel notch.
pub const WHEEL_ZOOM: f64 = 1.2;

/// What a session has cost the GPU, over every renderer it built.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct SessionStats {
    pub renderers_built: u32,
    pub geometry_bytes: u64,
    pub transfer_bytes: u64,
    pub frames: u64,
}

pub struct Session {
    scene: Scene,
    /// The style as loaded (saved edits start from it).
    original: Style,
    /// The style rendered: the original with the job's switches applied.
    style: Style,
    loaded: Vec<ObjectStyle>,
    /// The background and contrast mode `loaded` was chosen under.
    loaded_for: ([f64; 3], crate::style::Contrast),
    per_object: Vec<ObjectStyle>,
    resolved: Resolved,
    slots: TransferSlots,
    camera: Camera,
    /// What `camera` came from (see [`Session::set_view`]).
    view: ViewSpec,
    /// The scene's framing bounds, made once: every camera move fits to
    /// them.
    bounds: Bounds,
    selection: SelectionSet,
    mode: Mode,
    tool: StrokeTool,
    gesture: Option<(Button, Gesture)>,
    trace: Option<Trace>,
    history: History,
    ids_stale: bool,
    stats: SessionStats,
    retired: UploadStats,
    settings: RenderSettings,
    validation: Option<Arc<ValidationLog>>,
    renderer: Renderer,
    /// The current state anti-aliased, where a window asked for it (see
    /// [`Session::render_still`]); dropped by any change.
    still: Option<Renderer>,
    device: Arc<Device>,
}

/// The placeholder in spare layers: the identity, never shown.
fn spare_transfer() -> TransferFn {
    TransferFn::Curve {
        points: vec![[0.0, 0.0], [1.0, 1.0]],
        interpolation: Interpolation::Linear,
    }
}

/// Feature sets for per-object settings, transfer functions deduplicated in
/// order of first use (as `Style::resolve`), then the spare layers.
fn resolve_with_spares(style: &Style, scene: &Scene, per_object: &[ObjectStyle]) -> Result<(Resolved, TransferSlots)> {
    let mut transfers: Vec<TransferFn> = Vec::new();
    let mut features = Vec::with_capacity(per_object.len());
    for (obj, st) in scene.objects.iter().zip(per_object) {
        let t = st.transfer.clone().unwrap_or(TransferFn::None);
        let k = transfers.iter().position(|x| *x == t).unwrap_or_else(|| {
            transfers.push(t);
            transfers.len() - 1
        });
        features.push(style.feature_set(scene, obj, st, k)?);
    }
    transfers.extend((0..SPARE_TRANSFER_LAYERS).map(|_| spare_transfer()));
    let slots = TransferSlots::new(transfers.iter().map(TransferFn::needs_texture).collect());
    Ok((Resolved { features, transfers }, slots))
}

impl Session {
    /// Starts a session on its own device. From `job` it takes the render
    /// settings (one sample per pixel, ω in the shader, baked curves: what
    /// live edits and picking need), the camera or orbit, the enhancement
    /// switches, validation, the device and an initial selection.
    pub fn new(scene: Scene, style: Style, job: &RenderJob) -> Result<Self> {
        let instance = Instance::new(job.validate)?;
        let validation = job.validate.then(|| instance.log.clone());
        let device = Device::new(instance, job.device.as_deref())?;
        Self::with_device(device, validation, scene, style, job)
    }

    /// Like [`Session::new`], on a device the caller made (a window shares
    /// its device with the session); `job.validate` and `job.device` are
    /// the caller's business then, and `validation` is the log to report.
    pub fn with_device(
        device: Arc<Device>,
        validation: Option<Arc<ValidationLog>>,
        scene: Scene,
        style: Style,
        job: &RenderJob,
    ) -> Result<Self> {
        let s = &job.settings;
        if job.samples.unwrap_or(s.samples) != 1 {
            bail!(
                "interaction reads the object-id target, which multisampling makes unreadable: use 1 sample per pixel"
            );
        }
        if s.omega != OmegaEval::Shader || s.curves != CurveEval::Baked {
            bail!("interaction edits need ω evaluated in the shader and baked curves");
        }
        let original = style.clone();
        let mut style = style;
        if job.no_edges {
            style.look.edges.enabled = false;
        }
        if job.no_unsharp {
            style.look.unsharp.enabled = false;
        }
        if job.transparent {
            style.look.display.transparent = true;
        }
        let loaded = style.per_object(&scene)?;
        let loaded_for = (style.look.display.background, style.contrast);
        let (resolved, slots) = resolve_with_spares(&style, &scene, &loaded)?;
        let mut selection = SelectionSet::default();
        check_ids(&scene, &job.selection.ids, "--highlight")?;
        selection.replace(&job.selection.ids, job.selection.reference);
        let camera = crate::app::initial_camera(&scene, &style, job);
        let bounds = scene.bounds();
        let view = match job.camera {
            Some(c) => ViewSpec::of_camera(&c, &bounds, s.extent[0] as f64 / s.extent[1].max(1) as f64),
            None => crate::app::view_of(&style, job),
        };
        let settings = RenderSettings {
            selection: selection.to_display(),
            label_objects: validation.is_some() || s.label_objects,
            ..s.clone()
        };
        let renderer = Renderer::new(&device, &scene, &resolved, &style.look, settings.clone())
            .context("setting up the renderer")?;
        Ok(Self {
            scene,
            original,
            style,
            per_object: loaded.clone(),
            loaded_for,
            loaded,
            resolved,
            slots,
            camera,
            view,
            bounds,
            selection,
            mode: Mode::default(),
            tool: StrokeTool::default(),
            gesture: None,
            trace: None,
            history: History::default(),
            ids_stale: true,
            stats: SessionStats {
                renderers_built: 1,
                ..SessionStats::default()
            },
            retired: UploadStats::default(),
            settings,
            validation,
            renderer,
            still: None,
            device,
        })
    }

    pub fn scene(&self) -> &Scene {
        &self.scene
    }

    /// The live feature sets. Their transfer list also holds the spare
    /// layers; [`Session::feature_sets`] gives the plain form.
    pub fn resolved(&self) -> &Resolved {
        &self.resolved
    }

    /// The feature sets as `Style::resolve` would give them for the edited
    /// style: only the transfer functions in use.
    pub fn feature_sets(&self) -> Resolved {
        compact(&self.resolved)
    }

    pub fn object_styles(&self) -> &[ObjectStyle] {
        &self.per_object
    }

    pub fn camera(&self) -> &Camera {
        &self.camera
    }

    pub fn set_camera(&mut self, camera: Camera) {
        self.camera = Camera {
            depth: self.settings.depth,
            ..camera
        };
        self.view = ViewSpec::of_camera(&self.camera, &self.bounds, self.aspect());
        self.ids_stale = true;
    }

    /// The view the camera came from, as Save writes it.
    pub fn view(&self) -> ViewSpec {
        self.view
    }

    /// Moves the camera to a view. The camera is always the one this view
    /// gives, so that `render --style` with the saved view draws the same
    /// image.
    pub fn set_view(&mut self, view: ViewSpec) {
        self.view = view;
        self.camera = view.camera(&self.bounds, self.aspect(), self.settings.depth);
        self.ids_stale = true;
    }

    fn aspect(&self) -> f64 {
        let [w, h] = self.settings.extent;
        w as f64 / h.max(1) as f64
    }

    pub fn extent(&self) -> [u32; 2] {
        self.settings.extent
    }

    pub fn selection(&self) -> &SelectionSet {
        &self.selection
    }

    pub fn mode(&self) -> Mode {
        self.mode
    }

    pub fn tool(&self) -> StrokeTool {
        self.tool
    }

    pub fn history(&self) -> &History {
        &self.history
    }

    pub fn last_trace(&self) -> Option<&Trace> {
        self.trace.as_ref()
    }

    pub fn renderer(&self) -> &Renderer {
        &self.renderer
    }

    pub fn validation(&self) -> Option<&Arc<ValidationLog>> {
        self.validation.as_ref()
    }

    pub fn device(&self) -> &Arc<Device> {
        &self.device
    }

    pub fn stats(&self) -> SessionStats {
        let live = self.renderer.upload_stats();
        SessionStats {
            geometry_bytes: self.retired.geometry_bytes + live.geometry_bytes,
            transfer_bytes: self.retired.transfer_bytes + live.transfer_bytes,
            ..self.stats
        }
    }

    /// The pixel position of a world point in the current view.
    pub fn project(&self, world: DVec3) -> Option<DVec2> {
        project(&self.camera, self.settings.extent, world)
    }

    /// Renders a frame of the current state.
    pub fn render(&mut self, req: FrameRequest) -> Result<FrameOutput> {
        let out = self
            .renderer
            .render(&self.scene, &self.camera, req)
            .context("rendering a frame")?;
        self.ids_stale = false;
        self.stats.frames += 1;
        Ok(out)
    }

    pub fn screenshot(&mut self) -> Result<image::RgbaImage> {
        let req = FrameRequest {
            output: true,
            ..FrameRequest::default()
        };
        self.render(req)?.image.context("the frame reads its output back")
    }

    /// The object under a pixel position in the current view, from the
    /// object-id target (a frame is rendered first if the view changed).
    pub fn pick(&mut self, pos: DVec2) -> Result<Option<u32>> {
        if self.ids_stale {
            self.render(FrameRequest::default())?;
        }
        Ok(picking::pick(&mut self.renderer, pos)?)
    }

    /// The projected centre of every shown object's bounding volume.
    pub fn projected_centres(&self) -> Vec<(u32, Option<DVec2>)> {
        self.scene
            .objects
            .iter()
            .zip(&self.resolved.features)
            .filter(|(_, f)| f.visible)
            .map(|(o, _)| (o.id, self.project(o.obb.centre)))
            .collect()
    }

    /// Handles one event. Errors leave the session usable: a failed edit
    /// changes nothing.
    pub fn handle(&mut self, event: &Event) -> Result<()> {
        match event {
            Event::MouseDown { pos, button, modifiers } => self.mouse_down(*pos, *button, *modifiers),
            Event::MouseMove { pos, .. } => self.mouse_move(*pos),
            Event::MouseUp { pos, button, .. } => self.mouse_up(*pos, *button),
            Event::DoubleClick { pos, button, .. } => match button {
                Button::Left => self.double_click(*pos),
                _ => Ok(()),
            },
            Event::Wheel { delta, .. } => {
                self.move_camera(camera_control::zoom(&self.camera, WHEEL_ZOOM.powf(*delta)));
                Ok(())
            }
            Event::Key { key, modifiers } => self.key(*key, *modifiers),
            Event::Step(s) => self.step(s),
        }
    }

    /// A gesture's camera, as the view that gives it.
    fn move_camera(&mut self, cam: Camera) {
        self.set_view(ViewSpec::of_camera(&cam, &self.bounds, self.aspect()));
    }

    fn key(&mut self, key: Key, m: Modifiers) -> Result<()> {
        match key {
            Key::Char('z') if m.ctrl && m.shift => self.redo(),
            Key::Char('z') if m.ctrl => self.undo(),
            Key::Char('y') if m.ctrl => self.redo(),
            Key::Char(c) if !m.ctrl && !m.alt => {
                match c {
                    'a' => self.mode = Mode::Anchor,
                    's' => self.mode = Mode::Scale,
                    'd' => self.mode = Mode::Direction,
                    'p' => self.mode = Mode::Projector,
                    'b' => self.tool = StrokeTool::Box,
                    'c' => self.tool = StrokeTool::Circle,
                    'l' => self.tool = StrokeTool::Lasso,
                    'f' => return self.step(&Step::Fit),
                    // The projection switches with the framing kept.
                    'o' => {
                        let ortho = !self.camera.is_orthographic();
                        self.move_camera(self.camera.with_projection(ortho));
                    }
                    '1'..='9' => {
                        let v = NAMED_VIEW_KEYS[c as usize - '1' as usize];
                        self.set_view(self.view.overridden(Some(v.orbit()), None));
                    }
                    _ => {}
                }
                Ok(())
            }
            Key::Escape => self.cancel_gesture(),
            _ => Ok(()),
        }
    }

    fn step(&mut self, s: &Step) -> Result<()> {
        match s {
            Step::Set { patch } => self.set_selected(patch),
            Step::Select { ids, names, reference } => {
                let mut all = ids.clone();
                for n in names {
                    let found: Vec<u32> = self
                        .scene
                        .objects
                        .iter()
                        .filter(|o| &o.name == n)
                        .map(|o| o.id)
                        .collect();
                    if found.is_empty() {
                        bail!("no object named {n:?} in scene {:?}", self.scene.name);
                    }
                    all.extend(found);
                }
                check_ids(&self.scene, &all, "select")?;
                if let Some(r) = reference {
                    if !all.contains(r) {
                        bail!("the reference object {r} is not among the selected ids {all:?}");
                    }
                }
                self.cancel_gesture()?;
                self.selection.replace(&all, *reference);
                self.selection_changed()
            }
            Step::Mode(m) => {
                self.mode = *m;
                Ok(())
            }
            Step::Tool(t) => {
                self.tool = *t;
                Ok(())
            }
            Step::Orbit { yaw_deg, pitch_deg } => {
                self.move_camera(camera_control::orbit(
                    &self.camera,
                    yaw_deg.to_radians(),
                    pitch_deg.to_radians(),
                ));
                Ok(())
            }
            Step::Pan { dx, dy } => {
                self.move_camera(camera_control::pan(
                    &self.camera,
                    self.settings.extent,
                    DVec2::new(*dx, *dy),
                ));
                Ok(())
            }
            Step::Zoom { factor } => {
                if !(factor.is_finite() && *factor > 0.0) {
                    bail!("zoom factor {factor} is out of range: expected a finite value > 0");
                }
                self.move_camera(camera_control::zoom(&self.camera, *factor));
                Ok(())
            }
            Step::Fit => {
                let shown: Vec<bool> = self.resolved.features.iter().map(|f| f.visible).collect();
                let fitted = camera_control::fit(&self.scene, &shown, &self.camera, self.settings.extent);
                self.move_camera(fitted);
                Ok(())
            }
            Step::Camera(orbit) => {
                self.set_view(self.view.overridden(Some(*orbit), None));
                Ok(())
            }
            Step::Undo => self.undo(),
            Step::Redo => self.redo(),
        }
    }

    /// Applies a patch to every selected object, as one undo step.
    pub fn set_selected(&mut self, patch: &ObjectStyle) -> Result<()> {
        if self.selection.is_empty() {
            bail!("nothing is selected");
        }
        let ids = self.selection.ids().to_vec();
        self.set_objects(&ids, patch)
    }

    /// Applies a patch to the objects with these ids, as one undo step (a
    /// widget's edit of objects it names, e.g. a visibility toggle).
    pub fn set_objects(&mut self, ids: &[u32], patch: &ObjectStyle) -> Result<()> {
        check_ids(&self.scene, ids, "set")?;
        check_patch(patch)?;
        self.cancel_gesture()?;
        let objects: Vec<usize> = ids.iter().map(|&id| id as usize - 1).collect();
        let before: Vec<ObjectStyle> = objects.iter().map(|&k| self.per_object[k].clone()).collect();
        let after: Vec<ObjectStyle> = before
            .iter()
            .map(|b| {
                let mut a = b.clone();
                a.overlay(patch);
                a
            })
            .collect();
        self.apply(&objects, &after)?;
        self.history.push(Edit {
            label: "set".into(),
            objects,
            before,
            after,
            scene: None,
        });
        Ok(())
    }

    pub fn undo(&mut self) -> Result<()> {
        self.cancel_gesture()?;
        if let Some(e) = self.history.undo() {
            self.apply(&e.objects, &e.after)?;
            if let Some([_, after]) = e.scene {
                self.apply_scene(after)?;
            }
        }
        Ok(())
    }

    pub fn redo(&mut self) -> Result<()> {
        self.cancel_gesture()?;
        if let Some(e) = self.history.redo() {
            self.apply(&e.objects, &e.after)?;
            if let Some([_, after]) = e.scene {
                self.apply_scene(after)?;
            }
        }
        Ok(())
    }

    fn selection_changed(&mut self) -> Result<()> {
        self.renderer
            .set_selection(&self.style.look.display, &self.selection.to_display())?;
        self.settings.selection = self.selection.to_display();
        Ok(())
    }

    /// Gives `objects` (scene indices) new settings: their feature sets are
    /// recomputed, new curves or images take a free layer (one upload
    /// each), and their push constants are rewritten. Nothing else changes;
    /// on error nothing changes at all.
    fn apply(&mut self, objects: &[usize], styles: &[ObjectStyle]) -> Result<()> {
        let mut features = Vec::with_capacity(objects.len());
        for (&k, st) in objects.iter().zip(styles) {
            let obj = self
                .scene
                .objects
                .get(k)
                .ok_or_else(|| anyhow!("object index {k} is out of range"))?;
            features.push(self.style.feature_set(&self.scene, obj, st, 0)?);
        }
        let mut in_use = vec![false; self.resolved.transfers.len()];
        for (k, f) in self.resolved.features.iter().enumerate() {
            if !objects.contains(&k) {
                in_use[f.transfer] = true;
            }
        }
        // A shading model without a pipeline in this renderer needs a new
        // renderer (its pipeline, and maybe normals or a colour target), as
        // do contour lines, ramps or the paper's listing where none was
        // built in, and a new projected texture (the texture array holds
        // the images the renderer was built with).
        let none = TransferFn::None;
        if features
            .iter()
            .zip(objects)
            .zip(styles)
            .any(|((f, &k), st)| !self.renderer.can_take(k, f, st.transfer.as_ref().unwrap_or(&none)))
        {
            for (&k, st) in objects.iter().zip(styles) {
                self.per_object[k] = st.clone();
            }
            return self.rebuild();
        }
        let mut transfers = self.resolved.transfers.clone();
        let mut slots = self.slots.clone();
        let mut uploads = Vec::new();
        for (f, st) in features.iter_mut().zip(styles) {
            let t = st.transfer.clone().unwrap_or(TransferFn::None);
            let Some(place) = slots.place(&mut transfers, &t, &in_use) else {
                // Every layer is in use: start over with fresh spares.
                for (&k, st) in objects.iter().zip(styles) {
                    self.per_object[k] = st.clone();
                }
                return self.rebuild();
            };
            in_use.resize(transfers.len(), false);
            in_use[place.index()] = true;
            if let Placement::Replaced(i) = place {
                uploads.push(i);
            }
            f.transfer = place.index();
        }
        for &i in &uploads {
            self.renderer.update_transfer(i, &transfers[i])?;
        }
        let mut shown_changed = false;
        for ((&k, st), f) in objects.iter().zip(styles).zip(features) {
            shown_changed |= self.resolved.features[k].visible != f.visible;
            self.per_object[k] = st.clone();
            self.resolved.features[k] = f;
        }
        self.resolved.transfers = transfers;
        self.slots = slots;
        self.renderer.update_features(&self.scene, &self.resolved, objects)?;
        if shown_changed {
            self.ids_stale = true;
        }
        Ok(())
    }

    /// A new renderer for the current settings: the fallback when every
    /// transfer layer is taken, or an edit asks for a shading model the
    /// renderer has no pipeline for.
    fn rebuild(&mut self) -> Result<()> {
        let (resolved, slots) = resolve_with_spares(&self.style, &self.scene, &self.per_object)?;
        let renderer = Renderer::new(
            &self.device,
            &self.scene,
            &resolved,
            &self.style.look,
            self.settings.clone(),
        )?;
        let old = std::mem::replace(&mut self.renderer, renderer).upload_stats();
        self.retired.geometry_bytes += old.geometry_bytes;
        self.retired.transfer_bytes += old.transfer_bytes;
        self.stats.renderers_built += 1;
        self.resolved = resolved;
        self.slots = slots;
        self.ids_stale = true;
        log::info!("rebuilt the renderer (transfer layers used up, or a new shading model)");
        Ok(())
    }

    /// The edited style: the loaded one plus, for every object whose
    /// settings changed, an override by index with all of its settings.
    pub fn edited_style(&self) -> Style {
        let mut s = self.original.clone();
        s.view = Some(self.view);
        // Levels that no file sets are chosen against the background, so a
        // new background gives the saved file other levels than the session
        // shows; those objects are written as overrides too.
        let baseline = self.baseline(&s);
        for (k, (now, was)) in self.per_object.iter().zip(&baseline).enumerate() {
            if now != was {
                let path = format!("objects[{}]", s.overrides.len());
                s.overrides.push((Selector::Index(k), now.clone(), path));
            }
        }
        s
    }

    /// Saves the edited style as JSON, atomically (temporary file, fsync,
    /// rename).
    pub fn save_style(&self, path: &Path) -> Result<()> {
        let text = self.style_text(path);
        crate::output::write_atomic(path, text.as_bytes()).with_context(|| format!("cannot write {}", path.display()))
    }

    /// The edited style as JSON for a file at `path`: its transfer and
    /// texture images named relative to `path`'s folder where they lie in it.
    pub fn style_text(&self, path: &Path) -> String {
        let mut style = self.edited_style();
        // Transfer images are read relative to the style, inside its folder.
        let dir = path.parent().unwrap_or(Path::new(""));
        let patches = std::iter::once(&mut style.defaults).chain(style.overrides.iter_mut().map(|o| &mut o.1));
        for p in patches {
            if let Some(t) = p.transfer.as_mut() {
                *t = t.relative_to(dir);
            }
            if let Some(Some(t)) = p.texture.as_mut() {
                *t = Arc::new(t.relative_to(dir));
            }
        }
        style.to_json_text()
    }

    /// Renders the final frames (as `app::render` does) and shuts the device
    /// down, so that validation counts include leaks.
    pub fn finish(mut self, frames: u32, warmup: u32, read_gbuffer: bool) -> Result<RenderReport> {
        self.cancel_gesture()?;
        self.still = None;
        let total = frames.max(1) + warmup;
        let mut series = FrameSeries::default();
        for k in 0..total {
            let final_frame = k + 1 == total;
            let out = self.render(FrameRequest {
                output: final_frame,
                gbuffer: read_gbuffer && final_frame,
                enhance: false,
            })?;
            series.push(out, k >= warmup);
        }
        let (passes, gpu_frame_ms, record_ms, frame_ms, last) = series.finish();
        let images = self.renderer.image_names();
        let buffers = self.renderer.feature_buffer_names();
        let origin = self.renderer.origin();
        let resolved = self.feature_sets();
        let Session {
            scene,
            camera,
            validation,
            renderer,
            device,
            ..
        } = self;
        let vertex_normals = renderer.vertex_normals();
        drop(renderer);
        let (dev_name, driver) = (device.name.clone(), device.driver.clone());
        drop(device);
        Ok(RenderReport {
            scene,
            resolved,
            camera,
            image: last.image.context("the last frame reads the output back")?,
            gbuffer: last.gbuffer,
            enhance: None,
            origin,
            vertex_normals,
            passes,
            statistics: None,
            gpu_frame_ms,
            record_ms,
            frame_ms,
            images,
            buffers,
            device: dev_name,
            driver,
            validation,
        })
    }
}

/// What the style reader checks and the feature-set resolution does not
/// (a patch built in code skips the reader).
/// The named view each of the keys 1 to 9 snaps to.
pub const NAMED_VIEW_KEYS: [NamedView; 9] = [
    NamedView::Front,
    NamedView::Back,
    NamedView::Right,
    NamedView::Left,
    NamedView::Top,
    NamedView::Bottom,
    NamedView::Iso,
    NamedView::Dimetric,
    NamedView::Trimetric,
];

fn check_ids(scene: &Scene, ids: &[u32], what: &str) -> Result<()> {
    for (k, &id) in ids.iter().enumerate() {
        if id == 0 || id as usize > scene.objects.len() {
            bail!(
                "{what}: object id {id} (entry {k}) is out of range: the scene has ids 1..={}",
                scene.objects.len()
            );
        }
    }
    Ok(())
}
