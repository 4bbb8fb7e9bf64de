//! The closest point of a triangle mesh to a query point: a bounding volume
//! hierarchy built by median splits along the longest axis (the plain BVH
//! of Ericson, "Real-Time Collision Detection", 2005, chapter 6) and the
//! point-triangle test of the same book, section 5.1.5. The face fit
//! (src/tools/face_fit) asks it for every canonical-face vertex at every
//! ICP step: about 60,000 triangles and 470 queries, a few hundred times.
//! [`Bvh::any`] walks the same tree for other queries: the diffusion
//! reference's shadow rays (src/shading/occlusion/ray_cast.rs).

use glam::Vec3;

/// Triangles per leaf: below this a split saves less than it costs.
const LEAF_TRIANGLES: usize = 4;

struct Node {
    lo: Vec3,
    hi: Vec3,
    /// Leaf: `first..first + count` of `Bvh::order`; inner: children at
    /// `first` and `first + 1` of `Bvh::nodes`, `count == 0`.
    first: u32,
    count: u32,
}

/// A mesh's triangles, sorted into boxes for closest-point queries.
pub struct Bvh {
    nodes: Vec<Node>,
    order: Vec<u32>,
    corners: Vec<[Vec3; 3]>,
}

/// What a query found: the point, its distance and the triangle's number.
#[derive(Clone, Copy, Debug)]
pub struct Hit {
    pub point: Vec3,
    pub distance: f32,
    pub triangle: u32,
}

impl Bvh {
    /// The hierarchy over `indices` (three a triangle) into `positions`.
    /// Triangles with an index out of range are left out.
    pub fn new(positions: &[Vec3], indices: &[u32]) -> Bvh {
        let corners: Vec<[Vec3; 3]> = indices
            .chunks_exact(3)
            .filter(|t| t.iter().all(|&i| (i as usize) < positions.len()))
            .map(|t| [0, 1, 2].map(|k| positions[t[k] as usize]))
            .collect();
        let centroids: Vec<Vec3> = corners.iter().map(|c| (c[0] + c[1] + c[2]) / 3.0).collect();
        let mut order: Vec<u32> = (0..corners.len() as u32).collect();
        let mut nodes = vec![Node {
            lo: Vec3::ZERO,
            hi: Vec3::ZERO,
            first: 0,
            count: 0,
        }];
        // (node, start, end) still to split; iterative, so a deep tree
        // cannot overflow the stack.
        let mut todo = vec![(0usize, 0usize, corners.len())];
        while let Some((n, start, end)) = todo.pop() {
            let (lo, hi) = order[start..end].iter().fold(
                (Vec3::splat(f32::MAX), Vec3::splat(f32::MIN)),
                |(lo, hi), &t| {
                    let c = &corners[t as usize];
                    (
                        lo.min(c[0].min(c[1]).min(c[2])),
                        hi.max(c[0].max(c[1]).max(c[2])),
                    )
                },
            );
            nodes[n].lo = lo;
            nodes[n].hi = hi;
            if end - start <= LEAF_TRIANGLES {
                nodes[n].first = start as u32;
                nodes[n].count = (end - start) as u32;
                continue;
            }
            let axis = (hi - lo).max_position();
            let mid = (start + end) / 2;
            order[start..end].select_nth_unstable_by(mid - start, |&a, &b| {
                centroids[a as usize][axis].total_cmp(&centroids[b as usize][axis])
            });
            let child = nodes.len();
            for _ in 0..2 {
                nodes.push(Node {
                    lo: Vec3::ZERO,
                    hi: Vec3::ZERO,
                    first: 0,
                    count: 0,
                });
            }
            nodes[n].first = child as u32;
            nodes[n].count = 0;
            todo.push((child, start, mid));
            todo.push((child + 1, mid, end));
        }
        Bvh {
            nodes,
            order,
            corners,
        }
    }

    /// The closest point of the mesh to `p`; with no triangles, `p` itself
    /// at an infinite distance.
    pub fn closest(&self, p: Vec3) -> Hit {
        let mut best = Hit {
            point: p,
            distance: f32::INFINITY,
            triangle: u32::MAX,
        };
        if self.corners.is_empty() {
            return best;
        }
        let mut best_sq = f32::INFINITY;
        let mut stack: Vec<(u32, f32)> = Vec::with_capacity(64);
        stack.push((0, box_distance_sq(p, &self.nodes[0])));
        while let Some((n, d_sq)) = stack.pop() {
            if d_sq >= best_sq {
                continue;
            }
            let node = &self.nodes[n as usize];
            if node.count > 0 {
                let leaf = node.first as usize..(node.first + node.count) as usize;
                for &t in &self.order[leaf] {
                    let q = closest_on_triangle(p, &self.corners[t as usize]);
                    let e = q.distance_squared(p);
                    if e < best_sq {
                        best_sq = e;
                        best.point = q;
                        best.triangle = t;
                    }
                }
            } else {
                let (a, b) = (node.first, node.first + 1);
                let da = box_distance_sq(p, &self.nodes[a as usize]);
                let db = box_distance_sq(p, &self.nodes[b as usize]);
                // The nearer child last, so it is searched first and prunes
                // the other.
                if da < db {
                    stack.push((b, db));
                    stack.push((a, da));
                } else {
                    stack.push((a, da));
                    stack.push((b, db));
                }
            }
        }
        best.distance = best_sq.sqrt();
        best
    }
}

impl Bvh {
    /// Whether any triangle passes `hit`, visiting only the boxes (lo, hi)
    /// that `enters` accepts, in no particular order: an any-hit query such
    /// as a shadow ray's, stopping at the first hit.
    pub fn any(
        &self,
        enters: impl Fn(Vec3, Vec3) -> bool,
        hit: impl Fn(&[Vec3; 3]) -> bool,
    ) -> bool {
        if self.corners.is_empty() {
            return false;
        }
        // Each split halves its triangles, so the tree is about log2(n / 4)
        // deep and the stack never holds more than one entry a level plus
        // one: 64 is far beyond any mesh the loader accepts.
        let mut stack = [0u32; 64];
        let mut top = 1;
        while top > 0 {
            top -= 1;
            let node = &self.nodes[stack[top] as usize];
            if !enters(node.lo, node.hi) {
                continue;
            }
            if node.count > 0 {
                let leaf = node.first as usize..(node.first + node.count) as usize;
                if self.order[leaf]
                    .iter()
                    .any(|&t| hit(&self.corners[t as usize]))
                {
                    return true;
                }
            } else {
                stack[top] = node.first;
                stack[top + 1] = node.first + 1;
                top += 2;
            }
        }
        false
    }
}

fn box_distance_sq(p: Vec3, n: &Node) -> f32 {
    (n.lo - p).max(p - n.hi).max(Vec3::ZERO).length_squared()
}

/// Ericson's closest point on triangle abc to p, by Voronoi regions
/// (section 5.1.5).
pub fn closest_on_triangle(p: Vec3, t: &[Vec3; 3]) -> Vec3 {
    let [a, b, c] = *t;
    let ab = b - a;
    let ac = c - a;
    let ap = p - a;
    let d1 = ab.dot(ap);
    let d2 = ac.dot(ap);
    if d1 <= 0.0 && d2 <= 0.0 {
        return a;
    }
    let bp = p - b;
    let d3 = ab.dot(bp);
    let d4 = ac.dot(bp);
    if d3 >= 0.0 && d4 <= d3 {
        return b;
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        return a + ab * (d1 / (d1 - d3));
    }
    let cp = p - c;
    let d5 = ab.dot(cp);
    let d6 = ac.dot(cp);
    if d6 >= 0.0 && d5 <= d6 {
        return c;
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        return a + ac * (d2 / (d2 - d6));
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 {
        return b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)));
    }
    let denom = 1.0 / (va + vb + vc);
    a + ab * (vb * denom) + ac * (vc * denom)
}

#[cfg(test)]
mod tests {
    use super::*;
    use quad_rand::RandGenerator;

    fn random_point(rng: &RandGenerator, half: f32) -> Vec3 {
        Vec3::new(
            rng.gen_range(-half, half),
            rng.gen_range(-half, half),
            rng.gen_range(-half, half),
        )
    }

    #[test]
    fn agrees_with_brute_force() {
        let rng = RandGenerator::new();
        rng.srand(7);
        // A triangle soup: small triangles scattered through a 200 mm box,
        // enough for a tree several levels deep.
        let mut positions = Vec::new();
        for _ in 0..600 {
            let centre = random_point(&rng, 100.0);
            for _ in 0..3 {
                positions.push(centre + random_point(&rng, 8.0));
            }
        }
        let indices: Vec<u32> = (0..positions.len() as u32).collect();
        let bvh = Bvh::new(&positions, &indices);
        for _ in 0..300 {
            let p = random_point(&rng, 130.0);
            let brute = indices
                .chunks_exact(3)
                .map(|t| {
                    let tri = [0, 1, 2].map(|k| positions[t[k] as usize]);
                    closest_on_triangle(p, &tri).distance(p)
                })
                .fold(f32::INFINITY, f32::min);
            let hit = bvh.closest(p);
            assert!((hit.distance - brute).abs() < 1e-4, "{hit:?} vs {brute}");
            assert!((hit.point.distance(p) - hit.distance).abs() < 1e-4);
        }
    }

    #[test]
    fn the_closest_point_of_a_triangle_lies_in_each_region() {
        let t = [Vec3::ZERO, Vec3::X * 10.0, Vec3::Y * 10.0];
        // Above the face: straight down.
        let q = closest_on_triangle(Vec3::new(2.0, 3.0, 5.0), &t);
        assert!(q.distance(Vec3::new(2.0, 3.0, 0.0)) < 1e-6);
        // Beyond a corner and beyond an edge.
        assert_eq!(closest_on_triangle(Vec3::new(-3.0, -4.0, 1.0), &t), t[0]);
        let q = closest_on_triangle(Vec3::new(10.0, 10.0, 0.0), &t);
        assert!(q.distance(Vec3::new(5.0, 5.0, 0.0)) < 1e-5);
    }

    #[test]
    fn an_empty_mesh_has_nothing_near() {
        let bvh = Bvh::new(&[], &[]);
        assert!(bvh.closest(Vec3::ONE).distance.is_infinite());
    }
}
