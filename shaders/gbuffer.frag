#version 450
#include "frame_interface.glsl"
#include "gradient.glsl"

layout(location = 0) in vec3 v_coord;
layout(location = 1) in vec3 v_normal;
layout(location = 2) in vec3 v_position;

#ifdef INDIRECT
#define VARYING in
#include "object_varyings.glsl"
// The record's scalars under the push block's member names.
struct ObjectScalars {
    float q;
    float f;
    float p;
    float gray;
    float level_lo;
    float level_hi;
    uint formula;
    uint id;
    uint transfer;
    uint layer;
    uint curve_first;
    uint curve_count;
};
#endif

// The pipeline's shading model and the resources some object of the scene
// uses are bits of the specialization word (src/render/interface.rs): the
// driver folds the branches on them, so code a scene does not use costs
// nothing (lavapipe runs both arms of an `if` on a value it cannot fold).
// Resources it does not use are bound to placeholders.

// The normal target exists only when normal edges are on; the intensity
// target holds a colour only when some object is Gooch-shaded. Packed
// (src/render/targets.rs), the normal target holds the id too, and with
// PACKED_INTENSITY the intensity: then it is the only output. Locations
// count the targets that exist, in the order intensity, normal, id.
#ifdef PACKED_INTENSITY
#define PACKED_NORMALS
#endif
#ifndef PACKED_INTENSITY
#ifdef COLOR
layout(location = 0) out vec4 out_intensity;
#else
layout(location = 0) out float out_intensity;
#endif
#endif
#if defined(NORMALS)
layout(location = 1) out vec4 out_normal;
layout(location = 2) out uint out_id;
#elif defined(PACKED_INTENSITY)
layout(location = 0) out uvec4 out_normal;
#elif defined(PACKED_NORMALS)
layout(location = 1) out uvec4 out_normal;
#else
layout(location = 1) out uint out_id;
#endif

layout(set = 0, binding = BINDING_TRANSFER_ARRAY) uniform texture2DArray transfer_texture;
layout(set = 0, binding = BINDING_TRANSFER_SAMPLER) uniform sampler transfer_sampler;

// Projected 2D textures (src/render/image_array.rs): one layer per distinct
// image, and per object id its record; id 0 and objects without a texture
// have amount 0.
layout(set = 0, binding = BINDING_IMAGE_TEXTURE) uniform texture2DArray image_texture;
layout(set = 0, binding = BINDING_IMAGE_SAMPLER) uniform sampler image_sampler;
struct TextureRecord {
    vec2 repeat_uv;  // repeats of the image along p and along t
    float amount;    // the style's "mix"
    uint layer;
    vec2 rotation;   // (cos, sin): t = 0.5 + cos (t_M - 0.5) + sin (r_M - 0.5)
    vec2 unused;
};
layout(set = 0, binding = BINDING_TEXTURE_RECORDS, std430) readonly buffer TextureRecords {
    TextureRecord texture_records[];
};

// Control points of every analytically evaluated curve: (x, y, tangent,
// 1 = linear segment to the next point). An anonymous block, so that
// length() is available.
layout(set = 0, binding = BINDING_CURVES, std430) readonly buffer Curves {
    vec4 curve_points[];
};

// Every index is clamped to the buffer: a SIMD rasterizer (lavapipe) runs
// this for masked-off lanes too, with other objects' push constants, and an
// unclamped load there reads far out of bounds.
vec4 curve_point(uint k) {
    return curve_points[min(k, uint(curve_points.length()) - 1u)];
}

// The monotone cubic Hermite of src/transfer.rs, in f32.
float curve(uint first, uint count, float x) {
    count = clamp(count, 1u, 64u);
    vec4 a = curve_point(first);
    vec4 last = curve_point(first + count - 1u);
    if (x <= a.x) {
        return a.y;
    }
    if (x >= last.x) {
        return last.y;
    }
    for (uint k = 1u; k < count; k++) {
        vec4 b = curve_point(first + k);
        if (x < b.x) {
            float h = b.x - a.x;
            float t = (x - a.x) / h;
            if (a.w > 0.5) {
                return mix(a.y, b.y, t);
            }
            float t2 = t * t;
            float t3 = t2 * t;
            float v = (2.0 * t3 - 3.0 * t2 + 1.0) * a.y + (t3 - 2.0 * t2 + t) * h * a.z
                + (-2.0 * t3 + 3.0 * t2) * b.y + (t3 - t2) * h * b.z;
            return clamp(v, 0.0, 1.0);
        }
        a = b;
    }
    return last.y;
}

// Per object (index id - 1): line width in pixels, strength
// (src/render/contours.rs).
layout(set = 0, binding = BINDING_CONTOURS, std430) readonly buffer ContourParams {
    vec2 contour_params[];
};

// How much of the line at the nearest band boundary covers this pixel.
// x is the band coordinate i^p * q, whose boundaries are the integers
// 1 <= k < q (0 and q are the object's ends). Its screen gradient turns
// the distance to k into pixels perpendicular to the line, so the width
// is the same at every tilt; the profile is a box of the width convolved
// with a one-pixel box, whose integral across the line is the width
// (also below one pixel: a tent scaled by the width). Where bands come
// closer on screen than two line widths they fade out instead of
// merging into a moire pattern.
float contour_coverage(float x, vec2 grad, float q, float width) {
    float g = length(grad);
    float k = floor(x + 0.5);
    if (!(g > 0.0) || k < 1.0 || k >= q) {
        return 0.0;
    }
    float t = abs(x - k) / g;
    float w = max(width, 1.0);
    float c = min(width, 1.0) * clamp(0.5 * w + 0.5 - t, 0.0, 1.0);
    float spacing = 1.0 / g;
    return c * clamp((spacing - (w + 1.0)) / (w + 1.0), 0.0, 1.0);
}

// Texel k of a layer holds the value at k / (n - 1): address texel centres
// so that both ends are hit exactly. Every layer is as wide as the array.
vec4 transfer_texel(float x, uint layer) {
    float n = float(textureSize(sampler2DArray(transfer_texture, transfer_sampler), 0).x);
    float u = (clamp(x, 0.0, 1.0) * (n - 1.0) + 0.5) / n;
    return texture(sampler2DArray(transfer_texture, transfer_sampler), vec3(u, 0.5, float(layer)));
}

// Gooch et al. 1998 with a neutral gray object colour: cool blue to warm
// yellow.
const vec3 GOOCH_COOL = vec3(0.0, 0.0, 0.4) + 0.2 * vec3(0.75);
const vec3 GOOCH_WARM = vec3(0.4, 0.4, 0.0) + 0.6 * vec3(0.75);

void main() {
    uint model = spec_features & SPEC_MODEL;
#ifdef INDIRECT
    ObjectScalars obj = ObjectScalars(v_object_f.x, v_object_f.y, v_object_f.z, v_object_f.w, v_object_levels.x,
        v_object_levels.y, v_object_u.x, v_object_u.y, v_object_u.z, v_object_u.w, v_object_curve.x, v_object_curve.y);
#endif
    vec4 texel = vec4(1.0);
    float texture_amount = 0.0;
    if (spec(SPEC_TEXTURE)) {
        // Explicit gradients, from the interpolated coordinate alone: lavapipe
        // runs the uncovered lanes of a 2×2 quad with their buffer loads masked
        // off (reading 0), so derivatives of anything loaded per lane would pick
        // the coarsest mip along every triangle edge.
        TextureRecord tr = texture_records[min(obj.id, uint(texture_records.length()) - 1u)];
        vec3 dx = dFdx(v_coord);
        vec3 dy = dFdy(v_coord);
        vec2 rot = tr.rotation;
        float t_tex = 0.5 + rot.x * (v_coord.y - 0.5) + rot.y * (v_coord.z - 0.5);
        vec2 grad_x = vec2(dx.x, rot.x * dx.y + rot.y * dx.z) * tr.repeat_uv;
        vec2 grad_y = vec2(dy.x, rot.x * dy.y + rot.y * dy.z) * tr.repeat_uv;
        texel = textureGrad(sampler2DArray(image_texture, image_sampler),
            vec3(v_coord.x * tr.repeat_uv.x, t_tex * tr.repeat_uv.y, float(tr.layer)), grad_x, grad_y);
        texture_amount = tr.amount;
    }
#if defined(NORMALS) || defined(PACKED_NORMALS)
    const bool normal_needed = true;
#else
    bool normal_needed = model != MODEL_GRADIENT;
#endif
    vec3 n = vec3(0.0);
    vec3 to_eye = vec3(0.0);
    if (normal_needed) {
        // Technical models come with inconsistent winding: orient the normal
        // towards the eye instead of trusting gl_FrontFacing.
        float len = length(v_normal);
        n = (len > 0.0) ? v_normal / len : vec3(0.0);
        to_eye = normalize(cam.eye.xyz - v_position * cam.eye.w);
        if (dot(n, to_eye) < 0.0) {
            n = -n;
        }
    }
    // The model's own intensity, before γ and ω (which apply to every
    // model, as in the paper's Fig. 9).
    float p;
    if (model == MODEL_PHONG) {
        // Diffuse only, a headlight.
        p = max(dot(n, to_eye), 0.0);
    } else if (model == MODEL_CEL) {
        // Four steps of the headlight's N·L.
        p = min(floor(max(dot(n, to_eye), 0.0) * 4.0), 3.0) / 3.0;
    } else if (model == MODEL_GOOCH) {
        p = 0.5 * (1.0 + dot(n, cam.light.xyz));
    } else {
        p = v_coord.x;
    }
    float i = p;
    uint mode = obj.transfer;
    if (mode == TRANSFER_GRAY) {
        i = obj.gray;
    } else if (spec(SPEC_TRANSFER) && (mode == TRANSFER_TEXTURE || mode == BAKED_OMEGA)) {
        i = transfer_texel(p, obj.layer).r;
    } else if (spec(SPEC_CURVES) && mode == TRANSFER_ANALYTIC) {
        i = curve(obj.curve_first, obj.curve_count, clamp(p, 0.0, 1.0));
    }
    float contour_factor = 1.0;
    if (spec(SPEC_CONTOURS)) {
        // Derivatives in uniform control flow: before any branch below.
        float band_x = ((i > 0.0) ? pow(clamp(i, 0.0, 1.0), obj.p) : 0.0) * obj.q;
        vec2 band_grad = vec2(dFdx(band_x), dFdy(band_x));
        vec2 contour = contour_params[min(obj.id - 1u, uint(contour_params.length()) - 1u)];
        // A baked layer holds the final intensity, not the band coordinate.
        float line = (mode == BAKED_OMEGA || obj.q <= 0.0) ? 0.0 : contour_coverage(band_x, band_grad, obj.q, contour.x);
        contour_factor = 1.0 - contour.y * line;
    }
    float intensity;
    if (mode == BAKED_OMEGA || mode == BAKED_RAMP) {
        intensity = i;
    } else {
        float w;
        if (spec(SPEC_PAPER_LISTING) && obj.formula == OMEGA_PAPER_LISTING) {
            w = omega_paper_listing(i, obj.q, obj.f, obj.p);
        } else {
            w = omega(i, obj.q, obj.f, obj.p);
        }
        intensity = mix(obj.level_lo, obj.level_hi, w);
    }
#ifdef COLOR
    // A colour ramp replaces Gooch's fixed cool-to-warm ramp.
    vec3 rgb = (model == MODEL_GOOCH) ? mix(GOOCH_COOL, GOOCH_WARM, intensity) : vec3(intensity);
    if (spec(SPEC_TRANSFER)) {
        if (mode == TRANSFER_RAMP) {
            rgb = transfer_texel(intensity, obj.layer).rgb;
        } else if (mode == BAKED_RAMP) {
            rgb = transfer_texel(p, obj.layer).rgb;
        }
    }
#endif
    // The projected texture multiplies the shaded value by
    // mix(1, texel, mix): mix = 0 leaves it, mix = 1 multiplies fully.
    if (spec(SPEC_TEXTURE)) {
#ifdef COLOR
        rgb *= mix(vec3(1.0), texel.rgb, texture_amount);
#else
        intensity *= mix(1.0, texel.r, texture_amount);
#endif
    }
    // Lines darken the final value, as the enhancement's edges do.
    if (spec(SPEC_CONTOURS)) {
#ifdef COLOR
        rgb *= contour_factor;
#else
        intensity *= contour_factor;
#endif
    }
#ifndef PACKED_INTENSITY
#ifdef COLOR
    out_intensity = vec4(rgb, 1.0);
#else
    out_intensity = intensity;
#endif
#endif

#if defined(NORMALS)
    out_normal = vec4(n, 0.0);
    out_id = obj.id;
#elif defined(PACKED_NORMALS)
    // The intensity's half is truncated, not rounded: that is how lavapipe
    // converts an R16F target's floats, so the packed copy and the target
    // hold the same half wherever both exist (on a device that rounds,
    // they differ by at most one half-ulp, 0.0005 near 1).
    float packed_intensity = 0.0;
#ifdef PACKED_INTENSITY
    packed_intensity = max(intensity, 0.0);
#endif
    uint bits = floatBitsToUint(packed_intensity);
    // Below the smallest normal half, the half is 0; above, dropping 13
    // mantissa bits and rebiasing the exponent (127 - 15 = 112) truncates.
    uint half_bits = (packed_intensity < 6.103515625e-05) ? 0u : ((bits >> 13) - (112u << 10));
    uint nz = packHalf2x16(vec2(n.z, 0.0)) & 0xffffu;
    out_normal = uvec4(obj.id, packHalf2x16(n.xy), nz | (half_bits << 16), floatBitsToUint(gl_FragCoord.z));
#else
    out_id = obj.id;
#endif
}
