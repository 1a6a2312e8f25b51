// What the display composite does to one sample, shared by the display pass
// and the fused enhancement: background where no object was drawn, and the
// selection tint. The includer's push block `pc` has background, highlight,
// reference and selection_words.
#ifdef HIGHLIGHT
// One bit per object id: bit (id & 31) of word (id >> 5).
layout(set = 0, binding = 4, std430) readonly buffer Selection {
    uint bits[];
} selection;
#endif

vec3 shade(uint id, vec3 intensity) {
    vec3 color = (id == 0u) ? pc.background.rgb : intensity;
#ifdef HIGHLIGHT
    uint word = id >> 5u;
    if (id != 0u && word < pc.selection_words && (selection.bits[word] & (1u << (id & 31u))) != 0u) {
        // The reference object gets a lighter tint than the rest.
        float amount = (id == pc.reference) ? pc.highlight.w * 0.5 : pc.highlight.w;
        color = mix(color, pc.highlight.rgb, amount);
    }
#endif
    return color;
}
