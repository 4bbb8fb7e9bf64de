//! The brute-force reference's ray-cast shadows (docs/DIFFUSION.md,
//! "Visibility"): a ray from each surface sample toward the point light,
//! cast against the head's own triangles on the CPU, through the mesh's
//! bounding-volume hierarchy (src/assets/mesh/closest.rs, the face fit's
//! too). The real-time looks shadow from the light's depth map instead
//! (shaders/skin_physical.frag light_visibility; mirrored in depth_map.rs);
//! rays also score the depth map's resolution, filter and bias. No GL
//! here.

use glam::Vec3;

use crate::assets::mesh::closest::Bvh;
use crate::assets::mesh::Mesh;

/// A ray ignores surfaces nearer its start than this, mm: the smooth
/// normal can face the light where the polygons around the sample do not,
/// and the real-time shadow test has the same constant bias
/// (skin_physical.glsl SHADOW_BIAS_MM).
pub const RAY_START_MM: f32 = 1.0;

/// Parallel rays: Möller and Trumbore's determinant below this (relative to
/// the edges' lengths) is a miss.
const PARALLEL_EPS: f32 = 1e-12;

/// The head's triangles, ready for shadow rays.
pub struct Occluders {
    bvh: Bvh,
}

impl Occluders {
    pub fn new(mesh: &Mesh) -> Occluders {
        Occluders {
            bvh: Bvh::new(&mesh.positions, &mesh.indices),
        }
    }

    /// Whether any triangle crosses the segment from `from` to `to`,
    /// leaving out its first [`RAY_START_MM`].
    pub fn blocked(&self, from: Vec3, to: Vec3) -> bool {
        let d = to - from;
        let length = d.length();
        // NaN or no longer than the skipped start: nothing in between.
        if length.is_nan() || length <= RAY_START_MM {
            return false;
        }
        let dir = d / length;
        let inv = dir.recip();
        let (t_min, t_max) = (RAY_START_MM, length);
        self.bvh.any(
            |lo, hi| hits_box(from, inv, lo, hi, t_min, t_max),
            |t| ray_triangle(from, dir, t).is_some_and(|t| t > t_min && t < t_max),
        )
    }
}

/// The slab test (Kay and Kajiya 1986): the ray's span inside the box
/// overlaps [t_min, t_max]. A zero direction component gives an infinite
/// inverse, which the min/max order handles (NaN only for an origin on
/// the slab, which counts as inside).
fn hits_box(o: Vec3, inv: Vec3, min: Vec3, max: Vec3, t_min: f32, t_max: f32) -> bool {
    let a = (min - o) * inv;
    let b = (max - o) * inv;
    let near = a.min(b).max_element().max(t_min);
    let far = a.max(b).min_element().min(t_max);
    near <= far || near.is_nan() || far.is_nan()
}

/// Möller and Trumbore 1997, "Fast, Minimum Storage Ray/Triangle
/// Intersection": the distance along the unit `dir` to the triangle, if the
/// ray crosses it.
fn ray_triangle(o: Vec3, dir: Vec3, t: &[Vec3; 3]) -> Option<f32> {
    let e1 = t[1] - t[0];
    let e2 = t[2] - t[0];
    let p = dir.cross(e2);
    let det = e1.dot(p);
    if det.abs() <= PARALLEL_EPS * e1.length_squared().max(e2.length_squared()) {
        return None;
    }
    let inv = 1.0 / det;
    let s = o - t[0];
    let u = s.dot(p) * inv;
    if !(0.0..=1.0).contains(&u) {
        return None;
    }
    let q = s.cross(e1);
    let v = dir.dot(q) * inv;
    if v < 0.0 || u + v > 1.0 {
        return None;
    }
    Some(e2.dot(q) * inv)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A square of two triangles at z = `z`, `half` mm either side.
    fn square(z: f32, half: f32) -> ([Vec3; 4], [u32; 6]) {
        (
            [
                Vec3::new(-half, -half, z),
                Vec3::new(half, -half, z),
                Vec3::new(half, half, z),
                Vec3::new(-half, half, z),
            ],
            [0, 1, 2, 0, 2, 3],
        )
    }

    fn mesh_of(parts: &[([Vec3; 4], [u32; 6])]) -> Mesh {
        let mut m = Mesh::default();
        for (p, i) in parts {
            let base = m.positions.len() as u32;
            m.positions.extend_from_slice(p);
            m.indices.extend(i.iter().map(|i| i + base));
        }
        m
    }

    #[test]
    fn an_occluder_between_blocks_and_one_beside_or_behind_does_not() {
        let occ = Occluders::new(&mesh_of(&[square(10.0, 5.0)]));
        let light = Vec3::new(0.0, 0.0, 100.0);
        assert!(occ.blocked(Vec3::ZERO, light));
        assert!(!occ.blocked(Vec3::new(20.0, 0.0, 0.0), Vec3::new(20.0, 0.0, 100.0)));
        // The light below the occluder: nothing between.
        assert!(!occ.blocked(Vec3::ZERO, Vec3::new(0.0, 0.0, 5.0)));
        // A surface within RAY_START_MM of the start is the sample's own.
        assert!(!occ.blocked(Vec3::new(0.0, 0.0, 9.5), light));
    }

    #[test]
    fn the_tree_agrees_with_testing_every_triangle() {
        // Many small squares at random heights and places.
        quad_rand::srand(7);
        let parts: Vec<_> = (0..300)
            .map(|_| {
                let (mut p, i) = square(quad_rand::gen_range(-50.0, 50.0), 2.0);
                let shift = Vec3::new(
                    quad_rand::gen_range(-40.0, 40.0),
                    quad_rand::gen_range(-40.0, 40.0),
                    0.0,
                );
                for v in &mut p {
                    *v += shift;
                }
                (p, i)
            })
            .collect();
        let mesh = mesh_of(&parts);
        let occ = Occluders::new(&mesh);
        let triangles: Vec<[Vec3; 3]> = mesh
            .indices
            .chunks_exact(3)
            .map(|t| [t[0], t[1], t[2]].map(|i| mesh.positions[i as usize]))
            .collect();
        let mut blocked = 0;
        for _ in 0..2000 {
            let r = || quad_rand::gen_range(-60.0, 60.0);
            let (a, b) = (Vec3::new(r(), r(), r()), Vec3::new(r(), r(), r()));
            let slow = triangles.iter().any(|t| {
                let d = b - a;
                ray_triangle(a, d.normalize(), t)
                    .is_some_and(|t| t > RAY_START_MM && t < d.length())
            });
            assert_eq!(occ.blocked(a, b), slow, "{a} -> {b}");
            blocked += slow as u32;
        }
        // Both outcomes are exercised.
        assert!(blocked > 100 && blocked < 1900, "{blocked} of 2000 blocked");
    }

    #[test]
    fn degenerate_input_is_never_blocked_and_never_panics() {
        let empty = Occluders::new(&Mesh::default());
        assert!(!empty.blocked(Vec3::ZERO, Vec3::X * 100.0));
        let occ = Occluders::new(&mesh_of(&[square(10.0, 5.0)]));
        for to in [
            Vec3::ZERO,
            Vec3::splat(f32::NAN),
            Vec3::splat(f32::INFINITY),
        ] {
            let _ = occ.blocked(Vec3::ZERO, to);
        }
        assert!(!occ.blocked(Vec3::ZERO, Vec3::ZERO));
    }
}
