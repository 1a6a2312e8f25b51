//! `--capture`: a RenderDoc capture written to the file the user named.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result};

use crate::gpu::capture::Capturer;
use crate::trace;

/// A RenderDoc capture headed for a file: RenderDoc writes it beside the
/// file under a hidden name, and it is renamed into place when complete,
/// so an existing capture is replaced only by a whole one.
pub struct FrameCapture {
    capturer: Capturer,
    /// Where captures go; `None` leaves them where RenderDoc was told
    /// (`renderdoccmd capture -c PREFIX`).
    path: Option<PathBuf>,
    template: PathBuf,
    /// Captures written so far: the second and later get `-2`, `-3`, …
    written: u32,
}

impl FrameCapture {
    /// Loads RenderDoc, to write captures to `path`; call it before the
    /// instance is created.
    pub fn new(path: &Path) -> Result<Self> {
        let (_, dir, name) =
            crate::output::target_in_folder(path).with_context(|| format!("--capture {}", path.display()))?;
        let template = dir.join(format!(".{name}.capture-{}", std::process::id()));
        Ok(Self {
            capturer: Capturer::load().with_context(|| format!("--capture {}", path.display()))?,
            path: Some(path.to_owned()),
            template,
            written: 0,
        })
    }

    /// The RenderDoc that `renderdoccmd capture` loaded, writing where it
    /// was told; `None` outside it.
    pub fn preloaded() -> Option<Self> {
        Some(Self {
            capturer: Capturer::preloaded()?,
            path: None,
            template: PathBuf::new(),
            written: 0,
        })
    }

    /// Starts capturing what is submitted from now on.
    pub fn start(&mut self) {
        let _span = trace::span("capture start");
        let template = self.path.as_ref().map(|_| self.template.as_path());
        self.capturer.start(template);
    }

    /// Ends the capture and moves it into place; returns where it is.
    pub fn finish(&mut self, title: &str) -> Result<PathBuf> {
        let _span = trace::span("capture end");
        let written = self.capturer.end(title)?;
        let Some(path) = &self.path else {
            return Ok(written);
        };
        self.written += 1;
        let path = match self.written {
            1 => path.clone(),
            n => numbered(path, n),
        };
        crate::output::rename_into_place(&written, &path)
            .with_context(|| format!("moving the capture {} to {}", written.display(), path.display()))?;
        Ok(path)
    }
}

/// `frame.rdc` → `frame-2.rdc`.
fn numbered(path: &Path, n: u32) -> PathBuf {
    let stem = path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    let name = match path.extension() {
        Some(e) => format!("{stem}-{n}.{}", e.to_string_lossy()),
        None => format!("{stem}-{n}"),
    };
    path.with_file_name(name)
}
