// Depth conventions: each stores a value affine in w, where w = 1 / distance
// in perspective, so w = d * w_scale + w_bias for reverse-Z (w_scale =
// 1 / near, w_bias = 0) and for standard Z alike. An orthographic view
// stores depth affine in the distance; there w = 2/D - distance/D^2, the
// tangent of 1 / distance at D = `ortho_distance` (0 in perspective), with
// the pair chosen to match (src/camera.rs, `inverse_distance_params`).
// w is affine in screen space on every plane, which the edge test uses.
float inverse_distance(float d, float w_scale, float w_bias) {
    return d * w_scale + w_bias;
}

// What a second difference of w is measured against: w itself in
// perspective (a relative change of 1 / distance), 1 / D in an orthographic
// view, where that is the value of w at D.
float edge_reference(float w, float ortho_distance) {
    return (ortho_distance > 0.0) ? 1.0 / ortho_distance : w;
}

// Linear distance in units of the scene radius; background (farther than
// the farthest scene point) is placed at `far`.
float scaled_distance(float w, float far, float inv_scale, float ortho_distance) {
    if (ortho_distance > 0.0) {
        float z = ortho_distance * (2.0 - ortho_distance * w);
        return min(z, far) * inv_scale;
    }
    return ((w * far > 1.0) ? 1.0 / w : far) * inv_scale;
}
