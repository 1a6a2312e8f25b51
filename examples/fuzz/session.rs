//! Session fuzzing, shared by `examples/fuzz --kind session` (timed runs)
//! and `tests/session/fuzz.rs` (a seeded, bounded run in the suite).
//!
//! A case is a random script (clicks and drags in every mode and with
//! every button and modifier, wheel notches, keys, `set` patches,
//! selections, camera steps, scene-wide settings, undo and redo) replayed
//! through `Session::handle` on the built-in assembly, with the validation
//! layer on. It is written as a script file, so a failing case replays
//! with `projtex render --script`. Properties checked per case:
//!
//! - no event panics, and the validation layer reports nothing;
//! - undoing everything restores the initial style exactly (camera moves
//!   are not edits, so the view is left out of the comparison);
//! - redoing everything that was undone restores the final style exactly
//!   (a script may end with edits undone: those stay undone);
//! - the saved style, rendered by `projtex render --style`'s path, gives
//!   the session's last image.

#![allow(dead_code)]

use std::panic::AssertUnwindSafe;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use projtex::app::RenderJob;
use projtex::gpu::instance::{Instance, ValidationLog};
use projtex::gpu::Device;
use projtex::interact::{Event, Session, Step};
use projtex::scene::default_scene::default_scene;
use projtex::script::{Action, Script};
use projtex::style::Style;
use serde_json::{json, Value};

/// The viewport cases run at: small, so that a case costs milliseconds.
pub const EXTENT: [u32; 2] = [96, 72];

/// What a run found.
#[derive(Default)]
pub struct Report {
    pub cases: u64,
    pub events: u64,
    /// Events the session refused with an error (a clean refusal).
    pub refused: u64,
    /// Generated events the script format refused (values out of range).
    pub unparsed: u64,
    /// Undo steps taken back by the undo-all checks.
    pub undone: u64,
    pub failures: Vec<String>,
}

pub struct Fuzzer {
    device: Arc<Device>,
    log: Arc<ValidationLog>,
    work: PathBuf,
}

impl Fuzzer {
    pub fn new(work: &Path) -> Result<Self, String> {
        std::fs::create_dir_all(work).map_err(|e| format!("{}: {e}", work.display()))?;
        let instance = Instance::new(true).map_err(|e| e.to_string())?;
        let log = instance.log.clone();
        let device = Device::new(instance, None).map_err(|e| e.to_string())?;
        Ok(Self {
            device,
            log,
            work: work.to_owned(),
        })
    }

    /// Runs case `index` of `seed`; a failure is kept as a script in
    /// `keep` and reported.
    pub fn run_case(&self, seed: u64, index: u64, events: usize, keep: &Path, report: &mut Report) {
        // Events the script format refuses (a value out of range) are
        // left out: the case is what a script file could replay.
        let mut script = random_script(seed, index, events);
        if let Some(list) = script["events"].as_array_mut() {
            let before = list.len();
            list.retain(|e| Script::from_value(&json!({"events": [e]}), "e.json", Path::new(".")).is_ok());
            report.unparsed += (before - list.len()) as u64;
        }
        report.cases += 1;
        let result = std::panic::catch_unwind(AssertUnwindSafe(|| self.check(&script, report)));
        let why = match result {
            Ok(Ok(())) => return,
            Ok(Err(why)) => why,
            Err(p) => format!(
                "panicked: {}",
                p.downcast_ref::<String>()
                    .map(String::as_str)
                    .or_else(|| p.downcast_ref::<&str>().copied())
                    .unwrap_or("?")
            ),
        };
        let _ = std::fs::create_dir_all(keep);
        let file = keep.join(format!("session-{seed}-{index}.json"));
        let _ = std::fs::write(&file, serde_json::to_vec_pretty(&script).unwrap_or_default());
        report.failures.push(format!(
            "case {index} (seed {seed}): {why}\n  kept as {}",
            file.display()
        ));
    }

    fn check(&self, script: &Value, report: &mut Report) -> Result<(), String> {
        let before = (self.log.errors(), self.log.warnings());
        let parsed = Script::from_value(script, "session-case.json", Path::new(".")).map_err(|e| e.to_string())?;
        let job = RenderJob::new(EXTENT);
        let mut s = Session::with_device(
            self.device.clone(),
            Some(self.log.clone()),
            default_scene(),
            Style::default(),
            &job,
        )
        .map_err(|e| format!("{e:#}"))?;
        let initial = without_view(s.edited_style());
        for step in &parsed.steps {
            let Action::Events(events) = &step.action else {
                continue;
            };
            for e in events {
                report.events += 1;
                if s.handle(e).is_err() {
                    report.refused += 1;
                }
            }
            // A scene-wide settings edit now and then (the panel's edits).
            if step.index % 7 == 3 {
                let mut settings = s.scene_settings();
                settings.edges.enabled = !settings.edges.enabled;
                settings.display.background = [0.1 * (step.index % 10) as f64, 0.5, 0.9];
                if s.set_scene_settings(settings).is_err() {
                    report.refused += 1;
                }
            }
        }
        // The selection is shown, not saved: the last image is taken
        // without it, as a render of the saved style shows it.
        s.handle(&Event::Step(Step::Select {
            ids: vec![],
            names: vec![],
            reference: None,
        }))
        .map_err(|e| format!("clearing the selection: {e:#}"))?;
        let last = s.screenshot().map_err(|e| format!("{e:#}"))?;
        let final_style = s.edited_style();
        // The script may end with edits undone: redoing goes back to here,
        // not past it.
        let redo_at_end = s.history().redo_len();

        // The saved style renders the last image.
        let path = self.work.join("saved-style.json");
        s.save_style(&path).map_err(|e| format!("{e:#}"))?;
        let rendered = projtex::app::render(&RenderJob {
            style: Some(path.clone()),
            ..RenderJob::new(EXTENT)
        })
        .map_err(|e| format!("rendering the saved style: {e:#}"))?;
        if rendered.image != last {
            let differ = rendered
                .image
                .pixels()
                .zip(last.pixels())
                .filter(|(a, b)| a != b)
                .count();
            return Err(format!(
                "the saved style renders another image than the session's last: {differ} of {} pixels differ",
                last.pixels().len()
            ));
        }

        // Undo everything, then redo everything.
        while s.history().undo_len() > 0 {
            s.undo().map_err(|e| format!("undo: {e:#}"))?;
            report.undone += 1;
        }
        let undone = without_view(s.edited_style());
        if undone != initial {
            return Err(format!(
                "undoing everything gives another style than the initial one:\n  initial: {}\n  undone:  {}",
                initial.to_json_text(),
                undone.to_json_text()
            ));
        }
        while s.history().redo_len() > redo_at_end {
            s.redo().map_err(|e| format!("redo: {e:#}"))?;
        }
        if without_view(s.edited_style()) != without_view(final_style.clone()) {
            return Err(format!(
                "redoing everything gives another style than the final one:\n  final:  {}\n  redone: {}",
                final_style.to_json_text(),
                s.edited_style().to_json_text()
            ));
        }
        drop(s);
        let after = (self.log.errors(), self.log.warnings());
        if after != before {
            let messages = self.log.messages();
            let new = messages.len().saturating_sub(5);
            return Err(format!(
                "the validation layer reported {} error(s) and {} warning(s):\n{}",
                after.0 - before.0,
                after.1 - before.1,
                messages[new..].join("\n")
            ));
        }
        Ok(())
    }
}

fn pick<T: Clone>(rng: &mut fastrand::Rng, from: &[T]) -> T {
    from[rng.usize(..from.len())].clone()
}

fn without_view(mut s: Style) -> Style {
    s.view = None;
    s
}

/// A random script of about `n` events on the built-in assembly at
/// [`EXTENT`]: deterministic in `seed` and `index`.
pub fn random_script(seed: u64, index: u64, n: usize) -> Value {
    let mut rng = fastrand::Rng::with_seed(seed ^ index.wrapping_mul(0x9e37_79b9_7f4a_7c15));
    let objects = default_scene().objects.len() as u32;
    let (w, h) = (EXTENT[0] as f64, EXTENT[1] as f64);
    let point = |rng: &mut fastrand::Rng| -> Value {
        // Mostly inside the viewport, some on and past its edges.
        if rng.u32(0..10) == 0 {
            json!([rng.f64() * 3.0 * w - w, rng.f64() * 3.0 * h - h])
        } else {
            json!([(rng.f64() * w).floor(), (rng.f64() * h).floor()])
        }
    };
    let modifiers = |rng: &mut fastrand::Rng| -> Vec<&'static str> {
        ["shift", "ctrl", "alt"]
            .into_iter()
            .filter(|_| rng.u32(0..4) == 0)
            .collect()
    };
    let button = |rng: &mut fastrand::Rng| pick(rng, &["left", "left", "left", "middle", "right"]);
    let mut events = Vec::new();
    while events.len() < n {
        let e = match rng.u32(0..20) {
            0..=3 => json!({"type": "drag", "from": point(&mut rng), "to": point(&mut rng),
                           "button": button(&mut rng), "modifiers": modifiers(&mut rng)}),
            4..=5 => {
                let p = point(&mut rng);
                json!({"type": "click", "x": p[0], "y": p[1], "button": button(&mut rng),
                       "modifiers": modifiers(&mut rng)})
            }
            6 => {
                let p = point(&mut rng);
                match rng.u32(0..4) {
                    0 => json!({"type": "mouse_move", "x": p[0], "y": p[1]}),
                    k => {
                        let kind = ["mouse_down", "mouse_up", "double_click"][k as usize - 1];
                        json!({"type": kind, "x": p[0], "y": p[1], "button": button(&mut rng)})
                    }
                }
            }
            7 => {
                let p = point(&mut rng);
                json!({"type": "wheel", "x": p[0], "y": p[1],
                       "delta": pick(&mut rng, &[1.0, -1.0, 3.0, -3.0, 40.0, -40.0, 0.25])})
            }
            8..=9 => {
                let keys = [
                    "a", "s", "d", "p", "b", "c", "l", "f", "o", "1", "4", "9", "z", "y", "escape", "enter", "delete",
                ];
                let key = keys[rng.usize(..keys.len())];
                let m: Vec<&str> = if matches!(key, "z" | "y") && rng.bool() {
                    if rng.bool() {
                        vec!["ctrl"]
                    } else {
                        vec!["ctrl", "shift"]
                    }
                } else {
                    modifiers(&mut rng)
                };
                json!({"type": "key", "key": key, "modifiers": m})
            }
            10..=12 => json!({"type": "set"})
                .as_object()
                .cloned()
                .map(|mut o| {
                    for (k, v) in random_patch(&mut rng) {
                        o.insert(k, v);
                    }
                    Value::Object(o)
                })
                .unwrap_or_default(),
            13 => {
                let ids: Vec<u32> = (0..rng.usize(0..4)).map(|_| rng.u32(0..objects + 2)).collect();
                let mut e = json!({"type": "select", "ids": ids});
                if let (Some(&r), true) = (ids.first(), rng.bool()) {
                    e["reference"] = r.into();
                }
                e
            }
            14 => json!({"type": "mode", "mode": pick(&mut rng, &["anchor", "scale", "direction", "projector"])}),
            15 => json!({"type": "tool", "tool": pick(&mut rng, &["box", "circle", "lasso"])}),
            16 => json!({"type": "orbit", "yaw": rng.f64() * 720.0 - 360.0, "pitch": rng.f64() * 200.0 - 100.0}),
            17 => match rng.u32(0..3) {
                0 => json!({"type": "pan", "dx": rng.f64() * 400.0 - 200.0, "dy": rng.f64() * 400.0 - 200.0}),
                1 => json!({"type": "zoom", "factor": pick(&mut rng, &[0.5, 2.0, 1e-3, 1e3, 1.01])}),
                _ => json!({"type": "fit"}),
            },
            _ => json!({"type": if rng.bool() { "undo" } else { "redo" }}),
        };
        events.push(e);
    }
    json!({"viewport": EXTENT, "events": events})
}

/// A `set` patch: a few of its keys, mostly in range, now and then at or
/// past a bound (refused, changing nothing).
fn random_patch(rng: &mut fastrand::Rng) -> Vec<(String, Value)> {
    let mut out = Vec::new();
    while out.is_empty() {
        if rng.bool() {
            let mut g = serde_json::Map::new();
            if rng.bool() {
                g.insert("q".into(), pick(rng, &[1.0, 2.0, 4.0, 7.0, 16.0, 0.0, 1e9]).into());
            }
            if rng.bool() {
                g.insert("f".into(), pick(rng, &[0.0, 0.25, 1.0, 1.5]).into());
            }
            if rng.bool() {
                g.insert("p".into(), pick(rng, &[0.5, 1.0, 3.0, 0.0]).into());
            }
            if rng.u32(0..4) == 0 {
                g.insert("levels".into(), json!([rng.f64(), rng.f64()]));
            }
            if !g.is_empty() {
                out.push(("gradient".into(), Value::Object(g)));
            }
        }
        if rng.u32(0..4) == 0 {
            out.push(("visible".into(), rng.bool().into()));
        }
        if rng.u32(0..4) == 0 {
            let p = match rng.u32(0..4) {
                0 => json!({"scale": pick(rng, &[0.5, 1.0, 1.02, 3.0, 0.0])}),
                1 => {
                    json!({"direction": pick(rng, &[[1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [1e-9, 0.0, 0.0], [0.0, 0.0, 0.0]])})
                }
                2 => json!({"anchor": [rng.f64() - 0.5, rng.f64() - 0.5, 1e6 * (rng.f64() - 0.5)]}),
                _ => json!({"direction": pick(rng, &["oobb", "aabb", "diameter"])}),
            };
            out.push(("projector".into(), p));
        }
        if rng.u32(0..5) == 0 {
            let t = match rng.u32(0..3) {
                0 => json!({"curve": [[0, 0], [0.5, rng.f64()], [1, 1]]}),
                1 => json!({"colors": [[0.0, "#203040"], [1.0, "#f0e0c0"]]}),
                _ => json!("none"),
            };
            out.push(("transfer".into(), t));
        }
        if rng.u32(0..6) == 0 {
            out.push((
                "shading".into(),
                pick(rng, &["gradient", "phong", "gooch", "cel"]).into(),
            ));
        }
    }
    out
}
