//! Renderer settings: what a frame computes and at which precision. Every
//! choice here is fixed when the renderer is built, so unused paths are
//! compiled out of the shaders and their resources are never allocated.

use crate::camera::DepthConvention;

/// Format of the G-buffer's intensity target.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum IntensityFormat {
    /// R16_SFLOAT: 11 significant bits, 0.0005 steps near 1.
    #[default]
    Float16,
    /// R8_UNORM: 1/255 steps, like the output image.
    Unorm8,
}

/// Where ω is evaluated.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum OmegaEval {
    /// In the fragment shader, per pixel.
    #[default]
    Shader,
    /// Baked, with γ and the levels, into one texture-array layer per
    /// distinct gradient, sampled linearly.
    Baked { texels: u32 },
}

/// How curve transfer functions are evaluated (images are always baked).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum CurveEval {
    /// Baked into a texture-array layer (the paper's approach).
    #[default]
    Baked,
    /// The Hermite curve evaluated in the shader from its control points.
    Analytic,
}

/// Workgroup shape of the fused enhancement: the pixels of one shared tile.
/// The two that `bench enhance` measures; each shape is a compiled variant
/// (a workgroup size is constant in the shader).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Tile {
    #[default]
    T16x16,
    T32x8,
}

impl Tile {
    pub fn size(self) -> [u32; 2] {
        match self {
            Tile::T16x16 => [16, 16],
            Tile::T32x8 => [32, 8],
        }
    }

    /// The shader define that selects it (none for the default).
    pub fn define(self) -> Option<&'static str> {
        match self {
            Tile::T16x16 => None,
            Tile::T32x8 => Some("TILE_32X8"),
        }
    }
}

/// How the enhancement pass is computed where the style turns it on. All
/// give the same image (tests/frame/enhance_paths.rs).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum EnhanceMethod {
    /// The edge test, the vertical blur and the display composite in one
    /// dispatch after a horizontal blur, each walking runs of pixels with a
    /// sliding window (src/render/enhance_fused.rs). With MSAA the renderer
    /// uses [`EnhanceMethod::Separate`].
    #[default]
    Runs,
    /// Everything in one dispatch over shared-memory tiles of this shape;
    /// with MSAA or a blur wider than the tile's apron, `Separate`.
    SharedTile(Tile),
    /// Horizontal blur, vertical blur and the edge test with the combine,
    /// then the display pass: four dispatches, each through images. The
    /// reference the other forms are measured against.
    Separate,
}

impl EnhanceMethod {
    /// Its name on the command line.
    pub fn name(self) -> String {
        match self {
            EnhanceMethod::Runs => "runs".into(),
            EnhanceMethod::Separate => "separate".into(),
            EnhanceMethod::SharedTile(t) => {
                let [x, y] = t.size();
                format!("tile-{x}x{y}")
            }
        }
    }

    pub fn parse(s: &str) -> Result<Self, String> {
        let all = [
            EnhanceMethod::Runs,
            EnhanceMethod::Separate,
            EnhanceMethod::SharedTile(Tile::T16x16),
            EnhanceMethod::SharedTile(Tile::T32x8),
        ];
        all.into_iter().find(|m| m.name() == s).ok_or_else(|| {
            let names: Vec<String> = all.iter().map(|m| m.name()).collect();
            format!("unknown enhancement method {s:?}: one of {}", names.join(", "))
        })
    }
}

/// How the G-buffer pass gets each object's record (`ObjectPush`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum ObjectFeed {
    /// Push constants, then the object's draws: the design's way, and the
    /// cheapest for few objects.
    Push,
    /// Every record in one storage buffer, indexed by the instance index
    /// (firstInstance = object), and one `vkCmdDrawIndexedIndirect` per
    /// shading model over all visible objects' draws
    /// (src/render/object_feed.rs). Needs multiDrawIndirect,
    /// drawIndirectFirstInstance and shaderDrawParameters.
    Indirect,
    /// `Indirect` from [`ObjectFeed::AUTO_CROSSOVER`] objects up (and where
    /// the device can), `Push` below.
    #[default]
    Auto,
}

impl ObjectFeed {
    /// The object count from which indirect drawing is faster, measured
    /// with `projtex bench draws` on lavapipe (docs/performance.md). On
    /// other devices measure it again and pass --objects-via.
    pub const AUTO_CROSSOVER: usize = 3000;

    pub fn name(self) -> &'static str {
        match self {
            ObjectFeed::Push => "push",
            ObjectFeed::Indirect => "indirect",
            ObjectFeed::Auto => "auto",
        }
    }

    pub fn parse(s: &str) -> Result<Self, String> {
        [ObjectFeed::Push, ObjectFeed::Indirect, ObjectFeed::Auto]
            .into_iter()
            .find(|f| f.name() == s)
            .ok_or_else(|| format!("unknown object feed {s:?}: one of push, indirect, auto"))
    }

    /// Whether a scene of `objects` objects is drawn indirectly on a
    /// device that can (`can`), or is refused: `Indirect` asked of a device
    /// that cannot.
    /// The error names what the device lacks.
    pub fn indirect(self, objects: usize, can: bool) -> Result<bool, &'static str> {
        match self {
            ObjectFeed::Push => Ok(false),
            ObjectFeed::Indirect if !can => Err(
                "multiDrawIndirect, drawIndirectFirstInstance and shaderDrawParameters, which indirect drawing needs",
            ),
            ObjectFeed::Indirect => Ok(true),
            ObjectFeed::Auto => Ok(can && objects >= Self::AUTO_CROSSOVER),
        }
    }
}

/// The samples per pixel a frame can have: 1 (no anti-aliasing), 4× MSAA
/// (which lavapipe and every Vulkan device support for the G-buffer's
/// formats), 9 (the G-buffer at 3×3 the size, box-filtered) and 36 (both).
/// `bench accuracy` measures each against 16 samples.
pub const SAMPLE_COUNTS: [u32; 4] = [1, 4, 9, 36];

/// How a sample count is made: (supersampling factor per axis, MSAA
/// samples). The factor is odd, so that the middle G-buffer texel of a
/// pixel's block sits at the pixel's centre: the enhancement reads that one
/// and keeps its widths in output pixels.
pub fn sample_layout(samples: u32) -> (u32, u32) {
    match samples {
        9 => (3, 1),
        36 => (3, 4),
        n => (1, n),
    }
}

/// What `projtex render` (and an idle window) uses without `--samples` or a
/// style's `display.samples`: the cheapest count that meets RMS ≤ 1/255 over
/// all pixels and ≤ 12/255 over silhouette pixels against 16 samples
/// (2CylinderEngine at 640×480, `bench accuracy`). 4× MSAA comes to 1.35
/// and 13.0; 3×3 supersampling to 0.87 and 8.2, at about the same frame
/// time on lavapipe.
pub const DEFAULT_SAMPLES: u32 = 9;

/// A sample count that [`SAMPLE_COUNTS`] holds.
pub fn check_samples(n: u64) -> Result<u32, String> {
    SAMPLE_COUNTS
        .iter()
        .copied()
        .find(|&s| s as u64 == n)
        .ok_or_else(|| format!("{n} samples per pixel: expected 1, 4, 9 or 36"))
}

/// What positions are stored relative to on the GPU.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Origin {
    /// The scene centre, computed in f64: full f32 precision everywhere.
    #[default]
    SceneCentre,
    /// World coordinates as they are: what a renderer without rebasing does.
    World,
}

/// Selected objects, as one bit per object id.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Selection {
    pub ids: Vec<u32>,
    /// The reference object (lighter highlight), if any.
    pub reference: Option<u32>,
}

impl Selection {
    pub fn is_empty(&self) -> bool {
        self.ids.is_empty()
    }

    /// Bit (id & 31) of word (id >> 5) is set for every selected id.
    pub fn bits(&self, max_id: u32) -> Vec<u32> {
        let mut words = vec![0u32; (max_id as usize >> 5) + 1];
        for &id in &self.ids {
            if id <= max_id {
                words[id as usize >> 5] |= 1 << (id & 31);
            }
        }
        words
    }
}

#[derive(Clone, Debug)]
pub struct RenderSettings {
    pub extent: [u32; 2],
    pub selection: Selection,
    /// Wrap each object's draws, and each dispatch, in a debug label (for
    /// captures and validation messages; it costs two calls per object, so
    /// renders leave it off unless asked).
    pub label_objects: bool,
    /// Pipeline statistics per pass (`--stats`): a query pool exists only
    /// then, and the device must have been opened with
    /// `Profiling::statistics`.
    pub statistics: bool,
    pub intensity: IntensityFormat,
    pub omega: OmegaEval,
    pub curves: CurveEval,
    /// Samples per pixel, one of [`SAMPLE_COUNTS`] (see [`sample_layout`]).
    pub samples: u32,
    pub origin: Origin,
    pub depth: DepthConvention,
    pub enhance: EnhanceMethod,
    pub objects: ObjectFeed,
    /// Keep the enhancement factor in an image of its own, so that frames
    /// can read it back (tests count darkened pixels with it). The fused
    /// enhancement needs no such image otherwise.
    pub keep_factor: bool,
}

impl RenderSettings {
    pub fn new(extent: [u32; 2]) -> Self {
        Self {
            extent,
            selection: Selection::default(),
            label_objects: false,
            statistics: false,
            intensity: IntensityFormat::default(),
            omega: OmegaEval::default(),
            curves: CurveEval::default(),
            samples: 1,
            origin: Origin::default(),
            depth: DepthConvention::default(),
            enhance: EnhanceMethod::default(),
            objects: ObjectFeed::default(),
            keep_factor: false,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn selection_bits() {
        let s = Selection {
            ids: vec![1, 31, 32, 70],
            reference: None,
        };
        let b = s.bits(70);
        assert_eq!(b.len(), 3);
        assert_eq!(b[0], (1 << 1) | (1 << 31));
        assert_eq!(b[1], 1);
        assert_eq!(b[2], 1 << 6);
    }
}
