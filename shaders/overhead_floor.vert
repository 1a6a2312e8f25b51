#version 450
// The driver floor of `projtex bench overhead`: every vertex lands on one
// point, so each draw is a zero-area triangle that is set up and culled
// without a fragment, and nothing is read.
void main() {
    gl_Position = vec4(0.0, 0.0, 0.5, 1.0);
}
