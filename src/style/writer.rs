//! A style as a file again: the format's types filled from the settings
//! and serialised with one line per top-level key and per object override,
//! so that a saved style with many overrides stays readable and diffs well.

use std::io;

use serde::Serialize;
use serde_json::ser::Formatter;

use super::format::{
    ContoursEntry, Curve, DefaultsEntry, Direction, EdgesEntry, EnhanceEntry, GradientEntry, ObjectEntry, Patch,
    ProjectorEntry, Stops, StyleFile, Texels, TextureEntry, TransferEntry, TransferTable, UnsharpEntry,
};
use super::values::{Array, Checked, Count, Finite, Name, Obj};
use super::{Selector, Style};
use crate::look::ObjectStyle;
use crate::transfer::TransferFn;

impl Style {
    /// The style as the file format's types: every setting it has, so that
    /// [`Style::from_value`] reads back the same style.
    pub fn to_file(&self) -> StyleFile {
        let look = &self.look;
        let (e, u, d) = (&look.edges, &look.unsharp, &look.display);
        StyleFile {
            defaults: Some(Obj(DefaultsEntry::join(self.contrast, Patch::from(&self.defaults)))),
            objects: self
                .overrides
                .iter()
                .map(|(sel, patch, _)| {
                    let (name, index) = match sel {
                        Selector::Name(n) => (Some(n.clone()), None),
                        Selector::Index(i) => (None, Some(Count(*i as u64))),
                    };
                    Obj(ObjectEntry::join(name, index, Patch::from(patch)))
                })
                .collect(),
            enhance: Some(Obj(EnhanceEntry {
                edges: Some(Obj(EdgesEntry {
                    enabled: Some(e.enabled),
                    object_id: Some(e.object_id),
                    normal_threshold: Some(Checked::of(e.normal_threshold)),
                    depth_threshold: Some(Checked::of(e.depth_threshold)),
                    strength: Some(Checked::of(e.strength)),
                })),
                unsharp: Some(Obj(UnsharpEntry {
                    enabled: Some(u.enabled),
                    sigma: Some(Checked::of(u.sigma)),
                    lambda: Some(Checked::of(u.lambda)),
                })),
            })),
            display: Some(Obj(super::display::DisplayEntry::of(d))),
            transfer_texels: Some(Texels(look.transfer_texels)),
            view: self.view.as_ref().map(|v| Obj(super::view::ViewEntry::of_spec(v))),
        }
    }

    /// The style file as text; the selector leads each override, where a
    /// reader looks for it.
    pub fn to_json_text(&self) -> String {
        let mut out = Vec::new();
        let mut ser = serde_json::Serializer::with_formatter(&mut out, Lines::default());
        self.to_file()
            .serialize(&mut ser)
            .expect("a style serialises to memory");
        let mut text = String::from_utf8(out).expect("JSON is UTF-8");
        text.push('\n');
        text
    }
}

impl From<&ObjectStyle> for Patch {
    fn from(s: &ObjectStyle) -> Self {
        let gradient = (s.q.is_some()
            || s.f.is_some()
            || s.p.is_some()
            || s.levels.is_some()
            || s.formula.is_some()
            || s.band_length.is_some()
            || s.contours.is_some())
        .then(|| {
            Obj(GradientEntry {
                q: s.q.map(Checked::of),
                f: s.f.map(Checked::of),
                p: s.p.map(Checked::of),
                levels: s.levels.map(|l| Array::of(l, Checked::of)),
                formula: s.formula.map(Name),
                band_length: s.band_length.map(Checked::of),
                contours: s.contours.map(|c| {
                    Obj(ContoursEntry {
                        width_px: Some(Checked::of(c.width_px)),
                        strength: Some(Checked::of(c.strength)),
                    })
                }),
            })
        });
        let projector = (s.direction.is_some() || s.symmetric.is_some() || s.scale.is_some() || s.anchor.is_some())
            .then(|| {
                Obj(ProjectorEntry {
                    direction: s.direction.map(Direction),
                    symmetric: s.symmetric,
                    scale: s.scale.map(Checked::of),
                    anchor: s.anchor.map(|a| Array::of(a.to_array(), Finite)),
                })
            });
        Self {
            gradient,
            transfer: s.transfer.as_ref().map(TransferEntry::from),
            projector,
            visible: s.visible,
            shading: s.shading.map(Name),
            texture: s.texture.as_ref().map(TextureEntry::from),
        }
    }
}

impl From<&TransferFn> for TransferEntry {
    fn from(t: &TransferFn) -> Self {
        let table = match t {
            TransferFn::None => return TransferEntry::None,
            TransferFn::Gray(g) => TransferTable {
                gray: Some(Checked::of(*g)),
                ..TransferTable::default()
            },
            TransferFn::Curve { points, interpolation } => TransferTable {
                curve: Some(Curve(points.clone())),
                interpolation: Some(Name(*interpolation)),
                ..TransferTable::default()
            },
            TransferFn::Image { path, .. } => TransferTable {
                image: Some(path.display().to_string()),
                ..TransferTable::default()
            },
            TransferFn::Colors(r) => TransferTable {
                colors: Some(Stops(r.stops.clone())),
                space: Some(Name(r.space)),
                ..TransferTable::default()
            },
        };
        TransferEntry::Table(table)
    }
}

/// Compact JSON with a line break before each key of the outermost object
/// and before each item of an array directly inside it.
#[derive(Default)]
struct Lines {
    /// Per open container: whether it is an array, and whether it has items.
    open: Vec<(bool, bool)>,
}

impl Lines {
    fn is_root_object(&self) -> bool {
        matches!(self.open[..], [(false, _)])
    }

    fn is_top_array(&self) -> bool {
        matches!(self.open[..], [(false, _), (true, _)])
    }
}

impl Formatter for Lines {
    fn begin_object<W: ?Sized + io::Write>(&mut self, w: &mut W) -> io::Result<()> {
        self.open.push((false, false));
        w.write_all(b"{")
    }

    fn end_object<W: ?Sized + io::Write>(&mut self, w: &mut W) -> io::Result<()> {
        let root = self.is_root_object();
        self.open.pop();
        w.write_all(if root { b"\n}" } else { b"}" })
    }

    fn begin_object_key<W: ?Sized + io::Write>(&mut self, w: &mut W, first: bool) -> io::Result<()> {
        if !first {
            w.write_all(b",")?;
        }
        if self.is_root_object() {
            w.write_all(b"\n  ")?;
        }
        Ok(())
    }

    fn begin_object_value<W: ?Sized + io::Write>(&mut self, w: &mut W) -> io::Result<()> {
        w.write_all(if self.is_root_object() { b": " } else { b":" })
    }

    fn begin_array<W: ?Sized + io::Write>(&mut self, w: &mut W) -> io::Result<()> {
        self.open.push((true, false));
        w.write_all(b"[")
    }

    fn end_array<W: ?Sized + io::Write>(&mut self, w: &mut W) -> io::Result<()> {
        let broken = self.is_top_array() && self.open.last().is_some_and(|&(_, items)| items);
        self.open.pop();
        w.write_all(if broken { b"\n  ]" } else { b"]" })
    }

    fn begin_array_value<W: ?Sized + io::Write>(&mut self, w: &mut W, first: bool) -> io::Result<()> {
        if !first {
            w.write_all(b",")?;
        }
        if self.is_top_array() {
            if let Some(top) = self.open.last_mut() {
                top.1 = true;
            }
            w.write_all(b"\n    ")?;
        }
        Ok(())
    }
}
