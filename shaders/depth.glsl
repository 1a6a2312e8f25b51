// Depth conventions: both store a value affine in w = 1 / distance, so
// w = d * w_scale + w_bias for reverse-Z (w_scale = 1 / near, w_bias = 0)
// and for standard Z alike (src/render/enhance_pass.rs computes the pair).
// w is affine in screen space on every plane, which the edge test uses.
float inverse_distance(float d, float w_scale, float w_bias) {
    return d * w_scale + w_bias;
}

// Linear distance in units of the scene radius; background (w below that
// of the farthest scene point) is placed at `far`.
float scaled_distance(float w, float far, float inv_scale) {
    return ((w * far > 1.0) ? 1.0 / w : far) * inv_scale;
}
