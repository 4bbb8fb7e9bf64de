//! Per-vertex surface curvature, 1/mm, for Penner's pre-integrated skin
//! lookup (src/shading/preintegrated.rs), which needs how tightly the surface bends
//! at each point: the ring of radius r = 1/κ it stands for.
//!
//! The estimate is the mean curvature H = (κ₁ + κ₂) / 2, the mean of the
//! normal curvature over all directions in the tangent plane (Euler's
//! theorem), sampled along the mesh edges. Along an edge from vertex i to j
//! the normal curvature is, to first order (the normal turns by κ per unit
//! length along a normal section),
//!
//! κᵢⱼ = (nⱼ - nᵢ) · (pⱼ - pᵢ) / |pⱼ - pᵢ|²,
//!
//! the finite difference of normals along an edge that Rusinkiewicz fits
//! the second fundamental form to ("Estimating Curvatures and Their
//! Derivatives on Triangle Meshes", 3DPVT 2004); here it is averaged
//! directly, which needs no per-vertex frame. It is exact on a sphere with
//! exact normals (nᵢ = pᵢ / r gives 1/r for every edge). Each edge speaks for the directions halfway to its neighbours:
//! its weight is half the two corner angles at i that it borders, so the
//! mean is a trapezoid rule over the full turn, and a vertex with many
//! edges crowded one way is not biased that way (a plain mean over edges
//! is). Convex is positive with outward normals.
//!
//! The mean is taken signed and smoothed once over the welded neighbours
//! (noise in the scanned normals then cancels instead of rectifying into a
//! bias), and only then made absolute. Penner's table is built for convex
//! rings; a dent is looked up as the bump of the same radius, as Penner's
//! own screen-space estimate, length(fwidth(N)) / length(fwidth(P)), does
//! too. Unlike that estimate, a saddle (κ₁ = -κ₂, H = 0) looks flat here.
//!
//! Vertices with bit-identical positions (the scans split them along UV
//! seams) are welded first, so both copies get one value and the seam does
//! not show in the lookup.

use std::collections::HashMap;

use glam::Vec3;

use crate::assets::mesh::tangents;

/// Passes of [`smooth`] over the signed mean. One: on the scanned Lee
/// Perry Smith head it takes the largest estimate from 8.1 to 3.9/mm and
/// p99 from 1.12 to 0.99/mm (lone vertices; a picture of the estimate shows
/// eyelid rims, lips and ears brightest) while the median moves 4 % (0.070
/// to 0.067/mm); on the default head the median moves 1 %. A sphere, and a
/// cylinder away from its ends, keep their value exactly.
pub const SMOOTHING_PASSES: usize = 1;

/// Curvature per vertex, 1/mm (or 1 per the positions' unit), ≥ 0 and
/// finite. Degenerate edges and triangles are skipped; vertices with no
/// usable edge, a zero or non-finite normal, or a non-finite position get 0.
/// Triangles with an index out of range are skipped. `normals` shorter than
/// `positions` count as zero normals past their end.
pub fn per_vertex(positions: &[Vec3], normals: &[Vec3], indices: &[u32]) -> Vec<f32> {
    estimate(positions, normals, indices, SMOOTHING_PASSES)
}

fn estimate(positions: &[Vec3], normals: &[Vec3], indices: &[u32], passes: usize) -> Vec<f32> {
    let (group_of, groups) = weld_by_position(positions);

    // One unit normal per welded group: the mean of its copies' normals.
    let mut normal_sum = vec![Vec3::ZERO; groups];
    let mut position = vec![Vec3::ZERO; groups];
    for (v, &g) in group_of.iter().enumerate() {
        let Some(g) = g else { continue };
        position[g] = positions[v];
        if let Some(n) = normals.get(v).copied().and_then(tangents::unit) {
            normal_sum[g] += n;
        }
    }
    let normal: Vec<Option<Vec3>> = normal_sum.into_iter().map(tangents::unit).collect();

    // Σ angle-weighted edge curvature and Σ angle, per group, in f64: a
    // vertex of valence 6 sums 12 terms of mixed sign.
    let mut sum = vec![0.0f64; groups];
    let mut weight = vec![0.0f64; groups];
    let mut neighbours: Vec<Vec<u32>> = vec![Vec::new(); groups];
    for tri in indices.chunks_exact(3) {
        let [Some(a), Some(b), Some(c)] =
            [tri[0], tri[1], tri[2]].map(|v| group_of.get(v as usize).copied().flatten())
        else {
            continue;
        };
        let g = [a, b, c];
        if g[0] == g[1] || g[1] == g[2] || g[0] == g[2] {
            continue;
        }
        for k in 0..3 {
            let (i, j, l) = (g[k], g[(k + 1) % 3], g[(k + 2) % 3]);
            for other in [j, l] {
                if !neighbours[i].contains(&(other as u32)) {
                    neighbours[i].push(other as u32);
                }
            }
            let Some(ni) = normal[i] else { continue };
            let angle = corner_angle(position[i], position[j], position[l]);
            if angle.is_nan() || angle <= 0.0 {
                continue;
            }
            for other in [j, l] {
                let Some(nj) = normal[other] else { continue };
                let Some(kappa) = edge_curvature(position[i], ni, position[other], nj) else {
                    continue;
                };
                sum[i] += 0.5 * angle * kappa;
                weight[i] += 0.5 * angle;
            }
        }
    }
    let mut mean: Vec<f64> = sum
        .iter()
        .zip(&weight)
        .map(|(&s, &w)| if w > 0.0 { s / w } else { 0.0 })
        .collect();
    for _ in 0..passes {
        mean = smooth(&mean, &neighbours, &weight);
    }

    group_of
        .iter()
        .map(|g| match g {
            Some(g) => {
                let h = mean[*g].abs() as f32;
                if h.is_finite() {
                    h
                } else {
                    0.0
                }
            }
            None => 0.0,
        })
        .collect()
}

/// One pass of a uniform mean over each vertex and its welded neighbours;
/// vertices without an estimate (zero weight) neither give nor take.
fn smooth(mean: &[f64], neighbours: &[Vec<u32>], weight: &[f64]) -> Vec<f64> {
    (0..mean.len())
        .map(|i| {
            if weight[i] <= 0.0 {
                return 0.0;
            }
            let (mut s, mut n) = (mean[i], 1.0);
            for &j in &neighbours[i] {
                if weight[j as usize] > 0.0 {
                    s += mean[j as usize];
                    n += 1.0;
                }
            }
            s / n
        })
        .collect()
}

/// The normal curvature along the edge from (pᵢ, nᵢ) to (pⱼ, nⱼ), in f64;
/// None for a zero-length or non-finite edge.
fn edge_curvature(pi: Vec3, ni: Vec3, pj: Vec3, nj: Vec3) -> Option<f64> {
    let e = pj.as_dvec3() - pi.as_dvec3();
    let len2 = e.length_squared();
    let kappa = (nj.as_dvec3() - ni.as_dvec3()).dot(e) / len2;
    (len2 > 0.0 && kappa.is_finite()).then_some(kappa)
}

/// The angle at `corner` between the edges to `b` and `c`, radians, in
/// f64 (so huge coordinates do not overflow); 0 when either is zero.
fn corner_angle(corner: Vec3, b: Vec3, c: Vec3) -> f64 {
    let (a, b) = (
        b.as_dvec3() - corner.as_dvec3(),
        c.as_dvec3() - corner.as_dvec3(),
    );
    let (la, lb) = (a.length(), b.length());
    if !(la > 0.0 && lb > 0.0 && la.is_finite() && lb.is_finite()) {
        return 0.0;
    }
    let (a, b) = (a / la, b / lb);
    a.cross(b).length().atan2(a.dot(b))
}

/// A group per vertex: bit-identical finite positions share one (-0 and +0
/// are one); non-finite positions get none.
fn weld_by_position(positions: &[Vec3]) -> (Vec<Option<usize>>, usize) {
    let key = |x: f32| if x == 0.0 { 0 } else { x.to_bits() };
    let mut ids = HashMap::with_capacity(positions.len());
    let group_of = positions
        .iter()
        .map(|p| {
            p.is_finite().then(|| {
                let next = ids.len();
                *ids.entry([key(p.x), key(p.y), key(p.z)]).or_insert(next)
            })
        })
        .collect();
    (group_of, ids.len())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A latitude-longitude sphere as UV-sphere generators make it: the
    /// seam column (u = 0 and u = 1) and each pole repeated per segment,
    /// as bit-identical copies. Exact radial normals.
    fn uv_sphere(r: f32, rings: usize, segments: usize) -> (Vec<Vec3>, Vec<Vec3>, Vec<u32>) {
        let mut p = Vec::new();
        for i in 0..=rings {
            let theta = std::f32::consts::PI * i as f32 / rings as f32;
            for j in 0..=segments {
                let phi = std::f32::consts::TAU * (j % segments) as f32 / segments as f32;
                let (st, ct) = theta.sin_cos();
                // sin(π) is -8.7e-8 in f32: make the poles points.
                let st = if i == 0 || i == rings { 0.0 } else { st };
                p.push(Vec3::new(st * phi.cos(), ct, st * phi.sin()) * r);
            }
        }
        let n = p.iter().map(|p| p.normalize()).collect();
        let row = segments as u32 + 1;
        let mut idx = Vec::new();
        for i in 0..rings as u32 {
            for j in 0..segments as u32 {
                let (a, b) = (i * row + j, i * row + j + 1);
                let (c, d) = (a + row, b + row);
                if i != 0 {
                    idx.extend([a, b, c]);
                }
                if i + 1 != rings as u32 {
                    idx.extend([b, d, c]);
                }
            }
        }
        (p, n, idx)
    }

    /// An open cylinder of radius r around Y, `rings` + 1 rings of
    /// `segments` vertices (welded around), quads `aspect` times as tall as
    /// wide, each split along the same diagonal. Exact radial normals.
    fn cylinder(
        r: f32,
        rings: usize,
        segments: usize,
        aspect: f32,
    ) -> (Vec<Vec3>, Vec<Vec3>, Vec<u32>) {
        let width = 2.0 * r * (std::f32::consts::PI / segments as f32).sin();
        let (mut p, mut n) = (Vec::new(), Vec::new());
        for i in 0..=rings {
            for j in 0..segments {
                let phi = std::f32::consts::TAU * j as f32 / segments as f32;
                n.push(Vec3::new(phi.cos(), 0.0, phi.sin()));
                p.push(Vec3::new(
                    r * phi.cos(),
                    aspect * width * i as f32,
                    r * phi.sin(),
                ));
            }
        }
        let s = segments as u32;
        let mut idx = Vec::new();
        for i in 0..rings as u32 {
            for j in 0..s {
                let (a, b) = (i * s + j, i * s + (j + 1) % s);
                idx.extend([a, a + s, b, b, a + s, b + s]);
            }
        }
        (p, n, idx)
    }

    fn grid(size: usize, spacing: f32) -> (Vec<Vec3>, Vec<Vec3>, Vec<u32>) {
        let p: Vec<Vec3> = (0..size * size)
            .map(|k| Vec3::new((k % size) as f32, (k / size) as f32, 0.0) * spacing)
            .collect();
        let n = vec![Vec3::Z; p.len()];
        let s = size as u32;
        let mut idx = Vec::new();
        for y in 0..s - 1 {
            for x in 0..s - 1 {
                let a = y * s + x;
                idx.extend([a, a + 1, a + s, a + 1, a + s + 1, a + s]);
            }
        }
        (p, n, idx)
    }

    #[test]
    fn a_sphere_is_one_over_its_radius_everywhere() {
        // Exact normals make every edge's estimate 1/r; what is left is
        // f32 rounding of the positions and normals, a few 1e-7.
        for r in [10.0, 40.0] {
            let (p, n, i) = uv_sphere(r, 24, 48);
            for (v, k) in per_vertex(&p, &n, &i).iter().enumerate() {
                assert!((k * r - 1.0).abs() < 1e-5, "r {r} mm, vertex {v}: {k}/mm");
            }
        }
    }

    #[test]
    fn a_sphere_with_generated_normals_is_close() {
        // Area- and angle-weighted normals (what a loaded mesh without
        // normals gets) are not quite radial; measured worst 2.8 % on the
        // pole fans of slivers (first two rings), 1.3 % elsewhere, the same
        // at both radii.
        for r in [10.0, 40.0] {
            let (p, _, i) = uv_sphere(r, 24, 48);
            let n = tangents::generate_normals(&p, &i);
            let k = per_vertex(&p, &n, &i);
            let row = 49;
            for (v, k) in k.iter().enumerate() {
                let pole = v < 2 * row || v >= 23 * row;
                let tolerance = if pole { 0.03 } else { 0.015 };
                assert!(
                    (k * r - 1.0).abs() < tolerance,
                    "r {r} mm, vertex {v}: {k}/mm"
                );
            }
        }
    }

    #[test]
    fn seam_copies_get_the_same_value_as_a_welded_mesh() {
        let (p, _, i) = uv_sphere(10.0, 12, 24);
        // A lumpy sphere, so the values differ from vertex to vertex.
        let bump = |q: Vec3| q * (1.0 + 0.1 * (3.0 * q.x).sin() * (2.0 * q.y).cos());
        let p: Vec<Vec3> = p.into_iter().map(bump).collect();
        let n = tangents::generate_normals(&p, &i);
        let k = per_vertex(&p, &n, &i);
        // Copies: the seam column j = 0 and j = segments, and the poles.
        let row = 25;
        for ring in 0..=12 {
            assert_eq!(k[ring * row], k[ring * row + 24], "ring {ring}");
        }
        for pole in [0, 12 * row] {
            assert!(k[pole..pole + row].iter().all(|&v| v == k[pole]));
        }
        // The same sphere welded by hand: first copy of each position.
        let mut first = HashMap::new();
        let remap: Vec<u32> = p
            .iter()
            .enumerate()
            .map(|(v, q)| {
                *first
                    .entry(q.to_array().map(f32::to_bits))
                    .or_insert(v as u32)
            })
            .collect();
        let welded: Vec<u32> = i.iter().map(|&v| remap[v as usize]).collect();
        let kw = per_vertex(&p, &n, &welded);
        for v in 0..p.len() {
            let w = remap[v] as usize;
            assert!(
                (k[v] - kw[w]).abs() <= 1e-6 * kw[w].max(1e-3),
                "vertex {v}: {} vs {}",
                k[v],
                kw[w]
            );
            assert!(k[v] > 0.0);
        }
    }

    #[test]
    fn a_plane_is_flat() {
        let (p, n, i) = grid(20, 3.0);
        assert!(per_vertex(&p, &n, &i).iter().all(|&k| k == 0.0));
    }

    #[test]
    fn a_cylinder_is_half_one_over_its_radius() {
        // The mean of the normal curvatures of a cylinder is 1/(2r). With
        // square quads the edges (axial 0, around 1/r, diagonal 1/(2r))
        // weighted by their angular sectors (67.5°, 67.5°, 45°) give
        // exactly that. Quads twice as tall as wide give 0.476/r (around
        // 1/r at 76.7°, diagonal 1/(5r) at 45°, axial at 58.3°): the
        // trapezoid rule over six uneven directions; a plain mean over the
        // six edges would give 0.4/r. The boundary rings (half a fan) and
        // the rings next to them (smoothed with them) are not checked.
        let r = 10.0;
        for (aspect, expected) in [(1.0, 0.5), (2.0, 0.4762)] {
            let (p, n, i) = cylinder(r, 12, 48, aspect);
            let k = per_vertex(&p, &n, &i);
            for (v, k) in k.iter().enumerate().skip(2 * 48).take(9 * 48) {
                assert!(
                    (k * r - expected).abs() < 1e-4,
                    "aspect {aspect}, vertex {v}: {}/r",
                    k * r
                );
            }
        }
    }

    #[test]
    fn degenerate_input_gives_zeros_not_nans() {
        let p = vec![
            Vec3::ZERO,
            Vec3::X,
            Vec3::Y,
            Vec3::NAN,
            Vec3::splat(f32::INFINITY),
            Vec3::X,                  // a copy of 1
            Vec3::new(5.0, 5.0, 5.0), // used by nothing
            Vec3::splat(1e30),
            Vec3::splat(-1e30),
            Vec3::new(1e30, -1e30, 0.0),
        ];
        let n = vec![
            Vec3::Z,
            Vec3::ZERO,
            Vec3::new(0.0, 1.0, 1.0),
            Vec3::Z,
            Vec3::NAN,
        ];
        let idx = [
            0, 1, 2, // fine, but 1 has a zero normal (its copy 5 has none)
            0, 0, 2, // repeated corner
            0, 3, 4, // non-finite corners
            0, 1, 5, // 1 and 5 weld: a line
            0, 2, 99, // out of range
            7, 8, 9, // huge: edges overflow to infinity
            2, 1, // a trailing pair
        ];
        let k = per_vertex(&p, &n, &idx);
        assert_eq!(k.len(), p.len());
        assert!(k.iter().all(|k| k.is_finite() && *k >= 0.0), "{k:?}");
        for v in [1, 3, 4, 5, 6, 7, 8, 9] {
            assert_eq!(k[v], 0.0, "vertex {v}");
        }
        assert!(per_vertex(&[], &[], &[]).is_empty());
        assert_eq!(per_vertex(&p, &[], &idx), vec![0.0; p.len()]);
    }

    #[test]
    fn the_default_head_has_a_head_s_curvatures() {
        // Measured on the built-in head (21383 vertices): median 0.011/mm
        // (a 90 mm radius), p95 0.092, max 0.34; so half of it is flatter
        // than a cheek and nothing is tighter than KAPPA_MAX.
        let raw = crate::assets::default_head::mesh();
        let positions: Vec<Vec3> = raw.positions.iter().map(|p| Vec3::from_array(*p)).collect();
        let uvs: Vec<glam::Vec2> = raw.uvs.iter().map(|t| glam::Vec2::from_array(*t)).collect();
        let (m, _) =
            crate::assets::mesh::build::build_mesh(&positions, Some(&uvs), None, &raw.indices)
                .unwrap();
        let mut k = per_vertex(&m.positions, &m.normals, &m.indices);
        assert!(k.iter().all(|k| k.is_finite()));
        k.sort_by(f32::total_cmp);
        let (median, max) = (k[k.len() / 2], k[k.len() - 1]);
        assert!((0.005..0.025).contains(&median), "median {median}/mm");
        assert!(
            max <= crate::shading::preintegrated::KAPPA_MAX_PER_MM as f32,
            "max {max}/mm"
        );
    }

    #[test]
    #[ignore = "prints the curvature distribution of the default head and a scan"]
    fn measure_heads() {
        let quantiles = |mut k: Vec<f32>| {
            k.sort_by(f32::total_cmp);
            let q = |f: f64| k[((k.len() - 1) as f64 * f) as usize];
            format!(
                "median {:.4}, p90 {:.4}, p95 {:.4}, p99 {:.4}, max {:.4}",
                q(0.5),
                q(0.9),
                q(0.95),
                q(0.99),
                q(1.0)
            )
        };
        let default = crate::assets::load::default_head().unwrap().mesh;
        let scan = std::path::Path::new("../shared/heads/lee_perry_smith/LeePerrySmith.obj");
        let mut heads = vec![("default head", default)];
        if let Ok(loaded) = crate::assets::import::obj::load_obj(scan) {
            let mut m = loaded.mesh;
            crate::assets::mesh::fit::fit(&mut m, &crate::assets::mesh::fit::Scale::ByHead);
            heads.push(("Lee Perry Smith", m));
        }
        for (name, m) in heads {
            let edges: Vec<f32> = m
                .indices
                .chunks_exact(3)
                .flat_map(|t| (0..3).map(move |k| (t[k], t[(k + 1) % 3])))
                .map(|(a, b)| (m.positions[a as usize] - m.positions[b as usize]).length())
                .collect();
            println!(
                "{name}: {} vertices, {} triangles; edges (mm): {}",
                m.positions.len(),
                m.triangle_count(),
                quantiles(edges)
            );
            for passes in [0, 1, 2] {
                let (mut wall, mut cpu) = (Vec::new(), Vec::new());
                let mut k = Vec::new();
                for _ in 0..5 {
                    let (t0, c0) = (
                        std::time::Instant::now(),
                        crate::util::clock::thread_cpu_ms(),
                    );
                    k = estimate(&m.positions, &m.normals, &m.indices, passes);
                    wall.push(t0.elapsed().as_secs_f64() * 1e3);
                    cpu.push(crate::util::clock::thread_cpu_ms() - c0);
                }
                wall.sort_by(f64::total_cmp);
                cpu.sort_by(f64::total_cmp);
                println!(
                    "  {passes} smoothing passes: {} /mm; median of 5: {:.1} ms wall, {:.1} ms on CPU",
                    quantiles(k),
                    wall[2],
                    cpu[2]
                );
            }
        }
    }
}
