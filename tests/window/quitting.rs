//! Nothing lost on quit: Ctrl+Q with unsaved edits asks (Save / Discard /
//! Cancel); SIGTERM, SIGINT and SIGHUP write the edits to
//! `NAME.autosave.json` beside the style; the next start offers an
//! autosave newer than its style.

use super::*;
use projtex::style::Style;

fn start<'x>(x: &'x Xvfb, d: &std::path::Path, style: &std::path::Path) -> View<'x> {
    let mut v = View::start(
        x,
        d,
        &[
            "--width",
            "800",
            "--height",
            "600",
            "--samples",
            "1",
            "--style",
            style.to_str().unwrap(),
        ],
    );
    v.settle(Duration::from_millis(300));
    v
}

/// `f` typed for the motor (a value it does not have): one unsaved edit.
fn edit(v: &mut View<'_>, f_value: &str) {
    select_motor(v);
    let f = widget_at(v, "f");
    v.act("f typed", |v| type_into(v, f, f_value), |t| t["undo"] == 1);
}

fn ask(v: &mut View<'_>) {
    v.act("ctrl+q", |v| v.key("ctrl+q"), |t| t["prompt"] == true);
    // egui lays a new window out on its first frame and shows it on the next.
    v.settle(Duration::from_millis(300));
}

#[test]
fn quitting_with_unsaved_edits_asks_and_cancel_save_and_discard_do_what_they_say() {
    let Some(x) = Xvfb::start() else { return };
    let d = temp_dir("quit");
    let style = d.join("s.json");
    let mut v = start(&x, &d, &style);
    edit(&mut v, "1");
    // Cancel: the window stays, the edit with it.
    ask(&mut v);
    v.act("cancel", |v| v.click_widget("quit_cancel"), |t| t["prompt"] == false);
    v.settle(Duration::from_millis(300));
    assert_eq!(v.last()["undo"], 1);
    // Save: written, then the window quits.
    ask(&mut v);
    v.click_widget("quit_save");
    let (status, err) = v.exit();
    assert!(status.success(), "{err}");
    assert!(err.contains(&format!("wrote {}", style.display())), "{err}");
    assert!(!err.contains("unsaved"), "{err}");
    let saved = Style::load(&style).unwrap();
    assert_eq!(saved.overrides.len(), 1, "the motor's edit is saved");

    // Discard: nothing written, and the note says so. (The saved style
    // has f = 1 for the motor.)
    let mut v = start(&x, &d, &style);
    edit(&mut v, "0.5");
    let before = std::fs::read(&style).unwrap();
    ask(&mut v);
    v.click_widget("quit_discard");
    let (status, err) = v.exit();
    assert!(status.success(), "{err}");
    assert_eq!(std::fs::read(&style).unwrap(), before, "discard writes nothing");
    assert_eq!(err.lines().filter(|l| l.contains("unsaved")).count(), 1, "{err}");
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn a_signal_autosaves_unsaved_edits_and_the_next_start_offers_them() {
    let Some(x) = Xvfb::start() else { return };
    let d = temp_dir("autosave");
    let style = d.join("s.json");
    let auto = d.join("s.autosave.json");
    let mut v = start(&x, &d, &style);
    edit(&mut v, "1");
    let edited = image_area(&v.screenshot(), &v.last());
    let (status, err) = v.signal("TERM");
    assert_eq!(status.code(), Some(128 + 15), "{err}");
    assert!(
        err.contains(&format!("SIGTERM: unsaved edits written to {}", auto.display())),
        "{err}"
    );
    assert!(!style.exists(), "the style itself is not written");

    // Offered at the next start; restored, the edit is back as one undo
    // step and unsaved; SIGHUP writes it again.
    let mut v = start(&x, &d, &style);
    assert_eq!(v.last()["autosave"], auto.to_str().unwrap());
    v.act(
        "restore",
        |v| v.click_widget("autosave_restore"),
        |t| t["undo"] == 1 && t["autosave"].is_null(),
    );
    v.act(
        "nothing selected",
        |v| double_click(v, [2, 2]),
        |t| t["selection"] == json!([]),
    );
    v.move_to(2, 2);
    v.settle(Duration::from_millis(300));
    let restored = image_area(&v.screenshot(), &v.last());
    let size = image_size(&v.last());
    let (motor, _, ids) = known_part(size, "motor_body");
    let (_, off) = changes(&edited, &restored, &ids, motor);
    assert!(off <= SAME, "{:.3}% of other pixels changed", off * 100.0);
    // The edited screenshot shows the motor highlighted: the restored
    // frame is compared with the autosave rendered instead.
    assert_same("restored against the autosave rendered", &restored, &{
        rgb(&app::render(&RenderJob {
            style: Some(auto.clone()),
            ..RenderJob::new(size)
        })
        .unwrap()
        .image)
    });
    std::thread::sleep(Duration::from_millis(1100));
    let (status, err) = v.signal("HUP");
    assert_eq!(status.code(), Some(128 + 1), "{err}");
    assert!(err.contains("SIGHUP: unsaved edits written"), "{err}");

    // Ignored: the offer goes, nothing changes; SIGINT without edits
    // writes nothing.
    let mut v = start(&x, &d, &style);
    v.act(
        "ignore",
        |v| v.click_widget("autosave_ignore"),
        |t| t["autosave"].is_null(),
    );
    assert_eq!(v.last()["undo"], 0);
    let stamp = std::fs::metadata(&auto).unwrap().modified().unwrap();
    let (status, err) = v.signal("INT");
    assert_eq!(status.code(), Some(128 + 2), "{err}");
    assert!(err.contains("SIGINT: no unsaved edits"), "{err}");
    assert_eq!(std::fs::metadata(&auto).unwrap().modified().unwrap(), stamp);
    std::fs::remove_dir_all(&d).ok();
}
