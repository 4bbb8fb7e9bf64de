// Separable subsurface scattering, after Jimenez, Zsolnai, Jarabo, Freude,
// Auzinger, Wu, von der Pahlen, Wimmer and Gutierrez 2015, "Separable
// Subsurface Scattering" (Computer Graphics Forum): the skin's profile
// applied as two 1-D blurs of the irradiance in screen space, one along x,
// one along y, before anything is tone mapped (the blur sums linear light;
// tone mapping first would blur the curve, not the light).
//
// Input u_source: rgb = irradiance (linear), a = view depth in mm, 0 where
// no skin was drawn (the background). The kernel (src/shading/profile.rs
// kernel(), odd) comes as u_kernel[i] = (rgb weight, offset in mm), u_step.z
// taps of it; each channel's weights sum to 1, so a flat region keeps its
// value.
//
// Parameters:
//   u_step      xy: the blur's direction, (1, 0) or (0, 1); z: the taps
//   u_scale     x: the fraction of the view's height one mm spans at a
//               depth of 1 mm (1 / (2 tan(fov_y / 2))), divided by depth in
//               the shader; y: the viewport's aspect (width / height)
//
// Following the surface, as Jimenez et al. 2015 do: a tap whose depth
// differs from the centre's gives way to the centre's colour in proportion
// to the difference, fully at SSS_FOLLOW_SURFACE_MM (the kernel's reach;
// src/shading/technique.rs sss_follow_surface() is the CPU mirror). A
// silhouette's step takes the tap out; on a slanted surface the far taps,
// which lie farther along the surface than on the screen, count less; a step
// of a few mm (an eyelid over the eye) is caught in part.
//
// What it fakes: the kernel lies flat in the screen and is separable, which
// is exact for one Gaussian but not for the profile's sum of six
// (docs/MODEL.md, "sss"); the depth weight keeps light from bleeding across
// silhouettes and onto the background, not around corners.

// Alpha below this is no surface: the depth of anything drawn is at least
// the near plane's 10 mm (src/scene/camera.rs), and the background is cleared to 0.
const float NO_SURFACE = 0.5;

uniform sampler2D u_source;
uniform vec4 u_step;
uniform vec4 u_scale;
uniform vec4 u_kernel[SSS_MAX_SAMPLES];

IN vec2 v_uv;

void main() {
    vec4 centre = texture2D(u_source, v_uv);
    if (centre.a < NO_SURFACE) {
        FRAG_COLOR = centre;
        return;
    }
    // Millimetres to uv along the blur's direction at this pixel's depth.
    float v_per_mm = u_scale.x / centre.a;
    vec2 uv_per_mm = u_step.xy * vec2(v_per_mm / u_scale.y, v_per_mm);
    vec3 sum = vec3(0.0);
    // A loop the compiler keeps (the count is a uniform): unrolled, the
    // fetches' code outgrew llvmpipe's instruction cache (docs/PERFORMANCE.md).
    for (int i = 0; i < SSS_MAX_SAMPLES; i++) {
        if (float(i) >= u_step.z) {
            break;
        }
        vec4 k = u_kernel[i];
        vec4 tap = texture2D(u_source, v_uv + k.w * uv_per_mm);
        // Off the surface (background) the centre stands in; across a depth
        // difference, partly (above): what the kernel reaches there neither
        // bleeds in nor goes dark.
        float off = tap.a < NO_SURFACE ? 1.0
                  : clamp(abs(tap.a - centre.a) / SSS_FOLLOW_SURFACE_MM, 0.0, 1.0);
        sum += k.rgb * mix(tap.rgb, centre.rgb, off);
    }
    FRAG_COLOR = vec4(sum, centre.a);
}
