//! The style file's `"display"` section: background (a colour, or
//! `"transparent"`), highlight colour and samples per pixel (1, 4, 9, 36).
//!
//! ```json
//! "display": { "background": "transparent", "highlight": [1, 0.55, 0.1], "samples": 4 }
//! ```

use std::fmt;

use serde::de;
use serde::{Deserialize, Deserializer, Serialize, Serializer};
use serde_with::skip_serializing_none;

use super::format::Unit;
use super::values::{Array, Checked, Count};
use crate::look::DisplaySettings;

#[skip_serializing_none]
#[derive(Debug, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct DisplayEntry {
    pub background: Option<BackgroundEntry>,
    pub highlight: Option<Array<Checked<Unit>, 3>>,
    pub samples: Option<Samples>,
}

impl DisplayEntry {
    pub fn apply(self, d: &mut DisplaySettings) {
        match self.background {
            Some(BackgroundEntry::Color(c)) => {
                d.background = c.values();
                d.transparent = false;
            }
            Some(BackgroundEntry::Transparent) => d.transparent = true,
            None => {}
        }
        if let Some(c) = self.highlight {
            d.highlight = c.values();
        }
        if let Some(Samples(n)) = self.samples {
            d.samples = Some(n);
        }
    }

    /// Every setting, so that it reads back the same. A transparent
    /// background keeps the default colour for the initial levels.
    pub fn of(d: &DisplaySettings) -> Self {
        Self {
            background: Some(match d.transparent {
                true => BackgroundEntry::Transparent,
                false => BackgroundEntry::Color(Array::of(d.background, Checked::of)),
            }),
            highlight: Some(Array::of(d.highlight, Checked::of)),
            samples: d.samples.map(Samples),
        }
    }
}

/// `[r, g, b]` or `"transparent"`.
#[derive(Debug)]
pub enum BackgroundEntry {
    Color(Array<Checked<Unit>, 3>),
    Transparent,
}

impl<'de> Deserialize<'de> for BackgroundEntry {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct Visitor;
        impl<'de> de::Visitor<'de> for Visitor {
            type Value = BackgroundEntry;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("[r, g, b] or \"transparent\"")
            }
            fn visit_str<E: de::Error>(self, s: &str) -> Result<BackgroundEntry, E> {
                match s {
                    "transparent" => Ok(BackgroundEntry::Transparent),
                    _ => Err(E::custom(format!(
                        "unknown background {s:?}: expected [r, g, b] or \"transparent\""
                    ))),
                }
            }
            fn visit_seq<A: de::SeqAccess<'de>>(self, seq: A) -> Result<BackgroundEntry, A::Error> {
                Array::deserialize(de::value::SeqAccessDeserializer::new(seq)).map(BackgroundEntry::Color)
            }
        }
        d.deserialize_any(Visitor)
    }
}

impl Serialize for BackgroundEntry {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self {
            BackgroundEntry::Color(c) => c.serialize(s),
            BackgroundEntry::Transparent => s.serialize_str("transparent"),
        }
    }
}

/// Samples per pixel, one of [`crate::render::settings::SAMPLE_COUNTS`].
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Samples(pub u32);

impl<'de> Deserialize<'de> for Samples {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let Count(n) = Count::deserialize(d)?;
        crate::render::settings::check_samples(n)
            .map(Self)
            .map_err(de::Error::custom)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::style::values::parse;
    use serde_json::json;

    #[test]
    fn backgrounds_and_samples() {
        let mut d = crate::look::Look::default().display;
        parse::<DisplayEntry>(&json!({"background": "transparent", "samples": 4}))
            .unwrap()
            .apply(&mut d);
        assert!(d.transparent);
        assert_eq!(d.samples, Some(4));
        assert_eq!(d.background, [1.0; 3]);
        let v = serde_json::to_value(DisplayEntry::of(&d)).unwrap();
        assert_eq!(v["background"], json!("transparent"));
        parse::<DisplayEntry>(&json!({"background": [0, 0.5, 1]}))
            .unwrap()
            .apply(&mut d);
        assert!(!d.transparent);
        assert_eq!(d.background, [0.0, 0.5, 1.0]);
        let e = parse::<DisplayEntry>(&json!({"background": [0, 2, 1]})).unwrap_err();
        assert_eq!(e.path, "background[1]", "{e:?}");
        let e = parse::<DisplayEntry>(&json!({"background": "clear"})).unwrap_err();
        assert!(e.message.contains("transparent"), "{e:?}");
        let e = parse::<DisplayEntry>(&json!({"samples": 3})).unwrap_err();
        assert_eq!(e.path, "samples");
        assert!(e.message.contains("1, 4, 9 or 36"), "{e:?}");
    }
}
