#version 450
#include "frame_interface.glsl"
#include "gradient.glsl"

layout(location = 0) in vec3 v_coord;
layout(location = 1) in vec3 v_normal;
layout(location = 2) in vec3 v_position;

// The normal target exists only when normal edges are on.
layout(location = 0) out float out_intensity;
#ifdef NORMALS
layout(location = 1) out vec4 out_normal;
layout(location = 2) out uint out_id;
#else
layout(location = 1) out uint out_id;
#endif

#ifdef TRANSFER
layout(set = 0, binding = 1) uniform texture2DArray transfer_texture;
layout(set = 0, binding = 2) uniform sampler transfer_sampler;
#endif

const uint TRANSFER_NONE = 0u;
const uint TRANSFER_TEXTURE = 1u;
const uint TRANSFER_GRAY = 2u;

void main() {
    float p = v_coord.x;
    float i = p;
    uint mode = obj.info.y;
    if (mode == TRANSFER_GRAY) {
        i = obj.gradient.w;
    }
#ifdef TRANSFER
    else if (mode == TRANSFER_TEXTURE) {
        // Texel k holds γ(k / (n - 1)): address texel centres so that both
        // ends of the curve are hit exactly.
        float n = float(obj.info.w);
        float u = (clamp(p, 0.0, 1.0) * (n - 1.0) + 0.5) / n;
        i = texture(sampler2DArray(transfer_texture, transfer_sampler), vec3(u, 0.5, float(obj.info.z))).r;
    }
#endif
    float w = omega(i, obj.gradient.x, obj.gradient.y, obj.gradient.z);
    out_intensity = mix(obj.levels.x, obj.levels.y, w);

#ifdef NORMALS
    // Technical models come with inconsistent winding: orient the normal
    // towards the eye instead of trusting gl_FrontFacing.
    float len = length(v_normal);
    vec3 n = (len > 0.0) ? v_normal / len : vec3(0.0);
    if (dot(n, cam.eye.xyz - v_position) < 0.0) {
        n = -n;
    }
    out_normal = vec4(n, 0.0);
#endif
    out_id = obj.info.x;
}
