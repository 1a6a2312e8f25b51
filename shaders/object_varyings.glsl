// The per-object record's scalars as flat varyings, from the vertex shader
// that read the record (INDIRECT) to the fragment shader: the same values
// as the push constants, so both ways render the same image. The
// includer defines VARYING as `out` or `in`.
#ifndef VARYING
#define VARYING out
#endif
layout(location = 3) flat VARYING vec4 v_object_f;       // q, f, p, gray
layout(location = 4) flat VARYING vec2 v_object_levels;  // level_lo, level_hi
layout(location = 5) flat VARYING uvec4 v_object_u;      // formula, id, transfer, layer
layout(location = 6) flat VARYING uvec2 v_object_curve;  // curve_first, curve_count
