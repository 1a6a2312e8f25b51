//! F12 in the window: a RenderDoc capture of the next frame, drawn as a
//! full scene frame (G-buffer, enhancement, display and ui) rather than the
//! idle re-present of the last image, which holds the ui pass alone.

use super::Live;
use crate::app::FrameCapture;

/// The window's capture state: RenderDoc (loaded for `--capture`, or by
/// `renderdoccmd`) and whether the next frame is to be captured.
#[derive(Default)]
pub(super) struct WindowCapture {
    capture: Option<FrameCapture>,
    /// F12 was pressed: the next frame is captured.
    pending: bool,
    /// The frame being drawn is being captured.
    open: bool,
}

impl WindowCapture {
    pub(super) fn new(capture: Option<FrameCapture>) -> Self {
        Self {
            capture,
            ..Self::default()
        }
    }

    pub(super) fn available(&self) -> bool {
        self.capture.is_some()
    }
}

impl Live {
    /// F12 or the panel's button.
    pub(super) fn request_capture(&mut self) {
        if self.capture.available() {
            self.capture.pending = true;
            self.window.request_redraw();
        } else {
            self.report(anyhow::anyhow!(
                "no RenderDoc to capture with: start the window with --capture FILE.rdc, or under \
                 `renderdoccmd capture`"
            ));
        }
    }

    /// At the start of a frame: opens the capture F12 asked for.
    pub(super) fn begin_capture(&mut self) {
        let WindowCapture { capture, pending, open } = &mut self.capture;
        if let (true, Some(c)) = (*pending, capture.as_mut()) {
            *pending = false;
            *open = true;
            // The captured frame renders the scene again.
            self.dirty = true;
            c.start();
        }
    }

    /// After the frame was presented: closes it and says where it went.
    pub(super) fn end_capture(&mut self) {
        let WindowCapture { capture, open, .. } = &mut self.capture;
        let (true, Some(c)) = (*open, capture.as_mut()) else {
            return;
        };
        *open = false;
        let title = format!("projtex view: {}", self.session.scene().name);
        match c.finish(&title) {
            Ok(path) => {
                eprintln!("wrote {}", path.display());
                self.panel.message = Some((format!("captured {}", path.display()), false));
            }
            Err(e) => self.report(e),
        }
    }
}
