//! Work moved out of the frame (docs/PERFORMANCE.md): the paper model's layer sums baked
//! into two textures at load, and a decimated index buffer for level of
//! detail. Plain code, no GL: src/gpu/programs/skin.rs uploads what this makes.
//!
//! The paper's shade() with every term on regroups as
//! `F * K + Z + 2 * specularity` (shaders/skin_models.glsl, BAKED_LAYERS),
//! where K and Z depend only on the textures, the material and the light
//! colour, all fixed at load. The fast path then reads two RGBA8 textures
//! instead of five and decodes no colour with pow.

use std::collections::HashMap;

use glam::{Vec2, Vec3};

use crate::assets::import::images::Image;
use crate::assets::mesh::Mesh;
use crate::assets::HeadAssets;
use crate::shading::{self, Material, NOISE_TILING};
use crate::util::colour::srgb_to_linear;
use crate::util::rows::map_rows;

/// The paper's layer weights and jitter (src/shading/mod.rs), as the f32
/// the shader computes with.
const W_DERMAL: f32 = shading::W_DERMAL as f32;
const W_EPIDERMAL: f32 = shading::W_EPIDERMAL as f32;
const W_SUBDERMAL: f32 = shading::W_SUBDERMAL as f32;
const JITTER_SCALE: f32 = shading::JITTER_SCALE as f32;
/// Maj's decode: pow(c, 2.2).
pub const PAPER_GAMMA: f32 = 2.2;

/// How the baked linear colours are stored in 8 bits.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Storage {
    /// sqrt(value / scale): decoded with one multiply, and twice the
    /// precision of linear storage in the shadows.
    Sqrt,
    /// value / scale: 8-bit linear, which bands in the shadows (measured by
    /// the benchmark as `baked-linear8`).
    Linear,
}

/// The two textures of the fast path. `lit`: K in rgb, the unit normal's x
/// in alpha; `constant`: Z in rgb, the normal's y in alpha. `scales`: what
/// the stored [0, 1] colour is multiplied by after decoding (K, Z).
#[derive(Clone, Debug)]
pub struct Baked {
    pub lit: Image,
    pub constant: Image,
    pub scales: [f32; 2],
}

fn decode(c: f32) -> f32 {
    if c > 0.0 {
        c.powf(PAPER_GAMMA)
    } else {
        0.0
    }
}

/// Intervals of [`Curve`]'s table over [0, 1]. The bakes decode a million
/// filtered texels or more at load, and powf was most of the start-up's
/// time; linear interpolation between 4096 steps of pow 2.2 or of the sRGB
/// curve is off by under 2e-8 in exact arithmetic (their second derivatives
/// stay under 3, and the error is at most h² / 8 times that) and by 3e-7
/// with f32's rounding (test), far below an 8-bit step's 4e-3.
const CURVE_STEPS: usize = 4096;

/// A decoding curve on [0, 1], tabled and read by linear interpolation.
struct Curve(Vec<f32>);

impl Curve {
    fn new(f: fn(f32) -> f32) -> Curve {
        Curve(
            (0..=CURVE_STEPS)
                .map(|i| f(i as f32 / CURVE_STEPS as f32))
                .collect(),
        )
    }

    /// f(c) for c in [0, 1] (clamped).
    fn at(&self, c: f32) -> f32 {
        let x = c.clamp(0.0, 1.0) * CURVE_STEPS as f32;
        let i = (x as usize).min(CURVE_STEPS - 1);
        let t = x - i as f32;
        self.0[i] + (self.0[i + 1] - self.0[i]) * t
    }
}

/// GL's bilinear filter at `uv` (texel centres at (i + 0.5) / size), clamped
/// or repeating at the edges; channels in [0, 1].
pub fn bilinear(img: &Image, uv: Vec2, repeat: bool) -> [f32; 4] {
    let (w, h) = (img.width as i64, img.height as i64);
    let x = uv.x * w as f32 - 0.5;
    let y = uv.y * h as f32 - 0.5;
    let (x0, y0) = (x.floor(), y.floor());
    let (fx, fy) = (x - x0, y - y0);
    let wrap = |i: i64, n: i64| {
        if repeat {
            i.rem_euclid(n)
        } else {
            i.clamp(0, n - 1)
        }
    };
    let texel = |i: i64, j: i64| {
        let k = ((wrap(j, h) * w + wrap(i, w)) * 4) as usize;
        &img.rgba[k..k + 4]
    };
    let (x0, y0) = (x0 as i64, y0 as i64);
    let (a, b, c, d) = (
        texel(x0, y0),
        texel(x0 + 1, y0),
        texel(x0, y0 + 1),
        texel(x0 + 1, y0 + 1),
    );
    let mut out = [0.0; 4];
    for ch in 0..4 {
        let top = a[ch] as f32 * (1.0 - fx) + b[ch] as f32 * fx;
        let bottom = c[ch] as f32 * (1.0 - fx) + d[ch] as f32 * fx;
        out[ch] = (top * (1.0 - fy) + bottom * fy) / 255.0;
    }
    out
}

/// [`bilinear`] (clamped) at the centre of texel (x, y) of a `w` x `h`
/// grid: where `img` is that size, the filter returns the texel itself, so
/// it is read directly (most of the bakes' fetches, at a fraction of the
/// cost).
fn at_centre(img: &Image, x: u32, y: u32, w: u32, h: u32) -> [f32; 4] {
    if (img.width, img.height) == (w, h) {
        let k = ((y * w + x) * 4) as usize;
        let t = &img.rgba[k..k + 4];
        return [t[0], t[1], t[2], t[3]].map(|c| c as f32 / 255.0);
    }
    let uv = Vec2::new((x as f32 + 0.5) / w as f32, (y as f32 + 0.5) / h as f32);
    bilinear(img, uv, false)
}

fn quantise(v: f32) -> u8 {
    (v.clamp(0.0, 1.0) * 255.0).round() as u8
}

/// Bakes K and Z (module docs) for the paper model with every term on, the
/// material `m` and a fixed `light` colour, at the larger of the colour
/// map's and the normal map's sizes. The scatter layers are sampled at their
/// jittered positions, as the exact path does per pixel.
pub fn bake_paper(head: &HeadAssets, m: &Material, light: [f32; 4], storage: Storage) -> Baked {
    let w = head.dermal.width.max(head.normal.width);
    let h = head.dermal.height.max(head.normal.height);
    let n = (w * h) as usize;
    let luma = Vec3::new(0.33, 0.59, 0.11);
    let v3 = |c: [f32; 4]| Vec3::new(c[0], c[1], c[2]);
    let amb = v3(m.ambient);
    let dif = v3(m.diffuse) * v3(light);
    let spec = v3(m.specular);
    let gamma = &Curve::new(decode);
    // Per texel: K, Z and the normal's x and y.
    let texels = map_rows(h, |y| {
        (0..w)
            .map(move |x| {
                let uv = Vec2::new((x as f32 + 0.5) / w as f32, (y as f32 + 0.5) / h as f32);
                let noise = bilinear(&head.noise, uv * NOISE_TILING, true);
                let j1 = Vec2::new(noise[1], noise[2]) * JITTER_SCALE;
                let j2 = Vec2::new(noise[0], noise[1]) * JITTER_SCALE;
                let lin = |c: [f32; 4]| v3(c).map(|c| gamma.at(c));
                let cd = lin(at_centre(&head.dermal, x, y, w, h));
                let cs1 = lin(bilinear(&head.epidermal, uv + j1, false));
                let cs2 = lin(bilinear(&head.subdermal, uv + j2, false));
                let lum = cd.dot(luma);
                let scatter = W_EPIDERMAL * cs1 + W_SUBDERMAL * cs2;
                let layers = W_DERMAL * cd + scatter;
                // mix(1, Cd * lum, 0.1), the paper's diffuse tint.
                let tint = Vec3::splat(0.9) + 0.1 * cd * lum;
                let nm = at_centre(&head.normal, x, y, w, h);
                let nv = (v3(nm) * 2.0 - Vec3::ONE).normalize_or(Vec3::Z);
                (
                    layers * (amb + dif * tint) + spec * scatter,
                    W_DERMAL * cd * spec,
                    Vec2::new(nv.x, nv.y) * 0.5 + Vec2::splat(0.5),
                )
            })
            .collect()
    });
    let k_lin: Vec<Vec3> = texels.iter().map(|t| t.0).collect();
    let z_lin: Vec<Vec3> = texels.iter().map(|t| t.1).collect();
    let normal_xy: Vec<Vec2> = texels.iter().map(|t| t.2).collect();
    let max_of = |v: &[Vec3]| v.iter().fold(1e-6f32, |a, c| a.max(c.max_element()));
    let scales = [max_of(&k_lin), max_of(&z_lin)];
    let store = |c: f32, scale: f32| {
        let t = c / scale;
        quantise(match storage {
            Storage::Sqrt => t.max(0.0).sqrt(),
            Storage::Linear => t,
        })
    };
    let image = |vals: &[Vec3], scale: f32, alpha: &dyn Fn(usize) -> f32| {
        let mut rgba = Vec::with_capacity(n * 4);
        for (i, c) in vals.iter().enumerate() {
            rgba.extend_from_slice(&[
                store(c.x, scale),
                store(c.y, scale),
                store(c.z, scale),
                quantise(alpha(i)),
            ]);
        }
        Image {
            width: w,
            height: h,
            rgba,
        }
    };
    Baked {
        lit: image(&k_lin, scales[0], &|i| normal_xy[i].x),
        constant: image(&z_lin, scales[1], &|i| normal_xy[i].y),
        scales,
    }
}

/// The albedo of the techniques beyond the paper, baked at load: the three
/// layers decoded with exact sRGB and blended 0.5 / 0.4 / 0.1
/// (skin_common.glsl skin_layers), stored as sqrt of the linear value so
/// the shader decodes with one multiply and the shadows keep their
/// precision; alpha 255. At the dermal map's size; the other two layers are
/// sampled at its texel centres. The shader then reads one texture instead
/// of three and decodes no colour with pow.
pub fn albedo(head: &HeadAssets) -> Image {
    let (w, h) = (head.dermal.width, head.dermal.height);
    let srgb = Curve::new(srgb_to_linear);
    let rgba = map_rows(h, |y| {
        let mut row = Vec::with_capacity(w as usize * 4);
        for x in 0..w {
            let lin = |img: &Image| {
                let c = at_centre(img, x, y, w, h);
                Vec3::new(c[0], c[1], c[2]).map(|c| srgb.at(c))
            };
            let a = W_DERMAL * lin(&head.dermal)
                + W_EPIDERMAL * lin(&head.epidermal)
                + W_SUBDERMAL * lin(&head.subdermal);
            row.extend_from_slice(&[
                quantise(a.x.max(0.0).sqrt()),
                quantise(a.y.max(0.0).sqrt()),
                quantise(a.z.max(0.0).sqrt()),
                255,
            ]);
        }
        row
    });
    Image {
        width: w,
        height: h,
        rgba,
    }
}

/// Level of detail: the grid cell of the vertex clustering, as a share of
/// the mesh's bounding radius.
pub const LOD_CELL_OF_RADIUS: f32 = 0.02;
/// UVs are clustered too, in cells this wide, so that no triangle is pulled
/// across a UV seam onto another island.
pub const LOD_UV_CELL: f32 = 1.0 / 64.0;

/// A decimated index buffer over the same vertices, by vertex clustering
/// (Rossignac and Borrel 1993, "Multi-resolution 3D approximations for
/// rendering complex scenes"): vertices in one cell of position and UV
/// collapse onto the cell's first vertex, and triangles that lose an edge go.
pub fn decimate(mesh: &Mesh, radius: f32) -> Vec<u32> {
    let cell = (radius * LOD_CELL_OF_RADIUS).max(1e-6);
    let mut rep: HashMap<[i32; 5], u32> = HashMap::new();
    let remap: Vec<u32> = (0..mesh.positions.len())
        .map(|i| {
            let p = mesh.positions[i] / cell;
            let t = mesh.uvs[i] / LOD_UV_CELL;
            let key = [
                p.x.floor() as i32,
                p.y.floor() as i32,
                p.z.floor() as i32,
                t.x.floor() as i32,
                t.y.floor() as i32,
            ];
            *rep.entry(key).or_insert(i as u32)
        })
        .collect();
    let mut out = Vec::with_capacity(mesh.indices.len() / 2);
    for tri in mesh.indices.chunks_exact(3) {
        let [a, b, c] = [0, 1, 2].map(|k| remap[tri[k] as usize]);
        if a != b && b != c && a != c {
            out.extend_from_slice(&[a, b, c]);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec4;

    fn grid_mesh(n: usize) -> Mesh {
        let mut m = Mesh {
            positions: vec![],
            normals: vec![],
            uvs: vec![],
            tangents: vec![],
            indices: vec![],
        };
        for j in 0..=n {
            for i in 0..=n {
                let (u, v) = (i as f32 / n as f32, j as f32 / n as f32);
                m.positions.push(Vec3::new(u * 100.0, v * 100.0, 0.0));
                m.normals.push(Vec3::Z);
                m.uvs.push(Vec2::new(u * 0.1, v * 0.1));
                m.tangents.push(Vec4::new(1.0, 0.0, 0.0, 1.0));
            }
        }
        let idx = |i: usize, j: usize| (j * (n + 1) + i) as u32;
        for j in 0..n {
            for i in 0..n {
                m.indices
                    .extend_from_slice(&[idx(i, j), idx(i + 1, j), idx(i + 1, j + 1)]);
                m.indices
                    .extend_from_slice(&[idx(i, j), idx(i + 1, j + 1), idx(i, j + 1)]);
            }
        }
        m
    }

    #[test]
    fn decimation_keeps_valid_triangles_and_removes_most() {
        let m = grid_mesh(100);
        // A cell of 2% of 250 mm spans five grid steps.
        let lod = decimate(&m, 250.0);
        assert_eq!(lod.len() % 3, 0);
        assert!(
            lod.len() < m.indices.len() / 3,
            "{} of {}",
            lod.len(),
            m.indices.len()
        );
        assert!(!lod.is_empty());
        assert!(lod.iter().all(|&i| (i as usize) < m.positions.len()));
    }

    #[test]
    fn the_tabled_curves_are_the_curves_within_f32_rounding() {
        for f in [decode as fn(f32) -> f32, srgb_to_linear] {
            let t = Curve::new(f);
            let worst = (0..=100_000)
                .map(|i| i as f32 / 100_000.0)
                .map(|c| (t.at(c) as f64 - f(c) as f64).abs())
                .fold(0.0, f64::max);
            // Measured 3.0e-7: a few ulps of 1 from f32 rounding; the
            // interpolation's own error is under 2e-8.
            assert!(worst < 5e-7, "{worst}");
        }
    }

    #[test]
    fn bilinear_matches_texel_centres_and_wraps() {
        let mut img = Image::filled(2, 1, [0, 0, 0, 255]);
        img.rgba[4] = 255;
        assert_eq!(bilinear(&img, Vec2::new(0.25, 0.5), false)[0], 0.0);
        assert_eq!(bilinear(&img, Vec2::new(0.75, 0.5), false)[0], 1.0);
        assert!((bilinear(&img, Vec2::new(0.5, 0.5), false)[0] - 0.5).abs() < 1e-6);
        // Repeating, u = 0 lies halfway between the last and the first texel.
        assert!((bilinear(&img, Vec2::new(0.0, 0.5), true)[0] - 0.5).abs() < 1e-6);
    }

    #[test]
    fn the_baked_albedo_is_the_layers_blend_within_a_level() {
        let head = crate::assets::load::default_head().unwrap();
        let a = albedo(&head);
        assert_eq!((a.width, a.height), (head.dermal.width, head.dermal.height));
        let mut worst = 0.0f32;
        for (i, t) in a.rgba.chunks_exact(4).enumerate().step_by(97) {
            let texel = |img: &Image, c: usize| srgb_to_linear(img.rgba[i * 4 + c] as f32 / 255.0);
            for (c, &code) in t[..3].iter().enumerate() {
                let exact = W_DERMAL * texel(&head.dermal, c)
                    + W_EPIDERMAL * texel(&head.epidermal, c)
                    + W_SUBDERMAL * texel(&head.subdermal, c);
                let stored = (code as f32 / 255.0).powi(2);
                // In output terms: the sRGB code the two would display as.
                let shown = |v: f32| crate::util::colour::linear_to_srgb8(v as f64) as f32;
                worst = worst.max((shown(exact) - shown(stored)).abs());
            }
        }
        // sqrt storage: one 8-bit step of sqrt is under one sRGB step.
        assert!(worst <= 1.0, "{worst} sRGB levels");
    }

    #[test]
    fn baked_values_decode_back_to_the_paper_sums() {
        let texel = [180, 120, 100, 255];
        let head = HeadAssets {
            mesh: grid_mesh(1),
            dermal: Image::filled(4, 4, texel),
            epidermal: Image::filled(4, 4, texel),
            subdermal: Image::filled(4, 4, texel),
            normal: Image::filled(4, 4, [128, 128, 255, 255]),
            noise: Image::filled(4, 4, [128, 128, 128, 128]),
            thickness: None,
            notes: vec![],
        };
        let m = crate::shading::PAPER_MATERIAL;
        let b = bake_paper(&head, &m, [1.0; 4], Storage::Sqrt);
        let cd = decode(180.0 / 255.0);
        let z = W_DERMAL * cd * m.specular[0];
        let stored = b.constant.rgba[0] as f32 / 255.0;
        let back = stored * stored * b.scales[1];
        assert!((back - z).abs() / z < 0.01, "{back} vs {z}");
        // The flat normal map's x and y are 0, stored at mid-grey.
        assert_eq!(b.lit.rgba[3], 128);
    }
}
