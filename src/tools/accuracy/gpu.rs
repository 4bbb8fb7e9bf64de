//! The accuracy run's GPU side (docs/ACCURACY.md): its own window and
//! EventHandler, [`AccuracyRun`], which does every pass in its first draw()
//! and quits. Two kinds of work:
//!
//! - probe jobs: shaders/probe.frag evaluates skin.frag's maths on inputs
//!   read from RGBA32F data textures, one input set per pixel, into an
//!   RGBA32F target read back as floats (shaders/probe_physical.frag does
//!   the same for functions of skin_physical.glsl: functions_gpu.rs);
//! - the head frame: the skin shader (the full program of
//!   [`glsl::skin_sources`], textures bilinear without mipmaps) renders the
//!   head into an RGBA8 target, and shaders/capture.frag, behind skin.vert
//!   unchanged, captures what skin.frag received at each pixel.
//!
//! miniquad has no RGBA32F format, so float textures and targets are made
//! with raw GL in the small `unsafe` helpers at the end of this file.

use std::sync::{Arc, Mutex};

use glam::Vec3;
use miniquad::{
    gl, window, Bindings, BufferLayout, BufferSource, BufferType, BufferUsage, EventHandler,
    PassAction, Pipeline, PipelineParams, RawId, RenderingBackend, ShaderMeta, TextureId,
    UniformDesc, UniformType, UniformsSource, VertexAttribute, VertexFormat,
};

use crate::assets::HeadAssets;
use crate::gpu::gl::context;
use crate::gpu::gl::textures::{self, Sampling};
use crate::gpu::programs::quad;
use crate::gpu::programs::skin;
use crate::gpu::programs::{self, uniform_block};
use crate::scene::camera::OrbitCamera;
use crate::scene::light::Light;
use crate::shading::glsl::{self, Dialect};
use crate::shading::reference::{FragmentInputs, Params};
use crate::shading::Model;

/// Probe targets are at most this wide, in pixels; jobs wrap into rows.
pub const PROBE_WIDTH: usize = 256;

/// Draws the full-screen quad with `pipeline` into a new RGBA32F target of
/// `w` x `h` and reads it back, one RGBA float per pixel, rows bottom first.
pub fn quad_to_floats(
    ctx: &mut dyn RenderingBackend,
    pipeline: &Pipeline,
    bindings: &Bindings,
    uniforms: UniformsSource,
    w: usize,
    h: usize,
) -> Result<Vec<[f32; 4]>, String> {
    let target = Target::new(w as i32, h as i32, true)?;
    target.begin(ctx);
    ctx.apply_pipeline(pipeline);
    ctx.apply_bindings(bindings);
    ctx.apply_uniforms(uniforms);
    ctx.draw(0, quad::QUAD_INDICES, 1);
    ctx.end_render_pass();
    let out = target.read_f32();
    target.delete();
    Ok(out)
}

/// One probe pass: `inputs` shaded by `model` with `params`.
#[derive(Clone, Debug)]
pub struct ProbeJob {
    pub model: Model,
    /// false: skin_common.glsl without its guards (glsl::unguarded_common).
    pub guarded: bool,
    /// true: write shade()'s linear result; false: encode(shade()).
    pub linear: bool,
    pub params: Params,
    pub inputs: Vec<FragmentInputs>,
}

/// The head frame to render and capture.
#[derive(Clone, Debug)]
pub struct HeadJob {
    pub head: HeadAssets,
    pub camera: OrbitCamera,
    pub light: Light,
    pub width: u32,
    pub height: u32,
    pub models: Vec<Model>,
    pub params: Params,
}

#[derive(Clone, Debug)]
pub struct Request {
    pub probes: Vec<ProbeJob>,
    pub head: Option<HeadJob>,
    pub glsl: Option<Dialect>,
    /// The diffusion check (src/tools/accuracy/diffusion_gpu.rs), in the same window.
    pub diffusion: Option<crate::tools::accuracy::diffusion_gpu::Request>,
    /// The physical shader's functions (src/tools/accuracy/functions_gpu.rs).
    pub functions: Option<crate::tools::accuracy::functions_gpu::Request>,
}

/// What skin.frag received at each pixel, bottom row first, and the images
/// the skin shader drew.
#[derive(Clone, Debug)]
pub struct HeadCapture {
    pub width: u32,
    pub height: u32,
    /// (v_uv, 0, covered): alpha 1 where the head covers the pixel.
    pub uv: Vec<[f32; 4]>,
    pub light_ts: Vec<[f32; 4]>,
    pub view_ts: Vec<[f32; 4]>,
    /// skin.frag's texture fetches as the GPU filtered them (texel values
    /// before decode; the scatter layers at the jittered coordinates), so
    /// the reference can shade exactly what the GPU shaded.
    pub texels: GpuTexels,
    /// RGBA8, one per requested model.
    pub images: Vec<(Model, Vec<u8>)>,
    /// The uniforms the frame was drawn with (world-space light and eye).
    pub light_pos: Vec3,
    pub eye_pos: Vec3,
}

/// Per pixel, bottom row first: what texture2D returned in skin.frag.
#[derive(Clone, Debug, Default)]
pub struct GpuTexels {
    pub noise: Vec<[f32; 4]>,
    pub normal: Vec<[f32; 4]>,
    pub dermal: Vec<[f32; 4]>,
    pub epidermal: Vec<[f32; 4]>,
    pub subdermal: Vec<[f32; 4]>,
}

impl GpuTexels {
    /// Pixel `i`'s fetches as the reference's fragment inputs, with the
    /// captured varyings: what skin.frag shaded there.
    pub fn inputs(&self, i: usize, light_ts: [f64; 3], view_ts: [f64; 3]) -> FragmentInputs {
        let f3 = |v: [f32; 4]| [v[0] as f64, v[1] as f64, v[2] as f64];
        FragmentInputs {
            normal_texel: f3(self.normal[i]),
            noise_texel: self.noise[i].map(|x| x as f64),
            dermal_texel: f3(self.dermal[i]),
            epidermal_texel: f3(self.epidermal[i]),
            subdermal_texel: f3(self.subdermal[i]),
            light_ts,
            view_ts,
        }
    }
}

#[derive(Clone, Debug)]
pub struct Outcome {
    pub renderer: String,
    pub gl_version: String,
    pub dialect: Dialect,
    /// The dialect of the probe and capture programs (see
    /// [`float_output_dialect`]).
    pub float_dialect: Dialect,
    /// One per probe job, in order: RGBA floats, one per input.
    pub probes: Vec<Vec<[f32; 4]>>,
    pub head: Option<HeadCapture>,
    pub diffusion: Option<Result<crate::tools::accuracy::diffusion_gpu::Outcome, String>>,
    pub functions: Option<Result<crate::tools::accuracy::functions_gpu::Outcome, String>>,
}

type Slot = Arc<Mutex<Option<Result<Outcome, String>>>>;

/// Opens a small window, runs the request, returns what the GPU computed.
pub fn run(req: Request) -> Result<Outcome, String> {
    let slot: Slot = Arc::new(Mutex::new(None));
    let inner = slot.clone();
    // Everything renders offscreen: the window only carries the context.
    let conf = context::window_conf("skin-sample accuracy", (64, 64), 0);
    miniquad::start(conf, move || {
        Box::new(AccuracyRun {
            ctx: window::new_rendering_backend(),
            req: Some(req),
            slot: inner,
        })
    });
    let result = slot
        .lock()
        .map_err(|_| "accuracy: the GPU run panicked".to_string())?
        .take();
    result.unwrap_or_else(|| Err("accuracy: the window closed before the run".into()))
}

/// The accuracy run's EventHandler: all passes in the first draw().
pub struct AccuracyRun {
    ctx: Box<dyn RenderingBackend>,
    req: Option<Request>,
    slot: Slot,
}

impl EventHandler for AccuracyRun {
    fn update(&mut self) {}

    fn draw(&mut self) {
        if let Some(req) = self.req.take() {
            let result = self.work(&req);
            if let Ok(mut s) = self.slot.lock() {
                *s = Some(result);
            }
            window::order_quit();
        }
    }
}

impl AccuracyRun {
    fn work(&mut self, req: &Request) -> Result<Outcome, String> {
        let info = context::query(&*self.ctx, req.glsl);
        let float_dialect = float_output_dialect(&self.ctx.info().glsl_support, info.dialect);
        let mut probes = Vec::with_capacity(req.probes.len());
        if !req.probes.is_empty() {
            let probe = Probe::new(&mut *self.ctx, float_dialect)?;
            for job in &req.probes {
                probes.push(probe.run(&mut *self.ctx, job)?);
            }
        }
        let functions = req
            .functions
            .as_ref()
            .map(|f| crate::tools::accuracy::functions_gpu::work(&mut *self.ctx, float_dialect, f));
        let head = match &req.head {
            Some(job) => Some(self.head_frame(info.dialect, float_dialect, job)?),
            None => None,
        };
        let diffusion = req
            .diffusion
            .as_ref()
            .map(|d| crate::tools::accuracy::diffusion_gpu::work(&mut *self.ctx, d, float_dialect));
        Ok(Outcome {
            renderer: info.renderer,
            gl_version: info.version,
            dialect: info.dialect,
            float_dialect,
            probes,
            head,
            diffusion,
            functions,
        })
    }

    /// The head pass of Stage::draw_scene (without the light marker) with
    /// bilinear, mip-free textures, then the captures of skin.frag's inputs.
    fn head_frame(
        &mut self,
        dialect: Dialect,
        float_dialect: Dialect,
        job: &HeadJob,
    ) -> Result<HeadCapture, String> {
        let ctx = &mut *self.ctx;
        let k = skin::constants();
        let head = &job.head;
        let verts = skin::vertices(head);
        let vb = ctx.new_buffer(
            BufferType::VertexBuffer,
            BufferUsage::Immutable,
            BufferSource::slice(&verts),
        );
        let ib = ctx.new_buffer(
            BufferType::IndexBuffer,
            BufferUsage::Immutable,
            BufferSource::slice(&head.mesh.indices),
        );
        let images = vec![
            textures::upload(ctx, &head.dermal, Sampling::BilinearClamp),
            textures::upload(ctx, &head.epidermal, Sampling::BilinearClamp),
            textures::upload(ctx, &head.subdermal, Sampling::BilinearClamp),
            textures::upload(ctx, &head.normal, Sampling::BilinearClamp),
            textures::upload(ctx, &head.noise, Sampling::BilinearRepeat),
        ];
        let bindings = Bindings {
            vertex_buffers: vec![vb],
            index_buffer: ib,
            images,
        };
        let count = head.mesh.indices.len() as i32;
        let (w, h) = (job.width, job.height);
        let p = &job.params;
        let light_pos = job.light.position();
        let eye_pos = job.camera.eye();
        let view_proj = job.camera.view_proj(w as f32, h as f32);
        let u = skin::Uniforms {
            vertex: skin::VertexUniforms::new(view_proj, light_pos, eye_pos),
            material: material(p),
        };

        let mut out_images = Vec::new();
        let target = Target::new(w as i32, h as i32, false)?;
        for &model in &job.models {
            // The app's own dialect: the image the user sees. (Rendering it
            // with GLSL 330 instead measured the same error table.)
            let (vs, fs) = glsl::skin_sources(dialect, model.define(), &k);
            let label = format!("accuracy skin shader ({})", model.name());
            let pipeline = skin::new_pipeline(ctx, &vs, &fs, true, &label)?;
            target.begin(ctx);
            ctx.apply_pipeline(&pipeline);
            ctx.apply_bindings(&bindings);
            ctx.apply_uniforms(UniformsSource::table(&u));
            ctx.draw(0, count, 1);
            ctx.end_render_pass();
            out_images.push((model, target.read_u8()));
            ctx.delete_pipeline(pipeline);
        }
        target.delete();

        let (vs, fs) = glsl::capture_sources(float_dialect, &k);
        let capture = new_capture_pipeline(ctx, &vs, &fs)?;
        let ftarget = Target::new(w as i32, h as i32, true)?;
        let mut captured = Vec::new();
        // shaders/capture.frag's u_what: 0-2 the varyings, 3-7 the fetches.
        for what in 0..CAPTURES {
            let cu = CaptureUniforms {
                skin: u,
                u_what: what as f32,
            };
            ftarget.begin(ctx);
            ctx.apply_pipeline(&capture);
            ctx.apply_bindings(&bindings);
            ctx.apply_uniforms(UniformsSource::table(&cu));
            ctx.draw(0, count, 1);
            ctx.end_render_pass();
            captured.push(ftarget.read_f32());
        }
        ftarget.delete();
        ctx.delete_pipeline(capture);
        for t in &bindings.images {
            ctx.delete_texture(*t);
        }
        ctx.delete_buffer(vb);
        ctx.delete_buffer(ib);
        let mut next = captured.into_iter();
        let mut take = || next.next().unwrap_or_default();
        let (uv, light_ts, view_ts) = (take(), take(), take());
        let texels = GpuTexels {
            noise: take(),
            normal: take(),
            dermal: take(),
            epidermal: take(),
            subdermal: take(),
        };
        Ok(HeadCapture {
            width: w,
            height: h,
            uv,
            light_ts,
            view_ts,
            texels,
            images: out_images,
            light_pos,
            eye_pos,
        })
    }
}

/// The dialect for passes that write floats. GLSL ES 1.00 declares
/// gl_FragColor mediump, and Mesa honours it: under `#version 100` an
/// RGBA32F target receives fp16-rounded values (measured: 85.6875, inf for
/// 1e6). The probe and the capture therefore use a dialect whose declared
/// output takes the highp default: 330 on desktop, 300 es on GLES3/WebGL2;
/// only without either do they fall back to `fallback`.
pub fn float_output_dialect(s: &miniquad::GlslSupport, fallback: Dialect) -> Dialect {
    if cfg!(not(target_arch = "wasm32")) && s.v330 {
        Dialect::Core330
    } else if s.v300es {
        Dialect::Es300
    } else {
        fallback
    }
}

// ---- the probe program ----

pub const PROBE_IMAGES: [&str; 6] = [
    "u_in_normal",
    "u_in_light",
    "u_in_view",
    "u_in_dermal",
    "u_in_epidermal",
    "u_in_subdermal",
];

uniform_block! {
    /// Field order and names follow `probe_meta()` and the GLSL exactly.
    pub struct ProbeUniforms {
        material: skin::MaterialUniforms = block,
        u_size: [f32; 2] = Float2,
        u_linear: f32 = Float1,
    }
}

/// The reference's material as shade() reads it on the GPU.
fn material(p: &Params) -> skin::MaterialUniforms {
    let f4 = |v: [f64; 3]| [v[0] as f32, v[1] as f32, v[2] as f32, 1.0];
    skin::MaterialUniforms {
        u_ambient: f4(p.ambient),
        u_diffuse: f4(p.diffuse),
        u_specular: f4(p.specular),
        u_light_color: f4(p.light_color),
        u_specular_power: p.specular_power as f32,
        u_terms: p.terms.map(|t| t as f32),
    }
}

pub fn probe_meta() -> ShaderMeta {
    ShaderMeta {
        images: PROBE_IMAGES.iter().map(|s| s.to_string()).collect(),
        uniforms: ProbeUniforms::layout(),
    }
}

/// The capture program's uniforms: the skin vertex stage's, then u_what.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CaptureUniforms {
    pub skin: skin::Uniforms,
    pub u_what: f32,
}

/// Capture passes: v_uv, v_light_ts, v_view_ts, then the five fetches.
const CAPTURES: usize = 8;

pub fn capture_meta() -> ShaderMeta {
    // The skin shader's samplers too: the capture repeats skin.frag's fetches.
    let mut m = skin::meta();
    m.uniforms
        .uniforms
        .push(UniformDesc::new("u_what", UniformType::Float1));
    m
}

fn new_capture_pipeline(
    ctx: &mut dyn RenderingBackend,
    vs: &str,
    fs: &str,
) -> Result<Pipeline, String> {
    // The skin pipeline's state, so the same fragments win the depth test.
    skin::new_pipeline_with(ctx, vs, fs, true, capture_meta(), "accuracy capture shader")
}

/// The probe programs (each model, guarded and not) and a full-screen quad.
struct Probe {
    pipelines: Vec<(Model, bool, Pipeline)>,
    quad: Bindings,
}

impl Probe {
    fn new(ctx: &mut dyn RenderingBackend, dialect: Dialect) -> Result<Probe, String> {
        let k = skin::constants();
        let bare = glsl::unguarded_common()
            .ok_or("accuracy: skin_common.glsl's guards changed; update glsl::GUARDS")?;
        let mut pipelines = Vec::new();
        for model in Model::ALL {
            for guarded in [true, false] {
                let common = if guarded { glsl::SKIN_COMMON } else { &bare };
                let (vs, fs) = glsl::probe_sources(dialect, model.define(), &k, common);
                let shader = programs::shader(
                    ctx,
                    &format!("accuracy probe ({})", model.name()),
                    &vs,
                    &fs,
                    probe_meta(),
                )?;
                let pipeline = ctx.new_pipeline(
                    &[BufferLayout::default()],
                    &[VertexAttribute::new("in_pos", VertexFormat::Float2)],
                    shader,
                    PipelineParams::default(),
                );
                pipelines.push((model, guarded, pipeline));
            }
        }
        Ok(Probe {
            pipelines,
            quad: quad::unit_quad(ctx),
        })
    }

    fn run(&self, ctx: &mut dyn RenderingBackend, job: &ProbeJob) -> Result<Vec<[f32; 4]>, String> {
        let n = job.inputs.len();
        if n == 0 {
            return Ok(Vec::new());
        }
        let w = n.min(PROBE_WIDTH);
        let h = n.div_ceil(w);
        let pad = |v: Vec<[f32; 4]>| {
            let mut v = v;
            v.resize(w * h, [0.5, 0.5, 1.0, 0.5]);
            v
        };
        let f3 = |v: [f64; 3], a: f64| [v[0] as f32, v[1] as f32, v[2] as f32, a as f32];
        let take =
            |f: &dyn Fn(&FragmentInputs) -> [f32; 4]| pad(job.inputs.iter().map(f).collect());
        let data = [
            take(&|i| f3(i.normal_texel, i.noise_texel[3])),
            take(&|i| f3(i.light_ts, 0.0)),
            take(&|i| f3(i.view_ts, 0.0)),
            take(&|i| f3(i.dermal_texel, 1.0)),
            take(&|i| f3(i.epidermal_texel, 1.0)),
            take(&|i| f3(i.subdermal_texel, 1.0)),
        ];
        let raw: Vec<u32> = data
            .iter()
            .map(|d| textures::float_texture(w as i32, h as i32, d))
            .collect();
        let Some((_, _, pipeline)) = self
            .pipelines
            .iter()
            .find(|(m, g, _)| *m == job.model && *g == job.guarded)
        else {
            return Err("accuracy: no probe pipeline".into());
        };
        let u = ProbeUniforms {
            material: material(&job.params),
            u_size: [w as f32, h as f32],
            u_linear: if job.linear { 1.0 } else { 0.0 },
        };
        let mut bindings = self.quad.clone();
        bindings.images = raw
            .iter()
            .map(|&id| TextureId::from_raw_id(RawId::OpenGl(id)))
            .collect();
        let mut out = quad_to_floats(ctx, pipeline, &bindings, UniformsSource::table(&u), w, h)?;
        for id in raw {
            textures::delete_raw_texture(id);
        }
        out.truncate(n);
        Ok(out)
    }
}

// ---- raw GL: float targets (miniquad has no RGBA32F) ----

/// An offscreen colour (RGBA8 or RGBA32F) + 24-bit depth framebuffer.
pub(super) struct Target {
    fbo: u32,
    color: u32,
    depth: u32,
    width: i32,
    height: i32,
    float: bool,
}

impl Target {
    pub(super) fn new(width: i32, height: i32, float: bool) -> Result<Target, String> {
        let mut t = Target {
            fbo: 0,
            color: 0,
            depth: 0,
            width,
            height,
            float,
        };
        // SAFETY: new GL names, storage allocated with no data; the
        // framebuffer and texture bindings are restored before returning.
        let status = unsafe {
            let (mut prev_fb, mut prev_tex) = (0, 0);
            gl::glGetIntegerv(gl::GL_FRAMEBUFFER_BINDING, &mut prev_fb);
            gl::glGetIntegerv(textures::GL_TEXTURE_BINDING_2D, &mut prev_tex);
            gl::glGenTextures(1, &mut t.color);
            gl::glBindTexture(gl::GL_TEXTURE_2D, t.color);
            let (internal, ty) = if float {
                (gl::GL_RGBA32F, gl::GL_FLOAT)
            } else {
                (gl::GL_RGBA8, gl::GL_UNSIGNED_BYTE)
            };
            gl::glTexImage2D(
                gl::GL_TEXTURE_2D,
                0,
                internal as i32,
                width,
                height,
                0,
                gl::GL_RGBA,
                ty,
                std::ptr::null(),
            );
            gl::glTexParameteri(
                gl::GL_TEXTURE_2D,
                gl::GL_TEXTURE_MIN_FILTER,
                gl::GL_NEAREST as i32,
            );
            gl::glBindTexture(gl::GL_TEXTURE_2D, prev_tex as u32);
            gl::glGenRenderbuffers(1, &mut t.depth);
            gl::glBindRenderbuffer(gl::GL_RENDERBUFFER, t.depth);
            gl::glRenderbufferStorage(gl::GL_RENDERBUFFER, gl::GL_DEPTH_COMPONENT24, width, height);
            gl::glGenFramebuffers(1, &mut t.fbo);
            gl::glBindFramebuffer(gl::GL_FRAMEBUFFER, t.fbo);
            gl::glFramebufferTexture2D(
                gl::GL_FRAMEBUFFER,
                gl::GL_COLOR_ATTACHMENT0,
                gl::GL_TEXTURE_2D,
                t.color,
                0,
            );
            gl::glFramebufferRenderbuffer(
                gl::GL_FRAMEBUFFER,
                gl::GL_DEPTH_ATTACHMENT,
                gl::GL_RENDERBUFFER,
                t.depth,
            );
            let status = gl::glCheckFramebufferStatus(gl::GL_FRAMEBUFFER);
            gl::glBindFramebuffer(gl::GL_FRAMEBUFFER, prev_fb as u32);
            status
        };
        if status != gl::GL_FRAMEBUFFER_COMPLETE {
            t.delete();
            return Err(format!(
                "accuracy: {} {width}x{height} render target incomplete (GL status {status:#x})",
                if float { "RGBA32F" } else { "RGBA8" }
            ));
        }
        Ok(t)
    }

    /// Starts a miniquad pass drawing into this target, cleared to 0 and
    /// depth 1. End it with `ctx.end_render_pass()`.
    pub(super) fn begin(&self, ctx: &mut dyn RenderingBackend) {
        ctx.begin_default_pass(PassAction::Nothing);
        // SAFETY: binds a complete framebuffer this file owns; depth writes
        // must be on for the depth clear (the skin pipelines keep them on).
        unsafe {
            gl::glBindFramebuffer(gl::GL_FRAMEBUFFER, self.fbo);
            // begin_default_pass set the window's viewport and scissor box.
            gl::glViewport(0, 0, self.width, self.height);
            gl::glScissor(0, 0, self.width, self.height);
            gl::glDepthMask(1);
        }
        ctx.clear(Some((0.0, 0.0, 0.0, 0.0)), Some(1.0), None);
    }

    fn read<T: Copy + Default>(&self, ty: u32) -> Vec<[T; 4]> {
        let mut out = vec![[T::default(); 4]; (self.width * self.height) as usize];
        // SAFETY: reads exactly width*height RGBA texels of type T into a
        // buffer of that size; the framebuffer binding is restored.
        unsafe {
            let mut prev = 0;
            gl::glGetIntegerv(gl::GL_FRAMEBUFFER_BINDING, &mut prev);
            gl::glBindFramebuffer(gl::GL_FRAMEBUFFER, self.fbo);
            gl::glPixelStorei(textures::GL_PACK_ALIGNMENT, 4);
            gl::glReadPixels(
                0,
                0,
                self.width,
                self.height,
                gl::GL_RGBA,
                ty,
                out.as_mut_ptr() as *mut _,
            );
            gl::glBindFramebuffer(gl::GL_FRAMEBUFFER, prev as u32);
        }
        out
    }

    pub(super) fn read_f32(&self) -> Vec<[f32; 4]> {
        debug_assert!(self.float);
        self.read::<f32>(gl::GL_FLOAT)
    }

    fn read_u8(&self) -> Vec<u8> {
        debug_assert!(!self.float);
        self.read::<u8>(gl::GL_UNSIGNED_BYTE).concat()
    }

    pub(super) fn delete(&self) {
        // SAFETY: names this target created; deleting 0 is a no-op.
        unsafe {
            gl::glDeleteFramebuffers(1, &self.fbo);
            gl::glDeleteRenderbuffers(1, &self.depth);
            gl::glDeleteTextures(1, &self.color);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn uniforms_are_tightly_packed_in_layout_order() {
        assert_eq!(
            std::mem::size_of::<ProbeUniforms>(),
            ProbeUniforms::declared_size()
        );
        assert_eq!(
            std::mem::size_of::<CaptureUniforms>(),
            crate::gpu::programs::declared_size(&capture_meta().uniforms)
        );
    }
}
