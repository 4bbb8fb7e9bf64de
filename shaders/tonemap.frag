// The HDR pipeline's last pass: exposure, a filmic curve, the display's
// sRGB encoding. Input u_hdr: linear colour, alpha 0 where nothing was
// drawn (alpha below 0.5; the background keeps its exact LDR colour,
// u_background, given in whole 8-bit steps so that no dialect's rounding
// can move it).
//
// TONEMAP_ACES  Narkowicz 2015, "ACES Filmic Tone Mapping Curve": a fit of
//               the ACES RRT + ODT tone curve, per channel (src/shading/technique.rs
//               aces_fitted() is the CPU mirror). Without it the exposed
//               colour is clamped to [0, 1] (the LDR path of the blur).
//
// Parameters: u_exposure.x, a factor on linear colour (2^EV), > 0;
// u_exposure.y, the display encoding: pow(c, 1 / y) where y > 0 (the paper
// model's own pow 1/2.2), exact sRGB where 0 (every other model).

uniform sampler2D u_hdr;
uniform vec4 u_exposure;
uniform vec4 u_background;

IN vec2 v_uv;

vec3 aces_fitted(vec3 x) {
    const float A = 2.51;
    const float B = 0.03;
    const float C = 2.43;
    const float D = 0.59;
    const float E = 0.14;
    // Capped where the curve is already 1 (ACES_SATURATES, src/shading/technique.rs),
    // so x * x cannot overflow to inf / inf.
    x = clamp(x, 0.0, ACES_SATURATES);
    return clamp((x * (A * x + B)) / (x * (C * x + D) + E), 0.0, 1.0);
}

void main() {
    vec4 hdr = texture2D(u_hdr, v_uv);
    if (hdr.a < 0.5) {
        FRAG_COLOR = u_background;
        return;
    }
    vec3 c = hdr.rgb * u_exposure.x;
#ifdef TONEMAP_ACES
    c = aces_fitted(c);
#else
    c = clamp(c, 0.0, 1.0);
#endif
    vec3 encoded = u_exposure.y > 0.0 ? pow(c, vec3(1.0 / u_exposure.y)) : linear_to_srgb(c);
    FRAG_COLOR = vec4(encoded, 1.0);
}
