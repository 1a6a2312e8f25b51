//! What a frame looks like, free of any file format: the layered settings of
//! each object, the feature sets F_id = (P_id, G_id) they resolve to, and
//! the settings of the enhancement and display passes. Style files
//! (`crate::style`) and interactive edits (`crate::interact`) produce these;
//! the renderer reads only these.

use std::ops::RangeInclusive;
use std::sync::Arc;

use glam::DVec3;

use crate::math::gradient::{Formula, GradientParams};
use crate::math::projector::Projector;
use crate::projected_texture::{ObjectTexture, ProjectedTexture};
use crate::shading::ShadingModel;
use crate::transfer::{TransferFn, DEFAULT_TEXELS};

/// Where an object's default gradient direction comes from.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum DirectionSource {
    /// The longest axis of the oriented bounding box (the paper's default).
    Oobb,
    /// The longest axis of the axis-aligned bounding box.
    Aabb,
    /// The line through the object's two most distant vertices.
    Diameter,
    /// An explicit world-space direction.
    Fixed(DVec3),
}

/// Settings of one object, all optional so that overrides can layer.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ObjectStyle {
    pub q: Option<f64>,
    pub f: Option<f64>,
    pub p: Option<f64>,
    pub levels: Option<[f64; 2]>,
    pub formula: Option<Formula>,
    pub transfer: Option<TransferFn>,
    pub direction: Option<DirectionSource>,
    pub symmetric: Option<bool>,
    pub scale: Option<f64>,
    pub anchor: Option<DVec3>,
    /// Hidden objects are not drawn (to look inside an assembly).
    pub visible: Option<bool>,
    pub shading: Option<ShadingModel>,
    /// A projected 2D texture; `Some(None)` removes one set below. Shared,
    /// so that a patch stays small.
    pub texture: Option<Option<Arc<ProjectedTexture>>>,
    /// Metric bands: each band this long in scene units along the
    /// projector, instead of `q` bands (the later layer of the two wins).
    pub band_length: Option<f64>,
    /// Lines at the band boundaries.
    pub contours: Option<Contours>,
}

impl ObjectStyle {
    /// Takes every field that `o` sets.
    pub fn overlay(&mut self, o: &ObjectStyle) {
        macro_rules! take {
            ($($f:ident),*) => { $( if o.$f.is_some() { self.$f = o.$f.clone(); } )* };
        }
        take!(
            q,
            f,
            p,
            levels,
            formula,
            transfer,
            direction,
            symmetric,
            scale,
            anchor,
            visible,
            shading,
            texture,
            band_length,
            contours
        );
        // `q` and `band_length` both say how many bands there are: the
        // layer that sets one of them replaces the other.
        if o.band_length.is_some() && o.q.is_none() {
            self.q = None;
        } else if o.q.is_some() && o.band_length.is_none() {
            self.band_length = None;
        }
    }
}

/// Contour lines at band boundaries, of a constant width on screen.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Contours {
    /// Line width in pixels.
    pub width_px: f64,
    /// How dark a line is: 1 = black.
    pub strength: f64,
}

impl Contours {
    /// Below a quarter pixel a line is a faint gray, not a line; above 16
    /// pixels it hides the bands it counts.
    pub const WIDTH_PX: RangeInclusive<f64> = 0.25..=16.0;
    pub const STRENGTH: RangeInclusive<f64> = UNIT;
}

/// One resolved feature set F_id = (P_id, G_id).
#[derive(Clone, Debug, PartialEq)]
pub struct FeatureSet {
    pub projector: Projector,
    pub gradient: GradientParams,
    /// Output levels: ω is mapped affinely onto [lo, hi].
    pub levels: [f64; 2],
    /// Index into [`Resolved::transfers`].
    pub transfer: usize,
    pub visible: bool,
    pub shading: ShadingModel,
    pub texture: Option<ObjectTexture>,
    /// Metric bands: the band length in scene units (then `gradient.q` is
    /// 0 and [`FeatureSet::bands`] counts the bands).
    pub band_length: Option<f64>,
    pub contours: Option<Contours>,
}

impl FeatureSet {
    /// The band count ω uses: `q`, or for metric bands the length the
    /// projector maps to [0, 1] (s·L) over the band length, a real number.
    /// It follows the projector's scale, so an edit of the scale keeps the
    /// bands metric.
    pub fn bands(&self) -> f64 {
        match self.band_length {
            Some(b) => self.projector.scale * self.projector.extent / b,
            None => self.gradient.q as f64,
        }
    }

    /// The f64 reference intensity of a world-space point on this object.
    pub fn intensity(&self, transfers: &[TransferFn], v: DVec3) -> f64 {
        self.intensity_of_coordinate(transfers, self.projector.project(v).x)
    }

    /// The f64 reference intensity at projected coordinate `p`:
    /// levels(ω(γ(p))).
    pub fn intensity_of_coordinate(&self, transfers: &[TransferFn], p: f64) -> f64 {
        let i = transfers[self.transfer].eval(p);
        let g = &self.gradient;
        let w = match self.band_length {
            Some(_) => crate::math::gradient::omega_real_f64(i, self.bands(), g.f, g.p),
            None => crate::math::gradient::omega_f64(i, g),
        };
        self.levels[0] + (self.levels[1] - self.levels[0]) * w
    }

    /// The f64 reference colour (sRGB-encoded) at projected coordinate
    /// `p`: the colour ramp of the intensity, or the intensity as gray.
    pub fn color_of_coordinate(&self, transfers: &[TransferFn], p: f64) -> [f64; 3] {
        let i = self.intensity_of_coordinate(transfers, p);
        match transfers[self.transfer].ramp() {
            Some(r) => r.eval(i),
            None => [i; 3],
        }
    }
}

/// Feature sets of every object plus the distinct transfer functions.
#[derive(Clone, Debug, PartialEq)]
pub struct Resolved {
    pub features: Vec<FeatureSet>,
    pub transfers: Vec<TransferFn>,
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EdgeSettings {
    pub enabled: bool,
    /// Edges where the object id changes (silhouettes between parts).
    pub object_id: bool,
    /// 1 − cos of the angle between neighbouring normals that makes an edge.
    pub normal_threshold: f64,
    /// Relative second difference of depth that makes an edge (creases and
    /// depth jumps; zero on any plane because reverse-Z depth is affine in
    /// screen space on a plane).
    pub depth_threshold: f64,
    /// How dark an edge is: 1 = black.
    pub strength: f64,
}

impl EdgeSettings {
    /// 1 − cos spans [0, 2].
    pub const NORMAL_THRESHOLD: RangeInclusive<f64> = 0.0..=2.0;
    pub const DEPTH_THRESHOLD: RangeInclusive<f64> = 0.0..=f64::MAX;
    pub const STRENGTH: RangeInclusive<f64> = UNIT;
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct UnsharpSettings {
    pub enabled: bool,
    /// Gaussian standard deviation in pixels.
    pub sigma: f64,
    /// Darkening gain λ on ΔD = G_σ * D − D (D in units of the scene radius).
    pub lambda: f64,
}

impl UnsharpSettings {
    /// The blur visits ceil(3σ) pixels each way, so σ bounds its cost.
    pub const SIGMA: RangeInclusive<f64> = 0.5..=16.0;
    pub const LAMBDA: RangeInclusive<f64> = 0.0..=1e6;
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DisplaySettings {
    /// Background, sRGB-encoded, each in [0, 1].
    pub background: [f64; 3],
    /// Tint of selected objects; the reference object gets a lighter one.
    pub highlight: [f64; 3],
    /// The background is left out of the figure: alpha 0 there, coverage
    /// at silhouettes (`background` still guides the initial levels).
    pub transparent: bool,
    /// Samples per pixel (1: no anti-aliasing); `None`: the command's
    /// default (`render`: [`crate::render::settings::DEFAULT_SAMPLES`]).
    pub samples: Option<u32>,
}

/// Everything the renderer takes besides the feature sets: the enhancement
/// and display settings and the texels per transfer-array layer.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Look {
    pub edges: EdgeSettings,
    pub unsharp: UnsharpSettings,
    pub display: DisplaySettings,
    pub transfer_texels: u32,
}

impl Look {
    /// Texels a transfer layer may have; two are the least that hold both
    /// ends of γ.
    pub const TRANSFER_TEXELS: RangeInclusive<u32> = 2..=4096;
}

impl Default for Look {
    fn default() -> Self {
        Self {
            edges: EdgeSettings {
                enabled: true,
                object_id: true,
                normal_threshold: 0.35,
                depth_threshold: 0.02,
                strength: 0.85,
            },
            unsharp: UnsharpSettings {
                enabled: true,
                sigma: 3.0,
                lambda: 4.0,
            },
            display: DisplaySettings {
                background: [1.0, 1.0, 1.0],
                highlight: [1.0, 0.55, 0.1],
                transparent: false,
                samples: None,
            },
            transfer_texels: DEFAULT_TEXELS,
        }
    }
}

/// Colours, levels and gray values.
pub const UNIT: RangeInclusive<f64> = 0.0..=1.0;

/// The one check of every bounded setting, worded alike wherever it is read.
pub fn check_range(x: f64, range: &RangeInclusive<f64>) -> Result<f64, String> {
    if range.contains(&x) {
        Ok(x)
    } else {
        Err(format!(
            "{x} is out of range: expected {} <= value <= {}",
            range.start(),
            range.end()
        ))
    }
}
