//! Turning the arrays a file gave into a [`Mesh`] the GPU can draw:
//! [`build_mesh`] validates and repairs them and fills in what is missing
//! (normals, tangents, UVs); src/assets/mesh/fit.rs then gives the head its
//! real size. Every repair is one note; nothing panics.

use std::collections::HashMap;

use glam::{Vec2, Vec3};

use crate::assets::mesh::tangents;
use crate::assets::mesh::{Mesh, DEGENERATE_SIN, MAX_TRIANGLES, MAX_VERTICES};

/// Validates and completes a mesh given as plain arrays (one index per
/// corner; `uvs` and `normals`, when given, pair one to one with positions).
///
/// Triangles with indices out of range, non-finite corners or no area are
/// dropped, then vertices nothing uses. Non-finite UVs become (0, 0); missing
/// or broken normals are generated smooth; missing UVs are projected. Vertices
/// shared by mirrored and unmirrored UV triangles are split, then tangents
/// generated. Returns the mesh and one note per repair; an error only when no
/// usable triangle is left or the input is over the size limits.
pub fn build_mesh(
    positions: &[Vec3],
    uvs: Option<&[Vec2]>,
    normals: Option<&[Vec3]>,
    indices: &[u32],
) -> Result<(Mesh, Vec<String>), String> {
    let mut notes = Vec::new();
    if positions.len() > MAX_VERTICES {
        return Err(format!(
            "{} vertices, over the limit of {MAX_VERTICES}",
            positions.len()
        ));
    }
    if indices.len() / 3 > MAX_TRIANGLES {
        return Err(format!(
            "{} triangles, over the limit of {MAX_TRIANGLES}",
            indices.len() / 3
        ));
    }
    for (name, len) in [
        ("UVs", uvs.map(<[_]>::len)),
        ("normals", normals.map(<[_]>::len)),
    ] {
        if let Some(len) = len.filter(|&len| len != positions.len()) {
            return Err(format!(
                "{len} {name} for {} positions: they must pair one to one",
                positions.len()
            ));
        }
    }
    if !indices.len().is_multiple_of(3) {
        notes.push(format!(
            "{} trailing indices do not make a triangle; ignored",
            indices.len() % 3
        ));
    }

    let (kept, dropped) = usable_triangles(positions, indices);
    dropped.describe(&mut notes);
    if kept.is_empty() {
        let mut problem = String::from("no usable triangles");
        if dropped.total() > 0 {
            problem += &format!(
                " (all {} were dropped: {})",
                dropped.total(),
                notes.join("; ")
            );
        }
        return Err(problem);
    }

    // Keep only referenced vertices, so every stored value is finite.
    let mut new_of_old = vec![u32::MAX; positions.len()];
    let mut old_of_new = Vec::new();
    let mut mesh = Mesh {
        indices: kept,
        ..Mesh::default()
    };
    for index in &mut mesh.indices {
        let old = *index as usize;
        if new_of_old[old] == u32::MAX {
            new_of_old[old] = old_of_new.len() as u32;
            old_of_new.push(old);
        }
        *index = new_of_old[old];
    }
    mesh.positions = old_of_new.iter().map(|&o| positions[o]).collect();
    let unused = positions.len() - old_of_new.len();
    if unused > 0 {
        notes.push(format!(
            "{unused} vertices used by no kept triangle were removed"
        ));
    }

    mesh.normals = repaired_normals(&mesh, normals, &old_of_new, &mut notes);
    match uvs {
        Some(uvs) => {
            let mut broken = 0;
            mesh.uvs = old_of_new
                .iter()
                .map(|&o| {
                    let uv = uvs[o];
                    if uv.is_finite() {
                        uv
                    } else {
                        broken += 1;
                        Vec2::ZERO
                    }
                })
                .collect();
            if broken > 0 {
                notes.push(format!("{broken} missing or non-finite UVs set to (0, 0)"));
            }
        }
        None => {
            let seam = project_cylindrical_uvs(&mut mesh);
            notes.push(format!(
                "no UVs: projected cylindrically around Y, seam at the back (-Z), \
                 {seam} vertices split along it; the skin shader's textures need real UVs"
            ));
        }
    }

    let split = tangents::split_mixed_handedness(&mut mesh);
    if split > 0 {
        notes.push(format!(
            "{split} vertices on UV mirror lines split so each side gets its own tangent frame"
        ));
    }
    let flat_uv = tangents::zero_uv_area_triangles(&mesh.positions, &mesh.uvs, &mesh.indices);
    if flat_uv > 0 {
        notes.push(format!(
            "{flat_uv} triangles with zero UV area add nothing to the tangents"
        ));
    }
    mesh.tangents =
        tangents::generate_tangents(&mesh.positions, &mesh.normals, &mesh.uvs, &mesh.indices);
    Ok((mesh, notes))
}

/// Why triangles were dropped, counted per reason.
#[derive(Default)]
struct Dropped {
    out_of_range: usize,
    non_finite: usize,
    degenerate: usize,
}

impl Dropped {
    fn total(&self) -> usize {
        self.out_of_range + self.non_finite + self.degenerate
    }

    fn describe(&self, notes: &mut Vec<String>) {
        if self.out_of_range > 0 {
            notes.push(format!(
                "{} triangles with vertex indices out of range dropped",
                self.out_of_range
            ));
        }
        if self.non_finite > 0 {
            notes.push(format!(
                "{} triangles with NaN, infinite or overflowing coordinates dropped",
                self.non_finite
            ));
        }
        if self.degenerate > 0 {
            notes.push(format!(
                "{} degenerate (zero-area) triangles dropped",
                self.degenerate
            ));
        }
    }
}

fn usable_triangles(positions: &[Vec3], indices: &[u32]) -> (Vec<u32>, Dropped) {
    let mut kept = Vec::with_capacity(indices.len());
    let mut dropped = Dropped::default();
    for tri in indices.chunks_exact(3) {
        let Some(p) = tri
            .iter()
            .map(|&i| positions.get(i as usize).copied())
            .collect::<Option<Vec<_>>>()
        else {
            dropped.out_of_range += 1;
            continue;
        };
        let (e1, e2) = (p[1] - p[0], p[2] - p[0]);
        if !(e1.is_finite() && e2.is_finite()) {
            dropped.non_finite += 1;
            continue;
        }
        // Scaled so neither huge nor tiny file units over- or underflow.
        let largest = e1.abs().max(e2.abs()).max_element();
        let (a, b) = (e1 / largest, e2 / largest);
        let flat = largest == 0.0
            || a.cross(b).length() <= DEGENERATE_SIN * a.length() * b.length()
            || tri[0] == tri[1]
            || tri[1] == tri[2]
            || tri[0] == tri[2];
        if flat {
            dropped.degenerate += 1;
            continue;
        }
        kept.extend_from_slice(tri);
    }
    (kept, dropped)
}

/// The file's normals made unit, with zero or non-finite ones (and all of
/// them when the file has none) replaced by generated smooth normals.
fn repaired_normals(
    mesh: &Mesh,
    normals: Option<&[Vec3]>,
    old_of_new: &[usize],
    notes: &mut Vec<String>,
) -> Vec<Vec3> {
    let Some(normals) = normals else {
        notes.push(
            "no normals: generated smooth ones (area and angle weighted, shared across seams)"
                .to_owned(),
        );
        return tangents::generate_normals(&mesh.positions, &mesh.indices);
    };
    let given: Vec<Option<Vec3>> = old_of_new
        .iter()
        .map(|&o| tangents::unit(normals[o]))
        .collect();
    let broken = given.iter().filter(|n| n.is_none()).count();
    if broken == 0 {
        return given.into_iter().flatten().collect();
    }
    notes.push(format!(
        "{broken} missing, zero or non-finite normals replaced by generated smooth ones"
    ));
    let generated = tangents::generate_normals(&mesh.positions, &mesh.indices);
    given
        .into_iter()
        .zip(generated)
        .map(|(n, g)| n.unwrap_or(g))
        .collect()
}

/// Fills `mesh.uvs` with u = angle around the Y axis through the bounding box
/// centre (0.5 at the front, +Z; the seam at the back, -Z) and v = height
/// (0 at the bottom). Triangles across the seam get copies of their low-u
/// corners with u + 1, so no triangle spans the whole texture (samplers must
/// wrap with REPEAT there). Returns how many vertices were copied.
fn project_cylindrical_uvs(mesh: &mut Mesh) -> usize {
    let (min, max) = mesh.positions.iter().fold(
        (Vec3::splat(f32::MAX), Vec3::splat(f32::MIN)),
        |(lo, hi), &p| (lo.min(p), hi.max(p)),
    );
    let centre = min * 0.5 + max * 0.5;
    let height = max.y * 0.5 - min.y * 0.5;
    mesh.uvs = mesh
        .positions
        .iter()
        .map(|p| {
            let around = (p.x - centre.x).atan2(p.z - centre.z);
            let up = if height > 0.0 {
                ((p.y * 0.5 - min.y * 0.5) / height).clamp(0.0, 1.0)
            } else {
                0.5
            };
            Vec2::new(0.5 + around / std::f32::consts::TAU, up)
        })
        .collect();

    let mut copy_of: HashMap<u32, u32> = HashMap::new();
    for corner in (0..mesh.indices.len()).step_by(3) {
        let tri = [corner, corner + 1, corner + 2];
        let u = tri.map(|c| mesh.uvs[mesh.indices[c] as usize].x);
        let spread =
            u.iter().copied().fold(f32::MIN, f32::max) - u.iter().copied().fold(f32::MAX, f32::min);
        if spread <= 0.5 {
            continue;
        }
        for c in tri {
            let v = mesh.indices[c];
            if mesh.uvs[v as usize].x >= 0.5 {
                continue;
            }
            let copy = *copy_of.entry(v).or_insert_with(|| {
                let v = v as usize;
                mesh.positions.push(mesh.positions[v]);
                mesh.normals.push(mesh.normals[v]);
                mesh.uvs.push(mesh.uvs[v] + Vec2::X);
                (mesh.positions.len() - 1) as u32
            });
            mesh.indices[c] = copy;
        }
    }
    copy_of.len()
}
