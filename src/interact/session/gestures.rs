//! The pointer gestures of a [`Session`] (listed in its module's
//! documentation): the press, drag, release and double-click state machine
//! that turns them into selection changes, camera moves and edits.

use anyhow::Result;
use glam::{DVec2, DVec3};

use super::Session;
use crate::interact::camera_control::{self, pixel_ray, project};
use crate::interact::edits::Edit;
use crate::interact::events::{Button, Modifiers};
use crate::interact::manipulation::{self as manip, Mode, Plane};
use crate::interact::selection::{Combine, Stroke, StrokeTool};
use crate::look::{DirectionSource, FeatureSet, ObjectStyle};

/// A press and release at most this far apart (pixels) are a click.
pub const CLICK_SLOP_PX: f64 = 3.0;
pub const ORBIT_DEG_PER_PX: f64 = 0.4;

/// What the last finished gesture drew, for overlays on screenshots.
#[derive(Clone, Debug, PartialEq)]
pub enum Trace {
    Click(DVec2),
    Stroke(Stroke),
    Drag { mode: Mode, path: Vec<DVec2> },
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) enum Press {
    Selected { id: u32, was_reference: bool },
    Other,
}

/// A drag that edits the selection, with what it started from.
#[derive(Clone, Debug)]
pub(super) struct Drag {
    mode: Mode,
    start: DVec2,
    /// Position of the reference object in `objects`.
    reference: usize,
    objects: Vec<usize>,
    before: Vec<ObjectStyle>,
    features: Vec<FeatureSet>,
    plane: Plane,
    first_hit: Option<DVec3>,
    anchor_px: Option<DVec2>,
    /// The reference gradient's on-screen direction.
    along: DVec2,
    path: Vec<DVec2>,
    current: Vec<ObjectStyle>,
}

/// The gesture in progress, from its press to its release.
#[derive(Clone, Debug)]
pub(super) enum Gesture {
    Pending {
        start: DVec2,
        modifiers: Modifiers,
        on: Press,
    },
    Drag(Box<Drag>),
    Stroke {
        tool: StrokeTool,
        path: Vec<DVec2>,
        combine: Combine,
    },
    Orbit {
        last: DVec2,
    },
    Pan {
        last: DVec2,
    },
}

impl Session {
    pub(super) fn mouse_down(&mut self, pos: DVec2, button: Button, modifiers: Modifiers) -> Result<()> {
        if self.gesture.is_some() {
            // A second button during a gesture is ignored.
            return Ok(());
        }
        let g = match button {
            Button::Right => Gesture::Orbit { last: pos },
            Button::Middle => Gesture::Pan { last: pos },
            Button::Left => {
                let on = match self.pick(pos)? {
                    Some(id) if self.selection.contains(id) => {
                        let was_reference = self.selection.reference() == Some(id);
                        if !was_reference {
                            self.selection.set_reference(id);
                            self.selection_changed()?;
                        }
                        Press::Selected { id, was_reference }
                    }
                    _ => Press::Other,
                };
                Gesture::Pending {
                    start: pos,
                    modifiers,
                    on,
                }
            }
        };
        self.gesture = Some((button, g));
        Ok(())
    }

    pub(super) fn mouse_move(&mut self, pos: DVec2) -> Result<()> {
        let Some((button, g)) = self.gesture.take() else {
            return Ok(());
        };
        let next = match g {
            Gesture::Pending { start, modifiers, on } if (pos - start).length() <= CLICK_SLOP_PX => {
                Gesture::Pending { start, modifiers, on }
            }
            Gesture::Pending { start, modifiers, on } => match on {
                Press::Selected { id, .. } => {
                    let mut d = self.begin_drag(self.mode, id, start)?;
                    self.drag_to(&mut d, pos)?;
                    Gesture::Drag(Box::new(d))
                }
                Press::Other => Gesture::Stroke {
                    tool: self.tool,
                    path: vec![start, pos],
                    combine: if modifiers.ctrl {
                        Combine::Remove
                    } else if modifiers.shift {
                        Combine::Add
                    } else {
                        Combine::Replace
                    },
                },
            },
            Gesture::Drag(mut d) => {
                if let Err(e) = self.drag_to(&mut d, pos) {
                    // A failed drag is no edit: back to the press.
                    self.apply(&d.objects, &d.before)?;
                    return Err(e);
                }
                Gesture::Drag(d)
            }
            Gesture::Stroke {
                tool,
                mut path,
                combine,
            } => {
                path.push(pos);
                Gesture::Stroke { tool, path, combine }
            }
            Gesture::Orbit { last } => {
                let d = (pos - last) * ORBIT_DEG_PER_PX.to_radians();
                self.move_camera(camera_control::orbit(&self.camera, -d.x, d.y));
                Gesture::Orbit { last: pos }
            }
            Gesture::Pan { last } => {
                self.move_camera(camera_control::pan(&self.camera, self.settings.extent, pos - last));
                Gesture::Pan { last: pos }
            }
        };
        self.gesture = Some((button, next));
        Ok(())
    }

    pub(super) fn mouse_up(&mut self, pos: DVec2, button: Button) -> Result<()> {
        match self.gesture.take() {
            None => Ok(()),
            Some((b, g)) if b != button => {
                self.gesture = Some((b, g));
                Ok(())
            }
            Some((_, g)) => match g {
                Gesture::Pending { on, .. } => {
                    self.trace = Some(Trace::Click(pos));
                    match on {
                        Press::Selected {
                            id,
                            was_reference: true,
                        } if self.mode == Mode::Anchor => self.centre_anchor(id, pos),
                        _ => Ok(()),
                    }
                }
                Gesture::Drag(mut d) => {
                    if d.path.last() != Some(&pos) {
                        self.drag_to(&mut d, pos)?;
                    }
                    self.trace = Some(Trace::Drag {
                        mode: d.mode,
                        path: d.path.clone(),
                    });
                    self.history.push(Edit {
                        label: d.mode.name().into(),
                        objects: d.objects,
                        before: d.before,
                        after: d.current,
                        scene: None,
                    });
                    Ok(())
                }
                Gesture::Stroke {
                    tool,
                    mut path,
                    combine,
                } => {
                    if path.last() != Some(&pos) {
                        path.push(pos);
                    }
                    if let Some(stroke) = tool.stroke(&path) {
                        let hits = stroke.hits(&self.projected_centres());
                        self.selection.apply_stroke(&hits, combine);
                        self.selection_changed()?;
                        self.trace = Some(Trace::Stroke(stroke));
                    }
                    Ok(())
                }
                Gesture::Orbit { .. } | Gesture::Pan { .. } => {
                    self.gesture = Some((button, g));
                    self.mouse_move(pos)?;
                    self.gesture = None;
                    Ok(())
                }
            },
        }
    }

    pub(super) fn double_click(&mut self, pos: DVec2) -> Result<()> {
        self.cancel_gesture()?;
        match self.pick(pos)? {
            None => self.selection.clear(),
            Some(id) => {
                self.selection.toggle(id);
            }
        }
        self.trace = Some(Trace::Click(pos));
        self.selection_changed()
    }

    /// Drops the gesture in progress; a drag's preview is reverted.
    pub fn cancel_gesture(&mut self) -> Result<()> {
        if let Some((_, Gesture::Drag(d))) = self.gesture.take() {
            self.apply(&d.objects, &d.before)?;
        }
        Ok(())
    }

    fn begin_drag(&self, mode: Mode, id: u32, start: DVec2) -> Result<Drag> {
        let mut objects: Vec<usize> = self.selection.ids().iter().map(|&i| i as usize - 1).collect();
        let reference = match objects.iter().position(|&k| k == id as usize - 1) {
            Some(r) => r,
            None => {
                objects.push(id as usize - 1);
                objects.len() - 1
            }
        };
        let features: Vec<FeatureSet> = objects.iter().map(|&k| self.resolved.features[k].clone()).collect();
        let before: Vec<ObjectStyle> = objects.iter().map(|&k| self.per_object[k].clone()).collect();
        let pr = features[reference].projector;
        let obj = &self.scene.objects[objects[reference]];
        let plane = manip::reference_plane(&obj.obb, pr.anchor, self.camera.view_dir_at(pr.anchor));
        let size = self.settings.extent;
        let first_hit = manip::intersect(&pixel_ray(&self.camera, size, start), &plane);
        let along = manip::screen_direction(
            |w| project(&self.camera, size, w),
            pr.anchor,
            pr.direction,
            pr.extent * pr.scale * 0.25,
        )
        .unwrap_or(DVec2::new(0.0, -1.0));
        Ok(Drag {
            mode,
            start,
            reference,
            current: before.clone(),
            objects,
            before,
            features,
            plane,
            first_hit,
            anchor_px: project(&self.camera, size, pr.anchor),
            along,
            path: vec![start],
        })
    }

    /// `st` with its scale set so that the gradient's world length s·L is
    /// `length` for the anchor and direction `st` has.
    fn with_length(&self, k: usize, mut st: ObjectStyle, length: f64) -> Result<ObjectStyle> {
        st.scale = Some(1.0);
        let unit = self.style.feature_set(&self.scene, &self.scene.objects[k], &st, 0)?;
        let s = length / unit.projector.extent;
        st.scale = Some(if s.is_finite() && s > 0.0 { s } else { 1.0 });
        Ok(st)
    }

    /// Moves a drag to `pos`: new settings for its objects from what they
    /// were at the press, applied live (the undo step is recorded on
    /// release).
    fn drag_to(&mut self, d: &mut Drag, pos: DVec2) -> Result<()> {
        let size = self.settings.extent;
        let hit = manip::intersect(&pixel_ray(&self.camera, size, pos), &d.plane);
        let pairs = d.objects.iter().zip(d.before.iter().zip(&d.features));
        let styles: Vec<ObjectStyle> = match d.mode {
            Mode::Anchor => {
                let (Some(first), Some(hit)) = (d.first_hit, hit) else {
                    return Ok(());
                };
                let offset = hit - first;
                pairs
                    .map(|(&k, (st, f))| {
                        let moved = ObjectStyle {
                            anchor: Some(f.projector.anchor + offset),
                            ..st.clone()
                        };
                        self.with_length(k, moved, f.projector.scale * f.projector.extent)
                    })
                    .collect::<Result<_>>()?
            }
            Mode::Scale => {
                let s0 = d.features[d.reference].projector.scale;
                let factor = manip::scale_factor(d.anchor_px.unwrap_or(d.start), d.start, pos);
                let s = (s0 * factor).clamp(manip::SCALE_RANGE.0, manip::SCALE_RANGE.1);
                d.before
                    .iter()
                    .map(|st| ObjectStyle {
                        scale: Some(s),
                        ..st.clone()
                    })
                    .collect()
            }
            Mode::Direction => {
                let angle = manip::drag_angle(d.start, pos, d.along, size[1]);
                let (right, _) = camera_control::screen_axes(&self.camera);
                pairs
                    .map(|(&k, (st, f))| {
                        let pr = &f.projector;
                        let view = self.camera.view_dir_at(pr.anchor);
                        let l = manip::direction_axis(pr.direction, view, right);
                        let turned = ObjectStyle {
                            direction: Some(DirectionSource::Fixed(manip::rotate(pr.direction, l, angle))),
                            symmetric: Some(false),
                            ..st.clone()
                        };
                        self.with_length(k, turned, pr.scale * pr.extent)
                    })
                    .collect::<Result<_>>()?
            }
            Mode::Projector => {
                let (Some(first), Some(hit)) = (d.first_hit, hit) else {
                    return Ok(());
                };
                let Some((anchor, dir, length)) = manip::projector_from_line(first, hit) else {
                    return Ok(());
                };
                pairs
                    .map(|(&k, (st, _))| {
                        let drawn = ObjectStyle {
                            anchor: Some(anchor),
                            direction: Some(DirectionSource::Fixed(dir)),
                            symmetric: Some(false),
                            ..st.clone()
                        };
                        self.with_length(k, drawn, length)
                    })
                    .collect::<Result<_>>()?
            }
        };
        self.apply(&d.objects, &styles)?;
        d.current = styles;
        d.path.push(pos);
        Ok(())
    }

    /// A click on the reference object in anchor mode: its anchor moves to
    /// the point of the reference plane under the cursor, and every other
    /// selected anchor by the same offset.
    fn centre_anchor(&mut self, id: u32, pos: DVec2) -> Result<()> {
        let mut d = self.begin_drag(Mode::Anchor, id, pos)?;
        d.first_hit = Some(d.features[d.reference].projector.anchor);
        self.drag_to(&mut d, pos)?;
        self.history.push(Edit {
            label: "centre anchor".into(),
            objects: d.objects,
            before: d.before,
            after: d.current,
            scene: None,
        });
        Ok(())
    }
}
