//! The per-frame trace line (`PROJTEX_VIEW_TRACE=1`) and the resource
//! counts it carries.

use super::Live;
use crate::view::status::{trace_line, PanelTrace, Resources};

impl Live {
    pub(super) fn print_trace(&self) {
        let message = self.panel.message.as_ref().map(|(m, _)| m.as_str());
        eprintln!(
            "{}",
            trace_line(
                &self.session,
                &self.stats,
                &self.layout,
                self.window_id,
                self.focused,
                PanelTrace {
                    widgets: &self.panel.widgets,
                    message,
                    exporting: self.export.as_ref().map(|j| j.line()).as_deref(),
                    prompt: self.prompt,
                    field_error: self.panel.field_error.as_ref().map(|(n, m)| (*n, m.as_str())),
                    autosave: self.autosave.as_ref().map(|a| a.0.to_str().unwrap_or("")),
                },
                self.resources(),
            )
        );
    }

    pub(super) fn resources(&self) -> Resources {
        let (a, b) = self.device.allocation_report();
        let (ua, ub) = self.presenter.ui.allocation_report();
        Resources {
            vk_objects: self.device.live_objects(),
            gpu_allocations: a + ua,
            gpu_bytes: b,
            ui_bytes: ub,
            egui_textures: self.presenter.ui.textures(),
            retired_pending: self.device.retired_pending(),
            rss_kb: crate::view::status::rss_kb(),
        }
    }
}
