#version 450
// One direction of the separable Gaussian of the unsharp mask (Luft et al.
// 2006). The first pass reads the depth attachment and converts it to
// linear depth in units of the scene radius; the second blurs that.
layout(local_size_x = 16, local_size_y = 16, local_size_z = 1) in;
#include "depth.glsl"
#include "blur_interface.glsl"

#ifdef FROM_DEPTH
#ifdef MSAA
layout(set = 0, binding = BINDING_SRC_DEPTH) uniform texture2DMS src_depth;
#else
layout(set = 0, binding = BINDING_SRC_DEPTH) uniform texture2D src_depth;
#endif
#else
layout(set = 0, binding = BINDING_SRC, r32f) uniform image2D src;
#endif
layout(set = 0, binding = BINDING_DST, r32f) uniform image2D dst;

layout(std430, push_constant) uniform BlurPush {
    ivec2 size;
    ivec2 axis;      // (1, 0) or (0, 1)
    float sigma;     // pixels
    int radius;      // ceil(3 sigma)
    float w_scale;   // see depth.glsl
    float w_bias;
    float far;       // background distance
    float inv_scale; // 1 / scene radius
    float ortho_distance; // 0 in perspective (see depth.glsl)
} pc;

float load(ivec2 q) {
    q = clamp(q, ivec2(0), pc.size - 1);
#ifdef FROM_DEPTH
    // Sample 0 of a multisampled target, level 0 otherwise; with
    // supersampling the middle texel of the pixel's block.
#ifdef MSAA
    int stride = textureSize(src_depth).x / pc.size.x;
#else
    int stride = textureSize(src_depth, 0).x / pc.size.x;
#endif
    float d = texelFetch(src_depth, q * stride + stride / 2, 0).r;
    return scaled_distance(inverse_distance(d, pc.w_scale, pc.w_bias), pc.far, pc.inv_scale, pc.ortho_distance);
#else
    return imageLoad(src, q).r;
#endif
}

void main() {
    ivec2 at = ivec2(gl_GlobalInvocationID.xy);
    if (at.x >= pc.size.x || at.y >= pc.size.y) {
        return;
    }
    // Symmetric taps with incrementally computed Gaussian weights
    // (g_k = exp(c k^2), g_{k+1} = g_k * exp(c (2k + 1))): two multiplies
    // per tap pair instead of an exp per tap.
    float c = -1.0 / (2.0 * pc.sigma * pc.sigma);
    float g = 1.0;
    float step_ratio = exp(c);
    float ratio_ratio = exp(2.0 * c);
    float sum = load(at);
    float weight = 1.0;
    for (int k = 1; k <= pc.radius; k++) {
        g *= step_ratio;
        step_ratio *= ratio_ratio;
        sum += g * (load(at + k * pc.axis) + load(at - k * pc.axis));
        weight += 2.0 * g;
    }
    imageStore(dst, at, vec4(sum / weight, 0.0, 0.0, 0.0));
}
