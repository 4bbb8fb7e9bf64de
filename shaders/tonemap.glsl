// The display curve of the HDR pipeline, shared by its tone-mapping pass
// (tonemap.frag) and by the head passes that tone map their own output
// (skin_physical.frag: where nothing reads the linear image in between, a
// float target and a pass over it change nothing but the fp16 rounding).
//
// TONEMAP_ACES  Narkowicz 2015, "ACES Filmic Tone Mapping Curve": a fit of
//               the ACES RRT + ODT tone curve, per channel (src/shading/technique.rs
//               aces_fitted() is the CPU mirror). Without it the exposed
//               colour is clamped to [0, 1].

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

// Exposed linear colour to [0, 1], before the display encoding.
vec3 display_curve(vec3 exposed) {
#ifdef TONEMAP_ACES
    return aces_fitted(exposed);
#else
    return clamp(exposed, 0.0, 1.0);
#endif
}
