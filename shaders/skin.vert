// The skin shader's vertex stage, after Maj, "Real-time skin shader in GLSL":
// the light and view vectors are taken into tangent space with three dot
// products (tangent, bitangent, normal), so the fragment stage can light the
// normal map's normals directly. The vectors stay unnormalised: a point
// light's vector is linear across a triangle, and the fragment normalises.
//
// LIGHT_SPACE also hands on the point in the light's depth map's clip space
// and its distance to the light (the physical program's shadows and
// thickness, skin_physical.frag).
//
// UV_SPACE places each vertex at its texture coordinates instead of
// projecting it; with UV_GEOMETRY it also hands on the world-space tangent
// frame (texture-space diffusion's surface maps, uv_geometry.frag).
//
// Spaces: in_pos, in_normal, in_tangent are in model space; u_light_pos and
// u_eye_pos in world space. u_model is a rotation, uniform scale and
// translation (the head is never sheared), so mat3(u_model) maps directions.

IN vec3 in_pos;
IN vec3 in_normal;
IN vec2 in_uv;
IN vec4 in_tangent; // xyz: tangent along +u; w: handedness, +1 or -1
IN float in_curvature; // 1/mm, for the pre-integrated lookup (src/assets/mesh/curvature.rs)

uniform mat4 u_model;
uniform mat4 u_view_proj;
uniform vec3 u_light_pos;
uniform vec3 u_eye_pos;

OUT vec2 v_uv;
OUT vec3 v_light_ts; // surface-to-light, tangent space, unnormalised
OUT vec3 v_view_ts;  // surface-to-eye, tangent space, unnormalised
OUT float v_curvature;
OUT vec3 v_world;    // world position, mm: texture-space diffusion's surface maps
#ifdef LIGHT_SPACE
uniform mat4 u_light_view_proj;
OUT vec4 v_light_clip;
OUT float v_light_mm;
#endif
#ifdef UV_GEOMETRY
OUT vec3 v_frame_t;  // world-space tangent, bitangent and normal
OUT vec3 v_frame_b;
OUT vec3 v_frame_n;
#endif

void main() {
    vec4 world = u_model * vec4(in_pos, 1.0);
    mat3 m = mat3(u_model);
    vec3 n = normalize_or(m * in_normal, vec3(0.0, 0.0, 1.0));
    vec3 t = normalize_or(m * in_tangent.xyz, vec3(1.0, 0.0, 0.0));
    vec3 b = in_tangent.w * cross(n, t);

    vec3 to_light = u_light_pos - world.xyz;
    vec3 to_eye = u_eye_pos - world.xyz;
    v_light_ts = vec3(dot(to_light, t), dot(to_light, b), dot(to_light, n));
    v_view_ts = vec3(dot(to_eye, t), dot(to_eye, b), dot(to_eye, n));
    v_uv = in_uv;
    v_curvature = in_curvature;
    v_world = world.xyz;
#ifdef LIGHT_SPACE
    v_light_clip = u_light_view_proj * world;
    v_light_mm = length(to_light);
#endif
#ifdef UV_GEOMETRY
    v_frame_t = t;
    v_frame_b = b;
    v_frame_n = n;
#endif
#ifdef UV_SPACE
    // Texture-space diffusion draws the surface unwrapped: each point at its
    // texel, so the fragment stage lights the texture's texels.
    gl_Position = vec4(in_uv * 2.0 - 1.0, 0.0, 1.0);
#else
    gl_Position = u_view_proj * world;
#endif
}
