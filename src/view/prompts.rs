//! Nothing lost on quit: the prompt that Ctrl+Q or closing the window
//! shows over unsaved edits (Save / Discard / Cancel), the autosave that a
//! SIGTERM, SIGINT or SIGHUP writes beside the style instead, and the offer
//! to restore an autosave newer than its style when the window opens.

use std::path::{Path, PathBuf};
use std::time::SystemTime;

use egui::{Align2, Color32, Ui};

use super::panel::{remember, Action, PanelState};
use crate::style::Style;

/// The prompt's answer.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum QuitChoice {
    Save,
    Discard,
    Cancel,
}

/// `NAME.autosave.json` beside the style `NAME.json`.
pub fn autosave_path(style: &Path) -> PathBuf {
    let stem = style
        .file_stem()
        .map_or("projtex-style".into(), |s| s.to_string_lossy().into_owned());
    style.with_file_name(format!("{stem}.autosave.json"))
}

fn modified(p: &Path) -> Option<SystemTime> {
    // A link or a folder is never an autosave, nor a style to compare.
    let m = std::fs::symlink_metadata(p).ok()?;
    m.is_file().then(|| m.modified().ok()).flatten()
}

/// An autosave of `style` to offer: a regular file newer than the style
/// (or with no style yet), and what it holds. A broken one is reported.
pub fn offer(style: &Path) -> Option<Result<(PathBuf, Style), String>> {
    let auto = autosave_path(style);
    let saved = modified(&auto)?;
    if modified(style).is_some_and(|s| s >= saved) {
        return None;
    }
    // The message with its cause: what the system said of an unreadable file.
    Some(
        Style::load(&auto)
            .map(|s| (auto.clone(), s))
            .map_err(|e| format!("{:#}", anyhow::Error::from(e))),
    )
}

/// The signal's name, for the line on stderr.
pub fn signal_name(sig: i32) -> &'static str {
    match sig {
        libc::SIGTERM => "SIGTERM",
        libc::SIGINT => "SIGINT",
        libc::SIGHUP => "SIGHUP",
        _ => "a signal",
    }
}

/// The quit prompt, over everything; `None` while unanswered.
pub fn quit_prompt(ctx: &egui::Context, save_path: &str, st: &mut PanelState) -> Option<QuitChoice> {
    let mut choice = None;
    egui::Window::new("Unsaved edits")
        .collapsible(false)
        .resizable(false)
        .anchor(Align2::CENTER_CENTER, [0.0, 0.0])
        .show(ctx, |ui| {
            ui.label(format!("Save the edits to {save_path} before quitting?"));
            ui.horizontal(|ui| {
                for (name, label, c) in [
                    ("quit_save", "Save", QuitChoice::Save),
                    ("quit_discard", "Discard", QuitChoice::Discard),
                    ("quit_cancel", "Cancel", QuitChoice::Cancel),
                ] {
                    let r = ui.button(label);
                    remember(st, name, &r);
                    if r.clicked() {
                        choice = Some(c);
                    }
                }
            });
        });
    choice
}

/// The offer of an autosave, at the top of the panel.
pub fn autosave_offer(ui: &mut Ui, path: &Path, st: &mut PanelState, out: &mut Vec<Action>) {
    ui.colored_label(
        Color32::LIGHT_YELLOW,
        format!(
            "{} is newer than the style: unsaved edits from an earlier session.",
            path.display()
        ),
    );
    ui.horizontal(|ui| {
        let r = ui.button("Restore");
        remember(st, "autosave_restore", &r);
        if r.clicked() {
            out.push(Action::Autosave(true));
        }
        let r = ui.button("Ignore");
        remember(st, "autosave_ignore", &r);
        if r.clicked() {
            out.push(Action::Autosave(false));
        }
    });
    ui.separator();
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_autosave_sits_beside_the_style() {
        assert_eq!(
            autosave_path(Path::new("/a/b/engine.json")),
            Path::new("/a/b/engine.autosave.json")
        );
        assert_eq!(autosave_path(Path::new("s")), Path::new("s.autosave.json"));
    }

    #[test]
    fn an_autosave_is_offered_only_when_newer_than_its_style() {
        let d = std::env::temp_dir().join(format!("projtex-autosave-{}", std::process::id()));
        std::fs::create_dir_all(&d).unwrap();
        let style = d.join("s.json");
        let auto = autosave_path(&style);
        assert!(offer(&style).is_none(), "nothing to offer");
        std::fs::write(&auto, "{}").unwrap();
        assert!(matches!(offer(&style), Some(Ok(_))), "no style yet: offered");
        std::fs::write(&style, "{}").unwrap();
        let touch = |p: &Path, t: SystemTime| {
            std::fs::File::options()
                .write(true)
                .open(p)
                .unwrap()
                .set_modified(t)
                .unwrap()
        };
        let later = SystemTime::now() + std::time::Duration::from_secs(5);
        touch(&style, later);
        assert!(offer(&style).is_none(), "older than the style");
        std::fs::write(&auto, "{ broken").unwrap();
        touch(&auto, later + std::time::Duration::from_secs(5));
        let e = offer(&style).unwrap().unwrap_err();
        assert!(e.contains("s.autosave.json"), "{e}");
        std::fs::remove_dir_all(&d).ok();
    }
}
