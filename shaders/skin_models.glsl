// The skin shading models: shade() for each, chosen by #define at pipeline
// creation (src/gpu/programs/skin.rs), so each pipeline carries only its own maths.
// skin.frag calls it for the head; any other pass that needs the exact same
// maths (the accuracy probe) includes this file and calls it too:
//
//   MODEL_PAPER      Maj, "Real-time skin shader in GLSL": the equations as
//                    printed, with the constants of the author's published
//                    shader where the paper is silent. Kept faithful on
//                    purpose, quirks included (docs/MODEL.md lists them).
//   MODEL_CORRECTED  the same layers and textures made physically sane: N.L
//                    in the diffuse, Schlick Fresnel with F0 = 0.028,
//                    a normalised Blinn-Phong lobe, sRGB (skin_common.glsl).
//
// shade(N, L, V, Cd, Cs1, Cs2, Cnoise): unit vectors in one space (tangent
// space in skin.frag), the three layers already decoded to linear, and the
// noise value; returns linear colour. decode() and encode() are the model's
// transfer functions.
//
// Parameters (uniforms), each in [0, 1] unless said:
//   u_ambient, u_diffuse, u_specular  the paper's fvAmbient, fvDiffuse,
//                    fvSpecular material colours
//   u_light_color    linear light colour; may exceed 1 in an HDR pipeline
//   u_specular_power the paper's fSpecularPower, Phong exponent, [0, 1e4]
//   u_terms          1 keeps, 0 removes: (ambient, diffuse, specular, noise)
//
// Notation after Filament's brdf.fs: NoL = dot(N, L), NoV, RoV, NoH, VoH;
// F_ a Fresnel term, D_ a distribution, Fr_ a whole specular lobe.
//
// Permutation switches (#define at pipeline creation, src/shading/glsl.rs; none set
// gives the full shader): NO_AMBIENT compiles the ambient term out (a scene
// with ambient zero); LIGHT_COLOR_FIXED, defined as a vec3 literal, replaces
// u_light_color; SPECULAR_EARLY_OUT skips the specularity where N.L <= 0,
// where it is exactly zero; BAKED_LAYERS adds shade_baked() for textures
// baked at load (src/shading/bake.rs).

uniform vec4 u_ambient;
uniform vec4 u_diffuse;
uniform vec4 u_specular;
uniform vec4 u_light_color;
uniform float u_specular_power;
uniform vec4 u_terms;

// The scatter layers are fetched at uv + noise / 512 (the author's shader).
const float JITTER_SCALE = 1.0 / 512.0;

#ifdef MODEL_PAPER
// Maj's Fresnel factor, from the author's shader: 0.10 + 0.25 (1 + V.N)^1.3.
// It peaks face-on (V.N = 1), the reverse of Fresnel's law; kept as printed.
float F_Paper(float VoN) {
    return 0.10 + 0.25 * pow_safe(1.0 + VoN, 1.3);
}

// Maj's colour decode: pow(c, 2.2) on every colour texture.
vec3 decode(vec3 c) { return pow_safe(c, 2.2); }
vec3 encode(vec3 c) { return pow_safe(clamp(c, 0.0, 1.0), 1.0 / 2.2); }

// Maj, "Real-time skin shader in GLSL": ambient, diffuse, specular and
// specularity terms, each as printed.
vec3 shade(vec3 N, vec3 L, vec3 V, vec3 Cd, vec3 Cs1, vec3 Cs2, float Cnoise) {
    float NoL = max(dot(N, L), 0.0);
    vec3 R = normalize_or(2.0 * N * NoL - L, N);
    float RoV = max(dot(R, V), 0.0);
    float F = F_Paper(dot(V, N));
    float lum = dot(Cd, vec3(0.33, 0.59, 0.11));
    vec3 layers = skin_layers(Cd, Cs1, Cs2);
#ifdef LIGHT_COLOR_FIXED
    vec3 light_rgb = LIGHT_COLOR_FIXED;
#else
    vec3 light_rgb = u_light_color.rgb;
#endif

#ifdef NO_AMBIENT
    vec3 ambient = vec3(0.0);
#else
    vec3 ambient = layers * F * u_ambient.rgb;
#endif
    // No N.L: the paper's diffuse does not follow the light.
    vec3 diffuse = layers * F * u_diffuse.rgb * light_rgb
                 * mix(vec3(1.0), Cd * lum, 0.1);
#ifdef SPECULAR_EARLY_OUT
    // Where N.L is 0 the specularity is exactly 0: skip its pow.
    vec3 specularity = vec3(0.0);
    if (NoL > 0.0) {
        specularity = u_specular.rgb * pow_safe(RoV, u_specular_power) * NoL * Cnoise;
    }
#else
    vec3 specularity = u_specular.rgb * pow_safe(RoV, u_specular_power) * NoL * Cnoise;
#endif
    vec3 specular = W_DERMAL * Cd * u_specular.rgb
                  + (W_EPIDERMAL * Cs1 + W_SUBDERMAL * Cs2) * F * u_specular.rgb
                  + specularity;
    // specularity is counted twice, inside specular and again here: as printed.
    return u_terms.x * ambient + u_terms.y * diffuse
         + u_terms.z * (specular + specularity);
}

#ifdef BAKED_LAYERS
// shade() with every term on, regrouped so that what does not depend on the
// view or the light is baked into two textures at load (src/shading/bake.rs):
//   K = layers * (u_ambient + u_diffuse * light * mix(1, Cd * lum, 0.1))
//       + u_specular * (W_EPIDERMAL * Cs1 + W_SUBDERMAL * Cs2)
//   Z = W_DERMAL * Cd * u_specular
// so shade() = F * K + Z + 2 * specularity, the same sum in another order.
// Valid only for the material and light colour baked in, all terms on.

// Below this the lobe moves the output by under 1/4 LSB even in the darkest
// lit skin (2 u_specular * lobe * |Cnoise - mean| < 1/4096 in linear).
const float LOBE_NEGLIGIBLE = 1.0 / 2048.0;

// The paper's specularity without its material colour and noise:
// pow(R.V, n) N.L, exactly 0 where N.L <= 0 (then skipped). R needs no
// normalising: reflecting a unit L about a unit N keeps its length.
float Fr_Paper(vec3 N, vec3 L, vec3 V) {
    float NoL = max(dot(N, L), 0.0);
    if (NoL <= 0.0) {
        return 0.0;
    }
    vec3 R = 2.0 * N * NoL - L;
    return pow_safe(max(dot(R, V), 0.0), u_specular_power) * NoL;
}

// Maj's shade() on the baked K and Z (above); the specularity counted twice
// as printed.
vec3 shade_baked(vec3 N, vec3 V, vec3 K, vec3 Z, float lobe, float Cnoise) {
    float F = F_Paper(dot(V, N));
    return F * K + Z + 2.0 * u_specular.rgb * (lobe * Cnoise);
}
#endif
#endif

#ifdef MODEL_CORRECTED
vec3 decode(vec3 c) { return srgb_to_linear(c); }
vec3 encode(vec3 c) { return linear_to_srgb(clamp(c, 0.0, 1.0)); }

// The paper's layers lit by a Lambert diffuse and the normalised
// Blinn-Phong lobe (skin_common.glsl Fr_BlinnPhong). The light colour is
// irradiance over pi, the common real-time convention, so the 1/pi of both
// lobes cancels.
vec3 shade(vec3 N, vec3 L, vec3 V, vec3 Cd, vec3 Cs1, vec3 Cs2, float Cnoise) {
    float NoL = max(dot(N, L), 0.0);
    vec3 albedo = skin_layers(Cd, Cs1, Cs2);

    // What Fresnel reflects at the surface does not enter it: the light
    // goes in through (1 - F(N.L)); it comes out, and the ambient goes in,
    // through (1 - F_AVG), Schlick's mean over the hemisphere. A per-view
    // (1 - F(N.V)) would reach 0 at the silhouette and draw it black.
    vec3 ambient = albedo * u_ambient.rgb * (1.0 - F_AVG);
    vec3 diffuse = albedo * u_light_color.rgb * NoL * (1.0 - F_Schlick(NoL)) * (1.0 - F_AVG);
    // The noise is divided by its mean so it varies the lobe, not its energy.
    float noise = Cnoise / NOISE_MEAN;
    vec3 specular = u_light_color.rgb * (Fr_BlinnPhong(N, L, V, NoL, u_specular_power) * noise);
    return u_terms.x * ambient + u_terms.y * diffuse + u_terms.z * specular;
}
#endif
