//! The widget panel (egui): what the paper's widget UI edits, as requests
//! ([`Action`]) that the window carries out through the session, so that
//! every edit is an undo step like a gesture.
//!
//! Values that are dragged (q, f, p, levels, scale, anchor, curve points)
//! are edited live in the panel and become one edit when the drag ends;
//! typed values become one edit when committed.

use std::path::{Path, PathBuf};

use egui::{Color32, ComboBox, DragValue, Pos2, Sense, Stroke, Ui, Vec2};
use glam::DVec3;

use crate::interact::{Event, Mode, SceneSettings, Session, Step, StrokeTool};
use crate::look::{DirectionSource, ObjectStyle};
use crate::shading::ShadingModel;
use crate::transfer::{Interpolation, TransferFn};

use super::status::FrameStats;
use super::style_controls;

/// Width of the panel in points.
pub const PANEL_POINTS: f32 = 320.0;

/// What the panel asks the window to do.
#[derive(Clone, Debug)]
pub enum Action {
    /// Through `Session::handle`: modes, tools, undo, redo, fit, selection
    /// and patches of the selection.
    Event(Event),
    /// A patch of named objects (visibility toggles in the object list).
    SetObjects(Vec<u32>, ObjectStyle),
    ResetSelected,
    /// New enhancement settings and colours (one undo step).
    Scene(SceneSettings),
    Save(PathBuf),
    Export(super::figure::ExportRequest),
    /// Restore the offered autosave (`true`), or ignore it.
    Autosave(bool),
    /// A view typed in the figure section (camera moves are no edits).
    View(crate::framing::ViewSpec),
    /// A RenderDoc capture of the next frame (as F12).
    Capture,
}

/// What the panel keeps between frames.
#[derive(Default)]
pub struct PanelState {
    pub filter: String,
    pub save_path: String,
    pub image_path: String,
    /// The last message: text and whether it is an error.
    pub message: Option<(String, bool)>,
    /// A value being dragged, by field name, shown until it is committed.
    pub(super) pending: Option<(&'static str, f64)>,
    /// Control points of a curve being dragged, and the point.
    pub(super) curve_drag: Option<(Vec<[f64; 2]>, usize)>,
    /// Where named widgets were drawn (points), for the window tests.
    pub widgets: Vec<(&'static str, [f32; 4])>,
    /// A refusal shown beside the field it names.
    pub field_error: Option<(&'static str, String)>,
    /// A colour being picked, by widget name, until it is committed.
    pub(super) pending_color: Option<(&'static str, [f32; 3])>,
    /// The texture image field, and the object it was filled for.
    pub texture_path: String,
    pub(super) texture_for: Option<u32>,
    pub export: super::figure::ExportForm,
}

/// What the panel shows besides the session.
pub struct PanelInfo<'a> {
    pub stats: &'a FrameStats,
    pub device: &'a str,
    pub unsaved: bool,
    /// The running export's progress line.
    pub exporting: Option<String>,
    /// An autosave newer than the style, offered until answered.
    pub autosave: Option<&'a std::path::Path>,
    /// Whether RenderDoc can capture (the Capture button is shown).
    pub can_capture: bool,
}

pub fn show(ui: &mut Ui, session: &Session, info: &PanelInfo<'_>, st: &mut PanelState) -> Vec<Action> {
    let mut out = Vec::new();
    // The status line stays at the bottom; the rest scrolls above it.
    egui::Panel::bottom("status")
        .resizable(false)
        .show(ui, |ui| status(ui, session, info, st));
    egui::ScrollArea::vertical().show(ui, |ui| {
        if let Some(p) = info.autosave {
            super::prompts::autosave_offer(ui, p, st, &mut out);
        }
        tools(ui, session, st, &mut out);
        ui.separator();
        file(ui, info, st, &mut out);
        ui.separator();
        super::figure::show(ui, session, st, info.exporting.as_deref(), &mut out);
        ui.separator();
        objects(ui, session, st, &mut out);
        ui.separator();
        selected(ui, session, st, &mut out);
        ui.separator();
        scene_settings(ui, session, st, &mut out);
    });
    out
}

pub(super) fn remember(st: &mut PanelState, name: &'static str, r: &egui::Response) {
    let rect = r.rect;
    st.widgets
        .push((name, [rect.min.x, rect.min.y, rect.width(), rect.height()]));
}

fn step(out: &mut Vec<Action>, s: Step) {
    out.push(Action::Event(Event::Step(s)));
}

fn tools(ui: &mut Ui, session: &Session, st: &mut PanelState, out: &mut Vec<Action>) {
    ui.horizontal_wrapped(|ui| {
        ui.label("Mode");
        for (m, key) in [
            (Mode::Anchor, "a"),
            (Mode::Scale, "s"),
            (Mode::Direction, "d"),
            (Mode::Projector, "p"),
        ] {
            let r = ui
                .selectable_label(session.mode() == m, m.name())
                .on_hover_text(format!("key {key}"));
            if r.clicked() {
                step(out, Step::Mode(m));
            }
        }
    });
    ui.horizontal_wrapped(|ui| {
        ui.label("Stroke");
        for (t, key) in [
            (StrokeTool::Box, "b"),
            (StrokeTool::Circle, "c"),
            (StrokeTool::Lasso, "l"),
        ] {
            let r = ui
                .selectable_label(session.tool() == t, t.name())
                .on_hover_text(format!("key {key}"));
            if r.clicked() {
                step(out, Step::Tool(t));
            }
        }
    });
    ui.horizontal_wrapped(|ui| {
        let h = session.history();
        if ui
            .add_enabled(h.undo_len() > 0, egui::Button::new("Undo"))
            .on_hover_text("Ctrl+Z")
            .clicked()
        {
            step(out, Step::Undo);
        }
        if ui
            .add_enabled(h.redo_len() > 0, egui::Button::new("Redo"))
            .on_hover_text("Ctrl+Y")
            .clicked()
        {
            step(out, Step::Redo);
        }
        if ui.button("Fit view").on_hover_text("key f").clicked() {
            step(out, Step::Fit);
        }
        let r = ui.add_enabled(!session.selection().is_empty(), egui::Button::new("Reset object"));
        remember(st, "reset", &r);
        if r.clicked() {
            out.push(Action::ResetSelected);
        }
    });
}

fn objects(ui: &mut Ui, session: &Session, st: &mut PanelState, out: &mut Vec<Action>) {
    ui.horizontal(|ui| {
        ui.label("Objects");
        ui.add(egui::TextEdit::singleline(&mut st.filter).hint_text("filter"));
    });
    let filter = st.filter.to_lowercase();
    let sel = session.selection();
    egui::ScrollArea::vertical()
        .id_salt("objects")
        .max_height(180.0)
        .show(ui, |ui| {
            for (o, f) in session.scene().objects.iter().zip(&session.resolved().features) {
                if !filter.is_empty() && !o.name.to_lowercase().contains(&filter) {
                    continue;
                }
                ui.horizontal(|ui| {
                    let mut shown = f.visible;
                    if ui.checkbox(&mut shown, "").on_hover_text("visible").changed() {
                        let patch = ObjectStyle {
                            visible: Some(shown),
                            ..ObjectStyle::default()
                        };
                        out.push(Action::SetObjects(vec![o.id], patch));
                    }
                    let label = format!("{:>3} {}", o.id, o.name);
                    if ui.selectable_label(sel.contains(o.id), label).clicked() {
                        let mods = ui.input(|i| i.modifiers);
                        let mut ids = if mods.ctrl || mods.shift {
                            sel.ids().to_vec()
                        } else {
                            Vec::new()
                        };
                        match ids.iter().position(|&i| i == o.id) {
                            Some(k) if mods.ctrl => {
                                ids.remove(k);
                            }
                            Some(_) => {}
                            None => ids.push(o.id),
                        }
                        let reference = ids.contains(&o.id).then_some(o.id).or(ids.first().copied());
                        step(
                            out,
                            Step::Select {
                                ids,
                                names: Vec::new(),
                                reference,
                            },
                        );
                    }
                });
            }
        });
}

/// A dragged or typed number: shown as `pending` while dragged, committed
/// (returned) when the drag ends or a typed value is entered.
pub(super) fn number(
    ui: &mut Ui,
    st: &mut PanelState,
    name: &'static str,
    current: f64,
    widget: impl FnOnce(&mut f64) -> DragValue<'_>,
) -> Option<f64> {
    let mut v = match st.pending {
        Some((n, p)) if n == name => p,
        _ => current,
    };
    let r = ui.add(widget(&mut v));
    remember(st, name, &r);
    if r.changed() {
        st.pending = Some((name, v));
    }
    // egui updates a typed value with every keystroke: it is committed
    // when the field loses the focus (Return), a dragged one when the
    // drag ends, so that either is one edit.
    let dragging = r.dragged() && !r.drag_stopped();
    match st.pending {
        Some((n, p)) if n == name && !dragging && (r.drag_stopped() || !r.has_focus()) => {
            st.pending = None;
            (p != current).then_some(p)
        }
        _ => None,
    }
}

fn selected(ui: &mut Ui, session: &Session, st: &mut PanelState, out: &mut Vec<Action>) {
    let sel = session.selection();
    let Some(id) = sel.reference().or(sel.ids().first().copied()) else {
        ui.label("Double-click a part, or pick one above, to edit it.");
        return;
    };
    let k = id as usize - 1;
    let obj = &session.scene().objects[k];
    let f = &session.resolved().features[k];
    let styled = &session.object_styles()[k];
    let n = sel.ids().len();
    ui.heading(if n > 1 {
        format!("{} (+{} more)", obj.name, n - 1)
    } else {
        obj.name.clone()
    });
    let mut patch = ObjectStyle::default();
    egui::Grid::new("gradient").num_columns(2).show(ui, |ui| {
        let g = &f.gradient;
        ui.label("q (bands)");
        patch.q = number(ui, st, "q", g.q as f64, |v| {
            DragValue::new(v).range(0.0..=65535.0).speed(0.1).fixed_decimals(0)
        })
        .map(f64::round);
        ui.end_row();
        ui.label("f (fade)");
        patch.f = number(ui, st, "f", g.f, |v| DragValue::new(v).range(0.0..=1.0).speed(0.005));
        ui.end_row();
        ui.label("p (exponent)");
        patch.p = number(ui, st, "p", g.p, |v| DragValue::new(v).range(0.01..=100.0).speed(0.01));
        ui.end_row();
        ui.label("levels");
        ui.horizontal(|ui| {
            let lo = number(ui, st, "level_lo", f.levels[0], |v| {
                DragValue::new(v).range(0.0..=1.0).speed(0.005)
            });
            let hi = number(ui, st, "level_hi", f.levels[1], |v| {
                DragValue::new(v).range(0.0..=1.0).speed(0.005)
            });
            if lo.is_some() || hi.is_some() {
                patch.levels = Some([lo.unwrap_or(f.levels[0]), hi.unwrap_or(f.levels[1])]);
            }
        });
        ui.end_row();
        ui.label("shading");
        let mut model = f.shading;
        ComboBox::from_id_salt("shading")
            .selected_text(model.name())
            .show_ui(ui, |ui| {
                for m in ShadingModel::ALL {
                    ui.selectable_value(&mut model, m, m.name());
                }
            });
        if model != f.shading {
            patch.shading = Some(model);
        }
        ui.end_row();
    });
    let transfer = &session.resolved().transfers[f.transfer];
    if let Some(t) = transfer_editor(ui, st, transfer) {
        patch.transfer = Some(t);
    }
    style_controls::bands_and_lines(ui, session, st, f, &mut patch);
    if st.texture_for != Some(id) {
        st.texture_for = Some(id);
        st.texture_path = f
            .texture
            .as_ref()
            .map_or(String::new(), |t| t.texture.path.display().to_string());
    }
    // Images are read relative to the style, confined to its folder.
    let base = Path::new(st.save_path.trim()).parent().map_or(PathBuf::from("."), |p| {
        if p.as_os_str().is_empty() {
            PathBuf::from(".")
        } else {
            p.to_owned()
        }
    });
    style_controls::texture(ui, session, st, &base, f, &mut patch);
    projector(ui, st, f, styled, &mut patch);
    style_controls::fixed_direction(ui, st, styled, &mut patch);
    if patch != ObjectStyle::default() {
        step(out, Step::Set { patch: Box::new(patch) });
    }
}

fn transfer_editor(ui: &mut Ui, st: &mut PanelState, t: &TransferFn) -> Option<TransferFn> {
    let kind = match t {
        TransferFn::None => "none",
        TransferFn::Gray(_) => "gray",
        TransferFn::Curve { .. } => "curve",
        TransferFn::Image { .. } => "image",
        TransferFn::Colors(_) => "colors",
    };
    let mut chosen = kind;
    let mut result = None;
    ui.horizontal(|ui| {
        ui.label("transfer");
        ComboBox::from_id_salt("transfer")
            .selected_text(kind)
            .show_ui(ui, |ui| {
                for k in ["none", "gray", "curve", "image", "colors"] {
                    ui.selectable_value(&mut chosen, k, k);
                }
            });
    });
    if chosen != kind {
        return match chosen {
            "none" => Some(TransferFn::None),
            "gray" => Some(TransferFn::Gray(0.5)),
            "curve" => Some(TransferFn::Curve {
                points: vec![[0.0, 0.0], [0.5, 0.5], [1.0, 1.0]],
                interpolation: Interpolation::Smooth,
            }),
            "colors" => Some(style_controls::default_ramp()),
            _ => {
                st.message = Some(("type an image path and press Load".into(), false));
                None
            }
        };
    }
    match t {
        TransferFn::Gray(g) => {
            if let Some(v) = number(ui, st, "gray", *g, |v| DragValue::new(v).range(0.0..=1.0).speed(0.005)) {
                result = Some(TransferFn::Gray(v));
            }
        }
        TransferFn::Curve { points, interpolation } => {
            if let Some(p) = curve_editor(ui, st, points) {
                result = Some(TransferFn::Curve {
                    points: p,
                    interpolation: *interpolation,
                });
            }
            let mut smooth = *interpolation == Interpolation::Smooth;
            if ui.checkbox(&mut smooth, "smooth").changed() {
                result = Some(TransferFn::Curve {
                    points: points.clone(),
                    interpolation: if smooth {
                        Interpolation::Smooth
                    } else {
                        Interpolation::Linear
                    },
                });
            }
        }
        TransferFn::Colors(r) => {
            result = style_controls::ramp_editor(ui, st, r);
        }
        _ => {}
    }
    if chosen == "image" || matches!(t, TransferFn::Image { .. }) {
        ui.horizontal(|ui| {
            ui.add(egui::TextEdit::singleline(&mut st.image_path).hint_text("image.png"));
            if ui.button("Load").clicked() {
                match TransferFn::from_image(std::path::Path::new(st.image_path.trim())) {
                    Ok(f) => result = Some(f),
                    Err(e) => st.message = Some((e.full_message(), true)),
                }
            }
        });
    }
    result
}

/// Control points on a 1×1 plot: drag to move (x stays between its
/// neighbours), double-click to add, right-click to remove (two remain).
fn curve_editor(ui: &mut Ui, st: &mut PanelState, points: &[[f64; 2]]) -> Option<Vec<[f64; 2]>> {
    let size = Vec2::new(ui.available_width().min(260.0), 120.0);
    let (r, painter) = ui.allocate_painter(size, Sense::click_and_drag());
    remember(st, "curve", &r);
    let rect = r.rect;
    let to_screen = |p: [f64; 2]| {
        Pos2::new(
            rect.left() + p[0] as f32 * rect.width(),
            rect.bottom() - p[1] as f32 * rect.height(),
        )
    };
    let from_screen = |q: Pos2| {
        [
            ((q.x - rect.left()) / rect.width()).clamp(0.0, 1.0) as f64,
            ((rect.bottom() - q.y) / rect.height()).clamp(0.0, 1.0) as f64,
        ]
    };
    let mut shown: Vec<[f64; 2]> = st
        .curve_drag
        .as_ref()
        .map_or_else(|| points.to_vec(), |(p, _)| p.clone());
    let nearest = |q: Pos2, pts: &[[f64; 2]]| {
        pts.iter()
            .enumerate()
            .map(|(k, &p)| (k, to_screen(p).distance(q)))
            .filter(|&(_, d)| d < 10.0)
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .map(|(k, _)| k)
    };
    let mut commit = None;
    if r.drag_started() {
        // The point under the press, not under the pointer: it may have
        // moved on by the time the drag is recognised.
        let press = ui.input(|i| i.pointer.press_origin());
        if let Some(k) = press.or(r.interact_pointer_pos()).and_then(|q| nearest(q, &shown)) {
            st.curve_drag = Some((shown.clone(), k));
        }
    }
    if let (Some((pts, k)), Some(q)) = (st.curve_drag.as_mut(), r.interact_pointer_pos()) {
        let k = *k;
        let mut p = from_screen(q);
        let lo = if k == 0 { 0.0 } else { pts[k - 1][0] + 1e-3 };
        let hi = if k + 1 == pts.len() { 1.0 } else { pts[k + 1][0] - 1e-3 };
        p[0] = p[0].clamp(lo, hi.max(lo));
        pts[k] = p;
        shown = pts.clone();
    }
    if r.drag_stopped() {
        if let Some((pts, _)) = st.curve_drag.take() {
            commit = Some(pts);
        }
    }
    if r.double_clicked() {
        if let Some(q) = r.interact_pointer_pos() {
            let p = from_screen(q);
            let at = shown.iter().position(|s| s[0] > p[0]).unwrap_or(shown.len());
            let clear = |s: &[f64; 2]| (s[0] - p[0]).abs() > 1e-3;
            if at > 0 && at < shown.len() && shown.iter().all(clear) {
                shown.insert(at, p);
                commit = Some(shown.clone());
            }
        }
    }
    if r.secondary_clicked() && shown.len() > 2 {
        if let Some(k) = r.interact_pointer_pos().and_then(|q| nearest(q, &shown)) {
            shown.remove(k);
            commit = Some(shown.clone());
        }
    }
    painter.rect_stroke(rect, 2.0, Stroke::new(1.0, Color32::GRAY), egui::StrokeKind::Inside);
    let curve = TransferFn::Curve {
        points: shown.clone(),
        interpolation: Interpolation::Smooth,
    };
    let line: Vec<Pos2> = (0..=64)
        .map(|i| {
            let x = i as f64 / 64.0;
            to_screen([x, curve.eval(x)])
        })
        .collect();
    painter.add(egui::Shape::line(line, Stroke::new(1.5, Color32::LIGHT_BLUE)));
    for &p in &shown {
        painter.circle_filled(to_screen(p), 4.0, Color32::WHITE);
    }
    commit.filter(|c| crate::transfer::check_curve(c).is_ok())
}

fn projector(
    ui: &mut Ui,
    st: &mut PanelState,
    f: &crate::look::FeatureSet,
    styled: &ObjectStyle,
    patch: &mut ObjectStyle,
) {
    let pr = &f.projector;
    egui::Grid::new("projector").num_columns(2).show(ui, |ui| {
        ui.label("direction");
        let source = styled.direction.unwrap_or(DirectionSource::Oobb);
        let name = |d: &DirectionSource| match d {
            DirectionSource::Oobb => "oobb",
            DirectionSource::Aabb => "aabb",
            DirectionSource::Diameter => "diameter",
            DirectionSource::Fixed(_) => "fixed",
        };
        let mut chosen = name(&source);
        ComboBox::from_id_salt("direction")
            .selected_text(chosen)
            .show_ui(ui, |ui| {
                for k in ["oobb", "aabb", "diameter", "fixed"] {
                    ui.selectable_value(&mut chosen, k, k);
                }
            });
        if chosen != name(&source) {
            patch.direction = Some(match chosen {
                "oobb" => DirectionSource::Oobb,
                "aabb" => DirectionSource::Aabb,
                "diameter" => DirectionSource::Diameter,
                _ => DirectionSource::Fixed(pr.direction),
            });
        }
        ui.end_row();
        ui.label("symmetric");
        let mut sym = styled.symmetric.unwrap_or(false);
        if ui.checkbox(&mut sym, "").changed() {
            patch.symmetric = Some(sym);
        }
        ui.end_row();
        ui.label("scale");
        patch.scale = number(ui, st, "scale", pr.scale, |v| {
            DragValue::new(v).range(1e-3..=1e3).speed(0.01)
        });
        ui.end_row();
        ui.label("anchor");
        ui.horizontal(|ui| {
            let a = pr.anchor;
            let speed = pr.extent * pr.scale * 0.005;
            let x = number(ui, st, "anchor_x", a.x, |v| DragValue::new(v).speed(speed));
            let y = number(ui, st, "anchor_y", a.y, |v| DragValue::new(v).speed(speed));
            let z = number(ui, st, "anchor_z", a.z, |v| DragValue::new(v).speed(speed));
            if x.is_some() || y.is_some() || z.is_some() {
                patch.anchor = Some(DVec3::new(x.unwrap_or(a.x), y.unwrap_or(a.y), z.unwrap_or(a.z)));
            }
        });
        ui.end_row();
    });
}

/// Enhancement (edges, unsharp masking of depth) and the display colours.
fn scene_settings(ui: &mut Ui, session: &Session, st: &mut PanelState, out: &mut Vec<Action>) {
    let now = session.scene_settings();
    let mut s = now;
    egui::CollapsingHeader::new("Enhancement and colours")
        .default_open(true)
        .show(ui, |ui| {
            egui::Grid::new("scene").num_columns(2).show(ui, |ui| {
                let e = &mut s.edges;
                ui.label("edges");
                ui.horizontal(|ui| {
                    ui.checkbox(&mut e.enabled, "on");
                    ui.checkbox(&mut e.object_id, "between parts");
                });
                ui.end_row();
                ui.label("normal threshold");
                if let Some(v) = number(ui, st, "normal_threshold", e.normal_threshold, |v| {
                    DragValue::new(v).range(0.0..=2.0).speed(0.005)
                }) {
                    e.normal_threshold = v;
                }
                ui.end_row();
                ui.label("depth threshold");
                if let Some(v) = number(ui, st, "depth_threshold", e.depth_threshold, |v| {
                    DragValue::new(v).range(0.0..=10.0).speed(0.001)
                }) {
                    e.depth_threshold = v;
                }
                ui.end_row();
                ui.label("edge strength");
                if let Some(v) = number(ui, st, "strength", e.strength, |v| {
                    DragValue::new(v).range(0.0..=1.0).speed(0.005)
                }) {
                    e.strength = v;
                }
                ui.end_row();
                let u = &mut s.unsharp;
                ui.label("unsharp mask");
                ui.checkbox(&mut u.enabled, "on");
                ui.end_row();
                ui.label("σ (pixels)");
                if let Some(v) = number(ui, st, "sigma", u.sigma, |v| {
                    DragValue::new(v).range(0.5..=16.0).speed(0.02)
                }) {
                    u.sigma = v;
                }
                ui.end_row();
                ui.label("λ");
                if let Some(v) = number(ui, st, "lambda", u.lambda, |v| {
                    DragValue::new(v).range(0.0..=1e6).speed(0.05)
                }) {
                    u.lambda = v;
                }
                ui.end_row();
                style_controls::scene_extras(ui, st, &mut s);
                for (label, c, names) in [
                    ("background", &mut s.display.background, ["bg_r", "bg_g", "bg_b"]),
                    ("highlight", &mut s.display.highlight, ["hl_r", "hl_g", "hl_b"]),
                ] {
                    ui.label(label);
                    ui.horizontal(|ui| {
                        for (x, name) in c.iter_mut().zip(names) {
                            if let Some(v) =
                                number(ui, st, name, *x, |v| DragValue::new(v).range(0.0..=1.0).speed(0.005))
                            {
                                *x = v;
                            }
                        }
                        let rgb = c.map(|x| (x.clamp(0.0, 1.0) * 255.0).round() as u8);
                        let (r, p) = ui.allocate_painter(Vec2::splat(16.0), Sense::hover());
                        p.rect_filled(r.rect, 2.0, Color32::from_rgb(rgb[0], rgb[1], rgb[2]));
                    });
                    ui.end_row();
                }
            });
        });
    if s != now {
        out.push(Action::Scene(s));
    }
}

fn file(ui: &mut Ui, info: &PanelInfo<'_>, st: &mut PanelState, out: &mut Vec<Action>) {
    ui.horizontal(|ui| {
        ui.add(egui::TextEdit::singleline(&mut st.save_path).desired_width(200.0));
        let label = if info.unsaved { "Save*" } else { "Save" };
        let r = ui.button(label).on_hover_text("Ctrl+S");
        remember(st, "save", &r);
        if r.clicked() {
            out.push(Action::Save(PathBuf::from(st.save_path.trim())));
        }
        // Only where RenderDoc is in the process (`--capture`, renderdoccmd).
        if info.can_capture {
            let r = ui
                .button("Capture")
                .on_hover_text("F12: a RenderDoc capture of the next frame");
            remember(st, "capture", &r);
            if r.clicked() {
                out.push(Action::Capture);
            }
        }
    });
    if let Some((m, error)) = &st.message {
        let colour = if *error {
            Color32::LIGHT_RED
        } else {
            Color32::LIGHT_GREEN
        };
        ui.colored_label(colour, m);
    }
}

fn status(ui: &mut Ui, session: &Session, info: &PanelInfo<'_>, st: &mut PanelState) {
    let s = &session.scene().stats;
    let fps = info.stats.fps().map_or("–".into(), |f| format!("{f:.1}"));
    ui.small(format!("FPS {fps}   {}", info.stats.pass_line()));
    ui.small(format!(
        "{} objects, {} draws, {} triangles",
        session.scene().objects.len(),
        s.draws,
        s.triangles
    ));
    let r = ui.small(info.device);
    remember(st, "status", &r);
}
