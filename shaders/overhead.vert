#version 450
#include "overhead_object.glsl"

layout(location = 0) in vec3 in_position;

layout(location = 0) out vec3 v_coord;
#ifdef OBJECT_INDEXED
layout(location = 1) flat out uint v_object;
#endif

void main() {
#ifdef OBJECT_INDEXED
    uint k = uint(gl_InstanceIndex);
    v_object = k;
#endif
    vec4 pos = vec4(in_position, 1.0);
    v_coord = (OBJECT(k).projector * pos).xyz;
    // The objects tile [0, 1]^2, which fills the viewport.
    gl_Position = vec4(in_position.xy * 2.0 - 1.0, 0.5, 1.0);
}
