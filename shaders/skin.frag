// The skin shader's fragment stage (Maj, "Real-time skin shader in GLSL"):
// per-pixel bump mapping in tangent space, the three layers fetched (the
// scatter layers jittered by the noise, as in the author's shader) and
// decoded, then the model's shade() from skin_models.glsl, then encoded for
// display.
//
// Inputs, all in tangent space: v_light_ts (surface to light), v_view_ts
// (surface to eye), unnormalised. Textures: three painted skin layers
// (sRGB colour), a tangent-space normal map (data: never linearised) and a
// Gaussian noise texture (data).

uniform sampler2D u_dermal;     // Cdiffuse, the colour map
uniform sampler2D u_epidermal;  // Cscatter1
uniform sampler2D u_subdermal;  // Cscatter2
uniform sampler2D u_normal_map;
uniform sampler2D u_noise;

IN vec2 v_uv;
IN vec3 v_light_ts;
IN vec3 v_view_ts;

void main() {
    vec3 N = normalize_or(texture2D(u_normal_map, v_uv).xyz * 2.0 - 1.0,
                          vec3(0.0, 0.0, 1.0));
    vec3 L = normalize_or(v_light_ts, N);
    vec3 V = normalize_or(v_view_ts, N);

    vec4 noise = texture2D(u_noise, v_uv * NOISE_TILING);
    vec2 jitter = u_terms.w * JITTER_SCALE * noise.yz;
    vec2 jitter2 = u_terms.w * JITTER_SCALE * noise.xy;
    // Off, Cnoise is the noise's mean, so the toggle keeps the brightness.
    float Cnoise = mix(NOISE_MEAN, noise.w, u_terms.w);

    vec3 Cd = decode(texture2D(u_dermal, v_uv).rgb);
    vec3 Cs1 = decode(texture2D(u_epidermal, v_uv + jitter).rgb);
    vec3 Cs2 = decode(texture2D(u_subdermal, v_uv + jitter2).rgb);

    FRAG_COLOR = vec4(encode(shade(N, L, V, Cd, Cs1, Cs2, Cnoise)), 1.0);
}
