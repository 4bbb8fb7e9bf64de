// The accuracy probe (docs/ACCURACY.md): skin.frag's main with its texture
// fetches replaced by reads of float data textures, one set of inputs per
// pixel, so shade() from skin_models.glsl (included unchanged) is tested on
// chosen inputs without rasterisation or filtering in the way. Assembled
// after skin_common.glsl and skin_models.glsl.
//
// Inputs, RGBA32F, read at texel centres (nearest, no mipmaps):
//   u_in_normal    rgb: the normal-map texel in [0, 1]; a: the noise texel's w
//   u_in_light     xyz: v_light_ts, tangent space, unnormalised
//   u_in_view      xyz: v_view_ts
//   u_in_dermal, u_in_epidermal, u_in_subdermal   rgb: the layer texels
// u_size: the target's size in pixels. u_linear: 1 writes shade()'s linear
// result (so a NaN or Inf shows; encode's clamp would hide it), 0 writes
// encode(shade()) as skin.frag does.

uniform sampler2D u_in_normal;
uniform sampler2D u_in_light;
uniform sampler2D u_in_view;
uniform sampler2D u_in_dermal;
uniform sampler2D u_in_epidermal;
uniform sampler2D u_in_subdermal;
uniform vec2 u_size;
uniform float u_linear;

void main() {
    vec2 at = gl_FragCoord.xy / u_size;
    vec4 nn = texture2D(u_in_normal, at);
    // From here on, skin.frag's main line by line.
    vec3 N = normalize_or(nn.xyz * 2.0 - 1.0, vec3(0.0, 0.0, 1.0));
    vec3 L = normalize_or(texture2D(u_in_light, at).xyz, N);
    vec3 V = normalize_or(texture2D(u_in_view, at).xyz, N);
    float Cnoise = mix(NOISE_MEAN, nn.w, u_terms.w);
    vec3 Cd = decode(texture2D(u_in_dermal, at).rgb);
    vec3 Cs1 = decode(texture2D(u_in_epidermal, at).rgb);
    vec3 Cs2 = decode(texture2D(u_in_subdermal, at).rgb);
    vec3 c = shade(N, L, V, Cd, Cs1, Cs2, Cnoise);
    FRAG_COLOR = vec4(u_linear > 0.5 ? c : encode(c), 1.0);
}
