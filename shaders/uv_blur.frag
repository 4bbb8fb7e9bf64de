// Texture-space diffusion's blurs, after d'Eon and Luebke 2007, "Advanced
// Techniques for Realistic Real-Time Skin Rendering" (GPU Gems 3, ch. 14):
// the irradiance drawn in UV space (skin_physical.frag PASS_UV_IRRADIANCE)
// blurred by the profile's Gaussians one after another, each a separable
// pair of 1-D passes: convolving Gaussians adds their variances, so level
// i is level i - 1 blurred by the difference of their variances. The last
// level's second pass (COMBINE) also sums the two levels with the
// profile's weights into the wide part of D[E], which the head pass reads
// at its texture coordinates (DIFFUSE_TEXTURE); the Gaussians narrower than
// half a texel it adds from its own pixel's E (skin_physical.frag u_local).
//
// Inputs:
//   u_source    rgb: irradiance (linear); a: 1 where the head covers the
//               texel, 0 in the gaps between UV islands
//   u_stretch   mm of surface per unit of u (rg) and of v (ba), each a
//               16-bit fixed-point log2 (src/gpu/programs/texture_space.rs)
//   u_kernel[i] (weight, offset in mm): a Gaussian's taps, UV_TAPS of them
//               (a constant of each level's pipeline)
//   u_step      xy: the pass's direction, (1, 0) or (0, 1)
//   COMBINE: u_level0 the undiffused irradiance (its coverage only),
//            u_level1 the first level; u_weight1, u_weight2 the two
//            levels' rgb weights
//
// What it fakes: neighbours in the UV layout are neighbours on the surface
// only inside an island. Taps in a gap are left out and the rest
// renormalised (normalised convolution), which also fills the gaps next to
// an island with its values, so bilinear lookups at an island's edge read
// no black; an island closer than the kernel's reach to another one takes
// some of its light across the gap.

uniform sampler2D u_source;
uniform sampler2D u_stretch;
uniform vec4 u_step;
uniform vec4 u_kernel[UV_MAX_TAPS];
#ifdef COMBINE
uniform sampler2D u_level0;
uniform sampler2D u_level1;
uniform vec4 u_weight1;
uniform vec4 u_weight2;
#endif

IN vec2 v_uv;

// 16-bit fixed point of log2(mm per unit) over [STRETCH_LOG2_MIN,
// STRETCH_LOG2_MAX], high byte first.
float unpack_log2(vec2 hi_lo) {
    float t = dot(hi_lo, vec2(255.0 * 256.0, 255.0)) / 65535.0;
    return mix(STRETCH_LOG2_MIN, STRETCH_LOG2_MAX, t);
}

void main() {
    vec4 s = texture2D(u_stretch, v_uv);
    // uv per mm along this pass's direction, where this texel lies.
    float mm_per_unit = exp2(dot(u_step.xy, vec2(unpack_log2(s.rg), unpack_log2(s.ba))));
    vec2 uv_per_mm = u_step.xy / mm_per_unit;
    vec3 sum = vec3(0.0);
    float weight = 0.0;
    // The count is the pipeline's constant, not a uniform: llvmpipe ran a
    // loop that a uniform ends at the cost of its bound's 32 taps whatever
    // the count (docs/PERFORMANCE.md).
    for (int i = 0; i < UV_TAPS; i++) {
        vec4 k = u_kernel[i];
        // A gap texel holds (0, 0), so its rgb and its coverage drop out
        // of the sums alike (the sources are read nearest).
        vec4 tap = texture2D(u_source, v_uv + k.y * uv_per_mm);
        sum += k.x * tap.rgb;
        weight += k.x * tap.a;
    }
    vec4 blurred = weight > 0.0 ? vec4(sum / weight, 1.0) : vec4(0.0);
#ifdef COMBINE
    vec4 e1 = texture2D(u_level1, v_uv);
    FRAG_COLOR = vec4(u_weight1.rgb * e1.rgb + u_weight2.rgb * blurred.rgb,
                      max(texture2D(u_level0, v_uv).a, e1.a));
#else
    FRAG_COLOR = blurred;
#endif
}
