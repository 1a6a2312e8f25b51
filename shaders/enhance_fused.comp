#version 450
// The enhancement and the display composite in one dispatch. Each
// workgroup loads its tile of the G-buffer, with an apron, into shared
// memory once: linear depth for the unsharp mask's blur (apron = blur
// radius) and id, normal and w for the edge test (apron 1). The blur runs
// separably on the tile, and every sum is taken in the order
// shaders/enhance_blur.comp takes it, so the result matches the three
// dispatches of the separate path bit for bit.
#if defined(TILE_32X8)
#define TX 32
#define TY 8
#else
#define TX 16
#define TY 16
#endif
layout(local_size_x = TX, local_size_y = TY, local_size_z = 1) in;
#include "depth.glsl"
#include "display_interface.glsl"

layout(set = 0, binding = BINDING_INTENSITY) uniform texture2D intensity_texture;
layout(set = 0, binding = BINDING_ID) uniform utexture2D id_texture;
layout(set = 0, binding = BINDING_OUTPUT, rgba8) uniform image2D output_image;
#ifdef EDGES
layout(set = 0, binding = BINDING_NORMAL) uniform texture2D normal_texture;
#endif
layout(set = 0, binding = BINDING_DEPTH) uniform texture2D depth_texture;
// Stored only with SPEC_FACTOR; a placeholder is bound otherwise.
layout(set = 0, binding = BINDING_FACTOR, r32f) uniform image2D factor_image;

layout(std430, push_constant) uniform FusedPush {
    vec4 background;
    vec4 highlight;         // rgb, w: mix amount
    uvec2 size;
    uint reference;
    uint selection_words;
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
    float sigma;
    int radius;             // ceil(3 sigma), at most MAX_RADIUS
} pc;

#include "composite.glsl"

ivec2 clamped(ivec2 q) {
    return clamp(q, ivec2(0), ivec2(pc.size) - 1);
}

#define MAX_RADIUS 16
#ifdef UNSHARP
// Linear depth of the tile and its blur apron, rows of (TX + 2R).
shared float z_tile[(TX + 2 * MAX_RADIUS) * (TY + 2 * MAX_RADIUS)];
// The horizontal blur of every apron row, rows of TX.
shared float h_tile[TX * (TY + 2 * MAX_RADIUS)];
// Gaussian weights g_k, k = 0..R, and (in [MAX_RADIUS + 1]) their sum.
shared float g_tile[MAX_RADIUS + 2];
#endif
#ifdef EDGES
#define EW (TX + 2)
shared uint id_tile[EW * (TY + 2)];
shared float w_tile[EW * (TY + 2)];
shared vec4 n_tile[EW * (TY + 2)];

#include "edge_test.glsl"

// The edge test on the tile (coordinates with apron 1).
float edge_at(ivec2 t) {
    const ivec2 offsets[4] = ivec2[4](ivec2(1, 0), ivec2(-1, 0), ivec2(0, 1), ivec2(0, -1));
    uint ids[4];
    vec3 normals[4];
    float ws[4];
    for (int k = 0; k < 4; k++) {
        int q = (t.y + 1 + offsets[k].y) * EW + t.x + 1 + offsets[k].x;
        ids[k] = id_tile[q];
        normals[k] = n_tile[q].xyz;
        ws[k] = w_tile[q];
    }
    int c = (t.y + 1) * EW + t.x + 1;
    return edge_test(id_tile[c], n_tile[c].xyz, w_tile[c], ids, normals, ws);
}
#endif

void main() {
    ivec2 l = ivec2(gl_LocalInvocationID.xy);
    ivec2 origin = ivec2(gl_WorkGroupID.xy) * ivec2(TX, TY);
    ivec2 at = origin + l;
    int R = pc.radius;
    int zw = TX + 2 * R;
    int zh = TY + 2 * R;

#ifdef EDGES
    for (int ty = l.y; ty < TY + 2; ty += TY) {
        for (int tx = l.x; tx < EW; tx += TX) {
            ivec2 q = clamped(origin + ivec2(tx - 1, ty - 1));
            int k = ty * EW + tx;
            id_tile[k] = texelFetch(id_texture, q, 0).r;
            w_tile[k] = inverse_distance(texelFetch(depth_texture, q, 0).r, pc.w_scale, pc.w_bias);
            n_tile[k] = texelFetch(normal_texture, q, 0);
        }
    }
#endif
#ifdef UNSHARP
    for (int ty = l.y; ty < zh; ty += TY) {
        for (int tx = l.x; tx < zw; tx += TX) {
            ivec2 q = clamped(origin + ivec2(tx - R, ty - R));
            float w = inverse_distance(texelFetch(depth_texture, q, 0).r, pc.w_scale, pc.w_bias);
            z_tile[ty * zw + tx] = scaled_distance(w, pc.far, pc.inv_scale, pc.ortho_distance);
        }
    }
    if (l.x == 0 && l.y == 0) {
        // The weights exactly as enhance_blur.comp computes them per pixel.
        float c = -1.0 / (2.0 * pc.sigma * pc.sigma);
        float g = 1.0;
        float step_ratio = exp(c);
        float ratio_ratio = exp(2.0 * c);
        float weight = 1.0;
        g_tile[0] = 1.0;
        for (int k = 1; k <= R; k++) {
            g *= step_ratio;
            step_ratio *= ratio_ratio;
            g_tile[k] = g;
            weight += 2.0 * g;
        }
        g_tile[MAX_RADIUS + 1] = weight;
    }
    barrier();
    float weight = g_tile[MAX_RADIUS + 1];
    for (int ty = l.y; ty < zh; ty += TY) {
        int c = ty * zw + l.x + R;
        float sum = z_tile[c];
        for (int k = 1; k <= R; k++) {
            sum += g_tile[k] * (z_tile[c + k] + z_tile[c - k]);
        }
        h_tile[ty * TX + l.x] = sum / weight;
    }
#endif
    // Every invocation reaches the barrier; those outside the image only
    // helped load the tile.
    barrier();
    if (at.x >= int(pc.size.x) || at.y >= int(pc.size.y)) {
        return;
    }
    float factor = 1.0;
#ifdef EDGES
    uint id = id_tile[(l.y + 1) * EW + l.x + 1];
    factor *= 1.0 - pc.strength * edge_at(l);
#else
    uint id = texelFetch(id_texture, at, 0).r;
#endif
#ifdef UNSHARP
    int c = (l.y + R) * TX + l.x;
    float sum = h_tile[c];
    for (int k = 1; k <= R; k++) {
        sum += g_tile[k] * (h_tile[c + k * TX] + h_tile[c - k * TX]);
    }
    float delta = sum / weight - z_tile[(l.y + R) * zw + l.x + R];
    // Only the negative part darkens: pixels behind nearer geometry.
    factor *= clamp(1.0 + pc.lambda * min(delta, 0.0), 0.0, 1.0);
#endif
    if (spec(SPEC_FACTOR)) {
        imageStore(factor_image, at, vec4(factor, 0.0, 0.0, 0.0));
    }
    vec4 texel = texelFetch(intensity_texture, at, 0);
    vec3 intensity = spec(SPEC_COLOR) ? texel.rgb : vec3(texel.r);
    imageStore(output_image, at, straight(premultiplied(id, intensity, factor)));
}
