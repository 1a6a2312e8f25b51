//! RenderDoc captures through its in-application API.
//!
//! RenderDoc hooks Vulkan through an implicit layer that its library
//! enables, when loaded, by setting `ENABLE_VULKAN_RENDERDOC_CAPTURE=1`
//! in the process. So the library must be loaded before the instance is
//! created; a capture then brackets one frame's submission with
//! start/end. A headless frame never presents, so RenderDoc's own
//! present-triggered capture cannot take it: start/end can.

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use renderdoc::{RenderDoc, V141};

const LIBRARY: &str = "librenderdoc.so";

#[derive(Debug, thiserror::Error)]
pub enum CaptureError {
    #[error(
        "RenderDoc is not installed: {LIBRARY} could not be loaded ({reason}). Install it (Debian: \
         `apt install renderdoccmd`, which brings librenderdoc), or run projtex under \
         `renderdoccmd capture -w -c PREFIX projtex …`"
    )]
    NotInstalled { reason: String },
    #[error("RenderDoc's in-application API 1.4.1 is not available: {0}")]
    Api(String),
    #[error("RenderDoc finished the frame capture but reports no capture file")]
    NoCapture,
}

/// The RenderDoc library, loaded once per process and never unloaded (the
/// hooks it installed stay in place).
static LOADED: OnceLock<Result<libloading::Library, String>> = OnceLock::new();

/// RenderDoc's API for this process.
pub struct Capturer {
    api: RenderDoc<V141>,
}

impl Capturer {
    /// Loads RenderDoc (unless `renderdoccmd` already has) and opens its
    /// API. Call it before creating the instance to be captured.
    pub fn load() -> Result<Self, CaptureError> {
        let loaded = LOADED.get_or_init(|| {
            // SAFETY: loading RenderDoc runs its initialisers, which install
            // its hooks; that is what the library is for, and it is
            // loaded at most once per process.
            unsafe {
                libloading::os::unix::Library::open(
                    Some(LIBRARY),
                    libloading::os::unix::RTLD_NOW | libloading::os::unix::RTLD_GLOBAL,
                )
            }
            .map(Into::into)
            .map_err(|e| e.to_string())
        });
        if let Err(reason) = loaded {
            return Err(CaptureError::NotInstalled { reason: reason.clone() });
        }
        let mut api = RenderDoc::<V141>::new().map_err(|e| CaptureError::Api(e.to_string()))?;
        // projtex decides which frame is captured (F12 in the window is
        // its own key); RenderDoc's key would capture a ui-only frame too.
        api.set_capture_keys::<renderdoc::InputButton>(&[]);
        Ok(Self { api })
    }

    /// The API of a RenderDoc that was loaded by someone else
    /// (`renderdoccmd capture`); `None` when it is not in the process.
    pub fn preloaded() -> Option<Self> {
        const RTLD_NOLOAD: i32 = 0x4;
        // SAFETY: with RTLD_NOLOAD nothing is loaded: this only finds a
        // library that is already there, whose initialisers have run.
        let found =
            unsafe { libloading::os::unix::Library::open(Some(LIBRARY), libloading::os::unix::RTLD_NOW | RTLD_NOLOAD) };
        found.ok()?;
        Self::load().ok()
    }

    /// Starts capturing everything submitted from now on; the capture is
    /// written to `template` + `_frame<N>.rdc` when it ends, or where
    /// RenderDoc was told to write (`renderdoccmd -c`) without one.
    pub fn start(&mut self, template: Option<&Path>) {
        if let Some(t) = template {
            self.api.set_capture_file_path_template(t);
        }
        self.api.start_frame_capture(std::ptr::null(), std::ptr::null());
    }

    /// Ends the capture begun by `start` and says where RenderDoc wrote it.
    pub fn end(&mut self, title: &str) -> Result<PathBuf, CaptureError> {
        self.api.end_frame_capture(std::ptr::null(), std::ptr::null());
        let n = self.api.get_num_captures();
        let (path, _) = n
            .checked_sub(1)
            .and_then(|k| self.api.get_capture(k))
            .ok_or(CaptureError::NoCapture)?;
        // None: the capture just made.
        self.api.set_capture_file_comments(None::<&str>, title);
        Ok(path)
    }
}
