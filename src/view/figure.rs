//! The panel's figure section and the export it starts: named views and the
//! projection (the keys `1`–`9` and `o` as buttons), and "Export PNG",
//! which renders the edited style through the same code as `projtex
//! render` (`app::render_scene`, on a device of its own, on a thread of its
//! own) so that the window stays responsive and the file is the one
//! `projtex render --style <saved> --width W --height H` writes.

use std::path::PathBuf;
use std::thread::JoinHandle;
use std::time::Instant;

use anyhow::{bail, Context, Result};
use egui::{ComboBox, DragValue, Ui};

use super::panel::{number, remember, Action, PanelState};
use crate::app::{self, RenderJob};
use crate::framing::ProjectionKind;
use crate::gpu::Device;
use crate::interact::session::NAMED_VIEW_KEYS;
use crate::interact::{Event, Key, Modifiers, Session};
use crate::render::frame_memory::frame_bytes;
use crate::render::settings::{sample_layout, DEFAULT_SAMPLES, SAMPLE_COUNTS};

/// What the export form holds between frames.
#[derive(Clone, Debug)]
pub struct ExportForm {
    pub path: String,
    /// 0: the image area's size.
    pub size: [u32; 2],
    pub samples: u32,
    pub transparent: bool,
}

impl Default for ExportForm {
    fn default() -> Self {
        Self {
            path: "projtex-style.png".into(),
            size: [0, 0],
            samples: DEFAULT_SAMPLES,
            transparent: false,
        }
    }
}

/// An export the panel asks for.
#[derive(Clone, Debug, PartialEq)]
pub struct ExportRequest {
    pub path: PathBuf,
    pub size: [u32; 2],
    pub samples: u32,
    pub transparent: bool,
}

fn key(out: &mut Vec<Action>, c: char) {
    out.push(Action::Event(Event::Key {
        key: Key::Char(c),
        modifiers: Modifiers::default(),
    }));
}

pub fn show(ui: &mut Ui, session: &Session, st: &mut PanelState, exporting: Option<&str>, out: &mut Vec<Action>) {
    ui.horizontal_wrapped(|ui| {
        ui.label("View");
        for (k, v) in NAMED_VIEW_KEYS.iter().enumerate() {
            let c = char::from(b'1' + k as u8);
            if ui.button(v.name()).on_hover_text(format!("key {c}")).clicked() {
                key(out, c);
            }
        }
        let ortho = session.camera().is_orthographic();
        let r = ui.selectable_label(ortho, "orthographic").on_hover_text("key o");
        remember(st, "orthographic", &r);
        if r.clicked() {
            key(out, 'o');
        }
    });
    view_numbers(ui, session, st, out);
    let image = session.extent();
    let f = &mut st.export;
    let mut widgets = Vec::new();
    ui.horizontal(|ui| {
        let r = ui.add(egui::TextEdit::singleline(&mut f.path).desired_width(200.0));
        widgets.push(("export_path", r));
        let r = ui.add_enabled(exporting.is_none(), egui::Button::new("Export PNG"));
        widgets.push(("export", r.clone()));
        if r.clicked() {
            let size = [0, 1].map(|k| if f.size[k] == 0 { image[k] } else { f.size[k] });
            out.push(Action::Export(ExportRequest {
                path: PathBuf::from(f.path.trim()),
                size,
                samples: f.samples,
                transparent: f.transparent,
            }));
        }
    });
    ui.horizontal(|ui| {
        ui.label("size");
        for (k, name) in [(0, "export_width"), (1, "export_height")] {
            let r = ui.add(DragValue::new(&mut f.size[k]).range(0..=65536).speed(8.0));
            widgets.push((name, r));
        }
        ui.small(format!("0: {}×{}", image[0], image[1]));
    });
    ui.horizontal(|ui| {
        let r = ComboBox::from_id_salt("export_samples")
            .selected_text(format!("{} samples", f.samples))
            .show_ui(ui, |ui| {
                for n in SAMPLE_COUNTS {
                    ui.selectable_value(&mut f.samples, n, format!("{n}"));
                }
            })
            .response;
        widgets.push(("export_samples", r));
        let r = ui.checkbox(&mut f.transparent, "transparent");
        widgets.push(("export_transparent", r));
    });
    if let Some(line) = exporting {
        ui.label(line);
    }
    for (name, r) in widgets {
        remember(st, name, &r);
    }
}

/// The saved view's numbers: the orbit, and the perspective field of view
/// or the orthographic height (the mouse pans the target).
fn view_numbers(ui: &mut Ui, session: &Session, st: &mut PanelState, out: &mut Vec<Action>) {
    let now = session.view();
    let mut v = now;
    ui.horizontal(|ui| {
        ui.label("az");
        if let Some(a) = number(ui, st, "view_azimuth", now.orbit.azimuth_deg, |x| {
            DragValue::new(x).speed(0.5).suffix("°")
        }) {
            v.orbit.azimuth_deg = a;
        }
        ui.label("el");
        if let Some(e) = number(ui, st, "view_elevation", now.orbit.elevation_deg, |x| {
            DragValue::new(x).range(-90.0..=90.0).speed(0.5).suffix("°")
        }) {
            v.orbit.elevation_deg = e;
        }
        ui.label("zoom");
        if let Some(z) = number(ui, st, "view_zoom", now.orbit.zoom, |x| {
            DragValue::new(x).range(1e-3..=1e3).speed(0.01)
        }) {
            v.orbit.zoom = z;
        }
    });
    ui.horizontal(|ui| match now.projection {
        ProjectionKind::Perspective => {
            ui.label("field of view");
            if let Some(f) = number(ui, st, "view_fov_y", now.fov_y_deg, |x| {
                DragValue::new(x)
                    .range(crate::framing::FOV_Y_DEG)
                    .speed(0.2)
                    .suffix("°")
            }) {
                v.fov_y_deg = f;
            }
        }
        ProjectionKind::Orthographic => {
            ui.label("height");
            let h = session.camera().frame_height();
            if let Some(h) = number(ui, st, "view_height", h, |x| {
                DragValue::new(x).range(1e-9..=f64::MAX).speed(h * 0.005)
            }) {
                v.height = Some(h);
            }
        }
    });
    if v != now {
        out.push(Action::View(v));
    }
}

/// A running export.
pub struct ExportJob {
    pub request: ExportRequest,
    pub started: Instant,
    handle: JoinHandle<Result<()>>,
}

/// Checks a request against the device's limits and memory before anything
/// is allocated; the message names the limit or the memory needed.
pub fn check(device: &Device, r: &ExportRequest) -> Result<()> {
    if r.path.as_os_str().is_empty() {
        bail!("type a file name to export the image to");
    }
    let max = device.properties.limits.max_image_dimension2_d;
    let (stride, _) = sample_layout(r.samples);
    let [w, h] = r.size;
    if w == 0 || h == 0 {
        bail!("an export of {w}×{h} pixels is empty");
    }
    if w.max(h) as u64 * stride as u64 > max as u64 {
        bail!(
            "{w}×{h} with {} samples per pixel needs {}×{} targets; {} allows {max} at most",
            r.samples,
            w as u64 * stride as u64,
            h as u64 * stride as u64,
            device.name
        );
    }
    let need = frame_bytes(r.size, r.samples);
    device
        .check_fits(&format!("{w}×{h} with {} samples per pixel", r.samples), need)
        .map_err(anyhow::Error::from)?;
    Ok(())
}

/// Starts rendering the session's edited style at the request's size on a
/// thread and device of their own, then writes the PNG atomically.
pub fn start(session: &Session, r: ExportRequest) -> Result<ExportJob> {
    let scene = session.scene().clone();
    let style = session.edited_style();
    let device_name = Some(session.device().name.clone());
    let job = RenderJob {
        samples: Some(r.samples),
        transparent: r.transparent,
        device: device_name,
        ..RenderJob::new(r.size)
    };
    let path = r.path.clone();
    let handle = std::thread::Builder::new()
        .name("export".into())
        .spawn(move || -> Result<()> {
            let report = app::render_scene(scene, style, &job)?;
            Ok(crate::output::write_png(&path, &report.image)?)
        })
        .context("starting the export")?;
    Ok(ExportJob {
        request: r,
        started: Instant::now(),
        handle,
    })
}

impl ExportJob {
    /// The progress line while it runs.
    pub fn line(&self) -> String {
        let [w, h] = self.request.size;
        format!(
            "exporting {w}×{h}, {} samples per pixel … {:.1} s",
            self.request.samples,
            self.started.elapsed().as_secs_f64()
        )
    }

    pub fn finished(&self) -> bool {
        self.handle.is_finished()
    }

    /// The outcome, once [`ExportJob::finished`].
    pub fn join(self) -> Result<PathBuf> {
        let path = self.request.path.clone();
        match self.handle.join() {
            Ok(r) => r.map(|()| path),
            Err(_) => bail!("the export of {} stopped unexpectedly", path.display()),
        }
    }
}
