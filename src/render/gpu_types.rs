//! CPU mirrors of the shaders' uniform and push-constant blocks. Each is
//! `#[repr(C)]` + `Pod` with a compile-time size check; field order and
//! padding follow the std140/std430 rules the GLSL declares.

use std::mem::{offset_of, size_of};

use bytemuck::{Pod, Zeroable};

use crate::math::gradient::Formula;

/// Vulkan's guaranteed minimum for push constants (and lavapipe's limit).
pub const MAX_PUSH_CONSTANT_BYTES: usize = 128;

/// `Camera` in shaders/frame_interface.glsl (std140).
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct CameraUniform {
    pub view_proj: [[f32; 4]; 4],
    pub eye: [f32; 4],
    pub params: [f32; 4],
    /// Unit direction towards the Gooch key light.
    pub light: [f32; 4],
}

/// One object's record: `ObjectPush` in shaders/frame_interface.glsl, whose
/// members shaders/object_record.glsl lists (std430; the offsets are checked
/// below). Every field means one thing in every mode; those a mode does not
/// use are 0.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct ObjectPush {
    /// M_id, column-major: (V − origin, 1) → (p, t, r, 1).
    pub projector: [[f32; 4]; 4],
    /// ω: bands (0 = no quantisation), flat share of a band, exponent.
    pub q: f32,
    pub f: f32,
    pub p: f32,
    /// The constant intensity of [`TRANSFER_GRAY`].
    pub gray: f32,
    /// Output range: levels(ω) = mix(level_lo, level_hi, ω).
    pub level_lo: f32,
    pub level_hi: f32,
    /// [`OMEGA_CANONICAL`] or [`OMEGA_PAPER_LISTING`].
    pub formula: u32,
    /// Written to the id target (0 is the background).
    pub id: u32,
    /// `TRANSFER_*` or [`BAKED_OMEGA`]: where the intensity before ω (or,
    /// baked, after it) comes from.
    pub transfer: u32,
    /// Transfer-array layer ([`TRANSFER_TEXTURE`], [`BAKED_OMEGA`]).
    pub layer: u32,
    /// First control point and count in the curve buffer
    /// ([`TRANSFER_ANALYTIC`]).
    pub curve_first: u32,
    pub curve_count: u32,
}

/// `transfer` and `formula` of [`ObjectPush`] (and `formula` of
/// [`EvalPush`]): defined once, with the shaders' copies generated from
/// them.
pub use super::interface::gbuffer::{
    BAKED_OMEGA, BAKED_RAMP, OMEGA_CANONICAL, OMEGA_PAPER_LISTING, TRANSFER_ANALYTIC, TRANSFER_GRAY, TRANSFER_NONE,
    TRANSFER_RAMP, TRANSFER_TEXTURE,
};

/// The GPU's code for `formula`.
pub fn omega_formula(formula: Formula) -> u32 {
    match formula {
        Formula::Canonical => OMEGA_CANONICAL,
        Formula::PaperListing => OMEGA_PAPER_LISTING,
    }
}

/// `TextureRecord` in shaders/gbuffer.frag (std430): one object's
/// projected texture, in a storage buffer indexed by object id (bound only
/// in the TEXTURE variant, so that `ObjectPush` does not grow).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct TextureRecord {
    /// Repeats of the image along p and along t.
    pub repeat: [f32; 2],
    /// The style's `mix`: 0 leaves the shaded value, 1 multiplies fully.
    pub amount: f32,
    pub layer: u32,
    /// (cos, sin) of the texture's t axis in the projector frame (b, h).
    pub rotation: [f32; 2],
    pub unused: [f32; 2],
}

/// `BlurPush` in shaders/enhance_blur.comp (std430).
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct BlurPush {
    pub size: [i32; 2],
    pub axis: [i32; 2],
    pub sigma: f32,
    pub radius: i32,
    pub depth: DepthFrame,
}

/// Depth in the view and scene terms the shaders need: a member of the
/// enhancement's push blocks.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct DepthFrame {
    /// w = depth · w_scale + w_bias, 1 / distance in perspective (see
    /// shaders/depth.glsl).
    pub w_scale: f32,
    pub w_bias: f32,
    /// Distance at which background pixels are placed for the blur.
    pub far: f32,
    pub inv_scale: f32,
    /// An orthographic view's D (`Camera::orthographic_distance`); 0 in
    /// perspective.
    pub ortho_distance: f32,
}

/// The edge test's and the unsharp mask's settings, as both forms of the
/// enhancement (`EnhancePush`, `FusedPush`) declare them in this order.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct EnhanceParams {
    pub normal_threshold: f32,
    pub depth_threshold: f32,
    pub strength: f32,
    pub lambda: f32,
    pub depth: DepthFrame,
    pub id_edges: u32,
}

/// `EnhancePush` in shaders/enhance.comp (std430).
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct EnhancePush {
    pub size: [i32; 2],
    pub params: EnhanceParams,
}

/// `EvalPush` in shaders/omega_eval.comp (std430).
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct EvalPush {
    pub count: u32,
    /// [`OMEGA_CANONICAL`] or [`OMEGA_PAPER_LISTING`].
    pub formula: u32,
}

/// `DisplayPush` in shaders/display.comp (std430).
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct DisplayPush {
    pub background: [f32; 4],
    /// Highlight colour; w: how much of it a selected pixel takes.
    pub highlight: [f32; 4],
    /// Width and height of the output.
    pub size: [u32; 2],
    /// The reference object's id (lighter highlight); 0 for none.
    pub reference: u32,
    /// Words of the selection bit buffer; 0 without a selection.
    pub selection_words: u32,
}

/// `FusedPush` in shaders/enhance_fused.comp (std430): the display
/// composite's block, then the enhancement's.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct FusedPush {
    pub display: DisplayPush,
    pub params: EnhanceParams,
    pub sigma: f32,
    /// ceil(3σ), at most [`FUSED_MAX_RADIUS`].
    pub radius: i32,
}

/// `MAX_RADIUS` in shaders/enhance_fused.comp: the blur apron its shared
/// tile holds.
pub const FUSED_MAX_RADIUS: i32 = 16;

const _: () = {
    assert!(size_of::<CameraUniform>() == 112);
    assert!(size_of::<ObjectPush>() == 112);
    assert!(size_of::<ObjectPush>() <= MAX_PUSH_CONSTANT_BYTES);
    // std430 (and std140: no member here is an array or a vec3) packs the
    // scalars after the matrix one after another.
    assert!(offset_of!(ObjectPush, q) == 64);
    assert!(offset_of!(ObjectPush, gray) == 76);
    assert!(offset_of!(ObjectPush, level_lo) == 80);
    assert!(offset_of!(ObjectPush, formula) == 88);
    assert!(offset_of!(ObjectPush, id) == 92);
    assert!(offset_of!(ObjectPush, transfer) == 96);
    assert!(offset_of!(ObjectPush, layer) == 100);
    assert!(offset_of!(ObjectPush, curve_first) == 104);
    assert!(offset_of!(ObjectPush, curve_count) == 108);
    assert!(size_of::<TextureRecord>() == 32);
    assert!(offset_of!(TextureRecord, amount) == 8);
    assert!(offset_of!(TextureRecord, layer) == 12);
    assert!(offset_of!(TextureRecord, rotation) == 16);
    assert!(size_of::<BlurPush>() == 44);
    assert!(size_of::<EnhancePush>() == 48);
    assert!(size_of::<DisplayPush>() == 48);
    assert!(offset_of!(DisplayPush, size) == 32);
    assert!(offset_of!(DisplayPush, reference) == 40);
    assert!(offset_of!(DisplayPush, selection_words) == 44);
    assert!(size_of::<FusedPush>() == 96);
    assert!(size_of::<FusedPush>() <= MAX_PUSH_CONSTANT_BYTES);
    assert!(offset_of!(FusedPush, params) == 48);
    assert!(size_of::<EnhanceParams>() == 40);
    assert!(offset_of!(FusedPush, radius) == 92);
};
