//! The script file format: serde types for the top level and for each event
//! type's fields (`deny_unknown_fields`), and what each event becomes. An
//! event's `type` picks the type its other fields are read as, so an error
//! names the event (`events[3] (mouse_move)`) and then the key inside it.

use std::path::{Path, PathBuf};

use glam::DVec2;
use serde::{de, Deserialize, Deserializer};
use serde_json::Value;

use super::Action;
use crate::camera::Orbit;
use crate::interact::{Button, Event, Key, Mode, Modifiers, Step, StrokeTool};
use crate::style::format::{Patch, PATCH_KEYS};
use crate::style::values::{parse, Array, Checked, Finite, FormatError, Name, Named, Obj, Rule};

/// `mouse_move`s of a `drag` without `steps`.
const DRAG_STEPS: u32 = 8;

/// A whole script file; the events are read one by one afterwards.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScriptFile {
    pub viewport: Option<Viewport>,
    pub camera: Option<Obj<CameraEntry>>,
    #[serde(default)]
    pub overlay: bool,
    pub events: EventList,
}

pub struct EventList(pub Vec<Value>);

impl<'de> Deserialize<'de> for EventList {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        match Value::deserialize(d)? {
            Value::Array(a) => Ok(Self(a)),
            _ => Err(de::Error::custom("expected an array of events")),
        }
    }
}

/// The image size the positions refer to.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Viewport(pub [u32; 2]);

impl<'de> Deserialize<'de> for Viewport {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let p = Array::<Finite, 2>::deserialize(d)?.values();
        let ok = |x: f64| x.fract() == 0.0 && (1.0..=16384.0).contains(&x);
        if !(ok(p[0]) && ok(p[1])) {
            return Err(de::Error::custom(format!(
                "{p:?} is not a size: expected two whole numbers in 1..=16384"
            )));
        }
        Ok(Self(p.map(|x| x as u32)))
    }
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct CameraFields {
    azimuth: Option<Finite>,
    elevation: Option<Finite>,
    zoom: Option<Finite>,
}

/// A view as `--camera` gives it; what is left out is the default's.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq)]
#[serde(try_from = "CameraFields")]
pub struct CameraEntry(pub Orbit);

impl TryFrom<CameraFields> for CameraEntry {
    type Error = String;
    fn try_from(c: CameraFields) -> Result<Self, String> {
        let d = Orbit::default();
        let or = |x: Option<Finite>, default: f64| x.map_or(default, |x| x.0);
        Orbit::new(
            or(c.azimuth, d.azimuth_deg),
            or(c.elevation, d.elevation_deg),
            or(c.zoom, d.zoom),
        )
        .map(Self)
    }
}

impl Named for Button {
    const WHAT: &'static str = "button";
    const ALL: &'static [Self] = &[Button::Left, Button::Middle, Button::Right];
    fn name(self) -> &'static str {
        match self {
            Button::Left => "left",
            Button::Middle => "middle",
            Button::Right => "right",
        }
    }
}

impl Named for Mode {
    const WHAT: &'static str = "mode";
    const ALL: &'static [Self] = &[Mode::Anchor, Mode::Scale, Mode::Direction, Mode::Projector];
    fn name(self) -> &'static str {
        Mode::name(self)
    }
}

impl Named for StrokeTool {
    const WHAT: &'static str = "tool";
    const ALL: &'static [Self] = &[StrokeTool::Box, StrokeTool::Circle, StrokeTool::Lasso];
    fn name(self) -> &'static str {
        StrokeTool::name(self)
    }
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum Modifier {
    Shift,
    Ctrl,
    Alt,
}

impl Named for Modifier {
    const WHAT: &'static str = "modifier";
    const ALL: &'static [Self] = &[Modifier::Shift, Modifier::Ctrl, Modifier::Alt];
    fn name(self) -> &'static str {
        match self {
            Modifier::Shift => "shift",
            Modifier::Ctrl => "ctrl",
            Modifier::Alt => "alt",
        }
    }
}

/// A list of modifiers such as `["shift"]`.
#[derive(Default)]
struct ModifierList(Modifiers);

impl<'de> Deserialize<'de> for ModifierList {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let mut m = Modifiers::default();
        for Name(k) in Vec::<Name<Modifier>>::deserialize(d)? {
            match k {
                Modifier::Shift => m.shift = true,
                Modifier::Ctrl => m.ctrl = true,
                Modifier::Alt => m.alt = true,
            }
        }
        Ok(Self(m))
    }
}

struct KeyName(Key);

impl<'de> Deserialize<'de> for KeyName {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let s = String::deserialize(d)?;
        Key::parse(&s).map(Self).ok_or_else(|| {
            de::Error::custom(format!(
                "unknown key {s:?}: expected one character, escape, enter or delete"
            ))
        })
    }
}

/// An object id: a whole number >= 1.
struct ObjectId(u32);

impl<'de> Deserialize<'de> for ObjectId {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let v = Value::deserialize(d)?;
        v.as_u64()
            .filter(|&n| (1..=u32::MAX as u64).contains(&n))
            .map(|n| Self(n as u32))
            .ok_or_else(|| de::Error::custom(format!("{v} is not an object id (a whole number >= 1)")))
    }
}

struct Point(DVec2);

impl<'de> Deserialize<'de> for Point {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        Ok(Self(DVec2::from(Array::<Finite, 2>::deserialize(d)?.values())))
    }
}

/// The points of a drag, press first.
struct DragPath(Vec<DVec2>);

impl<'de> Deserialize<'de> for DragPath {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let points: Vec<DVec2> = Vec::<Point>::deserialize(d)?.into_iter().map(|p| p.0).collect();
        if points.len() < 2 {
            return Err(de::Error::custom(format!(
                "a drag needs at least 2 points, got {}",
                points.len()
            )));
        }
        Ok(Self(points))
    }
}

/// Moves of a straight drag.
enum DragSteps {}

impl Rule for DragSteps {
    fn check(x: f64) -> Result<f64, String> {
        if x.fract() == 0.0 && (1.0..=10_000.0).contains(&x) {
            Ok(x)
        } else {
            Err(format!("{x} is out of range: expected a whole number in 1..=10000"))
        }
    }
}

enum Factor {}

impl Rule for Factor {
    fn check(x: f64) -> Result<f64, String> {
        if x > 0.0 {
            Ok(x)
        } else {
            Err(format!("{x} is out of range: expected > 0"))
        }
    }
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Press {
    x: Finite,
    y: Finite,
    button: Option<Name<Button>>,
    #[serde(default)]
    modifiers: ModifierList,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Move {
    x: Finite,
    y: Finite,
    #[serde(default)]
    modifiers: ModifierList,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Drag {
    from: Option<Point>,
    to: Option<Point>,
    steps: Option<Checked<DragSteps>>,
    path: Option<DragPath>,
    button: Option<Name<Button>>,
    #[serde(default)]
    modifiers: ModifierList,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Wheel {
    x: Option<Finite>,
    y: Option<Finite>,
    delta: Finite,
    #[serde(default)]
    modifiers: ModifierList,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct KeyPress {
    key: KeyName,
    #[serde(default)]
    modifiers: ModifierList,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Select {
    #[serde(default)]
    ids: Vec<ObjectId>,
    #[serde(default)]
    names: Vec<String>,
    reference: Option<ObjectId>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SetMode {
    mode: Name<Mode>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SetTool {
    tool: Name<StrokeTool>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Turn {
    yaw: Option<Finite>,
    pitch: Option<Finite>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Pan {
    dx: Option<Finite>,
    dy: Option<Finite>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Zoom {
    factor: Checked<Factor>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct NoFields {}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Screenshot {
    path: Option<PathBuf>,
    #[serde(default)]
    overlay: bool,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SaveStyle {
    path: PathBuf,
}

const EVENT_TYPES: &str = "mouse_down, mouse_move, mouse_up, double_click, click, drag, wheel, key, set, select, \
                           mode, tool, orbit, pan, zoom, fit, camera, undo, redo, screenshot or save_style";

/// An event's `type`, for naming it in errors (`?` where it has none).
pub fn kind_of(v: &Value) -> String {
    v.get("type").and_then(Value::as_str).unwrap_or("?").to_owned()
}

/// What one event of a script does; `base` resolves the image paths of a
/// `set` step. Error paths are relative to the event.
pub fn event(v: Value, base: &Path) -> Result<Action, FormatError> {
    let Value::Object(mut body) = v else {
        return Err(FormatError::new("", format!("expected an object, got {v}")));
    };
    let kind = match body.remove("type") {
        None => return Err(FormatError::new("", "missing field `type`")),
        Some(Value::String(s)) => s,
        Some(t) => return Err(FormatError::new("type", format!("expected a string, got {t}"))),
    };
    let empty = body.is_empty();
    let body = Value::Object(body);
    let one = |e: Event| Ok(Action::Events(vec![e]));
    let step = |s: Step| one(Event::Step(s));
    let or_zero = |x: Option<Finite>| x.map_or(0.0, |x| x.0);
    match kind.as_str() {
        "mouse_down" | "mouse_up" | "double_click" | "click" => {
            let p: Press = parse(&body)?;
            let (pos, modifiers) = (DVec2::new(p.x.0, p.y.0), p.modifiers.0);
            let button = p.button.map_or(Button::Left, |b| b.0);
            let down = Event::MouseDown { pos, button, modifiers };
            let up = Event::MouseUp { pos, button, modifiers };
            match kind.as_str() {
                "mouse_down" => one(down),
                "mouse_up" => one(up),
                "click" => Ok(Action::Events(vec![down, up])),
                _ => one(Event::DoubleClick { pos, button, modifiers }),
            }
        }
        "mouse_move" => {
            let m: Move = parse(&body)?;
            one(Event::MouseMove {
                pos: DVec2::new(m.x.0, m.y.0),
                modifiers: m.modifiers.0,
            })
        }
        "drag" => drag(parse(&body)?),
        "wheel" => {
            let w: Wheel = parse(&body)?;
            one(Event::Wheel {
                pos: DVec2::new(or_zero(w.x), or_zero(w.y)),
                delta: w.delta.0,
                modifiers: w.modifiers.0,
            })
        }
        "key" => {
            let k: KeyPress = parse(&body)?;
            one(Event::Key {
                key: k.key.0,
                modifiers: k.modifiers.0,
            })
        }
        "set" => {
            if empty {
                return Err(FormatError::new(
                    "",
                    format!("nothing to set: expected one of {}", PATCH_KEYS.join(", ")),
                ));
            }
            let patch = parse::<Patch>(&body)?.into_object_style(base)?;
            step(Step::Set { patch: Box::new(patch) })
        }
        "select" => {
            let s: Select = parse(&body)?;
            step(Step::Select {
                ids: s.ids.into_iter().map(|i| i.0).collect(),
                names: s.names,
                reference: s.reference.map(|r| r.0),
            })
        }
        "mode" => step(Step::Mode(parse::<SetMode>(&body)?.mode.0)),
        "tool" => step(Step::Tool(parse::<SetTool>(&body)?.tool.0)),
        "orbit" => {
            let t: Turn = parse(&body)?;
            step(Step::Orbit {
                yaw_deg: or_zero(t.yaw),
                pitch_deg: or_zero(t.pitch),
            })
        }
        "pan" => {
            let p: Pan = parse(&body)?;
            step(Step::Pan {
                dx: or_zero(p.dx),
                dy: or_zero(p.dy),
            })
        }
        "zoom" => step(Step::Zoom {
            factor: parse::<Zoom>(&body)?.factor.0,
        }),
        "camera" => step(Step::Camera(parse::<CameraEntry>(&body)?.0)),
        "fit" | "undo" | "redo" => {
            parse::<NoFields>(&body)?;
            step(match kind.as_str() {
                "fit" => Step::Fit,
                "undo" => Step::Undo,
                _ => Step::Redo,
            })
        }
        "screenshot" => {
            let s: Screenshot = parse(&body)?;
            Ok(Action::Screenshot {
                path: s.path,
                overlay: s.overlay,
            })
        }
        "save_style" => Ok(Action::SaveStyle(parse::<SaveStyle>(&body)?.path)),
        other => Err(FormatError::new(
            "",
            format!("unknown event type {other:?}: expected {EVENT_TYPES}"),
        )),
    }
}

/// A press, the moves and the release of a drag.
fn drag(d: Drag) -> Result<Action, FormatError> {
    let button = d.button.map_or(Button::Left, |b| b.0);
    let modifiers = d.modifiers.0;
    let path = match d.path {
        Some(p) => {
            if d.from.is_some() || d.to.is_some() || d.steps.is_some() {
                return Err(FormatError::new("", "give either path or from/to/steps, not both"));
            }
            p.0
        }
        None => {
            let missing = |key: &str| FormatError::new("", format!("missing field `{key}`"));
            let from = d.from.ok_or_else(|| missing("from"))?.0;
            let to = d.to.ok_or_else(|| missing("to"))?.0;
            let n = d.steps.map_or(DRAG_STEPS, |s| s.0 as u32);
            std::iter::once(from)
                .chain((1..=n).map(|k| from + (to - from) * (k as f64 / n as f64)))
                .collect()
        }
    };
    let (first, last) = (path[0], path[path.len() - 1]);
    let mut events = vec![Event::MouseDown {
        pos: first,
        button,
        modifiers,
    }];
    events.extend(path[1..].iter().map(|&pos| Event::MouseMove { pos, modifiers }));
    events.push(Event::MouseUp {
        pos: last,
        button,
        modifiers,
    });
    Ok(Action::Events(events))
}
