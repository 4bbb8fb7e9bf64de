//! Uploading the head's images.

use miniquad::gl;
use miniquad::{
    FilterMode, MipmapFilterMode, RenderingBackend, TextureAccess, TextureFormat, TextureId,
    TextureKind, TextureParams, TextureSource, TextureWrap,
};

use crate::assets::import::images::{self, Image};
use crate::assets::HeadAssets;

/// How a texture is sampled.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Sampling {
    /// Trilinear with mipmaps: colour and normal maps seen at any size.
    Trilinear,
    /// Bilinear, no mipmaps, repeating: the noise texture, which is data.
    BilinearRepeat,
    /// Bilinear, no mipmaps, clamped: the colour and normal maps in the
    /// accuracy run, so the CPU reference can filter exactly as GL does
    /// (src/shading/reference.rs, Texture::sample).
    BilinearClamp,
    /// Nearest, clamped: data whose texels must not blend (a packed stretch
    /// map, whose bytes are the halves of 16-bit numbers).
    NearestClamp,
}

pub fn upload(ctx: &mut dyn RenderingBackend, img: &Image, sampling: Sampling) -> TextureId {
    let mips = sampling == Sampling::Trilinear;
    let filter = if sampling == Sampling::NearestClamp {
        FilterMode::Nearest
    } else {
        FilterMode::Linear
    };
    let params = TextureParams {
        kind: TextureKind::Texture2D,
        format: TextureFormat::RGBA8,
        wrap: match sampling {
            Sampling::BilinearRepeat => TextureWrap::Repeat,
            _ => TextureWrap::Clamp,
        },
        min_filter: filter,
        mag_filter: filter,
        mipmap_filter: if mips {
            MipmapFilterMode::Linear
        } else {
            MipmapFilterMode::None
        },
        width: img.width,
        height: img.height,
        allocate_mipmaps: mips,
        sample_count: 1,
    };
    let t = ctx.new_texture(
        TextureAccess::Static,
        TextureSource::Bytes(&img.rgba),
        params,
    );
    if mips {
        ctx.texture_generate_mipmaps(t);
    }
    t
}

/// Shrinks any of the head's images that is larger than the context takes
/// (GL_MAX_TEXTURE_SIZE, [`crate::gpu::gl::context::GlInfo`]): uploading one
/// would fail with GL_INVALID_VALUE and sample as black. Returns a note per
/// image shrunk, for stderr.
pub fn fit_head(head: &mut HeadAssets, max_texture_size: u32) -> Vec<String> {
    let mut notes = Vec::new();
    for (name, img) in [
        ("colour map", &mut head.dermal),
        ("epidermal layer", &mut head.epidermal),
        ("subdermal layer", &mut head.subdermal),
        ("normal map", &mut head.normal),
        ("noise", &mut head.noise),
    ] {
        if img.width > max_texture_size || img.height > max_texture_size {
            let (w, h) = (img.width, img.height);
            *img = images::downscale_to_fit(
                std::mem::replace(img, Image::filled(0, 0, [0; 4])),
                max_texture_size,
            );
            notes.push(format!(
                "{name}: {w}x{h} is larger than this GL context's maximum texture size \
                 {max_texture_size}: downscaled to {}x{}",
                img.width, img.height
            ));
        }
    }
    notes
}

// ---- raw GL: float textures (miniquad 0.4.11 cannot upload float data) ----

/// Not exported by miniquad::gl.
pub const GL_TEXTURE_BINDING_2D: u32 = 0x8069;

/// An RGBA32F texture holding `data` (w x h, bottom row first), sampled
/// nearest and clamped, so texel centres read back exactly. The previous
/// 2D binding is restored, so miniquad's texture cache stays true.
pub fn float_texture(w: i32, h: i32, data: &[[f32; 4]]) -> u32 {
    float_texture_filtered(w, h, data, gl::GL_NEAREST)
}

/// An RGBA32F texture of `data` (w*h texels, rows from v = 0), clamped,
/// with `filter` (GL_NEAREST or GL_LINEAR): raw GL, since miniquad 0.4.11
/// cannot upload float data. The caller deletes it (glDeleteTextures).
pub fn float_texture_filtered(w: i32, h: i32, data: &[[f32; 4]], filter: u32) -> u32 {
    assert_eq!(data.len(), (w * h) as usize);
    let mut id = 0;
    // SAFETY: a new texture name, uploaded from a slice of exactly w*h RGBA
    // floats; only the 2D binding of the active unit changes, and is put back.
    unsafe {
        let mut prev = 0;
        gl::glGetIntegerv(GL_TEXTURE_BINDING_2D, &mut prev);
        gl::glGenTextures(1, &mut id);
        gl::glBindTexture(gl::GL_TEXTURE_2D, id);
        gl::glPixelStorei(gl::GL_UNPACK_ALIGNMENT, 4);
        gl::glTexImage2D(
            gl::GL_TEXTURE_2D,
            0,
            gl::GL_RGBA32F as i32,
            w,
            h,
            0,
            gl::GL_RGBA,
            gl::GL_FLOAT,
            data.as_ptr() as *const _,
        );
        for (pname, v) in [
            (gl::GL_TEXTURE_MIN_FILTER, filter),
            (gl::GL_TEXTURE_MAG_FILTER, filter),
            (gl::GL_TEXTURE_WRAP_S, gl::GL_CLAMP_TO_EDGE),
            (gl::GL_TEXTURE_WRAP_T, gl::GL_CLAMP_TO_EDGE),
        ] {
            gl::glTexParameteri(gl::GL_TEXTURE_2D, pname, v as i32);
        }
        gl::glBindTexture(gl::GL_TEXTURE_2D, prev as u32);
    }
    id
}

/// Reads a depth texture (`texture`, w x h) back as window depths in [0, 1],
/// rows bottom first (desktop GL: GLES cannot read depth back).
pub fn read_depth_texture(texture: u32, w: i32, h: i32) -> Vec<f32> {
    let mut out = vec![0.0f32; (w * h) as usize];
    read_through_framebuffer(
        texture,
        gl::GL_DEPTH_ATTACHMENT,
        gl::GL_DEPTH_COMPONENT,
        (w, h),
        &mut out,
    );
    out
}

/// Reads a float colour texture (`texture`, w x h: RGBA16F or RGBA32F)
/// back as RGBA f32 texels, rows bottom first: miniquad 0.4.11 reads back
/// 8-bit data only.
pub fn read_float_texture(texture: u32, w: i32, h: i32) -> Vec<[f32; 4]> {
    let mut out = vec![[0.0f32; 4]; (w * h) as usize];
    read_through_framebuffer(
        texture,
        gl::GL_COLOR_ATTACHMENT0,
        gl::GL_RGBA,
        (w, h),
        out.as_flattened_mut(),
    );
    out
}

/// glReadPixels of `texture` as floats of `format`, through a framebuffer
/// of its own with the texture at `attachment`; the framebuffer binding is
/// restored. `out` holds exactly w * h texels of `format`.
fn read_through_framebuffer(
    texture: u32,
    attachment: u32,
    format: u32,
    (w, h): (i32, i32),
    out: &mut [f32],
) {
    let components = if format == gl::GL_RGBA { 4 } else { 1 };
    assert_eq!(out.len(), (w * h * components) as usize);
    // SAFETY: a new framebuffer name with the texture as its only
    // attachment; glReadPixels writes exactly w * h texels of `format` as
    // floats, which `out` holds (asserted); the framebuffer is deleted and
    // the previous binding restored.
    unsafe {
        let (mut prev, mut fbo) = (0, 0);
        gl::glGetIntegerv(gl::GL_FRAMEBUFFER_BINDING, &mut prev);
        gl::glGenFramebuffers(1, &mut fbo);
        gl::glBindFramebuffer(gl::GL_FRAMEBUFFER, fbo);
        gl::glFramebufferTexture2D(
            gl::GL_FRAMEBUFFER,
            attachment,
            gl::GL_TEXTURE_2D,
            texture,
            0,
        );
        gl::glPixelStorei(GL_PACK_ALIGNMENT, 4);
        gl::glReadPixels(0, 0, w, h, format, gl::GL_FLOAT, out.as_mut_ptr() as *mut _);
        gl::glBindFramebuffer(gl::GL_FRAMEBUFFER, prev as u32);
        gl::glDeleteFramebuffers(1, &fbo);
    }
}

/// Not exported by miniquad::gl.
pub const GL_PACK_ALIGNMENT: u32 = 0x0D05;

pub fn delete_raw_texture(id: u32) {
    // SAFETY: a texture name made by this module (raw GL) that the caller
    // owns and no longer uses.
    unsafe { gl::glDeleteTextures(1, &id) }
}
