//! Style files (JSON): global defaults, per-object overrides selected by node
//! name or object index, and the settings of the enhancement and display
//! passes. Every error names the file and the key's path in it.
//!
//! - `format`: the file's serde types, and the check each value gets;
//! - `values`: checked values shared with script files;
//! - `resolve`: selectors, defaults and overrides → per-object feature sets;
//! - `contrast`: the levels nothing sets, per object (`"contrast"`);
//! - `writer`: a style as a file again (what an edited session saves).
//!
//! What the renderer and the interaction see is [`crate::look`].
//!
//! ```json
//! {
//!   "defaults": {
//!     "contrast": "auto",
//!     "gradient": { "q": 6, "f": 0.6, "p": 1.0, "levels": [0.25, 1.0], "formula": "canonical" },
//!     "transfer": "none",
//!     "projector": { "direction": "oobb", "symmetric": false, "scale": 1.0 }
//!   },
//!   "objects": [
//!     { "name": "gear_large", "transfer": { "curve": [[0, 0.2], [1, 1]] } },
//!     { "index": 3, "projector": { "direction": [0, 0, 1] } },
//!     { "name": "housing", "visible": false },
//!     { "name": "pump_body", "shading": "gooch" }
//!   ],
//!   "enhance": {
//!     "edges": { "enabled": true, "object_id": true, "normal_threshold": 0.35,
//!                "depth_threshold": 0.02, "strength": 0.9 },
//!     "unsharp": { "enabled": true, "sigma": 3.0, "lambda": 6.0 }
//!   },
//!   "display": { "background": [1, 1, 1], "highlight": [1.0, 0.55, 0.1] },
//!   "transfer_texels": 128,
//!   "view": { "projection": "orthographic", "named": "iso" }
//! }
//! ```

use std::path::Path;

use serde_json::Value;

use crate::look::{DirectionSource, Look, ObjectStyle};
use crate::math::gradient::Formula;
use crate::shading::ShadingModel;
use crate::transfer::TransferFn;

pub mod contrast;
pub mod display;
pub mod format;
pub mod resolve;
pub mod values;
pub mod view;
mod writer;

use crate::confine::IoCause;
pub use contrast::Contrast;
use format::StyleFile;
use values::{FormatError, Obj};

/// A style error: the file, the key's path in it, and what is wrong.
#[derive(Debug, thiserror::Error, PartialEq)]
#[error("{file}: {path}: {message}")]
pub struct StyleError {
    pub file: String,
    pub path: String,
    pub message: String,
    /// What the system said, where the file could not be read.
    #[source]
    pub io: Option<IoCause>,
}

impl StyleError {
    fn at(file: &str, e: FormatError) -> Self {
        Self {
            file: file.to_owned(),
            path: if e.path.is_empty() { "(root)".into() } else { e.path },
            message: e.message,
            io: None,
        }
    }
}

/// Which objects an override applies to.
#[derive(Clone, Debug, PartialEq)]
pub enum Selector {
    /// Every instance with this node name.
    Name(String),
    /// The object at this index (its id − 1).
    Index(usize),
}

#[derive(Clone, Debug, PartialEq)]
pub struct Style {
    pub file: String,
    /// How each object's initial levels are chosen where nothing sets them.
    pub contrast: Contrast,
    pub defaults: ObjectStyle,
    /// Each with the path of its selector in the file, for errors.
    pub overrides: Vec<(Selector, ObjectStyle, String)>,
    pub look: Look,
    /// The saved view; `None`: the default framing.
    pub view: Option<crate::framing::ViewSpec>,
}

impl Default for Style {
    fn default() -> Self {
        Self {
            file: "<built-in style>".into(),
            contrast: Contrast::Auto,
            defaults: ObjectStyle {
                q: Some(0.0),
                f: Some(0.0),
                p: Some(1.0),
                // Chosen per object by `contrast` unless a file sets them.
                levels: None,
                formula: Some(Formula::Canonical),
                transfer: Some(TransferFn::None),
                direction: Some(DirectionSource::Oobb),
                symmetric: Some(false),
                scale: Some(1.0),
                anchor: None,
                visible: Some(true),
                shading: Some(ShadingModel::Gradient),
                texture: Some(None),
                band_length: None,
                contours: None,
            },
            overrides: Vec::new(),
            look: Look::default(),
            view: None,
        }
    }
}

impl Style {
    pub fn load(path: &Path) -> Result<Self, StyleError> {
        let file = path.display().to_string();
        let text = crate::confine::read_text(path, crate::confine::STYLE_BYTES).map_err(|e| match e {
            crate::confine::TextError::Io(e) => StyleError {
                io: Some(IoCause::new(e)),
                ..StyleError::at(&file, FormatError::new("(file)", "cannot read"))
            },
            refused => StyleError::at(&file, FormatError::new("(file)", refused.to_string())),
        })?;
        Self::parse(&text, &file, path.parent().unwrap_or(Path::new(".")))
    }

    /// Parses style-file text; `base` resolves relative image paths.
    pub fn parse(text: &str, file: &str, base: &Path) -> Result<Self, StyleError> {
        let value: Value = serde_json::from_str(text)
            .map_err(|e| StyleError::at(file, FormatError::new("(file)", format!("not valid JSON: {e}"))))?;
        Self::from_value(&value, file, base)
    }

    /// Parses a style from JSON; `base` resolves relative image paths.
    pub fn from_value(v: &Value, file: &str, base: &Path) -> Result<Self, StyleError> {
        let Obj(f) = values::parse::<Obj<StyleFile>>(v).map_err(|e| StyleError::at(file, e))?;
        f.into_style(file, base)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::DVec3;
    use serde_json::json;

    #[test]
    fn an_unreadable_style_keeps_the_system_error_as_its_source() {
        let e = Style::load(Path::new("/nonexistent/projtex/style.json")).unwrap_err();
        assert_eq!(e.to_string(), "/nonexistent/projtex/style.json: (file): cannot read");
        let io = e.io.as_ref().expect("the io::Error is kept");
        assert_eq!(io.0.kind(), std::io::ErrorKind::NotFound);
        assert!(std::error::Error::source(&e).is_some());
    }

    fn parse(v: Value) -> Result<Style, StyleError> {
        Style::from_value(&v, "s.json", Path::new("."))
    }

    #[test]
    fn errors_name_the_key_path() {
        let e = parse(json!({"defaults": {"gradient": {"q": -1}}})).unwrap_err();
        assert_eq!(e.path, "defaults.gradient.q");
        let e = parse(json!({"defaults": {"gradient": {"f": 1.5}}})).unwrap_err();
        assert_eq!(e.path, "defaults.gradient.f");
        let e = parse(json!({"defaults": {"gradient": {"p": 0}}})).unwrap_err();
        assert_eq!(e.path, "defaults.gradient.p");
        let e = parse(json!({"objects": [{"index": 0}, {"name": "x", "gradiant": {}}]})).unwrap_err();
        assert_eq!(e.path, "objects[1].gradiant");
        assert!(e
            .to_string()
            .starts_with("s.json: objects[1].gradiant: unknown field `gradiant`, expected one of"));
        let e = parse(json!({"enhance": {"unsharp": {"sigma": "big"}}})).unwrap_err();
        assert_eq!(e.path, "enhance.unsharp.sigma");
        assert_eq!(e.message, "expected a finite number, got \"big\"");
        let e = parse(json!({"defaults": {"projector": {"direction": [0, 0, 0]}}})).unwrap_err();
        assert_eq!(e.path, "defaults.projector.direction");
        let e = parse(json!({"defaults": {"transfer": {"curve": [[0, 0], [0, 1]]}}})).unwrap_err();
        assert_eq!(e.path, "defaults.transfer.curve");
    }

    #[test]
    fn errors_name_the_value_and_the_range() {
        let e =
            parse(json!({"objects": [{"index": 0}, {"index": 1}, {"index": 2, "gradient": {"f": 1.2}}]})).unwrap_err();
        assert_eq!(
            e.to_string(),
            "s.json: objects[2].gradient.f: f = 1.2 is out of range: expected 0 <= f <= 1"
        );
        let e = parse(json!({"defaults": {"gradient": {"q": 2.5}}})).unwrap_err();
        assert!(e.message.starts_with("q = 2.5 is out of range"), "{}", e.message);
        let e = parse(json!({"enhance": {"edges": {"strength": 1.5}}})).unwrap_err();
        assert_eq!(e.path, "enhance.edges.strength");
        assert_eq!(e.message, "1.5 is out of range: expected 0 <= value <= 1");
        let e = parse(json!({"display": {"highlight": [1, 0.5, -0.1]}})).unwrap_err();
        assert_eq!(e.path, "display.highlight[2]");
        let e = parse(json!({"enhance": {"unsharp": {"sigma": 0.1}}})).unwrap_err();
        assert_eq!(e.message, "0.1 is out of range: expected 0.5 <= value <= 16");
        let e = parse(json!({"objects": [{"name": "a", "index": 1}]})).unwrap_err();
        assert_eq!(
            (e.path.as_str(), e.message.as_str()),
            ("objects[0]", "needs exactly one of \"name\" or \"index\"")
        );
        let e = parse(json!({"objects": [{"index": -1}]})).unwrap_err();
        assert_eq!(e.path, "objects[0].index");
        assert_eq!(e.message, "expected a non-negative whole number, got -1");
        let e = parse(json!({"objects": {"index": 1}})).unwrap_err();
        assert_eq!(e.path, "objects");
        let e = parse(json!({"defaults": {"visible": 1}})).unwrap_err();
        assert_eq!(e.path, "defaults.visible");
        assert!(e.message.contains("expected a boolean"), "{}", e.message);
        let e = parse(json!({"defaults": {"projector": {"scales": 1}}})).unwrap_err();
        assert_eq!(e.path, "defaults.projector.scales");
        let e = parse(json!({"defaults": {"shading": "toon"}})).unwrap_err();
        assert_eq!(
            e.message,
            "unknown shading model \"toon\": expected gradient, phong, gooch or cel"
        );
        let e = parse(json!({"defaults": {"projector": {"direction": [0, "x", 1]}}})).unwrap_err();
        assert_eq!(e.path, "defaults.projector.direction[1]");
        let e = parse(json!(["defaults"])).unwrap_err();
        assert_eq!(e.path, "(root)");
        // serde_json reads a number beyond f64 as out of range, not as infinity.
        let e = Style::parse(r#"{"defaults": {"gradient": {"p": 1e400}}}"#, "s.json", Path::new(".")).unwrap_err();
        assert_eq!(e.path, "(file)");
        assert!(e.message.contains("number out of range"), "{}", e.message);
    }

    #[test]
    fn image_transfer_loads_relative_to_the_style_file() {
        let dir = std::env::temp_dir().join(format!("projtex-style-img-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let img = image::GrayImage::from_fn(5, 2, |x, _| image::Luma([(x * 255 / 4) as u8]));
        img.save(dir.join("ramp.png")).unwrap();
        let s = Style::from_value(
            &json!({"defaults": {"transfer": {"image": "ramp.png"}}}),
            "s.json",
            &dir,
        )
        .unwrap();
        let t = s.defaults.transfer.unwrap();
        assert!(t.needs_texture());
        assert!((t.eval(0.5) - 127.0 / 255.0).abs() < 1e-6, "{}", t.eval(0.5));
        assert_eq!(t.eval(1.0), 1.0);
        let e = Style::from_value(
            &json!({"defaults": {"transfer": {"image": "nope.png"}}}),
            "s.json",
            &dir,
        )
        .unwrap_err();
        assert_eq!(e.path, "defaults.transfer.image");
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn a_saved_style_reads_back_to_the_same_style() {
        let s = parse(json!({
            "defaults": {"gradient": {"q": 4, "f": 0.5, "p": 1.3, "levels": [0.1, 0.9], "formula": "paper-listing"},
                         "transfer": {"curve": [[0, 0.2], [0.5, 0.7], [1, 1]], "interpolation": "linear"}},
            "objects": [
                {"index": 1, "gradient": {"q": 8}, "transfer": {"gray": 0.25}, "visible": false},
                {"name": "x", "projector": {"direction": [0.1, 0.2, 0.3], "symmetric": true, "scale": 0.1 + 0.2,
                                             "anchor": [1e-17, 3.0e8, -2.5]}, "transfer": "none"},
                {"index": 2, "projector": {"direction": "aabb"}}
            ],
            "enhance": {"edges": {"enabled": false, "strength": 0.3}, "unsharp": {"sigma": 2.5}},
            "display": {"background": [0.9, 0.9, 1.0]},
            "transfer_texels": 64
        }))
        .unwrap();
        let text = s.to_json_text();
        let back = Style::parse(&text, "s.json", Path::new(".")).unwrap();
        assert_eq!(back, s, "{text}");
        // One line per top-level key and per override, the selector first.
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines.len(), 2 + 5 + 1 + s.overrides.len(), "{text}");
        assert!(
            lines[1].starts_with("  \"defaults\": {\"contrast\":\"auto\",\"gradient\":{\"q\":4,"),
            "{text}"
        );
        assert!(lines[3].starts_with("    {\"index\":1,\"gradient\""), "{text}");
        assert!(lines[4].starts_with("    {\"name\":\"x\","), "{text}");
        assert_eq!(lines[6], "  ],");
        assert_eq!(lines.last(), Some(&"}"));
        let empty = Style::default().to_json_text();
        assert!(empty.contains("\n  \"objects\": [],\n"), "{empty}");
        assert_eq!(
            Style::parse(&empty, "s.json", Path::new(".")).unwrap().defaults,
            Style::default().defaults
        );
    }

    #[test]
    fn patches_read_on_their_own() {
        let patch = |v: Value| {
            values::parse::<format::Patch>(&v)
                .and_then(|p| p.into_object_style(Path::new(".")))
                .map_err(|e| e.under("events[2]"))
        };
        assert_eq!(patch(json!({"gradient": {"q": 5}})).unwrap().q, Some(5.0));
        assert_eq!(
            patch(json!({"gradient": {"f": 3}})).unwrap_err().path,
            "events[2].gradient.f"
        );
        let e = patch(json!({"colour": 1})).unwrap_err();
        assert_eq!(e.path, "events[2].colour");
        assert!(
            e.message
                .starts_with("unknown field `colour`, expected one of `gradient`"),
            "{}",
            e.message
        );
        let e = patch(json!({"transfer": {"image": "no-such-image.png"}})).unwrap_err();
        assert_eq!(e.path, "events[2].transfer.image");
        // The keys the script's `set` step lists are the patch's own.
        let full = format::Patch::from(&Style::default().defaults);
        let v = serde_json::to_value(full).unwrap();
        let keys: Vec<&str> = v.as_object().unwrap().keys().map(String::as_str).collect();
        let mut expected = format::PATCH_KEYS.to_vec();
        expected.sort();
        assert_eq!(keys, expected);
    }

    #[test]
    fn direction_sources_give_their_axes() {
        use crate::scene::builder::{Primitive, SceneBuilder};
        // A lopsided tetrahedron whose longest box axis, longest world axis
        // and diameter all differ; a copy far towards −X moves the scene
        // centre away from it.
        let pts = [(0.0, 0.0, 0.0), (1.0, 5.0, 0.0), (2.0, 1.0, 0.5), (-1.0, 2.0, 0.3)].map(DVec3::from);
        let prim = |shift: DVec3| Primitive {
            positions: pts.iter().map(|&p| p + shift).collect(),
            normals: None,
            indices: vec![0, 1, 2, 0, 2, 3, 0, 3, 1, 1, 3, 2],
            source_vertices: 4,
        };
        let mut b = SceneBuilder::new("t");
        b.add_object("a", None, vec![prim(DVec3::ZERO)]);
        b.add_object("b", None, vec![prim(DVec3::new(-50.0, 0.0, 0.0))]);
        let scene = b.build();
        let dir = |d: Value, symmetric: bool| {
            let st = parse(json!({"defaults": {"projector": {"direction": d, "symmetric": symmetric}}})).unwrap();
            st.resolve(&scene).unwrap().features[0].projector.direction
        };
        let obj = &scene.objects[0];
        assert!((dir(json!("oobb"), false) - obj.obb.longest_axis()).length() < 1e-12);
        assert_eq!(dir(json!("aabb"), false), DVec3::Y);
        let diameter = (DVec3::new(1.0, 5.0, 0.0) - DVec3::ZERO).normalize();
        assert!((dir(json!("diameter"), false) - diameter).length() < 1e-6);
        // Symmetric: away from the scene centre, which lies towards −X.
        for d in [json!("oobb"), json!("aabb"), json!("diameter"), json!([-1, 0, 0])] {
            let v = dir(d.clone(), true);
            assert!(v.dot(obj.obb.centre - scene.aabb.centre()) >= 0.0, "{d} {v}");
        }
        let e = parse(json!({"defaults": {"projector": {"direction": "sphere"}}})).unwrap_err();
        assert_eq!(e.path, "defaults.projector.direction");
        assert!(e.message.contains("\"diameter\""), "{}", e.message);
    }

    #[test]
    fn overrides_layer_on_defaults() {
        let s = parse(json!({
            "defaults": {"gradient": {"q": 4, "f": 0.5}},
            "objects": [{"index": 1, "gradient": {"q": 8}}]
        }))
        .unwrap();
        let mut o = s.defaults.clone();
        o.overlay(&s.overrides[0].1);
        assert_eq!(o.q, Some(8.0));
        assert_eq!(o.f, Some(0.5));
    }
}
