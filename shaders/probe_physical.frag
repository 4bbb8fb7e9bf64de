// The function probe of the physical shader (docs/ACCURACY.md, "Functions of
// the physical shader"): single functions of skin_physical.glsl (included
// unchanged) evaluated on chosen inputs, one input per pixel, so their
// limits are tested where no rendered frame reaches them. Assembled after
// skin_common.glsl and skin_physical.glsl with the #defines of the head
// program (src/shading/glsl.rs probe_physical_sources); probe.vert draws it.
//
// Input, RGBA32F, read at texel centres (nearest, no mipmaps):
//   u_in        x, y, z, w: the function's arguments
// u_size: the target's size in pixels. u_function picks the function
// (src/tools/accuracy/functions.rs Function):
//   0  D_Beckmann(x, y) into r: N.H, roughness m
//   1  transmittance(x) into rgb: x in mm
//   2  transmittance(thickness_through(first_surface_mm(x, 1, planes),
//      y)) into rgb: x the depth-map texel (window depth), y this point's
//      distance to the light, z and w the near and far planes (mm), on
//      the light's axis
// The output is linear (no encode), so a NaN or Inf shows. The functions
// probed read no uniform of skin_physical.glsl, so those are left unset.

uniform sampler2D u_in;
uniform vec2 u_size;
uniform float u_function;

void main() {
    vec4 x = texture2D(u_in, gl_FragCoord.xy / u_size);
    vec3 c;
    if (u_function < 0.5) {
        c = vec3(D_Beckmann(x.x, x.y), 0.0, 0.0);
    } else if (u_function < 1.5) {
        c = transmittance(x.x);
    } else {
        vec4 planes = vec4(x.z * x.w, x.w - x.z, x.w, 0.0);
        c = transmittance(thickness_through(first_surface_mm(x.x, 1.0, planes), x.y));
    }
    FRAG_COLOR = vec4(c, 1.0);
}
