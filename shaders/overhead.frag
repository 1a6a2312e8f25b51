#version 450
#include "overhead_object.glsl"
#include "gradient.glsl"

layout(location = 0) in vec3 v_coord;
#ifdef OBJECT_INDEXED
layout(location = 1) flat in uint v_object;
#endif

layout(location = 0) out vec4 out_color;

void main() {
#ifdef OBJECT_INDEXED
    uint k = v_object;
#endif
    vec4 g = OBJECT(k).gradient;
    vec4 levels = OBJECT(k).levels;
    uint id = OBJECT(k).info.x;
    float w = omega(v_coord.x, g.x, g.y, g.z);
    // The object id goes into the other channels, so that a comparison of
    // images also sees which object's record each pixel used.
    out_color = vec4(mix(levels.x, levels.y, w), float(id & 255u) / 255.0, float((id >> 8u) & 255u) / 255.0,
                     float((id >> 16u) & 255u) / 255.0);
}
