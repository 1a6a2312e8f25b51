//! Renderer settings: what a frame computes and at which precision. Every
//! choice here is fixed when the renderer is built, so unused paths are
//! compiled out of the shaders and their resources are never allocated.

use crate::camera::DepthConvention;

use super::display_pass::Selection;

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

/// What positions are stored relative to on the GPU.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Origin {
    /// The scene centre, computed in f64: full f32 precision everywhere.
    #[default]
    SceneCentre,
    /// World coordinates as they are: what a renderer without rebasing does.
    World,
}

#[derive(Clone, Debug)]
pub struct RenderSettings {
    pub extent: [u32; 2],
    pub selection: Selection,
    /// Wrap each object's draws in a debug label (for captures; it costs
    /// two calls per object, so benchmarks leave it off).
    pub label_objects: bool,
    pub intensity: IntensityFormat,
    pub omega: OmegaEval,
    pub curves: CurveEval,
    /// 1 or 4 samples per pixel in the G-buffer.
    pub samples: u32,
    pub origin: Origin,
    pub depth: DepthConvention,
}

impl RenderSettings {
    pub fn new(extent: [u32; 2]) -> Self {
        Self {
            extent,
            selection: Selection::default(),
            label_objects: false,
            intensity: IntensityFormat::default(),
            omega: OmegaEval::default(),
            curves: CurveEval::default(),
            samples: 1,
            origin: Origin::default(),
            depth: DepthConvention::default(),
        }
    }
}
