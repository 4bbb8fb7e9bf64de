//! The procedural default head (src/assets/head): a clean mesh, a sound UV layout
//! and textures that say what they should. Most tests read the assets the
//! optimised build script embedded; the determinism test generates again.

use skin_sample::assets::default_head;
use skin_sample::assets::head::{self, HeadMesh, THICKNESS_MM_AT_255};
use std::collections::BTreeMap;

fn mesh() -> HeadMesh {
    default_head::mesh()
}

fn png(bytes: &[u8]) -> image::RgbaImage {
    image::load_from_memory(bytes)
        .expect("embedded PNG decodes")
        .to_rgba8()
}

fn p(m: &HeadMesh, i: u32) -> glam::Vec3 {
    glam::Vec3::from(m.positions[i as usize])
}

fn uv(m: &HeadMesh, i: u32) -> glam::Vec2 {
    glam::Vec2::from(m.uvs[i as usize])
}

/// Vertex ids welded by exact position: seam duplicates get one id.
fn position_ids(m: &HeadMesh) -> Vec<u32> {
    let mut ids = BTreeMap::new();
    m.positions
        .iter()
        .map(|q| {
            let next = ids.len() as u32;
            *ids.entry(q.map(f32::to_bits)).or_insert(next)
        })
        .collect()
}

/// Connected components of triangles (over welded positions), largest first.
fn components(m: &HeadMesh) -> Vec<Vec<usize>> {
    let ids = position_ids(m);
    let n = ids.iter().max().map_or(0, |&i| i as usize + 1);
    let mut parent: Vec<usize> = (0..n).collect();
    fn find(parent: &mut [usize], mut i: usize) -> usize {
        while parent[i] != i {
            parent[i] = parent[parent[i]];
            i = parent[i];
        }
        i
    }
    for t in m.indices.chunks(3) {
        let a = find(&mut parent, ids[t[0] as usize] as usize);
        for &k in &t[1..] {
            let b = find(&mut parent, ids[k as usize] as usize);
            parent[b] = a;
        }
    }
    let mut groups: BTreeMap<usize, Vec<usize>> = BTreeMap::new();
    for (ti, t) in m.indices.chunks(3).enumerate() {
        let root = find(&mut parent, ids[t[0] as usize] as usize);
        groups.entry(root).or_default().push(ti);
    }
    let mut out: Vec<Vec<usize>> = groups.into_values().collect();
    out.sort_by_key(|g| std::cmp::Reverse(g.len()));
    out
}

#[test]
fn triangle_count_is_in_budget() {
    let tris = mesh().indices.len() / 3;
    assert!((20_000..=60_000).contains(&tris), "{tris} triangles");
}

#[test]
fn vertices_are_welded() {
    let m = mesh();
    let mut keys: Vec<_> = m
        .positions
        .iter()
        .zip(&m.uvs)
        .map(|(q, t)| (q.map(f32::to_bits), t.map(f32::to_bits)))
        .collect();
    keys.sort_unstable();
    let before = keys.len();
    keys.dedup();
    assert_eq!(keys.len(), before, "vertices with equal position and uv");
}

#[test]
fn no_degenerate_triangles() {
    // The smallest cells are at the concentric cap centres and the ear rims;
    // 0.01 mm^2 is far below them and far above rounding error.
    const MIN_AREA_MM2: f32 = 0.01;
    let m = mesh();
    let min = m
        .indices
        .chunks(3)
        .map(|t| {
            0.5 * (p(&m, t[1]) - p(&m, t[0]))
                .cross(p(&m, t[2]) - p(&m, t[0]))
                .length()
        })
        .fold(f32::MAX, f32::min);
    assert!(min > MIN_AREA_MM2, "smallest triangle {min} mm^2");
}

#[test]
fn surface_is_closed_oriented_and_three_spheres() {
    let m = mesh();
    let ids = position_ids(&m);
    // Every edge is used once in each direction: closed, manifold and
    // consistently wound.
    let mut directed: BTreeMap<(u32, u32), u32> = BTreeMap::new();
    for t in m.indices.chunks(3) {
        for k in 0..3 {
            let e = (ids[t[k] as usize], ids[t[(k + 1) % 3] as usize]);
            *directed.entry(e).or_default() += 1;
        }
    }
    for (&(a, b), &count) in &directed {
        assert_eq!(count, 1, "edge {a}-{b} used {count} times one way");
        assert_eq!(directed.get(&(b, a)), Some(&1), "edge {a}-{b} has no twin");
    }
    // Head and two ears, each a topological sphere: V - E + F = 2 each.
    let parts = components(&m);
    assert_eq!(parts.len(), 3, "head and two ears");
    let vertices = ids.iter().collect::<std::collections::BTreeSet<_>>().len() as i64;
    let edges = directed.len() as i64 / 2;
    let faces = m.indices.len() as i64 / 3;
    assert_eq!(vertices - edges + faces, 6, "Euler characteristic");
}

#[test]
fn winding_faces_outward_with_a_head_sized_volume() {
    // An adult head is about 4 litres, the neck stub another 1 to 2.
    const LITRES: std::ops::RangeInclusive<f32> = 3.5..=7.5;
    let m = mesh();
    let volume_mm3: f32 = m
        .indices
        .chunks(3)
        .map(|t| p(&m, t[0]).dot(p(&m, t[1]).cross(p(&m, t[2]))) / 6.0)
        .sum();
    let litres = volume_mm3 * 1e-6;
    assert!(LITRES.contains(&litres), "{litres} litres");
}

#[test]
fn head_has_adult_proportions() {
    let m = mesh();
    let lo = m
        .positions
        .iter()
        .fold([f32::MAX; 3], |a, b| [0, 1, 2].map(|k| a[k].min(b[k])));
    let hi = m
        .positions
        .iter()
        .fold([f32::MIN; 3], |a, b| [0, 1, 2].map(|k| a[k].max(b[k])));
    let width = hi[0] - lo[0]; // ears included
    let depth = hi[2] - lo[2]; // nose tip to the back of the skull
    assert!((150.0..=200.0).contains(&width), "width {width} mm");
    assert!((190.0..=235.0).contains(&depth), "depth {depth} mm");
    assert!(
        hi[1] > 100.0 && lo[1] < -150.0,
        "crown {} neck {}",
        hi[1],
        lo[1]
    );
}

#[test]
fn uvs_are_in_range_and_not_mirrored() {
    let m = mesh();
    assert!(m.uvs.iter().flatten().all(|c| (0.0..=1.0).contains(c)));
    for t in m.indices.chunks(3) {
        let area = (uv(&m, t[1]) - uv(&m, t[0])).perp_dot(uv(&m, t[2]) - uv(&m, t[0]));
        assert!(area > 0.0, "triangle {t:?} is flipped or empty in UV");
    }
}

#[test]
fn uv_islands_do_not_overlap() {
    // Texel centres strictly inside two triangles. Centres on a shared edge
    // are not counted, so a clean layout gives none at all.
    const SIZE: usize = 1024;
    const INSIDE: f32 = 1e-4;
    let m = mesh();
    let mut hits = vec![0u8; SIZE * SIZE];
    for t in m.indices.chunks(3) {
        let q = [0, 1, 2].map(|k| uv(&m, t[k]) * SIZE as f32);
        let area = (q[1] - q[0]).perp_dot(q[2] - q[0]);
        let lo = q[0].min(q[1]).min(q[2]).floor().max(glam::Vec2::ZERO);
        let hi = q[0]
            .max(q[1])
            .max(q[2])
            .ceil()
            .min(glam::Vec2::splat(SIZE as f32));
        for y in lo.y as usize..hi.y as usize {
            for x in lo.x as usize..hi.x as usize {
                let c = glam::Vec2::new(x as f32 + 0.5, y as f32 + 0.5);
                let w = [
                    (q[2] - q[1]).perp_dot(c - q[1]) / area,
                    (q[0] - q[2]).perp_dot(c - q[2]) / area,
                    (q[1] - q[0]).perp_dot(c - q[0]) / area,
                ];
                if w.iter().all(|&w| w > INSIDE) {
                    hits[y * SIZE + x] += 1;
                }
            }
        }
    }
    let twice = hits.iter().filter(|&&h| h > 1).count();
    assert_eq!(twice, 0, "texels covered twice");
    let covered = hits.iter().filter(|&&h| h > 0).count() as f32 / (SIZE * SIZE) as f32;
    // The layout should use the texture: measured 0.55.
    assert!(covered > 0.45, "islands cover {covered} of the texture");
}

/// Per triangle: UV area per mm^2 relative to the whole mesh's, and the
/// ratio of the larger to the smaller singular value of the 3D-to-UV map.
fn stretch(m: &HeadMesh) -> Vec<(f32, f32, f32)> {
    let tris: Vec<_> = m.indices.chunks(3).collect();
    let (mut total_uv, mut total_3d) = (0.0f64, 0.0f64);
    let mut per = Vec::new();
    for t in &tris {
        let (a, b, c) = (p(m, t[0]), p(m, t[1]), p(m, t[2]));
        let (ta, tb, tc) = (uv(m, t[0]), uv(m, t[1]), uv(m, t[2]));
        // Orthonormal 2D frame in the triangle's plane.
        let e1 = (b - a).normalize();
        let nrm = (b - a).cross(c - a);
        let e2 = nrm.cross(b - a).normalize();
        let q1 = glam::Vec2::new((b - a).dot(e1), (b - a).dot(e2));
        let q2 = glam::Vec2::new((c - a).dot(e1), (c - a).dot(e2));
        let s = glam::Mat2::from_cols(q1, q2);
        let u = glam::Mat2::from_cols(tb - ta, tc - ta);
        let j = u * s.inverse(); // mm -> uv
        let area3 = 0.5 * nrm.length();
        let det = j.determinant();
        // Singular values of a 2x2 matrix.
        let f = j.col(0).length_squared() + j.col(1).length_squared();
        let root = (f * f - 4.0 * det * det).max(0.0).sqrt();
        let s_max = ((f + root) * 0.5).sqrt();
        let s_min = ((f - root) * 0.5).max(1e-20).sqrt();
        total_uv += (det * area3) as f64;
        total_3d += area3 as f64;
        per.push((det, s_max / s_min, area3));
    }
    let mean_density = (total_uv / total_3d) as f32;
    per.into_iter()
        .map(|(det, aniso, area)| (det / mean_density, aniso, area))
        .collect()
}

/// The value below which `share` of the surface area lies.
fn area_percentile(values: &mut [(f32, f32)], share: f32) -> f32 {
    values.sort_by(|a, b| a.0.total_cmp(&b.0));
    let total: f32 = values.iter().map(|v| v.1).sum();
    let mut acc = 0.0;
    for &(v, a) in values.iter() {
        acc += a;
        if acc >= share * total {
            return v;
        }
    }
    values.last().unwrap().0
}

#[test]
fn uv_stretch_is_small() {
    // Measured on this layout: anisotropy (larger over smaller singular
    // value of the mm -> uv map) median 1.34, 95th percentile 2.45 by area;
    // texel density relative to the mean 0.85 .. 1.20 (5th .. 95th). Most of
    // the anisotropy is at the nape, where the band's rows shorten from
    // skull to neck, and under the jaw. The bounds sit a little above the
    // measurement, so a regression in the unwrap shows.
    const ANISO_MEDIAN: f32 = 1.45;
    const ANISO_P95: f32 = 2.65;
    const DENSITY_P05: f32 = 0.8;
    const DENSITY_P95: f32 = 1.3;
    let s = stretch(&mesh());
    let mut aniso: Vec<(f32, f32)> = s.iter().map(|&(_, a, w)| (a, w)).collect();
    let mut density: Vec<(f32, f32)> = s.iter().map(|&(d, _, w)| (d, w)).collect();
    let a95 = area_percentile(&mut aniso, 0.95);
    let d05 = area_percentile(&mut density, 0.05);
    let d95 = area_percentile(&mut density, 0.95);
    let a50 = area_percentile(&mut aniso, 0.5);
    eprintln!("anisotropy median {a50}, p95 {a95}; density p05 {d05}, p95 {d95}");
    assert!(
        a50 < ANISO_MEDIAN,
        "half the area has anisotropy below {a50}"
    );
    assert!(
        a95 < ANISO_P95,
        "95% of the area has anisotropy below {a95}"
    );
    assert!(
        d05 > DENSITY_P05 && d95 < DENSITY_P95,
        "texel density (relative) 5%..95%: {d05}..{d95}"
    );
}

#[test]
fn textures_have_their_sizes() {
    let albedo = png(default_head::albedo_png());
    let normal = png(default_head::normal_png());
    let thickness = png(default_head::thickness_png());
    assert_eq!(
        albedo.dimensions(),
        (head::TEXTURE_SIZE, head::TEXTURE_SIZE)
    );
    assert_eq!(
        normal.dimensions(),
        (head::TEXTURE_SIZE, head::TEXTURE_SIZE)
    );
    assert_eq!(
        thickness.dimensions(),
        (head::THICKNESS_SIZE, head::THICKNESS_SIZE)
    );
}

#[test]
fn every_texel_is_painted() {
    // Dilation fills the gaps between islands: no black background texel is
    // left for bilinear filtering or mipmaps to pull across a seam.
    let albedo = png(default_head::albedo_png());
    let dark = albedo
        .pixels()
        .filter(|t| t[0] < 20 && t[1] < 20 && t[2] < 20)
        .count();
    // The lash lines are the darkest painted skin, a few hundred texels.
    assert!(dark < 2000, "{dark} near-black texels");
    let normal = png(default_head::normal_png());
    for t in normal.pixels() {
        let n = glam::Vec3::new(
            t[0] as f32 - 128.0,
            t[1] as f32 - 128.0,
            t[2] as f32 - 128.0,
        ) / 127.0;
        // Unit length within 8-bit rounding, and facing out.
        assert!((n.length() - 1.0).abs() < 0.03 && n.z > 0.3, "normal {n}");
    }
}

/// Median thickness in mm over the thickness texels of the given triangles.
fn median_thickness(m: &HeadMesh, tris: &[usize], map: &image::RgbaImage) -> f32 {
    let size = map.width() as f32;
    let mut values = Vec::new();
    for &ti in tris {
        let t = &m.indices[3 * ti..3 * ti + 3];
        let c = (uv(m, t[0]) + uv(m, t[1]) + uv(m, t[2])) / 3.0;
        let (x, y) = ((c.x * size) as u32, ((1.0 - c.y) * size) as u32);
        values.push(map.get_pixel(x.min(map.width() - 1), y.min(map.height() - 1))[0]);
    }
    values.sort_unstable();
    values[values.len() / 2] as f32 / 255.0 * THICKNESS_MM_AT_255
}

#[test]
fn ears_are_thin_and_the_skull_is_thick() {
    // Cartilage plate about 2 mm, rolled rim about 5 mm, lobe about 5 mm.
    const EAR_MEDIAN_MAX_MM: f32 = 6.0;
    const SKULL_MEDIAN_MIN_MM: f32 = 39.0;
    let m = mesh();
    let map = png(default_head::thickness_png());
    let parts = components(&m);
    for ear in &parts[1..] {
        let mm = median_thickness(&m, ear, &map);
        assert!(mm < EAR_MEDIAN_MAX_MM, "ear median thickness {mm} mm");
    }
    let crown: Vec<usize> = parts[0]
        .iter()
        .copied()
        .filter(|&ti| p(&m, m.indices[3 * ti]).y > 60.0)
        .collect();
    let mm = median_thickness(&m, &crown, &map);
    assert!(mm > SKULL_MEDIAN_MIN_MM, "crown median thickness {mm} mm");
}

#[test]
fn mesh_encoding_round_trips() {
    let m = mesh();
    assert_eq!(head::decode_mesh(&head::encode_mesh(&m)), m);
}

#[test]
fn generation_is_deterministic() {
    // A fresh generation here (unoptimised test build) must give exactly the
    // bytes the optimised build script embedded: no seeds from the clock, no
    // hash-map order, no optimisation-dependent arithmetic.
    let fresh = head::generate();
    assert!(
        head::encode_mesh(&fresh.mesh) == head::encode_mesh(&mesh()),
        "mesh differs"
    );
    assert!(
        head::encode_png(&fresh.albedo).unwrap() == default_head::albedo_png(),
        "albedo differs"
    );
    assert!(
        head::encode_png(&fresh.normal).unwrap() == default_head::normal_png(),
        "normal differs"
    );
    assert!(
        head::encode_png(&fresh.thickness).unwrap() == default_head::thickness_png(),
        "thickness differs"
    );
}
