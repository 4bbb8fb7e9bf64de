// The head for the techniques beyond the paper (skin_physical.glsl has the
// model): one fragment stage, its pass and its diffusion chosen by #define at
// pipeline creation (src/shading/glsl.rs, src/gpu/programs/physical.rs).
//
//   PASS_IRRADIANCE   screen-space scattering's first pass: the irradiance
//                     E into rgb, the view depth in mm into alpha (a float
//                     target), for the blur (sss_blur.frag) to spread
//   PASS_UV_IRRADIANCE  texture-space diffusion's first pass, a full-screen
//                     quad over the UV map (post.vert): E into rgb, 1 into
//                     alpha where the head covers the texel, for the UV
//                     blur (uv_blur.frag) to spread; the surface at each
//                     texel from the maps uv_geometry.frag baked
//                     (u_geometry_*), so the mesh is not drawn again
//   otherwise         the shaded head, with D[E] from
//     DIFFUSE_LOCAL          E itself: no diffusion (the corrected model's
//                            diffuse, without the paper's jitter)
//     DIFFUSE_PREINTEGRATED  Penner's lookup of N.L and curvature, u_lut
//     DIFFUSE_SCREEN         the blurred irradiance under this pixel,
//                            u_irradiance (the blur's output)
//     DIFFUSE_TEXTURE        a diffused irradiance map in UV space,
//                            u_irradiance (texture-space diffusion's, or
//                            the CPU reference's, src/shading/diffusion.rs)
//   OUTPUT_LINEAR     linear colour for a float target; otherwise the
//                     display's: exposed by u_exposure.x, through
//                     tonemap.glsl's curve (ACES with TONEMAP_ACES, else a
//                     clamp) and sRGB-encoded, the HDR pipeline's tone
//                     mapping done in this pass (no pass reads the linear
//                     image between the head and the display)
//
// Inputs from skin.vert, tangent space: v_light_ts, v_view_ts (unnormalised);
// v_curvature in 1/mm (src/assets/mesh/curvature.rs);
// v_light_clip and v_light_mm, the point in the depth map's clip space and
// its distance to the light (skin.vert LIGHT_SPACE). From post.vert
// (PASS_UV_IRRADIANCE): v_uv alone.

uniform sampler2D u_albedo;     // the three layers' blend, linear, stored as
                                // sqrt (src/shading/bake.rs albedo())
uniform sampler2D u_normal_map;
uniform sampler2D u_noise;
uniform sampler2D u_thickness;  // R: thickness, 1.0 = THICKNESS_MM_AT_ONE
uniform sampler2D u_lut;        // Penner's table (src/shading/preintegrated.rs)
uniform sampler2D u_irradiance; // blurred irradiance: screen or UV space
uniform sampler2D u_depth_map;  // the light's depth map: window depth of the
                                // first surface, 1 where none
                                // (src/scene/shadow.rs)
uniform vec4 u_viewport;        // xy: 1 / the target's size in pixels
uniform vec4 u_exposure;        // x: the factor on linear colour before the
                                // display curve: 2^EV with HDR, else 1
uniform vec4 u_local;           // rgb: the share of D[E] that DIFFUSE_TEXTURE
                                // takes from this pixel's own E: the
                                // profile's Gaussians narrower than the
                                // diffusion map's texels (texture-space
                                // diffusion); 0 for a complete map
uniform mat4 u_light_view_proj; // the depth map's projection (src/scene/shadow.rs)
uniform vec4 u_depth_range;     // its planes (skin_physical.glsl first_surface_mm)
uniform vec3 u_light_pos;       // mm, as in skin.vert

IN vec2 v_uv;
#ifdef PASS_UV_IRRADIANCE
uniform sampler2D u_geometry_position; // world mm; a: 1 where covered
uniform sampler2D u_geometry_normal;   // normal-mapped, world space
uniform sampler2D u_geometry_face;     // the interpolated vertex normal
#else
IN vec3 v_light_ts;
IN vec3 v_view_ts;
IN float v_curvature;
IN vec4 v_light_clip;
IN float v_light_mm;
#endif

#ifdef DIFFUSE_PREINTEGRATED
// Penner and Borshukov 2011, "Pre-Integrated Skin Shading" (GPU Pro 2): the
// diffuse falloff of a ring of radius 1/curvature lit at N.L, integrated
// over the skin's profile at build time (src/shading/preintegrated.rs, which
// has the table's layout). The table holds sqrt of the value (the shadows
// need the precision), so it is squared here. Its first and last texel
// centres are N.L = -1 and 1, curvature 0 and PREINTEGRATED_KAPPA_MAX (1/mm).
vec3 preintegrated(float NoL, float curvature) {
    vec2 t = vec2(clamp(NoL, -1.0, 1.0) * 0.5 + 0.5,
                  clamp(curvature / PREINTEGRATED_KAPPA_MAX, 0.0, 1.0));
    vec2 at = (0.5 + (PREINTEGRATED_SIZE - 1.0) * t) / PREINTEGRATED_SIZE;
    vec3 s = texture2D(u_lut, at).rgb;
    return u_light_color.rgb * (s * s);
}
#endif

// Where a point falls in the light's depth map (uv), how far it is from the
// light (z, mm), and the mm of that distance per mm of the light's view
// depth along its ray (w), from its clip position there and that distance.
vec4 in_depth_map(vec4 clip, float light_mm) {
    return vec4(clip.xy / clip.w * 0.5 + 0.5, light_mm, light_mm / clip.w);
}

// The tissue the light crossed to reach this point (p: in_depth_map), mm:
// from the head's thickness map, or (depth_map_on(), a head without one)
// from the light's depth map: this point's distance to the light less the
// distance to the first surface the light meets on its way (Jimenez et al.
// 2010, sec. 3; skin_physical.glsl thickness_through, which says what a
// texel without a surface gives).
float thickness_mm(vec4 p) {
    if (depth_map_on()) {
        float first_mm = first_surface_mm(texture2D(u_depth_map, p.xy).r, p.w, u_depth_range);
        return thickness_through(first_mm, p.z);
    }
    return texture2D(u_thickness, v_uv).r * THICKNESS_MM_AT_ONE;
}

// How much of the light reaches this point: percentage-closer filtering
// (Reeves, Salesin and Cook 1987, "Rendering Antialiased Shadows with Depth
// Maps") of the light's depth map over the 2 x 2 texels around it, each lit
// where its first surface is not nearer the light than this point, less the
// bias (skin_physical.glsl shadow_bias_mm), blended bilinearly. The point
// is turned into a window depth once, so the texels are compared as stored.
float light_visibility(float NgoL, vec4 p) {
    if (!shadows_on() || NgoL <= 0.0) {
        // Facing away the surface shades itself; the lobes are 0 there.
        return 1.0;
    }
    float z = depth_of(p.z - shadow_bias_mm(NgoL), p.w, u_depth_range);
    vec2 texel = p.xy * DEPTH_MAP_SIZE - 0.5;
    vec2 base = floor(texel);
    vec2 f = texel - base;
    vec2 at = (base + 0.5) / DEPTH_MAP_SIZE;
    vec2 step = vec2(1.0 / DEPTH_MAP_SIZE, 0.0);
    float s00 = lit(texture2D(u_depth_map, at).r, z);
    float s10 = lit(texture2D(u_depth_map, at + step.xy).r, z);
    float s01 = lit(texture2D(u_depth_map, at + step.yx).r, z);
    float s11 = lit(texture2D(u_depth_map, at + step.xx).r, z);
    return mix(mix(s00, s10, f.x), mix(s01, s11, f.x), f.y);
}

#ifdef PASS_UV_IRRADIANCE
// The same E as the head pass's, in world space: the texel's surface from
// the baked maps (the frame the head pass works in is a rotation of it).
void main() {
    vec4 P = texture2D(u_geometry_position, v_uv);
    if (P.a < 0.5) {
        FRAG_COLOR = vec4(0.0);
        return;
    }
    vec3 N = texture2D(u_geometry_normal, v_uv).xyz;
    vec3 Ng = texture2D(u_geometry_face, v_uv).xyz;
    vec3 L = normalize_or(u_light_pos - P.xyz, N);
    vec4 clip = u_light_view_proj * vec4(P.xyz, 1.0);
    vec4 p = in_depth_map(clip, distance(u_light_pos, P.xyz));
    float visible = light_visibility(dot(Ng, L), p);
    FRAG_COLOR = vec4(u_terms.y * visible * skin_irradiance(dot(N, L)), 1.0);
}
#else
// The normal-mapped normal, and L from the interpolated light vector.
vec3 surface_normal() {
    return normalize_or(texture2D(u_normal_map, v_uv).xyz * 2.0 - 1.0, vec3(0.0, 0.0, 1.0));
}

void main() {
    vec3 N = surface_normal();
    vec3 L = normalize_or(v_light_ts, N);
    float NoL = dot(N, L);
    // The geometric normal is z in tangent space.
    float NgoL = normalize_or(v_light_ts, vec3(0.0, 0.0, 1.0)).z;
    // Projected per vertex: the projection is linear in homogeneous
    // coordinates, so the divide here makes the interpolated position
    // exact; the interpolated distance is off by under 0.002 mm across a
    // 2 mm triangle 400 mm from the light (h^2 / 8r), against a 1 mm bias.
    // Per pixel the projection cost about 1.4 ms a frame on llvmpipe.
    vec4 p = in_depth_map(v_light_clip, v_light_mm);
    float visible = light_visibility(NgoL, p);

#if defined(PASS_IRRADIANCE)
    // gl_FragCoord.w is 1 / clip w, and clip w is the view depth.
    FRAG_COLOR = vec4(u_terms.y * visible * skin_irradiance(NoL), 1.0 / gl_FragCoord.w);
#else
    vec3 V = normalize_or(v_view_ts, N);
    vec3 A = texture2D(u_albedo, v_uv).rgb;
    A *= A;
    float Cnoise = mix(NOISE_MEAN, texture2D(u_noise, v_uv * NOISE_TILING).w, u_terms.w);

#if defined(DIFFUSE_PREINTEGRATED)
    vec3 DE = u_terms.y * visible * preintegrated(NoL, v_curvature);
#elif defined(DIFFUSE_SCREEN)
    vec3 DE = texture2D(u_irradiance, gl_FragCoord.xy * u_viewport.xy).rgb;
#elif defined(DIFFUSE_TEXTURE)
    vec3 DE = u_terms.y * (texture2D(u_irradiance, v_uv).rgb
                           + u_local.rgb * visible * skin_irradiance(NoL));
#else
    vec3 DE = u_terms.y * visible * skin_irradiance(NoL);
#endif
    vec3 through = vec3(0.0);
    float wrap = translucency_on() ? translucency_wrap(NgoL, depth_map_on()) : 0.0;
    if (depth_map_on()) {
        // The depth map has no mipmaps, so its fetch may sit in a branch:
        // a GPU skips the thickness and the transmittance's six
        // exponentials where a group of pixels all face the light (wrap 0);
        // llvmpipe runs both sides under a mask and skips nothing.
        if (wrap > 0.0) {
            through = skin_translucency(wrap, thickness_mm(p));
        }
    } else if (translucency_on()) {
        through = skin_translucency(wrap, thickness_mm(p));
    }

    vec3 c = A * (1.0 - F_AVG) * (u_terms.x * u_ambient.rgb + DE + u_terms.y * through)
           + u_terms.z * visible * skin_specular(N, L, V, Cnoise);
#ifdef OUTPUT_LINEAR
    FRAG_COLOR = vec4(c, 1.0);
#else
    FRAG_COLOR = vec4(linear_to_srgb(display_curve(c * u_exposure.x)), 1.0);
#endif
#endif
}
#endif
