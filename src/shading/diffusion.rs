//! The brute-force diffusion reference (docs/DIFFUSION.md): the skin's profile
//! (src/shading/profile.rs) convolved over the head's surface in 3-D, texel by
//! texel, on the CPU. What the real-time diffusion techniques (screen-space
//! blur, pre-integrated lookup) are measured against. No GL here.
//!
//! The order of use:
//! 1. [`SurfaceTexels::new`]: rasterise the mesh in UV space at a texture
//!    size S; every covered texel centre becomes a surface sample with its
//!    position (mm), normal-mapped normal, albedo and area (mm²).
//! 2. [`irradiance`]: the light entering the skin at each sample, E.
//! 3. [`diffuse`]: D[E], the profile-weighted mean of E over the samples
//!    within [`profile::radius_mm`] in 3-D.
//! 4. [`to_texture`]: D[E] as an S x S image, island edges dilated so that a
//!    bilinear fetch never reads an empty texel.
//!
//! The model (docs/DIFFUSION.md): D[E](x) = Σ_y w(x, y) E(y) / Σ_y w(x, y)
//! per channel, over samples y with |x - y| ≤ radius_mm. Distances are
//! Euclidean between surface positions, so UV seams and islands do not
//! matter. Dividing by Σ w per x keeps a constant E constant: the surface
//! is not an infinite plane (at the edge of a mesh, across a thin ear, the
//! profile's reach holds less surface than it integrates to).
//!
//! The weight w(x, y) is the profile integrated over the patch of surface
//! that texel y stands for, not the spec's R(|x - y|) a(y) sampled at its
//! centre (the two agree where texels are small against the profile). The
//! three narrowest Gaussians (σ = 0.08, 0.22, 0.43 mm; 45 % of red's
//! weight, 99 % of green's and blue's) are narrower than a texel of the
//! default head (median 0.58 mm on a side at 1024, 1.16 mm at 512), so a
//! centre sample gives the texel itself several times the weight its patch
//! receives and the result is too sharp: red's step response is off by up
//! to 0.16 with 1.2 mm texels (tests). Each patch is modelled as a Gaussian
//! blob of the texel's area a, variance s² = a / 2π per axis (the blob whose
//! peak density is 1 / a, so a Gaussian much narrower than the texel gives
//! the texel itself weight 1 and a much wider one gives R(r) a):
//! w = Σ_k w_k a G(v_k + s², r), exact for a blob (the convolution of two
//! Gaussians is one); the step response is then within 0.017 at both texel
//! sizes the tests try.
//!
//! Where UV islands overlap (mirrored halves of a scan), the last triangle
//! in index order keeps the texel ([`SurfaceTexels::overwritten`] counts
//! them): the other side goes unsampled, and its E does not diffuse.

use std::collections::HashMap;
use std::sync::Mutex;

use glam::{Vec2, Vec3};

use crate::assets::import::images::Image;
use crate::assets::mesh::Mesh;
use crate::assets::texels;
use crate::assets::HeadAssets;
use crate::shading::occlusion::DepthMap;
use crate::shading::occlusion::Occluders;
use crate::shading::reference::{self, Filter, Texture, Wrap, V3};
use crate::shading::{self, profile};
use crate::util::colour;

/// The texture size the accuracy command bakes the reference at, texels:
/// the default head's colour and normal maps are 1024², so E keeps their
/// detail. For the default head on the 2-core development machine
/// (release, `diffusion_timing` in the tests; docs/DIFFUSION.md): 574 073
/// samples 0.57 mm apart, irradiance and diffusion 8.7 s of CPU, 4.5 s
/// wall. 512 costs 0.7 s of CPU, but its 1.13 mm texels lose the
/// sub-millimetre detail green and blue keep: it differs from 1024 by
/// 0.0049 / 0.0081 / 0.0090 rms (R / G / B) where D averages 0.20. Cost
/// grows as samples times neighbours, 16 times per doubling, and with UV
/// density: Lee Perry Smith's scan at 512 takes 5.5 s of CPU.
pub const REFERENCE_SIZE: u32 = 1024;

/// Largest texture size [`SurfaceTexels::new`] takes: 4096² samples hold
/// about a gigabyte while rasterising, and the convolution would take hours.
pub const MAX_SIZE: u32 = 4096;

/// Rings of empty texels around each UV island that [`to_texture`] fills
/// from covered neighbours. One ring is what a bilinear fetch inside a
/// covered texel reaches; a fragment on a sliver triangle that covers no
/// texel centre can sit a texel or two further out, hence three.
pub const DILATION_RINGS: u32 = 3;

/// Variance, per unit of texel area, of the Gaussian blob that stands for
/// the surface patch a texel covers (s² = a / 2π, mm²): the blob whose peak
/// density is 1 / a (module comment).
pub const FOOTPRINT_VARIANCE_PER_AREA: f64 = 1.0 / (2.0 * std::f64::consts::PI);

/// Barycentric slack for a texel centre on a triangle edge, so the centres
/// on shared edges are not lost to rounding (they are written twice).
const EDGE_EPSILON: f64 = 1e-6;

/// Distance below which the light is taken to sit on the sample (mm, per
/// axis): there L has no direction, and the light is taken as straight
/// above it (the limit from outside the surface).
const LIGHT_ON_SURFACE_MM: f32 = 1e-6;

/// The surface samples of one head at one texture size: every texel whose
/// centre some triangle covers in UV space. Arrays run in parallel, one
/// entry per covered texel, in texel order.
#[derive(Clone, Debug, Default)]
pub struct SurfaceTexels {
    /// Texture side, texels.
    pub size: u32,
    /// The texel: j * size + i, row j = 0 at v = 0 (OBJ convention, and the
    /// row order of [`Image`]). UVs outside [0, 1] wrap (GL_REPEAT).
    pub texel: Vec<u32>,
    pub position_mm: Vec<Vec3>,
    /// Unit, normal-mapped, in the mesh's (model) space.
    pub normal: Vec<Vec3>,
    /// Unit, the vertex normals interpolated (no normal map): what the
    /// real-time shadow's bias reads.
    pub geometric_normal: Vec<Vec3>,
    /// A = 0.5 Cd + 0.4 Cs1 + 0.1 Cs2, linear.
    pub albedo: Vec<[f32; 3]>,
    /// Surface area the texel stands for, mm².
    pub area_mm2: Vec<f32>,
    /// Texel centres claimed again inside a triangle (overlapping UV
    /// islands, mirrored halves): the last triangle in index order wins.
    /// Centres on an edge that neighbours share are not counted.
    pub overwritten: usize,
    /// Triangles skipped because their UVs span more than the whole texture
    /// (no unwrap does that; such UVs are broken).
    pub skipped_triangles: usize,
}

/// The triangle and barycentric coordinates that won a texel.
#[derive(Clone, Copy)]
struct Hit {
    triangle: u32,
    bary: [f32; 3],
    /// The centre is inside the triangle, not on an edge: a second such
    /// claim is an overlap of islands, not a shared edge.
    interior: bool,
}

impl SurfaceTexels {
    /// The samples of a head at `size` (clamped to 1..=[`MAX_SIZE`]).
    pub fn new(head: &HeadAssets, size: u32) -> SurfaceTexels {
        SurfaceTexels::from_parts(
            &head.mesh,
            &head.normal,
            [&head.dermal, &head.epidermal, &head.subdermal],
            size,
        )
    }

    /// The samples of `mesh` with a tangent-space normal map and the three
    /// painted layers (dermal, epidermal, sub-dermal; sRGB).
    pub fn from_parts(
        mesh: &Mesh,
        normal_map: &Image,
        layers: [&Image; 3],
        size: u32,
    ) -> SurfaceTexels {
        let size = size.clamp(1, MAX_SIZE);
        let (hits, overwritten, skipped_triangles) = rasterise(mesh, size);
        let normal_tex = Texture::new(normal_map, Wrap::ClampToEdge);
        let layer_tex = layers.map(|l| Texture::new(l, Wrap::ClampToEdge));
        let mut t = SurfaceTexels {
            size,
            overwritten,
            skipped_triangles,
            ..SurfaceTexels::default()
        };
        for (texel, hit) in hits.iter().enumerate() {
            let Some(hit) = hit else { continue };
            let s = sample(mesh, hit, &normal_tex, &layer_tex);
            t.texel.push(texel as u32);
            t.position_mm.push(s.position);
            t.normal.push(s.normal);
            t.geometric_normal.push(s.geometric_normal);
            t.albedo.push(s.albedo);
            t.area_mm2.push(s.area_per_uv / (size as f32 * size as f32));
        }
        t
    }

    pub fn len(&self) -> usize {
        self.texel.len()
    }

    pub fn is_empty(&self) -> bool {
        self.texel.is_empty()
    }
}

/// Per texel, the winning triangle and where in it the centre falls (the
/// uv the winner gives the centre is recomputed from these). Returns the
/// hits, how many centres were written twice, and how many triangles were
/// skipped.
fn rasterise(mesh: &Mesh, size: u32) -> (Vec<Option<Hit>>, usize, usize) {
    let s = size as f64;
    let mut hits: Vec<Option<Hit>> = vec![None; (size * size) as usize];
    let (mut overwritten, mut skipped) = (0, 0);
    for (t, tri) in mesh.indices.chunks_exact(3).enumerate() {
        let q = [0, 1, 2].map(|c| {
            let uv = mesh.uvs[tri[c] as usize];
            [uv.x as f64 * s, uv.y as f64 * s]
        });
        let lo = [0, 1].map(|a| q.iter().map(|p| p[a]).fold(f64::MAX, f64::min));
        let hi = [0, 1].map(|a| q.iter().map(|p| p[a]).fold(f64::MIN, f64::max));
        if hi[0] - lo[0] > s || hi[1] - lo[1] > s {
            skipped += 1;
            continue;
        }
        texels::for_each_centre(q, 0.0, None, |c| {
            if c.bary.iter().any(|&b| b < -EDGE_EPSILON) {
                return;
            }
            let (x, y) = (c.x.rem_euclid(size as i64), c.y.rem_euclid(size as i64));
            let slot = &mut hits[(y * size as i64 + x) as usize];
            let interior = c.bary.iter().all(|&b| b > EDGE_EPSILON);
            if slot.is_some_and(|h| h.interior || interior) {
                overwritten += 1;
            }
            let [b0, b1, b2] = c.bary;
            *slot = Some(Hit {
                triangle: t as u32,
                bary: [b0 as f32, b1 as f32, b2 as f32],
                interior,
            });
        });
    }
    (hits, overwritten, skipped)
}

struct Sample {
    position: Vec3,
    normal: Vec3,
    geometric_normal: Vec3,
    albedo: [f32; 3],
    /// The triangle's 3-D area over its UV area, mm² per unit of UV area.
    area_per_uv: f32,
}

/// One texel's surface values from its triangle and barycentrics.
fn sample(mesh: &Mesh, hit: &Hit, normal_map: &Texture, layers: &[Texture; 3]) -> Sample {
    let t = hit.triangle as usize;
    let v = [0, 1, 2].map(|c| mesh.indices[3 * t + c] as usize);
    let b = hit.bary;
    let lerp3 = |f: &dyn Fn(usize) -> Vec3| f(v[0]) * b[0] + f(v[1]) * b[1] + f(v[2]) * b[2];
    let p = [0, 1, 2].map(|c| mesh.positions[v[c]]);
    let position = lerp3(&|i| mesh.positions[i]);
    let face = (p[1] - p[0]).cross(p[2] - p[0]);
    let n_geom = lerp3(&|i| mesh.normals[i])
        .try_normalize()
        .or(face.try_normalize())
        .unwrap_or(Vec3::Z);
    let uv: Vec2 = mesh.uvs[v[0]] * b[0] + mesh.uvs[v[1]] * b[1] + mesh.uvs[v[2]] * b[2];
    let uv = [uv.x as f64, uv.y as f64];

    // skin.frag's bump: n = normalize(rgb * 2 - 1) in (T, B, N); the frame
    // is interpolated here and not per vertex as skin.vert does, which is
    // the same where the frame is constant across a triangle.
    let texel = normal_map.sample(uv, Filter::Bilinear { weight_bits: None });
    let n_ts = Vec3::new(
        texel[0] as f32 * 2.0 - 1.0,
        texel[1] as f32 * 2.0 - 1.0,
        texel[2] as f32 * 2.0 - 1.0,
    )
    .try_normalize()
    .unwrap_or(Vec3::Z);
    let tan = mesh.tangents[v[0]] * b[0] + mesh.tangents[v[1]] * b[1] + mesh.tangents[v[2]] * b[2];
    let normal = match tan.truncate().try_normalize() {
        Some(t_axis) => {
            let w = if tan.w < 0.0 { -1.0 } else { 1.0 };
            let b_axis = n_geom.cross(t_axis) * w;
            (t_axis * n_ts.x + b_axis * n_ts.y + n_geom * n_ts.z)
                .try_normalize()
                .unwrap_or(n_geom)
        }
        None => n_geom,
    };

    // The layers filtered as stored (sRGB), then decoded: what skin.frag's
    // texture2D then decode does.
    let layer = |k: usize| {
        let s = layers[k].sample(uv, Filter::Bilinear { weight_bits: None });
        reference::srgb_to_linear(V3::<f64>::of([s[0], s[1], s[2]])).get()
    };
    let (cd, cs1, cs2) = (layer(0), layer(1), layer(2));
    let albedo = [0, 1, 2].map(|c| {
        (shading::W_DERMAL * cd[c] + shading::W_EPIDERMAL * cs1[c] + shading::W_SUBDERMAL * cs2[c])
            as f32
    });

    let q = [0, 1, 2].map(|c| mesh.uvs[v[c]]);
    let uv_area = 0.5 * (q[1] - q[0]).perp_dot(q[2] - q[0]).abs();
    // The rasteriser saw UV area in f64; f32 can still round it to 0.
    let area_per_uv = if uv_area > 0.0 {
        0.5 * face.length() / uv_area
    } else {
        0.0
    };
    Sample {
        position,
        normal,
        geometric_normal: n_geom,
        albedo,
        area_per_uv,
    }
}

/// The irradiance entering the skin at each sample (docs/MODEL.md, "Beyond the paper"):
/// E = I c_L NoL (1 - F(NoL)), NoL = max(N.L, 0), L toward the point light
/// at `light_pos_mm` (mesh space), `light_rgb_times_intensity` = I c_L,
/// linear. No falloff with distance, as the real-time shader; [`shadow`]
/// adds the shadows.
/// A light on a sample lights it as from straight above (the limit from
/// outside); a light inside the head lights only what faces it.
pub fn irradiance(
    texels: &SurfaceTexels,
    light_pos_mm: Vec3,
    light_rgb_times_intensity: [f32; 3],
) -> Vec<[f32; 3]> {
    texels
        .position_mm
        .iter()
        .zip(&texels.normal)
        .map(|(&x, &n)| {
            let d = light_pos_mm - x;
            // Scaled before normalising, so no finite light overflows.
            let m = d.abs().max_element();
            let l = if m > LIGHT_ON_SURFACE_MM {
                (d / m).normalize()
            } else {
                n
            };
            let no_l = n.dot(l).max(0.0);
            let k = no_l * (1.0 - colour::f_schlick(no_l));
            light_rgb_times_intensity.map(|c| c * k)
        })
        .collect()
}

/// Zeroes E where the light is hidden: a ray from the sample toward the
/// light crosses the head (src/shading/occlusion/ray_cast.rs; docs/DIFFUSION.md,
/// "Visibility"). The point light casts hard shadows; diffusion softens
/// their edges. Both cores.
pub fn shadow(
    texels: &SurfaceTexels,
    occluders: &Occluders,
    light_pos_mm: Vec3,
    e: &mut [[f32; 3]],
) {
    assert_eq!(e.len(), texels.len(), "one irradiance per sample");
    let threads = std::thread::available_parallelism().map_or(1, |n| n.get());
    let chunk = e.len().div_ceil(threads).max(1);
    std::thread::scope(|s| {
        for (i, part) in e.chunks_mut(chunk).enumerate() {
            let start = i * chunk;
            s.spawn(move || {
                for (k, v) in part.iter_mut().enumerate() {
                    let x = texels.position_mm[start + k];
                    if *v != [0.0; 3] && occluders.blocked(x, light_pos_mm) {
                        *v = [0.0; 3];
                    }
                }
            });
        }
    });
}

/// Scales E by the light's visibility in its depth map, filtered as the
/// real-time looks filter it (src/shading/occlusion/depth_map.rs): the reference's
/// other visibility, where the comparison scores the diffusion alone.
pub fn shadow_mapped(texels: &SurfaceTexels, map: &DepthMap, e: &mut [[f32; 3]]) {
    assert_eq!(e.len(), texels.len(), "one irradiance per sample");
    for ((v, &x), &n) in e
        .iter_mut()
        .zip(&texels.position_mm)
        .zip(&texels.geometric_normal)
    {
        let k = map.visibility(x, n);
        *v = v.map(|c| c * k);
    }
}

/// The reference diffusion D[E] per sample (module comment): the profile-
/// weighted mean of `e` over every sample within [`profile::radius_mm`] in
/// 3-D. Brute force, over a uniform grid of cells one radius wide so that
/// each sample visits only the 27 cells around its own; both cores.
/// Panics if `e` is not one value per sample.
pub fn diffuse(texels: &SurfaceTexels, e: &[[f32; 3]]) -> Vec<[f32; 3]> {
    diffuse_with_footprint(texels, e, FOOTPRINT_VARIANCE_PER_AREA)
}

/// One source sample as the inner loop reads it: position, E, and per
/// Gaussian k the blob-widened 1 / 2(v_k + s²) and weight per channel
/// w_ck a / 2π(v_k + s²).
#[derive(Clone, Copy)]
struct Source {
    p: Vec3,
    /// The geometric normal: which way the surface the sample lies on faces.
    n: Vec3,
    e: [f32; 3],
    q: [f32; 6],
    c: [[f32; 6]; 3],
}

type Key = (i32, i32, i32);

/// [`diffuse`] with the texel blob's variance per unit area as a parameter:
/// 0 samples R at texel centres (R(|x - y|) a(y), the tests' comparison).
fn diffuse_with_footprint(
    texels: &SurfaceTexels,
    e: &[[f32; 3]],
    footprint_variance_per_area: f64,
) -> Vec<[f32; 3]> {
    assert_eq!(e.len(), texels.len(), "one E per sample");
    let n = texels.len();
    let radius = profile::radius_mm() as f32;
    let key = |p: Vec3| -> Key {
        let k = (p / radius).floor();
        (k.x as i32, k.y as i32, k.z as i32)
    };
    let mut order: Vec<u32> = (0..n as u32).collect();
    order.sort_by_key(|&i| key(texels.position_mm[i as usize]));
    let sources: Vec<Source> = order
        .iter()
        .map(|&i| {
            let i = i as usize;
            let a = texels.area_mm2[i] as f64;
            let s2 = footprint_variance_per_area * a;
            let vt = profile::VARIANCES_MM2.map(|v| v + s2);
            Source {
                p: texels.position_mm[i],
                n: texels.geometric_normal[i],
                e: e[i],
                q: vt.map(|v| (0.5 / v) as f32),
                c: profile::WEIGHTS.map(|w| {
                    [0, 1, 2, 3, 4, 5]
                        .map(|k| (w[k] * a / (2.0 * std::f64::consts::PI * vt[k])) as f32)
                }),
            }
        })
        .collect();

    // Cells as runs of the sorted order.
    let mut cells: Vec<(Key, usize, usize)> = Vec::new();
    for (k, s) in sources.iter().enumerate() {
        let c = key(s.p);
        match cells.last_mut() {
            Some(last) if last.0 == c => last.2 = k + 1,
            _ => cells.push((c, k, k + 1)),
        }
    }
    let cell_of: HashMap<Key, (usize, usize)> =
        cells.iter().map(|&(c, lo, hi)| (c, (lo, hi))).collect();

    // Work in runs of whole cells, a few per thread so the cores finish
    // together; each run owns its slice of the output.
    let threads = std::thread::available_parallelism()
        .map(|t| t.get())
        .unwrap_or(1)
        .max(1);
    let per_run = n.div_ceil(threads * RUNS_PER_THREAD).max(1);
    let mut out_sorted = vec![[0.0f32; 3]; n];
    let mut runs = Vec::new();
    {
        let mut rest: &mut [[f32; 3]] = &mut out_sorted;
        let (mut first_cell, mut start) = (0, 0);
        for (ci, &(_, _, hi)) in cells.iter().enumerate() {
            if hi - start >= per_run || ci + 1 == cells.len() {
                let (head, tail) = rest.split_at_mut(hi - start);
                runs.push((first_cell..ci + 1, head));
                rest = tail;
                first_cell = ci + 1;
                start = hi;
            }
        }
    }
    let queue = Mutex::new(runs);
    let r2_max = radius * radius;
    std::thread::scope(|scope| {
        for _ in 0..threads {
            scope.spawn(|| {
                while let Some((cell_range, out)) = pop(&queue) {
                    let mut o = 0;
                    for &(c, lo, hi) in &cells[cell_range] {
                        let mut near: Vec<(usize, usize)> = Vec::with_capacity(27);
                        for dx in -1..=1 {
                            for dy in -1..=1 {
                                for dz in -1..=1 {
                                    let k = (
                                        c.0.saturating_add(dx),
                                        c.1.saturating_add(dy),
                                        c.2.saturating_add(dz),
                                    );
                                    if let Some(&r) = cell_of.get(&k) {
                                        near.push(r);
                                    }
                                }
                            }
                        }
                        for x in &sources[lo..hi] {
                            out[o] = gather(x, &sources, &near, r2_max);
                            o += 1;
                        }
                    }
                }
            });
        }
    });

    let mut out = vec![[0.0f32; 3]; n];
    for (k, &i) in order.iter().enumerate() {
        out[i as usize] = out_sorted[k];
    }
    out
}

/// The next run of work; the lock is held only to take it.
fn pop<T>(queue: &Mutex<Vec<T>>) -> Option<T> {
    queue.lock().ok()?.pop()
}

/// A source whose surface faces more than 90 degrees away from the
/// receiver's is on the other side of a gap or of a thin sheet (the two
/// faces of an ear, closed lips, an eyelid over the eye): the profile is a
/// semi-infinite medium's, which says nothing of light through a sheet
/// (that is translucency's term), so such sources are left out. On one
/// surface the normals turn that far only across a bend tighter than the
/// profile's reach, where red's widest Gaussian (σ 2.7 mm) is already
/// below e^-4 at 8 mm.
const MIN_NORMAL_COSINE: f32 = 0.0;

/// Runs of work per thread: enough that a thread with dense cells does not
/// finish long after the others.
const RUNS_PER_THREAD: usize = 16;

/// Gaussian terms past e^-30 of their peak are left out: under 1e-13 of a
/// weight, a hundred million times below what f32 sums of E resolve.
const EXP_CUTOFF: f32 = 30.0;

/// D[E] at one receiver (itself among `sources`) from the sources in
/// `near` (ranges of `sources`).
fn gather(x: &Source, sources: &[Source], near: &[(usize, usize)], r2_max: f32) -> [f32; 3] {
    let mut num = [0.0f64; 3];
    let mut den = [0.0f64; 3];
    for &(lo, hi) in near {
        for y in &sources[lo..hi] {
            let r2 = (y.p - x.p).length_squared();
            if r2 > r2_max || x.n.dot(y.n) < MIN_NORMAL_COSINE {
                continue;
            }
            // Widest Gaussian first; once one has fallen below e^-30 of
            // its peak, every narrower one has too.
            let mut w = [0.0f32; 3];
            for k in (0..6).rev() {
                let t = r2 * y.q[k];
                if t > EXP_CUTOFF {
                    break;
                }
                let g = (-t).exp();
                for (w, c) in w.iter_mut().zip(&y.c) {
                    *w += c[k] * g;
                }
            }
            for c in 0..3 {
                num[c] += (w[c] * y.e[c]) as f64;
                den[c] += w[c] as f64;
            }
        }
    }
    // The receiver is among its own sources, so den > 0 unless its area
    // underflowed; then it keeps its own E.
    [0, 1, 2].map(|c| {
        if den[c] > 0.0 {
            (num[c] / den[c]) as f32
        } else {
            x.e[c]
        }
    })
}

/// The samples' `values` as a `size` x `size` image (texel order of
/// [`SurfaceTexels::texel`]), zero where no triangle covers a centre.
fn scatter(texels: &SurfaceTexels, values: &[[f32; 3]]) -> (Vec<[f32; 3]>, Vec<bool>) {
    let s = texels.size as usize;
    let mut img = vec![[0.0f32; 3]; s * s];
    let mut filled = vec![false; s * s];
    for (&t, v) in texels.texel.iter().zip(values) {
        img[t as usize] = *v;
        filled[t as usize] = true;
    }
    (img, filled)
}

/// `values` (one per sample, e.g. D[E]) as an S x S RGB image, rows from
/// v = 0 up like [`Image`]: covered texels hold their value; the
/// [`DILATION_RINGS`] rings of empty texels around each island hold the
/// mean of their filled neighbours (8-connected, ring by ring), so bilinear
/// sampling at an island's edge reads no empty texel; the rest is zero.
/// Panics if `values` is not one value per sample.
pub fn to_texture(texels: &SurfaceTexels, values: &[[f32; 3]]) -> Vec<[f32; 3]> {
    assert_eq!(values.len(), texels.len(), "one value per sample");
    let (mut img, filled) = scatter(texels, values);
    let s = texels.size as usize;
    crate::assets::texels::dilate(&mut img, s, s, &filled, DILATION_RINGS);
    img
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::assets::import::images::{flat_normal_map, Image};
    use crate::assets::mesh::build::build_mesh;

    const WHITE: [u8; 4] = [255, 255, 255, 255];
    /// Largest |D - exact| of the step response within 4 mm of the step,
    /// any channel: about twice the worst measured (release build, x86-64):
    /// 0.0043 / 0.0100 / 0.0167 (R / G / B) with 0.41 x 0.28 mm texels,
    /// 0.0031 / 0.0153 / 0.0166 with 1.18 x 0.82 mm texels. Blue and green
    /// err most: their narrow Gaussians are finer than the texels.
    const STEP_TOLERANCE: f32 = 0.03;
    /// Largest difference of D beside the seam and beside its mirror
    /// image: measured 0.0015 (the quads' diagonals do not mirror, so the
    /// texel positions differ by up to about 0.05 mm).
    const SEAM_TOLERANCE: f32 = 0.005;
    /// |out / in - 1| of Σ E a on the sphere: measured 3.8e-5 per channel.
    const ENERGY_TOLERANCE: f64 = 1e-3;
    /// A constant E: the relative change measured is at f32 rounding.
    const CONSTANT_TOLERANCE: f32 = 1e-5;

    /// A flat `w_mm` x `h_mm` patch in the XY plane facing +Z, `n` x `n`
    /// quads, its UVs filling the texture.
    fn patch(w_mm: f32, h_mm: f32, n: u32) -> Mesh {
        let mut p = Vec::new();
        let mut uv = Vec::new();
        for j in 0..=n {
            for i in 0..=n {
                let (u, v) = (i as f32 / n as f32, j as f32 / n as f32);
                p.push(Vec3::new(u * w_mm, v * h_mm, 0.0));
                uv.push(Vec2::new(u, v));
            }
        }
        let normals = vec![Vec3::Z; p.len()];
        (build_mesh(&p, Some(&uv), Some(&normals), &grid_indices(n, n)).unwrap()).0
    }

    /// Two counter-clockwise triangles per cell of an (nu + 1) x (nv + 1)
    /// vertex grid, rows of nu + 1.
    fn grid_indices(nu: u32, nv: u32) -> Vec<u32> {
        let mut idx = Vec::new();
        for j in 0..nv {
            for i in 0..nu {
                let a = j * (nu + 1) + i;
                let (b, c, d) = (a + 1, a + nu + 1, a + nu + 2);
                idx.extend_from_slice(&[a, b, d, a, d, c]);
            }
        }
        idx
    }

    /// A latitude-longitude sphere of `radius_mm` about the origin: u = φ/2π
    /// (φ from +X toward +Z), v = θ/π from the south pole, so the UV seam
    /// (u = 0 and u = 1, duplicated vertices) is the half-plane z = 0, x > 0.
    fn sphere(radius_mm: f32, nu: u32, nv: u32) -> Mesh {
        let mut p = Vec::new();
        let mut uv = Vec::new();
        for j in 0..=nv {
            for i in 0..=nu {
                let (u, v) = (i as f32 / nu as f32, j as f32 / nv as f32);
                let (phi, theta) = (u * std::f32::consts::TAU, v * std::f32::consts::PI);
                let ring = theta.sin() * radius_mm;
                p.push(Vec3::new(
                    ring * phi.cos(),
                    -radius_mm * theta.cos(),
                    ring * phi.sin(),
                ));
                uv.push(Vec2::new(u, v));
            }
        }
        // Outward normals; build_mesh drops the zero-area pole triangles.
        let normals: Vec<Vec3> = p.iter().map(|q| q.normalize()).collect();
        let mut idx = grid_indices(nu, nv);
        // Counter-clockwise seen from outside: φ toward +Z and up in v.
        for t in idx.chunks_exact_mut(3) {
            t.swap(1, 2);
        }
        (build_mesh(&p, Some(&uv), Some(&normals), &idx).unwrap()).0
    }

    fn flat_texels(mesh: &Mesh, size: u32) -> SurfaceTexels {
        let white = Image::filled(1, 1, WHITE);
        SurfaceTexels::from_parts(mesh, &flat_normal_map(), [&white, &white, &white], size)
    }

    /// ∫_{-∞}^{x} of profile::along_axis per channel, midpoint rule: the
    /// exact response of the profile to a unit step at 0.
    fn step_response(x_mm: f64) -> [f64; 3] {
        let lo = -4.0 * profile::radius_mm();
        let steps = 20_000;
        let dx = (x_mm - lo) / steps as f64;
        let mut s = [0.0; 3];
        for k in 0..steps {
            let p = profile::along_axis(lo + (k as f64 + 0.5) * dx);
            for c in 0..3 {
                s[c] += p[c] * dx;
            }
        }
        s
    }

    #[test]
    fn a_constant_irradiance_stays_constant() {
        let head = crate::assets::load::default_head().unwrap();
        let t = SurfaceTexels::new(&head, 64);
        assert!(t.len() > 1000, "{} samples", t.len());
        let k = [0.25, 1.0, 3.5];
        let d = diffuse(&t, &vec![k; t.len()]);
        let worst = d
            .iter()
            .flat_map(|v| (0..3).map(move |c| (v[c] / k[c] - 1.0).abs()))
            .fold(0.0f32, f32::max);
        eprintln!("constant E: worst relative change {worst}");
        assert!(worst < CONSTANT_TOLERANCE, "relative change {worst}");
    }

    /// D along a row of texels: (x from the step, mm; D).
    type Row = Vec<(f32, [f32; 3])>;

    /// Worst and RMS error against the exact step response, per channel,
    /// over the centre row of a 26 x 18 mm patch at `size`, within
    /// `reach_mm` of a unit step in E across x; and D on that row.
    fn step_error(size: u32, footprint: f64, reach_mm: f32) -> ([f32; 3], [f32; 3], Row) {
        let (w, h) = (26.0, 18.0);
        let t = flat_texels(&patch(w, h, 8), size);
        assert_eq!(
            t.len(),
            (size * size) as usize,
            "the patch fills the texture"
        );
        let e: Vec<[f32; 3]> = t
            .position_mm
            .iter()
            .map(|p| [if p.x > w / 2.0 { 1.0 } else { 0.0 }; 3])
            .collect();
        let d = diffuse_with_footprint(&t, &e, footprint);
        let row = size / 2;
        let (mut worst, mut sq, mut n) = ([0.0f32; 3], [0.0f32; 3], 0);
        let mut profile_row = Vec::new();
        for (k, &texel) in t.texel.iter().enumerate() {
            let x = t.position_mm[k].x - w / 2.0;
            if texel / size != row || x.abs() > reach_mm {
                continue;
            }
            let exact = step_response(x as f64);
            for c in 0..3 {
                let err = (d[k][c] - exact[c] as f32).abs();
                worst[c] = worst[c].max(err);
                sq[c] += err * err;
            }
            n += 1;
            profile_row.push((x, d[k]));
        }
        profile_row.sort_by(|a, b| a.0.total_cmp(&b.0));
        (worst, sq.map(|s| (s / n as f32).sqrt()), profile_row)
    }

    #[test]
    fn a_step_blurs_into_the_profiles_edge_response_red_widest() {
        // Texels of 0.41 x 0.28 mm (the default head's at 1024 are about
        // 0.58 mm on a side), and of 1.18 x 0.82 mm (at 512, 1.16 mm).
        let mut fine_row = Vec::new();
        for size in [64, 22] {
            let (worst, rms, row) = step_error(size, FOOTPRINT_VARIANCE_PER_AREA, 4.0);
            let (worst_point, rms_point, _) = step_error(size, 0.0, 4.0);
            eprintln!(
                "S={size}: footprint blob worst {worst:?} rms {rms:?}; \
                 centre samples worst {worst_point:?} rms {rms_point:?}"
            );
            for c in 0..3 {
                assert!(worst[c] < STEP_TOLERANCE, "S={size} channel {c}: {worst:?}");
            }
            // Why the texel blob: with centre samples, red's narrow
            // Gaussians pile onto the texel itself (measured rms 0.098
            // against 0.0025 at 1.18 mm texels).
            assert!(
                rms[0] * 5.0 < rms_point[0],
                "S={size}: {rms:?} {rms_point:?}"
            );
            if size == 64 {
                fine_row = row;
            }
        }
        // Red reaches farthest into the dark side, then green, then blue.
        let (x, d) = fine_row
            .iter()
            .min_by(|a, b| (a.0 + 1.0).abs().total_cmp(&(b.0 + 1.0).abs()))
            .unwrap();
        assert!(d[0] > d[1] && d[1] > d[2], "at {x} mm: {d:?}");
        assert!(d[2] > 0.0, "even blue crosses 1 mm: {d:?}");
    }

    /// The sphere of the seam tests: 40 mm, about a head's curvature, its
    /// texels about 2 x 1 mm at the equator.
    fn seam_sphere() -> SurfaceTexels {
        let t = flat_texels(&sphere(40.0, 64, 32), 128);
        // All but half of the pole bands (4 texel rows each): their quads
        // lose the triangle with both pole corners (no area in 3-D).
        assert_eq!((t.len(), t.overwritten), (128 * 128 - 472, 0));
        t
    }

    #[test]
    fn diffusion_crosses_the_uv_seam_as_if_it_were_not_there() {
        // E = 1 on z > 0: a step along the seam (φ = 0, u = 0 | 1) and one
        // along φ = π (u = 1/2, inside the UV island). φ -> π - φ maps one
        // onto the other, texel column i onto S/2 - 1 - i, so D beside the
        // seam must equal D beside the other step; a blur that stopped at
        // the seam would light column S - 1 not at all.
        let t = seam_sphere();
        let s = t.size;
        let e: Vec<[f32; 3]> = t
            .position_mm
            .iter()
            .zip(&t.texel)
            .map(|(p, &texel)| {
                let lit = (texel % s) < s / 2;
                assert_eq!(lit, p.z > 0.0, "texel {texel} at {p}");
                [if lit { 1.0 } else { 0.0 }; 3]
            })
            .collect();
        let d = diffuse(&t, &e);
        let at = |i: u32, j: u32| d[t.texel.iter().position(|&k| k == j * s + i).unwrap()];
        let mut worst = 0.0f32;
        for j in s / 2 - 8..s / 2 + 8 {
            for (seam, mirror) in [
                (0, s / 2 - 1),
                (s - 1, s / 2),
                (1, s / 2 - 2),
                (s - 2, s / 2 + 1),
            ] {
                let (a, b) = (at(seam, j), at(mirror, j));
                for c in 0..3 {
                    worst = worst.max((a[c] - b[c]).abs());
                }
            }
            let dark = at(s - 1, j);
            assert!(dark[0] > 0.05, "light crosses the seam: {dark:?}");
        }
        eprintln!("seam against mirror: worst {worst}");
        assert!(worst < SEAM_TOLERANCE, "{worst}");
    }

    #[test]
    fn light_does_not_diffuse_through_a_thin_sheet_to_its_other_face() {
        // An ear in miniature: a 20 x 20 mm sheet's lit front (+Z) and its
        // unlit back 2 mm behind (-Z). By straight-line distance alone the
        // back would take red from the front (0.16 in red without the
        // normal test); across a sheet that is translucency's light, not
        // the surface profile's.
        let front = flat_texels(&patch(20.0, 20.0, 8), 32);
        let mut back = front.clone();
        for (p, n) in back.position_mm.iter_mut().zip(&mut back.geometric_normal) {
            *p -= Vec3::Z * 2.0;
            *n = -*n;
        }
        let mut t = front.clone();
        t.texel.extend(&back.texel);
        t.position_mm.extend(&back.position_mm);
        t.normal.extend(back.normal.iter().map(|n| -*n));
        t.geometric_normal.extend(&back.geometric_normal);
        t.albedo.extend(&back.albedo);
        t.area_mm2.extend(&back.area_mm2);
        let n = front.len();
        let e: Vec<[f32; 3]> = (0..t.len())
            .map(|i| [if i < n { 1.0 } else { 0.0 }; 3])
            .collect();
        let d = diffuse(&t, &e);
        let through = d[n..].iter().flatten().fold(0.0f32, |a, &b| a.max(b));
        let kept = d[..n].iter().flatten().fold(1.0f32, |a, &b| a.min(b));
        assert_eq!(through, 0.0, "light reached the back face");
        assert!(
            kept > 1.0 - CONSTANT_TOLERANCE,
            "the front lost light: {kept}"
        );
    }

    #[test]
    fn diffusion_keeps_the_energy_on_a_closed_surface() {
        let t = seam_sphere();
        let e = irradiance(&t, Vec3::new(100.0, 60.0, -80.0), [1.0, 0.9, 0.8]);
        let d = diffuse(&t, &e);
        for c in 0..3 {
            let energy = |v: &[[f32; 3]]| -> f64 {
                v.iter()
                    .zip(&t.area_mm2)
                    .map(|(v, &a)| v[c] as f64 * a as f64)
                    .sum()
            };
            let ratio = energy(&d) / energy(&e);
            eprintln!("channel {c}: out / in = {ratio}");
            assert!(
                (ratio - 1.0).abs() < ENERGY_TOLERANCE,
                "channel {c}: {ratio}"
            );
        }
    }

    #[test]
    fn empty_texels_stay_zero_and_dilation_fills_a_few_rings() {
        let p = [
            Vec3::ZERO,
            Vec3::new(10.0, 0.0, 0.0),
            Vec3::new(0.0, 10.0, 0.0),
        ];
        let uv = [
            Vec2::new(0.2, 0.2),
            Vec2::new(0.6, 0.2),
            Vec2::new(0.2, 0.6),
        ];
        let mesh = build_mesh(&p, Some(&uv), Some(&[Vec3::Z; 3]), &[0, 1, 2])
            .unwrap()
            .0;
        let none = SurfaceTexels::default();
        assert!(diffuse(&none, &[]).is_empty() && to_texture(&none, &[]).is_empty());
        let t = flat_texels(&mesh, 32);
        // Centres (i + 0.5) / 32 inside the triangle: i, j >= 6 (0.2 * 32 =
        // 6.4), i + j + 1 <= 0.8 * 32.
        let covered = |i: i64, j: i64| i >= 6 && j >= 6 && i + j <= 24;
        let e = vec![[2.0, 3.0, 4.0]; t.len()];
        let d = diffuse(&t, &e);
        let (raw, _) = scatter(&t, &d);
        let img = to_texture(&t, &d);
        let ring = |i: i64, j: i64| {
            (-(DILATION_RINGS as i64)..=DILATION_RINGS as i64).any(|dj| {
                (-(DILATION_RINGS as i64)..=DILATION_RINGS as i64).any(|di| covered(i + di, j + dj))
            })
        };
        for j in 0..32 {
            for i in 0..32 {
                let k = (j * 32 + i) as usize;
                assert_eq!(raw[k] != [0.0; 3], covered(i, j), "texel {i},{j}");
                assert_eq!(img[k] != [0.0; 3], ring(i, j), "texel {i},{j} dilated");
                if ring(i, j) {
                    for c in 0..3 {
                        assert!((img[k][c] - e[0][c]).abs() < 1e-5, "{:?}", img[k]);
                    }
                }
            }
        }
    }

    #[test]
    fn overlapping_islands_keep_the_last_triangle_and_broken_uvs_are_skipped() {
        // Two triangles on one UV triangle, 5 mm apart in Z; a third whose
        // UVs span twice the texture.
        let p = [
            Vec3::ZERO,
            Vec3::new(10.0, 0.0, 0.0),
            Vec3::new(0.0, 10.0, 0.0),
            Vec3::new(0.0, 0.0, 5.0),
            Vec3::new(10.0, 0.0, 5.0),
            Vec3::new(0.0, 10.0, 5.0),
            Vec3::new(20.0, 0.0, 0.0),
            Vec3::new(30.0, 0.0, 0.0),
            Vec3::new(20.0, 10.0, 0.0),
        ];
        let tri = [
            Vec2::new(0.1, 0.1),
            Vec2::new(0.5, 0.1),
            Vec2::new(0.1, 0.5),
        ];
        let broken = [
            Vec2::new(0.0, 0.0),
            Vec2::new(2.0, 0.0),
            Vec2::new(0.0, 0.5),
        ];
        let uv: Vec<Vec2> = tri.iter().chain(&tri).chain(&broken).copied().collect();
        let mesh = build_mesh(
            &p,
            Some(&uv),
            Some(&[Vec3::Z; 9]),
            &[0, 1, 2, 3, 4, 5, 6, 7, 8],
        )
        .unwrap()
        .0;
        let t = flat_texels(&mesh, 32);
        assert!(!t.is_empty());
        assert_eq!(t.overwritten, t.len());
        assert_eq!(t.skipped_triangles, 1);
        assert!(t.position_mm.iter().all(|p| p.z == 5.0));
        // 10 mm over 0.4 of 32 texels: (10 / 12.8)² mm² a texel.
        for &a in &t.area_mm2 {
            assert!((a - (10.0f32 / 12.8).powi(2)).abs() < 1e-4, "{a}");
        }
    }

    #[test]
    fn lights_inside_on_and_far_from_the_head_give_finite_values() {
        let head = crate::assets::load::default_head().unwrap();
        let t = SurfaceTexels::new(&head, 64);
        let on = t.position_mm[t.len() / 2];
        // Inside the head, on a sample, 1 km off, and far past any f32
        // square.
        for light in [
            Vec3::ZERO,
            on,
            Vec3::new(0.0, 0.0, 1e6),
            Vec3::new(-1e6, 1e6, 0.0),
            Vec3::splat(1e30),
        ] {
            let e = irradiance(&t, light, [4.0, 4.0, 4.0]);
            let d = diffuse(&t, &e);
            for v in e.iter().chain(&d) {
                assert!(
                    v.iter().all(|c| c.is_finite() && *c >= 0.0),
                    "{light}: {v:?}"
                );
            }
            assert!(e.iter().any(|v| v[0] > 0.0), "{light}: something is lit");
            let img = to_texture(&t, &d);
            assert!(img.iter().flatten().all(|c| c.is_finite()));
        }
        // On the sample itself the light is straight above it.
        let e = irradiance(&t, on, [1.0; 3]);
        let expected = 1.0 - colour::F0_SKIN as f32;
        assert!(
            (e[t.len() / 2][0] - expected).abs() < 1e-6,
            "{:?}",
            e[t.len() / 2]
        );
    }

    /// Seconds of CPU this process has used, all threads (Linux; 0
    /// elsewhere): unlike wall time it does not grow when others share the
    /// cores.
    fn cpu_seconds() -> f64 {
        let Ok(stat) = std::fs::read_to_string("/proc/self/stat") else {
            return 0.0;
        };
        // utime and stime, in clock ticks of (on Linux) 1/100 s, after the
        // command name's closing parenthesis.
        let rest = &stat[stat.rfind(')').map_or(0, |i| i + 2)..];
        let f: Vec<f64> = rest
            .split_whitespace()
            .map(|x| x.parse().unwrap_or(0.0))
            .collect();
        (f.get(11).unwrap_or(&0.0) + f.get(12).unwrap_or(&0.0)) / 100.0
    }

    /// The cost for the default head (docs/DIFFUSION.md): run with
    /// `cargo test --release --lib diffusion_timing -- --ignored --nocapture`.
    /// Ignored: it takes a minute of CPU and says nothing a fast test does
    /// not.
    #[test]
    #[ignore]
    fn diffusion_timing() {
        use std::time::Instant;
        let head = crate::assets::load::default_head().unwrap();
        let mut textures = Vec::new();
        for size in [256, 512, 1024] {
            let (c0, t0) = (cpu_seconds(), Instant::now());
            let t = SurfaceTexels::new(&head, size);
            let (c1, t1) = (cpu_seconds(), Instant::now());
            let e = irradiance(&t, Vec3::new(300.0, 200.0, 400.0), [1.0; 3]);
            let d = diffuse(&t, &e);
            let (c2, t2) = (cpu_seconds(), Instant::now());
            let img = to_texture(&t, &d);
            let (c3, t3) = (cpu_seconds(), Instant::now());
            let mut areas = t.area_mm2.clone();
            areas.sort_by(f32::total_cmp);
            eprintln!(
                "S={size}: {} samples ({} overwritten, {} triangles skipped), texel area \
                 median {:.3} mm2 (p5 {:.3}, p95 {:.3}); seconds wall / CPU: rasterise \
                 {:.2} / {:.2}, irradiance + diffuse {:.2} / {:.2}, texture {:.3} / {:.2} \
                 ({} texels)",
                t.len(),
                t.overwritten,
                t.skipped_triangles,
                areas[areas.len() / 2],
                areas[areas.len() / 20],
                areas[areas.len() * 19 / 20],
                (t1 - t0).as_secs_f64(),
                c1 - c0,
                (t2 - t1).as_secs_f64(),
                c2 - c1,
                (t3 - t2).as_secs_f64(),
                c3 - c2,
                img.len()
            );
            textures.push((t, img));
        }
        // How far each size is from the finest: its texture sampled
        // bilinearly at the finest one's covered texel centres.
        let (fine, fine_img) = textures.last().unwrap();
        for (t, img) in &textures[..textures.len() - 1] {
            let s = t.size as f32;
            let texel = |i: i64, j: i64| {
                img[(j.clamp(0, s as i64 - 1) * s as i64 + i.clamp(0, s as i64 - 1)) as usize]
            };
            let (mut sq, mut mean) = ([0.0f64; 3], [0.0f64; 3]);
            for &k in &fine.texel {
                let (i, j) = (k % fine.size, k / fine.size);
                let u = (i as f32 + 0.5) / fine.size as f32 * s - 0.5;
                let v = (j as f32 + 0.5) / fine.size as f32 * s - 0.5;
                let (i0, j0) = (u.floor() as i64, v.floor() as i64);
                let (a, b) = (u - u.floor(), v - v.floor());
                let f = fine_img[k as usize];
                for c in 0..3 {
                    let x = (1.0 - a) * (1.0 - b) * texel(i0, j0)[c]
                        + a * (1.0 - b) * texel(i0 + 1, j0)[c]
                        + (1.0 - a) * b * texel(i0, j0 + 1)[c]
                        + a * b * texel(i0 + 1, j0 + 1)[c];
                    sq[c] += ((x - f[c]) as f64).powi(2);
                    mean[c] += f[c] as f64;
                }
            }
            let n = fine.len() as f64;
            eprintln!(
                "S={} against S={}: rms difference {:?}, mean D {:?}",
                t.size,
                fine.size,
                sq.map(|x| (x / n).sqrt()),
                mean.map(|x| x / n)
            );
        }
    }
}
