//! The float targets and full-screen passes beyond the paper: the HDR
//! target and its tone mapping (shaders/tonemap.frag), and screen-space
//! scattering's separable blur (shaders/sss_blur.frag).
//!
//! Targets, all the window's size, made on first use and remade on resize:
//!   hdr   RGBA16F colour + depth: the lit head in linear colour, alpha 1
//!         where something was drawn
//!   irr   RGBA16F: the irradiance and view depth of sss's first pass, and
//!         again its blurred result
//!   tmp   RGBA16F: the blur's horizontal half
//! The RGBA16F colour attachments go through miniquad's render-texture path,
//! which allocates with no data (its broken RGBA16F upload is never used);
//! whether the context can render into them is checked once with raw GL.

use miniquad::{
    gl, Bindings, BufferLayout, Comparison, FilterMode, MipmapFilterMode, PassAction, Pipeline,
    PipelineParams, RenderPass, RenderingBackend, ShaderMeta, TextureFormat, TextureId,
    TextureParams, TextureWrap, UniformsSource, VertexAttribute, VertexFormat,
};

use crate::gpu::programs::quad::{self, QUAD_INDICES};
use crate::gpu::programs::{self, uniform_block};
use crate::scene::camera::FOV_Y_RAD;
use crate::shading::glsl::{self, Dialect};
use crate::shading::profile;
use crate::shading::technique;

/// The widest kernel the blur takes (src/shading/profile.rs KERNEL_SAMPLE_COUNTS).
pub const MAX_TAPS: usize = 25;

uniform_block! {
    pub struct BlurUniforms {
        u_step: [f32; 4] = Float4,
        u_scale: [f32; 4] = Float4,
        /// (rgb weight, offset in mm); u_step.z taps of it are read.
        u_kernel: [[f32; 4]; MAX_TAPS] = Float4[MAX_TAPS],
    }
}

uniform_block! {
    pub struct TonemapUniforms {
        u_exposure: [f32; 4] = Float4,
        u_background: [f32; 4] = Float4,
    }
}

pub fn blur_meta() -> ShaderMeta {
    ShaderMeta {
        images: vec!["u_source".to_string()],
        uniforms: BlurUniforms::layout(),
    }
}

pub fn tonemap_meta() -> ShaderMeta {
    ShaderMeta {
        images: vec!["u_hdr".to_string()],
        uniforms: TonemapUniforms::layout(),
    }
}

/// Profile kernel `taps` as the shader's uniform array.
pub fn kernel_uniform(taps: usize) -> [[f32; 4]; MAX_TAPS] {
    let mut out = [[0.0; 4]; MAX_TAPS];
    for (slot, t) in out.iter_mut().zip(profile::kernel(taps)) {
        let w = t.weight;
        *slot = [w[0] as f32, w[1] as f32, w[2] as f32, t.offset_mm as f32];
    }
    out
}

/// How the tone mapper maps linear colour to the display.
#[derive(Clone, Copy, Debug)]
pub struct Curve {
    /// ACES's filmic curve; false clamps to [0, 1].
    pub aces: bool,
    /// A factor on linear colour (2^EV), > 0.
    pub exposure: f32,
    /// The display encoding: pow(c, 1 / gamma), or sRGB where 0.
    pub gamma: f32,
}

/// The window-sized targets.
pub struct Targets {
    pub size: (u32, u32),
    pub hdr: TextureId,
    pub hdr_pass: RenderPass,
    pub irr: TextureId,
    pub irr_pass: RenderPass,
    pub tmp: TextureId,
    pub tmp_pass: RenderPass,
}

fn float_params(
    width: u32,
    height: u32,
    format: TextureFormat,
    filter: FilterMode,
) -> TextureParams {
    TextureParams {
        format,
        width,
        height,
        wrap: TextureWrap::Clamp,
        min_filter: filter,
        mag_filter: filter,
        mipmap_filter: MipmapFilterMode::None,
        ..Default::default()
    }
}

impl Targets {
    fn new(ctx: &mut dyn RenderingBackend, width: u32, height: u32) -> Targets {
        let (w, h) = (width.max(1), height.max(1));
        // A depth texture each: miniquad deletes a pass's attachments with
        // the pass, so two passes must not share one.
        let mut tex = |format, filter| ctx.new_render_texture(float_params(w, h, format, filter));
        // The blur reads its taps between texels: linear. The tone mapper
        // reads texel centres, where a linear filter can still blend in a
        // hair of the neighbour (the quad's interpolated uv is not exact):
        // at a silhouette that made background pixels black. Nearest.
        let (linear, nearest) = (FilterMode::Linear, FilterMode::Nearest);
        let hdr = tex(TextureFormat::RGBA16F, nearest);
        let irr = tex(TextureFormat::RGBA16F, linear);
        let tmp = tex(TextureFormat::RGBA16F, linear);
        let hdr_depth = tex(TextureFormat::Depth, nearest);
        let irr_depth = tex(TextureFormat::Depth, nearest);
        Targets {
            size: (w, h),
            hdr,
            hdr_pass: ctx.new_render_pass(hdr, Some(hdr_depth)),
            irr,
            irr_pass: ctx.new_render_pass(irr, Some(irr_depth)),
            tmp,
            tmp_pass: ctx.new_render_pass(tmp, None),
        }
    }

    /// Deletes the passes and, with them, their attachments.
    fn delete(self, ctx: &mut dyn RenderingBackend) {
        for p in [self.hdr_pass, self.irr_pass, self.tmp_pass] {
            ctx.delete_render_pass(p);
        }
    }
}

/// Whether `pass` is framebuffer-complete: GL 3.3 always renders into
/// RGBA16F; WebGL2 only with EXT_color_buffer_float (web/skin_web.js asks
/// for it); WebGL1 never. (The light's depth map asks the same of its
/// depth-only target, src/gpu/frame.rs.)
pub fn complete(ctx: &mut dyn RenderingBackend, pass: RenderPass) -> bool {
    ctx.begin_pass(Some(pass), PassAction::Nothing);
    // SAFETY: a status query on the framebuffer begin_pass just bound.
    let status = unsafe { gl::glCheckFramebufferStatus(gl::GL_FRAMEBUFFER) };
    ctx.end_render_pass();
    status == gl::GL_FRAMEBUFFER_COMPLETE
}

/// The direction of one separable blur pass.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Axis {
    X,
    Y,
}

pub struct Post {
    /// One pipeline for every tap count (a uniform).
    blur: Pipeline,
    /// Clamp, then ACES.
    tonemap: [Pipeline; 2],
    /// The full-screen quad reading irr, tmp and hdr.
    from_irr: Bindings,
    from_tmp: Bindings,
    from_hdr: Bindings,
    kernels: Vec<(usize, [[f32; 4]; MAX_TAPS])>,
    targets: Option<Targets>,
    /// Float targets render here (checked at start-up).
    pub float_targets: bool,
}

/// A pipeline over the full-screen quad (`in_corner`), no depth test: the
/// post passes', and texture-space diffusion's.
pub fn fullscreen_pipeline(
    ctx: &mut dyn RenderingBackend,
    (vs, fs): (String, String),
    meta: ShaderMeta,
    label: &str,
) -> Result<Pipeline, String> {
    let shader = programs::shader(ctx, label, &vs, &fs, meta)?;
    Ok(ctx.new_pipeline(
        &[BufferLayout::default()],
        &[VertexAttribute::new("in_corner", VertexFormat::Float2)],
        shader,
        PipelineParams {
            depth_test: Comparison::Always,
            depth_write: false,
            ..Default::default()
        },
    ))
}

impl Post {
    /// Builds the passes and checks, with a small target, whether this
    /// context renders into float targets at all. `float_ok` false (WebGL1)
    /// skips the check: no RGBA16F texture is made there.
    pub fn new(
        ctx: &mut dyn RenderingBackend,
        dialect: Dialect,
        float_ok: bool,
    ) -> Result<Post, String> {
        let k = crate::gpu::programs::skin::constants();
        let label = format!("sss blur (GLSL {})", dialect.name());
        let src = glsl::sss_blur_sources(dialect, MAX_TAPS);
        let blur = fullscreen_pipeline(ctx, src, blur_meta(), &label)?;
        let kernels = profile::KERNEL_SAMPLE_COUNTS
            .map(|taps| (taps, kernel_uniform(taps)))
            .to_vec();
        let tm = |ctx: &mut dyn RenderingBackend, aces: bool| {
            let label = format!("tone mapping (GLSL {})", dialect.name());
            fullscreen_pipeline(
                ctx,
                glsl::tonemap_sources(dialect, aces, &k),
                tonemap_meta(),
                &label,
            )
        };
        let tonemap = [tm(ctx, false)?, tm(ctx, true)?];
        let quad = quad::unit_quad(ctx);
        let mut post = Post {
            blur,
            tonemap,
            from_irr: quad.clone(),
            from_tmp: quad.clone(),
            from_hdr: quad,
            kernels,
            targets: None,
            float_targets: false,
        };
        if float_ok {
            let t = Targets::new(ctx, 4, 4);
            post.float_targets = complete(ctx, t.hdr_pass) && complete(ctx, t.tmp_pass);
            t.delete(ctx);
        }
        Ok(post)
    }

    /// The targets at `width` x `height`, made or remade as needed. None
    /// where float targets do not render.
    pub fn targets(
        &mut self,
        ctx: &mut dyn RenderingBackend,
        width: u32,
        height: u32,
    ) -> Option<&Targets> {
        if !self.float_targets {
            return None;
        }
        let size = (width.max(1), height.max(1));
        if self.targets.as_ref().map(|t| t.size) != Some(size) {
            if let Some(old) = self.targets.take() {
                old.delete(ctx);
            }
            let t = Targets::new(ctx, size.0, size.1);
            self.from_irr.images = vec![t.irr];
            self.from_tmp.images = vec![t.tmp];
            self.from_hdr.images = vec![t.hdr];
            self.targets = Some(t);
        }
        self.targets.as_ref()
    }

    /// One of screen-space scattering's two blurs: along x from irr into
    /// tmp, then along y from tmp back into irr, with the `taps` kernel,
    /// inside `rect` (a scissor, None: everywhere). `aspect`: the target's
    /// width over height.
    pub fn blur_pass(
        &self,
        ctx: &mut dyn RenderingBackend,
        axis: Axis,
        taps: usize,
        aspect: f32,
        rect: Option<[i32; 4]>,
    ) {
        let (Some(t), Some((_, kernel))) =
            (&self.targets, self.kernels.iter().find(|(n, _)| *n == taps))
        else {
            return;
        };
        let (pass, from, step) = match axis {
            Axis::X => (t.tmp_pass, &self.from_irr, [1.0, 0.0]),
            Axis::Y => (t.irr_pass, &self.from_tmp, [0.0, 1.0]),
        };
        // One millimetre at a depth of one millimetre spans this fraction of
        // the viewport's height; the shader divides by the pixel's depth.
        let v_per_mm = technique::viewport_fraction_per_mm(1.0, FOV_Y_RAD);
        let u = BlurUniforms {
            u_step: [step[0], step[1], taps as f32, 0.0],
            u_scale: [v_per_mm, aspect, 0.0, 0.0],
            u_kernel: *kernel,
        };
        ctx.begin_pass(Some(pass), PassAction::Nothing);
        scissor(ctx, rect);
        ctx.apply_pipeline(&self.blur);
        ctx.apply_bindings(from);
        ctx.apply_uniforms(UniformsSource::table(&u));
        ctx.draw(0, QUAD_INDICES, 1);
        ctx.end_render_pass();
    }

    /// The hdr target to `pass` (None: the window) through `curve`; the
    /// background where nothing was drawn.
    pub fn tonemap(
        &self,
        ctx: &mut dyn RenderingBackend,
        pass: Option<RenderPass>,
        curve: Curve,
        background: [f32; 4],
        rect: Option<[i32; 4]>,
    ) {
        let u = TonemapUniforms {
            u_exposure: [curve.exposure, curve.gamma, 0.0, 0.0],
            u_background: background,
        };
        // Outside the head's rectangle only the background shows: a clear.
        let [r, g, b, a] = background;
        let action = match rect {
            Some(_) => PassAction::clear_color(r, g, b, a),
            None => PassAction::Nothing,
        };
        ctx.begin_pass(pass, action);
        scissor(ctx, rect);
        ctx.apply_pipeline(&self.tonemap[curve.aces as usize]);
        ctx.apply_bindings(&self.from_hdr);
        ctx.apply_uniforms(UniformsSource::table(&u));
        ctx.draw(0, QUAD_INDICES, 1);
        ctx.end_render_pass();
    }
}

/// Limits the pass just begun to `rect` (x, y from the bottom-left, width,
/// height); None leaves the whole target.
fn scissor(ctx: &mut dyn RenderingBackend, rect: Option<[i32; 4]>) {
    if let Some([x, y, w, h]) = rect {
        ctx.apply_scissor_rect(x, y, w, h);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn uniforms_match_their_layouts() {
        assert_eq!(
            std::mem::size_of::<BlurUniforms>(),
            BlurUniforms::declared_size()
        );
        assert_eq!(
            std::mem::size_of::<TonemapUniforms>(),
            TonemapUniforms::declared_size()
        );
        assert!(profile::KERNEL_SAMPLE_COUNTS.iter().all(|&n| n <= MAX_TAPS));
    }

    #[test]
    fn kernel_uniforms_carry_the_profile_and_sum_to_one() {
        for n in profile::KERNEL_SAMPLE_COUNTS {
            let k = kernel_uniform(n);
            for c in 0..3 {
                let sum: f32 = k[..n].iter().map(|t| t[c]).sum();
                assert!((sum - 1.0).abs() < 1e-5, "{n} taps, channel {c}: {sum}");
            }
            assert!(k[n..].iter().all(|t| *t == [0.0; 4]));
            // Symmetric about the centre tap, which sits at 0 mm.
            assert_eq!(k[n / 2][3], 0.0);
            assert!((k[0][3] + k[n - 1][3]).abs() < 1e-5);
        }
    }
}
