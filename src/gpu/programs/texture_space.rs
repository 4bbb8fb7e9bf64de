//! Texture-space diffusion (d'Eon and Luebke 2007, GPU Gems 3 ch. 14), the
//! UV blur program (shaders/uv_blur.frag) and its targets: the irradiance
//! drawn in UV space by the physical program's UvIrradiance pass, blurred
//! by the profile's three widest Gaussians one after another, and summed
//! with the profile's weights into one map, D[E], that the head pass reads
//! at its texture coordinates. The narrow three (σ ≤ 0.43 mm, under a
//! texel) are taken as the irradiance itself.
//!
//! The map depends on the light and the head only, not on the camera: it is
//! redrawn when the light, its colour or the switches that change E change,
//! and otherwise kept (docs/PERFORMANCE.md, "Texture-space diffusion").

use glam::Vec3;
use miniquad::{
    Bindings, FilterMode, MipmapFilterMode, PassAction, Pipeline, RenderPass, RenderingBackend,
    ShaderMeta, TextureFormat, TextureId, TextureParams, TextureWrap, UniformsSource,
};

use crate::assets::import::images::Image;
use crate::assets::texels;
use crate::assets::HeadAssets;
use crate::gpu::gl::textures::{self, Sampling};
use crate::gpu::programs::physical::{self, Pass, Physical};
use crate::gpu::programs::quad::{self, QUAD_INDICES};
use crate::gpu::programs::{post, uniform_block};
use crate::shading::glsl::{self, Dialect, Output, UvPass, STRETCH_LOG2_RANGE, UV_MAX_TAPS};
use crate::shading::profile;

/// The UV maps' edge, texels: at 256 a texel spans about 1 mm of a real
/// head, under the widest Gaussians' σ of 1.4 and 2.7 mm
/// (docs/PERFORMANCE.md weighs 256 against 512).
pub const TSD_SIZE: u32 = 256;

/// The Gaussians (by index into the profile) that get a blurred level of
/// their own; the ones before the first are taken as unblurred.
pub const BLURRED_GAUSSIANS: [usize; 3] = [3, 4, 5];

/// Rings of texels around each island that the stretch map is extended
/// into, so that a blur centred in a gap next to an island measures its
/// kernel with the island's stretch.
const STRETCH_DILATION_RINGS: u32 = 8;

/// Kernels reach this many standard deviations either side.
const REACH_SIGMAS: f64 = 3.0;

uniform_block! {
    /// One blur pass.
    pub struct BlurUniforms {
        u_step: [f32; 4] = Float4,
        u_kernel: [[f32; 4]; UV_MAX_TAPS] = Float4[UV_MAX_TAPS],
    }
}

uniform_block! {
    /// The combine pass: each blurred level's per-channel weight (the
    /// unblurred level's share is the head pass's u_local).
    pub struct CombineUniforms {
        u_weight1: [f32; 4] = Float4,
        u_weight2: [f32; 4] = Float4,
        u_weight3: [f32; 4] = Float4,
    }
}

pub fn blur_meta() -> ShaderMeta {
    ShaderMeta {
        images: vec!["u_source".to_string(), "u_stretch".to_string()],
        uniforms: BlurUniforms::layout(),
    }
}

pub fn combine_meta() -> ShaderMeta {
    ShaderMeta {
        images: (0..4).map(|i| format!("u_level{i}")).collect(),
        uniforms: CombineUniforms::layout(),
    }
}

/// One Gaussian's separable kernel, sampled every `spacing_mm` over ±3σ:
/// each tap the Gaussian's mass over its span (the end taps with the
/// tails). (weight, offset mm) per tap, at most [`UV_MAX_TAPS`].
pub fn gaussian_kernel(variance_mm2: f64, spacing_mm: f64) -> Vec<[f32; 4]> {
    let sigma = variance_mm2.sqrt();
    let spacing = spacing_mm.max(2.0 * REACH_SIGMAS * sigma / (UV_MAX_TAPS - 1) as f64);
    let half = ((REACH_SIGMAS * sigma / spacing).ceil() as usize).min((UV_MAX_TAPS - 1) / 2);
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
            let w = profile::normal_cdf(hi / sigma) - profile::normal_cdf(lo / sigma);
            [w as f32, x as f32, 0.0, 0.0]
        })
        .collect()
}

/// The levels' weights per channel: the unblurred level carries the
/// Gaussians before the first blurred one; each blurred level its own.
pub fn level_weights() -> [[f32; 3]; 4] {
    let first = BLURRED_GAUSSIANS[0];
    let mut w = [[0.0f32; 3]; 4];
    for (c, weights) in profile::WEIGHTS.iter().enumerate() {
        w[0][c] = weights[..first].iter().sum::<f64>() as f32;
        for (l, &g) in BLURRED_GAUSSIANS.iter().enumerate() {
            w[l + 1][c] = weights[g] as f32;
        }
    }
    w
}

/// The variance each level's blur adds to the one before it, mm².
pub fn level_variances() -> [f64; 3] {
    let v = profile::VARIANCES_MM2;
    let mut prev = 0.0;
    BLURRED_GAUSSIANS.map(|g| {
        let inc = v[g] - prev;
        prev = v[g];
        inc
    })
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

pub struct TextureSpace {
    /// Each level's blur, its tap count compiled in.
    blurs: Vec<Pipeline>,
    combine: Pipeline,
    /// The irradiance in UV space, the pass's scratch, the three blurred
    /// levels, and their sum.
    irradiance: Target,
    scratch: Target,
    levels: [Target; 3],
    diffused: Target,
    /// Quads reading (source, stretch) for each blur pass, in order, and
    /// the four levels for the combine.
    blur_bindings: Vec<Bindings>,
    combine_bindings: Bindings,
    /// Each level's kernel, and the levels' weights.
    kernels: Vec<Vec<[f32; 4]>>,
    weights: [[f32; 3]; 4],
    drawn: Option<Drawn>,
}

impl TextureSpace {
    /// The targets, programs and the head's stretch map. Needs float
    /// targets (the caller checks).
    pub fn new(
        ctx: &mut dyn RenderingBackend,
        dialect: Dialect,
        head: &HeadAssets,
    ) -> Result<TextureSpace, String> {
        let label = |what: &str| format!("texture-space {what} (GLSL {})", dialect.name());
        let combine = post::fullscreen_pipeline(
            ctx,
            glsl::uv_blur_sources(dialect, UvPass::Combine),
            combine_meta(),
            &label("combine"),
        )?;
        let stretch_img = stretch_image(head, TSD_SIZE);
        let spacing_mm = median_texel_mm(&stretch_img);
        let kernels: Vec<Vec<[f32; 4]>> = level_variances()
            .iter()
            .map(|&v| gaussian_kernel(v, spacing_mm))
            .collect();
        // A pipeline per tap count (levels of one count share it).
        let mut pipelines: Vec<(usize, Pipeline)> = Vec::new();
        let mut blurs = Vec::new();
        for kernel in &kernels {
            let taps = kernel.len();
            let pipeline = match pipelines.iter().find(|(n, _)| *n == taps) {
                Some(&(_, p)) => p,
                None => {
                    let p = post::fullscreen_pipeline(
                        ctx,
                        glsl::uv_blur_sources(dialect, UvPass::Blur { taps }),
                        blur_meta(),
                        &label(&format!("blur, {taps} taps")),
                    )?;
                    pipelines.push((taps, p));
                    p
                }
            };
            blurs.push(pipeline);
        }
        let stretch = textures::upload(ctx, &stretch_img, Sampling::NearestClamp);
        // The blurs and the combine read their sources nearest: their taps
        // lie about a texel apart, and a bilinear fetch costs llvmpipe four
        // (tsd 9.4 → 6.3 times the floor, the accuracy run's figures
        // unchanged; docs/PERFORMANCE.md). The head pass reads the sum
        // between texels: linear.
        let irradiance = new_target(ctx, TSD_SIZE, FilterMode::Nearest);
        let scratch = new_target(ctx, TSD_SIZE, FilterMode::Nearest);
        let levels = [(); 3].map(|_| new_target(ctx, TSD_SIZE, FilterMode::Nearest));
        let diffused = new_target(ctx, TSD_SIZE, FilterMode::Linear);
        let quad = quad::unit_quad(ctx);
        let reading = |source: TextureId| {
            let mut b = quad.clone();
            b.images = vec![source, stretch];
            b
        };
        // Per level: its source into the scratch along u, the scratch into
        // the level along v.
        let mut blur_bindings = Vec::new();
        let mut source = irradiance.texture;
        for level in &levels {
            blur_bindings.push(reading(source));
            blur_bindings.push(reading(scratch.texture));
            source = level.texture;
        }
        let mut combine_bindings = quad.clone();
        combine_bindings.images = vec![
            irradiance.texture,
            levels[0].texture,
            levels[1].texture,
            levels[2].texture,
        ];
        Ok(TextureSpace {
            blurs,
            combine,
            irradiance,
            scratch,
            levels,
            diffused,
            blur_bindings,
            combine_bindings,
            kernels,
            weights: level_weights(),
            drawn: None,
        })
    }

    /// The next [`TextureSpace::diffuse`] redraws whatever it is asked for.
    pub fn forget(&mut self) {
        self.drawn = None;
    }

    /// D[E] for `drawn`, redrawn only if it changed since the last call:
    /// the irradiance pass in UV space (the physical program, `u`), the
    /// three levels' blurs, their sum.
    pub fn diffuse(
        &mut self,
        ctx: &mut dyn RenderingBackend,
        physical: &Physical,
        u: &physical::Uniforms,
        drawn: Drawn,
    ) -> TextureId {
        if self.drawn == Some(drawn) {
            return self.diffused.texture;
        }
        self.irradiance_pass(ctx, physical, u);
        for (l, level) in self.levels.iter().enumerate() {
            let kernel = &self.kernels[l];
            let mut k = [[0.0f32; 4]; UV_MAX_TAPS];
            k[..kernel.len()].copy_from_slice(kernel);
            for (axis, pass) in [(0, self.scratch.pass), (1, level.pass)] {
                let mut step = [0.0; 4];
                step[axis] = 1.0;
                let u = BlurUniforms {
                    u_step: step,
                    u_kernel: k,
                };
                ctx.begin_pass(Some(pass), PassAction::Nothing);
                ctx.apply_pipeline(&self.blurs[l]);
                ctx.apply_bindings(&self.blur_bindings[2 * l + axis]);
                ctx.apply_uniforms(UniformsSource::table(&u));
                ctx.draw(0, QUAD_INDICES, 1);
                ctx.end_render_pass();
            }
        }
        let w = |i: usize| {
            let [r, g, b] = self.weights[i];
            [r, g, b, 0.0]
        };
        // The unblurred level's Gaussians are narrower than a texel here: the
        // head pass adds them from its own pixel's E (u_local), at the
        // normal map's resolution, so the map carries only the wide ones.
        let cu = CombineUniforms {
            u_weight1: w(1),
            u_weight2: w(2),
            u_weight3: w(3),
        };
        ctx.begin_pass(Some(self.diffused.pass), PassAction::Nothing);
        ctx.apply_pipeline(&self.combine);
        ctx.apply_bindings(&self.combine_bindings);
        ctx.apply_uniforms(UniformsSource::table(&cu));
        ctx.draw(0, QUAD_INDICES, 1);
        ctx.end_render_pass();
        self.drawn = Some(drawn);
        self.diffused.texture
    }

    /// The irradiance entering the skin at each texel, with coverage in
    /// alpha; the gaps cleared to 0.
    fn irradiance_pass(
        &self,
        ctx: &mut dyn RenderingBackend,
        physical: &Physical,
        u: &physical::Uniforms,
    ) {
        ctx.begin_pass(
            Some(self.irradiance.pass),
            PassAction::clear_color(0.0, 0.0, 0.0, 0.0),
        );
        let key = physical::Key {
            pass: Pass::UvIrradiance,
            output: Output::Linear,
        };
        physical.draw(ctx, key, false, u);
        ctx.end_render_pass();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn uniforms_are_tightly_packed() {
        assert_eq!(
            std::mem::size_of::<BlurUniforms>(),
            BlurUniforms::declared_size()
        );
        assert_eq!(
            std::mem::size_of::<CombineUniforms>(),
            CombineUniforms::declared_size()
        );
    }

    #[test]
    fn kernels_weigh_one_and_levels_add_up_to_the_profile() {
        for v in level_variances() {
            assert!(v > 0.0);
            for spacing in [0.25, 1.0, 4.0] {
                let k = gaussian_kernel(v, spacing);
                assert!(k.len() % 2 == 1 && k.len() <= UV_MAX_TAPS);
                let sum: f32 = k.iter().map(|t| t[0]).sum();
                assert!((sum - 1.0).abs() < 1e-5, "{v} {spacing}: {sum}");
                let far = k.last().unwrap()[1] as f64;
                assert!(
                    far >= REACH_SIGMAS * v.sqrt() - spacing,
                    "{v} {spacing}: {far}"
                );
            }
        }
        // The blurred levels' variances add up to the widest Gaussian's.
        let total: f64 = level_variances().iter().sum();
        assert!((total - profile::VARIANCES_MM2[5]).abs() < 1e-12);
        for c in 0..3 {
            let s: f32 = level_weights().iter().map(|w| w[c]).sum();
            assert!((s - 1.0).abs() < 1e-6, "channel {c}: {s}");
        }
    }
}
