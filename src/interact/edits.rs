//! Edits of the feature sets, their undo and redo stacks, and the table
//! that places transfer functions in the renderer's texture layers.
//!
//! Every edit, whatever gesture or step made it, is the same thing: new
//! settings ([`ObjectStyle`]) for some objects, with the old ones kept for
//! undo. A field added to `ObjectStyle` (a shading model, say) is therefore
//! editable, undoable and saved without changes here.

use crate::look::{DisplaySettings, EdgeSettings, FeatureSet, ObjectStyle, Resolved, UnsharpSettings};
use crate::transfer::TransferFn;

/// The settings that hold for the whole scene: the enhancement pass, the
/// display, the contrast mode and the transfer layers' resolution (a
/// widget panel edits them).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SceneSettings {
    pub edges: EdgeSettings,
    pub unsharp: UnsharpSettings,
    pub display: DisplaySettings,
    /// How the initial levels are chosen (a change re-chooses them for
    /// every object that still has its initial levels).
    pub contrast: crate::style::Contrast,
    /// Texels per transfer-array layer.
    pub transfer_texels: u32,
}

/// New settings for some objects (indices into the scene), and the old;
/// `scene` holds the scene-wide settings before and after, if they change.
#[derive(Clone, Debug, PartialEq)]
pub struct Edit {
    pub label: String,
    pub objects: Vec<usize>,
    pub before: Vec<ObjectStyle>,
    pub after: Vec<ObjectStyle>,
    pub scene: Option<[SceneSettings; 2]>,
}

impl Edit {
    /// The edit that undoes this one.
    pub fn inverse(&self) -> Edit {
        Edit {
            label: self.label.clone(),
            objects: self.objects.clone(),
            before: self.after.clone(),
            after: self.before.clone(),
            scene: self.scene.map(|[b, a]| [a, b]),
        }
    }

    pub fn changes_anything(&self) -> bool {
        self.before != self.after || self.scene.is_some_and(|[b, a]| b != a)
    }
}

/// Undo and redo stacks. A new edit clears the redo stack.
#[derive(Clone, Debug, Default)]
pub struct History {
    undo: Vec<Edit>,
    redo: Vec<Edit>,
}

impl History {
    /// Records an edit that has been applied; edits that change nothing
    /// are dropped. Returns whether it was recorded.
    pub fn push(&mut self, edit: Edit) -> bool {
        if !edit.changes_anything() {
            return false;
        }
        self.undo.push(edit);
        self.redo.clear();
        true
    }

    /// The edit to apply to undo the last one (already its inverse).
    pub fn undo(&mut self) -> Option<Edit> {
        let e = self.undo.pop()?;
        let inverse = e.inverse();
        self.redo.push(e);
        Some(inverse)
    }

    /// The edit to apply to redo the last undone one.
    pub fn redo(&mut self) -> Option<Edit> {
        let e = self.redo.pop()?;
        self.undo.push(e.clone());
        Some(e)
    }

    pub fn undo_len(&self) -> usize {
        self.undo.len()
    }

    pub fn redo_len(&self) -> usize {
        self.redo.len()
    }

    pub fn labels(&self) -> Vec<&str> {
        self.undo.iter().map(|e| e.label.as_str()).collect()
    }
}

/// Where a transfer function went in the renderer's list.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Placement {
    /// Already there: nothing to upload.
    Existing(usize),
    /// Appended; needs no texture (`none`, `gray`), so nothing to upload.
    Appended(usize),
    /// Written over an unused texture layer: upload that one layer.
    Replaced(usize),
}

impl Placement {
    pub fn index(self) -> usize {
        match self {
            Placement::Existing(k) | Placement::Appended(k) | Placement::Replaced(k) => k,
        }
    }
}

/// Which entries of the renderer's transfer list own a texture layer, and
/// when each was last used. A curve or image goes into a layer no object
/// uses, the least recently used first, so that the curve an undo brings
/// back is often still resident and costs no upload.
#[derive(Clone, Debug, Default)]
pub struct TransferSlots {
    textured: Vec<bool>,
    last_used: Vec<u64>,
    clock: u64,
}

impl TransferSlots {
    /// `textured[k]`: entry k of the list has a texture layer.
    pub fn new(textured: Vec<bool>) -> Self {
        let n = textured.len();
        Self {
            textured,
            last_used: vec![0; n],
            clock: 0,
        }
    }

    fn touch(&mut self, k: usize) {
        self.clock += 1;
        self.last_used[k] = self.clock;
    }

    /// Finds or makes an entry of `list` holding `f`; `in_use[k]` says that
    /// an object still uses entry k (missing entries are unused). `None`
    /// when `f` needs a layer and every layer is in use.
    pub fn place(&mut self, list: &mut Vec<TransferFn>, f: &TransferFn, in_use: &[bool]) -> Option<Placement> {
        let needs = f.needs_texture();
        if let Some(k) = (0..list.len()).find(|&k| list[k] == *f && (!needs || self.textured[k])) {
            self.touch(k);
            return Some(Placement::Existing(k));
        }
        if !needs {
            list.push(f.clone());
            self.textured.push(false);
            self.last_used.push(0);
            let k = list.len() - 1;
            self.touch(k);
            return Some(Placement::Appended(k));
        }
        let k = (0..list.len())
            .filter(|&k| self.textured[k] && !in_use.get(k).copied().unwrap_or(false))
            .min_by_key(|&k| self.last_used[k])?;
        list[k] = f.clone();
        self.touch(k);
        Some(Placement::Replaced(k))
    }
}

/// The feature sets with only the transfer functions some object uses, in
/// order of first use: what [`crate::style::Style::resolve`] gives for the
/// same per-object settings, so that the two compare with `==`.
pub fn compact(r: &Resolved) -> Resolved {
    let mut transfers: Vec<TransferFn> = Vec::new();
    let features = r
        .features
        .iter()
        .map(|f| {
            let t = &r.transfers[f.transfer];
            let k = transfers.iter().position(|x| x == t).unwrap_or_else(|| {
                transfers.push(t.clone());
                transfers.len() - 1
            });
            FeatureSet {
                transfer: k,
                ..f.clone()
            }
        })
        .collect();
    Resolved { features, transfers }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::transfer::Interpolation;

    fn curve(y: f64) -> TransferFn {
        TransferFn::Curve {
            points: vec![[0.0, y], [1.0, 1.0]],
            interpolation: Interpolation::Linear,
        }
    }

    fn style(q: f64) -> ObjectStyle {
        ObjectStyle {
            q: Some(q),
            ..ObjectStyle::default()
        }
    }

    #[test]
    fn undo_and_redo_walk_the_stacks() {
        let mut h = History::default();
        let e = |a: f64, b: f64| Edit {
            label: format!("q {b}"),
            objects: vec![3],
            before: vec![style(a)],
            after: vec![style(b)],
            scene: None,
        };
        assert!(!h.push(e(1.0, 1.0)), "no-op edits are not recorded");
        assert!(h.push(e(1.0, 2.0)));
        assert!(h.push(e(2.0, 3.0)));
        let u = h.undo().unwrap();
        assert_eq!((u.before[0].q, u.after[0].q), (Some(3.0), Some(2.0)));
        let r = h.redo().unwrap();
        assert_eq!(r.after[0].q, Some(3.0));
        h.undo();
        h.undo();
        assert!(h.undo().is_none());
        assert_eq!((h.undo_len(), h.redo_len()), (0, 2));
        h.push(e(1.0, 5.0));
        assert_eq!(h.redo_len(), 0, "a new edit clears redo");
        assert_eq!(h.labels(), ["q 5"]);
    }

    #[test]
    fn transfers_reuse_entries_and_take_the_least_recently_used_free_layer() {
        let mut list = vec![TransferFn::None, curve(0.1), curve(0.9), curve(0.5)];
        let mut slots = TransferSlots::new(list.iter().map(TransferFn::needs_texture).collect());
        // Entry 1 is in use; 2 and 3 are free.
        let in_use = [true, true, false, false];
        assert_eq!(
            slots.place(&mut list, &curve(0.1), &in_use),
            Some(Placement::Existing(1))
        );
        assert_eq!(
            slots.place(&mut list, &TransferFn::None, &in_use),
            Some(Placement::Existing(0))
        );
        assert_eq!(
            slots.place(&mut list, &TransferFn::Gray(0.5), &in_use),
            Some(Placement::Appended(4))
        );
        assert_eq!(
            slots.place(&mut list, &curve(0.2), &in_use),
            Some(Placement::Replaced(2))
        );
        assert_eq!(list[2], curve(0.2));
        // 2 was used last, so 3 goes next, then 2 again.
        assert_eq!(
            slots.place(&mut list, &curve(0.3), &in_use),
            Some(Placement::Replaced(3))
        );
        assert_eq!(
            slots.place(&mut list, &curve(0.4), &in_use),
            Some(Placement::Replaced(2))
        );
        // No free layer left.
        assert_eq!(slots.place(&mut list, &curve(0.7), &[true, true, true, true]), None);
        // Gray at an entry without a layer never takes a layer's place.
        assert_eq!(list.len(), 5);
    }

    #[test]
    fn compact_keeps_used_transfers_in_order_of_first_use() {
        use crate::math::gradient::GradientParams;
        use crate::math::projector::Projector;
        let f = |t: usize| FeatureSet {
            projector: Projector::new(glam::DVec3::ZERO, glam::DVec3::X, 1.0, 1.0).unwrap(),
            gradient: GradientParams::new(0.0, 0.0, 1.0).unwrap(),
            levels: [0.0, 1.0],
            transfer: t,
            visible: true,
            shading: Default::default(),
            texture: None,
            band_length: None,
            contours: None,
        };
        let r = Resolved {
            features: vec![f(2), f(0), f(2)],
            transfers: vec![TransferFn::None, curve(0.3), curve(0.6)],
        };
        let c = compact(&r);
        assert_eq!(c.transfers, vec![curve(0.6), TransferFn::None]);
        assert_eq!(c.features.iter().map(|f| f.transfer).collect::<Vec<_>>(), [0, 1, 0]);
    }
}
