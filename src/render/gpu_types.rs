//! CPU mirrors of the shaders' uniform and push-constant blocks. Each is
//! `#[repr(C)]` + `Pod` with a compile-time size check; field order and
//! padding follow the std140/std430 rules the GLSL declares.

use bytemuck::{Pod, Zeroable};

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

/// `ObjectPush` in shaders/frame_interface.glsl (std430): one per object.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct ObjectPush {
    /// M_id, column-major.
    pub projector: [[f32; 4]; 4],
    /// q, f, p, constant gray.
    pub gradient: [f32; 4],
    /// Output range lo, hi; formula (1 = the paper's listing); unused.
    pub levels: [f32; 4],
    /// Object id, transfer mode, layer or first curve point, texels or
    /// curve point count.
    pub info: [u32; 4],
}

pub const TRANSFER_NONE: u32 = 0;
pub const TRANSFER_TEXTURE: u32 = 1;
pub const TRANSFER_GRAY: u32 = 2;
pub const TRANSFER_ANALYTIC: u32 = 3;
/// The layer holds the whole intensity, levels(ω(γ(p))).
pub const BAKED_OMEGA: u32 = 4;

/// `BlurPush` in shaders/enhance_blur.comp (std430).
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct BlurPush {
    pub size: [i32; 2],
    pub axis: [i32; 2],
    pub sigma: f32,
    pub radius: i32,
    pub w_scale: f32,
    pub w_bias: f32,
    pub far: f32,
    pub inv_scale: f32,
}

/// `EnhancePush` in shaders/enhance.comp (std430).
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct EnhancePush {
    pub size: [i32; 2],
    pub normal_threshold: f32,
    pub depth_threshold: f32,
    pub strength: f32,
    pub lambda: f32,
    pub w_scale: f32,
    pub w_bias: f32,
    pub far: f32,
    pub inv_scale: f32,
    pub id_edges: u32,
}

/// `EvalPush` in shaders/omega_eval.comp (std430).
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct EvalPush {
    pub count: u32,
    pub formula: u32,
}

/// `DisplayPush` in shaders/display.comp (std430).
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct DisplayPush {
    pub background: [f32; 4],
    pub highlight: [f32; 4],
    /// Width, height, reference object id, selection words.
    pub info: [u32; 4],
}

const _: () = {
    assert!(std::mem::size_of::<CameraUniform>() == 112);
    assert!(std::mem::size_of::<ObjectPush>() == 112);
    assert!(std::mem::size_of::<ObjectPush>() <= MAX_PUSH_CONSTANT_BYTES);
    assert!(std::mem::size_of::<BlurPush>() == 40);
    assert!(std::mem::size_of::<EnhancePush>() == 44);
    assert!(std::mem::size_of::<DisplayPush>() == 48);
};
