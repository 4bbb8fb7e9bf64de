// A bright disc in the light's colour, with a soft dark rim so it reads
// against a lit face.
uniform vec4 u_color;
IN vec2 v_corner;

void main() {
    float r2 = dot(v_corner, v_corner);
    if (r2 > 1.0) {
        discard;
    }
    float rim = smoothstep(0.55, 1.0, r2);
    FRAG_COLOR = vec4(mix(u_color.rgb, vec3(0.05), rim), 1.0);
}
