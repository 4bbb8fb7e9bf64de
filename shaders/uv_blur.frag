// Texture-space diffusion's blurs, after d'Eon and Luebke 2007, "Advanced
// Techniques for Realistic Real-Time Skin Rendering" (GPU Gems 3, ch. 14):
// the irradiance drawn in UV space (skin_physical.frag PASS_UV_IRRADIANCE)
// blurred by the profile's two widest Gaussians, each a separable 2-D
// Gaussian, both in one pair of 1-D passes over one grid of taps. Those two
// weigh in red only (0.358 and 0.078; green 0.004 and 0, blue nothing), so
// the first pass writes, per level, red's sum and the coverage's sum into
// one RGBA target, and the second (COMBINE) divides each level by its
// coverage and sums them with the profile's weights into the wide part of
// D[E] (red; alpha 1 where the wider level reached the head), which the
// head pass reads at its texture coordinates
// (DIFFUSE_TEXTURE); the Gaussians narrower than half a texel, and green
// and blue, it takes from its own pixel's E (skin_physical.frag u_local).
//
// Inputs:
//   u_source    first pass: the irradiance, rgb linear, a 1 where the head
//               covers the texel, (0, 0, 0, 0) in the gaps between UV
//               islands; COMBINE: the first pass's output (level 1's red
//               sum, its coverage sum, level 2's red sum, its coverage sum)
//   u_stretch   mm of surface per unit of u (rg) and of v (ba), each a
//               16-bit fixed-point log2 (src/gpu/programs/texture_space.rs)
//   u_kernel[i] (level 1's weight, offset in mm, level 2's weight, 0) per
//               tap, UV_TAPS of them (a constant of the pipeline)
//   u_step      xy: the pass's direction, (1, 0) or (0, 1)
//   u_weights   COMBINE: the two levels' weights in red
//
// What it fakes: neighbours in the UV layout are neighbours on the surface
// only inside an island. Taps in a gap are left out and the rest
// renormalised over both passes (a normalised convolution: the sums carry
// the coverage until the end), which also fills the gaps next to an island
// with its values, so bilinear lookups at an island's edge read no black;
// an island closer than the kernel's reach to another one takes some of its
// light across the gap.

uniform sampler2D u_source;
uniform sampler2D u_stretch;
uniform vec4 u_step;
uniform vec4 u_kernel[UV_MAX_TAPS];
uniform vec4 u_weights;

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
    // (level 1's red, its coverage, level 2's red, its coverage), summed.
    vec4 sum = vec4(0.0);
    // The count is the pipeline's constant, not a uniform: llvmpipe ran a
    // loop that a uniform ends at the cost of its bound's 32 taps whatever
    // the count (docs/PERFORMANCE.md).
    for (int i = 0; i < UV_TAPS; i++) {
        vec4 k = u_kernel[i];
        // Sources are read nearest; a gap texel holds zeros, so it drops
        // out of every sum.
        vec4 tap = texture2D(u_source, v_uv + k.y * uv_per_mm);
#ifdef COMBINE
        sum += k.xxzz * tap;
#else
        sum += k.xxzz * tap.rara;
#endif
    }
#ifdef COMBINE
    float level1 = sum.y > 0.0 ? sum.x / sum.y : 0.0;
    float level2 = sum.w > 0.0 ? sum.z / sum.w : 0.0;
    FRAG_COLOR = vec4(u_weights.x * level1 + u_weights.y * level2, 0.0, 0.0,
                      sum.w > 0.0 ? 1.0 : 0.0);
#else
    FRAG_COLOR = sum;
#endif
}
