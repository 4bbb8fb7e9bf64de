//! Texture-space diffusion (d'Eon and Luebke 2007, GPU Gems 3 ch. 14), its
//! programs and targets: the head's surface baked into UV maps once
//! (shaders/uv_geometry.frag: position, normal-mapped normal, vertex
//! normal), the irradiance lit from them in UV space
//! (skin_physical.frag PASS_UV_IRRADIANCE, a full-screen quad: the mesh is
//! not drawn again), blurred by the profile's two widest Gaussians at once
//! in one separable pair of passes (shaders/uv_blur.frag), and summed with
//! the profile's weights into one map, D[E], that the head pass reads at
//! its texture coordinates. The narrow four (σ ≤ 0.75 mm, under half a
//! texel) are taken as the irradiance itself.
//!
//! The map depends on the light and the head only, not on the camera: it is
//! redrawn when the light, its colour or the switches that change E change,
//! and otherwise kept (docs/PERFORMANCE.md, "Texture-space diffusion").

use glam::{Mat4, Vec3};
use miniquad::{
    Bindings, FilterMode, MipmapFilterMode, PassAction, Pipeline, RenderPass, RenderingBackend,
    ShaderMeta, TextureFormat, TextureId, TextureParams, TextureWrap, UniformsSource,
};

use crate::assets::import::images::Image;
use crate::assets::texels;
use crate::assets::HeadAssets;
use crate::gpu::gl::textures::{self, Sampling};
use crate::gpu::programs::physical;
use crate::gpu::programs::quad::{self, QUAD_INDICES};
use crate::gpu::programs::skin::{self, Skin};
use crate::gpu::programs::{post, uniform_block};
use crate::shading::glsl::{self, Dialect, UvPass, STRETCH_LOG2_RANGE, UV_MAX_TAPS};
use crate::shading::profile;

/// The UV maps' edge, texels: at 256 the median texel spans 2.06 mm of the
/// Lee Perry-Smith scan and 2.25 mm of the built-in head, about the
/// widest Gaussians' σ of 1.4 and 2.7 mm. 512 came closer to the reference
/// but doubled the full tier's frame; 128 cost accuracy (docs/ACCURACY.md,
/// docs/PERFORMANCE.md).
pub const TSD_SIZE: u32 = 256;

/// The Gaussians (by index into the profile) that get a blurred level of
/// their own; the ones before the first are taken as unblurred. The next
/// narrower one (σ 0.75 mm) is under half a texel at [`TSD_SIZE`]: blurred
/// at that spacing it came out further from the reference (the accuracy
/// run's share 34 % / 27 % with it blurred, 35 % / 27 % without), at the
/// cost of two more passes.
pub const BLURRED_GAUSSIANS: [usize; LEVELS] = [4, 5];
/// Blurred levels.
pub const LEVELS: usize = 2;

/// The one channel the blurred levels carry: red, as uv_blur.frag writes
/// it. The two widest Gaussians weigh 0.358 and 0.078 in red, 0.004 and 0
/// in green, nothing in blue (profile::WEIGHTS), so one RGBA target holds
/// both levels of red with their coverage, and green's 0.004 is taken
/// unblurred with the narrow Gaussians.
const BLURRED_CHANNEL: usize = 0;

/// Rings of texels around each island that the stretch map is extended
/// into, so that a blur centred in a gap next to an island measures its
/// kernel with the island's stretch.
const STRETCH_DILATION_RINGS: u32 = 8;

/// Kernels reach this many standard deviations of the wider level either
/// side; the end taps carry the tails, so no light is lost. At 2.25 the
/// blurs take 7 taps on both heads instead of 9 at 3: the accuracy run's
/// figures the same (tsd 0.551 / 0.624 LSB), the browser's full tier
/// 1.43x / 1.44x MeshPhysicalMaterial against 1.67x / 1.62x (SwiftShader
/// pays for each fetch), llvmpipe within its noise (docs/PERFORMANCE.md).
const REACH_SIGMAS: f64 = 2.25;

uniform_block! {
    /// One blur pass; the second also weighs the levels (the unblurred
    /// level's share is the head pass's u_local).
    pub struct BlurUniforms {
        u_step: [f32; 4] = Float4,
        u_kernel: [[f32; 4]; UV_MAX_TAPS] = Float4[UV_MAX_TAPS],
        u_weights: [f32; 4] = Float4,
    }
}

uniform_block! {
    /// One draw of the surface maps: u_select.x picks the map.
    pub struct GeometryUniforms {
        vertex: skin::VertexUniforms = block,
        u_select: [f32; 4] = Float4,
    }
}

/// The surface maps, in the order uv_geometry.frag's u_select numbers them.
const GEOMETRY_MAPS: [&str; 3] = [
    "u_geometry_position",
    "u_geometry_normal",
    "u_geometry_face",
];

pub fn geometry_meta() -> ShaderMeta {
    ShaderMeta {
        images: vec!["u_normal_map".to_string()],
        uniforms: GeometryUniforms::layout(),
    }
}

/// The irradiance pass: the physical program's uniforms, the light's depth
/// map and the surface maps.
pub fn irradiance_meta() -> ShaderMeta {
    let mut images = vec!["u_depth_map".to_string()];
    images.extend(GEOMETRY_MAPS.iter().map(|s| s.to_string()));
    ShaderMeta {
        images,
        uniforms: physical::Uniforms::layout(),
    }
}

/// A blur pass's images.
pub fn blur_meta() -> ShaderMeta {
    ShaderMeta {
        images: vec!["u_source".to_string(), "u_stretch".to_string()],
        uniforms: BlurUniforms::layout(),
    }
}

/// The levels' separable kernels on one grid of taps `spacing_mm` apart,
/// reaching [`REACH_SIGMAS`] of the wider level, so that each tap is one
/// fetch for both: per tap (level 1's weight, offset mm, level 2's weight,
/// 0), each weight its Gaussian's mass over the tap's span (the end taps
/// with the tails). At most [`UV_MAX_TAPS`] taps.
pub fn level_kernels(spacing_mm: f64) -> Vec<[f32; 4]> {
    let sigmas = level_variances().map(f64::sqrt);
    let widest = sigmas[LEVELS - 1];
    let spacing = spacing_mm.max(2.0 * REACH_SIGMAS * widest / (UV_MAX_TAPS - 1) as f64);
    let half = ((REACH_SIGMAS * widest / spacing).ceil() as usize).min((UV_MAX_TAPS - 1) / 2);
    let n = 2 * half + 1;
    (0..n)
        .map(|i| {
            let x = (i as f64 - half as f64) * spacing;
            let lo = if i == 0 {
                f64::NEG_INFINITY
            } else {
                x - 0.5 * spacing
            };
            let hi = if i + 1 == n {
                f64::INFINITY
            } else {
                x + 0.5 * spacing
            };
            let mass =
                |sigma: f64| profile::normal_cdf(hi / sigma) - profile::normal_cdf(lo / sigma);
            [
                mass(sigmas[0]) as f32,
                x as f32,
                mass(sigmas[1]) as f32,
                0.0,
            ]
        })
        .collect()
}

/// The levels' weights per channel: the unblurred level carries the
/// Gaussians before the first blurred one, and in the channels other than
/// [`BLURRED_CHANNEL`] the blurred ones too; each blurred level its own.
pub fn level_weights() -> [[f32; 3]; LEVELS + 1] {
    let mut w = [[0.0f32; 3]; LEVELS + 1];
    for (c, weights) in profile::WEIGHTS.iter().enumerate() {
        let mut unblurred: f64 = weights.iter().sum();
        if c == BLURRED_CHANNEL {
            for (l, &g) in BLURRED_GAUSSIANS.iter().enumerate() {
                w[l + 1][c] = weights[g] as f32;
                unblurred -= weights[g];
            }
        }
        w[0][c] = unblurred as f32;
    }
    w
}

/// Each level's variance, mm²: its Gaussian's, blurred from the irradiance
/// directly.
pub fn level_variances() -> [f64; LEVELS] {
    BLURRED_GAUSSIANS.map(|g| profile::VARIANCES_MM2[g])
}

/// The stretch map as the blur reads it: log2 of mm per unit of u and of v,
/// each as 16-bit fixed point in two bytes (high first), rows bottom-up.
pub fn stretch_image(head: &HeadAssets, size: u32) -> Image {
    let m = &head.mesh;
    let positions: Vec<[f32; 3]> = m.positions.iter().map(|p| p.to_array()).collect();
    let uvs: Vec<[f32; 2]> = m.uvs.iter().map(|t| t.to_array()).collect();
    let n = size as usize;
    let (mut stretch, covered) = texels::stretch_map(&positions, &uvs, &m.indices, n);
    texels::dilate(&mut stretch, n, n, &covered, STRETCH_DILATION_RINGS);
    let (lo, hi) = STRETCH_LOG2_RANGE;
    let pack = |mm: f32| {
        let t = ((mm.max(1e-6).log2() - lo) / (hi - lo)).clamp(0.0, 1.0);
        let q = (t * 65535.0).round() as u16;
        [(q >> 8) as u8, (q & 0xff) as u8]
    };
    let mut rgba = Vec::with_capacity(n * n * 4);
    for s in &stretch {
        // A texel no island reaches keeps a middling stretch: its taps find
        // no coverage and it stays empty.
        let s = if s[0] > 0.0 && s[1] > 0.0 {
            *s
        } else {
            [256.0, 256.0]
        };
        let (u, v) = (pack(s[0]), pack(s[1]));
        rgba.extend_from_slice(&[u[0], u[1], v[0], v[1]]);
    }
    Image {
        width: size,
        height: size,
        rgba,
    }
}

/// The median mm of surface per texel of a `size` map over the head's
/// covered texels: the spacing the kernels sample at.
fn median_texel_mm(stretch: &Image) -> f64 {
    let (lo, hi) = STRETCH_LOG2_RANGE;
    let unpack = |a: u8, b: u8| {
        let t = ((a as u32) << 8 | b as u32) as f32 / 65535.0;
        (lo + t * (hi - lo)).exp2()
    };
    let mut mm: Vec<f32> = stretch
        .rgba
        .chunks_exact(4)
        .map(|t| 0.5 * (unpack(t[0], t[1]) + unpack(t[2], t[3])))
        .collect();
    mm.sort_by(f32::total_cmp);
    let median = mm.get(mm.len() / 2).copied().unwrap_or(256.0);
    median as f64 / stretch.width.max(1) as f64
}

/// What the map was last drawn for: the light, its colour, and the
/// switches that change the irradiance.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Drawn {
    pub light: Vec3,
    pub light_color: [f32; 4],
    pub diffuse_term: f32,
    pub shadows: bool,
}

struct Target {
    texture: TextureId,
    pass: RenderPass,
}

/// One blur pass, prepared: what it reads, where it writes, its uniforms.
struct BlurPass {
    pipeline: Pipeline,
    bindings: Bindings,
    target: RenderPass,
    uniforms: BlurUniforms,
}

fn new_target(ctx: &mut dyn RenderingBackend, size: u32, filter: FilterMode) -> Target {
    let texture = ctx.new_render_texture(TextureParams {
        format: TextureFormat::RGBA16F,
        width: size,
        height: size,
        wrap: TextureWrap::Clamp,
        min_filter: filter,
        mag_filter: filter,
        mipmap_filter: MipmapFilterMode::None,
        ..Default::default()
    });
    Target {
        texture,
        pass: ctx.new_render_pass(texture, None),
    }
}

/// The mesh's buffers with the normal map, for the surface maps' draws.
struct Mesh {
    bindings: Bindings,
    index_count: i32,
}

pub struct TextureSpace {
    geometry: Pipeline,
    mesh: Mesh,
    /// Position, normal-mapped normal, vertex normal; baked for
    /// `geometry_for` (the head's model matrix), None before the first.
    geometry_maps: [Target; 3],
    geometry_for: Option<Mat4>,
    /// The irradiance pass, reading the depth map and the surface maps:
    /// unshadowed, then shadowed.
    irradiance_pipelines: [Pipeline; 2],
    irradiance_bindings: Bindings,
    /// The irradiance in UV space and D[E]'s wide part; the blurs' own
    /// targets live on in `blurs`' passes.
    irradiance: Target,
    diffused: Target,
    /// Along u, then along v summing the levels.
    blurs: Vec<BlurPass>,
    drawn: Option<Drawn>,
}

impl TextureSpace {
    /// The targets, programs and the head's stretch map, over the skin
    /// program's buffers and normal map, with the light's `depth_map`.
    /// Needs float targets (the caller checks).
    pub fn new(
        ctx: &mut dyn RenderingBackend,
        dialect: Dialect,
        head: &HeadAssets,
        skin: &Skin,
        depth_map: TextureId,
    ) -> Result<TextureSpace, String> {
        let label = |what: &str| format!("texture-space {what} (GLSL {})", dialect.name());
        let k = skin::constants();
        let (vs, fs) = glsl::uv_geometry_sources(dialect, &k);
        let geometry = skin::new_pipeline_with(
            ctx,
            &vs,
            &fs,
            // In UV space the winding follows the layout, not the view.
            false,
            geometry_meta(),
            &label("surface maps"),
        )?;
        let (mesh_bindings, index_count) = skin
            .geometry(false)
            .ok_or("texture-space diffusion: the skin program has no mesh")?;
        let normal_slot = skin::IMAGES
            .iter()
            .position(|n| *n == "u_normal_map")
            .expect("the skin program binds a normal map");
        let mut bindings = mesh_bindings.clone();
        bindings.images = vec![mesh_bindings.images[normal_slot]];
        let mesh = Mesh {
            bindings,
            index_count,
        };
        let geometry_maps = [(); 3].map(|_| new_target(ctx, TSD_SIZE, FilterMode::Nearest));
        let mut irradiance_pipeline = |shadows: bool| {
            post::fullscreen_pipeline(
                ctx,
                glsl::uv_irradiance_sources(dialect, shadows, &k, &physical::constants()),
                irradiance_meta(),
                &label(if shadows {
                    "irradiance, shadowed"
                } else {
                    "irradiance"
                }),
            )
        };
        let irradiance_pipelines = [irradiance_pipeline(false)?, irradiance_pipeline(true)?];
        let stretch_img = stretch_image(head, TSD_SIZE);
        let spacing_mm = median_texel_mm(&stretch_img);
        let stretch = textures::upload(ctx, &stretch_img, Sampling::NearestClamp);
        // The blurs read their sources nearest: their taps lie about a
        // texel apart, and a bilinear fetch costs llvmpipe four (tsd 9.4 →
        // 6.3 times the floor, the accuracy run's figures unchanged;
        // docs/PERFORMANCE.md). The head pass reads the sum between
        // texels: linear.
        let irradiance = new_target(ctx, TSD_SIZE, FilterMode::Nearest);
        let scratch = new_target(ctx, TSD_SIZE, FilterMode::Nearest);
        let diffused = new_target(ctx, TSD_SIZE, FilterMode::Linear);
        let quad = quad::unit_quad(ctx);
        let reading = |source: TextureId| {
            let mut b = quad.clone();
            b.images = vec![source, stretch];
            b
        };
        let kernel = level_kernels(spacing_mm);
        let taps = kernel.len();
        let mut k = [[0.0f32; 4]; UV_MAX_TAPS];
        k[..taps].copy_from_slice(&kernel);
        let w = level_weights();
        let c = BLURRED_CHANNEL;
        let uniforms = |axis: usize| {
            let mut step = [0.0; 4];
            step[axis] = 1.0;
            BlurUniforms {
                u_step: step,
                u_kernel: k,
                u_weights: [w[1][c], w[2][c], 0.0, 0.0],
            }
        };
        // The first pass runs along u (axis 0), the second, which combines,
        // along v.
        let blur = |ctx: &mut dyn RenderingBackend, combine: bool, source, target| {
            let axis = if combine { 1 } else { 0 };
            let what = format!("blur, {taps} taps, combine {combine}");
            Ok::<BlurPass, String>(BlurPass {
                pipeline: post::fullscreen_pipeline(
                    ctx,
                    glsl::uv_blur_sources(dialect, UvPass { taps, combine }),
                    blur_meta(),
                    &label(&what),
                )?,
                bindings: reading(source),
                target,
                uniforms: uniforms(axis),
            })
        };
        // Both levels at once: the irradiance into the scratch along u,
        // each level's sum and coverage; the scratch along v into
        // `diffused`, each level normalised by its coverage and weighed.
        let blurs = vec![
            blur(ctx, false, irradiance.texture, scratch.pass)?,
            blur(ctx, true, scratch.texture, diffused.pass)?,
        ];
        let mut irradiance_bindings = quad.clone();
        irradiance_bindings.images = vec![depth_map];
        irradiance_bindings
            .images
            .extend(geometry_maps.iter().map(|t| t.texture));
        Ok(TextureSpace {
            geometry,
            mesh,
            geometry_maps,
            geometry_for: None,
            irradiance_pipelines,
            irradiance_bindings,
            irradiance,
            diffused,
            blurs,
            drawn: None,
        })
    }

    /// The next [`TextureSpace::diffuse`] redraws whatever it is asked for.
    pub fn forget(&mut self) {
        self.drawn = None;
    }

    /// D[E] for `drawn`, redrawn only if it changed since the last call:
    /// the irradiance pass in UV space (with the physical program's
    /// uniforms `u`), the levels' blurs, their sum. The surface maps
    /// are baked first where the head's model matrix is new.
    pub fn diffuse(
        &mut self,
        ctx: &mut dyn RenderingBackend,
        u: &physical::Uniforms,
        drawn: Drawn,
    ) -> TextureId {
        if self.geometry_for != Some(u.vertex.u_model) {
            self.bake_geometry(ctx, &u.vertex);
            self.drawn = None;
        }
        if self.drawn == Some(drawn) {
            return self.diffused.texture;
        }
        self.irradiance_pass(ctx, u, drawn.shadows);
        // The unblurred level's Gaussians are under half a texel here: the
        // head pass adds them from its own pixel's E (u_local), at the
        // normal map's resolution, so the map carries only the wide ones.
        for b in &self.blurs {
            ctx.begin_pass(Some(b.target), PassAction::Nothing);
            ctx.apply_pipeline(&b.pipeline);
            ctx.apply_bindings(&b.bindings);
            ctx.apply_uniforms(UniformsSource::table(&b.uniforms));
            ctx.draw(0, QUAD_INDICES, 1);
            ctx.end_render_pass();
        }
        self.drawn = Some(drawn);
        self.diffused.texture
    }

    /// The surface maps: the mesh drawn in UV space once per map, the
    /// gaps cleared to 0.
    fn bake_geometry(&mut self, ctx: &mut dyn RenderingBackend, vertex: &skin::VertexUniforms) {
        for (i, map) in self.geometry_maps.iter().enumerate() {
            let u = GeometryUniforms {
                vertex: *vertex,
                u_select: [i as f32, 0.0, 0.0, 0.0],
            };
            ctx.begin_pass(Some(map.pass), PassAction::clear_color(0.0, 0.0, 0.0, 0.0));
            ctx.apply_pipeline(&self.geometry);
            ctx.apply_bindings(&self.mesh.bindings);
            ctx.apply_uniforms(UniformsSource::table(&u));
            ctx.draw(0, self.mesh.index_count, 1);
            ctx.end_render_pass();
        }
        self.geometry_for = Some(vertex.u_model);
    }

    /// The irradiance entering the skin at each texel, with coverage in
    /// alpha, 0 in the gaps: one full-screen pass over the surface maps.
    fn irradiance_pass(
        &self,
        ctx: &mut dyn RenderingBackend,
        u: &physical::Uniforms,
        shadows: bool,
    ) {
        ctx.begin_pass(Some(self.irradiance.pass), PassAction::Nothing);
        ctx.apply_pipeline(&self.irradiance_pipelines[shadows as usize]);
        ctx.apply_bindings(&self.irradiance_bindings);
        ctx.apply_uniforms(UniformsSource::table(u));
        ctx.draw(0, QUAD_INDICES, 1);
        ctx.end_render_pass();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn uniforms_are_tightly_packed() {
        assert_eq!(
            std::mem::size_of::<GeometryUniforms>(),
            GeometryUniforms::declared_size()
        );
        assert_eq!(
            std::mem::size_of::<BlurUniforms>(),
            BlurUniforms::declared_size()
        );
    }

    #[test]
    fn kernels_weigh_one_and_reach_their_sigmas() {
        let sigmas = level_variances().map(f64::sqrt);
        for spacing in [0.25, 1.0, 2.06, 4.0] {
            let k = level_kernels(spacing);
            assert!(k.len() % 2 == 1 && k.len() <= UV_MAX_TAPS);
            for (level, weight) in [0, 2].into_iter().enumerate() {
                let sum: f32 = k.iter().map(|t| t[weight]).sum();
                assert!((sum - 1.0).abs() < 1e-5, "{spacing} level {level}: {sum}");
            }
            let far = k.last().unwrap()[1] as f64;
            // At most UV_MAX_TAPS taps: a fine spacing is widened.
            let step = (k[1][1] - k[0][1]) as f64;
            assert!(step >= spacing - 1e-6, "{spacing}: {step}");
            let widest = REACH_SIGMAS * sigmas[LEVELS - 1];
            assert!(far >= widest - step, "{spacing}: {far}");
            // The taps are symmetric, and the narrower level is the sharper.
            assert_eq!(k[0][1], -far as f32);
            let centre = k[k.len() / 2];
            assert!(centre[0] > centre[2], "{spacing}: {centre:?}");
        }
    }

    #[test]
    fn levels_add_up_to_the_profile() {
        let w = level_weights();
        for c in 0..3 {
            let s: f32 = w.iter().map(|l| l[c]).sum();
            assert!((s - 1.0).abs() < 1e-6, "channel {c}: {s}");
        }
        // Red keeps its two widest Gaussians' weights blurred.
        for (l, &g) in BLURRED_GAUSSIANS.iter().enumerate() {
            assert_eq!(w[l + 1][0], profile::WEIGHTS[0][g] as f32);
        }
        // What green and blue take unblurred of those Gaussians is under
        // half a per cent of their light.
        for (c, weights) in profile::WEIGHTS.iter().enumerate().skip(1) {
            let moved: f64 = BLURRED_GAUSSIANS.iter().map(|&g| weights[g]).sum();
            assert!(moved <= 0.005, "channel {c}: {moved}");
            assert_eq!(w[1][c] + w[2][c], 0.0);
        }
    }
}
