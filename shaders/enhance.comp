#version 450
// Image-based enhancement (Isenberg et al. 2003; Luft et al. 2006): edges
// from discontinuities of object id, normal and depth, and darkening by the
// unsharp-masked depth. Writes one factor per pixel that the display pass
// multiplies in. With MSAA it looks at sample 0 of each pixel; with
// supersampling (targets `stride` times the output's size, `stride` odd) at
// the middle texel of each pixel's block, which sits at the pixel's centre.
layout(local_size_x = 16, local_size_y = 16, local_size_z = 1) in;
#include "depth.glsl"
#include "enhance_interface.glsl"

#ifdef MSAA
layout(set = 0, binding = BINDING_ID) uniform utexture2DMS id_texture;
layout(set = 0, binding = BINDING_NORMAL) uniform texture2DMS normal_texture;
layout(set = 0, binding = BINDING_DEPTH) uniform texture2DMS depth_texture;
#else
layout(set = 0, binding = BINDING_ID) uniform utexture2D id_texture;
layout(set = 0, binding = BINDING_NORMAL) uniform texture2D normal_texture;
layout(set = 0, binding = BINDING_DEPTH) uniform texture2D depth_texture;
#endif
layout(set = 0, binding = BINDING_FACTOR, r32f) uniform image2D factor_image;
#ifdef UNSHARP
layout(set = 0, binding = BINDING_BLURRED, r32f) uniform image2D blurred_depth;
#endif

layout(std430, push_constant) uniform EnhancePush {
    ivec2 size;
    float normal_threshold;
    float depth_threshold;
    float strength;
    float lambda;
    float w_scale;
    float w_bias;
    float far;
    float inv_scale;
    float ortho_distance; // 0 in perspective (see depth.glsl)
    uint id_edges;
} pc;

// The G-buffer texel that stands for output pixel q (clamped to the image).
ivec2 texel(ivec2 q) {
#ifdef MSAA
    int stride = textureSize(id_texture).x / pc.size.x;
#else
    int stride = textureSize(id_texture, 0).x / pc.size.x;
#endif
    return clamp(q, ivec2(0), pc.size - 1) * stride + stride / 2;
}

float w_at(ivec2 q) {
    return inverse_distance(texelFetch(depth_texture, texel(q), 0).r, pc.w_scale, pc.w_bias);
}

#ifdef EDGES
#include "edge_test.glsl"

float edge_at(ivec2 at, uint id, vec3 n, float w) {
    const ivec2 offsets[4] = ivec2[4](ivec2(1, 0), ivec2(-1, 0), ivec2(0, 1), ivec2(0, -1));
    uint ids[4];
    vec3 normals[4];
    float ws[4];
    for (int k = 0; k < 4; k++) {
        ivec2 q = at + offsets[k];
        ids[k] = texelFetch(id_texture, texel(q), 0).r;
        normals[k] = texelFetch(normal_texture, texel(q), 0).xyz;
        ws[k] = w_at(q);
    }
    return edge_test(id, n, w, ids, normals, ws);
}
#endif

void main() {
    ivec2 at = ivec2(gl_GlobalInvocationID.xy);
    if (at.x >= pc.size.x || at.y >= pc.size.y) {
        return;
    }
    uint id = texelFetch(id_texture, texel(at), 0).r;
    float w = w_at(at);
    float factor = 1.0;
#ifdef EDGES
    vec3 n = texelFetch(normal_texture, texel(at), 0).xyz;
    factor *= 1.0 - pc.strength * edge_at(at, id, n, w);
#endif
#ifdef UNSHARP
    float z = scaled_distance(w, pc.far, pc.inv_scale, pc.ortho_distance);
    float delta = imageLoad(blurred_depth, at).r - z;
    // Only the negative part darkens: pixels behind nearer geometry.
    factor *= clamp(1.0 + pc.lambda * min(delta, 0.0), 0.0, 1.0);
#endif
    imageStore(factor_image, at, vec4(factor, 0.0, 0.0, 0.0));
}
