//! The panel's controls for the style features beyond the paper's widget
//! set: colour ramps, projected textures, metric bands and contour lines,
//! the formula and a fixed direction (per object, for the selection), and
//! the contrast mode, transparency, samples and transfer resolution (for
//! the scene). Each returns a patch that becomes one undo step, as the
//! panel's other fields do; a value the session would refuse is shown
//! beside its field and not sent.

use std::path::Path;
use std::sync::Arc;

use egui::{Color32, ComboBox, DragValue, Ui};

use super::panel::{number, remember, PanelState};
use crate::color_ramp::{ColorRamp, RampSpace};
use crate::interact::{SceneSettings, Session};
use crate::look::{Contours, DirectionSource, FeatureSet, ObjectStyle};
use crate::projected_texture::{ProjectedTexture, MAX_REPEAT};
use crate::style::values::Named;
use crate::transfer::TransferFn;

/// A combo box over every value of a named setting; while it is open,
/// each item is a widget `NAME=VALUE`.
fn choice<T: Named + PartialEq>(ui: &mut Ui, st: &mut PanelState, name: &'static str, value: &mut T) {
    let r = ComboBox::from_id_salt(name)
        .selected_text(value.name())
        .show_ui(ui, |ui| {
            for &t in T::ALL {
                let r = ui.selectable_value(value, t, t.name());
                remember(st, static_name(name, &format!("={}", t.name())), &r);
            }
        })
        .response;
    remember(st, name, &r);
}

/// The refusal shown beside field `name`, if it is that field's; in a
/// grid, a row of its own.
fn field_error(ui: &mut Ui, st: &PanelState, name: &str, grid: bool) {
    if let Some((n, m)) = &st.field_error {
        if *n == name {
            if grid {
                ui.label("");
            }
            ui.colored_label(Color32::LIGHT_RED, m);
            if grid {
                ui.end_row();
            }
        }
    }
}

/// Keeps `patch` if the session would take it for the selection, else
/// shows the refusal beside `name` and drops it.
fn checked(session: &Session, st: &mut PanelState, name: &'static str, patch: ObjectStyle, out: &mut ObjectStyle) {
    match session.check_on_selection(&patch) {
        Ok(()) => {
            if st.field_error.as_ref().is_some_and(|(n, _)| *n == name) {
                st.field_error = None;
            }
            out.overlay(&patch);
        }
        Err(e) => st.field_error = Some((name, format!("{e:#}"))),
    }
}

/// The stops of a colour ramp: position, colour, remove; add; space.
pub fn ramp_editor(ui: &mut Ui, st: &mut PanelState, ramp: &ColorRamp) -> Option<TransferFn> {
    let mut stops = ramp.stops.clone();
    let mut space = ramp.space;
    let mut changed = false;
    let mut remove = None;
    egui::Grid::new("ramp").num_columns(3).show(ui, |ui| {
        let n = stops.len();
        for k in 0..n {
            let lo = if k == 0 { 0.0 } else { stops[k - 1].0 + 1e-3 };
            let hi = if k + 1 == n { 1.0 } else { stops[k + 1].0 - 1e-3 };
            let name: &'static str = static_name("ramp_stop_", &k.to_string());
            if let Some(x) = number(ui, st, name, stops[k].0, |v| {
                DragValue::new(v).range(lo..=hi.max(lo)).speed(0.002).fixed_decimals(3)
            }) {
                stops[k].0 = x.clamp(lo, hi.max(lo));
                changed = true;
            }
            if let Some(c) = color(ui, st, static_name("ramp_color_", &k.to_string()), stops[k].1) {
                stops[k].1 = c;
                changed = true;
            }
            if n > *crate::color_ramp::STOPS.start() && ui.small_button("−").on_hover_text("remove").clicked() {
                remove = Some(k);
            }
            ui.end_row();
        }
    });
    if let Some(k) = remove {
        stops.remove(k);
        changed = true;
    }
    ui.horizontal(|ui| {
        let r = ui.add_enabled(
            stops.len() < *crate::color_ramp::STOPS.end(),
            egui::Button::new("add stop"),
        );
        remember(st, "ramp_add", &r);
        if r.clicked() {
            // In the middle of the widest gap, with the colour there.
            let k = (0..stops.len() - 1)
                .max_by(|&a, &b| {
                    let w = |i: usize| stops[i + 1].0 - stops[i].0;
                    w(a).total_cmp(&w(b))
                })
                .unwrap_or(0);
            let x = (stops[k].0 + stops[k + 1].0) / 2.0;
            stops.insert(k + 1, (x, ramp.eval(x)));
            changed = true;
        }
        let before = space;
        choice(ui, st, "ramp_space", &mut space);
        changed |= space != before;
    });
    if !changed {
        return None;
    }
    match ColorRamp::new(stops, space) {
        Ok(r) => Some(TransferFn::Colors(r)),
        Err(e) => {
            st.field_error = Some(("ramp", e));
            None
        }
    }
}

/// A widget name made of two parts, made once and kept: the panel's names
/// are static, and these are few (a stop index up to `STOPS.end()`, or a
/// setting's value).
fn static_name(prefix: &'static str, suffix: &str) -> &'static str {
    use std::collections::HashMap;
    use std::sync::Mutex;
    static NAMES: Mutex<Option<HashMap<(&'static str, String), &'static str>>> = Mutex::new(None);
    let mut g = NAMES.lock().unwrap_or_else(|e| e.into_inner());
    g.get_or_insert_with(HashMap::new)
        .entry((prefix, suffix.to_owned()))
        .or_insert_with(|| Box::leak(format!("{prefix}{suffix}").into_boxed_str()))
}

/// A colour button with egui's picker; a change is committed when no
/// drag is under way (a drag across the picker is one edit).
fn color(ui: &mut Ui, st: &mut PanelState, name: &'static str, current: [f64; 3]) -> Option<[f64; 3]> {
    let mut rgb = match &st.pending_color {
        Some((n, c)) if *n == name => *c,
        _ => current.map(|x| x as f32),
    };
    let r = egui::color_picker::color_edit_button_rgb(ui, &mut rgb);
    remember(st, name, &r);
    if r.changed() {
        st.pending_color = Some((name, rgb));
    }
    let dragging = ui.ctx().dragged_id().is_some();
    match st.pending_color {
        Some((n, c)) if n == name && !dragging => {
            st.pending_color = None;
            let c = c.map(|x| (x as f64).clamp(0.0, 1.0));
            // The picker keeps its own HSV copy: its round trip through f32
            // moves an unchanged colour by ~1e-7, which is no edit.
            c.iter().zip(current).any(|(a, b)| (a - b).abs() > 1e-4).then_some(c)
        }
        _ => None,
    }
}

/// The selected objects' projected texture: an image path (confined to
/// the style's folder, as a style file's images are), repeats and mix.
pub fn texture(
    ui: &mut Ui,
    session: &Session,
    st: &mut PanelState,
    base: &Path,
    f: &FeatureSet,
    patch: &mut ObjectStyle,
) {
    let current = f.texture.as_ref().map(|t| &t.texture);
    ui.label("texture");
    ui.horizontal(|ui| {
        let r = ui.add(
            egui::TextEdit::singleline(&mut st.texture_path)
                .hint_text("image.png")
                .desired_width(150.0),
        );
        remember(st, "texture_image", &r);
        let entered = r.lost_focus() && ui.input(|i| i.key_pressed(egui::Key::Enter));
        if ui.button("Load").clicked() || entered {
            let (repeat, mix) = current.map_or(([1.0, 1.0], 1.0), |t| (t.repeat, t.mix));
            match ProjectedTexture::load_confined(base, st.texture_path.trim(), repeat, mix) {
                Ok(t) => {
                    let p = ObjectStyle {
                        texture: Some(Some(Arc::new(t))),
                        ..ObjectStyle::default()
                    };
                    checked(session, st, "texture_image", p, patch);
                }
                Err(e) => st.field_error = Some(("texture_image", e)),
            }
        }
        if current.is_some() && ui.button("none").clicked() {
            patch.texture = Some(None);
            st.texture_path.clear();
        }
    });
    field_error(ui, st, "texture_image", false);
    let Some(t) = current else { return };
    ui.horizontal(|ui| {
        let mut next = t.clone();
        let mut edited = false;
        ui.label("repeat");
        for (k, name) in [(0, "texture_repeat_u"), (1, "texture_repeat_v")] {
            if let Some(v) = number(ui, st, name, t.repeat[k], |v| {
                DragValue::new(v).range(1e-3..=MAX_REPEAT).speed(0.05)
            }) {
                next.repeat[k] = v;
                edited = true;
            }
        }
        ui.label("mix");
        if let Some(v) = number(ui, st, "texture_mix", t.mix, |v| {
            DragValue::new(v).range(0.0..=1.0).speed(0.005)
        }) {
            next.mix = v;
            edited = true;
        }
        if edited {
            patch.texture = Some(Some(Arc::new(next)));
        }
    });
}

/// Metric bands and contour lines; the formula; a fixed direction.
pub fn bands_and_lines(ui: &mut Ui, session: &Session, st: &mut PanelState, f: &FeatureSet, patch: &mut ObjectStyle) {
    egui::Grid::new("bands").num_columns(2).show(ui, |ui| {
        ui.label("band length")
            .on_hover_text("bands of this length in scene units; 0: q bands");
        let now = f.band_length.unwrap_or(0.0);
        if let Some(b) = number(ui, st, "band_length", now, |v| {
            DragValue::new(v).range(0.0..=f64::MAX).speed(0.01)
        }) {
            let p = if b > 0.0 {
                ObjectStyle {
                    band_length: Some(b),
                    ..ObjectStyle::default()
                }
            } else {
                // Back to counted bands, as many as there were.
                ObjectStyle {
                    q: Some(f.bands().round().max(1.0)),
                    ..ObjectStyle::default()
                }
            };
            checked(session, st, "band_length", p, patch);
        }
        ui.end_row();
        field_error(ui, st, "band_length", true);
        let c = f.contours.unwrap_or(Contours {
            width_px: 1.0,
            strength: 0.0,
        });
        ui.label("contours")
            .on_hover_text("lines at the band boundaries; strength 0: none");
        ui.horizontal(|ui| {
            let w = number(ui, st, "contours_width", c.width_px, |v| {
                DragValue::new(v).range(Contours::WIDTH_PX).speed(0.02).suffix(" px")
            });
            let s = number(ui, st, "contours_strength", c.strength, |v| {
                DragValue::new(v).range(Contours::STRENGTH).speed(0.005)
            });
            if w.is_some() || s.is_some() {
                let p = ObjectStyle {
                    contours: Some(Contours {
                        width_px: w.unwrap_or(c.width_px),
                        strength: s.unwrap_or(c.strength),
                    }),
                    ..ObjectStyle::default()
                };
                checked(session, st, "contours", p, patch);
            }
        });
        ui.end_row();
        field_error(ui, st, "contours", true);
        ui.label("formula");
        let mut formula = f.gradient.formula;
        choice(ui, st, "formula", &mut formula);
        if formula != f.gradient.formula {
            patch.formula = Some(formula);
        }
        ui.end_row();
    });
}

/// The direction's components, where it is fixed.
pub fn fixed_direction(ui: &mut Ui, st: &mut PanelState, styled: &ObjectStyle, patch: &mut ObjectStyle) {
    let Some(DirectionSource::Fixed(d)) = styled.direction else {
        return;
    };
    ui.horizontal(|ui| {
        ui.label("d");
        let mut next = d;
        let mut edited = false;
        for (k, name) in [(0, "direction_x"), (1, "direction_y"), (2, "direction_z")] {
            if let Some(v) = number(ui, st, name, d[k], |v| DragValue::new(v).range(-1.0..=1.0).speed(0.005)) {
                next[k] = v;
                edited = true;
            }
        }
        // A zero vector has no direction: refused by the session.
        if edited {
            patch.direction = Some(DirectionSource::Fixed(next));
        }
    });
}

/// The scene-wide settings beyond enhancement and colours.
pub fn scene_extras(ui: &mut Ui, st: &mut PanelState, s: &mut SceneSettings) {
    ui.label("contrast")
        .on_hover_text("how levels that nothing sets are chosen");
    choice(ui, st, "contrast", &mut s.contrast);
    ui.end_row();
    ui.label("transparent");
    let r = ui.checkbox(&mut s.display.transparent, "background left out");
    remember(st, "transparent", &r);
    ui.end_row();
    ui.label("samples");
    let shown = s.display.samples.map_or("default".to_string(), |n| n.to_string());
    let r = ComboBox::from_id_salt("samples")
        .selected_text(shown)
        .show_ui(ui, |ui| {
            ui.selectable_value(&mut s.display.samples, None, "default");
            for n in crate::render::settings::SAMPLE_COUNTS {
                ui.selectable_value(&mut s.display.samples, Some(n), n.to_string());
            }
        })
        .response;
    remember(st, "samples", &r);
    ui.end_row();
    ui.label("transfer texels");
    if let Some(v) = number(ui, st, "transfer_texels", s.transfer_texels as f64, |v| {
        let r = crate::look::Look::TRANSFER_TEXELS;
        DragValue::new(v)
            .range(*r.start() as f64..=*r.end() as f64)
            .speed(4.0)
            .fixed_decimals(0)
    }) {
        s.transfer_texels = v.round() as u32;
    }
    ui.end_row();
}

/// The ramp a transfer switched to "colors" starts with.
pub fn default_ramp() -> TransferFn {
    TransferFn::Colors(ColorRamp {
        stops: vec![(0.0, [0.10, 0.20, 0.45]), (1.0, [0.95, 0.90, 0.80])],
        space: RampSpace::Oklab,
    })
}
