// Shared helpers of the skin shaders. Assembled after the version header and
// the model #defines (src/shading/glsl.rs), before skin.frag's body.
//
// Guards here never change a result where the maths is defined: each returns
// exactly the unguarded expression on its defined domain and a stated limit
// outside it (docs/MODEL.md, "Guards").

// pow(x, p) is undefined for x < 0, and for x = 0 with p <= 0 (GLSL ES 1.00
// section 8.2). Outside x > 0 this returns the limit from x > 0: 0 for
// p > 0, and 1 for p = 0 (x^0 = 1; a specular power of 0 must light every
// direction alike, R.V = 0 included; no caller passes p < 0).
float pow_safe(float x, float p) {
    return x > 0.0 ? pow(x, p) : (p > 0.0 ? 0.0 : 1.0);
}
vec3 pow_safe(vec3 x, float p) {
    return vec3(pow_safe(x.r, p), pow_safe(x.g, p), pow_safe(x.b, p));
}

// normalize(0) is undefined (a division by zero). A vector too short to have
// a direction takes the fallback instead.
vec3 normalize_or(vec3 v, vec3 fallback) {
    float len2 = dot(v, v);
    return len2 > MIN_LENGTH_SQUARED ? v * inversesqrt(len2) : fallback;
}

// The half vector of unit L and V, normalize(L + V); vec3(0.0) where L is
// within 10 microradians of -V, where L + V has no direction (rounding alone
// picks one) and 0 gives the exact limits V.H = 0 and N.H = 0
// (docs/ACCURACY.md, "Guard: the half vector").
const float HALF_VECTOR_MIN_LENGTH_SQUARED = 1e-10;
vec3 half_vector(vec3 L, vec3 V) {
    vec3 s = L + V;
    float len2 = dot(s, s);
    return len2 > HALF_VECTOR_MIN_LENGTH_SQUARED ? s * inversesqrt(len2) : vec3(0.0);
}

// IEC 61966-2-1 (sRGB) transfer functions. The decode is exact. The encode
// is exact below the knee (12.92 c) and above it a fit of
// 1.055 c^(1/2.4) - 0.055 in c's square, fourth and eighth roots and c
// itself, exact at 1 and within 0.012 of an 8-bit step on (0.0031308, 1]
// (src/util/colour.rs linear_to_srgb_fit, tested there): three square roots
// instead of a pow (an exp2 of a log2 on llvmpipe) per channel. For c in
// [0, 1]: callers clamp first.
vec3 srgb_to_linear(vec3 c) {
    vec3 lo = c / 12.92;
    vec3 hi = pow_safe((c + 0.055) / 1.055, 2.4);
    return vec3(c.r <= 0.04045 ? lo.r : hi.r,
                c.g <= 0.04045 ? lo.g : hi.g,
                c.b <= 0.04045 ? lo.b : hi.b);
}
const vec4 SRGB_ENCODE_FIT = vec4(0.6426715, 0.71184194, -0.33677137, -0.017742071);
vec3 linear_to_srgb(vec3 c) {
    c = max(c, 0.0);
    vec3 r2 = sqrt(c);
    vec3 r4 = sqrt(r2);
    vec3 r8 = sqrt(r4);
    // The weights sum to 1 (the fit is exact at 1); min keeps the rounding
    // from passing it.
    vec3 hi = min(SRGB_ENCODE_FIT.x * r2 + SRGB_ENCODE_FIT.y * r4 + SRGB_ENCODE_FIT.z * r8
                  + SRGB_ENCODE_FIT.w * c, 1.0);
    vec3 lo = c * 12.92;
    return vec3(c.r <= 0.0031308 ? lo.r : hi.r,
                c.g <= 0.0031308 ? lo.g : hi.g,
                c.b <= 0.0031308 ? lo.b : hi.b);
}

// Schlick 1994, "An Inexpensive BRDF Model for Physically-based Rendering".
// F0 = ((n - 1) / (n + 1))^2 = 0.028 for skin, n = 1.4 (d'Eon and Luebke,
// GPU Gems 3 ch. 14). Used by the corrected model and the techniques beyond
// the paper (skin_physical.glsl).
const float F0_SKIN = 0.028;
float F_Schlick(float VoH) {
    // (1 - VoH)^5 by multiplication: pow is an exp2 of a log2 here.
    float m = 1.0 - clamp(VoH, 0.0, 1.0);
    float m2 = m * m;
    float f = m2 * m2 * m;
    return F0_SKIN + (1.0 - F0_SKIN) * f;
}
// Schlick's F averaged over the hemisphere, cosine-weighted:
// 2 * integral of F(mu) mu dmu = F0 + (1 - F0) / 21.
const float F_AVG = F0_SKIN + (1.0 - F0_SKIN) / 21.0;

// Maj's blend of the three painted layers: dermal (Cd), epidermal (Cs1) and
// sub-dermal (Cs2), 0.5 / 0.4 / 0.1 (src/shading/mod.rs holds the same).
const float W_DERMAL = 0.5;
const float W_EPIDERMAL = 0.4;
const float W_SUBDERMAL = 0.1;
vec3 skin_layers(vec3 Cd, vec3 Cs1, vec3 Cs2) {
    return W_DERMAL * Cd + W_EPIDERMAL * Cs1 + W_SUBDERMAL * Cs2;
}

// Blinn 1977, normalised by (n + 8) / 8pi (Akenine-Moller et al., Real-Time
// Rendering); the 1/pi cancels against the light colour, which is
// irradiance over pi.
float D_BlinnPhong(float NoH, float n) {
    return (n + 8.0) / 8.0 * pow_safe(NoH, n);
}

// The corrected model's specular lobe: Schlick's F at V.H times
// D_BlinnPhong times N.L. A Phong exponent p is a Blinn-Phong exponent of
// about 4p, so the paper's u_specular_power keeps its meaning.
float Fr_BlinnPhong(vec3 N, vec3 L, vec3 V, float NoL, float phong_power) {
    vec3 H = half_vector(L, V);
    float NoH = max(dot(N, H), 0.0);
    float VoH = max(dot(V, H), 0.0);
    return F_Schlick(VoH) * D_BlinnPhong(NoH, 4.0 * phong_power) * NoL;
}
