//! What the status line shows (frame rate, per-pass GPU times, counts),
//! and the one-line JSON trace of each frame that the window tests read
//! (`PROJTEX_VIEW_TRACE=1`).

use std::collections::VecDeque;
use std::time::{Duration, Instant};

use serde_json::json;

use crate::interact::Session;
use crate::render::PassTiming;

/// Frames older than this do not count towards the frame rate.
const WINDOW: Duration = Duration::from_secs(2);

#[derive(Default)]
pub struct FrameStats {
    times: VecDeque<Instant>,
    /// Per-pass GPU times of the last scene frame.
    pub passes: Vec<PassTiming>,
    /// GPU time of the last finished blit + panel pass.
    pub ui_ms: Option<f64>,
    pub frames: u64,
    pub scene_frames: u64,
    /// CPU time of the last frame, from taking input to presenting.
    pub cpu_ms: f64,
    /// CPU time of the panel's edits in the last frame that had any.
    pub edit_ms: Option<f64>,
}

impl FrameStats {
    pub fn presented(&mut self, now: Instant, ui_ms: Option<f64>) {
        self.frames += 1;
        if ui_ms.is_some() {
            self.ui_ms = ui_ms;
        }
        self.times.push_back(now);
        while self.times.front().is_some_and(|&t| now.duration_since(t) > WINDOW) {
            self.times.pop_front();
        }
    }

    /// Frames per second over the last two seconds of continuous drawing;
    /// `None` when fewer than two frames were drawn in that time (idle).
    pub fn fps(&self) -> Option<f64> {
        let (first, last) = (self.times.front()?, self.times.back()?);
        let span = last.duration_since(*first).as_secs_f64();
        (self.times.len() >= 2 && span > 0.0).then(|| (self.times.len() - 1) as f64 / span)
    }

    fn pass_ms(&self, name: &str) -> Option<f64> {
        self.passes.iter().find(|p| p.name == name).and_then(|p| p.gpu_ms)
    }

    /// `gbuffer 1.23  enhance …  display …  ui …` in milliseconds.
    pub fn pass_line(&self) -> String {
        let f = |v: Option<f64>| v.map_or("–".into(), |m| format!("{m:.2}"));
        format!(
            "gbuffer {}  enhance {}  display {}  ui {} ms",
            f(self.pass_ms("gbuffer")),
            f(self.pass_ms("enhance")),
            f(self.pass_ms("display")),
            f(self.ui_ms)
        )
    }
}

/// Where things are on the window, for the trace.
pub struct Layout {
    pub window: [u32; 2],
    /// Image area: x, y, width, height in window pixels.
    pub image: [u32; 4],
    pub panel: bool,
}

/// What the trace line says of the panel.
pub struct PanelTrace<'a> {
    /// Where named widgets were drawn (points).
    pub widgets: &'a [(&'static str, [f32; 4])],
    pub message: Option<&'a str>,
    /// The running export's progress line.
    pub exporting: Option<&'a str>,
    /// The quit prompt, while it is shown.
    pub prompt: bool,
    /// A refusal shown beside a field: the field and the message.
    pub field_error: Option<(&'a str, &'a str)>,
    /// The autosave offered at start, while it is offered.
    pub autosave: Option<&'a str>,
}

/// What the window holds, counted where it is owned: Vulkan objects by
/// their wrappers, GPU memory by the allocators (renderer and UI), egui's
/// textures by the UI pass. RSS is reported, never compared: the driver's
/// own allocations move it.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Resources {
    pub vk_objects: i64,
    pub gpu_allocations: usize,
    /// The renderer's bytes, as asked for.
    pub gpu_bytes: u64,
    /// The UI's bytes: its mesh buffers grow to the largest mesh drawn so
    /// far and never shrink, so this moves with the panel's text.
    pub ui_bytes: u64,
    pub egui_textures: usize,
    /// Objects in the deletion queue (counted in `vk_objects` until then).
    pub retired_pending: usize,
    pub rss_kb: u64,
}

/// Resident memory of this process in kB (0 where /proc has none).
pub fn rss_kb() -> u64 {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines()
                .find_map(|l| l.strip_prefix("VmRSS:"))
                .and_then(|v| v.split_whitespace().next())
                .and_then(|v| v.parse().ok())
        })
        .unwrap_or(0)
}

/// One frame's state as a JSON line.
pub fn trace_line(
    session: &Session,
    stats: &FrameStats,
    layout: &Layout,
    window_id: u64,
    focused: bool,
    panel: PanelTrace<'_>,
    res: Resources,
) -> String {
    let sel = session.selection();
    let (errors, warnings) = session.validation().map_or((0, 0), |l| (l.errors(), l.warnings()));
    let view = session.view();
    let v = json!({
        "frame": stats.frames,
        "scene_frames": stats.scene_frames,
        "window_id": window_id,
        "window": layout.window,
        "image": layout.image,
        // What the session renders at: the image area's size, or the size
        // kept where a larger one did not fit in memory.
        "extent": session.extent(),
        "panel": layout.panel,
        "focused": focused,
        "scene": session.scene().name,
        "mode": session.mode().name(),
        "antialiased": session.has_still(),
        "view": {
            "projection": view.projection.name(),
            "azimuth": view.orbit.azimuth_deg,
            "elevation": view.orbit.elevation_deg,
            "zoom": view.orbit.zoom,
            "target": view.target.map(|t| t.to_array()),
            "height": session.camera().frame_height(),
        },
        "tool": session.tool().name(),
        "selection": sel.ids(),
        "reference": sel.reference(),
        "undo": session.history().undo_len(),
        "redo": session.history().redo_len(),
        "fps": stats.fps(),
        "passes": stats.passes.iter().map(|p| json!({"name": p.name, "gpu_ms": p.gpu_ms})).collect::<Vec<_>>(),
        "ui_ms": stats.ui_ms,
        "validation": {"errors": errors, "warnings": warnings},
        "widgets": panel.widgets.iter().map(|(n, r)| json!({"name": n, "rect": r})).collect::<Vec<_>>(),
        "message": panel.message,
        "exporting": panel.exporting,
        "prompt": panel.prompt,
        "field_error": panel.field_error.map(|(n, m)| json!({"name": n, "message": m})),
        "autosave": panel.autosave,
        "vk_objects": res.vk_objects,
        "gpu_allocations": res.gpu_allocations,
        "gpu_bytes": res.gpu_bytes,
        "ui_bytes": res.ui_bytes,
        "egui_textures": res.egui_textures,
        "retired_pending": res.retired_pending,
        "rss_kb": res.rss_kb,
        "cpu_ms": stats.cpu_ms,
        "edit_ms": stats.edit_ms,
    });
    format!("trace {v}")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fps_counts_recent_frames_only() {
        let mut s = FrameStats::default();
        let t0 = Instant::now();
        assert_eq!(s.fps(), None);
        s.presented(t0, None);
        assert_eq!(s.fps(), None);
        for k in 1..=10 {
            s.presented(t0 + Duration::from_millis(100 * k), Some(0.5));
        }
        assert!((s.fps().unwrap() - 10.0).abs() < 1e-9);
        // A frame after a long idle stands alone.
        s.presented(t0 + Duration::from_secs(60), None);
        assert_eq!(s.fps(), None);
        assert_eq!(s.ui_ms, Some(0.5));
        assert!(s.pass_line().contains("ui 0.50 ms"));
    }
}
