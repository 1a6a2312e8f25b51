// Resources shared by the G-buffer stages: the camera uniform buffer and the
// per-object record (src/render/gpu_types.rs mirrors both; the Rust side
// checks sizes at compile time). The record comes in push constants, or,
// with INDIRECT, from a storage buffer indexed by the instance index
// (firstInstance = object), which the vertex shader reads and hands on to
// the fragment shader as flat varyings.
#include "gbuffer_interface.glsl"
layout(set = 0, binding = BINDING_CAMERA, std140) uniform Camera {
    mat4 view_proj;
    vec4 eye;      // w 1: xyz the eye relative to the scene centre; w 0: xyz the
                   // direction towards the viewer (orthographic)
    vec4 params;   // x: near plane distance
    vec4 light;    // xyz: unit direction towards the Gooch key light
} cam;

#ifdef INDIRECT
struct ObjectRecord {
#include "object_record.glsl"
};
#else
layout(std430, push_constant) uniform ObjectPush {
#include "object_record.glsl"
} obj;
#endif
