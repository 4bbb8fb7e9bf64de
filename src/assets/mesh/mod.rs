//! Triangle meshes: the head as the GPU draws it ([`Mesh`]), and what is
//! derived from one: [`build::build_mesh`] validates and repairs the arrays a
//! file gave and fills in what it left out (normals, tangents, UVs), then
//! [`fit::fit`] puts the head at the origin at its real size in millimetres;
//! tangents.rs and curvature.rs hold the generators, and closest.rs finds
//! the point of a mesh nearest a query (the face fit).
//!
//! Nothing here panics on bad input: it either repairs and says so in a note,
//! or returns an error naming the problem.

pub mod build;
pub mod closest;
pub mod curvature;
pub mod fit;
pub mod tangents;

use glam::{Vec2, Vec3, Vec4};

/// Most triangles a mesh may have. Ten times a film-quality head scan; past
/// this the input is more likely broken than detailed, and the working set
/// (about 200 bytes a triangle while loading) would pass a gigabyte.
pub const MAX_TRIANGLES: usize = 4_000_000;

/// Most vertices, and most `v`, `vt` or `vn` lines: every triangle corner its
/// own vertex.
pub const MAX_VERTICES: usize = 3 * MAX_TRIANGLES;

/// A triangle whose edges at its first corner span less than this sine of an
/// angle is a line or a point: no area, no normal, dropped. Relative to the
/// edge lengths, so it means the same in metres and in millimetres; 1e-7 is
/// about the rounding error of f32, so only numerically flat ones go.
pub const DEGENERATE_SIN: f32 = 1e-7;

/// An indexed triangle mesh with one index per corner (position, normal, uv
/// and tangent share it). Every value is finite.
#[derive(Clone, Debug, Default)]
pub struct Mesh {
    pub positions: Vec<Vec3>,
    pub normals: Vec<Vec3>,
    /// OBJ convention: v = 0 at the bottom of the image.
    pub uvs: Vec<Vec2>,
    /// xyz: unit tangent along +u; w: handedness (+1 or -1), so that
    /// bitangent = w * cross(normal, tangent) points along +v.
    pub tangents: Vec<Vec4>,
    pub indices: Vec<u32>,
}

impl Mesh {
    pub fn triangle_count(&self) -> usize {
        self.indices.len() / 3
    }

    /// Turns the texture coordinates upside down (v' = 1 - v). The tangent,
    /// along +u, stays; the bitangent, along +v, turns round, so the
    /// handedness changes sign: the same frames generate_tangents would give.
    pub fn flip_v(&mut self) {
        for uv in &mut self.uvs {
            uv.y = 1.0 - uv.y;
        }
        for t in &mut self.tangents {
            t.w = -t.w;
        }
    }
}
