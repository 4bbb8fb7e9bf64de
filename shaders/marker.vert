// The light marker: a camera-facing disc at the light's position, sized in
// clip space so it stays a few pixels wide at any distance. Depth-tested, so
// the head hides it when the light passes behind.
IN vec2 in_corner; // (-1..1, -1..1)

uniform mat4 u_view_proj;
uniform vec3 u_light_pos;
uniform vec2 u_radius_ndc; // disc radius in NDC units, x and y (aspect)

OUT vec2 v_corner;

void main() {
    vec4 clip = u_view_proj * vec4(u_light_pos, 1.0);
    clip.xy += in_corner * u_radius_ndc * clip.w;
    v_corner = in_corner;
    gl_Position = clip;
}
