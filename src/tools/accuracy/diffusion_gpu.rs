//! The GPU half of the diffusion check (src/tools/accuracy/diffusion.rs): the head
//! drawn by the app's own frame (src/gpu/frame.rs) in every diffusion
//! technique, and once more shaded with the CPU reference's diffused
//! irradiance (src/shading/diffusion.rs) through the `Texture` pass, all offscreen
//! and read back as 8-bit images.

use glam::Vec3;
use miniquad::{gl, RawId, RenderingBackend, TextureFormat, TextureId, TextureParams};

use crate::assets::HeadAssets;
use crate::gpu::frame::{Frame, HeadRenderer};
use crate::gpu::gl::context;
use crate::gpu::programs::physical::Pass;
use crate::scene::camera::OrbitCamera;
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
    /// irradiance map.
    Reference(Technique),
}

#[derive(Clone, Debug)]
pub struct Pose {
    pub camera: OrbitCamera,
    pub light: Vec3,
    /// The reference's D[E] for this light, `map_size`² texels, linear,
    /// rows from v = 0.
    pub map: Vec<[f32; 3]>,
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
}

/// Draws every shot of every pose offscreen, in the current context (the
/// accuracy run's window, src/tools/accuracy/gpu.rs: one window per process).
pub fn work(ctx: &mut dyn RenderingBackend, req: &Request) -> Result<Outcome, String> {
    let info = context::query(ctx, None);
    let mut heads = HeadRenderer::new(ctx, &info, &req.head)?;
    let (w, h) = (req.width, req.height);
    let params = |format| TextureParams {
        format,
        width: w,
        height: h,
        ..Default::default()
    };
    let color = ctx.new_render_texture(params(TextureFormat::RGBA8));
    let depth = ctx.new_render_texture(params(TextureFormat::Depth));
    let pass = ctx.new_render_pass(color, Some(depth));
    let mut images = Vec::new();
    for pose in &req.poses {
        let map = float_map(pose.map_size, &pose.map);
        heads.set_irradiance_map(TextureId::from_raw_id(RawId::OpenGl(map)));
        let mut per_shot = Vec::new();
        for shot in &req.shots {
            let (look, technique, head_pass) = match *shot {
                Shot::Look(l, t) => (l, t, None),
                Shot::Local(t) => (Look::PreIntegrated, t, Some(Pass::Local)),
                Shot::Reference(t) => (Look::PreIntegrated, t, Some(Pass::Texture)),
            };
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
            // The screen-space pass leaves its own irradiance bound: put the
            // reference map back for the next shot.
            heads.set_irradiance_map(TextureId::from_raw_id(RawId::OpenGl(map)));
            let mut rgba = vec![0u8; (w * h * 4) as usize];
            ctx.texture_read_pixels(color, &mut rgba);
            // GL reads rows bottom first; the report works top first.
            per_shot.push(png::flip_rows(&rgba, (w * 4) as usize));
        }
        // SAFETY: a texture name float_map created and nothing else holds.
        unsafe { gl::glDeleteTextures(1, &map) };
        images.push(per_shot);
    }
    ctx.delete_render_pass(pass);
    Ok(Outcome {
        renderer: info.renderer,
        gl_version: info.version,
        float_targets: heads.caps.float_targets,
        images,
    })
}

/// The reference map as a bilinear RGBA32F texture; the caller deletes it
/// (glDeleteTextures).
pub fn float_map(size: u32, map: &[[f32; 3]]) -> u32 {
    let data: Vec<[f32; 4]> = map.iter().map(|c| [c[0], c[1], c[2], 1.0]).collect();
    let n = size as i32;
    crate::gpu::gl::textures::float_texture_filtered(n, n, &data, gl::GL_LINEAR)
}
