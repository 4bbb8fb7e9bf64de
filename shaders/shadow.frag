// The light's depth map (src/scene/shadow.rs): skin.vert run with the
// light's view-projection into a depth-only target, nearest surface kept
// (depth-tested). The depth is all it stores; the colour written here goes
// nowhere, and the stage does no other work.

void main() {
    FRAG_COLOR = vec4(1.0);
}
