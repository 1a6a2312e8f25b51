// What the display composite does to one sample, shared by the display pass
// and the fused enhancement: background where no object was drawn, and the
// selection tint, and the coverage that a transparent background turns into
// alpha. The includer's push block `pc` has background, highlight,
// reference and selection_words; it includes display_interface.glsl.
// One bit per object id: bit (id & 31) of word (id >> 5). Without a
// selection (no SPEC_HIGHLIGHT) a placeholder is bound.
layout(set = 0, binding = BINDING_SELECTION, std430) readonly buffer Selection {
    uint bits[];
} selection;

vec3 shade(uint id, vec3 intensity) {
    vec3 color = (id == 0u) ? pc.background.rgb : intensity;
    uint word = id >> 5u;
    if (spec(SPEC_HIGHLIGHT) && id != 0u && word < pc.selection_words && (selection.bits[word] & (1u << (id & 31u))) != 0u) {
        // The reference object gets a lighter tint than the rest.
        float amount = (id == pc.reference) ? pc.highlight.w * 0.5 : pc.highlight.w;
        color = mix(color, pc.highlight.rgb, amount);
    }
    return color;
}

// One composited sample, premultiplied: rgb the shaded colour times the
// enhancement factor, a its coverage. The background's alpha
// (pc.background.a) is 1 for an opaque background; at 0 it is transparent
// and only the enhancement's darkening is left of it, as black with alpha
// 1 - factor: over white that gives back the white background's value.
vec4 premultiplied(uint id, vec3 intensity, float factor) {
    vec3 c = shade(id, intensity) * factor;
    if (id == 0u) {
        float a = pc.background.a;
        return vec4(c * a, a + (1.0 - a) * (1.0 - factor));
    }
    return vec4(c, 1.0);
}

// What an output texel stores: straight (not premultiplied) alpha.
vec4 straight(vec4 p) {
    return (p.a > 0.0) ? vec4(clamp(p.rgb / p.a, 0.0, 1.0), p.a) : vec4(0.0);
}
