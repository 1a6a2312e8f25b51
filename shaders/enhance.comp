#version 450
// Image-based enhancement (Isenberg et al. 2003; Luft et al. 2006): edges
// from discontinuities of object id, normal and depth, and darkening by the
// unsharp-masked depth. Writes one factor per pixel that the display pass
// multiplies in.
layout(local_size_x = 16, local_size_y = 16, local_size_z = 1) in;

layout(set = 0, binding = 0) uniform utexture2D id_texture;
layout(set = 0, binding = 1) uniform texture2D normal_texture;
layout(set = 0, binding = 2) uniform texture2D depth_texture;
layout(set = 0, binding = 3, r32f) uniform image2D factor_image;
#ifdef UNSHARP
layout(set = 0, binding = 4, r32f) uniform image2D blurred_depth;
#endif

layout(std430, push_constant) uniform EnhancePush {
    ivec2 size;
    float normal_threshold;
    float depth_threshold;
    float strength;
    float lambda;
    float near;
    float far;
    float inv_scale;
    uint id_edges;
} pc;

ivec2 clamped(ivec2 q) {
    return clamp(q, ivec2(0), pc.size - 1);
}

#ifdef EDGES
// An edge between two pixels is drawn on the nearer one (larger reverse-Z
// depth), so silhouettes are one pixel wide and sit on the object.
float edge_at(ivec2 at, uint id, vec3 n, float d) {
    const ivec2 offsets[4] = ivec2[4](ivec2(1, 0), ivec2(-1, 0), ivec2(0, 1), ivec2(0, -1));
    float e = 0.0;
    for (int k = 0; k < 4; k++) {
        ivec2 q = clamped(at + offsets[k]);
        uint qid = texelFetch(id_texture, q, 0).r;
        float qd = texelFetch(depth_texture, q, 0).r;
        if (qid != id) {
            if (pc.id_edges != 0u && d >= qd) {
                e = 1.0;
            }
        } else if (id != 0u) {
            vec3 qn = texelFetch(normal_texture, q, 0).xyz;
            if (1.0 - dot(n, qn) > pc.normal_threshold) {
                e = 1.0;
            }
        }
    }
    // Second differences of d = near / distance vanish on every plane, so
    // tilted flat faces never make depth edges, whatever their depth range.
    if (id != 0u) {
        float dl = texelFetch(depth_texture, clamped(at - ivec2(1, 0)), 0).r;
        float dr = texelFetch(depth_texture, clamped(at + ivec2(1, 0)), 0).r;
        float du = texelFetch(depth_texture, clamped(at - ivec2(0, 1)), 0).r;
        float dd = texelFetch(depth_texture, clamped(at + ivec2(0, 1)), 0).r;
        float lap = max(abs(dl + dr - 2.0 * d), abs(du + dd - 2.0 * d));
        if (lap > pc.depth_threshold * d) {
            e = 1.0;
        }
    }
    return e;
}
#endif

void main() {
    ivec2 at = ivec2(gl_GlobalInvocationID.xy);
    if (at.x >= pc.size.x || at.y >= pc.size.y) {
        return;
    }
    uint id = texelFetch(id_texture, at, 0).r;
    float d = texelFetch(depth_texture, at, 0).r;
    float factor = 1.0;
#ifdef EDGES
    vec3 n = texelFetch(normal_texture, at, 0).xyz;
    factor *= 1.0 - pc.strength * edge_at(at, id, n, d);
#endif
#ifdef UNSHARP
    float z = ((d * pc.far > pc.near) ? pc.near / d : pc.far) * pc.inv_scale;
    float delta = imageLoad(blurred_depth, at).r - z;
    // Only the negative part darkens: pixels behind nearer geometry.
    factor *= clamp(1.0 + pc.lambda * min(delta, 0.0), 0.0, 1.0);
#endif
    imageStore(factor_image, at, vec4(factor, 0.0, 0.0, 0.0));
}
