//! Uploading the head's images.

use miniquad::{
    FilterMode, MipmapFilterMode, RenderingBackend, TextureAccess, TextureFormat, TextureId,
    TextureKind, TextureParams, TextureSource, TextureWrap,
};

use crate::images::Image;

/// How a texture is sampled.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Sampling {
    /// Trilinear with mipmaps: colour and normal maps seen at any size.
    Trilinear,
    /// Bilinear, no mipmaps, repeating: the noise texture, which is data.
    BilinearRepeat,
}

pub fn upload(ctx: &mut dyn RenderingBackend, img: &Image, sampling: Sampling) -> TextureId {
    let mips = sampling == Sampling::Trilinear;
    let params = TextureParams {
        kind: TextureKind::Texture2D,
        format: TextureFormat::RGBA8,
        wrap: match sampling {
            Sampling::Trilinear => TextureWrap::Clamp,
            Sampling::BilinearRepeat => TextureWrap::Repeat,
        },
        min_filter: FilterMode::Linear,
        mag_filter: FilterMode::Linear,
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
