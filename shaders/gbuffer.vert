#version 450
#include "frame_interface.glsl"

layout(location = 0) in vec3 in_position;
// Vertex normals are bound only when normal edges or a normal-based
// shading model use them.
#ifdef VERTEX_NORMALS
layout(location = 1) in vec3 in_normal;
#endif

layout(location = 0) out vec3 v_coord;
layout(location = 1) out vec3 v_normal;
layout(location = 2) out vec3 v_position;

#ifdef INDIRECT
// Every object's record; anonymous, so that length() is available.
layout(set = 0, binding = BINDING_RECORDS, std430) readonly buffer Objects {
    ObjectRecord objects[];
};
#include "object_varyings.glsl"
#endif

void main() {
#ifdef INDIRECT
    // The draw's firstInstance is the object. gl_BaseInstance rather than
    // gl_InstanceIndex (the same value, instanceCount being 1): a draw
    // parameter is uniform over the draw, so lavapipe loads the record once
    // per batch of vertices instead of gathering it per lane. gl_DrawID is
    // read (times 0) only because naga declares the DrawParameters
    // capability for it but not for gl_BaseInstance alone. Clamped: SIMD
    // lanes that are masked off still load.
    uint k = uint(gl_BaseInstance) + 0u * uint(gl_DrawID);
    ObjectRecord obj = objects[min(k, uint(objects.length()) - 1u)];
    v_object_f = vec4(obj.q, obj.f, obj.p, obj.gray);
    v_object_levels = vec2(obj.level_lo, obj.level_hi);
    v_object_u = uvec4(obj.formula, obj.id, obj.transfer, obj.layer);
    v_object_curve = uvec2(obj.curve_first, obj.curve_count);
#endif
    vec4 pos = vec4(in_position, 1.0);
    // (p, t, r) is affine in the position, so interpolating it is exact.
    v_coord = (obj.projector * pos).xyz;
#ifdef VERTEX_NORMALS
    v_normal = in_normal;
#else
    v_normal = vec3(0.0);
#endif
    v_position = in_position;
    gl_Position = cam.view_proj * pos;
}
