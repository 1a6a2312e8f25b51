//! What a window needs of a session besides events: rendering at a new
//! size, and the panel's edits that no gesture makes (resetting objects,
//! the scene-wide enhancement settings and colours). Each edit is one undo
//! step, like a gesture's.

use anyhow::{bail, Context, Result};

use super::Session;
use crate::gpu::Image;
use crate::interact::edits::{Edit, SceneSettings};
use crate::look::ObjectStyle;
use crate::render::{FrameRequest, RenderSettings, Renderer};

impl Session {
    /// Draws the current state with `samples` per pixel, in a renderer of
    /// its own that [`Session::output`] then shows: what an idle window
    /// draws, the image `projtex render --style` makes of the saved style.
    /// Live edits and picking keep the one-sample renderer; the next
    /// change drops this one ([`Session::drop_still`]).
    pub fn render_still(&mut self, samples: u32) -> Result<()> {
        let settings = RenderSettings {
            samples,
            ..self.settings.clone()
        };
        let mut r = Renderer::new(&self.device, &self.scene, &self.resolved, &self.style.look, settings)
            .context("setting up the anti-aliased frame")?;
        r.render(&self.scene, &self.camera, FrameRequest::default())?;
        self.still = Some(r);
        Ok(())
    }

    /// Back to the live frame. A window's frames in flight may still read
    /// the anti-aliased output: the device's deletion queue keeps it until
    /// they are done (src/gpu/lifetime.rs).
    pub fn drop_still(&mut self) {
        self.still = None;
    }

    pub fn has_still(&self) -> bool {
        self.still.is_some()
    }

    /// The image a window shows: the anti-aliased frame where there is one.
    pub fn output(&self) -> &Image {
        self.still.as_ref().unwrap_or(&self.renderer).output()
    }

    /// Gives every selected object back the settings it was loaded with,
    /// as one undo step.
    pub fn reset_selected(&mut self) -> Result<()> {
        if self.selection.is_empty() {
            bail!("nothing is selected");
        }
        self.cancel_gesture()?;
        let objects: Vec<usize> = self.selection.ids().iter().map(|&id| id as usize - 1).collect();
        let before: Vec<ObjectStyle> = objects.iter().map(|&k| self.per_object[k].clone()).collect();
        let base = self.baseline(&self.original);
        let after: Vec<ObjectStyle> = objects.iter().map(|&k| base[k].clone()).collect();
        self.apply(&objects, &after)?;
        self.history.push(Edit {
            label: "reset".into(),
            objects,
            before,
            after,
            scene: None,
        });
        Ok(())
    }

    /// Renders at a new size from now on (a window was resized): the
    /// G-buffer and enhancement targets are made again at that size, from
    /// the current feature sets, which are not recomputed. The camera keeps
    /// its position; its aspect follows the new size.
    pub fn resize(&mut self, extent: [u32; 2]) -> Result<()> {
        if extent == self.settings.extent {
            return Ok(());
        }
        self.cancel_gesture()?;
        self.still = None;
        let settings = RenderSettings {
            extent,
            ..self.settings.clone()
        };
        let renderer = Renderer::new(
            &self.device,
            &self.scene,
            &self.resolved,
            &self.style.look,
            settings.clone(),
        )
        .context("setting up the renderer at the new size")?;
        // Transfer layers that edits filled are in `resolved` and were
        // uploaded by the new renderer with the rest.
        self.replace_renderer(renderer);
        self.settings = settings;
        // A view's zoom is relative to the fit at its aspect: the same
        // camera at the new aspect is another view.
        self.set_camera(self.camera);
        Ok(())
    }

    /// The enhancement settings and display colours in use.
    pub fn scene_settings(&self) -> SceneSettings {
        SceneSettings {
            edges: self.style.look.edges,
            unsharp: self.style.look.unsharp,
            display: self.style.look.display,
            contrast: self.style.contrast,
            transfer_texels: self.style.look.transfer_texels,
        }
    }

    /// New enhancement settings and display colours, as one undo step.
    /// They are fixed in the renderer's passes, so it is made again (with
    /// the current feature sets); saving writes them.
    pub fn set_scene_settings(&mut self, s: SceneSettings) -> Result<()> {
        check_scene_settings(&s)?;
        if s.contrast != self.style.contrast {
            return self.set_contrast(s);
        }
        self.cancel_gesture()?;
        let before = self.scene_settings();
        self.apply_scene(s)?;
        self.history.push(Edit {
            label: "scene settings".into(),
            objects: Vec::new(),
            before: Vec::new(),
            after: Vec::new(),
            scene: Some([before, s]),
        });
        Ok(())
    }

    pub(super) fn apply_scene(&mut self, s: SceneSettings) -> Result<()> {
        if s == self.scene_settings() {
            return Ok(());
        }
        let mut style = self.style.clone();
        (style.look.edges, style.look.unsharp, style.look.display) = (s.edges, s.unsharp, s.display);
        (style.contrast, style.look.transfer_texels) = (s.contrast, s.transfer_texels);
        let renderer = Renderer::new(
            &self.device,
            &self.scene,
            &self.resolved,
            &style.look,
            self.settings.clone(),
        )
        .context("setting up the renderer for the new scene settings")?;
        self.replace_renderer(renderer);
        self.style = style;
        let o = &mut self.original;
        (o.look.edges, o.look.unsharp, o.look.display) = (s.edges, s.unsharp, s.display);
        (o.contrast, o.look.transfer_texels) = (s.contrast, s.transfer_texels);
        Ok(())
    }

    fn replace_renderer(&mut self, renderer: Renderer) {
        let old = std::mem::replace(&mut self.renderer, renderer).upload_stats();
        self.retired.geometry_bytes += old.geometry_bytes;
        self.retired.transfer_bytes += old.transfer_bytes;
        self.stats.renderers_built += 1;
        self.ids_stale = true;
    }
}

/// The ranges a style file allows for the scene-wide settings.
pub(super) fn check_scene_settings(s: &SceneSettings) -> Result<()> {
    if !crate::look::Look::TRANSFER_TEXELS.contains(&s.transfer_texels) {
        bail!(
            "transfer_texels: {} is out of range: expected {:?}",
            s.transfer_texels,
            crate::look::Look::TRANSFER_TEXELS
        );
    }
    if let Some(n) = s.display.samples {
        if !crate::render::settings::SAMPLE_COUNTS.contains(&n) {
            bail!(
                "display.samples: {n} is not one of {:?}",
                crate::render::settings::SAMPLE_COUNTS
            );
        }
    }
    let e = &s.edges;
    let u = &s.unsharp;
    let checks = [
        ("edges.normal_threshold", e.normal_threshold, 0.0, 2.0),
        ("edges.depth_threshold", e.depth_threshold, 0.0, f64::MAX),
        ("edges.strength", e.strength, 0.0, 1.0),
        ("unsharp.sigma", u.sigma, 0.5, 16.0),
        ("unsharp.lambda", u.lambda, 0.0, 1e6),
    ];
    for (name, v, lo, hi) in checks {
        if !(v.is_finite() && (lo..=hi).contains(&v)) {
            bail!("{name}: {v} is out of range: expected {lo}..={hi}");
        }
    }
    for (name, c) in [("background", s.display.background), ("highlight", s.display.highlight)] {
        if !c.iter().all(|x| (0.0..=1.0).contains(x)) {
            bail!("display.{name}: {c:?} is outside [0, 1]");
        }
    }
    Ok(())
}
