//! The GPU half of the diffusion check (src/tools/accuracy/diffusion.rs): the head
//! drawn by the app's own frame (src/gpu/frame.rs) in every diffusion
//! technique, and once more shaded with the CPU reference's diffused
//! irradiance (src/shading/diffusion.rs) through the `Texture` pass, all offscreen
//! and read back as 8-bit images; and, where a dialect writes highp floats,
//! drawn again into a half-float target and read back before any 8-bit
//! rounding.

use glam::Vec3;
use miniquad::{gl, RawId, RenderingBackend, TextureFormat, TextureId, TextureParams};

use crate::assets::HeadAssets;
use crate::gpu::frame::{Frame, HeadRenderer};
use crate::gpu::gl::context::{self, GlInfo};
use crate::gpu::gl::textures;
use crate::gpu::programs::physical::Pass;
use crate::scene::camera::OrbitCamera;
use crate::scene::shadow::SHADOW_MAP_SIZE;
use crate::shading::glsl::Dialect;
use crate::shading::technique::{Look, Technique};
use crate::shading::Terms;
use crate::util::png;

/// What is drawn for one image.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Shot {
    /// A look as the app draws it.
    Look(Look, Technique),
    /// The physical program without diffusion (`Pass::Local`).
    Local(Technique),
    /// The reference: the physical program with the pose's diffused
    /// irradiance map `maps[k]`.
    Reference(Technique, usize),
}

#[derive(Clone, Debug)]
pub struct Pose {
    pub camera: OrbitCamera,
    pub light: Vec3,
    /// The reference's D[E] for this light, one map per visibility
    /// (src/tools/accuracy/diffusion.rs Visibility), `map_size`² texels,
    /// linear, rows from v = 0.
    pub maps: Vec<Vec<[f32; 3]>>,
    pub map_size: u32,
}

#[derive(Clone, Debug)]
pub struct Request {
    pub head: HeadAssets,
    pub poses: Vec<Pose>,
    pub shots: Vec<Shot>,
    pub width: u32,
    pub height: u32,
}

#[derive(Clone, Debug)]
pub struct Outcome {
    pub renderer: String,
    pub gl_version: String,
    pub float_targets: bool,
    /// Per pose, per shot: RGBA8, rows top first.
    pub images: Vec<Vec<Vec<u8>>>,
    /// Per pose, per shot: the same frame before the 8-bit target rounds
    /// it (RGB clamped to [0, 1] as that target clamps, stored at half
    /// precision: steps of at most 1/8 LSB), rows top first; empty where no
    /// dialect writes highp floats or no float target renders.
    pub unrounded: Vec<Vec<Vec<[f32; 3]>>>,
    /// Per pose, the light's depth map the shots were drawn with (window
    /// depths), rows bottom first; None where none was drawn (no
    /// depth-only target renders).
    pub depth_maps: Vec<Option<Vec<f32>>>,
}

/// Draws every shot of every pose offscreen, in the current context (the
/// accuracy run's window, src/tools/accuracy/gpu.rs: one window per process);
/// and once more in `float_dialect`, unrounded, unless that is GLSL 100,
/// whose output is mediump (fp16 whatever the target).
pub fn work(
    ctx: &mut dyn RenderingBackend,
    req: &Request,
    float_dialect: Dialect,
) -> Result<Outcome, String> {
    let info = context::query(ctx, None);
    let mut heads = HeadRenderer::new(ctx, &info, &req.head)?;
    let mut unrounded_heads = match float_dialect {
        Dialect::Es100 => None,
        dialect => Some(Unrounded::new(ctx, &info, dialect, req)?),
    }
    .filter(|u| u.heads.caps.float_targets);
    let (w, h) = (req.width, req.height);
    let (color, pass) = offscreen(ctx, TextureFormat::RGBA8, w, h);
    let mut images = Vec::new();
    let mut unrounded = Vec::new();
    let mut depth_maps = Vec::new();
    for pose in &req.poses {
        let maps: Vec<u32> = pose
            .maps
            .iter()
            .map(|m| float_map(pose.map_size, m))
            .collect();
        let mut per_shot = Vec::new();
        let mut per_unrounded = Vec::new();
        for shot in &req.shots {
            let (look, technique, head_pass, map) = match *shot {
                Shot::Look(l, t) => (l, t, None, 0),
                Shot::Local(t) => (Look::PreIntegrated, t, Some(Pass::Local), 0),
                Shot::Reference(t, k) => (Look::PreIntegrated, t, Some(Pass::Texture), k),
            };
            let Some(&map) = maps.get(map) else {
                return Err(format!("diffusion: the pose has no reference map {map}"));
            };
            // The screen-space pass leaves its own irradiance bound: each
            // shot binds the map it reads.
            heads.set_irradiance_map(TextureId::from_raw_id(RawId::OpenGl(map)));
            let frame = Frame {
                view_proj: pose.camera.view_proj(w as f32, h as f32),
                eye: pose.camera.eye(),
                light: pose.light,
                look,
                technique,
                terms: Terms::ALL_ON,
                head_pass,
            };
            heads.draw(ctx, &frame, Some(pass), w as f32, h as f32, None);
            let mut rgba = vec![0u8; (w * h * 4) as usize];
            ctx.texture_read_pixels(color, &mut rgba);
            // GL reads rows bottom first; the report works top first.
            per_shot.push(png::flip_rows(&rgba, (w * 4) as usize));
            if let Some(u) = &mut unrounded_heads {
                u.heads
                    .set_irradiance_map(TextureId::from_raw_id(RawId::OpenGl(map)));
                per_unrounded.push(u.draw(ctx, &frame, w, h));
            }
        }
        if unrounded_heads.is_some() {
            unrounded.push(per_unrounded);
        }
        // Every shot has the pose's light, so the map is the last drawn.
        depth_maps.push(heads.depth_map_texture().and_then(|t| {
            let n = SHADOW_MAP_SIZE as i32;
            gl_name(ctx, t).map(|id| textures::read_depth_texture(id, n, n))
        }));
        // SAFETY: texture names float_map created and nothing else holds.
        unsafe { gl::glDeleteTextures(maps.len() as i32, maps.as_ptr()) };
        images.push(per_shot);
    }
    ctx.delete_render_pass(pass);
    if let Some(u) = unrounded_heads {
        ctx.delete_render_pass(u.pass);
    }
    Ok(Outcome {
        renderer: info.renderer,
        gl_version: info.version,
        float_targets: heads.caps.float_targets,
        images,
        unrounded,
        depth_maps,
    })
}

/// The GL name of `texture`; None on a backend that is not GL.
fn gl_name(ctx: &mut dyn RenderingBackend, texture: TextureId) -> Option<u32> {
    // SAFETY: only reads the name of a texture the context holds.
    let raw = unsafe { ctx.texture_raw_id(texture) };
    // Irrefutable but where miniquad also has Metal.
    #[allow(irrefutable_let_patterns)]
    let RawId::OpenGl(id) = raw
    else {
        return None;
    };
    Some(id)
}

/// A w x h colour target of `format` with a depth buffer, and its pass.
fn offscreen(
    ctx: &mut dyn RenderingBackend,
    format: TextureFormat,
    w: u32,
    h: u32,
) -> (TextureId, miniquad::RenderPass) {
    let params = |format| TextureParams {
        format,
        width: w,
        height: h,
        ..Default::default()
    };
    let color = ctx.new_render_texture(params(format));
    let depth = ctx.new_render_texture(params(TextureFormat::Depth));
    (color, ctx.new_render_pass(color, Some(depth)))
}

/// The app's renderer in a dialect that writes highp floats, drawing into
/// a half-float target.
struct Unrounded {
    heads: HeadRenderer,
    color: TextureId,
    pass: miniquad::RenderPass,
}

impl Unrounded {
    fn new(
        ctx: &mut dyn RenderingBackend,
        info: &GlInfo,
        dialect: Dialect,
        req: &Request,
    ) -> Result<Unrounded, String> {
        let info = GlInfo {
            dialect,
            ..info.clone()
        };
        let heads = HeadRenderer::new(ctx, &info, &req.head)?;
        let (color, pass) = offscreen(ctx, TextureFormat::RGBA16F, req.width, req.height);
        Ok(Unrounded { heads, color, pass })
    }

    /// One frame, RGB clamped to [0, 1], rows top first.
    fn draw(
        &mut self,
        ctx: &mut dyn RenderingBackend,
        frame: &Frame,
        w: u32,
        h: u32,
    ) -> Vec<[f32; 3]> {
        let (wf, hf) = (w as f32, h as f32);
        self.heads.draw(ctx, frame, Some(self.pass), wf, hf, None);
        let Some(id) = gl_name(ctx, self.color) else {
            return Vec::new();
        };
        let texels = textures::read_float_texture(id, w as i32, h as i32);
        texels
            .chunks_exact(w as usize)
            .rev()
            .flatten()
            .map(|t| [0, 1, 2].map(|c| t[c].clamp(0.0, 1.0)))
            .collect()
    }
}

/// The reference map as a bilinear RGBA32F texture; the caller deletes it
/// (glDeleteTextures).
pub fn float_map(size: u32, map: &[[f32; 3]]) -> u32 {
    let data: Vec<[f32; 4]> = map.iter().map(|c| [c[0], c[1], c[2], 1.0]).collect();
    let n = size as i32;
    textures::float_texture_filtered(n, n, &data, gl::GL_LINEAR)
}
