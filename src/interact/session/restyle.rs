//! Edits that reach past the selected objects: the contrast mode, which
//! re-chooses the initial levels of every object that still has them;
//! restoring an autosave; and checking a patch before it is made, so that
//! a panel can show the refusal beside the field that caused it.

use anyhow::{anyhow, bail, Result};

use super::window::check_scene_settings;
use super::Session;
use crate::interact::edits::{Edit, SceneSettings};
use crate::look::Contours;
use crate::look::ObjectStyle;
use crate::style::Style;
use crate::transfer::TransferFn;

impl Session {
    /// Every object's settings as `style` gives them before any edit: the
    /// loaded ones where their levels were chosen under `style`'s
    /// background and contrast mode, chosen again otherwise.
    pub(super) fn baseline(&self, style: &Style) -> Vec<ObjectStyle> {
        if (style.look.display.background, style.contrast) == self.loaded_for {
            self.loaded.clone()
        } else {
            style.per_object(&self.scene).unwrap_or_else(|_| self.loaded.clone())
        }
    }

    /// New settings for some objects and for the scene, as one undo step;
    /// on error nothing changes.
    fn edit_with_scene(
        &mut self,
        label: &str,
        objects: Vec<usize>,
        after: Vec<ObjectStyle>,
        scene: SceneSettings,
    ) -> Result<()> {
        check_scene_settings(&scene)?;
        self.cancel_gesture()?;
        let before_scene = self.scene_settings();
        let before: Vec<ObjectStyle> = objects.iter().map(|&k| self.per_object[k].clone()).collect();
        self.apply(&objects, &after)?;
        if let Err(e) = self.apply_scene(scene) {
            self.apply(&objects, &before)?;
            return Err(e);
        }
        self.history.push(Edit {
            label: label.into(),
            objects,
            before,
            after,
            scene: Some([before_scene, scene]),
        });
        Ok(())
    }

    /// A new contrast mode with the rest of `s`: objects whose levels are
    /// still the ones the old mode chose get the new mode's; levels set by
    /// a file or an edit stay. One undo step.
    pub(super) fn set_contrast(&mut self, s: SceneSettings) -> Result<()> {
        let old = self.baseline(&self.original);
        let mut next = self.original.clone();
        next.contrast = s.contrast;
        next.look.display = s.display;
        let new = next.per_object(&self.scene)?;
        let mut objects = Vec::new();
        let mut after = Vec::new();
        for (k, now) in self.per_object.iter().enumerate() {
            if now.levels == old[k].levels && new[k].levels != now.levels {
                objects.push(k);
                after.push(ObjectStyle {
                    levels: new[k].levels,
                    ..now.clone()
                });
            }
        }
        self.edit_with_scene("contrast", objects, after, s)
    }

    /// Takes every setting of `style` (an autosave of this scene's style):
    /// the objects', the scene's and the view, as one undo step.
    pub fn restore(&mut self, style: &Style) -> Result<()> {
        let target = style.per_object(&self.scene)?;
        let (objects, after): (Vec<usize>, Vec<ObjectStyle>) = target
            .into_iter()
            .enumerate()
            .filter(|(k, t)| *t != self.per_object[*k])
            .unzip();
        let look = &style.look;
        let scene = SceneSettings {
            edges: look.edges,
            unsharp: look.unsharp,
            display: look.display,
            contrast: style.contrast,
            transfer_texels: look.transfer_texels,
        };
        self.edit_with_scene("restore", objects, after, scene)?;
        if let Some(v) = style.view {
            self.set_view(v);
        }
        Ok(())
    }

    /// What `patch` would do to the selected objects, without doing it:
    /// the first refusal (a band length too fine for 32-bit floats, say).
    pub fn check_on_selection(&self, patch: &ObjectStyle) -> Result<()> {
        check_patch(patch)?;
        for &id in self.selection.ids() {
            let k = id as usize - 1;
            let obj = self
                .scene
                .objects
                .get(k)
                .ok_or_else(|| anyhow!("object id {id} is out of range"))?;
            let mut st = self.per_object[k].clone();
            st.overlay(patch);
            self.style.feature_set(&self.scene, obj, &st, 0)?;
        }
        Ok(())
    }
}

/// The ranges a style file allows, for a patch that did not come from one.
pub(super) fn check_patch(p: &ObjectStyle) -> Result<()> {
    match &p.transfer {
        Some(TransferFn::Curve { points, .. }) => {
            crate::transfer::check_curve(points).map_err(|m| anyhow!("transfer curve: {m}"))?
        }
        Some(TransferFn::Gray(g)) if !(0.0..=1.0).contains(g) => bail!("transfer gray {g} is outside [0, 1]"),
        Some(TransferFn::Image { samples, path }) if samples.len() < 2 => {
            bail!("transfer image {} has fewer than 2 samples", path.display())
        }
        Some(TransferFn::Colors(r)) => {
            crate::color_ramp::check_stops(&r.stops).map_err(|m| anyhow!("transfer colors: {m}"))?
        }
        _ => {}
    }
    if let Some(l) = p.levels {
        if !l.iter().all(|x| (0.0..=1.0).contains(x)) {
            bail!("levels {l:?} are outside [0, 1]");
        }
    }
    if let Some(b) = p.band_length {
        crate::math::metric::check_band_length(b)?;
    }
    if let Some(c) = p.contours {
        if !Contours::WIDTH_PX.contains(&c.width_px) {
            bail!(
                "contours.width_px: {} is out of range: expected {:?}",
                c.width_px,
                Contours::WIDTH_PX
            );
        }
        if !Contours::STRENGTH.contains(&c.strength) {
            bail!(
                "contours.strength: {} is out of range: expected {:?}",
                c.strength,
                Contours::STRENGTH
            );
        }
    }
    if let Some(Some(t)) = &p.texture {
        let max = crate::projected_texture::MAX_REPEAT;
        if !t.repeat.iter().all(|r| r.is_finite() && *r > 0.0 && *r <= max) {
            bail!(
                "texture.repeat: {:?} is out of range: expected 0 < repeat <= {max}",
                t.repeat
            );
        }
        if !(0.0..=1.0).contains(&t.mix) {
            bail!("texture.mix: {} is out of range: expected 0 <= mix <= 1", t.mix);
        }
    }
    Ok(())
}
