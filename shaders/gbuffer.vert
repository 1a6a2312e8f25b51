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

void main() {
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
