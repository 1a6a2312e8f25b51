#version 450
// Evaluates ω on a list of (i, q, f, p) so the GPU's float arithmetic can be
// checked against the f64 reference at exactly chosen inputs (band edges
// and their neighbouring floats), which a rendered image cannot hit.
layout(local_size_x = 64, local_size_y = 1, local_size_z = 1) in;
#include "omega_eval_interface.glsl"
#include "gradient.glsl"

layout(set = 0, binding = BINDING_INPUTS, std430) readonly buffer Inputs {
    vec4 v[];
} inputs;
layout(set = 0, binding = BINDING_OUTPUTS, std430) buffer Outputs {
    float v[];
} outputs;

layout(std430, push_constant) uniform EvalPush {
    uint count;
    uint formula;  // OMEGA_CANONICAL or OMEGA_PAPER_LISTING
} pc;

void main() {
    uint k = gl_GlobalInvocationID.x;
    if (k >= pc.count) {
        return;
    }
    vec4 a = inputs.v[k];
    float w;
    if (spec(SPEC_PAPER_LISTING) && pc.formula == OMEGA_PAPER_LISTING) {
        w = omega_paper_listing(a.x, a.y, a.z, a.w);
    } else {
        w = omega(a.x, a.y, a.z, a.w);
    }
    outputs.v[k] = w;
}
