//! The style file format: serde types that mirror the JSON keys one for one
//! (`deny_unknown_fields`), read and written through the same derives.
//! Every value is checked as it is read, so an error's path (from
//! `serde_path_to_error`) ends at the key that is wrong; the checks
//! themselves belong to the domain types (`GradientParams::check_fade`,
//! `check_curve`, the ranges in `crate::look`), this module only says which
//! applies where.

use std::fmt;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use glam::DVec3;
use serde::de;
use serde::{Deserialize, Deserializer, Serialize, Serializer};
// Every optional key is left out of a saved file when unset.
use serde_with::skip_serializing_none;

use super::contrast::Contrast;
use super::values::{Array, Checked, Count, Finite, FormatError, Name, Named, Obj, Rule};
use super::{Selector, Style, StyleError};
use crate::color_ramp::{check_stops, parse_hex, to_hex, ColorRamp, RampSpace};
use crate::look::{check_range, Contours, DirectionSource, EdgeSettings, Look, ObjectStyle, UnsharpSettings, UNIT};
use crate::math::gradient::{Formula, GradientParams};
use crate::math::projector::{check_scale, unit_direction};
use crate::projected_texture::{ProjectedTexture, MAX_REPEAT};
use crate::shading::ShadingModel;
use crate::transfer::{check_curve, Interpolation, TransferFn};

/// Declares rules, each one line naming the domain check it applies.
macro_rules! number_rules {
    ($($(#[$doc:meta])* $name:ident => $check:expr;)*) => {$(
        $(#[$doc])*
        pub enum $name {}
        impl Rule for $name {
            fn check(x: f64) -> Result<f64, String> {
                let check: fn(f64) -> Result<f64, String> = $check;
                check(x)
            }
        }
    )*};
}

number_rules! {
    Bands => |q| GradientParams::check_bands(q).map(|_| q).map_err(|e| e.to_string());
    Fade => |f| GradientParams::check_fade(f).map_err(|e| e.to_string());
    Power => |p| GradientParams::check_power(p).map_err(|e| e.to_string());
    Scale => |s| check_scale(s).map_err(|e| e.to_string());
    BandLength => |b| crate::math::metric::check_band_length(b).map_err(|e| e.to_string());
    ContourWidth => |x| check_range(x, &Contours::WIDTH_PX);
    ContourStrength => |x| check_range(x, &Contours::STRENGTH);
    /// Levels, colours, gray values.
    Unit => |x| check_range(x, &UNIT);
    NormalThreshold => |x| check_range(x, &EdgeSettings::NORMAL_THRESHOLD);
    DepthThreshold => |x| check_range(x, &EdgeSettings::DEPTH_THRESHOLD);
    Strength => |x| check_range(x, &EdgeSettings::STRENGTH);
    Sigma => |x| check_range(x, &UnsharpSettings::SIGMA);
    /// Repeats of a projected texture: non-zero, at most MAX_REPEAT either way.
    Repeat => |x| if x != 0.0 && x.abs() <= MAX_REPEAT {
        Ok(x)
    } else {
        Err(format!("repeat {x} is out of range: expected 0 < |repeat| <= {MAX_REPEAT}"))
    };
    Lambda => |x| check_range(x, &UnsharpSettings::LAMBDA);
}

impl Named for ShadingModel {
    const WHAT: &'static str = "shading model";
    const ALL: &'static [Self] = &ShadingModel::ALL;
    fn name(self) -> &'static str {
        ShadingModel::name(self)
    }
}

impl Named for Contrast {
    const WHAT: &'static str = "contrast";
    const ALL: &'static [Self] = &[Contrast::Auto, Contrast::Paper];
    fn name(self) -> &'static str {
        match self {
            Contrast::Auto => "auto",
            Contrast::Paper => "paper",
        }
    }
}

impl Named for Formula {
    const WHAT: &'static str = "formula";
    const ALL: &'static [Self] = &[Formula::Canonical, Formula::PaperListing];
    fn name(self) -> &'static str {
        match self {
            Formula::Canonical => "canonical",
            Formula::PaperListing => "paper-listing",
        }
    }
}

impl Named for Interpolation {
    const WHAT: &'static str = "interpolation";
    const ALL: &'static [Self] = &[Interpolation::Linear, Interpolation::Smooth];
    fn name(self) -> &'static str {
        match self {
            Interpolation::Linear => "linear",
            Interpolation::Smooth => "smooth",
        }
    }
}

/// The keys of a per-object patch (a style file's `defaults`, its
/// `objects[k]` without the selector, and a script's `set` step).
pub const PATCH_KEYS: &[&str] = &["gradient", "transfer", "projector", "visible", "shading", "texture"];

/// A per-object patch: only what it sets.
#[skip_serializing_none]
#[derive(Debug, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Patch {
    pub gradient: Option<Obj<GradientEntry>>,
    pub transfer: Option<TransferEntry>,
    pub projector: Option<Obj<ProjectorEntry>>,
    pub visible: Option<bool>,
    pub shading: Option<Name<ShadingModel>>,
    pub texture: Option<TextureEntry>,
}

/// `defaults`: a patch's keys and how the initial styles are chosen, which
/// is a choice for the whole scene and so has no place in an override.
#[skip_serializing_none]
#[derive(Debug, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct DefaultsEntry {
    pub contrast: Option<Name<Contrast>>,
    pub gradient: Option<Obj<GradientEntry>>,
    pub transfer: Option<TransferEntry>,
    pub projector: Option<Obj<ProjectorEntry>>,
    pub visible: Option<bool>,
    pub shading: Option<Name<ShadingModel>>,
    pub texture: Option<TextureEntry>,
}

impl DefaultsEntry {
    pub fn split(self) -> (Option<Contrast>, Patch) {
        let patch = Patch {
            gradient: self.gradient,
            transfer: self.transfer,
            projector: self.projector,
            visible: self.visible,
            shading: self.shading,
            texture: self.texture,
        };
        (self.contrast.map(|c| c.0), patch)
    }

    pub fn join(contrast: Contrast, p: Patch) -> Self {
        Self {
            contrast: Some(Name(contrast)),
            gradient: p.gradient,
            transfer: p.transfer,
            projector: p.projector,
            visible: p.visible,
            shading: p.shading,
            texture: p.texture,
        }
    }
}

/// `objects[k]`: a selector, written first, and a patch's keys.
#[skip_serializing_none]
#[derive(Debug, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ObjectEntry {
    pub name: Option<String>,
    pub index: Option<Count>,
    pub gradient: Option<Obj<GradientEntry>>,
    pub transfer: Option<TransferEntry>,
    pub projector: Option<Obj<ProjectorEntry>>,
    pub visible: Option<bool>,
    pub shading: Option<Name<ShadingModel>>,
    pub texture: Option<TextureEntry>,
}

impl ObjectEntry {
    pub fn split(self) -> (Option<String>, Option<Count>, Patch) {
        let patch = Patch {
            gradient: self.gradient,
            transfer: self.transfer,
            projector: self.projector,
            visible: self.visible,
            shading: self.shading,
            texture: self.texture,
        };
        (self.name, self.index, patch)
    }

    pub fn join(name: Option<String>, index: Option<Count>, p: Patch) -> Self {
        Self {
            name,
            index,
            gradient: p.gradient,
            transfer: p.transfer,
            projector: p.projector,
            visible: p.visible,
            shading: p.shading,
            texture: p.texture,
        }
    }
}

#[skip_serializing_none]
#[derive(Debug, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct GradientEntry {
    pub q: Option<Checked<Bands>>,
    pub f: Option<Checked<Fade>>,
    pub p: Option<Checked<Power>>,
    pub levels: Option<Array<Checked<Unit>, 2>>,
    pub formula: Option<Name<Formula>>,
    /// Metric bands (scene units); a patch gives it or `q`, not both.
    pub band_length: Option<Checked<BandLength>>,
    pub contours: Option<Obj<ContoursEntry>>,
}

/// Lines at band boundaries; an unset key takes [`ContoursEntry::DEFAULT`].
#[skip_serializing_none]
#[derive(Debug, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ContoursEntry {
    pub width_px: Option<Checked<ContourWidth>>,
    pub strength: Option<Checked<ContourStrength>>,
}

impl ContoursEntry {
    pub const DEFAULT: Contours = Contours {
        width_px: 1.0,
        strength: 0.8,
    };

    fn contours(&self) -> Contours {
        Contours {
            width_px: self.width_px.map_or(Self::DEFAULT.width_px, |x| x.0),
            strength: self.strength.map_or(Self::DEFAULT.strength, |x| x.0),
        }
    }
}

#[skip_serializing_none]
#[derive(Debug, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ProjectorEntry {
    pub direction: Option<Direction>,
    pub symmetric: Option<bool>,
    pub scale: Option<Checked<Scale>>,
    pub anchor: Option<Array<Finite, 3>>,
}

const DIRECTIONS: &str = "\"oobb\", \"aabb\", \"diameter\" or [x, y, z]";

/// `"oobb"`, `"aabb"`, `"diameter"` or a direction `[x, y, z]` of some length.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Direction(pub DirectionSource);

impl<'de> Deserialize<'de> for Direction {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct Visitor;
        impl<'de> de::Visitor<'de> for Visitor {
            type Value = DirectionSource;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str(DIRECTIONS)
            }
            fn visit_str<E: de::Error>(self, s: &str) -> Result<DirectionSource, E> {
                match s {
                    "oobb" => Ok(DirectionSource::Oobb),
                    "aabb" => Ok(DirectionSource::Aabb),
                    "diameter" => Ok(DirectionSource::Diameter),
                    _ => Err(E::custom(format!("unknown direction {s:?}: expected {DIRECTIONS}"))),
                }
            }
            fn visit_seq<A: de::SeqAccess<'de>>(self, seq: A) -> Result<DirectionSource, A::Error> {
                let v =
                    DVec3::from(Array::<Finite, 3>::deserialize(de::value::SeqAccessDeserializer::new(seq))?.values());
                unit_direction(v).map_err(de::Error::custom)?;
                Ok(DirectionSource::Fixed(v))
            }
        }
        d.deserialize_any(Visitor).map(Self)
    }
}

impl Serialize for Direction {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self.0 {
            DirectionSource::Oobb => s.serialize_str("oobb"),
            DirectionSource::Aabb => s.serialize_str("aabb"),
            DirectionSource::Diameter => s.serialize_str("diameter"),
            DirectionSource::Fixed(v) => Array::of(v.to_array(), Finite).serialize(s),
        }
    }
}

const TRANSFERS: &str =
    "\"none\", {\"gray\": g}, {\"curve\": [[x, y], ...]}, {\"image\": \"file.png\"} or {\"colors\": [[x, \"#rrggbb\"], ...]}";

/// A transfer function as written; an image is loaded when the style is
/// built, relative to the file that names it.
#[derive(Debug)]
pub enum TransferEntry {
    None,
    Table(TransferTable),
}

/// The object form of a transfer function: exactly one of `gray`,
/// `curve` or `image`.
#[skip_serializing_none]
#[derive(Debug, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct TransferTable {
    pub gray: Option<Checked<Unit>>,
    pub curve: Option<Curve>,
    pub interpolation: Option<Name<Interpolation>>,
    pub image: Option<String>,
    pub colors: Option<Stops>,
    pub space: Option<Name<RampSpace>>,
}

impl<'de> Deserialize<'de> for TransferEntry {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct Visitor;
        impl<'de> de::Visitor<'de> for Visitor {
            type Value = TransferEntry;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str(TRANSFERS)
            }
            fn visit_str<E: de::Error>(self, s: &str) -> Result<TransferEntry, E> {
                match s {
                    "none" => Ok(TransferEntry::None),
                    _ => Err(E::custom(format!(
                        "unknown transfer function {s:?}: expected {TRANSFERS}"
                    ))),
                }
            }
            fn visit_map<A: de::MapAccess<'de>>(self, map: A) -> Result<TransferEntry, A::Error> {
                let t = TransferTable::deserialize(de::value::MapAccessDeserializer::new(map))?;
                let kinds = [
                    t.gray.is_some(),
                    t.curve.is_some(),
                    t.image.is_some(),
                    t.colors.is_some(),
                ];
                if kinds.into_iter().filter(|&k| k).count() != 1 {
                    return Err(de::Error::custom(
                        "needs exactly one of \"gray\", \"curve\", \"image\" or \"colors\"",
                    ));
                }
                if t.space.is_some() && t.colors.is_none() {
                    return Err(de::Error::custom("\"space\" belongs to \"colors\""));
                }
                Ok(TransferEntry::Table(t))
            }
        }
        d.deserialize_any(Visitor)
    }
}

impl Serialize for TransferEntry {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self {
            TransferEntry::None => s.serialize_str("none"),
            TransferEntry::Table(t) => t.serialize(s),
        }
    }
}

/// Curve control points, checked by [`check_curve`].
#[derive(Clone, Debug, PartialEq)]
pub struct Curve(pub Vec<[f64; 2]>);

impl<'de> Deserialize<'de> for Curve {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let points: Vec<[f64; 2]> = Vec::<Array<Finite, 2>>::deserialize(d)?
            .into_iter()
            .map(Array::values)
            .collect();
        check_curve(&points).map_err(de::Error::custom)?;
        Ok(Self(points))
    }
}

impl Serialize for Curve {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_seq(self.0.iter().map(|&p| Array::of(p, Finite)))
    }
}

/// One stop of a colour ramp: `[x, "#rrggbb"]`.
#[derive(Clone, Copy, Debug, Deserialize, Serialize)]
pub struct Stop(pub Finite, pub Hex);

/// An sRGB colour written `#rrggbb` (or `#rgb`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hex(pub [f64; 3]);

impl<'de> Deserialize<'de> for Hex {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let s = String::deserialize(d)?;
        parse_hex(&s).map(Self).map_err(de::Error::custom)
    }
}

impl Serialize for Hex {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(&to_hex(self.0))
    }
}

/// The stops of a colour ramp, checked by [`check_stops`].
#[derive(Clone, Debug)]
pub struct Stops(pub Vec<(f64, [f64; 3])>);

impl<'de> Deserialize<'de> for Stops {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let stops: Vec<(f64, [f64; 3])> = Vec::<Stop>::deserialize(d)?
            .into_iter()
            .map(|Stop(x, c)| (x.0, c.0))
            .collect();
        check_stops(&stops).map_err(de::Error::custom)?;
        Ok(Self(stops))
    }
}

impl Serialize for Stops {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_seq(self.0.iter().map(|&(x, c)| Stop(Finite(x), Hex(c))))
    }
}

impl Named for RampSpace {
    const WHAT: &'static str = "colour space";
    const ALL: &'static [Self] = &[RampSpace::Oklab, RampSpace::Srgb];
    fn name(self) -> &'static str {
        match self {
            RampSpace::Oklab => "oklab",
            RampSpace::Srgb => "srgb",
        }
    }
}

impl TransferEntry {
    /// The transfer function; `base` resolves a relative image path.
    fn load(self, base: &Path) -> Result<TransferFn, FormatError> {
        let t = match self {
            TransferEntry::None => return Ok(TransferFn::None),
            TransferEntry::Table(t) => t,
        };
        if let Some(g) = t.gray {
            return Ok(TransferFn::Gray(g.0));
        }
        if let Some(Stops(stops)) = t.colors {
            let space = t.space.map_or(RampSpace::default(), |s| s.0);
            let ramp = ColorRamp::new(stops, space).map_err(|m| FormatError::new("colors", m))?;
            return Ok(TransferFn::Colors(ramp));
        }
        if let Some(Curve(points)) = t.curve {
            let interpolation = t.interpolation.map_or(Interpolation::Smooth, |i| i.0);
            return Ok(TransferFn::Curve { points, interpolation });
        }
        let rel = PathBuf::from(t.image.unwrap_or_default());
        // Confined to the style's folder: a style someone sent must not
        // read other files (see src/confine.rs).
        TransferFn::from_image_inside(base, &rel).map_err(|m| FormatError::new("image", m))
    }
}

impl Patch {
    /// The settings the patch makes; `base` resolves relative image paths.
    /// Error paths are relative to the patch.
    pub fn into_object_style(self, base: &Path) -> Result<ObjectStyle, FormatError> {
        let mut s = ObjectStyle::default();
        if let Some(Obj(g)) = self.gradient {
            s.q = g.q.map(|x| x.0);
            s.f = g.f.map(|x| x.0);
            s.p = g.p.map(|x| x.0);
            s.levels = g.levels.map(Array::values);
            s.formula = g.formula.map(|x| x.0);
            if g.q.is_some() && g.band_length.is_some() {
                return Err(FormatError::new(
                    "gradient.band_length",
                    "give either q (a number of bands) or band_length (bands of a length), not both",
                ));
            }
            s.band_length = g.band_length.map(|x| x.0);
            s.contours = g.contours.map(|Obj(c)| c.contours());
        }
        if let Some(t) = self.transfer {
            s.transfer = Some(t.load(base).map_err(|e| e.under("transfer"))?);
        }
        if let Some(Obj(p)) = self.projector {
            s.direction = p.direction.map(|d| d.0);
            s.symmetric = p.symmetric;
            s.scale = p.scale.map(|x| x.0);
            s.anchor = p.anchor.map(|a| DVec3::from(a.values()));
        }
        s.visible = self.visible;
        s.shading = self.shading.map(|m| m.0);
        if let Some(t) = self.texture {
            s.texture = Some(t.load(base).map_err(|e| e.under("texture"))?);
        }
        Ok(s)
    }
}

/// A projected texture as written: `"none"` or a table.
#[derive(Debug)]
pub enum TextureEntry {
    None,
    Table(TextureTable),
}

#[skip_serializing_none]
#[derive(Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct TextureTable {
    pub image: String,
    pub repeat: Option<Array<Checked<Repeat>, 2>>,
    pub mix: Option<Checked<Unit>>,
}

const TEXTURES: &str = "\"none\" or {\"image\": \"file.png\", \"repeat\": [u, v], \"mix\": m}";

impl<'de> Deserialize<'de> for TextureEntry {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct Visitor;
        impl<'de> de::Visitor<'de> for Visitor {
            type Value = TextureEntry;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str(TEXTURES)
            }
            fn visit_str<E: de::Error>(self, s: &str) -> Result<TextureEntry, E> {
                match s {
                    "none" => Ok(TextureEntry::None),
                    _ => Err(E::custom(format!("unknown texture {s:?}: expected {TEXTURES}"))),
                }
            }
            fn visit_map<A: de::MapAccess<'de>>(self, map: A) -> Result<TextureEntry, A::Error> {
                TextureTable::deserialize(de::value::MapAccessDeserializer::new(map)).map(TextureEntry::Table)
            }
        }
        d.deserialize_any(Visitor)
    }
}

impl Serialize for TextureEntry {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self {
            TextureEntry::None => s.serialize_str("none"),
            TextureEntry::Table(t) => t.serialize(s),
        }
    }
}

impl TextureEntry {
    /// The setting; `base` resolves the image path, confined to it.
    fn load(self, base: &Path) -> Result<Option<Arc<ProjectedTexture>>, FormatError> {
        let t = match self {
            TextureEntry::None => return Ok(None),
            TextureEntry::Table(t) => t,
        };
        let repeat = t.repeat.map_or([1.0, 1.0], Array::values);
        let mix = t.mix.map_or(1.0, |m| m.0);
        let texture =
            ProjectedTexture::load_confined(base, &t.image, repeat, mix).map_err(|m| FormatError::new("image", m))?;
        Ok(Some(Arc::new(texture)))
    }
}

impl From<&Option<Arc<ProjectedTexture>>> for TextureEntry {
    fn from(t: &Option<Arc<ProjectedTexture>>) -> Self {
        match t {
            None => TextureEntry::None,
            Some(t) => TextureEntry::Table(TextureTable {
                image: t.path.display().to_string(),
                repeat: Some(Array::of(t.repeat, Checked::of)),
                mix: Some(Checked::of(t.mix)),
            }),
        }
    }
}

#[skip_serializing_none]
#[derive(Debug, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct EnhanceEntry {
    pub edges: Option<Obj<EdgesEntry>>,
    pub unsharp: Option<Obj<UnsharpEntry>>,
}

#[skip_serializing_none]
#[derive(Debug, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct EdgesEntry {
    pub enabled: Option<bool>,
    pub object_id: Option<bool>,
    pub normal_threshold: Option<Checked<NormalThreshold>>,
    pub depth_threshold: Option<Checked<DepthThreshold>>,
    pub strength: Option<Checked<Strength>>,
}

#[skip_serializing_none]
#[derive(Debug, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct UnsharpEntry {
    pub enabled: Option<bool>,
    pub sigma: Option<Checked<Sigma>>,
    pub lambda: Option<Checked<Lambda>>,
}

/// Texels per transfer layer, in [`Look::TRANSFER_TEXELS`].
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Texels(pub u32);

impl<'de> Deserialize<'de> for Texels {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let Count(n) = Count::deserialize(d)?;
        let r = Look::TRANSFER_TEXELS;
        match u32::try_from(n) {
            Ok(n) if r.contains(&n) => Ok(Self(n)),
            _ => Err(de::Error::custom(format!(
                "{n} texels is out of range: expected {}..={}",
                r.start(),
                r.end()
            ))),
        }
    }
}

/// A whole style file.
#[skip_serializing_none]
#[derive(Debug, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct StyleFile {
    pub defaults: Option<Obj<DefaultsEntry>>,
    #[serde(default)]
    pub objects: Vec<Obj<ObjectEntry>>,
    pub enhance: Option<Obj<EnhanceEntry>>,
    pub display: Option<Obj<super::display::DisplayEntry>>,
    pub transfer_texels: Option<Texels>,
    pub view: Option<Obj<super::view::ViewEntry>>,
}

impl StyleFile {
    /// The style the file describes, over the built-in one; `base`
    /// resolves relative image paths.
    pub fn into_style(self, file: &str, base: &Path) -> Result<Style, StyleError> {
        let err = |e: FormatError| StyleError::at(file, e);
        let mut style = Style {
            file: file.to_owned(),
            ..Style::default()
        };
        if let Some(Obj(d)) = self.defaults {
            let (contrast, patch) = d.split();
            let patch = patch.into_object_style(base).map_err(|e| err(e.under("defaults")))?;
            style.defaults.overlay(&patch);
            style.contrast = contrast.unwrap_or(style.contrast);
        }
        for (k, Obj(o)) in self.objects.into_iter().enumerate() {
            let at = format!("objects[{k}]");
            let (selector, patch) = match o.split() {
                (Some(n), None, p) => ((Selector::Name(n), format!("{at}.name")), p),
                (None, Some(Count(i)), p) => {
                    let i = usize::try_from(i).unwrap_or(usize::MAX);
                    ((Selector::Index(i), format!("{at}.index")), p)
                }
                _ => return Err(err(FormatError::new(at, "needs exactly one of \"name\" or \"index\""))),
            };
            let patch = patch.into_object_style(base).map_err(|e| err(e.under(&at)))?;
            style.overrides.push((selector.0, patch, selector.1));
        }
        let look = &mut style.look;
        let take = |slot: &mut f64, v: Option<f64>| {
            if let Some(v) = v {
                *slot = v;
            }
        };
        if let Some(e) = self.enhance.as_ref().and_then(|e| e.0.edges.as_ref()).map(|e| &e.0) {
            let s = &mut look.edges;
            s.enabled = e.enabled.unwrap_or(s.enabled);
            s.object_id = e.object_id.unwrap_or(s.object_id);
            take(&mut s.normal_threshold, e.normal_threshold.map(|x| x.0));
            take(&mut s.depth_threshold, e.depth_threshold.map(|x| x.0));
            take(&mut s.strength, e.strength.map(|x| x.0));
        }
        if let Some(u) = self.enhance.as_ref().and_then(|e| e.0.unsharp.as_ref()).map(|u| &u.0) {
            let s = &mut look.unsharp;
            s.enabled = u.enabled.unwrap_or(s.enabled);
            take(&mut s.sigma, u.sigma.map(|x| x.0));
            take(&mut s.lambda, u.lambda.map(|x| x.0));
        }
        if let Some(Obj(d)) = self.display {
            d.apply(&mut look.display);
        }
        if let Some(Texels(n)) = self.transfer_texels {
            look.transfer_texels = n;
        }
        if let Some(Obj(v)) = self.view {
            style.view = Some(v.into_spec().map_err(|e| err(e.under("view")))?);
        }
        Ok(style)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::style::values::parse;
    use serde::de::DeserializeOwned;
    use serde_json::json;
    use serde_json::Value;

    fn error<T: DeserializeOwned + fmt::Debug>(v: Value) -> FormatError {
        parse::<T>(&v).unwrap_err()
    }

    #[test]
    fn leaves_name_the_value_and_what_was_expected() {
        let e = error::<Patch>(json!({"gradient": {"levels": [0.2, "x"]}}));
        assert_eq!(e.path, "gradient.levels[1]");
        assert_eq!(e.message, "expected a finite number, got \"x\"");
        let e = error::<Patch>(json!({"gradient": {"levels": [0.2]}}));
        assert_eq!(
            (e.path.as_str(), e.message.as_str()),
            ("gradient.levels", "expected 2 numbers, got 1")
        );
        let e = error::<Patch>(json!({"gradient": {"formula": "listing"}}));
        assert_eq!(e.path, "gradient.formula");
        assert_eq!(
            e.message,
            "unknown formula \"listing\": expected canonical or paper-listing"
        );
        let e = error::<Patch>(json!({"shading": 3}));
        assert_eq!(e.path, "shading");
        assert!(e.message.contains("expected a string"), "{}", e.message);
        let e = error::<Patch>(json!({"projector": {"anchor": [0, 1, 1e308], "scale": -1}}));
        assert_eq!(e.path, "projector.scale");
        assert!(e.message.starts_with("scale -1 is out of range"), "{}", e.message);
        let e = error::<Patch>(json!({"visible": "yes"}));
        assert_eq!(e.path, "visible");
        let e = error::<Patch>(json!({"transfer": {"gray": 0.5, "image": "a.png"}}));
        assert_eq!(e.path, "transfer");
        assert!(e.message.contains("exactly one of"), "{}", e.message);
        let e = error::<Patch>(json!({"transfer": {"curve": [[0, 0], [1, 1, 1]]}}));
        assert_eq!(
            (e.path.as_str(), e.message.as_str()),
            ("transfer.curve[1]", "expected 2 numbers, got 3")
        );
        let e = error::<Patch>(json!({"transfer": {"curve": [[0, 0]], "colour": 1}}));
        assert_eq!(e.path, "transfer.colour");
        let e = error::<Patch>(json!({"transfer": "linear"}));
        assert!(e.message.contains("{\"gray\": g}"), "{}", e.message);
        let e = error::<StyleFile>(json!({"transfer_texels": 1}));
        assert_eq!(e.message, "1 texels is out of range: expected 2..=4096");
        let e = error::<StyleFile>(json!({"transfer_texels": 2.5}));
        assert_eq!(e.message, "expected a non-negative whole number, got 2.5");
        // Serde would take arrays for structs; a style has none.
        let e = error::<Obj<StyleFile>>(json!([{"gradient": {"q": 3}}]));
        assert_eq!(
            (e.path.as_str(), e.message.as_str()),
            ("", "invalid type: sequence, expected an object")
        );
        let e = error::<Patch>(json!({"gradient": [3, 0.5]}));
        assert_eq!(
            (e.path.as_str(), e.message.as_str()),
            ("gradient", "invalid type: sequence, expected an object")
        );
        // serde_json turns a non-finite f64 into null.
        assert!(parse::<Finite>(&Value::from(f64::INFINITY)).is_err());
    }
}
