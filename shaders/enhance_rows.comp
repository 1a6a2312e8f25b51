#version 450
// The unsharp mask's horizontal blur from the depth attachment, RUN pixels
// of a row per invocation (see blur_window.glsl): linear depth in units of
// the scene radius, blurred along x.
#define RUN 64
layout(local_size_x = 8, local_size_y = 8, local_size_z = 1) in;
#include "depth.glsl"
#include "blur_rows_interface.glsl"

layout(set = 0, binding = BINDING_DEPTH) uniform texture2D depth_texture;
// Row-major, one float per pixel: a storage buffer, whose loads and stores
// cost lavapipe less than an image's.
layout(set = 0, binding = BINDING_ROWS, std430) buffer Rows {
    float rows[];
};

layout(std430, push_constant) uniform BlurPush {
    ivec2 size;
    ivec2 axis;      // unused here: always (1, 0)
    float sigma;     // pixels
    int radius;      // ceil(3 sigma), at most MAX_RADIUS
    float w_scale;   // see depth.glsl
    float w_bias;
    float far;       // background distance
    float inv_scale; // 1 / scene radius
    float ortho_distance; // 0 in perspective (see depth.glsl)
} pc;

int x0;
int y;

// Linear depth k pixels right of the run's start.
float load_at(int k) {
    float d = texelFetch(depth_texture, ivec2(clamp(x0 + k, 0, pc.size.x - 1), y), 0).r;
    return scaled_distance(inverse_distance(d, pc.w_scale, pc.w_bias), pc.far, pc.inv_scale, pc.ortho_distance);
}
#include "blur_window.glsl"

void main() {
    x0 = int(gl_GlobalInvocationID.x) * RUN;
    y = int(gl_GlobalInvocationID.y);
    if (x0 >= pc.size.x || y >= pc.size.y) {
        return;
    }
    float g[MAX_RADIUS + 1];
    float weight = gaussian_weights(pc.sigma, pc.radius, g);
    float win[WINDOW];
    window_start(win, pc.radius);
    int n = min(RUN, pc.size.x - x0);
    for (int i = 0; i < n; i++) {
        window_shift(win, load_at(i + MAX_RADIUS));
        rows[y * pc.size.x + x0 + i] = window_sum(win, g, weight);
    }
}
