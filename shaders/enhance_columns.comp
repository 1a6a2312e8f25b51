#version 450
// The rest of the enhancement after enhance_rows.comp, and the display
// composite, in one dispatch: RUN pixels of two neighbouring columns per
// invocation. The vertical blur slides a window down each column
// (blur_window.glsl), and the edge test slides a three-row window of the
// packed edge target down the pair, so that each texel is fetched about
// once: the pair shares its inner neighbours, and a row's texels serve as
// the row below's upper and the row above's lower neighbours. Every value is
// computed as in the separate path (enhance_blur.comp, enhance.comp and
// display.comp), in the same order, so the image is the same.
#define RUN 64
// The packed target holds the intensity only where it exists (with edges).
#if defined(PACKED_INTENSITY) && defined(EDGES)
#define INTENSITY_PACKED
#endif
layout(local_size_x = 8, local_size_y = 8, local_size_z = 1) in;
#include "depth.glsl"
#include "display_interface.glsl"

// The intensity and id targets exist only where the packed target does not
// hold them (src/render/targets.rs).
#ifndef INTENSITY_PACKED
layout(set = 0, binding = BINDING_INTENSITY) uniform texture2D intensity_texture;
#endif
#ifndef EDGES
layout(set = 0, binding = BINDING_ID) uniform utexture2D id_texture;
#endif
layout(set = 0, binding = BINDING_OUTPUT, rgba8) uniform image2D output_image;
// Stored only with SPEC_FACTOR; a placeholder is bound otherwise.
layout(set = 0, binding = BINDING_FACTOR, r32f) uniform image2D factor_image;
#ifdef EDGES
// The packed target: id, normal and intensity as halves, depth bits.
layout(set = 0, binding = BINDING_NORMAL) uniform utexture2D packed_texture;
#endif
layout(set = 0, binding = BINDING_DEPTH) uniform texture2D depth_texture;
#ifdef UNSHARP
// The horizontal blur, row-major (enhance_rows.comp).
layout(set = 0, binding = BINDING_ROWS, std430) readonly buffer Rows {
    float rows[];
};
#endif

layout(std430, push_constant) uniform FusedPush {
    vec4 background;
    vec4 highlight;         // rgb, w: mix amount
    ivec2 size;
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
#ifdef EDGES
#include "edge_test.glsl"
#endif
ivec2 clamped(ivec2 q) {
    return clamp(q, ivec2(0), pc.size - 1);
}

float w_at(ivec2 q) {
    return inverse_distance(texelFetch(depth_texture, q, 0).r, pc.w_scale, pc.w_bias);
}

#ifdef EDGES
// What the edge test reads of one pixel.
struct Texel {
    uint id;
    vec3 n;
    float w;
    float intensity;
};

Texel texel_at(ivec2 q) {
    uvec4 p = texelFetch(packed_texture, q, 0);
    vec2 nxy = unpackHalf2x16(p.y);
    vec2 nz = unpackHalf2x16(p.z);
    return Texel(p.x, vec3(nxy, nz.x), inverse_distance(uintBitsToFloat(p.w), pc.w_scale, pc.w_bias), nz.y);
}
#endif

int x;
int y0;

#ifdef UNSHARP
// The horizontal blur k pixels below the run's start, in column x.
float load_at(int k) {
    return rows[clamp(y0 + k, 0, pc.size.y - 1) * pc.size.x + x];
}
#include "blur_window.glsl"
#endif

// The centre pixel's values the composite needs.
struct Centre {
    uint id;
    float w;
    float intensity;
};

#ifdef EDGES
Centre centre_of(Texel t) {
    return Centre(t.id, t.w, t.intensity);
}

// The edge factor of the pixel `c` with its four neighbours.
float edge_factor(Texel c, Texel right, Texel left, Texel down, Texel up) {
    uint ids[4] = uint[4](right.id, left.id, down.id, up.id);
    vec3 normals[4] = vec3[4](right.n, left.n, down.n, up.n);
    float ws[4] = float[4](right.w, left.w, down.w, up.w);
    return 1.0 - pc.strength * edge_test(c.id, c.n, c.w, ids, normals, ws);
}
#else
Centre centre_at(ivec2 at) {
    return Centre(texelFetch(id_texture, at, 0).r, w_at(at), 0.0);
}
#endif

void composite(ivec2 at, Centre c, float factor) {
    if (spec(SPEC_FACTOR)) {
        imageStore(factor_image, at, vec4(factor, 0.0, 0.0, 0.0));
    }
#if defined(INTENSITY_PACKED)
    vec3 intensity = vec3(c.intensity);
#else
    vec4 texel = texelFetch(intensity_texture, at, 0);
    vec3 intensity = spec(SPEC_COLOR) ? texel.rgb : vec3(texel.r);
#endif
    imageStore(output_image, at, straight(premultiplied(c.id, intensity, factor)));
}

void main() {
    int x0 = int(gl_GlobalInvocationID.x) * 2;
    y0 = int(gl_GlobalInvocationID.y) * RUN;
    if (x0 >= pc.size.x || y0 >= pc.size.y) {
        return;
    }
    // A last column of its own (odd widths) shifts the pair left by one, so
    // one column is computed twice: the same values, stored twice.
    x0 = max(min(x0, pc.size.x - 2), 0);
    int x1 = min(x0 + 1, pc.size.x - 1);
    int n = min(RUN, pc.size.y - y0);
#ifdef UNSHARP
    float g[MAX_RADIUS + 1];
    float weight = gaussian_weights(pc.sigma, pc.radius, g);
    float win0[WINDOW];
    float win1[WINDOW];
    x = x0;
    window_start(win0, pc.radius);
    x = x1;
    window_start(win1, pc.radius);
#endif
#ifdef EDGES
    // Rows y - 1 and y of the pair; the sides come one row at a time.
    Texel up0 = texel_at(clamped(ivec2(x0, y0 - 1)));
    Texel up1 = texel_at(clamped(ivec2(x1, y0 - 1)));
    Texel c0 = texel_at(ivec2(x0, y0));
    Texel c1 = texel_at(ivec2(x1, y0));
#endif
    for (int i = 0; i < n; i++) {
        int y = y0 + i;
        float f0 = 1.0;
        float f1 = 1.0;
#ifdef EDGES
        Texel down0 = texel_at(clamped(ivec2(x0, y + 1)));
        Texel down1 = texel_at(clamped(ivec2(x1, y + 1)));
        Texel left = texel_at(clamped(ivec2(x0 - 1, y)));
        Texel right = texel_at(clamped(ivec2(x1 + 1, y)));
        f0 *= edge_factor(c0, c1, left, down0, up0);
        f1 *= edge_factor(c1, right, c0, down1, up1);
        Centre k0 = centre_of(c0);
        Centre k1 = centre_of(c1);
#else
        Centre k0 = centre_at(ivec2(x0, y));
        Centre k1 = centre_at(ivec2(x1, y));
#endif
#ifdef UNSHARP
        x = x0;
        window_shift(win0, load_at(i + MAX_RADIUS));
        x = x1;
        window_shift(win1, load_at(i + MAX_RADIUS));
        // Only the negative part darkens: pixels behind nearer geometry.
        float d0 = window_sum(win0, g, weight) - scaled_distance(k0.w, pc.far, pc.inv_scale, pc.ortho_distance);
        f0 *= clamp(1.0 + pc.lambda * min(d0, 0.0), 0.0, 1.0);
        float d1 = window_sum(win1, g, weight) - scaled_distance(k1.w, pc.far, pc.inv_scale, pc.ortho_distance);
        f1 *= clamp(1.0 + pc.lambda * min(d1, 0.0), 0.0, 1.0);
#endif
        composite(ivec2(x0, y), k0, f0);
        composite(ivec2(x1, y), k1, f1);
#ifdef EDGES
        up0 = c0;
        up1 = c1;
        c0 = down0;
        c1 = down1;
#endif
    }
}
