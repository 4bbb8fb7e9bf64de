//! `--write-head DIR`: the built-in head as files any tool opens: an OBJ
//! (positions in mm, UVs, normals, triangles), its MTL (colour and normal
//! map) and the PNGs the sample itself uses, byte for byte, so that Blender
//! shows it and any mesh tool can measure it, and `--head` loads it back
//! (docs/HEAD.md, "Export").
//!
//! Never overwrites: the folder must be new or empty, and each file is
//! created only if it does not exist.

use std::collections::HashMap;
use std::fmt::Write as _;
use std::io::Write as _;
use std::path::{Path, PathBuf};

use crate::assets::default_head;
use crate::assets::mesh::Mesh;

/// The mesh file; its MTL and maps sit beside it.
pub const OBJ_FILE: &str = "head.obj";
pub const MTL_FILE: &str = "head.mtl";
/// The maps, named by what they hold.
pub const ALBEDO_FILE: &str = "head_albedo.png";
pub const NORMAL_FILE: &str = "head_normal.png";
pub const THICKNESS_FILE: &str = "head_thickness.png";
pub const EPIDERMAL_FILE: &str = "head_epidermal.png";
pub const SUBDERMAL_FILE: &str = "head_subdermal.png";
/// The material's name in the OBJ and the MTL.
const MATERIAL: &str = "skin";

/// Fails, with one line naming `dir`, if it exists and holds anything or is
/// not a folder: checked before the head is loaded, so a mistake costs
/// nothing.
pub fn check_target(dir: &Path) -> Result<(), String> {
    match std::fs::read_dir(dir) {
        Ok(mut entries) => {
            if entries.next().is_some() {
                return Err(format!(
                    "{}: not empty (--write-head writes into a new or empty folder, \
                     and never overwrites a file)",
                    dir.display()
                ));
            }
            Ok(())
        }
        Err(_) if dir.exists() => Err(format!("{}: not a folder", dir.display())),
        Err(_) => Ok(()),
    }
}

/// Writes the built-in head into `dir` (created if missing), its mesh being
/// `mesh` as the sample built it. Returns the files written.
pub fn write_head(dir: &Path, mesh: &Mesh) -> Result<Vec<PathBuf>, String> {
    check_target(dir)?;
    std::fs::create_dir_all(dir)
        .map_err(|e| format!("{}: cannot create the folder ({e})", dir.display()))?;
    let files: [(&str, Vec<u8>); 7] = [
        (OBJ_FILE, obj_text(mesh).into_bytes()),
        (MTL_FILE, mtl_text().into_bytes()),
        (ALBEDO_FILE, default_head::albedo_png().to_vec()),
        (NORMAL_FILE, default_head::normal_png().to_vec()),
        (THICKNESS_FILE, default_head::thickness_png().to_vec()),
        (EPIDERMAL_FILE, default_head::epidermal_png().to_vec()),
        (SUBDERMAL_FILE, default_head::subdermal_png().to_vec()),
    ];
    let mut written = Vec::new();
    for (name, bytes) in files {
        let path = dir.join(name);
        std::fs::OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(&path)
            .and_then(|mut f| f.write_all(&bytes))
            .map_err(|e| format!("{}: {e}", path.display()))?;
        written.push(path);
    }
    Ok(written)
}

/// The command that shows the export as the built-in head is shown.
pub fn load_command(dir: &str) -> String {
    format!(
        "skin-sample --head {dir}/{OBJ_FILE} --real-size --thickness {dir}/{THICKNESS_FILE} \
         --epidermal {dir}/{EPIDERMAL_FILE} --subdermal {dir}/{SUBDERMAL_FILE}"
    )
}

/// Index (1-based, as OBJ counts) of each distinct value, by its bits, in
/// first-use order: seam copies of a vertex share one `v` line, so the OBJ
/// is welded where the sample's mesh is split for its UVs.
struct Pool {
    index: HashMap<Vec<u32>, usize>,
    lines: String,
}

impl Pool {
    fn new() -> Pool {
        Pool {
            index: HashMap::new(),
            lines: String::new(),
        }
    }

    fn add(&mut self, keyword: &str, values: &[f32]) -> usize {
        let key: Vec<u32> = values.iter().map(|x| x.to_bits()).collect();
        let next = self.index.len() + 1;
        *self.index.entry(key).or_insert_with(|| {
            // `{}` writes the shortest decimal that reads back as the same
            // f32, so the file holds the mesh exactly.
            self.lines += keyword;
            for x in values {
                let _ = write!(self.lines, " {x}");
            }
            self.lines.push('\n');
            next
        })
    }
}

/// The OBJ text: `v` (mm), `vt` (v = 0 at the bottom of the image, as OBJ
/// has it), `vn`, then one `f v/vt/vn` line a triangle, counter-clockwise
/// seen from outside.
pub fn obj_text(mesh: &Mesh) -> String {
    let (mut v, mut vt, mut vn) = (Pool::new(), Pool::new(), Pool::new());
    let corners: Vec<[usize; 3]> = (0..mesh.positions.len())
        .map(|i| {
            [
                v.add("v", &mesh.positions[i].to_array()),
                vt.add("vt", &mesh.uvs[i].to_array()),
                vn.add("vn", &mesh.normals[i].to_array()),
            ]
        })
        .collect();
    let mut text = format!(
        "# The skin sample's built-in head (src/assets/head): millimetres, +Y up,\n\
         # the face toward +Z. Shown as the sample shows its own head with\n\
         # {}\n\
         mtllib {MTL_FILE}\no head\nusemtl {MATERIAL}\n",
        load_command(".")
    );
    text.reserve(v.lines.len() + vt.lines.len() + vn.lines.len() + mesh.indices.len() * 12);
    text += &v.lines;
    text += &vt.lines;
    text += &vn.lines;
    for t in mesh.indices.chunks_exact(3) {
        text.push('f');
        for &i in t {
            let [p, u, n] = corners[i as usize];
            let _ = write!(text, " {p}/{u}/{n}");
        }
        text.push('\n');
    }
    text
}

/// The MTL: the colour map, and the normal map under both keys that
/// readers use (`norm` for this sample, `map_Bump` for Blender).
fn mtl_text() -> String {
    format!(
        "# Colour: sRGB. Normal map: tangent space, OpenGL convention (+Y up).\n\
         newmtl {MATERIAL}\n\
         Kd 1 1 1\n\
         Ks 0.028 0.028 0.028\n\
         illum 2\n\
         map_Kd {ALBEDO_FILE}\n\
         norm {NORMAL_FILE}\n\
         map_Bump {NORMAL_FILE}\n"
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::{Vec2, Vec3};

    /// Two triangles sharing an edge, the second vertex split by a UV seam.
    fn quad() -> Mesh {
        Mesh {
            positions: vec![
                Vec3::ZERO,
                Vec3::X,
                Vec3::Y,
                Vec3::X,
                Vec3::new(1.0, 1.0, 0.0),
            ],
            normals: vec![Vec3::Z; 5],
            uvs: vec![
                Vec2::ZERO,
                Vec2::new(0.5, 0.0),
                Vec2::new(0.0, 1.0),
                Vec2::new(0.6, 0.0),
                Vec2::new(1.0, 1.0),
            ],
            tangents: Vec::new(),
            indices: vec![0, 1, 2, 3, 4, 2],
        }
    }

    #[test]
    fn seam_copies_share_a_position_and_values_read_back_exactly() {
        let text = obj_text(&quad());
        let count = |k: &str| text.lines().filter(|l| l.starts_with(k)).count();
        assert_eq!((count("v "), count("vt "), count("vn ")), (4, 5, 1));
        assert!(
            text.contains("f 1/1/1 2/2/1 3/3/1\nf 2/4/1 4/5/1 3/3/1\n"),
            "{text}"
        );
        let third = 1.0f32 / 3.0;
        let mut p = Pool::new();
        p.add("v", &[third, -0.0, 1e-7]);
        let back: Vec<f32> = p.lines[2..]
            .split_whitespace()
            .map(|w| w.parse().unwrap())
            .collect();
        assert_eq!(
            back.iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
            [third, -0.0, 1e-7].map(f32::to_bits)
        );
    }
}
