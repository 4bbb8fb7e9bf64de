// Shared helpers of the skin shaders. Assembled after the version header and
// the model #defines (src/gpu/glsl.rs), before skin.frag's body.
//
// Guards here never change a result where the maths is defined: each returns
// exactly the unguarded expression on its defined domain and a stated limit
// outside it (docs/MODEL.md, "Guards").

// pow(x, p) is undefined for x < 0, and for x = 0 with p <= 0 (GLSL ES 1.00
// section 8.2). Outside x > 0 this returns 0, the limit for p > 0.
float pow_safe(float x, float p) {
    return x > 0.0 ? pow(x, p) : 0.0;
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

// IEC 61966-2-1 (sRGB) transfer functions, exact.
vec3 srgb_to_linear(vec3 c) {
    vec3 lo = c / 12.92;
    vec3 hi = pow_safe((c + 0.055) / 1.055, 2.4);
    return vec3(c.r <= 0.04045 ? lo.r : hi.r,
                c.g <= 0.04045 ? lo.g : hi.g,
                c.b <= 0.04045 ? lo.b : hi.b);
}
vec3 linear_to_srgb(vec3 c) {
    vec3 lo = c * 12.92;
    vec3 hi = 1.055 * pow_safe(c, 1.0 / 2.4) - 0.055;
    return vec3(c.r <= 0.0031308 ? lo.r : hi.r,
                c.g <= 0.0031308 ? lo.g : hi.g,
                c.b <= 0.0031308 ? lo.b : hi.b);
}
