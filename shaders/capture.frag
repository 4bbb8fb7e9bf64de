// Captures what skin.frag receives, for the accuracy run's head frame
// (docs/ACCURACY.md). The vertex stage is skin_common.glsl + skin.vert,
// unchanged, so the interpolated values are exactly those skin.frag reads.
// Each pass writes one of them into an RGBA32F target, chosen by u_what:
//   0: (v_uv, 0)   1: v_light_ts   2: v_view_ts
// and, so the reference can shade the GPU's own filtered samples (the
// "GPU-fetched texels" comparison), skin.frag's fetches, texel values as
// texture2D returned them, before decode:
//   3: the noise   4: the normal map   5: Cd   6: Cs1   7: Cs2
// Alpha 1 marks pixels the head covers (the target is cleared to 0), except
// for the noise, whose four channels are all data.

uniform sampler2D u_dermal;
uniform sampler2D u_epidermal;
uniform sampler2D u_subdermal;
uniform sampler2D u_normal_map;
uniform sampler2D u_noise;
uniform vec4 u_terms;
uniform float u_what;

IN vec2 v_uv;
IN vec3 v_light_ts;
IN vec3 v_view_ts;

// skin_models.glsl's JITTER_SCALE (not included here: it needs a model).
const float JITTER_SCALE_CAPTURE = 1.0 / 512.0;

void main() {
    // skin.frag's fetches, line by line (without NO_NOISE / NO_NORMAL_MAP).
    vec4 noise = texture2D(u_noise, v_uv * NOISE_TILING);
    vec2 jitter = u_terms.w * JITTER_SCALE_CAPTURE * noise.yz;
    vec2 jitter2 = u_terms.w * JITTER_SCALE_CAPTURE * noise.xy;
    vec4 v;
    if (u_what < 0.5) {
        v = vec4(v_uv, 0.0, 1.0);
    } else if (u_what < 1.5) {
        v = vec4(v_light_ts, 1.0);
    } else if (u_what < 2.5) {
        v = vec4(v_view_ts, 1.0);
    } else if (u_what < 3.5) {
        v = noise;
    } else if (u_what < 4.5) {
        v = vec4(texture2D(u_normal_map, v_uv).xyz, 1.0);
    } else if (u_what < 5.5) {
        v = vec4(texture2D(u_dermal, v_uv).rgb, 1.0);
    } else if (u_what < 6.5) {
        v = vec4(texture2D(u_epidermal, v_uv + jitter).rgb, 1.0);
    } else {
        v = vec4(texture2D(u_subdermal, v_uv + jitter2).rgb, 1.0);
    }
    FRAG_COLOR = v;
}
