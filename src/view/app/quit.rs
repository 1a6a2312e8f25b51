//! Quitting without losing work: Ctrl+Q and the close button ask over
//! unsaved edits; a signal writes them to the autosave beside the style.

use std::path::{Path, PathBuf};

use winit::event_loop::ActiveEventLoop;

use super::{snapshot, Live};
use crate::view::prompts::{autosave_path, QuitChoice};

impl Live {
    /// Quits: never blocks, and says so in one line when edits are unsaved.
    pub(super) fn close(self) {
        if self.unsaved() {
            let (objects, scene) = &self.saved;
            let n = self
                .session
                .object_styles()
                .iter()
                .zip(objects)
                .filter(|(a, b)| a != b)
                .count();
            let also = if self.session.scene_settings() != *scene {
                " and to the enhancement settings"
            } else {
                ""
            };
            eprintln!(
                "note: quit with unsaved edits to {n} object(s){also}; they were not written to {}",
                self.panel.save_path
            );
        }
        drop(self);
    }

    /// Ctrl+Q or the window's close button: at once without unsaved
    /// edits, else after the prompt's answer.
    pub(super) fn request_quit(&mut self, event_loop: &ActiveEventLoop) {
        if self.unsaved() {
            self.prompt = true;
            self.window.request_redraw();
        } else {
            event_loop.exit();
        }
    }

    /// Writes unsaved edits to the autosave beside the style (atomically)
    /// and says so; a signal is ending the window.
    /// Writes unsaved edits to the autosave file before the window goes
    /// (a signal, or an error it cannot go on from); `name` says why.
    pub(super) fn autosave(&mut self, name: &str) {
        if !self.unsaved() {
            eprintln!("{name}: no unsaved edits");
            return;
        }
        let path = autosave_path(Path::new(self.panel.save_path.trim()));
        match self.session.save_style(&path) {
            Ok(()) => {
                eprintln!("{name}: unsaved edits written to {}", path.display());
                // The edits are safe; the note on quitting would say otherwise.
                self.saved = snapshot(&self.session);
            }
            Err(e) => eprintln!("{name}: the unsaved edits could not be written: {e:#}"),
        }
    }

    pub(super) fn answer_prompt(&mut self, c: QuitChoice) {
        match c {
            QuitChoice::Save => {
                let p = PathBuf::from(self.panel.save_path.trim());
                self.save(&p);
                // A failed save keeps the window and says why.
                self.quit = !self.unsaved();
                self.prompt = !self.quit;
            }
            QuitChoice::Discard => self.quit = true,
            QuitChoice::Cancel => self.prompt = false,
        }
    }
}
