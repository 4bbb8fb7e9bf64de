//! Colour and data images as the GPU takes them: RGBA8, rows bottom-up.
//!
//! Decoding goes through the `image` crate (PNG and JPEG only). Whatever the
//! file holds (8 or 16 bits, grey, grey + alpha, RGB, RGBA) comes out as RGBA8
//! with row 0 at the bottom; bad files come out as a [`LoadError`] naming the
//! file, never a panic.

use std::io::Cursor;
use std::path::Path;

use crate::assets::import::files::{read_limited, Disk, Files};
use crate::assets::import::LoadError;

/// Files larger than this are refused before reading: a 8192² RGBA PNG with
/// no compression is 256 MiB, and nothing this sample draws needs more.
pub const MAX_IMAGE_FILE_BYTES: u64 = 256 * 1024 * 1024;

/// Widest or tallest image we decode, in pixels. No GL context we target
/// takes more, and the limit stops a forged header from asking for gigabytes.
pub const MAX_IMAGE_SIDE_PX: u32 = 16384;

/// Decoder working memory, in bytes. The `image` crate's default; a 16-bit
/// RGBA 8192² image just fits.
pub const MAX_DECODE_BYTES: u64 = 512 * 1024 * 1024;

/// Albedo for a head whose files name no colour texture: a medium, slightly
/// desaturated skin tone in sRGB, so the shading reads as skin rather than as
/// grey plastic.
pub const NEUTRAL_SKIN_SRGB: [u8; 4] = [205, 160, 140, 255];

/// A tangent-space normal map texel meaning "no perturbation": (0, 0, 1)
/// encoded as n * 0.5 + 0.5 and rounded to 8 bits.
pub const FLAT_NORMAL_TEXEL: [u8; 4] = [128, 128, 255, 255];

/// The normal-map test: mean blue (n.z) at least this high, 0..1. Tangent
/// normals point mostly out of the surface, so real maps sit near 0.9-1.0;
/// a colour map of skin sits near 0.5.
const NORMAL_MAP_MIN_MEAN_BLUE: f32 = 0.7;

/// ... and mean red and green (n.x, n.y) within this distance of 0.5, since
/// tilts in opposite directions average out over a whole map.
const NORMAL_MAP_MAX_XY_BIAS: f32 = 0.1;

/// The normal-map test looks at about this many texels, spread evenly: enough
/// for a stable mean, and fast on a 4096² map.
const NORMAL_MAP_SAMPLES: usize = 65536;

/// An RGBA8 image whose row 0 is the bottom of the picture, so that texture
/// coordinate v = 0 (OBJ convention) samples row 0 once uploaded to GL.
#[derive(Clone, Debug, PartialEq)]
pub struct Image {
    pub width: u32,
    pub height: u32,
    /// `width * height * 4` bytes, row-major from the bottom row up.
    pub rgba: Vec<u8>,
}

impl Image {
    /// A `width` x `height` image filled with one texel.
    pub fn filled(width: u32, height: u32, texel: [u8; 4]) -> Image {
        let rgba = texel
            .iter()
            .copied()
            .cycle()
            .take(width as usize * height as usize * 4)
            .collect();
        Image {
            width,
            height,
            rgba,
        }
    }
}

/// The 1x1 normal map for heads without one: every normal is the surface's.
pub fn flat_normal_map() -> Image {
    Image::filled(1, 1, FLAT_NORMAL_TEXEL)
}

/// Reads and decodes a PNG or JPEG file from the disk.
pub fn load_image(path: &Path) -> Result<Image, LoadError> {
    load_image_from(&Disk, path)
}

/// Reads and decodes a PNG or JPEG file from `files`.
pub fn load_image_from(files: &dyn Files, path: &Path) -> Result<Image, LoadError> {
    let bytes = read_limited(files, path, MAX_IMAGE_FILE_BYTES, "image")?;
    decode_image(&bytes, path)
}

/// Decodes PNG or JPEG bytes; `name` only labels errors.
pub fn decode_image(bytes: &[u8], name: &Path) -> Result<Image, LoadError> {
    let error = |problem: String| LoadError::new(name, problem);
    if bytes.is_empty() {
        return Err(error("empty file, not an image".to_owned()));
    }
    let mut reader = image::ImageReader::new(Cursor::new(bytes))
        .with_guessed_format()
        .map_err(|e| error(format!("cannot read: {e}")))?;
    if reader.format().is_none() {
        return Err(error(format!(
            "not a PNG or JPEG image (starts with {:02x?})",
            &bytes[..bytes.len().min(8)]
        )));
    }
    let mut limits = image::Limits::default();
    limits.max_image_width = Some(MAX_IMAGE_SIDE_PX);
    limits.max_image_height = Some(MAX_IMAGE_SIDE_PX);
    limits.max_alloc = Some(MAX_DECODE_BYTES);
    reader.limits(limits);
    let decoded = reader
        .decode()
        .map_err(|e| error(format!("cannot decode: {}", one_line(&e.to_string()))))?;
    // to_rgba8 widens grey and RGB, and rounds 16-bit channels to 8.
    let mut rgba = decoded.to_rgba8();
    image::imageops::flip_vertical_in_place(&mut rgba);
    let (width, height) = rgba.dimensions();
    if width == 0 || height == 0 {
        return Err(error("image has no pixels".to_owned()));
    }
    Ok(Image {
        width,
        height,
        rgba: rgba.into_raw(),
    })
}

/// The decoder's message on one line: some of the `image` crate's errors
/// end in or contain a newline (a truncated JPEG's "Not enough bytes ...\n",
/// found by tests/fuzz.rs), and a loader error must be one line on stderr.
fn one_line(message: &str) -> String {
    message.split_whitespace().collect::<Vec<_>>().join(" ")
}

/// Shrinks `img` by a box filter until neither side exceeds `max_size`
/// (a GL context's MAX_TEXTURE_SIZE), keeping the aspect ratio; returns it
/// unchanged if it already fits.
///
/// The average is taken on the stored 8-bit values, not in linear light:
/// exact for data maps (normals, specular), and slightly dark on high-contrast
/// colour detail, which is acceptable for a fallback.
pub fn downscale_to_fit(img: Image, max_size: u32) -> Image {
    let max_size = max_size.max(1);
    let (w, h) = (img.width as u64, img.height as u64);
    if img.width <= max_size && img.height <= max_size {
        return img;
    }
    let longest = w.max(h);
    let scaled =
        |side: u64| ((side * max_size as u64 + longest / 2) / longest).clamp(1, max_size as u64);
    let (out_w, out_h) = (scaled(w), scaled(h));
    // Source span [start, end) of output cell i; never empty since out <= in.
    let span =
        |i: u64, out: u64, src: u64| (i * src / out, ((i + 1) * src / out).max(i * src / out + 1));

    let mut rgba = Vec::with_capacity((out_w * out_h * 4) as usize);
    for oy in 0..out_h {
        let (y0, y1) = span(oy, out_h, h);
        for ox in 0..out_w {
            let (x0, x1) = span(ox, out_w, w);
            let mut sum = [0u64; 4];
            for y in y0..y1 {
                let row = (y * w) as usize * 4;
                for texel in img.rgba[row + x0 as usize * 4..row + x1 as usize * 4].chunks_exact(4)
                {
                    for (s, &c) in sum.iter_mut().zip(texel) {
                        *s += c as u64;
                    }
                }
            }
            let count = (y1 - y0) * (x1 - x0);
            rgba.extend(sum.map(|s| ((s + count / 2) / count) as u8));
        }
    }
    Image {
        width: out_w as u32,
        height: out_h as u32,
        rgba,
    }
}

/// Whether `img` looks like a tangent-space normal map (mostly blue, red and
/// green balanced around 0.5). Only for a warning when a map is given as
/// albedo or an albedo as a normal map: the test cannot be sure either way.
pub fn looks_like_normal_map(img: &Image) -> bool {
    let texels = img.rgba.len() / 4;
    if texels == 0 {
        return false;
    }
    let step = (texels / NORMAL_MAP_SAMPLES).max(1);
    let mut sum = [0u64; 3];
    let mut count = 0u64;
    for texel in img.rgba.chunks_exact(4).step_by(step) {
        for (s, &c) in sum.iter_mut().zip(texel) {
            *s += c as u64;
        }
        count += 1;
    }
    let mean = sum.map(|s| s as f32 / (count as f32 * 255.0));
    mean[2] >= NORMAL_MAP_MIN_MEAN_BLUE
        && (mean[0] - 0.5).abs() <= NORMAL_MAP_MAX_XY_BIAS
        && (mean[1] - 0.5).abs() <= NORMAL_MAP_MAX_XY_BIAS
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn downscale_keeps_aspect_and_averages() {
        let mut img = Image::filled(4, 2, [0, 0, 0, 255]);
        // Left half white: the 2x1 result is one white and one black texel.
        for y in 0..2 {
            for x in 0..2 {
                img.rgba[(y * 4 + x) * 4..(y * 4 + x) * 4 + 3].copy_from_slice(&[255; 3]);
            }
        }
        let small = downscale_to_fit(img, 2);
        assert_eq!((small.width, small.height), (2, 1));
        assert_eq!(small.rgba, vec![255, 255, 255, 255, 0, 0, 0, 255]);
    }

    #[test]
    fn downscale_of_a_thin_strip_keeps_one_pixel() {
        let small = downscale_to_fit(Image::filled(1000, 1, [9, 9, 9, 9]), 10);
        assert_eq!((small.width, small.height), (10, 1));
        assert!(small.rgba.iter().all(|&c| c == 9));
    }

    #[test]
    fn flat_normal_map_looks_like_one_and_skin_does_not() {
        assert!(looks_like_normal_map(&flat_normal_map()));
        assert!(!looks_like_normal_map(&Image::filled(
            2,
            2,
            NEUTRAL_SKIN_SRGB
        )));
    }
}
