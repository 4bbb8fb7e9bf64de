// The HDR pipeline's last pass: exposure, a filmic curve, the display's
// sRGB encoding. Input u_hdr: linear colour, alpha 0 where nothing was
// drawn (alpha below 0.5; the background keeps its exact LDR colour,
// u_background, given in whole 8-bit steps so that no dialect's rounding
// can move it).
//
// The curve: tonemap.glsl display_curve() (ACES with TONEMAP_ACES, else
// a clamp to [0, 1], `--tone-map clamp`).
//
// Parameters: u_exposure.x, a factor on linear colour (2^EV), > 0;
// u_exposure.y, the display encoding: pow(c, 1 / y) where y > 0 (the paper
// model's own pow 1/2.2), sRGB where 0 (every other model).

uniform sampler2D u_hdr;
uniform vec4 u_exposure;
uniform vec4 u_background;

IN vec2 v_uv;

void main() {
    vec4 hdr = texture2D(u_hdr, v_uv);
    if (hdr.a < 0.5) {
        FRAG_COLOR = u_background;
        return;
    }
    vec3 c = display_curve(hdr.rgb * u_exposure.x);
    vec3 encoded = u_exposure.y > 0.0 ? pow(c, vec3(1.0 / u_exposure.y)) : linear_to_srgb(c);
    FRAG_COLOR = vec4(encoded, 1.0);
}
