//! The head's textures, painted texel by texel from the 3D point each texel
//! lands on: the dermal colour, a height field of pores and wrinkles turned
//! into a tangent-space normal map, and the thickness under the surface.
//!
//! Regions (nose, cheeks, lips, brows, lids) are soft masks around
//! landmarks of [`super::shape`]; their colours follow the measured
//! variation of facial skin tone, redder where the dermis is thin and
//! vascular (Igarashi, Nishino and Nayar, "The Appearance of Human Skin",
//! 2005, section 3).

use super::mesh::{Built, Part};
use super::noise::Noise;
use super::shape::{
    face_front_z, lid_line_y, lip_radius, mouth_line_y, NOSTRIL_CENTRE_MM, NOSTRIL_RADII_MM, SHAPE,
};
use super::thickness::Grid;
use super::{HeadImage, SEED, THICKNESS_MM_AT_255, THICKNESS_SIZE};
use glam::{Vec2, Vec3};

/// What a texel lands on: the 3D point, the smooth normal and the island.
#[derive(Clone, Copy)]
pub struct Sample {
    pub position: Vec3,
    pub normal: Vec3,
    pub part: Part,
}

/// Vertex normals averaged over all triangles at the same position, so they
/// are smooth across UV seams (area weighted: the cross products are not
/// normalised).
fn smooth_normals(positions: &[Vec3], indices: &[u32]) -> Vec<Vec3> {
    let mut order: Vec<u32> = (0..positions.len() as u32).collect();
    let key = |i: u32| positions[i as usize].to_array().map(f32::to_bits);
    order.sort_by_key(|&i| key(i));
    let mut canonical = vec![0u32; positions.len()];
    for (k, &i) in order.iter().enumerate() {
        canonical[i as usize] = if k > 0 && key(order[k - 1]) == key(i) {
            canonical[order[k - 1] as usize]
        } else {
            i
        };
    }
    let mut sums = vec![Vec3::ZERO; positions.len()];
    for t in indices.chunks(3) {
        let p = [0, 1, 2].map(|k| positions[t[k] as usize]);
        let n = (p[1] - p[0]).cross(p[2] - p[0]);
        for &i in t {
            sums[canonical[i as usize] as usize] += n;
        }
    }
    (0..positions.len())
        .map(|i| sums[canonical[i] as usize].normalize_or_zero())
        .collect()
}

/// Rasterise every triangle in UV space at `size` x `size` texels (row 0 at
/// the top, v = 1) and return what each texel centre lands on.
pub fn rasterise(built: &Built, size: u32) -> Vec<Option<Sample>> {
    let m = &built.mesh;
    let positions: Vec<Vec3> = m.positions.iter().map(|&p| Vec3::from(p)).collect();
    let normals = smooth_normals(&positions, &m.indices);
    let n = size as usize;
    let mut out = vec![None; n * n];
    for island in &built.islands {
        for t in island.triangles.clone() {
            let ix = &m.indices[3 * t..3 * t + 3];
            // Texel space with y down.
            let q = [0, 1, 2].map(|k| {
                let uv = m.uvs[ix[k] as usize];
                Vec2::new(uv[0] * size as f32, (1.0 - uv[1]) * size as f32)
            });
            let area = (q[1] - q[0]).perp_dot(q[2] - q[0]);
            if area.abs() < 1e-12 {
                continue;
            }
            let lo = q[0].min(q[1]).min(q[2]).floor().max(Vec2::ZERO);
            let hi = q[0]
                .max(q[1])
                .max(q[2])
                .ceil()
                .min(Vec2::splat(size as f32));
            for y in lo.y as usize..hi.y as usize {
                for x in lo.x as usize..hi.x as usize {
                    let c = Vec2::new(x as f32 + 0.5, y as f32 + 0.5);
                    let w = [
                        (q[2] - q[1]).perp_dot(c - q[1]) / area,
                        (q[0] - q[2]).perp_dot(c - q[2]) / area,
                        (q[1] - q[0]).perp_dot(c - q[0]) / area,
                    ];
                    // A hair of slack so texels on shared edges are not lost.
                    if w.iter().any(|&w| w < -1e-5) {
                        continue;
                    }
                    let mut p = Vec3::ZERO;
                    let mut nrm = Vec3::ZERO;
                    for k in 0..3 {
                        p += positions[ix[k] as usize] * w[k];
                        nrm += normals[ix[k] as usize] * w[k];
                    }
                    out[y * n + x] = Some(Sample {
                        position: p,
                        normal: nrm.normalize_or_zero(),
                        part: island.part,
                    });
                }
            }
        }
    }
    out
}

/// Fill every texel outside the islands from its filled neighbours, wave by
/// wave outward, so bilinear filtering and mipmaps never fetch the empty
/// background across a seam. `values` has `channels` floats per texel.
pub fn dilate(values: &mut [f32], channels: usize, size: usize, filled: &[bool]) {
    let mut filled = filled.to_vec();
    let neighbours = |i: usize| {
        let (x, y) = ((i % size) as i32, (i / size) as i32);
        (-1..=1)
            .flat_map(move |dy| (-1..=1).map(move |dx| (x + dx, y + dy)))
            .filter(move |&(nx, ny)| {
                (nx, ny) != (x, y) && nx >= 0 && ny >= 0 && nx < size as i32 && ny < size as i32
            })
            .map(move |(nx, ny)| ny as usize * size + nx as usize)
    };
    let mut front: Vec<usize> = (0..size * size)
        .filter(|&i| !filled[i] && neighbours(i).any(|j| filled[j]))
        .collect();
    let mut sum = vec![0.0f32; channels];
    while !front.is_empty() {
        let mut new_values = Vec::with_capacity(front.len() * channels);
        for &i in &front {
            sum.iter_mut().for_each(|s| *s = 0.0);
            let mut count = 0.0;
            for j in neighbours(i).filter(|&j| filled[j]) {
                for c in 0..channels {
                    sum[c] += values[j * channels + c];
                }
                count += 1.0;
            }
            new_values.extend(sum.iter().map(|s| s / count));
        }
        for (k, &i) in front.iter().enumerate() {
            values[i * channels..(i + 1) * channels]
                .copy_from_slice(&new_values[k * channels..(k + 1) * channels]);
            filled[i] = true;
        }
        let mut next: Vec<usize> = front
            .iter()
            .flat_map(|&i| neighbours(i))
            .filter(|&j| !filled[j])
            .collect();
        next.sort_unstable();
        next.dedup();
        front = next;
    }
}

fn smoothstep(e0: f32, e1: f32, x: f32) -> f32 {
    let t = ((x - e0) / (e1 - e0)).clamp(0.0, 1.0);
    t * t * (3.0 - 2.0 * t)
}

/// A soft ellipsoidal mask: 1 at `centre`, falling off over `radii`.
fn blob(p: Vec3, centre: Vec3, radii: Vec3) -> f32 {
    (-((p - centre) / radii).length_squared()).exp()
}

/// A soft elliptical mask in the face's (x, y): 1 at `centre`.
fn blob2(q: Vec3, centre: Vec2, radii: Vec2) -> f32 {
    (-((Vec2::new(q.x, q.y) - centre) / radii).length_squared()).exp()
}

/// 1 on the face's front, fading to 0 by `depth_mm` behind its midline
/// profile: keeps the face's regions off the sides and back of the head.
fn front(p: Vec3, depth_mm: f32) -> f32 {
    smoothstep(-depth_mm - 10.0, -depth_mm, p.z - face_front_z(p.y))
}

/// Mirror to the +X side: regions are symmetric.
fn sym(p: Vec3) -> Vec3 {
    Vec3::new(p.x.abs(), p.y, p.z)
}

/// A groove profile repeating every unit of `x`: 1 in the middle of a line,
/// 0 between lines; `width` is the line's share of the period.
fn lines(x: f32, width: f32) -> f32 {
    let f = x - x.floor() - 0.5;
    (-(f / width).powi(2)).exp()
}

fn srgb_encode(linear: f32) -> u8 {
    crate::util::colour::linear_to_srgb8(linear as f64)
}

fn mix(a: Vec3, b: Vec3, t: f32) -> Vec3 {
    a + (b - a) * t.clamp(0.0, 1.0)
}

/// Base skin tone, linear RGB (sRGB about 216, 168, 144: a light skin).
const SKIN_LINEAR: Vec3 = Vec3::new(0.69, 0.39, 0.28);
/// Where the skin flushes: nose, cheeks, ears (linear RGB multiplier).
const FLUSH: Vec3 = Vec3::new(1.04, 0.70, 0.66);
/// How dark the seam between the closed lips is, as a multiple of the
/// colour there.
const MOUTH_LINE_SHADE: Vec3 = Vec3::new(0.45, 0.33, 0.32);
/// Half-width of that seam, mm.
const MOUTH_SEAM_HALF_WIDTH_MM: f32 = 0.6;

/// 1 on the seam between the closed lips, 0 away from it; it fades out
/// over the last mm before each corner.
fn mouth_seam(p: Vec3, x: f32) -> f32 {
    let k = &SHAPE;
    let d = (p.y - mouth_line_y(x)) / MOUTH_SEAM_HALF_WIDTH_MM;
    // Nothing to paint elsewhere, and front() is dear at every texel.
    if d.abs() > 4.0 || x > k.mouth_half_width + 1.0 {
        return 0.0;
    }
    (-d * d).exp()
        * smoothstep(k.mouth_half_width + 1.0, k.mouth_half_width - 2.0, x)
        * front(p, 20.0)
}

/// Vermilion of the lips, linear RGB.
const LIPS_LINEAR: Vec3 = Vec3::new(0.42, 0.15, 0.125);
/// Eyebrow hair, linear RGB.
const BROW_LINEAR: Vec3 = Vec3::new(0.09, 0.05, 0.035);
/// How far the eyebrows' middle is above the eye's centre: on the orbit's
/// upper rim.
const BROW_ABOVE_EYE_MM: f32 = 16.0;
/// Inside the nostrils: the skin in shadow, linear RGB multiplier.
const NOSTRIL_SHADE: Vec3 = Vec3::new(0.45, 0.32, 0.3);
/// A shaved beard's shadow: blue-grey, linear RGB multiplier.
const STUBBLE: Vec3 = Vec3::new(0.76, 0.76, 0.83);

/// Dermal colour (linear RGB) at a point of the surface.
fn albedo(noise: &Noise, s: &Sample) -> Vec3 {
    let k = &SHAPE;
    let p = s.position;
    let q = sym(p);
    let ear = matches!(s.part, Part::EarFront | Part::EarBack);
    let mut c = SKIN_LINEAR;
    // Blotchy variation of blood and melanin, a few cm across.
    let mottle = noise.fbm(p / 18.0, 4);
    c *= Vec3::new(
        1.0 + 0.05 * mottle,
        1.0 + 0.07 * mottle,
        1.0 + 0.07 * mottle,
    );
    // Paler forehead.
    let forehead = blob2(
        q,
        Vec2::new(0.0, 0.5 * (k.glabella_y + k.trichion_y)),
        Vec2::new(55.0, 30.0),
    ) * front(p, 40.0);
    c = mix(c, c * Vec3::new(1.07, 1.1, 1.1), forehead);
    // Flushed nose, cheeks and ears.
    let nose = blob2(
        q,
        Vec2::new(0.0, k.pronasale_y + 6.0),
        Vec2::new(17.0, 22.0),
    ) * front(p, 25.0);
    let cheeks = blob2(
        q,
        Vec2::new(k.cheekbone_x - 4.0, k.cheekbone_y - 16.0),
        Vec2::new(20.0, 18.0),
    ) * front(p, 60.0);
    let ear_skin = if ear {
        0.8
    } else {
        0.6 * blob(q, Vec3::new(68.0, -4.0, -18.0), Vec3::new(10.0, 30.0, 16.0))
    };
    let flush =
        (0.6 * nose + 0.45 * cheeks + ear_skin).min(1.0) * (0.85 + 0.15 * noise.fbm(p / 4.0, 3));
    c = mix(c, c * FLUSH, flush);
    // A shaved beard's shadow over the jaw, the chin, the upper lip and the
    // throat, below a line from the nose's wings back to the ear lobes.
    let cheek_line = k.subnasale_y - 4.0 - 0.25 * (q.x - k.alar_half_width).max(0.0);
    let beard = smoothstep(cheek_line, cheek_line - 12.0, p.y)
        * smoothstep(-140.0, -118.0, p.y)
        * smoothstep(-5.0, 25.0, p.z)
        * smoothstep(72.0, 58.0, q.x)
        + blob2(
            q,
            Vec2::new(10.0, 0.5 * (k.subnasale_y + k.labrale_superius_y)),
            Vec2::new(16.0, 4.0),
        ) * front(p, 20.0);
    let dots = smoothstep(0.45, 0.1, noise.cells(p / 0.7));
    c = mix(c, c * STUBBLE, beard.min(1.0) * (0.55 + 0.45 * dots) * 0.7);
    // The nostrils' openings: shadowed skin inside the troughs under the
    // tip, darker toward their middle.
    let nostril = blob2(
        q,
        Vec2::new(NOSTRIL_CENTRE_MM.x, k.subnasale_y + NOSTRIL_CENTRE_MM.y),
        NOSTRIL_RADII_MM,
    ) * front(p, 30.0);
    c = mix(c, c * NOSTRIL_SHADE, nostril);
    // Lips: the vermilion between its borders.
    // The vermilion border is sharp on a real face: the colour changes
    // within a millimetre of it.
    // The colour fades toward the corners and varies a little across.
    let lip = smoothstep(1.08, 0.97, lip_radius(p))
        * front(p, 20.0)
        * smoothstep(1.0, 0.6, q.x / k.mouth_half_width).max(0.35);
    c = mix(c, LIPS_LINEAR, lip * (0.55 + 0.1 * noise.fbm(p / 3.0, 2)));
    // The mouth line: the closed lips' seam is in their own shadow, a
    // darker line than the groove's 2 mm width on the mesh can give.
    let seam = mouth_seam(p, q.x);
    c = mix(c, c * MOUTH_LINE_SHADE, seam);
    // Eyelids: darker, slightly purple skin; the lash line darker still.
    let lid = blob2(q, Vec2::new(k.eye_x, k.eye_y + 1.5), Vec2::new(13.0, 8.0)) * front(p, 45.0);
    c = mix(c, c * Vec3::new(0.80, 0.68, 0.70), lid);
    let lash = (-((p.y - lid_line_y(q.x) - 0.3) / 0.7).powi(2)).exp()
        * smoothstep(15.0, 11.0, (q.x - k.eye_x).abs())
        * front(p, 40.0);
    c = mix(c, Vec3::new(0.05, 0.03, 0.025), lash * 0.9);
    // Eyebrows: an arch of short hairs along the orbit's upper rim.
    let arch = 1.0 - ((q.x - k.eye_x + 3.0) / 20.0).powi(2);
    let brow_y = k.eye_y + BROW_ABOVE_EYE_MM + 3.0 * arch;
    let brow = (-((p.y - brow_y) / 3.8).powi(2)).exp()
        * smoothstep(k.eye_x + 17.0, k.eye_x + 9.0, q.x)
        * smoothstep(k.eye_x - 24.0, k.eye_x - 18.0, q.x)
        * front(p, 40.0);
    let hairs = 0.5 + 0.5 * noise.value(Vec3::new(p.x * 1.6, p.y * 0.35, p.z * 1.6));
    c = mix(c, BROW_LINEAR, brow * (0.35 + 0.65 * hairs));
    c
}

/// Height of the fine relief above the mesh surface, mm (negative: pits
/// and grooves).
fn height(noise: &Noise, s: &Sample) -> f32 {
    let k = &SHAPE;
    let p = s.position;
    let q = sym(p);
    // Pores: pits at cellular feature points, larger on nose and cheeks
    // (pore density and size, Flament et al. 2015).
    let oily = blob2(
        q,
        Vec2::new(0.0, k.pronasale_y + 13.0),
        Vec2::new(40.0, 35.0),
    ) * front(p, 45.0);
    let pore_cell_mm = 1.5 + 0.4 * oily;
    let f1 = noise.cells(p / pore_cell_mm);
    let mut h = -0.07 * (1.0 + oily) * smoothstep(0.42, 0.05, f1);
    // Fine crisscross micro-relief.
    h += 0.016 * noise.fbm(p / 0.6, 2);
    // Forehead lines: wavy horizontal grooves.
    let forehead = smoothstep(k.glabella_y + 8.0, k.glabella_y + 18.0, p.y)
        * smoothstep(k.trichion_y + 4.0, k.trichion_y - 10.0, p.y)
        * front(p, 30.0)
        * smoothstep(52.0, 30.0, q.x);
    let wave = p.y + 2.0 * (p.x / 23.0).sin() + 1.5 * noise.value(p / 15.0);
    h -= 0.09 * forehead * lines(wave / 8.5, 0.09);
    // Crow's feet: fanning from the outer eye corners.
    let corner = Vec2::new(k.eye_x + 15.0, k.eye_y);
    let d = (Vec2::new(q.x, p.y) - corner).length();
    let angle = (p.y - corner.y).atan2(q.x - corner.x);
    let crow = smoothstep(3.0, 7.0, d) * smoothstep(22.0, 12.0, d) * smoothstep(0.0, 20.0, p.z);
    h -= 0.07 * crow * lines(angle * 6.0 + 0.03 * d, 0.12);
    // The line where the closed lids meet.
    let fissure = (-((p.y - lid_line_y(q.x)) / 0.45).powi(2)).exp()
        * smoothstep(15.0, 12.0, (q.x - k.eye_x).abs())
        * front(p, 40.0);
    h -= 0.3 * fissure;
    // The seam where the lips meet, sharper than the mesh's groove.
    h -= 0.25 * mouth_seam(p, q.x);
    // Lip lines: short vertical grooves across the vermilion.
    let lip = smoothstep(1.05, 0.95, lip_radius(p)) * front(p, 20.0);
    h -= 0.05 * lip * lines(p.x / 1.7 + 0.4 * noise.value(p / 3.0), 0.14);
    // Nasolabial folds from the nose wings to past the mouth corners.
    let top = Vec2::new(k.alar_half_width + 2.0, k.subnasale_y + 4.0);
    let bottom = Vec2::new(k.mouth_half_width + 5.0, k.stomion_y - 6.0);
    let t = ((p.y - top.y) / (bottom.y - top.y)).clamp(0.0, 1.0);
    let fold_x = top.x + (bottom.x - top.x) * t;
    let fold = (-((q.x - fold_x) / 1.6).powi(2)).exp()
        * smoothstep(top.y + 2.0, top.y - 4.0, p.y)
        * smoothstep(bottom.y - 4.0, bottom.y + 4.0, p.y)
        * front(p, 35.0);
    h -= 0.25 * fold;
    // Neck rings.
    let neck = smoothstep(-118.0, -135.0, p.y)
        * smoothstep(-185.0, -165.0, p.y)
        * smoothstep(0.0, 25.0, p.z);
    h -= 0.08 * neck * lines((p.y + 1.5 * (p.x / 20.0).sin()) / 16.0, 0.06);
    h
}

/// Dermal colour (sRGB) and tangent-space normal map at `size` x `size`.
pub fn paint(built: &Built, size: u32) -> (HeadImage, HeadImage) {
    let noise = Noise::new(SEED);
    let samples = rasterise(built, size);
    let n = size as usize;
    let filled: Vec<bool> = samples.iter().map(Option::is_some).collect();

    let mut colour = vec![0.0f32; n * n * 3];
    let mut heights = vec![0.0f32; n * n];
    for (i, s) in samples.iter().enumerate() {
        if let Some(s) = s {
            colour[3 * i..3 * i + 3].copy_from_slice(&albedo(&noise, s).to_array());
            heights[i] = height(&noise, s);
        }
    }
    dilate(&mut colour, 3, n, &filled);
    dilate(&mut heights, 1, n, &filled);

    let albedo_rgba = colour
        .chunks(3)
        .flat_map(|c| [srgb_encode(c[0]), srgb_encode(c[1]), srgb_encode(c[2]), 255])
        .collect();

    // Central differences of the height field in mm: +x is +u (tangent),
    // -y (up the image) is +v (bitangent).
    let texel_mm = 1.0 / (built.uv_per_mm * size as f32);
    let h = |x: i32, y: i32| {
        heights[y.clamp(0, n as i32 - 1) as usize * n + x.clamp(0, n as i32 - 1) as usize]
    };
    let mut normal_rgba = Vec::with_capacity(n * n * 4);
    for y in 0..n as i32 {
        for x in 0..n as i32 {
            let du = (h(x + 1, y) - h(x - 1, y)) / (2.0 * texel_mm);
            let dv = (h(x, y - 1) - h(x, y + 1)) / (2.0 * texel_mm);
            let nrm = Vec3::new(-du, -dv, 1.0).normalize();
            // 128 encodes 0, so a flat texel is exactly (128, 128, 255).
            let enc = |c: f32| (c * 127.0 + 128.0).round().clamp(1.0, 255.0) as u8;
            normal_rgba.extend_from_slice(&[enc(nrm.x), enc(nrm.y), enc(nrm.z), 255]);
        }
    }
    (
        HeadImage {
            width: size,
            height: size,
            rgba: albedo_rgba,
        },
        HeadImage {
            width: size,
            height: size,
            rgba: normal_rgba,
        },
    )
}

/// Thickness under each texel, 255 = [`THICKNESS_MM_AT_255`], grey in RGB.
pub fn thickness(built: &Built) -> HeadImage {
    let size = THICKNESS_SIZE;
    let samples = rasterise(built, size);
    let n = size as usize;
    let positions: Vec<Vec3> = built
        .mesh
        .positions
        .iter()
        .map(|&p| Vec3::from(p))
        .collect();
    let grid = Grid::new(&positions, &built.mesh.indices);
    let filled: Vec<bool> = samples.iter().map(Option::is_some).collect();
    let mut depth = vec![0.0f32; n * n];
    for (i, s) in samples.iter().enumerate() {
        if let Some(s) = s {
            depth[i] = grid.depth(s.position, -s.normal, THICKNESS_MM_AT_255);
        }
    }
    dilate(&mut depth, 1, n, &filled);
    let rgba = depth
        .iter()
        .flat_map(|&d| {
            let v = (d / THICKNESS_MM_AT_255 * 255.0).round().clamp(0.0, 255.0) as u8;
            [v, v, v, 255]
        })
        .collect();
    HeadImage {
        width: size,
        height: size,
        rgba,
    }
}
