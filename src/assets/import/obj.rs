//! Reading OBJ and MTL files, in three steps, each tolerant of what real
//! exporters write:
//! 1. [`load_obj`] reads the file and rewrites it as plain OBJ that tobj
//!    cannot choke on (see [`clean_obj`] for every repair), then lets tobj
//!    triangulate and give one index per corner.
//! 2. [`crate::assets::mesh::build::build_mesh`] validates and repairs the arrays.
//! 3. the caller normalises the size ([`crate::assets::mesh::build::normalize`]).
//!
//! Nothing here panics on bad input: it either repairs and says so in a note,
//! or returns a [`LoadError`] naming the file and the problem.

use std::cell::RefCell;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use glam::{Vec2, Vec3};

use crate::assets::import::files::{self, Disk, Files};
use crate::assets::import::{LoadError, MAX_MTL_BYTES, MAX_OBJ_BYTES};
use crate::assets::mesh::build::build_mesh;
use crate::assets::mesh::{Mesh, MAX_TRIANGLES, MAX_VERTICES};

/// A head read from an OBJ file, with the textures its MTL names.
#[derive(Clone, Debug)]
pub struct LoadedObj {
    pub mesh: Mesh,
    /// `map_Kd`, if the MTL names one and the file exists.
    pub albedo: Option<PathBuf>,
    /// `norm`, `map_Kn`, `map_Bump` or `bump`, if named and present. Files
    /// use the bump keys for both height and normal maps; check with
    /// `images::looks_like_normal_map` before trusting it.
    pub normal_map: Option<PathBuf>,
    /// One line per thing that was repaired, guessed or ignored.
    pub notes: Vec<String>,
}

/// Loads an OBJ file (and its MTL) from the disk: [`load_obj_from`].
pub fn load_obj(path: &Path) -> Result<LoadedObj, LoadError> {
    load_obj_from(&Disk, path)
}

/// Loads an OBJ file (and its MTL) from `files` into one merged, repaired
/// mesh with normals and tangents. Texture paths are resolved (they name
/// files in `files`) but not decoded.
pub fn load_obj_from(files: &dyn Files, path: &Path) -> Result<LoadedObj, LoadError> {
    let error = |problem: String| LoadError::new(path, problem);
    let bytes = read_obj_bytes(files, path)?;
    let obj_dir = path.parent().unwrap_or(Path::new(""));
    let mut cleaned = clean_obj(&bytes).map_err(error)?;
    let mut notes = std::mem::take(&mut cleaned.notes);
    if cleaned.mtllibs.is_empty() {
        if let Some(sibling) = sibling_mtl(files, path) {
            notes.push(format!(
                "no mtllib line; using {} from the same folder",
                sibling.display()
            ));
            cleaned.mtllibs.push(sibling.to_string_lossy().into_owned());
        }
    }

    let mtl_notes = RefCell::new(Vec::new());
    let material_loader = |mtl: &Path| {
        let mut mtl_notes = mtl_notes.borrow_mut();
        match clean_mtl(files, obj_dir, mtl, &mut mtl_notes) {
            Ok(text) => tobj::load_mtl_buf(&mut text.as_bytes()),
            Err(note) => {
                mtl_notes.push(note);
                Err(tobj::LoadError::OpenFileFailed)
            }
        }
    };
    // One index per corner, n-gons as triangle fans, points and lines dropped;
    // spelled by tobj so it stays complete whatever tobj features are on.
    let options = tobj::GPU_LOAD_OPTIONS;
    let text = cleaned.text();
    let (models, materials) =
        tobj::load_obj_buf(&mut text.as_bytes(), &options, material_loader)
            .map_err(|e| error(format!("tobj could not read the cleaned file: {e}")))?;
    drop(text);
    notes.append(&mut mtl_notes.into_inner());
    let materials = materials.unwrap_or_else(|e| {
        notes.push(format!("material library unusable: {e}"));
        Vec::new()
    });

    let (albedo, normal_map) = pick_textures(&models, &materials, &mut notes);
    let merged = merge_models(&models);
    drop(models);
    let (mesh, mut build_notes) = build_mesh(
        &merged.positions,
        merged.uvs.as_deref(),
        merged.normals.as_deref(),
        &merged.indices,
    )
    .map_err(error)?;
    notes.append(&mut build_notes);
    Ok(LoadedObj {
        mesh,
        albedo,
        normal_map,
        notes,
    })
}

/// An OBJ file's positions in file order, and its faces as triangle fans
/// over them: no UVs, normals or materials.
#[derive(Clone, Debug, Default)]
pub struct Geometry {
    pub positions: Vec<Vec3>,
    /// Three a triangle, into `positions`.
    pub indices: Vec<u32>,
}

/// Reads only the geometry of an OBJ file, keeping each `v` line's number:
/// for files whose vertex numbers mean something, such as the MediaPipe
/// canonical face's landmarks, which [`load_obj`] renumbers (tobj gives
/// vertices in the order faces first use them). The same repairs as
/// [`clean_obj`]; a `v` line it could not read stays in place as NaN and
/// its triangles are dropped.
pub fn load_geometry(path: &Path) -> Result<Geometry, LoadError> {
    let error = |problem: String| LoadError::new(path, problem);
    let bytes = read_obj_bytes(&Disk, path)?;
    let cleaned = clean_obj(&bytes).map_err(error)?;
    // The cleaned lines are plain: `v x y z` with readable numbers or NaN,
    // `f` corners with absolute, checked 1-based indices, position first.
    let positions: Vec<Vec3> = cleaned
        .vertex_lines
        .lines()
        .filter_map(|line| line.strip_prefix("v "))
        .map(|xyz| {
            let c: Vec<f32> = xyz
                .split_whitespace()
                .map(|w| w.parse().unwrap_or(f32::NAN))
                .collect();
            match c.as_slice() {
                [x, y, z] => Vec3::new(*x, *y, *z),
                _ => Vec3::NAN,
            }
        })
        .collect();
    let mut indices = Vec::new();
    for line in cleaned.face_lines.lines() {
        let Some(corners) = line.strip_prefix("f ") else {
            continue;
        };
        let corners: Vec<u32> = corners
            .split_whitespace()
            .filter_map(|c| c.split('/').next()?.parse::<u32>().ok())
            .map(|i| i - 1)
            .collect();
        for k in 1..corners.len().saturating_sub(1) {
            let t = [corners[0], corners[k], corners[k + 1]];
            if t.iter().all(|&i| positions[i as usize].is_finite()) {
                indices.extend(t);
            }
        }
    }
    if indices.is_empty() {
        return Err(error("no triangle with readable corners".to_owned()));
    }
    Ok(Geometry { positions, indices })
}

/// What tobj's models add up to, as plain arrays for [`build_mesh`].
struct Merged {
    positions: Vec<Vec3>,
    uvs: Option<Vec<Vec2>>,
    normals: Option<Vec<Vec3>>,
    indices: Vec<u32>,
}

/// All models (groups, material runs) in one index space. The cleaned file
/// gives every corner a vt (and vn) or none does, so the arrays pair up; a
/// model that still lacks them gets NaN, which build_mesh repairs.
fn merge_models(models: &[tobj::Model]) -> Merged {
    let any_uv = models.iter().any(|m| !m.mesh.texcoords.is_empty());
    let any_normal = models.iter().any(|m| !m.mesh.normals.is_empty());
    let mut merged = Merged {
        positions: Vec::new(),
        uvs: any_uv.then(Vec::new),
        normals: any_normal.then(Vec::new),
        indices: Vec::new(),
    };
    for model in models {
        let m = &model.mesh;
        let base = merged.positions.len() as u32;
        let count = m.positions.len() / 3;
        merged.positions.extend(
            m.positions
                .chunks_exact(3)
                .map(|p| Vec3::new(p[0], p[1], p[2])),
        );
        if let Some(uvs) = &mut merged.uvs {
            if m.texcoords.len() == count * 2 {
                uvs.extend(m.texcoords.chunks_exact(2).map(|t| Vec2::new(t[0], t[1])));
            } else {
                uvs.extend(std::iter::repeat_n(Vec2::NAN, count));
            }
        }
        if let Some(normals) = &mut merged.normals {
            if m.normals.len() == count * 3 {
                normals.extend(
                    m.normals
                        .chunks_exact(3)
                        .map(|n| Vec3::new(n[0], n[1], n[2])),
                );
            } else {
                normals.extend(std::iter::repeat_n(Vec3::NAN, count));
            }
        }
        merged
            .indices
            .extend(m.indices.iter().map(|&i| base.saturating_add(i)));
    }
    merged
}

/// The albedo and normal map of the material that covers the most triangles
/// and names a texture; with no `usemtl` at all, the first material that
/// names one. (The clean MTL holds absolute, checked paths.)
fn pick_textures(
    models: &[tobj::Model],
    materials: &[tobj::Material],
    notes: &mut Vec<String>,
) -> (Option<PathBuf>, Option<PathBuf>) {
    let mut triangles = vec![0usize; materials.len()];
    for model in models {
        if let Some(t) = model.mesh.material_id.and_then(|id| triangles.get_mut(id)) {
            *t += model.mesh.indices.len() / 3;
        }
    }
    let textured = |m: &tobj::Material| m.diffuse_texture.is_some() || m.normal_texture.is_some();
    let used = triangles.iter().filter(|&&t| t > 0).count();
    let chosen = if used > 0 {
        (0..materials.len())
            .filter(|&i| triangles[i] > 0 && textured(&materials[i]))
            .max_by_key(|&i| triangles[i])
    } else {
        materials.iter().position(textured)
    };
    if used > 1 {
        if let Some(i) = chosen {
            notes.push(format!(
                "{used} materials in use; the whole mesh takes the textures of '{}'",
                materials[i].name
            ));
        }
    }
    let Some(material) = chosen.map(|i| &materials[i]) else {
        return (None, None);
    };
    (
        material.diffuse_texture.as_ref().map(PathBuf::from),
        material.normal_texture.as_ref().map(PathBuf::from),
    )
}

/// Reads a whole text file ([`files::read_limited`]), refusing one that
/// holds nothing but whitespace and NULs. A UTF-8 byte order mark at the
/// start, as Windows tools write, is dropped: it would otherwise stick to the
/// first keyword and lose that line.
fn read_text(files: &dyn Files, path: &Path, limit: u64, kind: &str) -> Result<Vec<u8>, LoadError> {
    let mut bytes = files::read_limited(files, path, limit, kind)?;
    if bytes.starts_with(UTF8_BOM) {
        bytes.drain(..UTF8_BOM.len());
    }
    if bytes.iter().all(|b| b.is_ascii_whitespace() || *b == 0) {
        return Err(LoadError::new(path, "empty file"));
    }
    Ok(bytes)
}

/// An OBJ file's bytes ([`read_text`], within [`MAX_OBJ_BYTES`]), refusing
/// the formats often mistaken for OBJ by name.
fn read_obj_bytes(files: &dyn Files, path: &Path) -> Result<Vec<u8>, LoadError> {
    let bytes = read_text(files, path, MAX_OBJ_BYTES, "OBJ")?;
    if let Some(kind) = sniff_binary_format(&bytes) {
        let hint = if kind.contains("glTF") {
            ": name it .glb to load it as one"
        } else {
            ""
        };
        return Err(LoadError::new(
            path,
            format!("this is {kind}, not an OBJ file{hint}"),
        ));
    }
    Ok(bytes)
}

/// The UTF-8 encoding of U+FEFF, which some editors put first in a file.
const UTF8_BOM: &[u8] = b"\xEF\xBB\xBF";

/// Names the format of files often mistaken for OBJ, from their first bytes.
fn sniff_binary_format(bytes: &[u8]) -> Option<&'static str> {
    const SIGNATURES: [(&[u8], &str); 6] = [
        (b"\x89PNG", "a PNG image"),
        (b"\xFF\xD8\xFF", "a JPEG image"),
        (b"glTF", "a binary glTF (GLB) model"),
        (b"PK\x03\x04", "a ZIP archive"),
        (b"\x1F\x8B", "a gzip archive"),
        (b"Kaydara FBX Binary", "a binary FBX model"),
    ];
    SIGNATURES
        .iter()
        .find(|(magic, _)| bytes.starts_with(magic))
        .map(|&(_, kind)| kind)
}

/// "No index" in a cleaned face corner.
const ABSENT: u32 = u32::MAX;

/// An OBJ file rewritten for tobj: every vertex line before every face, all
/// face indices absolute, checked and uniform, nothing tobj rejects.
pub struct CleanObj {
    /// `mtllib` arguments in file order.
    pub mtllibs: Vec<String>,
    vertex_lines: String,
    face_lines: String,
    pub notes: Vec<String>,
}

impl CleanObj {
    /// The text tobj reads.
    pub fn text(&self) -> String {
        let mut text = String::with_capacity(self.vertex_lines.len() + self.face_lines.len() + 256);
        for lib in &self.mtllibs {
            text += &format!("mtllib {lib}\n");
        }
        text += &self.vertex_lines;
        text += &self.face_lines;
        text
    }
}

/// Counts of one kind of repaired line, with the first one for the note.
#[derive(Default)]
struct Tally {
    count: usize,
    first: Option<(usize, String)>,
}

impl Tally {
    fn add(&mut self, line_number: usize, line: &str) {
        self.count += 1;
        if self.first.is_none() {
            // A shown line is cut short: it could be a megabyte of binary.
            let shown: String = line.chars().take(40).collect();
            self.first = Some((line_number, shown));
        }
    }

    fn note(&self, notes: &mut Vec<String>, what: &str) {
        if let Some((line, text)) = &self.first {
            notes.push(format!(
                "{} {what} (first at line {line}: \"{}\")",
                self.count,
                text.escape_debug()
            ));
        }
    }
}

/// One face from the file: corners (v, vt, vn) 0-based or ABSENT; positive
/// file indices are checked against the totals once the whole file is read.
struct Face {
    line: usize,
    first_corner: usize,
    corner_count: usize,
}

/// Rewrites OBJ text so tobj reads it without error, noting each repair:
/// - a UTF-8 byte order mark at the start skipped silently (Windows tools
///   write one); NUL bytes and invalid UTF-8 removed; CRLF, CR-only and `\` line
///   continuations understood; runs of spaces and trailing spaces are fine.
/// - `v` with unreadable numbers is kept as NaN so later indices stay right
///   (its triangles are dropped); a `w` divides; vertex colours are ignored.
/// - `vt` keeps u and v (a third component is dropped; a missing v is 0);
///   unreadable ones become NaN (set to (0, 0) later). `vn` likewise.
/// - `f` corners resolved to absolute indices (negative ones count back);
///   faces with unreadable or out-of-range indices, or under 3 corners,
///   dropped. If some corners have vt (vn) and others not, the others point
///   at a NaN placeholder, so every vertex has one.
/// - `g`, `o`, `s`, `l`, `p` and free-form geometry ignored: all groups are
///   merged into one mesh. Unknown lines ignored and counted.
///
/// Errors when no face is left or the file is over the size limits.
pub fn clean_obj(bytes: &[u8]) -> Result<CleanObj, String> {
    let bytes = bytes.strip_prefix(UTF8_BOM).unwrap_or(bytes);
    let mut notes = Vec::new();
    let nuls = bytes.iter().filter(|&&b| b == 0).count();
    if nuls > 0 {
        notes.push(format!("{nuls} NUL bytes ignored"));
    }
    let text = String::from_utf8_lossy(bytes);
    let invalid_utf8 = text
        .chars()
        .filter(|&c| c == char::REPLACEMENT_CHARACTER)
        .count();
    let has_lf = text.contains('\n');

    let mut vertex_lines = String::new();
    let mut mtllibs = Vec::new();
    let mut faces: Vec<Face> = Vec::new();
    let mut corners: Vec<[u32; 3]> = Vec::new();
    // (line of the usemtl, material name), in file order.
    let mut material_starts: Vec<(usize, String)> = Vec::new();
    let (mut v_count, mut vt_count, mut vn_count) = (0usize, 0usize, 0usize);
    let mut triangles = 0usize;
    let (mut bad_v, mut bad_vt, mut bad_vn, mut bad_face, mut short_face, mut unknown) = (
        Tally::default(),
        Tally::default(),
        Tally::default(),
        Tally::default(),
        Tally::default(),
        Tally::default(),
    );
    let mut groups = 0usize;
    let mut pending = String::new();

    // Old Mac files end lines with CR alone; everyone else has LF (CRLF's CR
    // goes with the trim).
    let raw_lines = text.split(if has_lf { '\n' } else { '\r' });
    for (number, raw) in raw_lines.enumerate() {
        let number = number + 1;
        let raw = raw.trim();
        if let Some(continued) = raw.strip_suffix('\\') {
            pending.push_str(continued);
            pending.push(' ');
            continue;
        }
        let joined;
        let line = if pending.is_empty() {
            raw
        } else {
            pending.push_str(raw);
            joined = std::mem::take(&mut pending);
            joined.as_str()
        };
        let line_without_nul: String;
        let line = if line.contains('\0') {
            line_without_nul = line.replace('\0', "");
            line_without_nul.trim()
        } else {
            line
        };
        let mut words = line.split_whitespace();
        let Some(keyword) = words.next() else {
            continue;
        };
        match keyword {
            "v" => {
                check_count(v_count, "v")?;
                v_count += 1;
                // Original tokens are passed on: tobj parses them the same way.
                let numbers: Vec<(&str, f32)> = words
                    .map_while(|w| w.parse().ok().map(|x| (w, x)))
                    .take(7)
                    .collect();
                match numbers.as_slice() {
                    [(_, x), (_, y), (_, z), (_, w)] if *w != 0.0 && *w != 1.0 => {
                        // A homogeneous w scales the point.
                        let _ = writeln!(vertex_lines, "v {} {} {}", x / w, y / w, z / w);
                    }
                    [(x, _), (y, _), (z, _), ..] => {
                        let _ = writeln!(vertex_lines, "v {x} {y} {z}");
                    }
                    _ => {
                        bad_v.add(number, line);
                        vertex_lines += "v NaN NaN NaN\n";
                    }
                }
            }
            "vt" => {
                check_count(vt_count, "vt")?;
                vt_count += 1;
                let numbers: Vec<&str> = words
                    .take(2)
                    .map_while(|w| w.parse::<f32>().is_ok().then_some(w))
                    .collect();
                match numbers.as_slice() {
                    [u, v] => {
                        let _ = writeln!(vertex_lines, "vt {u} {v}");
                    }
                    [u] => {
                        let _ = writeln!(vertex_lines, "vt {u} 0");
                    }
                    _ => {
                        bad_vt.add(number, line);
                        vertex_lines += "vt NaN NaN\n";
                    }
                }
            }
            "vn" => {
                check_count(vn_count, "vn")?;
                vn_count += 1;
                let numbers: Vec<&str> = words
                    .take(3)
                    .map_while(|w| w.parse::<f32>().is_ok().then_some(w))
                    .collect();
                match numbers.as_slice() {
                    [x, y, z] => {
                        let _ = writeln!(vertex_lines, "vn {x} {y} {z}");
                    }
                    _ => {
                        bad_vn.add(number, line);
                        vertex_lines += "vn NaN NaN NaN\n";
                    }
                }
            }
            "f" | "fo" => {
                let start = corners.len();
                let parsed = words.try_for_each(|word| {
                    let corner = parse_corner(word, [v_count, vt_count, vn_count])?;
                    corners.push(corner);
                    Some(())
                });
                let corner_count = corners.len() - start;
                if parsed.is_none() {
                    corners.truncate(start);
                    bad_face.add(number, line);
                } else if corner_count < 3 {
                    corners.truncate(start);
                    short_face.add(number, line);
                } else {
                    triangles += corner_count - 2;
                    if triangles > MAX_TRIANGLES {
                        return Err(format!(
                            "more than {MAX_TRIANGLES} triangles by line {number}: over the limit"
                        ));
                    }
                    faces.push(Face {
                        line: number,
                        first_corner: start,
                        corner_count,
                    });
                }
            }
            "usemtl" => {
                let name = line[keyword.len()..].trim();
                if !name.is_empty() {
                    material_starts.push((number, name.to_owned()));
                }
            }
            "mtllib" => {
                let name = line[keyword.len()..].trim();
                if !name.is_empty() {
                    mtllibs.push(name.to_owned());
                }
            }
            "g" | "o" => groups += 1,
            "s" | "l" | "p" | "mg" | "usemap" | "maplib" | "lod" | "shadow_obj" | "trace_obj"
            | "bevel" | "c_interp" | "d_interp" | "cstype" | "deg" | "bmat" | "step" | "curv"
            | "curv2" | "surf" | "parm" | "trim" | "hole" | "scrv" | "sp" | "end" | "con"
            | "vp" | "call" | "csh" => {}
            _ if keyword.starts_with('#') => {}
            _ => unknown.add(number, line),
        }
    }

    if faces.is_empty() {
        let mut problem =
            format!("no faces found ({v_count} v, {vt_count} vt, {vn_count} vn lines)");
        if invalid_utf8 > 0 || unknown.count > 0 {
            problem += &format!(
                "; {} lines not understood and {invalid_utf8} bytes not text: is this an OBJ file?",
                unknown.count
            );
        }
        return Err(problem);
    }

    // Drop faces whose forward (positive) indices pass the file's totals.
    let totals = [v_count, vt_count, vn_count];
    let mut out_of_range = Tally::default();
    let mut any = [false; 3];
    let mut all = [true; 3];
    faces.retain(|face| {
        let these = &corners[face.first_corner..face.first_corner + face.corner_count];
        let fits = these
            .iter()
            .all(|c| (0..3).all(|k| c[k] == ABSENT || (c[k] as usize) < totals[k]));
        if !fits {
            out_of_range.add(face.line, "f ...");
            return false;
        }
        for c in these {
            for k in 1..3 {
                any[k] |= c[k] != ABSENT;
                all[k] &= c[k] != ABSENT;
            }
        }
        true
    });
    if faces.is_empty() {
        return Err(format!(
            "no faces left: all {} refer to vertices past the {v_count} v, {vt_count} vt, \
             {vn_count} vn lines in the file",
            out_of_range.count
        ));
    }

    // A placeholder vt / vn at index 1 when only some corners have one; the
    // real ones move up by one.
    let placeholder = [false, any[1] && !all[1], any[2] && !all[2]];
    if placeholder[1] {
        vertex_lines.insert_str(0, "vt NaN NaN\n");
        notes.push(
            "some face corners have a vt and others not: those get none (set to (0, 0))".to_owned(),
        );
    }
    if placeholder[2] {
        vertex_lines.insert_str(0, "vn NaN NaN NaN\n");
        notes.push(
            "some face corners have a vn and others not: those get generated normals".to_owned(),
        );
    }
    let mut face_lines = String::with_capacity(faces.len() * 32);
    let mut materials = material_starts.into_iter().peekable();
    for face in &faces {
        while let Some((_, name)) = materials.next_if(|(start, _)| *start < face.line) {
            let _ = writeln!(face_lines, "usemtl {name}");
        }
        face_lines.push('f');
        for c in &corners[face.first_corner..face.first_corner + face.corner_count] {
            let _ = write!(face_lines, " {}", c[0] + 1);
            let shift = |k: usize| {
                if c[k] == ABSENT {
                    1
                } else {
                    c[k] as u64 + 1 + u64::from(placeholder[k])
                }
            };
            match (any[1], any[2]) {
                (true, true) => write!(face_lines, "/{}/{}", shift(1), shift(2)),
                (true, false) => write!(face_lines, "/{}", shift(1)),
                (false, true) => write!(face_lines, "//{}", shift(2)),
                (false, false) => Ok(()),
            }
            .ok();
        }
        face_lines.push('\n');
    }

    bad_v.note(
        &mut notes,
        "unreadable v lines kept as invalid (their triangles are dropped)",
    );
    bad_vt.note(&mut notes, "unreadable vt lines (set to (0, 0))");
    bad_vn.note(
        &mut notes,
        "unreadable vn lines (replaced by generated normals)",
    );
    bad_face.note(
        &mut notes,
        "faces with unreadable or out-of-range indices dropped",
    );
    short_face.note(&mut notes, "faces with fewer than 3 corners dropped");
    out_of_range.note(
        &mut notes,
        "faces indexing past the end of the file dropped",
    );
    unknown.note(&mut notes, "lines not understood, ignored");
    if invalid_utf8 > 0 {
        notes.push(format!("{invalid_utf8} invalid UTF-8 sequences ignored"));
    }
    if groups > 1 {
        notes.push(format!("{groups} g/o groups merged into one mesh"));
    }
    Ok(CleanObj {
        mtllibs,
        vertex_lines,
        face_lines,
        notes,
    })
}

fn check_count(count: usize, keyword: &str) -> Result<(), String> {
    if count >= MAX_VERTICES {
        Err(format!(
            "more than {MAX_VERTICES} {keyword} lines: over the limit"
        ))
    } else {
        Ok(())
    }
}

/// One face corner `v`, `v/vt`, `v//vn` or `v/vt/vn` as 0-based indices.
/// `defined` counts the v, vt, vn lines so far, for negative (relative)
/// indices. None when a part is not an integer, is 0, or counts back past
/// the start of the file.
fn parse_corner(word: &str, defined: [usize; 3]) -> Option<[u32; 3]> {
    let mut corner = [ABSENT; 3];
    let mut parts = word.split('/');
    for (k, slot) in corner.iter_mut().enumerate() {
        let Some(part) = parts.next() else {
            break;
        };
        if part.is_empty() {
            if k == 0 {
                return None;
            }
            continue;
        }
        let index: i64 = part.parse().ok()?;
        let resolved = match index {
            i if i > 0 => i - 1,
            i if i < 0 => defined[k] as i64 + i,
            _ => return None,
        };
        if !(0..ABSENT as i64).contains(&resolved) {
            return None;
        }
        *slot = resolved as u32;
    }
    parts.next().is_none().then_some(corner)
}

/// `stem.mtl` next to the OBJ, or the only MTL in its folder; exporters often
/// write the MTL but forget the `mtllib` line.
fn sibling_mtl(files: &dyn Files, obj: &Path) -> Option<PathBuf> {
    let dir = obj.parent().unwrap_or(Path::new(""));
    let is_mtl = |p: &Path| p.extension().is_some_and(|e| e.eq_ignore_ascii_case("mtl"));
    let same_stem = obj.with_extension("mtl");
    if files.is_file(&same_stem) {
        return same_stem.file_name().map(PathBuf::from);
    }
    let mtls: Vec<PathBuf> = files.list(dir).into_iter().filter(|p| is_mtl(p)).collect();
    match mtls.as_slice() {
        [only] => only.file_name().map(PathBuf::from),
        _ => None,
    }
}

/// Finds `name` (as an MTL or OBJ writes it) in `dir`: as written, with
/// Windows separators, by file name alone (absolute paths from the artist's
/// machine), and by file name ignoring case (files moved off Windows).
fn find_file(files: &dyn Files, dir: &Path, name: &str) -> Option<PathBuf> {
    let written = dir.join(name);
    if files.is_file(&written) {
        return Some(written);
    }
    let forward = name.replace('\\', "/");
    let forward_path = dir.join(&forward);
    if files.is_file(&forward_path) {
        return Some(forward_path);
    }
    let file_name = Path::new(&forward).file_name()?;
    let alone = dir.join(file_name);
    if files.is_file(&alone) {
        return Some(alone);
    }
    let wanted = file_name.to_string_lossy();
    files.list(dir).into_iter().find(|p| {
        p.file_name()
            .is_some_and(|n| n.to_string_lossy().eq_ignore_ascii_case(&wanted))
    })
}

/// Texture options (`-bm 0.5`, `-s 1 1 1`, ...) stripped from a map value,
/// leaving the file name (which may contain spaces).
fn texture_file_name(value: &str) -> &str {
    let mut rest = value.trim();
    while rest.starts_with('-') {
        let (option, after) = rest.split_once(char::is_whitespace).unwrap_or((rest, ""));
        let max_args = match option {
            "-o" | "-s" | "-t" => 3,
            "-mm" => 2,
            "-bm" | "-boost" | "-blendu" | "-blendv" | "-clamp" | "-cc" | "-imfchan"
            | "-texres" | "-type" => 1,
            _ => 3,
        };
        rest = after.trim_start();
        for _ in 0..max_args {
            let (arg, after) = rest.split_once(char::is_whitespace).unwrap_or((rest, ""));
            let is_argument = arg.parse::<f32>().is_ok()
                || matches!(arg, "on" | "off")
                || (option == "-imfchan" && arg.len() == 1)
                || option == "-type";
            if !is_argument || after.is_empty() {
                break;
            }
            rest = after.trim_start();
        }
    }
    rest
}

/// Reads an MTL file (relative to the OBJ's folder) and rewrites it so tobj
/// reads it without error or panic: colours with too few numbers (tobj
/// panics on `Kd 1 1`) and unreadable scalars are dropped; texture keys are
/// canonical (`norm`/`map_Kn` become `map_Bump` and win over bump maps) and
/// their values replaced by the resolved path, or dropped with a note if the
/// file is not there.
fn clean_mtl(
    files: &dyn Files,
    obj_dir: &Path,
    mtl: &Path,
    notes: &mut Vec<String>,
) -> Result<String, String> {
    let name = mtl.to_string_lossy();
    let Some(path) = find_file(files, obj_dir, &name) else {
        return Err(format!(
            "material library {name} not found in {}",
            folder_name(obj_dir)
        ));
    };
    let bytes = read_text(files, &path, MAX_MTL_BYTES, "MTL").map_err(|e| e.to_string())?;
    if let Some(kind) = sniff_binary_format(&bytes) {
        return Err(format!(
            "{}: this is {kind}, not an MTL file",
            path.display()
        ));
    }
    let text = String::from_utf8_lossy(&bytes).replace('\0', "");
    let mtl_dir = path.parent().unwrap_or(Path::new(""));
    let mut out = String::new();
    let mut dropped = Tally::default();
    let mut has_normal_map = false;
    let has_lf = text.contains('\n');
    for (number, line) in text
        .split(|c| c == '\n' || (!has_lf && c == '\r'))
        .enumerate()
    {
        let line = line.trim();
        let mut words = line.split_whitespace();
        let Some(keyword) = words.next() else {
            continue;
        };
        let value = line[keyword.len()..].trim();
        let numbers: Vec<f32> = words.clone().map_while(|w| w.parse().ok()).collect();
        let lower = keyword.to_ascii_lowercase();
        let texture_key = match lower.as_str() {
            "map_kd" => Some(("map_Kd", false)),
            "norm" | "map_kn" => Some(("map_Bump", true)),
            "map_bump" | "bump" => Some(("map_Bump", false)),
            _ => None,
        };
        // Maps the sample never reads (ambient, specular, shininess, alpha)
        // are dropped unlooked-for: on the web they were never fetched.
        if matches!(lower.as_str(), "map_ka" | "map_ks" | "map_ns" | "map_d") {
            continue;
        }
        if keyword == "newmtl" {
            has_normal_map = false;
            if value.is_empty() {
                dropped.add(number + 1, line);
            } else {
                out += &format!("newmtl {value}\n");
            }
        } else if let Some((key, is_normal_map)) = texture_key {
            if key == "map_Bump" && has_normal_map && !is_normal_map {
                continue;
            }
            let file = texture_file_name(value);
            match find_file(files, mtl_dir, file) {
                Some(found) if !file.is_empty() => {
                    has_normal_map |= is_normal_map;
                    out += &format!("{key} {}\n", found.display());
                }
                _ => notes.push(format!(
                    "{}: {keyword} texture '{file}' not found in {}",
                    path.display(),
                    folder_name(mtl_dir)
                )),
            }
        } else {
            let kept = match keyword {
                "Ka" | "Kd" | "Ks" | "Ke" => match numbers.as_slice() {
                    [grey] => Some(format!("{keyword} {grey} {grey} {grey}")),
                    [r, g, b, ..] => Some(format!("{keyword} {r} {g} {b}")),
                    _ => None,
                },
                "Ns" | "Ni" | "d" => numbers.first().map(|x| format!("{keyword} {x}")),
                "illum" => value.parse::<u8>().ok().map(|x| format!("illum {x}")),
                _ if keyword.starts_with('#') => continue,
                // Unknown keys (Tr, map_Pr, disp, ...) are kept: tobj files them
                // under unknown_param and never fails on them.
                _ => Some(line.to_owned()),
            };
            match kept {
                Some(kept) => out += &format!("{kept}\n"),
                None => dropped.add(number + 1, line),
            }
        }
    }
    dropped.note(
        notes,
        &format!("unreadable lines in {} ignored", path.display()),
    );
    Ok(out)
}

fn folder_name(dir: &Path) -> String {
    if dir.as_os_str().is_empty() {
        ".".to_owned()
    } else {
        dir.display().to_string()
    }
}
