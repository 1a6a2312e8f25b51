//! Replay scripts: a JSON list of input events and direct steps that
//! `projtex render SCENE --script FILE --out FILE` feeds, in order, to the
//! same [`Session::handle`] a window calls, then renders `--out`.
//!
//! ```json
//! {
//!   "viewport": [480, 360],
//!   "camera": {"azimuth": 35, "elevation": 25, "zoom": 1},
//!   "overlay": false,
//!   "events": [
//!     {"type": "double_click", "x": 240, "y": 180},
//!     {"type": "screenshot", "path": "selected.png", "overlay": true},
//!     {"type": "key", "key": "p"},
//!     {"type": "drag", "from": [200, 180], "to": [300, 150], "steps": 8},
//!     {"type": "set", "gradient": {"q": 5}},
//!     {"type": "save_style", "path": "edited.json"}
//!   ]
//! }
//! ```
//!
//! `viewport` is the image size the positions refer to (the default for
//! `--width`/`--height`; other sizes are an error), `camera` the starting
//! view, and `overlay` draws the last gesture over the final `--out` frame.
//!
//! Event types and their fields (positions are pixels, whole values at
//! pixel centres; `button` is `left` (default), `middle` or `right`;
//! `modifiers` a list of `shift`, `ctrl`, `alt`):
//! - `mouse_down`, `mouse_up`: `x`, `y`, `button`, `modifiers`;
//! - `mouse_move`: `x`, `y`, `modifiers`;
//! - `double_click`: `x`, `y`, `button`, `modifiers`;
//! - `click`: a `mouse_down` and `mouse_up` at `x`, `y`;
//! - `drag`: `mouse_down` at `from`, `steps` (default 8) evenly spaced
//!   `mouse_move`s to `to`, `mouse_up` there; or, with `path` (a list of
//!   [x, y]), down at the first point, a move to each next one, up at the
//!   last;
//! - `wheel`: `delta` (notches; positive zooms in), optional `x`, `y`;
//! - `key`: `key` (one character, or `escape`, `enter`, `delete`), `modifiers`;
//! - `set`: a patch for the selection with the keys of a style file's
//!   object entry: `gradient` (`q`, `f`, `p`, `levels`, `formula`),
//!   `transfer` (`"none"`, `{"gray": g}`, `{"curve": [[x, y], …]}`,
//!   `{"image": "file.png"}` relative to the script), `projector`,
//!   `visible`;
//! - `select`: `ids` and/or `names`, optional `reference`;
//! - `mode`: `mode` (`anchor`, `scale`, `direction`, `projector`);
//! - `tool`: `tool` (`box`, `circle`, `lasso`);
//! - `orbit`: `yaw`, `pitch` (degrees); `pan`: `dx`, `dy` (pixels);
//!   `zoom`: `factor`; `fit`; `camera`: `azimuth`, `elevation`, `zoom`;
//! - `undo`, `redo`;
//! - `screenshot`: optional `path` (relative to the `--out` file's folder;
//!   by default `OUT-STEM-N.png` beside it) and `overlay` (draw the last
//!   gesture); written atomically;
//! - `save_style`: `path` (relative to the `--out` file's folder).
//!
//! Any error names the file, the event and what is wrong, e.g.
//! `script.json: events[3] (mouse_move): missing field `y``; the file
//! format itself is [`format`].

use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use serde_json::Value;

use crate::camera::Orbit;
use crate::confine::{ConfineError, Folder, IoCause};
use crate::interact::{overlay, Event, Session};
use crate::style::values::{parse, Obj};

pub mod format;

/// A script error: the file, where in it, and what is wrong.
#[derive(Debug, thiserror::Error, PartialEq)]
#[error("{file}: {at}: {message}")]
pub struct ScriptError {
    pub file: String,
    /// `events[3] (mouse_move)`, a top-level key, or `(file)`.
    pub at: String,
    pub message: String,
    /// What the system said, where the file could not be read.
    #[source]
    pub io: Option<IoCause>,
}

#[derive(Clone, Debug, PartialEq)]
pub enum Action {
    /// Events for the session (a `drag` or `click` expands to several).
    Events(Vec<Event>),
    Screenshot {
        path: Option<PathBuf>,
        overlay: bool,
    },
    SaveStyle(PathBuf),
}

#[derive(Clone, Debug, PartialEq)]
pub struct ScriptStep {
    pub index: usize,
    pub kind: String,
    pub action: Action,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Script {
    pub file: String,
    /// The image size the positions refer to.
    pub viewport: Option<[u32; 2]>,
    /// The starting view (the default framing from these angles).
    pub camera: Option<Orbit>,
    /// Draw the last gesture over the final frame.
    pub overlay: bool,
    pub steps: Vec<ScriptStep>,
}

/// What a replay wrote.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ScriptOutput {
    pub screenshots: Vec<PathBuf>,
    pub styles: Vec<PathBuf>,
}

impl Script {
    pub fn load(path: &Path) -> Result<Self, ScriptError> {
        let file = path.display().to_string();
        let err = |message: String| ScriptError {
            file: file.clone(),
            at: "(file)".into(),
            message,
            io: None,
        };
        let text = crate::confine::read_text(path, crate::confine::SCRIPT_BYTES).map_err(|e| match e {
            crate::confine::TextError::Io(e) => ScriptError {
                io: Some(IoCause::new(e)),
                ..err("cannot read".into())
            },
            refused => err(refused.to_string()),
        })?;
        let v: Value = serde_json::from_str(&text).map_err(|e| err(format!("not valid JSON: {e}")))?;
        Self::from_value(&v, &file, path.parent().unwrap_or(Path::new(".")))
    }

    /// Parses a script; `base` resolves relative transfer-image paths.
    pub fn from_value(v: &Value, file: &str, base: &Path) -> Result<Self, ScriptError> {
        let Obj(f) = parse::<Obj<format::ScriptFile>>(v).map_err(|e| ScriptError {
            file: file.into(),
            at: if e.path.is_empty() { "(root)".into() } else { e.path },
            message: e.message,
            io: None,
        })?;
        let mut steps = Vec::with_capacity(f.events.0.len());
        for (index, e) in f.events.0.into_iter().enumerate() {
            let kind = format::kind_of(&e);
            let action = format::event(e, base).map_err(|e| ScriptError {
                file: file.into(),
                at: format!("events[{index}] ({kind})"),
                message: if e.path.is_empty() {
                    e.message
                } else {
                    format!("{}: {}", e.path, e.message)
                },
                io: None,
            })?;
            steps.push(ScriptStep { index, kind, action });
        }
        Ok(Self {
            file: file.into(),
            viewport: f.viewport.map(|v| v.0),
            camera: f.camera.map(|c| c.0 .0),
            overlay: f.overlay,
            steps,
        })
    }
}

/// The folder a script's outputs go in: that of `out`, held open so that
/// each output is written beneath it (see `confine::Folder`).
pub struct OutputFolder {
    folder: Folder,
    /// `out`'s folder as given, for the paths reported.
    dir: PathBuf,
    stem: String,
}

impl OutputFolder {
    pub fn open(out: &Path) -> Result<Self> {
        let dir = out.parent().unwrap_or(Path::new("")).to_owned();
        let folder = Folder::open(&dir).with_context(|| format!("the folder of {}", out.display()))?;
        let stem = out
            .file_stem()
            .map_or_else(|| "projtex".into(), |s| s.to_string_lossy().into_owned());
        Ok(Self { folder, dir, stem })
    }

    /// Where `rel` goes (as reported), checked without writing: a name
    /// that would leave the folder is refused here.
    pub fn path(&self, rel: &Path) -> Result<PathBuf> {
        self.folder.check_output_name(rel).map_err(|e| refused(rel, &e))?;
        Ok(self.dir.join(rel))
    }

    /// The default name of the `n`-th screenshot (1-based): `STEM-n.png`.
    pub fn screenshot_name(&self, n: usize) -> PathBuf {
        PathBuf::from(format!("{}-{n}.png", self.stem))
    }

    /// Writes `bytes` to `rel` atomically beneath the folder.
    pub fn write(&self, rel: &Path, bytes: &[u8]) -> Result<PathBuf> {
        self.folder.write_atomic(rel, bytes).map_err(|e| refused(rel, &e))?;
        Ok(self.dir.join(rel))
    }
}

fn refused(rel: &Path, e: &ConfineError) -> anyhow::Error {
    anyhow::anyhow!("output path {:?} {e}", rel.display().to_string())
}

/// Replays a script through `session.handle`, writing its screenshots and
/// styles; `out` is the final image's path (relative outputs go beside it).
pub fn run(session: &mut Session, script: &Script, out: &Path) -> Result<ScriptOutput> {
    let mut written = ScriptOutput::default();
    let folder = OutputFolder::open(out)?;
    for s in &script.steps {
        let fail = |e: anyhow::Error| anyhow::anyhow!("{}: events[{}] ({}): {e:#}", script.file, s.index, s.kind);
        match &s.action {
            Action::Events(events) => {
                for e in events {
                    session.handle(e).map_err(fail)?;
                }
            }
            Action::Screenshot { path, overlay: draw } => {
                let rel = path
                    .clone()
                    .unwrap_or_else(|| folder.screenshot_name(written.screenshots.len() + 1));
                folder.path(&rel).map_err(fail)?;
                let mut img = session.screenshot().map_err(fail)?;
                if *draw {
                    if let Some(t) = session.last_trace() {
                        overlay::draw_trace(&mut img, t);
                    }
                }
                let png = crate::output::encode_png(&img).map_err(|e| fail(e.into()))?;
                written.screenshots.push(folder.write(&rel, &png).map_err(fail)?);
            }
            Action::SaveStyle(rel) => {
                let p = folder.path(rel).map_err(fail)?;
                let text = session.style_text(&p);
                written.styles.push(folder.write(rel, text.as_bytes()).map_err(fail)?);
            }
        }
    }
    Ok(written)
}

/// `projtex render --script`: loads the job's scene and style, replays the
/// script in a session, then renders the final frames as `app::render`
/// does (validation counted after the device is gone).
pub fn render(
    job: &crate::app::RenderJob,
    script: &Script,
    out: &Path,
) -> Result<(crate::app::RenderReport, ScriptOutput)> {
    let scene = crate::app::load_scene_segmented(job.scene.as_deref(), job.segment)?;
    let style = crate::app::load_style(job.style.as_deref())?;
    let mut session = Session::new(scene, style, job)?;
    let written = run(&mut session, script, out)?;
    let trace = session.last_trace().cloned();
    let mut report = session.finish(job.frames, job.warmup, job.read_gbuffer)?;
    if let (true, Some(t)) = (script.overlay, &trace) {
        overlay::draw_trace(&mut report.image, t);
    }
    Ok((report, written))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::interact::{Button, Modifiers, Step};
    use glam::DVec2;
    use serde_json::json;

    #[test]
    fn an_unreadable_script_keeps_the_system_error_as_its_source() {
        let e = Script::load(Path::new("/nonexistent/projtex/script.json")).unwrap_err();
        assert_eq!(e.to_string(), "/nonexistent/projtex/script.json: (file): cannot read");
        let io = std::error::Error::source(&e).and_then(|s| s.downcast_ref::<IoCause>());
        assert_eq!(io.map(|c| c.0.kind()), Some(std::io::ErrorKind::NotFound));
    }

    fn parse(v: Value) -> Result<Script, ScriptError> {
        Script::from_value(&v, "script.json", Path::new("."))
    }

    fn error(v: Value) -> String {
        parse(v).unwrap_err().to_string()
    }

    #[test]
    fn errors_name_the_event_and_what_is_wrong() {
        let ok = json!({"type": "mouse_move", "x": 1, "y": 2});
        assert_eq!(
            error(json!({"events": [ok, ok, ok, {"type": "mouse_move", "y": 2}]})),
            "script.json: events[3] (mouse_move): missing field `x`"
        );
        assert_eq!(
            error(json!({"events": [{"type": "mouse_down", "x": 1, "y": "a"}]})),
            "script.json: events[0] (mouse_down): y: expected a finite number, got \"a\""
        );
        assert_eq!(
            error(json!({"events": [{"type": "mouse_up", "x": 1, "y": 2, "button": "top"}]})),
            "script.json: events[0] (mouse_up): button: unknown button \"top\": expected left, middle or right"
        );
        assert_eq!(
            error(json!({"events": [{"type": "click", "x": 1, "y": 2, "z": 3}]})),
            "script.json: events[0] (click): z: unknown field `z`, expected one of `x`, `y`, `button`, `modifiers`"
        );
        assert!(error(json!({"events": [{"type": "teleport"}]}))
            .starts_with("script.json: events[0] (teleport): unknown event type \"teleport\""));
        assert_eq!(
            error(json!({"events": [{"x": 1}]})),
            "script.json: events[0] (?): missing field `type`"
        );
        assert_eq!(
            error(json!({"events": [{"type": "set", "gradient": {"f": 2}}]})),
            "script.json: events[0] (set): gradient.f: f = 2 is out of range: expected 0 <= f <= 1"
        );
        assert!(error(json!({"events": [{"type": "set", "colour": 1}]}))
            .starts_with("script.json: events[0] (set): colour: unknown field `colour`"));
        assert!(error(json!({"events": [{"type": "key", "key": "shift-a"}]})).contains("unknown key \"shift-a\""));
        assert!(error(json!({"events": [{"type": "drag", "from": [0, 0]}]})).ends_with("missing field `to`"));
        assert!(error(json!({"events": [{"type": "drag", "path": [[0, 0]]}]})).contains("at least 2 points"));
        assert!(
            error(json!({"events": [{"type": "key", "key": "a", "modifiers": ["hyper"]}]})).contains("modifiers[0]")
        );
        assert!(error(json!({"events": [{"type": "select", "ids": [0]}]})).contains("ids[0]: 0 is not an object id"));
        assert!(error(json!({"events": [{"type": "undo", "now": true}]}))
            .ends_with("unknown field `now`, there are no fields"));
        assert_eq!(
            error(json!({"events": {}})),
            "script.json: events: expected an array of events"
        );
        assert!(error(json!({"viewport": [0, 10], "events": []})).starts_with("script.json: viewport:"));
        assert!(error(json!({"camera": {"elevation": 95}, "events": []})).starts_with("script.json: camera:"));
        assert!(error(json!({"event": []})).starts_with("script.json: event: unknown field `event`"));
    }

    #[test]
    fn event_fields_are_checked_where_they_are() {
        let one = |e: Value| error(json!({ "events": [e] }));
        assert_eq!(
            one(json!({"type": "set", "gradient": {"levels": [0, 2]}})),
            "script.json: events[0] (set): gradient.levels[1]: 2 is out of range: expected 0 <= value <= 1"
        );
        assert_eq!(
            one(json!({"type": "set"})),
            "script.json: events[0] (set): nothing to set: expected one of gradient, transfer, projector, visible, shading, texture"
        );
        assert_eq!(
            one(json!({"type": "zoom", "factor": 0})),
            "script.json: events[0] (zoom): factor: 0 is out of range: expected > 0"
        );
        assert_eq!(
            one(json!({"type": "drag", "from": [0, 0], "to": [1, 1], "steps": 0.5})),
            "script.json: events[0] (drag): steps: 0.5 is out of range: expected a whole number in 1..=10000"
        );
        assert_eq!(
            one(json!({"type": "drag", "from": [0, 0], "path": [[0, 0], [1, 1]]})),
            "script.json: events[0] (drag): give either path or from/to/steps, not both"
        );
        assert_eq!(
            one(json!({"type": "drag", "path": [[0, 0], [1, null]]})),
            "script.json: events[0] (drag): path[1][1]: expected a finite number, got null"
        );
        assert_eq!(
            one(json!({"type": "camera", "elevation": 90.5})),
            "script.json: events[0] (camera): elevation 90.5 is out of range: expected -90 to 90 degrees"
        );
        assert_eq!(
            one(json!({"type": "key", "key": "a", "modifiers": ["hyper"]})),
            "script.json: events[0] (key): modifiers[0]: unknown modifier \"hyper\": expected shift, ctrl or alt"
        );
        assert_eq!(
            one(json!({"type": "mode", "mode": "rotate"})),
            "script.json: events[0] (mode): mode: unknown mode \"rotate\": expected anchor, scale, direction or projector"
        );
        assert_eq!(
            one(json!({"type": 3})),
            "script.json: events[0] (?): type: expected a string, got 3"
        );
        assert_eq!(one(json!(3)), "script.json: events[0] (?): expected an object, got 3");
        assert!(one(json!({"type": "screenshot", "path": 3}))
            .starts_with("script.json: events[0] (screenshot): path: invalid type"));
        assert!(error(json!({"events": [], "overlay": "yes"})).starts_with("script.json: overlay: invalid type"));
        assert!(error(json!({"viewport": [1, 2, 3], "events": []})).ends_with("viewport: expected 2 numbers, got 3"));
        assert_eq!(error(json!({})), "script.json: (root): missing field `events`");
    }

    #[test]
    fn drags_and_clicks_expand_to_primitive_events() {
        let s = parse(json!({
            "viewport": [320, 240],
            "camera": {"azimuth": 10, "elevation": 20},
            "events": [
                {"type": "drag", "from": [0, 0], "to": [8, 4], "steps": 4, "modifiers": ["shift"]},
                {"type": "click", "x": 3, "y": 4, "button": "right"},
                {"type": "drag", "path": [[1, 1], [5, 1], [5, 5]]},
                {"type": "set", "gradient": {"q": 5}},
                {"type": "screenshot"}
            ]
        }))
        .unwrap();
        assert_eq!(s.viewport, Some([320, 240]));
        assert_eq!(s.camera.unwrap().azimuth_deg, 10.0);
        let Action::Events(e) = &s.steps[0].action else {
            panic!()
        };
        assert_eq!(e.len(), 6);
        let shift = Modifiers {
            shift: true,
            ..Modifiers::default()
        };
        assert_eq!(
            e[2],
            Event::MouseMove {
                pos: DVec2::new(4.0, 2.0),
                modifiers: shift
            }
        );
        assert!(matches!(e[5], Event::MouseUp { pos, .. } if pos == DVec2::new(8.0, 4.0)));
        let Action::Events(e) = &s.steps[1].action else {
            panic!()
        };
        assert!(matches!(
            e[..],
            [
                Event::MouseDown {
                    button: Button::Right,
                    ..
                },
                Event::MouseUp { .. }
            ]
        ));
        let Action::Events(e) = &s.steps[2].action else {
            panic!()
        };
        assert_eq!(e.len(), 4);
        let Action::Events(e) = &s.steps[3].action else {
            panic!()
        };
        assert!(matches!(&e[0], Event::Step(Step::Set { patch }) if patch.q == Some(5.0)));
        assert_eq!(
            s.steps[4].action,
            Action::Screenshot {
                path: None,
                overlay: false
            }
        );
    }

    #[test]
    fn output_paths_are_relative_to_the_out_folder() {
        let dir = std::env::temp_dir().join(format!("projtex-script-out-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let folder = OutputFolder::open(&dir.join("shot.png")).unwrap();
        assert_eq!(folder.path(Path::new("a.png")).unwrap(), dir.join("a.png"));
        assert_eq!(folder.screenshot_name(2), PathBuf::from("shot-2.png"));
        let here = OutputFolder::open(Path::new("shot.png")).unwrap();
        assert_eq!(here.path(Path::new("a.png")).unwrap(), PathBuf::from("a.png"));
        for bad in ["/tmp/a.png", "../a.png", "sub/../../a.png"] {
            let e = folder.path(Path::new(bad)).unwrap_err().to_string();
            assert!(
                e.contains(bad) && (e.contains("absolute") || e.contains("outside")),
                "{e}"
            );
        }
        std::fs::remove_dir_all(&dir).ok();
    }
}
