// Texture-space diffusion's surface, baked once per head (d'Eon and Luebke
// 2007, GPU Gems 3 ch. 14, light the surface at its texels): the mesh drawn
// in UV space (skin.vert with UV_SPACE and UV_GEOMETRY), one map per draw,
// which skin_physical.frag PASS_UV_IRRADIANCE lights every time the light
// moves without drawing the mesh again.
//
//   u_select.x 0: the world position (mm), 1 in alpha where covered
//              1: the normal-mapped normal, world space: the normal map in
//                 the interpolated frame, as skin_physical.frag's
//                 surface_normal() in tangent space
//              2: the interpolated vertex normal (the shadow's bias and
//                 back-facing test)
// The targets are cleared to 0, so the gaps between islands read as
// uncovered.

uniform sampler2D u_normal_map;
uniform vec4 u_select;

IN vec2 v_uv;
IN vec3 v_world;
IN vec3 v_frame_t;
IN vec3 v_frame_b;
IN vec3 v_frame_n;

void main() {
    vec3 m = normalize_or(texture2D(u_normal_map, v_uv).xyz * 2.0 - 1.0, vec3(0.0, 0.0, 1.0));
    vec3 n = normalize_or(v_frame_n, vec3(0.0, 0.0, 1.0));
    vec3 mapped = normalize_or(v_frame_t * m.x + v_frame_b * m.y + v_frame_n * m.z, n);
    if (u_select.x < 0.5) {
        FRAG_COLOR = vec4(v_world, 1.0);
    } else if (u_select.x < 1.5) {
        FRAG_COLOR = vec4(mapped, 1.0);
    } else {
        FRAG_COLOR = vec4(n, 1.0);
    }
}
