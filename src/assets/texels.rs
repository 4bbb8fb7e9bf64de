//! Texture space: finding the texel centres a mesh's UV triangles cover, and
//! filling the texels around its islands from their edges. The layer filters
//! (src/assets/layers.rs) and the brute-force diffusion reference
//! (src/shading/diffusion.rs) both work texel by texel over a head's UV
//! layout and share these two.
//!
//! Texel (x, y) has its centre at (x + 0.5, y + 0.5) in texel units; row 0
//! is v = 0, as in the project's `Image`. Only `std`, so build.rs can mount
//! this file with the layers.

/// A texel centre that a triangle's bounding box covers, seen from the
/// triangle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Centre {
    /// Its column and row, before any clipping or wrapping (a triangle that
    /// crosses the texture's border gives columns below 0 or past its size).
    pub x: i64,
    pub y: i64,
    /// Barycentric coordinates of the centre: all >= 0 inside.
    pub bary: [f64; 3],
    /// Signed distance to the nearest edge, texels: positive inside.
    pub inside_by: f64,
}

/// Visits every texel centre within `pad` texels of the bounding box of the
/// triangle `q` (its corners in texel units), row by row; with `clip`
/// (width, height), only those inside the texture. Returns false, visiting
/// nothing, for a triangle with no area or a corner that is not finite.
pub fn for_each_centre(
    q: [[f64; 2]; 3],
    pad: f64,
    clip: Option<(usize, usize)>,
    mut visit: impl FnMut(Centre),
) -> bool {
    let area2 = cross(sub(q[1], q[0]), sub(q[2], q[0]));
    if area2 == 0.0 || !area2.is_finite() {
        return false;
    }
    // Edges as (origin, unit direction) so an edge function is a signed
    // distance in texels, positive inside whichever the winding.
    let winding = area2.signum();
    let edges = [0, 1, 2].map(|i| {
        let (a, b) = (q[i], q[(i + 1) % 3]);
        let d = sub(b, a);
        let length = (d[0] * d[0] + d[1] * d[1]).sqrt();
        (a, [d[0] / length * winding, d[1] / length * winding])
    });
    let range = |axis: usize, size: Option<usize>| {
        let lo = q.iter().map(|c| c[axis]).fold(f64::INFINITY, f64::min);
        let hi = q.iter().map(|c| c[axis]).fold(f64::NEG_INFINITY, f64::max);
        let (mut first, mut last) = ((lo - pad - 0.5).ceil(), (hi + pad - 0.5).floor());
        if let Some(size) = size {
            first = first.clamp(0.0, size as f64);
            last = last.clamp(-1.0, size as f64 - 1.0);
        }
        first as i64..=last as i64
    };
    for y in range(1, clip.map(|c| c.1)) {
        for x in range(0, clip.map(|c| c.0)) {
            let c = [x as f64 + 0.5, y as f64 + 0.5];
            let edge = |a: [f64; 2], b: [f64; 2]| cross(sub(b, a), sub(c, a)) / area2;
            let b0 = edge(q[1], q[2]);
            let b1 = edge(q[2], q[0]);
            let bary = [b0, b1, 1.0 - b0 - b1];
            let inside_by = edges
                .iter()
                .map(|&(a, d)| cross(d, sub(c, a)))
                .fold(f64::INFINITY, f64::min);
            visit(Centre {
                x,
                y,
                bary,
                inside_by,
            });
        }
    }
    true
}

fn sub(a: [f64; 2], b: [f64; 2]) -> [f64; 2] {
    [a[0] - b[0], a[1] - b[1]]
}

fn cross(a: [f64; 2], b: [f64; 2]) -> f64 {
    a[0] * b[1] - a[1] * b[0]
}

/// Fills texels outside `filled` from the filled ones, ring by ring up to
/// `max_rings` rings out (8-connected): each texel of a ring takes the mean
/// of its neighbours in earlier rings, so the fill is a smooth extension of
/// the island edges rather than streaks, and bilinear sampling at an
/// island's edge reads no empty texel. A breadth-first search, O(texels).
/// Texels farther out keep their value; the texture's border does not wrap.
pub fn dilate<const N: usize>(
    texels: &mut [[f32; N]],
    width: usize,
    height: usize,
    filled: &[bool],
    max_rings: u32,
) {
    assert_eq!(filled.len(), width * height, "one flag per texel");
    assert_eq!(texels.len(), width * height, "one value per texel");
    const UNREACHED: u32 = u32::MAX;
    let mut ring_of: Vec<u32> = filled
        .iter()
        .map(|&c| if c { 0 } else { UNREACHED })
        .collect();
    let neighbours = |i: usize| {
        let (x, y) = ((i % width) as isize, (i / width) as isize);
        [
            (-1, -1),
            (0, -1),
            (1, -1),
            (-1, 0),
            (1, 0),
            (-1, 1),
            (0, 1),
            (1, 1),
        ]
        .into_iter()
        .map(move |(dx, dy)| (x + dx, y + dy))
        .filter(|&(nx, ny)| nx >= 0 && ny >= 0 && nx < width as isize && ny < height as isize)
        .map(move |(nx, ny)| ny as usize * width + nx as usize)
    };
    // Ring 1: the empty texels touching a filled one. Testing the flag first
    // keeps this scan cheap on maps that are mostly filled.
    let mut current: Vec<usize> = (0..texels.len())
        .filter(|&i| !filled[i] && neighbours(i).any(|n| filled[n]))
        .collect();
    let mut ring = 1u32;
    for &i in &current {
        ring_of[i] = ring;
    }
    while !current.is_empty() && ring <= max_rings {
        for &i in &current {
            let mut sum = [0.0f32; N];
            let mut count = 0.0f32;
            for n in neighbours(i).filter(|&n| ring_of[n] < ring) {
                for c in 0..N {
                    sum[c] += texels[n][c];
                }
                count += 1.0;
            }
            texels[i] = sum.map(|s| s / count);
        }
        let mut next = Vec::new();
        for &i in &current {
            for n in neighbours(i) {
                if ring_of[n] == UNREACHED {
                    ring_of[n] = ring + 1;
                    next.push(n);
                }
            }
        }
        current = next;
        ring += 1;
    }
}

/// How stretched a UV layout is: for each texel of a `size` x `size` map,
/// how many millimetres of surface one unit of u and one unit of v span
/// there (|∂p/∂u| and |∂p/∂v| of the triangle whose texel it is), and
/// whether a triangle covers the texel's centre. A blur in texture space
/// divides by these to measure its kernel on the surface. Triangles with no
/// UV area or a corner that is not finite are skipped.
pub fn stretch_map(
    positions: &[[f32; 3]],
    uvs: &[[f32; 2]],
    indices: &[u32],
    size: usize,
) -> (Vec<[f32; 2]>, Vec<bool>) {
    let mut stretch = vec![[0.0f32; 2]; size * size];
    let mut covered = vec![false; size * size];
    for tri in indices.chunks_exact(3) {
        let Some(corners) = tri
            .iter()
            .map(|&i| Some((positions.get(i as usize)?, uvs.get(i as usize)?)))
            .collect::<Option<Vec<_>>>()
        else {
            continue;
        };
        let p = |k: usize| corners[k].0.map(|c| c as f64);
        let t = |k: usize| corners[k].1.map(|c| c as f64);
        let e1 = [0, 1, 2].map(|c| p(1)[c] - p(0)[c]);
        let e2 = [0, 1, 2].map(|c| p(2)[c] - p(0)[c]);
        let d1 = sub(t(1), t(0));
        let d2 = sub(t(2), t(0));
        let det = cross(d1, d2);
        if det == 0.0 || !det.is_finite() {
            continue;
        }
        // [∂p/∂u ∂p/∂v] = [e1 e2] [d1 d2]^-1.
        let dp_du = [0, 1, 2].map(|c| (e1[c] * d2[1] - e2[c] * d1[1]) / det);
        let dp_dv = [0, 1, 2].map(|c| (e2[c] * d1[0] - e1[c] * d2[0]) / det);
        let length = |v: [f64; 3]| (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
        let s = [length(dp_du) as f32, length(dp_dv) as f32];
        if !(s[0].is_finite() && s[1].is_finite()) {
            continue;
        }
        let q = [0, 1, 2].map(|k| [t(k)[0] * size as f64, t(k)[1] * size as f64]);
        for_each_centre(q, 0.0, Some((size, size)), |c| {
            if c.bary.iter().all(|&b| b >= 0.0) {
                let i = c.y as usize * size + c.x as usize;
                stretch[i] = s;
                covered[i] = true;
            }
        });
    }
    (stretch, covered)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_half_square_covers_the_centres_below_its_diagonal() {
        let q = [[0.0, 0.0], [4.0, 0.0], [0.0, 4.0]];
        let mut inside = Vec::new();
        assert!(for_each_centre(q, 0.0, Some((4, 4)), |c| {
            if c.bary.iter().all(|&b| b >= 0.0) {
                inside.push((c.x, c.y));
            }
        }));
        // Centres with x + y + 1 <= 4: 4 + 3 + 2 + 1.
        assert_eq!(inside.len(), 10);
        assert!(inside.iter().all(|&(x, y)| x + y <= 3));
        let mut unclipped = 0;
        for_each_centre([[-1.0, -1.0], [1.0, -1.0], [-1.0, 1.0]], 0.0, None, |_| {
            unclipped += 1
        });
        assert_eq!(unclipped, 4);
        assert!(!for_each_centre(
            [[0.0, 0.0]; 3],
            1.0,
            None,
            |_| unreachable!()
        ));
    }

    #[test]
    fn the_signed_distance_is_in_texels_either_winding() {
        let ccw = [[0.0, 0.0], [10.0, 0.0], [0.0, 10.0]];
        let cw = [ccw[0], ccw[2], ccw[1]];
        for q in [ccw, cw] {
            for_each_centre(q, 0.0, None, |c| {
                if (c.x, c.y) == (1, 3) {
                    // Nearest edge: x = 0, at 1.5 texels.
                    assert!((c.inside_by - 1.5).abs() < 1e-12, "{c:?}");
                }
            });
        }
    }

    #[test]
    fn a_square_stretched_twice_along_u_says_so() {
        // A 20 mm x 10 mm rectangle mapped onto the whole UV square.
        let p = [
            [0.0, 0.0, 0.0],
            [20.0, 0.0, 0.0],
            [20.0, 10.0, 0.0],
            [0.0, 10.0, 0.0],
        ];
        let t = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
        let (s, covered) = stretch_map(&p, &t, &[0, 1, 2, 0, 2, 3], 8);
        assert!(covered.iter().all(|&c| c));
        for v in s {
            assert!(
                (v[0] - 20.0).abs() < 1e-4 && (v[1] - 10.0).abs() < 1e-4,
                "{v:?}"
            );
        }
    }

    #[test]
    fn dilation_fills_ring_by_ring_and_leaves_the_rest() {
        // One filled texel in a 5 x 1 strip, two rings.
        let mut t = vec![[0.0f32; 1], [0.0], [6.0], [0.0], [0.0]];
        let filled = [false, false, true, false, false];
        dilate(&mut t, 5, 1, &filled, 1);
        assert_eq!(t, vec![[0.0], [6.0], [6.0], [6.0], [0.0]]);
        let mut t = vec![[0.0f32; 1], [0.0], [6.0], [0.0], [0.0]];
        dilate(&mut t, 5, 1, &filled, 2);
        assert_eq!(t, vec![[6.0]; 5]);
    }
}
