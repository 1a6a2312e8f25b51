//! Input events, as a window delivers them or a script replays them, and
//! the direct steps a script (or a widget) can take without a pointer.

use glam::DVec2;

use super::manipulation::Mode;
use super::selection::StrokeTool;
use crate::camera::Orbit;
use crate::look::ObjectStyle;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Button {
    Left,
    Middle,
    Right,
}

#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Modifiers {
    pub shift: bool,
    pub ctrl: bool,
    pub alt: bool,
}

/// A key, by what it means rather than where it is: letters lower-case.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Key {
    Char(char),
    Escape,
    Enter,
    Delete,
}

impl Key {
    /// A single character, or one of `escape`, `enter`, `delete`.
    pub fn parse(s: &str) -> Option<Self> {
        let mut chars = s.chars();
        match (chars.next(), chars.next()) {
            (Some(c), None) => Some(Key::Char(c.to_ascii_lowercase())),
            _ => match s {
                "escape" => Some(Key::Escape),
                "enter" => Some(Key::Enter),
                "delete" => Some(Key::Delete),
                _ => None,
            },
        }
    }
}

/// One input event. Positions are pixel positions with whole values at
/// pixel centres (see `camera_control`). A window reports a double click
/// as `DoubleClick` in place of the second press and its release; the
/// first press and release arrive as usual.
#[derive(Clone, Debug, PartialEq)]
pub enum Event {
    MouseDown {
        pos: DVec2,
        button: Button,
        modifiers: Modifiers,
    },
    MouseMove {
        pos: DVec2,
        modifiers: Modifiers,
    },
    MouseUp {
        pos: DVec2,
        button: Button,
        modifiers: Modifiers,
    },
    DoubleClick {
        pos: DVec2,
        button: Button,
        modifiers: Modifiers,
    },
    /// Scroll wheel: positive `delta` zooms in, one notch per unit.
    Wheel {
        pos: DVec2,
        delta: f64,
        modifiers: Modifiers,
    },
    Key {
        key: Key,
        modifiers: Modifiers,
    },
    Step(Step),
}

/// A direct step: what a widget or a script does without the pointer.
#[derive(Clone, Debug, PartialEq)]
pub enum Step {
    /// Applies a patch to every selected object (one undo step): gradient
    /// q, f, p, levels, formula; transfer function; projector; visibility.
    /// Boxed: a patch is far larger than every other step or event.
    Set {
        patch: Box<ObjectStyle>,
    },
    /// Replaces the selection; objects are named by id or by node name.
    Select {
        ids: Vec<u32>,
        names: Vec<String>,
        reference: Option<u32>,
    },
    Mode(Mode),
    Tool(StrokeTool),
    /// Turns the camera (degrees): yaw about up, pitch about right.
    Orbit {
        yaw_deg: f64,
        pitch_deg: f64,
    },
    /// Moves the view by pixels.
    Pan {
        dx: f64,
        dy: f64,
    },
    /// Moves the eye towards the target by a factor.
    Zoom {
        factor: f64,
    },
    /// Fits the view to the shown objects, keeping the direction.
    Fit,
    /// The default framing from these angles (as `--camera`).
    Camera(Orbit),
    Undo,
    Redo,
}
