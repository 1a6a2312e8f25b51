#version 450
// The display pass: composites the shaded intensity, the enhancement factor
// and the selection highlight into the 8-bit output image. An intensity is
// written as the sRGB-encoded gray code value round(255 * i). With MSAA the
// samples of a pixel are composited one by one and averaged: the resolve,
// whose alpha is the pixel's coverage on a transparent background.
layout(local_size_x = 16, local_size_y = 16, local_size_z = 1) in;
#include "display_interface.glsl"

#ifdef MSAA
layout(set = 0, binding = BINDING_INTENSITY) uniform texture2DMS intensity_texture;
layout(set = 0, binding = BINDING_ID) uniform utexture2DMS id_texture;
const int SAMPLES = 4;
#else
layout(set = 0, binding = BINDING_INTENSITY) uniform texture2D intensity_texture;
layout(set = 0, binding = BINDING_ID) uniform utexture2D id_texture;
const int SAMPLES = 1;
#endif
layout(set = 0, binding = BINDING_OUTPUT, rgba8) uniform image2D output_image;
#ifdef ENHANCE
layout(set = 0, binding = BINDING_FACTOR, r32f) uniform image2D factor_image;
#endif
layout(std430, push_constant) uniform DisplayPush {
    vec4 background;
    vec4 highlight;         // rgb, w: mix amount
    uvec2 size;             // width, height
    uint reference;         // the reference object's id, 0 for none
    uint selection_words;   // words in `selection.bits`
} pc;

#include "composite.glsl"

void main() {
    ivec2 at = ivec2(gl_GlobalInvocationID.xy);
    if (at.x >= int(pc.size.x) || at.y >= int(pc.size.y)) {
        return;
    }
    float factor = 1.0;
#ifdef ENHANCE
    factor = imageLoad(factor_image, at).r;
#endif
    vec4 sum = vec4(0.0);
    // With supersampling each pixel is a stride × stride block of texels.
#ifdef MSAA
    int stride = textureSize(id_texture).x / int(pc.size.x);
#else
    int stride = textureSize(id_texture, 0).x / int(pc.size.x);
#endif
    for (int j = 0; j < stride; j++) {
        for (int i = 0; i < stride; i++) {
            ivec2 t = at * stride + ivec2(i, j);
            // The third argument is the sample index for a multisampled
            // texture and the mip level otherwise.
            for (int s = 0; s < SAMPLES; s++) {
                vec4 texel = texelFetch(intensity_texture, t, s);
                vec3 intensity = spec(SPEC_COLOR) ? texel.rgb : vec3(texel.r);
                sum += premultiplied(texelFetch(id_texture, t, s).r, intensity, factor);
            }
        }
    }
    imageStore(output_image, at, straight(sum / float(SAMPLES * stride * stride)));
}
