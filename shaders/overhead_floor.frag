#version 450
// Never runs (the floor's triangles have no area); it exists because the
// pipeline has a colour attachment.
layout(location = 0) out vec4 out_color;

void main() {
    out_color = vec4(1.0);
}
