//! Scene-wide settings (enhancement, colours) as session edits: one undo
//! step each, and saved with the style.

use crate::common::temp_dir;
use projtex::app::{self, RenderJob};
use projtex::interact::Session;
use projtex::style::Style;

#[test]
fn scene_settings_edits_undo_redo_and_save() {
    let job = RenderJob::new([160, 120]);
    let scene = app::load_scene(None).unwrap();
    let mut s = Session::new(scene, Style::default(), &job).unwrap();
    let original = s.screenshot().unwrap();
    let before = s.scene_settings();
    let mut settings = s.scene_settings();
    settings.edges.enabled = false;
    settings.display.background = [0.2, 0.3, 0.4];
    s.set_scene_settings(settings).unwrap();
    let edited = s.screenshot().unwrap();
    assert_ne!(edited, original);
    assert_eq!(s.history().undo_len(), 1);
    s.undo().unwrap();
    assert_eq!(s.scene_settings(), before);
    assert_eq!(s.screenshot().unwrap(), original);
    s.redo().unwrap();
    assert_eq!(s.screenshot().unwrap(), edited);

    let d = temp_dir("scene-settings");
    let path = d.join("style.json");
    s.save_style(&path).unwrap();
    let r = app::render(&RenderJob {
        style: Some(path),
        ..job
    })
    .unwrap();
    assert_eq!(r.image, edited, "the saved style renders what the session showed");

    // Out of range is refused and changes nothing.
    let mut bad = s.scene_settings();
    bad.unsharp.sigma = 0.0;
    let e = s.set_scene_settings(bad).unwrap_err().to_string();
    assert!(e.contains("unsharp.sigma"), "{e}");
    assert_eq!(s.history().undo_len(), 1);
    std::fs::remove_dir_all(&d).ok();
}
