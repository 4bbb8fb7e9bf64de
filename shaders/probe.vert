// The accuracy probe's vertex stage (docs/ACCURACY.md): a full-screen quad,
// so the fragment stage runs once for every texel of the input textures.

IN vec2 in_pos; // clip space, the corners of [-1, 1]^2

void main() {
    gl_Position = vec4(in_pos, 0.0, 1.0);
}
