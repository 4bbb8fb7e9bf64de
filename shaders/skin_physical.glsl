// The skin terms of the techniques beyond the paper (docs/MODEL.md,
// "Beyond the paper"): the paper's three layers as one albedo, lit by a
// point light whose irradiance diffuses under the skin before it leaves.
//
//   albedo      A = skin_layers(Cd, Cs1, Cs2), exact sRGB decode, linear
//   irradiance  E = light * N.L * (1 - F(N.L)): what enters the skin
//   diffuse     A * (1 - F_AVG) * D[E]: D is how the light diffuses, chosen by
//               the including pass (identity, Penner's lookup, a screen-space
//               blur, or the CPU reference's surface convolution). The
//               albedo multiplies after diffusion ("post-scatter"), so the
//               painted detail stays sharp.
//   specular    normalised Blinn-Phong (the corrected model) or Kelemen and
//               Szirmay-Kalos with Beckmann's distribution
//   translucency  light through thin parts, after Jimenez et al. 2010
//
// All in linear units with the light colour as irradiance over pi (the
// corrected model's convention); lengths in millimetres.
//
// Parameters (uniforms):
//   u_light_color   linear light colour times its intensity, >= 0 (HDR: may
//                   exceed 1)
//   u_ambient       ambient light, linear, [0, 1]
//   u_specular_power  the paper's Phong exponent; Blinn-Phong uses 4x it
//   u_terms         1 keeps, 0 removes: (ambient, diffuse, specular, noise)
//
// Parts compiled in or out (src/shading/glsl.rs Features), each #defined
// true or false and read through the functions below, which the compiler
// folds to constants: light through thin parts; Kelemen's lobe instead of
// Blinn-Phong; the tissue's thickness from the light's depth map instead of
// the head's thickness map; shadows from the light's depth map.

uniform vec4 u_ambient;
uniform vec4 u_light_color;
uniform float u_specular_power;
uniform vec4 u_terms;

bool translucency_on() { return FEATURE_TRANSLUCENCY; }
bool kelemen_on() { return FEATURE_KELEMEN; }
bool depth_map_on() { return FEATURE_DEPTH_MAP; }
bool shadows_on() { return FEATURE_SHADOWS; }

// d'Eon and Luebke's skin specular (GPU Gems 3, ch. 14, section 14.3):
// roughness m = 0.3 and intensity rho_s = 0.18, their values for a whole
// face.
const float KELEMEN_ROUGHNESS = 0.3;
const float KELEMEN_RHO_S = 0.18;
// Jimenez et al. 2010: the transmitted light wraps 0.3 past the terminator
// (E = saturate(0.3 + dot(-N, L)), as their shader clamps it to [0, 1]), so
// back light reaches rims it grazes.
const float TRANSLUCENCY_WRAP = 0.3;
// With the light's depth map: the range of -N.L over which the term fades
// in past the terminator, and the depth difference (mm) below which tissue
// counts as none (a surface read at a slant in its own texel, 0.5-1 mm
// wide, can seem up to that much behind itself; an ear is 2-5 mm thick, so
// a larger bias would turn its red white).
const vec2 DEPTH_MAP_FADE = vec2(0.25, 0.6);
const float DEPTH_MAP_BIAS_MM = 0.5;
// The thickness where the light met no surface: far past what transmits.
const float NO_TISSUE_MM = 1.0e4;

// The light's depth map holds window depths: a 16-bit depth target cleared
// to the far plane, 1 (src/gpu/frame.rs DEPTH_MAP_CLEAR). `range` is its
// planes (src/scene/shadow.rs LightView::depth_range): x near * far, y far -
// near, z far, mm. Along a ray from the light, distance runs mm_per_view mm
// per mm of the light's view depth (the point's distance over its clip w).

// The distance, mm, from the light to the first surface at a texel of
// window depth `depth`: the perspective's z / w inverted, times the ray's
// slant; 0 where the light met no surface.
float first_surface_mm(float depth, float mm_per_view, vec4 range) {
    return depth < 1.0 ? mm_per_view * range.x / (range.z - depth * range.y) : 0.0;
}

// The window depth of a point z_mm from the light on the same ray: the
// inverse, so that the shadow test compares its texels as they are stored.
float depth_of(float z_mm, float mm_per_view, vec4 range) {
    return (range.z - range.x * mm_per_view / z_mm) / range.y;
}

// The tissue the light crossed, mm, from one texel of its depth map
// (Jimenez et al. 2010, sec. 3): z_mm, this point's distance to the light,
// less first_mm, the distance to the first surface the light meets
// (first_surface_mm), less DEPTH_MAP_BIAS_MM. Where the light met no
// surface (first_mm 0) it transmits nothing.
float thickness_through(float first_mm, float z_mm) {
    return first_mm > 0.0 ? max(z_mm - first_mm - DEPTH_MAP_BIAS_MM, 0.0) : NO_TISSUE_MM;
}

// The shadow test's bias, mm, so that the head does not shadow itself in
// acne: a depth-map texel spans about 0.5-1 mm (DEPTH_MAP_SIZE over the
// head's bounding sphere), so a surface lit at N.L (NgoL, geometric) can
// read up to a texel times tan(angle) nearer than itself, and the smooth
// normal can face the light where the polygons do not. The slope term is capped where the
// light grazes, so that a real occluder close behind still shadows.
const float SHADOW_BIAS_MM = 1.0;
const float SHADOW_SLOPE_MM = 1.0;
const float SHADOW_SLOPE_MAX = 8.0;
float shadow_bias_mm(float NgoL) {
    float c = clamp(NgoL, 1e-3, 1.0);
    float tan_angle = sqrt(1.0 - c * c) / c;
    return SHADOW_BIAS_MM + SHADOW_SLOPE_MM * min(tan_angle, SHADOW_SLOPE_MAX);
}

// One texel of the percentage-closer test, in window depths: lit where the
// first surface is not nearer than the point. A texel the light crossed
// without meeting a surface holds the far plane, which no point of the
// head is behind, so it is lit.
float lit(float first_depth, float z_depth) {
    return z_depth <= first_depth ? 1.0 : 0.0;
}

// The irradiance that enters the skin: Lambert through Schlick's
// transmission (1 - F(N.L)), as the corrected model.
vec3 skin_irradiance(float NoL) {
    float mu = max(NoL, 0.0);
    return u_light_color.rgb * (mu * (1.0 - F_Schlick(mu)));
}

// Below this e^-x is 0 in f32 (e^-87 = 1.6e-38, the smallest normal float).
const float EXP_UNDERFLOW = 87.0;

// Beckmann 1963's distribution, as d'Eon and Luebke's PHBeckmann: evaluated
// here rather than looked up (their 2007 texture saved an exp and a divide;
// on this sample's renderers a fetch costs more than both). 0 where the
// exponential underflows, N.H^2 < 1 / (1 + EXP_UNDERFLOW m^2): there tan^2 /
// m^2 passes EXP_UNDERFLOW, and as N.H^2 flushes to 0 the quotient would be
// 0 / 0.
float D_Beckmann(float NoH, float m) {
    float c2 = NoH * NoH;
    if (NoH <= 0.0 || c2 * (1.0 + EXP_UNDERFLOW * m * m) < 1.0) {
        return 0.0;
    }
    float tan2 = (1.0 - c2) / c2;
    return exp(-tan2 / (m * m)) / (m * m * c2 * c2);
}

// Kelemen and Szirmay-Kalos 2001, "A Microfacet Based Coupled Specular-Matte
// BRDF Model with Importance Sampling", in d'Eon and Luebke's form (GPU Gems
// 3, listing 14-7): rho_s * D * F / dot(h, h) * N.L with h = L + V
// unnormalised, F = Schlick at H.V.
float Fr_Kelemen(vec3 N, vec3 L, vec3 V, float NoL) {
    if (NoL <= 0.0) {
        return 0.0;
    }
    vec3 h = L + V;
    float hh = dot(h, h);
    if (hh <= HALF_VECTOR_MIN_LENGTH_SQUARED) {
        return 0.0;
    }
    vec3 H = h * inversesqrt(hh);
    float F = F_Schlick(dot(H, V));
    return KELEMEN_RHO_S * D_Beckmann(dot(N, H), KELEMEN_ROUGHNESS) * F / hh * NoL;
}

// The specular term with the noise of the paper's shader, divided by its
// mean so it varies the lobe without changing its energy.
vec3 skin_specular(vec3 N, vec3 L, vec3 V, float Cnoise) {
    float NoL = max(dot(N, L), 0.0);
    float lobe = kelemen_on() ? Fr_Kelemen(N, L, V, NoL)
                              : Fr_BlinnPhong(N, L, V, NoL, u_specular_power);
    return u_light_color.rgb * (lobe * Cnoise / NOISE_MEAN);
}

// d'Eon and Luebke's six-Gaussian profile as transmittance through d mm,
// T(d) = sum w_i exp(-d^2 / 2 v_i), after Jimenez et al. 2010 with the
// profile's own variance convention (src/shading/profile.rs transmittance()
// says why): PROFILE_W0..5 (per-channel weights) and PROFILE_V0..5
// (variances, mm^2) are #defines written from src/shading/profile.rs, so the
// GPU and the CPU share one table. Red reaches farthest.
vec3 transmittance(float d) {
    float d2 = 0.5 * d * d;
    return PROFILE_W0 * exp(-d2 / PROFILE_V0) + PROFILE_W1 * exp(-d2 / PROFILE_V1)
         + PROFILE_W2 * exp(-d2 / PROFILE_V2) + PROFILE_W3 * exp(-d2 / PROFILE_V3)
         + PROFILE_W4 * exp(-d2 / PROFILE_V4) + PROFILE_W5 * exp(-d2 / PROFILE_V5);
}

// Jimenez, Whelan, Sundstedt and Gutierrez 2010, "Real-Time Realistic Skin
// Translucency" (IEEE CG&A): the light that crossed d mm of tissue from the
// lit side, seen on the other. NgoL: the geometric (not normal-mapped)
// normal against L, negative where the light is behind the surface.
//   depth_map  false for a thickness map: the light wraps TRANSLUCENCY_WRAP
//         past the terminator. true for the light's depth map: there a surface
//         the light grazes is the first surface, and the map's 0.5-1 mm
//         texels leave its thickness there as noise of a few mm, which
//         showed as bright streaks along the terminator; so no wrap, and
//         the term fades in over DEPTH_MAP_FADE of -N.L (by eye on the Lee
//         Perry-Smith scan: streaks gone, back-lit ears still lit).
// The wrap is its own function so that a caller can skip the thickness
// (a fetch) and the transmittance (six exponentials) where it is 0.
float translucency_wrap(float NgoL, bool depth_map) {
    return depth_map ? smoothstep(DEPTH_MAP_FADE.x, DEPTH_MAP_FADE.y, -NgoL)
                     : clamp(TRANSLUCENCY_WRAP - NgoL, 0.0, 1.0);
}
vec3 skin_translucency(float wrap, float d_mm) {
    return u_light_color.rgb * transmittance(d_mm) * wrap;
}
