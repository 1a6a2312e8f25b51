//! Interaction support for the renderer (src/interact): live feature-set
//! edits, a run-time selection, object-id picking and upload counters. The
//! frame itself (`super`) depends on none of it.

use super::*;

/// Bytes a renderer has copied to the GPU for scene data since it was built.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct UploadStats {
    /// Vertex and index buffers: uploaded once, when the renderer is built.
    pub geometry_bytes: u64,
    /// Transfer-function layers: all at creation, one per curve edit after.
    pub transfer_bytes: u64,
    /// Object records fed indirectly: all at creation, one per edit after.
    pub record_bytes: u64,
    /// Indirect commands: all at creation, an object's per visibility
    /// change, all per change of a shading model.
    pub command_bytes: u64,
}

impl Renderer {
    /// Recomputes the push constants and visibility of `objects` (indices
    /// into the scene) from `resolved`. CPU only: M_id and the gradient live
    /// in push constants. A texture transfer function must sit at an index
    /// that already has a layer (see [`Renderer::update_transfer`]); `none`
    /// and `gray` need none, at any index.
    pub fn update_features(&mut self, scene: &Scene, resolved: &Resolved, objects: &[usize]) -> Result<(), GpuError> {
        use crate::render::settings::{CurveEval, OmegaEval};
        if self.settings.omega != OmegaEval::Shader || self.settings.curves != CurveEval::Baked {
            return Err(GpuError::NotBuilt(
                "ω evaluated in the shader and baked curves, which live feature edits need",
            ));
        }
        let mut reordered = false;
        for &k in objects {
            let (Some(obj), Some(f)) = (scene.objects.get(k), resolved.features.get(k)) else {
                return Err(GpuError::OutOfRange {
                    what: "object index",
                    index: k as u64,
                    count: scene.objects.len() as u64,
                });
            };
            if f.gradient.formula == Formula::PaperListing && !self.paper_listing {
                return Err(GpuError::NotBuilt("the paper's listing in its G-buffer shader").for_object(k));
            }
            let t = resolved.transfers.get(f.transfer).ok_or_else(|| {
                GpuError::OutOfRange {
                    what: "transfer function",
                    index: f.transfer as u64,
                    count: resolved.transfers.len() as u64,
                }
                .for_object(k)
            })?;
            let layer = || {
                self.plan
                    .transfer_layers
                    .get(f.transfer)
                    .copied()
                    .flatten()
                    .ok_or_else(|| GpuError::NoTextureLayer(f.transfer).for_object(k))
            };
            let mode = match t {
                TransferFn::None => ShadeMode::None,
                TransferFn::Gray(g) => ShadeMode::Gray(*g as f32),
                // A ramp needs the colour target and an RGBA array.
                TransferFn::Colors(_) if !self.plan.uses_ramps() => {
                    return Err(GpuError::NotBuilt("colour ramps").for_object(k))
                }
                TransferFn::Colors(_) => ShadeMode::Ramp { layer: layer()? },
                _ => ShadeMode::Texture { layer: layer()? },
            };
            if self.textures.get(k) != Some(&f.texture) {
                return Err(GpuError::Misuse("projected textures are fixed when the renderer is built").for_object(k));
            }
            if f.contours.is_some() && self.contours.is_none() {
                return Err(GpuError::NotBuilt("contour lines").for_object(k));
            }
            if !self.supports_shading(f.shading) {
                return Err(GpuError::NoPipeline(f.shading.name()).for_object(k));
            }
            let push = object_push(obj.id, f, &mode, self.origin);
            if let Some(feed) = &mut self.feed {
                if push != self.pushes[k] {
                    feed.set_record(k, &push)?;
                }
                if f.visible != self.visible[k] {
                    feed.set_visible(scene, k, f.visible)?;
                }
            }
            if let Some(c) = &mut self.contours {
                c.set(k, f.contours)?;
            }
            self.pushes[k] = push;
            self.visible[k] = f.visible;
            reordered |= self.models[k] != f.shading;
            self.models[k] = f.shading;
        }
        if reordered {
            self.order = draw_order(&self.models);
            if let Some(feed) = &mut self.feed {
                feed.set_order(scene, &self.models, &self.order, &self.visible)?;
            }
        }
        Ok(())
    }

    /// Whether object `k` can take feature set `f` with transfer function
    /// `t` by [`Renderer::update_features`], without a new renderer: its
    /// shading pipeline, contour lines, colour ramps, formula and texture
    /// (textures are fixed per renderer) are all built in.
    pub fn can_take(&self, k: usize, f: &FeatureSet, t: &TransferFn) -> bool {
        self.supports_shading(f.shading)
            && (f.contours.is_none() || self.contours.is_some())
            && (!matches!(t, TransferFn::Colors(_)) || self.plan.uses_ramps())
            && (f.gradient.formula != Formula::PaperListing || self.paper_listing)
            && self.textures.get(k) == Some(&f.texture)
    }

    /// Whether objects are fed indirectly (`ObjectFeed`).
    pub fn indirect(&self) -> bool {
        self.feed.is_some()
    }

    /// Whether objects can switch to `model` without a new renderer: its
    /// pipeline exists (and with it the normals or colour target it needs).
    pub fn supports_shading(&self, model: ShadingModel) -> bool {
        self.gbuffer.has_model(model)
    }

    /// Changes the highlighted objects. A new reference alone is a push
    /// constant; a new set of ids rebuilds the display pass, whose
    /// highlight variant and selection buffer are fixed at creation.
    pub fn set_selection(&mut self, display: &DisplaySettings, selection: &Selection) -> Result<(), GpuError> {
        if selection.ids == self.settings.selection.ids {
            self.display.set_reference(selection.reference);
        } else {
            self.display = DisplayPass::new(
                &self.device,
                &self.targets,
                enhancement(self.fused, self.enhance.as_ref()),
                display,
                selection,
                self.pushes.len() as u32,
            )?;
        }
        self.settings.selection = selection.clone();
        Ok(())
    }

    /// Copies a `size` region at `at` (pixels, from the top-left) of the
    /// last frame's object-id target to the host: ids row by row, 0 where
    /// no object was drawn.
    pub fn read_object_ids(&mut self, at: [u32; 2], size: [u32; 2]) -> Result<Vec<u32>, GpuError> {
        let [w, h] = self.settings.extent;
        if size[0] == 0 || size[1] == 0 || at[0].saturating_add(size[0]) > w || at[1].saturating_add(size[1]) > h {
            return Err(GpuError::OutsideImage {
                what: "an id region",
                at,
                size,
                image: self.targets.id_image().name.clone(),
                extent: [w, h],
            });
        }
        if self.targets.multisampled() {
            return Err(GpuError::Misuse("multisampled object ids cannot be read back"));
        }
        let id = self.targets.id_image();
        // An id target that no submitted frame has written holds nothing.
        if id.last_access() == Access::Nothing {
            return Err(GpuError::Misuse("no frame has been rendered to pick from"));
        }
        let bytes = size[0] as u64 * size[1] as u64 * id.texel_size();
        let buf = Buffer::new(&self.device, BufferDesc::new_readback(bytes), "object id pick readback")?;
        let ctx = &self.ctx;
        let recorded = ctx.begin().and_then(|()| {
            ctx.copy_to_buffer(id, at, size, &buf)?;
            ctx.memory_barrier(Access::TransferWrite, Access::HostRead);
            Ok(())
        });
        if let Err(e) = recorded.and_then(|()| ctx.submit_and_wait()) {
            id.forget_access();
            return Err(e);
        }
        crate::render::readback::decode_ids(id.desc.format, buf.mapped())
    }

    pub fn upload_stats(&self) -> UploadStats {
        UploadStats {
            geometry_bytes: self.geometry.bytes_uploaded,
            transfer_bytes: self.transfer.as_ref().map_or(0, |t| t.bytes_uploaded),
            record_bytes: self.feed.as_ref().map_or(0, |f| f.record_bytes),
            command_bytes: self.feed.as_ref().map_or(0, |f| f.command_bytes),
        }
    }
}
