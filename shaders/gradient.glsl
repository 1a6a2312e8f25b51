// The gradient function ω(q, f, p): the canonical reading of the paper's
// Listing 1 (docs/gradient.md). Its f64 reference and an f32 mirror of this
// code are in src/math/gradient.rs; keep the three in step.
//
// q = 0 means no quantisation. fract(x) replaces the listing's
// mod(ip, 1/q)*q, which lands just below 1 on band edges in float32, and
// f = 1 is handled without dividing by 1 - f.
float omega(float i, float q, float f, float p) {
    float c = clamp(i, 0.0, 1.0);
    // pow(0, p) is undefined in GLSL; and a NaN input clamps to 0 above on
    // most hardware, which this keeps explicit.
    float ip = (c > 0.0) ? pow(c, p) : 0.0;
    if (q <= 0.0) {
        return ip;
    }
    float x = ip * q;
    float band = floor(x);
    if (band >= q) {
        return 1.0;
    }
    float m = x - band;
    float ramp = (f < 1.0) ? max(m - f, 0.0) / (1.0 - f) : 0.0;
    return min((band + ramp) / q, 1.0);
}

// Listing 1 of the paper exactly as printed, for comparison only: it
// divides by zero at f = 1, jumps at band edges and exceeds 1 (see
// docs/accuracy.md). Never the default.
float omega_paper_listing(float i, float q, float f, float p) {
    float r = 0.5 / (q + 1.0);
    float ip = pow(i, p);
    float iq = floor(ip * q) / q + r;
    float mf = mod(ip, 1.0 / q) * q;
    mf = step(f, mf) * (mf - f) / (1.0 - f);
    return mix(iq - r, iq + r, mf);
}
