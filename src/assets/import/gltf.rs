//! Reading a head from glTF 2.0: a binary `.glb`, or a `.gltf` JSON file with
//! its buffers in files next to it or in `data:` URIs.
//!
//! Everything the scene draws is merged into one triangle list, in world
//! space, in the shape [`crate::assets::mesh::build::build_mesh`] takes (with
//! `Vec3::from_array`): that is where NaN coordinates, degenerate triangles
//! and broken normals are repaired, as for OBJ files. The base colour and
//! normal textures come back as bytes (embedded) or as a URI for the caller
//! to resolve; nothing here decodes images.
//!
//! Files other than the one given (external buffers) are read through a
//! resolver, `Fn(&str) -> Result<Vec<u8>, String>`; [`file_resolver`] makes
//! one that reads them beside the glTF from a [`Files`] (the disk, or the
//! web page's table).
//!
//! Read: GLB version 2; accessors of float, and (normalized) unsigned byte
//! and short texture coordinates, indices of unsigned byte, short and int;
//! KHR_mesh_quantization's integer attributes; sparse accessors (applied);
//! triangle lists, strips and fans; node matrices and TRS over the whole
//! hierarchy of the default scene.
//! Refused, with a message naming it: Draco and meshopt compression, and
//! accessors with no data (no bufferView and no sparse values).
//! Ignored, with a note: points and lines, morph targets, skins (the bind
//! pose is drawn), texture transforms, other extensions.
//!
//! Nothing here panics on bad input: it loads, with one note per thing
//! repaired, guessed or ignored, or returns one line saying what is wrong
//! and where (`accessors[3].count: ...`); the caller adds the file name.

use std::borrow::Cow;
use std::fmt;
use std::path::{Path, PathBuf};

use glam::{Mat3, Mat4, Quat, Vec3};

use crate::assets::import::files::{read_limited, Disk, Files};
use crate::assets::import::MAX_GLTF_BYTES;
use crate::assets::mesh::{MAX_TRIANGLES, MAX_VERTICES};
use crate::util::json::{self, Value};

/// Most bytes of all buffers together. Without a total, a .gltf listing the
/// same big file as a thousand buffers would read it a thousand times.
pub const MAX_BUFFER_BYTES: u64 = 1024 * 1024 * 1024;

/// The caps a read works under; [`Limits::DEFAULT`] holds the constants.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Limits {
    pub max_vertices: usize,
    pub max_triangles: usize,
    pub max_file_bytes: u64,
    pub max_buffer_bytes: u64,
    pub json: json::Limits,
}

impl Limits {
    pub const DEFAULT: Limits = Limits {
        max_vertices: MAX_VERTICES,
        max_triangles: MAX_TRIANGLES,
        max_file_bytes: MAX_GLTF_BYTES,
        max_buffer_bytes: MAX_BUFFER_BYTES,
        json: json::Limits {
            max_bytes: MAX_GLTF_BYTES as usize,
            ..json::Limits::DEFAULT
        },
    };
}

impl Default for Limits {
    fn default() -> Limits {
        Limits::DEFAULT
    }
}

/// A head read from glTF: every triangle the default scene draws, in one
/// index space and in world space.
#[derive(Clone, Debug, PartialEq)]
pub struct GltfHead {
    /// Node transforms applied (matrices or TRS, the whole hierarchy).
    pub positions: Vec<[f32; 3]>,
    /// Transformed by the inverse transpose and normalised (a zero normal
    /// stays zero, for build_mesh to regenerate); None if any merged
    /// primitive lacks them.
    pub normals: Option<Vec<[f32; 3]>>,
    /// The texture coordinate set the base colour texture samples, in OBJ
    /// convention (v = 0 at the bottom of the image: v' = 1 - v); None if
    /// any merged primitive lacks it.
    pub uvs: Option<Vec<[f32; 2]>>,
    /// Triangles, counter-clockwise seen from the front (mirroring node
    /// transforms already undone).
    pub indices: Vec<u32>,
    /// Base colour texture of the first textured material the mesh uses.
    pub albedo: Option<Texture>,
    /// That material's normal texture.
    pub normal_map: Option<Texture>,
    /// One line per thing repaired, ignored or guessed.
    pub notes: Vec<String>,
}

/// An image a material names.
#[derive(Clone, PartialEq)]
pub enum Texture {
    /// In the file (a GLB buffer view or a `data:` URI). `name` is the image's
    /// name, or `images[N]`, for messages; `mime` as the file declares it
    /// (or guessed from the first bytes, with a note).
    Embedded {
        bytes: Vec<u8>,
        mime: String,
        name: String,
    },
    /// A URI as the file writes it (percent-encoded, relative to the glTF);
    /// [`uri_to_path`] turns it into a path.
    External(String),
}

impl fmt::Debug for Texture {
    // The bytes of a 4K texture are no use in a test failure.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Texture::Embedded { bytes, mime, name } => {
                write!(f, "Embedded({name:?}, {mime}, {} bytes)", bytes.len())
            }
            Texture::External(uri) => write!(f, "External({uri:?})"),
        }
    }
}

/// Gives the bytes of an external file named by a URI as the glTF writes
/// it, or the problem in one line.
pub type Resolver<'r> = dyn Fn(&str) -> Result<Vec<u8>, String> + 'r;

/// Mesh compression this reader does not decode: with it, the accessors
/// hold no data of their own.
const UNREADABLE_EXTENSIONS: [(&str, &str); 3] = [
    ("KHR_draco_mesh_compression", "Draco-compressed meshes"),
    (
        "EXT_meshopt_compression",
        "meshoptimizer-compressed buffers",
    ),
    (
        "KHR_meshopt_compression",
        "meshoptimizer-compressed buffers",
    ),
];

const QUANTIZATION: &str = "KHR_mesh_quantization";

const GLB_MAGIC: &[u8; 4] = b"glTF";
const CHUNK_JSON: u32 = 0x4E4F_534A;
const CHUNK_BIN: u32 = 0x004E_4942;
const GLB_HEADER_BYTES: usize = 12;
const CHUNK_HEADER_BYTES: usize = 8;

/// Reads a .glb or .gltf file from the disk under [`Limits::DEFAULT`];
/// external buffers are read from the file's folder.
pub fn read_gltf(path: &Path) -> Result<GltfHead, String> {
    read_gltf_from(&Disk, path, &Limits::DEFAULT)
}

/// Reads a .glb or .gltf file from `files` under `limits`; external buffers
/// are read from the same `files`, beside it. Errors are one line without
/// the file's name (the caller adds it).
pub fn read_gltf_from(files: &dyn Files, path: &Path, limits: &Limits) -> Result<GltfHead, String> {
    let bytes = read_limited(files, path, limits.max_file_bytes, "glTF").map_err(|e| e.problem)?;
    if bytes.iter().all(|b| b.is_ascii_whitespace() || *b == 0) {
        return Err("empty file".to_owned());
    }
    let dir = path.parent().unwrap_or(Path::new(""));
    parse_with(&bytes, &file_resolver(files, dir, limits), limits)
}

/// A GLB held in memory; external buffers (rare in a GLB) are read from
/// `base_dir` on the disk, or refused when it is None.
pub fn parse_glb(bytes: &[u8], base_dir: Option<&Path>) -> Result<GltfHead, String> {
    let limits = Limits::DEFAULT;
    match base_dir {
        Some(dir) => parse_glb_with(bytes, &file_resolver(&Disk, dir, &limits), &limits),
        None => parse_glb_with(bytes, &no_files, &limits),
    }
}

/// .gltf JSON held in memory; external buffers are read from `base_dir` on
/// the disk, or refused when it is None (data: URIs always work).
pub fn parse_gltf_json(text: &[u8], base_dir: Option<&Path>) -> Result<GltfHead, String> {
    let limits = Limits::DEFAULT;
    match base_dir {
        Some(dir) => parse_gltf_json_with(text, &file_resolver(&Disk, dir, &limits), &limits),
        None => parse_gltf_json_with(text, &no_files, &limits),
    }
}

/// A GLB or .gltf JSON, told apart by the first bytes.
pub fn parse_with(bytes: &[u8], resolve: &Resolver, limits: &Limits) -> Result<GltfHead, String> {
    if bytes.starts_with(GLB_MAGIC) {
        return parse_glb_with(bytes, resolve, limits);
    }
    let text = bytes.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(bytes);
    match text.iter().find(|b| !b.is_ascii_whitespace()) {
        Some(b'{') => parse_gltf_json_with(bytes, resolve, limits),
        _ => Err(
            "not a glTF file: it starts with neither the GLB magic 'glTF' nor a JSON object"
                .to_owned(),
        ),
    }
}

/// A GLB: a 12-byte header, a JSON chunk, then optionally a BIN chunk that
/// holds buffer 0. Chunks of other types are skipped, as the format asks.
pub fn parse_glb_with(
    bytes: &[u8],
    resolve: &Resolver,
    limits: &Limits,
) -> Result<GltfHead, String> {
    let mut notes = Notes::default();
    if bytes.len() < GLB_HEADER_BYTES {
        return Err(format!(
            "truncated: {} bytes, shorter than the {GLB_HEADER_BYTES}-byte GLB header",
            bytes.len()
        ));
    }
    if !bytes.starts_with(GLB_MAGIC) {
        return Err(format!(
            "not a GLB file: it starts with {}, not the magic 'glTF'",
            show_bytes(&bytes[..4])
        ));
    }
    let version = read_u32(bytes, 4);
    if version != 2 {
        return Err(format!(
            "GLB version {version}: only version 2 (glTF 2.0) is read"
        ));
    }
    let declared = read_u32(bytes, 8) as u64;
    if declared > bytes.len() as u64 {
        return Err(format!(
            "truncated: the GLB header says {declared} bytes, the file has {}",
            bytes.len()
        ));
    }
    let declared = declared as usize;
    if declared < bytes.len() {
        notes.add(format!(
            "{} bytes past the length the GLB header gives ignored",
            bytes.len() - declared
        ));
    }
    let glb = &bytes[..declared];

    let mut json_chunk: Option<(usize, &[u8])> = None;
    let mut bin: Option<&[u8]> = None;
    let mut offset = GLB_HEADER_BYTES;
    let mut number = 0usize;
    while offset < glb.len() {
        if glb.len() - offset < CHUNK_HEADER_BYTES {
            return Err(format!(
                "truncated: {} bytes at byte {offset} are too few for a chunk header",
                glb.len() - offset
            ));
        }
        let length = read_u32(glb, offset) as usize;
        let kind = read_u32(glb, offset + 4);
        let start = offset + CHUNK_HEADER_BYTES;
        let left = glb.len() - start;
        if length > left {
            return Err(format!(
                "chunk {number} ({}) at byte {offset} claims {length} bytes, but only {left} follow",
                chunk_name(kind)
            ));
        }
        let data = &glb[start..start + length];
        if !length.is_multiple_of(4) {
            notes.add(format!(
                "chunk {number} ({}) is {length} bytes, not a multiple of 4: read anyway",
                chunk_name(kind)
            ));
        }
        match (number, kind) {
            (0, CHUNK_JSON) => json_chunk = Some((start, data)),
            (0, _) => return Err(format!("the first chunk is {}, not JSON", chunk_name(kind))),
            (_, CHUNK_BIN) if bin.is_none() => bin = Some(data),
            (_, CHUNK_BIN) => notes.add(format!("extra BIN chunk {number} ignored")),
            (_, CHUNK_JSON) => notes.add(format!("extra JSON chunk {number} ignored")),
            _ => notes.add(format!(
                "chunk {number} of unknown type {kind:#010x} ignored"
            )),
        }
        offset = start + length;
        number += 1;
    }
    let Some((json_start, mut json_bytes)) = json_chunk else {
        return Err("the GLB has no JSON chunk".to_owned());
    };
    // Some writers pad the JSON chunk with NULs rather than spaces.
    let unpadded = json_bytes
        .iter()
        .rposition(|&b| b != 0)
        .map_or(0, |i| i + 1);
    if unpadded < json_bytes.len() {
        notes.add("JSON chunk padded with NUL bytes rather than spaces: read anyway");
        json_bytes = &json_bytes[..unpadded];
    }
    let root = parse_json(json_bytes, limits, &mut notes).map_err(|e| {
        format!(
            "JSON chunk: {e} (byte {} of the file)",
            e.offset + json_start
        )
    })?;
    read_document(&root, bin, resolve, limits, notes)
}

/// A .gltf: JSON text whose buffers are files or data: URIs.
pub fn parse_gltf_json_with(
    text: &[u8],
    resolve: &Resolver,
    limits: &Limits,
) -> Result<GltfHead, String> {
    let mut notes = Notes::default();
    let root = parse_json(text, limits, &mut notes).map_err(|e| e.to_string())?;
    read_document(&root, None, resolve, limits, notes)
}

/// The document's JSON. The format forbids a byte order mark, and so does
/// our strict parser, but editors add them: skipped with a note, offsets
/// still counted from the true start.
fn parse_json(text: &[u8], limits: &Limits, notes: &mut Notes) -> Result<Value, json::Error> {
    const BOM: &[u8] = b"\xEF\xBB\xBF";
    match text.strip_prefix(BOM) {
        Some(rest) => {
            notes.add("UTF-8 byte order mark at the start ignored");
            json::parse_with(rest, limits.json).map_err(|mut e| {
                e.offset += BOM.len();
                e
            })
        }
        None => json::parse_with(text, limits.json),
    }
}

/// A resolver reading URIs as files of `files` under `dir` (percent-decoded,
/// see [`uri_to_path`]), each at most `limits.max_file_bytes`.
pub fn file_resolver<'a>(
    files: &'a dyn Files,
    dir: &'a Path,
    limits: &Limits,
) -> impl Fn(&str) -> Result<Vec<u8>, String> + 'a {
    let max = limits.max_file_bytes;
    move |uri: &str| {
        let path = uri_to_path(dir, uri)?;
        read_limited(files, &path, max, "buffer").map_err(|e| e.to_string())
    }
}

/// For bytes with no folder: every external file is refused.
fn no_files(uri: &str) -> Result<Vec<u8>, String> {
    Err(format!(
        "'{uri}' is an external file, and this glTF was given without a folder to read it from"
    ))
}

/// The file a relative URI names, under `dir`: percent-escapes decoded
/// (`my%20head.bin`), URIs with a scheme (`http:`, `file:`) refused.
pub fn uri_to_path(dir: &Path, uri: &str) -> Result<PathBuf, String> {
    if uri.is_empty() {
        return Err("empty uri".to_owned());
    }
    let scheme_end = uri.find(|c: char| !(c.is_ascii_alphanumeric() || "+-.".contains(c)));
    if let Some(end) = scheme_end {
        if end > 0 && uri[end..].starts_with(':') {
            return Err(format!(
                "uri '{}' is not a file next to the glTF: only relative paths and data: URIs are read",
                shorten(uri)
            ));
        }
    }
    let mut bytes = Vec::with_capacity(uri.len());
    let mut rest = uri.as_bytes();
    while let Some((&b, after)) = rest.split_first() {
        if b == b'%' {
            let hex = after
                .get(..2)
                .and_then(|h| std::str::from_utf8(h).ok())
                .and_then(|h| u8::from_str_radix(h, 16).ok());
            let Some(decoded) = hex else {
                return Err(format!(
                    "uri '{}' has a '%' not followed by two hex digits",
                    shorten(uri)
                ));
            };
            bytes.push(decoded);
            rest = &after[2..];
        } else {
            bytes.push(b);
            rest = after;
        }
    }
    let decoded = String::from_utf8(bytes)
        .map_err(|_| format!("uri '{}' decodes to a name that is not UTF-8", shorten(uri)))?;
    Ok(dir.join(decoded))
}

/// Decodes standard base64 (RFC 4648 section 4), with or without `=`
/// padding; no whitespace, which a URI cannot hold.
pub fn decode_base64(text: &str) -> Result<Vec<u8>, String> {
    let body = text.trim_end_matches('=');
    let padding = text.len() - body.len();
    if padding > 2 || (padding > 0 && !text.len().is_multiple_of(4)) {
        return Err("base64 has misplaced '=' padding".to_owned());
    }
    if body.len() % 4 == 1 {
        return Err("base64 ends with a single stray character".to_owned());
    }
    let mut out = Vec::with_capacity(body.len() / 4 * 3 + 2);
    let mut group = 0u32;
    let mut filled = 0;
    for (i, b) in body.bytes().enumerate() {
        let sextet = match b {
            b'A'..=b'Z' => b - b'A',
            b'a'..=b'z' => b - b'a' + 26,
            b'0'..=b'9' => b - b'0' + 52,
            b'+' => 62,
            b'/' => 63,
            _ => {
                let c = text[i..].chars().next().unwrap_or('?');
                return Err(format!(
                    "base64 has '{}' at byte {i}, not a base64 digit",
                    c.escape_debug()
                ));
            }
        };
        group = group << 6 | u32::from(sextet);
        filled += 1;
        if filled == 4 {
            out.extend_from_slice(&group.to_be_bytes()[1..]);
            group = 0;
            filled = 0;
        }
    }
    match filled {
        2 => out.push((group >> 4) as u8),
        3 => out.extend_from_slice(&((group >> 2) as u16).to_be_bytes()),
        _ => {}
    }
    Ok(out)
}

/// The MIME type and bytes of a `data:[type][;...];base64,DATA` URI, or None
/// when `uri` is not a data: URI.
fn data_uri(uri: &str) -> Option<Result<(String, Vec<u8>), String>> {
    let rest = uri
        .get(..5)
        .filter(|s| s.eq_ignore_ascii_case("data:"))
        .map(|_| &uri[5..])?;
    let Some((header, data)) = rest.split_once(',') else {
        return Some(Err("data: URI without a ',' before its data".to_owned()));
    };
    let mut params = header.split(';');
    let mime = params.next().unwrap_or("").to_ascii_lowercase();
    if !params.any(|p| p.eq_ignore_ascii_case("base64")) {
        return Some(Err(format!(
            "data: URI of '{mime}' is not base64: only base64 data is read"
        )));
    }
    Some(decode_base64(data).map(|bytes| (mime, bytes)))
}

/// Most distinct notes kept. Real files give a handful; a hostile one with
/// a note per node would otherwise make the repeat check quadratic.
const MAX_NOTES: usize = 64;

/// Notes without repeats: a note about a texture transform on every
/// primitive says nothing more the second time.
#[derive(Default)]
struct Notes {
    lines: Vec<String>,
    dropped: usize,
}

impl Notes {
    fn add(&mut self, line: impl Into<String>) {
        let line = line.into();
        if self.lines.contains(&line) {
            return;
        }
        if self.lines.len() < MAX_NOTES {
            self.lines.push(line);
        } else {
            self.dropped += 1;
        }
    }

    fn finish(mut self) -> Vec<String> {
        if self.dropped > 0 {
            self.lines
                .push(format!("{} more notes not shown", self.dropped));
        }
        self.lines
    }
}

/// The top-level arrays of the document, and the buffers' bytes.
struct Doc<'a> {
    accessors: &'a [Value],
    buffer_views: &'a [Value],
    buffers: Vec<Buffer<'a>>,
    meshes: &'a [Value],
    nodes: &'a [Value],
    materials: &'a [Value],
    textures: &'a [Value],
    images: &'a [Value],
    limits: &'a Limits,
    quantized: bool,
}

enum Buffer<'a> {
    Data(Cow<'a, [u8]>),
    /// Reading it is an error: this says why.
    Missing(String),
}

/// What a scene adds up to while its primitives are read.
#[derive(Default)]
struct Merged {
    positions: Vec<[f32; 3]>,
    /// Normals and UVs for every vertex, NaN for a primitive without them;
    /// kept only if no primitive lacks them (build_mesh takes them for
    /// every vertex or for none).
    normals: Vec<[f32; 3]>,
    uvs: Vec<[f32; 2]>,
    indices: Vec<u32>,
    /// The first primitive without normals, and without its UV set.
    lacks_normals: Option<String>,
    lacks_uvs: Option<String>,
    /// POSITION elements and indices read so far, kept or not.
    vertices_read: usize,
    indices_read: usize,
    primitives: usize,
    /// The material of each merged primitive, in order.
    materials: Vec<Option<usize>>,
    /// Skipped (points, lines, unknown mode, no POSITION): count and the first.
    skipped: Vec<(String, usize, String)>,
}

impl Merged {
    fn skip(&mut self, why: &str, at: &str) {
        match self.skipped.iter_mut().find(|(w, _, _)| w == why) {
            Some((_, count, _)) => *count += 1,
            None => self.skipped.push((why.to_owned(), 1, at.to_owned())),
        }
    }
}

fn read_document(
    root: &Value,
    bin: Option<&[u8]>,
    resolve: &Resolver,
    limits: &Limits,
    mut notes: Notes,
) -> Result<GltfHead, String> {
    if root.as_object().is_none() {
        return Err(format!("the JSON is {}, not a glTF object", root.kind()));
    }
    check_asset(root)?;
    let quantized = check_extensions(root, &mut notes)?;
    let array = |key: &str| array_field(root, key, "");
    let mut doc = Doc {
        accessors: array("accessors")?,
        buffer_views: array("bufferViews")?,
        buffers: Vec::new(),
        meshes: array("meshes")?,
        nodes: array("nodes")?,
        materials: array("materials")?,
        textures: array("textures")?,
        images: array("images")?,
        limits,
        quantized,
    };
    doc.buffers = load_buffers(array("buffers")?, bin, resolve, limits)?;

    let drawn = scene_meshes(root, doc.nodes, doc.meshes, &mut notes)?;
    let mut merged = Merged::default();
    for (mesh_index, world) in &drawn {
        doc.mesh(*mesh_index, world, &mut merged, &mut notes)?;
    }
    let skipped: Vec<String> = merged
        .skipped
        .iter()
        .map(|(why, count, first)| match count {
            1 => format!("{first}: {why}: skipped"),
            _ => format!("{count} primitives skipped, {why} (the first: {first})"),
        })
        .collect();
    if merged.indices.is_empty() {
        let mut problem = "no triangles in any mesh primitive".to_owned();
        if drawn.is_empty() {
            problem += ": the scene has no node with a mesh";
        } else if !skipped.is_empty() {
            problem += &format!(": {}", skipped.join("; "));
        }
        return Err(problem);
    }
    for line in skipped {
        notes.add(line);
    }
    if merged.primitives > 1 {
        notes.add(format!(
            "{} primitives merged into one mesh",
            merged.primitives
        ));
    }
    let (albedo, normal_map) = doc.textures_of(&merged.materials, &mut notes)?;
    // When no primitive has them, build_mesh's own note says so.
    let all_or_none = |lacks: Option<String>, what: &str, notes: &mut Notes| match lacks {
        None => true,
        Some(first) => {
            if merged.primitives > 1 {
                notes.add(format!("{first}: {what}"));
            }
            false
        }
    };
    let keep_normals = all_or_none(
        merged.lacks_normals,
        "normals are generated for the whole mesh",
        &mut notes,
    );
    let keep_uvs = all_or_none(
        merged.lacks_uvs,
        "the merged mesh goes without UVs",
        &mut notes,
    );
    Ok(GltfHead {
        positions: merged.positions,
        normals: keep_normals.then_some(merged.normals),
        uvs: keep_uvs.then_some(merged.uvs),
        indices: merged.indices,
        albedo,
        normal_map,
        notes: notes.finish(),
    })
}

/// The `asset` object every glTF must have, naming version 2.x.
fn check_asset(root: &Value) -> Result<(), String> {
    let Some(asset) = root.get("asset") else {
        return Err("asset: missing (required): is this a glTF 2.0 file?".to_owned());
    };
    let version = required_str(asset, "version", "asset")?;
    if version.split('.').next() != Some("2") {
        return Err(format!(
            "asset.version is '{}': only glTF 2.0 is read",
            shorten(version)
        ));
    }
    if let Some(min) = optional_str(asset, "minVersion", "asset")? {
        if min != "2.0" {
            return Err(format!(
                "asset.minVersion is '{}': this reader knows glTF 2.0 only",
                shorten(min)
            ));
        }
    }
    Ok(())
}

/// Refuses required extensions that leave the mesh unreadable and notes the
/// other unsupported ones; true when KHR_mesh_quantization is in use.
fn check_extensions(root: &Value, notes: &mut Notes) -> Result<bool, String> {
    let names = |key: &str| -> Result<Vec<&str>, String> {
        array_field(root, key, "")?
            .iter()
            .enumerate()
            .map(|(i, v)| {
                v.as_str()
                    .ok_or_else(|| format!("{key}[{i}]: expected a string, found {}", describe(v)))
            })
            .collect()
    };
    let used = names("extensionsUsed")?;
    let required = names("extensionsRequired")?;
    for name in &required {
        if let Some((_, what)) = UNREADABLE_EXTENSIONS.iter().find(|(n, _)| n == name) {
            return Err(format!(
                "needs {name} ({what}), which this reader does not decode: \
                 export the head without mesh compression"
            ));
        }
        if *name != QUANTIZATION {
            notes.add(format!(
                "requires extension {}, which this reader ignores: the head may look different",
                shorten(name)
            ));
        }
    }
    Ok(used.contains(&QUANTIZATION) || required.contains(&QUANTIZATION))
}

/// Every buffer's bytes: the GLB's BIN chunk for a first buffer without a
/// uri, a data: URI, or a file through `resolve`.
fn load_buffers<'a>(
    buffers: &'a [Value],
    bin: Option<&'a [u8]>,
    resolve: &Resolver,
    limits: &Limits,
) -> Result<Vec<Buffer<'a>>, String> {
    let mut total = 0u64;
    let mut out = Vec::with_capacity(buffers.len());
    for (i, buffer) in buffers.iter().enumerate() {
        let at = format!("buffers[{i}]");
        expect_object(buffer, &at)?;
        let length = required_index(buffer, "byteLength", &at)?;
        total = total.saturating_add(length as u64);
        if total > limits.max_buffer_bytes {
            return Err(format!(
                "{at}: the buffers add up to more than {} bytes, over the limit",
                limits.max_buffer_bytes
            ));
        }
        let uri = optional_str(buffer, "uri", &at)?;
        let (data, source): (Cow<[u8]>, String) = match (uri, bin) {
            (None, Some(bin)) if i == 0 => (Cow::Borrowed(bin), "the GLB's BIN chunk".to_owned()),
            (None, _) => {
                let why = if buffer.get("extensions").is_some_and(|e| {
                    e.get("EXT_meshopt_compression").is_some()
                        || e.get("KHR_meshopt_compression").is_some()
                }) {
                    format!("{at} is a meshopt fallback with no data: meshopt compression is not decoded")
                } else if i == 0 {
                    format!("{at} has no uri, and there is no GLB BIN chunk to hold it")
                } else {
                    format!("{at} has no uri: only a GLB's first buffer may go without")
                };
                out.push(Buffer::Missing(why));
                continue;
            }
            (Some(uri), _) => match data_uri(uri) {
                Some(decoded) => {
                    let (_, bytes) = decoded.map_err(|e| format!("{at}.uri: {e}"))?;
                    (Cow::Owned(bytes), "its data: URI".to_owned())
                }
                None => {
                    let bytes = resolve(uri).map_err(|e| format!("{at}: {e}"))?;
                    (Cow::Owned(bytes), format!("'{}'", shorten(uri)))
                }
            },
        };
        if data.len() < length {
            return Err(format!(
                "{at}: byteLength is {length}, but {source} holds {} bytes",
                data.len()
            ));
        }
        let data = match data {
            Cow::Borrowed(b) => Cow::Borrowed(&b[..length]),
            Cow::Owned(mut v) => {
                v.truncate(length);
                Cow::Owned(v)
            }
        };
        out.push(Buffer::Data(data));
    }
    Ok(out)
}

/// The meshes the scene draws, each with its node's world matrix, in scene
/// order (depth first). The default scene, else the first (noted), else
/// every node that is no node's child (noted).
fn scene_meshes(
    root: &Value,
    nodes: &[Value],
    meshes: &[Value],
    notes: &mut Notes,
) -> Result<Vec<(usize, Mat4)>, String> {
    let scenes = array_field(root, "scenes", "")?;
    let roots: Vec<(usize, String)> = match (index_field(root, "scene", "")?, scenes.is_empty()) {
        (scene, false) | (scene @ Some(_), true) => {
            let s = scene.unwrap_or(0);
            if scene.is_none() && scenes.len() > 1 {
                notes.add(format!(
                    "no default scene: drawing scenes[0] of {}",
                    scenes.len()
                ));
            }
            let scene_value = entry(scenes, s, "scenes", "scene")?;
            let at = format!("scenes[{s}]");
            let list = array_field(scene_value, "nodes", &at)?;
            list.iter()
                .enumerate()
                .map(|(k, v)| {
                    let at = format!("{at}.nodes[{k}]");
                    let n = as_index(v).ok_or_else(|| {
                        format!("{at}: expected a node index, found {}", describe(v))
                    })?;
                    entry(nodes, n, "nodes", &at)?;
                    Ok((n, at))
                })
                .collect::<Result<_, String>>()?
        }
        (None, true) => {
            let mut is_child = vec![false; nodes.len()];
            for (i, node) in nodes.iter().enumerate() {
                for child in array_field(node, "children", &format!("nodes[{i}]"))? {
                    if let Some(slot) = as_index(child).and_then(|c| is_child.get_mut(c)) {
                        *slot = true;
                    }
                }
            }
            let roots: Vec<(usize, String)> = (0..nodes.len())
                .filter(|&i| !is_child[i])
                .map(|i| (i, format!("nodes[{i}]")))
                .collect();
            if !nodes.is_empty() {
                notes.add(format!("no scenes: drawing all {} root nodes", roots.len()));
            }
            roots
        }
    };

    let mut reached = vec![false; nodes.len()];
    let mut drawn = Vec::new();
    let mut stack: Vec<(usize, Mat4, String)> = roots
        .into_iter()
        .rev()
        .map(|(n, at)| (n, Mat4::IDENTITY, at))
        .collect();
    while let Some((n, parent, referrer)) = stack.pop() {
        let at = format!("nodes[{n}]");
        let node = entry(nodes, n, "nodes", &referrer)?;
        if std::mem::replace(&mut reached[n], true) {
            return Err(format!(
                "{at} is reached twice from the scene (by {referrer}): \
                 a node may have one parent, and no cycles"
            ));
        }
        let world = parent * node_matrix(node, &at, notes)?;
        if let Some(mesh) = index_field(node, "mesh", &at)? {
            entry(meshes, mesh, "meshes", &format!("{at}.mesh"))?;
            if node.get("skin").is_some() {
                // A skinned mesh ignores its node's transform: in the bind
                // pose its joints undo their inverse bind matrices, leaving
                // the vertices where the mesh has them.
                notes.add(format!(
                    "{at} is skinned: drawn in its bind pose, without the skeleton"
                ));
                drawn.push((mesh, Mat4::IDENTITY));
            } else {
                drawn.push((mesh, world));
            }
            if node
                .get("extensions")
                .is_some_and(|e| e.get("EXT_mesh_gpu_instancing").is_some())
            {
                notes.add(format!(
                    "{at}: EXT_mesh_gpu_instancing ignored: one copy drawn"
                ));
            }
        }
        let children = array_field(node, "children", &at)?;
        for (k, child) in children.iter().enumerate().rev() {
            let child_at = format!("{at}.children[{k}]");
            let c = as_index(child).ok_or_else(|| {
                format!(
                    "{child_at}: expected a node index, found {}",
                    describe(child)
                )
            })?;
            entry(nodes, c, "nodes", &child_at)?;
            stack.push((c, world, child_at));
        }
    }
    Ok(drawn)
}

/// A node's local transform: `matrix` (column-major) or translation,
/// rotation (a unit quaternion x, y, z, w) and scale.
fn node_matrix(node: &Value, at: &str, notes: &mut Notes) -> Result<Mat4, String> {
    let has_trs = ["translation", "rotation", "scale"]
        .iter()
        .any(|k| node.get(k).is_some());
    if let Some(m) = node.get("matrix") {
        if has_trs {
            notes.add(format!(
                "{at} has both a matrix and translation/rotation/scale: the matrix is used"
            ));
        }
        return Ok(Mat4::from_cols_array(&floats::<16>(
            m,
            &format!("{at}.matrix"),
        )?));
    }
    let field = |key: &str| node.get(key).map(|v| floats_vec(v, &format!("{at}.{key}")));
    let t = match field("translation") {
        Some(v) => Vec3::from_array(fixed::<3>(v?, &format!("{at}.translation"))?),
        None => Vec3::ZERO,
    };
    let s = match field("scale") {
        Some(v) => Vec3::from_array(fixed::<3>(v?, &format!("{at}.scale"))?),
        None => Vec3::ONE,
    };
    let r = match field("rotation") {
        Some(v) => {
            let [x, y, z, w] = fixed::<4>(v?, &format!("{at}.rotation"))?;
            let q = Quat::from_xyzw(x, y, z, w);
            let length = q.length();
            if !(length > 1e-6 && length.is_finite()) {
                return Err(format!(
                    "{at}.rotation: ({x}, {y}, {z}, {w}) is no rotation (length {length})"
                ));
            }
            if (length - 1.0).abs() > 1e-3 {
                notes.add(format!(
                    "{at}.rotation has length {length}, not 1: normalised"
                ));
            }
            q / length
        }
        None => Quat::IDENTITY,
    };
    Ok(Mat4::from_scale_rotation_translation(s, r, t))
}

/// How an attribute may be stored.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Role {
    Position,
    Normal,
    TexCoord,
    Indices,
}

impl Role {
    fn type_name(self) -> &'static str {
        match self {
            Role::Position | Role::Normal => "VEC3",
            Role::TexCoord => "VEC2",
            Role::Indices => "SCALAR",
        }
    }

    /// The component types (and normalized flags) the spec allows, and what
    /// KHR_mesh_quantization adds.
    fn accepts(self, component: u32, normalized: bool, quantized: bool) -> bool {
        match (self, component, normalized) {
            (Role::Indices, 5121 | 5123 | 5125, _) => true,
            (Role::Indices, _, _) => false,
            (_, FLOAT, _) => true,
            (Role::TexCoord, 5121 | 5123, true) => true,
            (Role::Position, 5120..=5123, _) => quantized,
            (Role::Normal, 5120 | 5122, true) => quantized,
            (Role::TexCoord, 5120..=5123, _) => quantized,
            _ => false,
        }
    }

    fn allowed(self, quantized: bool) -> &'static str {
        match (self, quantized) {
            (Role::Indices, _) => "unsigned byte, short or int",
            (Role::Position, false) | (Role::Normal, false) => "float",
            (Role::TexCoord, false) => {
                "float, normalized unsigned byte or normalized unsigned short"
            }
            (Role::Position, true) => "float, byte or short",
            (Role::Normal, true) => "float, normalized byte or normalized short",
            (Role::TexCoord, true) => "float, byte or short",
        }
    }
}

const FLOAT: u32 = 5126;

/// An accessor's checked fields.
struct Accessor<'a> {
    index: usize,
    value: &'a Value,
    count: usize,
    type_name: &'static str,
    components: usize,
    component: u32,
    normalized: bool,
}

impl Accessor<'_> {
    fn element_bytes(&self) -> usize {
        self.components * component_bytes(self.component)
    }

    fn describe(&self) -> String {
        let normalized = if self.normalized { "normalized " } else { "" };
        format!(
            "{} of {normalized}{}",
            self.type_name,
            component_name(self.component)
        )
    }
}

/// Where an accessor's elements are: in a buffer view, or copied out and
/// patched (sparse accessors, or zeros when there is no buffer view).
enum Elements<'a> {
    View { bytes: &'a [u8], stride: usize },
    Packed(Vec<u8>),
}

impl Elements<'_> {
    /// Element `i` of `size` bytes; bounds were checked when it was made.
    fn get(&self, i: usize, size: usize) -> &[u8] {
        let (bytes, start) = match self {
            Elements::View { bytes, stride } => (*bytes, i * stride),
            Elements::Packed(bytes) => (bytes.as_slice(), i * size),
        };
        bytes.get(start..start + size).unwrap_or(&[])
    }
}

impl<'a> Doc<'a> {
    /// Appends the triangles of every primitive of mesh `m` at `world`.
    fn mesh(
        &self,
        m: usize,
        world: &Mat4,
        out: &mut Merged,
        notes: &mut Notes,
    ) -> Result<(), String> {
        let mesh = entry(self.meshes, m, "meshes", "a node")?;
        let at = format!("meshes[{m}]");
        let primitives = array_field(mesh, "primitives", &at)?;
        if mesh.get("primitives").is_none() {
            return Err(format!("{at}.primitives: missing (required)"));
        }
        for (p, primitive) in primitives.iter().enumerate() {
            let at = format!("{at}.primitives[{p}]");
            expect_object(primitive, &at)?;
            self.primitive(primitive, &at, world, out, notes)?;
        }
        Ok(())
    }

    fn primitive(
        &self,
        primitive: &Value,
        at: &str,
        world: &Mat4,
        out: &mut Merged,
        notes: &mut Notes,
    ) -> Result<(), String> {
        let mode = index_field(primitive, "mode", at)?.unwrap_or(4);
        let skipped = match mode {
            0 => Some(("points", at.to_owned())),
            1..=3 => Some(("lines", at.to_owned())),
            4..=6 => None,
            _ => Some(("not a glTF primitive mode", format!("{at}, mode {mode}"))),
        };
        if let Some((why, first)) = skipped {
            out.skip(why, &first);
            return Ok(());
        }
        let attributes = primitive
            .get("attributes")
            .ok_or_else(|| format!("{at}.attributes: missing (required)"))?;
        expect_object(attributes, &format!("{at}.attributes"))?;
        let attribute = |name: &str| index_field(attributes, name, &format!("{at}.attributes"));
        let Some(position_index) = attribute("POSITION")? else {
            out.skip("no POSITION attribute", at);
            return Ok(());
        };
        let compressed = primitive.get("extensions").and_then(|e| {
            UNREADABLE_EXTENSIONS
                .iter()
                .find(|(n, _)| e.get(n).is_some())
        });

        let material = index_field(primitive, "material", at)?;
        let material_value = match material {
            Some(i) => Some(entry(
                self.materials,
                i,
                "materials",
                &format!("{at}.material"),
            )?),
            None => None,
        };
        let uv_set = match material_value.and_then(albedo_info) {
            Some((info, info_at, _)) => {
                let info_at = format!("materials[{}].{info_at}", material.unwrap_or(0));
                index_field(info, "texCoord", &info_at)?.unwrap_or(0)
            }
            None => 0,
        };

        let position_at = format!("{at}.attributes.POSITION");
        let position = self.accessor(position_index, &position_at, Role::Position)?;
        if let (Some((name, what)), None) = (compressed, position.value.get("bufferView")) {
            return Err(format!(
                "{at} is stored with {name} ({what}), which this reader does not decode: \
                 export the head without mesh compression"
            ));
        }
        let count = position.count;
        let room = self.limits.max_vertices.min(u32::MAX as usize);
        // The budget counts what is read, not only what is kept, so that a
        // file of many skipped primitives over one big accessor cannot make
        // the reader work for ever.
        if count > room.saturating_sub(out.vertices_read) {
            return Err(format!(
                "{at}: {} vertices in all, over the limit of {room}",
                out.vertices_read.saturating_add(count)
            ));
        }
        out.vertices_read += count;
        // Read (and so bounds-checked) before anything is allocated by the
        // count, such as the sequential indices of an unindexed primitive:
        // what is allocated is then bounded by the data that is there.
        let positions = self.read_floats::<3>(&position)?;

        let indices = match index_field(primitive, "indices", at)? {
            Some(i) => {
                let indices_at = format!("{at}.indices");
                let accessor = self.accessor(i, &indices_at, Role::Indices)?;
                let most = self
                    .limits
                    .max_triangles
                    .saturating_mul(3)
                    .saturating_add(2);
                if accessor.count > most.saturating_sub(out.indices_read) {
                    return Err(format!(
                        "{indices_at}: {} indices in all, over the limit of {} triangles",
                        out.indices_read.saturating_add(accessor.count),
                        self.limits.max_triangles
                    ));
                }
                out.indices_read += accessor.count;
                let indices = self.read_indices(&accessor)?;
                if let Some(bad) = indices.iter().find(|&&i| i as usize >= count) {
                    return Err(format!(
                        "{indices_at}: index {bad} out of range: POSITION has {count} vertices"
                    ));
                }
                indices
            }
            None => (0..count as u32).collect(),
        };
        let triangle_count = match mode {
            4 => indices.len() / 3,
            _ => indices.len().saturating_sub(2),
        };
        let room = self.limits.max_triangles;
        if triangle_count > room.saturating_sub(out.indices.len() / 3) {
            return Err(format!(
                "{at}: {} triangles in all, over the limit of {room}",
                (out.indices.len() / 3).saturating_add(triangle_count)
            ));
        }
        let triangles = triangulate(mode, &indices, at, notes);
        if triangles.is_empty() {
            out.skip("not one whole triangle", at);
            return Ok(());
        }

        let normals = match attribute("NORMAL")? {
            Some(i) => {
                let normal_at = format!("{at}.attributes.NORMAL");
                let accessor = self.accessor(i, &normal_at, Role::Normal)?;
                self.same_count(&accessor, count, &normal_at)?;
                Some(self.read_floats::<3>(&accessor)?)
            }
            None => None,
        };
        let uv_name = format!("TEXCOORD_{uv_set}");
        let uvs = match attribute(&uv_name)? {
            Some(i) => {
                let uv_at = format!("{at}.attributes.{uv_name}");
                let accessor = self.accessor(i, &uv_at, Role::TexCoord)?;
                self.same_count(&accessor, count, &uv_at)?;
                if accessor.component != FLOAT && !accessor.normalized {
                    notes.add(format!(
                        "{uv_at} holds integer texture coordinates \
                         (KHR_mesh_quantization): read without their texture transform"
                    ));
                }
                Some(self.read_floats::<2>(&accessor)?)
            }
            None => None,
        };
        if primitive.get("targets").is_some() {
            notes.add(format!(
                "{at}: morph targets ignored: the base shape is drawn"
            ));
        }

        if normals.is_none() && out.lacks_normals.is_none() {
            out.lacks_normals = Some(format!("{at} has no NORMAL"));
        }
        if uvs.is_none() && out.lacks_uvs.is_none() {
            out.lacks_uvs = Some(format!("{at} has no {uv_name}"));
        }

        let base = out.positions.len() as u32;
        let is_identity = *world == Mat4::IDENTITY;
        out.positions.extend(positions.iter().map(|&p| {
            if is_identity {
                p
            } else {
                world.transform_point3(Vec3::from_array(p)).to_array()
            }
        }));
        match normals {
            Some(normals) => {
                let normal_matrix = normal_matrix(world);
                out.normals.extend(normals.iter().map(|&n| {
                    (normal_matrix * Vec3::from_array(n))
                        .normalize_or_zero()
                        .to_array()
                }));
            }
            None => out.normals.resize(out.positions.len(), [f32::NAN; 3]),
        }
        match uvs {
            Some(uvs) => out.uvs.extend(uvs.iter().map(|&[u, v]| [u, 1.0 - v])),
            None => out.uvs.resize(out.positions.len(), [f32::NAN; 2]),
        }
        // A mirroring transform turns counter-clockwise triangles clockwise.
        let mirrored = world.determinant() < 0.0;
        for t in triangles.chunks_exact(3) {
            let (a, b, c) = (t[0] + base, t[1] + base, t[2] + base);
            out.indices
                .extend_from_slice(&if mirrored { [a, c, b] } else { [a, b, c] });
        }
        out.primitives += 1;
        out.materials.push(material);
        Ok(())
    }

    fn same_count(&self, accessor: &Accessor, count: usize, at: &str) -> Result<(), String> {
        if accessor.count != count {
            return Err(format!(
                "{at}: accessor {} has {} elements, but POSITION has {count}",
                accessor.index, accessor.count
            ));
        }
        Ok(())
    }

    /// Accessor `index`, referred to at `at`, checked for `role`.
    fn accessor(&self, index: usize, at: &str, role: Role) -> Result<Accessor<'a>, String> {
        let value = entry(self.accessors, index, "accessors", at)?;
        let here = format!("accessors[{index}]");
        let component = required_index(value, "componentType", &here)? as u32;
        if ![5120, 5121, 5122, 5123, 5125, FLOAT].contains(&component) {
            return Err(format!(
                "{here}.componentType: {component} is not a glTF component type"
            ));
        }
        let type_value = required_str(value, "type", &here)?;
        let (type_name, components) = match type_value {
            "SCALAR" => ("SCALAR", 1),
            "VEC2" => ("VEC2", 2),
            "VEC3" => ("VEC3", 3),
            "VEC4" => ("VEC4", 4),
            "MAT2" => ("MAT2", 4),
            "MAT3" => ("MAT3", 9),
            "MAT4" => ("MAT4", 16),
            other => {
                return Err(format!(
                    "{here}.type: '{}' is not a glTF accessor type",
                    shorten(other)
                ))
            }
        };
        let normalized = match value.get("normalized") {
            None => false,
            Some(v) => v.as_bool().ok_or_else(|| {
                format!(
                    "{here}.normalized: expected true or false, found {}",
                    describe(v)
                )
            })?,
        };
        let count = required_index(value, "count", &here)?;
        let accessor = Accessor {
            index,
            value,
            count,
            type_name,
            components,
            component,
            normalized,
        };
        if type_name != role.type_name() || !role.accepts(component, normalized, self.quantized) {
            let role_name = at.rsplit('.').next().unwrap_or(at);
            let mut problem = format!(
                "{at}: accessor {index} is {}, but {role_name} must be {} of {}",
                accessor.describe(),
                role.type_name(),
                role.allowed(self.quantized)
            );
            let type_fits = type_name == role.type_name();
            if type_fits && !self.quantized && role.accepts(component, normalized, true) {
                problem += " (integer attributes need KHR_mesh_quantization in extensionsUsed)";
            }
            return Err(problem);
        }
        Ok(accessor)
    }

    /// A buffer view's bytes and stride, checked against its buffer.
    fn view(&self, index: usize, at: &str) -> Result<(&[u8], Option<usize>), String> {
        let view = entry(self.buffer_views, index, "bufferViews", at)?;
        let here = format!("bufferViews[{index}]");
        let buffer_index = required_index(view, "buffer", &here)?;
        let buffer: &[u8] = match self.buffers.get(buffer_index) {
            Some(Buffer::Data(data)) => data,
            Some(Buffer::Missing(why)) => return Err(format!("{here}: {why}")),
            None => {
                return Err(out_of_range(
                    &format!("{here}.buffer"),
                    "buffer",
                    buffer_index,
                    self.buffers.len(),
                ))
            }
        };
        let offset = index_field(view, "byteOffset", &here)?.unwrap_or(0);
        let length = required_index(view, "byteLength", &here)?;
        let stride = index_field(view, "byteStride", &here)?;
        if stride == Some(0) {
            return Err(format!("{here}.byteStride: 0 is not a stride"));
        }
        match offset
            .checked_add(length)
            .and_then(|end| buffer.get(offset..end))
        {
            Some(bytes) => Ok((bytes, stride)),
            None => Err(format!(
                "{here}: bytes {offset}..{} run past the end of buffer {buffer_index} ({} bytes)",
                offset as u128 + length as u128,
                buffer.len()
            )),
        }
    }

    /// The elements of `accessor`, every one checked to lie inside its
    /// buffer view, with sparse substitutions applied. The caller has
    /// checked the count against the vertex or triangle limit, which bounds
    /// what a view-less (all zeros) or sparse accessor allocates.
    fn elements(&self, accessor: &Accessor) -> Result<Elements<'_>, String> {
        let here = format!("accessors[{}]", accessor.index);
        let size = accessor.element_bytes();
        let count = accessor.count;
        let mut elements = match index_field(accessor.value, "bufferView", &here)? {
            Some(v) => {
                let (bytes, stride) = self.view(v, &format!("{here}.bufferView"))?;
                let offset = index_field(accessor.value, "byteOffset", &here)?.unwrap_or(0);
                let stride = stride.unwrap_or(size);
                if stride < size {
                    return Err(format!(
                        "{here}: bufferViews[{v}].byteStride {stride} is less than its \
                         {size}-byte elements ({})",
                        accessor.describe()
                    ));
                }
                let needed = match count {
                    0 => Some(offset),
                    _ => (count - 1)
                        .checked_mul(stride)
                        .and_then(|n| n.checked_add(size))
                        .and_then(|n| n.checked_add(offset)),
                };
                match needed {
                    Some(n) if n <= bytes.len() => {}
                    _ => {
                        return Err(format!(
                            "{here}: {count} elements of {} from byte {offset}, {stride} apart, \
                             need {} bytes, but bufferViews[{v}] has {}",
                            accessor.describe(),
                            (count as u128).saturating_sub(1) * stride as u128
                                + size as u128
                                + offset as u128,
                            bytes.len()
                        ))
                    }
                }
                Elements::View {
                    bytes: &bytes[offset..],
                    stride,
                }
            }
            None => {
                if accessor.value.get("sparse").is_none() && count > 0 {
                    return Err(format!(
                        "{here}: no bufferView and no sparse data, so all {count} elements \
                         would be zero: nothing to draw"
                    ));
                }
                let bytes = count
                    .checked_mul(size)
                    .ok_or_else(|| format!("{here}: {count} elements overflow memory"))?;
                Elements::Packed(vec![0; bytes])
            }
        };
        if let Some(sparse) = accessor.value.get("sparse") {
            let packed =
                self.apply_sparse(accessor, &elements, sparse, &format!("{here}.sparse"))?;
            elements = Elements::Packed(packed);
        }
        Ok(elements)
    }

    /// The accessor's elements, packed, with the sparse ones replaced.
    fn apply_sparse(
        &self,
        accessor: &Accessor,
        base: &Elements,
        sparse: &Value,
        at: &str,
    ) -> Result<Vec<u8>, String> {
        expect_object(sparse, at)?;
        let size = accessor.element_bytes();
        let mut packed = match base {
            Elements::Packed(bytes) => bytes.clone(),
            Elements::View { .. } => {
                let mut bytes = Vec::with_capacity(accessor.count * size);
                for i in 0..accessor.count {
                    bytes.extend_from_slice(base.get(i, size));
                }
                bytes
            }
        };
        let count = required_index(sparse, "count", at)?;
        if count > accessor.count {
            return Err(format!(
                "{at}.count: {count} substitutions for an accessor of {} elements",
                accessor.count
            ));
        }
        let part = |key: &str, element: usize| -> Result<(&[u8], String), String> {
            let part_at = format!("{at}.{key}");
            let part = sparse
                .get(key)
                .ok_or_else(|| format!("{part_at}: missing (required)"))?;
            expect_object(part, &part_at)?;
            let v = required_index(part, "bufferView", &part_at)?;
            let (bytes, _) = self.view(v, &format!("{part_at}.bufferView"))?;
            let offset = index_field(part, "byteOffset", &part_at)?.unwrap_or(0);
            let needed = count
                .checked_mul(element)
                .and_then(|n| n.checked_add(offset));
            match needed.and_then(|end| bytes.get(offset..end)) {
                Some(slice) => Ok((slice, part_at)),
                None => Err(format!(
                    "{part_at}: {count} elements of {element} bytes from byte {offset} \
                     run past the end of bufferViews[{v}] ({} bytes)",
                    bytes.len()
                )),
            }
        };
        let indices_at = format!("{at}.indices");
        let indices_value = sparse
            .get("indices")
            .ok_or_else(|| format!("{indices_at}: missing (required)"))?;
        let component = required_index(indices_value, "componentType", &indices_at)? as u32;
        if ![5121, 5123, 5125].contains(&component) {
            return Err(format!(
                "{indices_at}.componentType: {component}, but sparse indices must be unsigned \
                 byte, short or int"
            ));
        }
        let (index_bytes, indices_at) = part("indices", component_bytes(component))?;
        let (values, _) = part("values", size)?;
        for k in 0..count {
            let target = read_index(index_bytes, k, component) as usize;
            let slot = target
                .checked_mul(size)
                .and_then(|start| packed.get_mut(start..start + size));
            let Some(slot) = slot else {
                return Err(format!(
                    "{indices_at}: index {target} past the accessor's {} elements",
                    accessor.count
                ));
            };
            slot.copy_from_slice(
                values
                    .get(k * size..(k + 1) * size)
                    .unwrap_or(&[0; 64][..size]),
            );
        }
        Ok(packed)
    }

    fn read_indices(&self, accessor: &Accessor) -> Result<Vec<u32>, String> {
        let elements = self.elements(accessor)?;
        let size = accessor.element_bytes();
        Ok((0..accessor.count)
            .map(|i| read_index(elements.get(i, size), 0, accessor.component))
            .collect())
    }

    /// Elements as floats: normalized integers mapped to 0..1 or -1..1 as
    /// the specification says (section 3.11), others converted as they are.
    fn read_floats<const N: usize>(&self, accessor: &Accessor) -> Result<Vec<[f32; N]>, String> {
        let elements = self.elements(accessor)?;
        let size = accessor.element_bytes();
        let width = component_bytes(accessor.component);
        let (component, normalized) = (accessor.component, accessor.normalized);
        Ok((0..accessor.count)
            .map(|i| {
                let element = elements.get(i, size);
                std::array::from_fn(|k| {
                    let bytes = element.get(k * width..(k + 1) * width).unwrap_or(&[]);
                    read_component(bytes, component, normalized)
                })
            })
            .collect())
    }

    /// The albedo and normal map of the first material, in primitive
    /// order, that has either; a note when the mesh uses several.
    fn textures_of(
        &self,
        used: &[Option<usize>],
        notes: &mut Notes,
    ) -> Result<(Option<Texture>, Option<Texture>), String> {
        // In first-use order; `seen` keeps this linear in the primitives.
        let mut seen = vec![false; self.materials.len() + 1];
        let mut distinct: Vec<Option<usize>> = Vec::new();
        for &m in used {
            let slot = m.unwrap_or(self.materials.len());
            if let Some(false) = seen.get(slot) {
                seen[slot] = true;
                distinct.push(m);
            }
        }
        let textured = |m: usize| {
            self.materials.get(m).is_some_and(|material| {
                albedo_info(material).is_some() || material.get("normalTexture").is_some()
            })
        };
        let Some(chosen) = distinct.iter().flatten().copied().find(|&m| textured(m)) else {
            return Ok((None, None));
        };
        let at = format!("materials[{chosen}]");
        let material = entry(
            self.materials,
            chosen,
            "materials",
            "a primitive's material",
        )?;
        let name = optional_str(material, "name", &at)?
            .map_or_else(|| at.clone(), |n| format!("'{}'", shorten(n)));
        if distinct.len() > 1 {
            notes.add(format!(
                "{} materials in use; the whole mesh takes the textures of {name}",
                distinct.len()
            ));
        }
        let albedo = match albedo_info(material) {
            Some((info, info_at, from_gloss)) => {
                let info_at = format!("{at}.{info_at}");
                if from_gloss {
                    notes.add(format!(
                        "{at} is specular-glossiness (KHR_materials_pbrSpecularGlossiness): \
                         its diffuse texture is used as the albedo"
                    ));
                }
                self.texture(info, &info_at, notes)?
            }
            None => None,
        };
        let normal_map = match material.get("normalTexture") {
            Some(info) => {
                let info_at = format!("{at}.normalTexture");
                let base_set = albedo_info(material)
                    .and_then(|(i, _, _)| as_index(i.get("texCoord")?))
                    .unwrap_or(0);
                let set = index_field(info, "texCoord", &info_at)?.unwrap_or(0);
                if set != base_set {
                    notes.add(format!(
                        "{info_at} uses TEXCOORD_{set}, the base colour TEXCOORD_{base_set}: \
                         the mesh carries only the latter, so the normal map is sampled with it"
                    ));
                }
                if info
                    .get("scale")
                    .and_then(Value::as_f64)
                    .is_some_and(|s| s != 1.0)
                {
                    notes.add(format!(
                        "{info_at}.scale ignored: the normals are used as painted"
                    ));
                }
                self.texture(info, &info_at, notes)?
            }
            None => None,
        };
        Ok((albedo, normal_map))
    }

    /// The image a textureInfo names, or None (noted) when the texture has
    /// no PNG or JPEG source.
    fn texture(
        &self,
        info: &Value,
        at: &str,
        notes: &mut Notes,
    ) -> Result<Option<Texture>, String> {
        expect_object(info, at)?;
        let t = required_index(info, "index", at)?;
        let texture = entry(self.textures, t, "textures", &format!("{at}.index"))?;
        let texture_at = format!("textures[{t}]");
        if info
            .get("extensions")
            .is_some_and(|e| e.get("KHR_texture_transform").is_some())
        {
            notes.add(format!("{at}: KHR_texture_transform ignored"));
        }
        let Some(source) = index_field(texture, "source", &texture_at)? else {
            let only = texture.get("extensions").and_then(|e| {
                [
                    ("EXT_texture_webp", "WebP"),
                    ("KHR_texture_basisu", "KTX2"),
                    ("MSFT_texture_dds", "DDS"),
                    ("EXT_texture_avif", "AVIF"),
                ]
                .into_iter()
                .find(|(name, _)| e.get(name).is_some())
            });
            notes.add(match only {
                Some((name, kind)) => format!(
                    "{texture_at} has only a {kind} image ({name}), which is not read: ignored"
                ),
                None => format!("{texture_at} has no source image: ignored"),
            });
            return Ok(None);
        };
        let image = entry(
            self.images,
            source,
            "images",
            &format!("{texture_at}.source"),
        )?;
        let image_at = format!("images[{source}]");
        let name = optional_str(image, "name", &image_at)?
            .map(str::to_owned)
            .unwrap_or_else(|| image_at.clone());
        let uri = optional_str(image, "uri", &image_at)?;
        let view = index_field(image, "bufferView", &image_at)?;
        if let (Some(_), Some(_)) = (uri, view) {
            notes.add(format!(
                "{image_at} has both a uri and a bufferView: the bufferView is used"
            ));
        }
        if let Some(v) = view {
            let (bytes, _) = self.view(v, &format!("{image_at}.bufferView"))?;
            let mime = match optional_str(image, "mimeType", &image_at)? {
                Some(mime) => mime.to_owned(),
                None => {
                    let guess = sniff_image(bytes);
                    notes.add(format!(
                        "{image_at} has no mimeType (required with a bufferView): {guess} by its first bytes"
                    ));
                    guess.to_owned()
                }
            };
            return Ok(Some(Texture::Embedded {
                bytes: bytes.to_vec(),
                mime,
                name,
            }));
        }
        let Some(uri) = uri else {
            return Err(format!("{image_at}: neither a uri nor a bufferView"));
        };
        match data_uri(uri) {
            Some(decoded) => {
                let (mime, bytes) = decoded.map_err(|e| format!("{image_at}.uri: {e}"))?;
                Ok(Some(Texture::Embedded { bytes, mime, name }))
            }
            None => Ok(Some(Texture::External(uri.to_owned()))),
        }
    }
}

/// The texture a material gives its base colour: the metallic-roughness
/// base colour, else a specular-glossiness diffuse texture (true).
fn albedo_info(material: &Value) -> Option<(&Value, &'static str, bool)> {
    if let Some(info) = material
        .get("pbrMetallicRoughness")
        .and_then(|p| p.get("baseColorTexture"))
    {
        return Some((info, "pbrMetallicRoughness.baseColorTexture", false));
    }
    material
        .get("extensions")
        .and_then(|e| e.get("KHR_materials_pbrSpecularGlossiness"))
        .and_then(|p| p.get("diffuseTexture"))
        .map(|info| {
            (
                info,
                "extensions.KHR_materials_pbrSpecularGlossiness.diffuseTexture",
                true,
            )
        })
}

fn sniff_image(bytes: &[u8]) -> &'static str {
    if bytes.starts_with(b"\x89PNG") {
        "image/png"
    } else if bytes.starts_with(b"\xFF\xD8\xFF") {
        "image/jpeg"
    } else {
        "application/octet-stream"
    }
}

/// Index `k` of a tight array of `component`-typed unsigned integers.
fn read_index(bytes: &[u8], k: usize, component: u32) -> u32 {
    let width = component_bytes(component);
    let Some(b) = bytes.get(k * width..(k + 1) * width) else {
        return u32::MAX;
    };
    match b {
        [x] => u32::from(*x),
        [x, y] => u32::from(u16::from_le_bytes([*x, *y])),
        [x, y, z, w] => u32::from_le_bytes([*x, *y, *z, *w]),
        _ => u32::MAX,
    }
}

/// One component as f32; `bytes` is exactly one component wide (NaN if not,
/// which cannot happen once the accessor's bounds are checked). Normalized
/// integers by the int-to-float table of KHR_mesh_quantization ("Encoding
/// quantized data"), which the core specification uses too.
fn read_component(bytes: &[u8], component: u32, normalized: bool) -> f32 {
    let (x, full_scale) = match (component, bytes) {
        (5120, [b]) => (f32::from(*b as i8), 127.0),
        (5121, [b]) => (f32::from(*b), 255.0),
        (5122, [a, b]) => (f32::from(i16::from_le_bytes([*a, *b])), 32767.0),
        (5123, [a, b]) => (f32::from(u16::from_le_bytes([*a, *b])), 65535.0),
        (FLOAT, [a, b, c, d]) => return f32::from_le_bytes([*a, *b, *c, *d]),
        _ => return f32::NAN,
    };
    if normalized {
        (x / full_scale).max(-1.0)
    } else {
        x
    }
}

/// Triangle corners of a list (mode 4), strip (5) or fan (6), in the
/// order the glTF specification gives (section 3.7.2.1), which keeps every
/// triangle of a strip or fan wound like its first.
fn triangulate(mode: usize, indices: &[u32], at: &str, notes: &mut Notes) -> Vec<u32> {
    let n = indices.len();
    match mode {
        4 => {
            if !n.is_multiple_of(3) {
                notes.add(format!(
                    "{at}: {} trailing indices do not make a triangle: ignored",
                    n % 3
                ));
            }
            indices[..n - n % 3].to_vec()
        }
        5 => (0..n.saturating_sub(2))
            .flat_map(|i| {
                let odd = i % 2;
                [indices[i], indices[i + 1 + odd], indices[i + 2 - odd]]
            })
            .collect(),
        _ => (0..n.saturating_sub(2))
            .flat_map(|i| [indices[i + 1], indices[i + 2], indices[0]])
            .collect(),
    }
}

/// The matrix taking normals with `world`: the inverse transpose of its
/// upper 3x3, up to a positive factor (normals are normalised after). Built
/// from cofactors, so a singular (flattening) transform gives zero normals
/// rather than NaN.
fn normal_matrix(world: &Mat4) -> Mat3 {
    let m = Mat3::from_mat4(*world);
    let cofactors = Mat3::from_cols(
        m.y_axis.cross(m.z_axis),
        m.z_axis.cross(m.x_axis),
        m.x_axis.cross(m.y_axis),
    );
    if m.determinant() < 0.0 {
        -cofactors
    } else {
        cofactors
    }
}

fn component_bytes(component: u32) -> usize {
    match component {
        5120 | 5121 => 1,
        5122 | 5123 => 2,
        _ => 4,
    }
}

fn component_name(component: u32) -> &'static str {
    match component {
        5120 => "byte",
        5121 => "unsigned byte",
        5122 => "short",
        5123 => "unsigned short",
        5125 => "unsigned int",
        _ => "float",
    }
}

fn chunk_name(kind: u32) -> String {
    match kind {
        CHUNK_JSON => "JSON".to_owned(),
        CHUNK_BIN => "BIN".to_owned(),
        _ => format!("type {kind:#010x}"),
    }
}

/// Little-endian u32 at `at`; the caller checked there are 4 bytes.
fn read_u32(bytes: &[u8], at: usize) -> u32 {
    let mut word = [0u8; 4];
    if let Some(b) = bytes.get(at..at + 4) {
        word.copy_from_slice(b);
    }
    u32::from_le_bytes(word)
}

fn show_bytes(bytes: &[u8]) -> String {
    if bytes.iter().all(|b| b.is_ascii_graphic()) {
        format!("'{}'", String::from_utf8_lossy(bytes))
    } else {
        let hex: Vec<String> = bytes.iter().map(|b| format!("{b:02x}")).collect();
        hex.join(" ")
    }
}

/// A string from the file, cut to a length that fits on one line of a
/// message, control characters escaped.
fn shorten(text: &str) -> String {
    const SHOWN_CHARS: usize = 60;
    let mut shown: String = text
        .chars()
        .take(SHOWN_CHARS)
        .collect::<String>()
        .escape_debug()
        .to_string();
    if text.chars().nth(SHOWN_CHARS).is_some() {
        shown += "...";
    }
    shown
}

// JSON field helpers. `at` is where the object is, as a path into the
// document (`meshes[0].primitives[1]`), so every message says where.

fn join(at: &str, key: &str) -> String {
    if at.is_empty() {
        key.to_owned()
    } else {
        format!("{at}.{key}")
    }
}

/// A value for a message: numbers and short strings as they are.
fn describe(v: &Value) -> String {
    match v {
        Value::Number(x) => format!("{x}"),
        Value::String(s) => format!("the string \"{}\"", shorten(s)),
        Value::Bool(b) => format!("{b}"),
        other => other.kind().to_owned(),
    }
}

fn as_index(v: &Value) -> Option<usize> {
    // Integers above 2^53 are not exact in a double; none is a real index.
    const EXACT: f64 = 9_007_199_254_740_992.0;
    let x = v.as_f64()?;
    if x >= 0.0 && x.fract() == 0.0 && x <= EXACT {
        usize::try_from(x as u64).ok()
    } else {
        None
    }
}

fn expect_object(v: &Value, at: &str) -> Result<(), String> {
    match v {
        Value::Object(_) => Ok(()),
        other => Err(format!(
            "{at}: expected an object, found {}",
            describe(other)
        )),
    }
}

fn index_field(obj: &Value, key: &str, at: &str) -> Result<Option<usize>, String> {
    match obj.get(key) {
        None => Ok(None),
        Some(v) => as_index(v).map(Some).ok_or_else(|| {
            format!(
                "{}: expected a non-negative integer, found {}",
                join(at, key),
                describe(v)
            )
        }),
    }
}

fn required_index(obj: &Value, key: &str, at: &str) -> Result<usize, String> {
    index_field(obj, key, at)?.ok_or_else(|| format!("{}: missing (required)", join(at, key)))
}

fn optional_str<'v>(obj: &'v Value, key: &str, at: &str) -> Result<Option<&'v str>, String> {
    match obj.get(key) {
        None => Ok(None),
        Some(Value::String(s)) => Ok(Some(s)),
        Some(v) => Err(format!(
            "{}: expected a string, found {}",
            join(at, key),
            describe(v)
        )),
    }
}

fn required_str<'v>(obj: &'v Value, key: &str, at: &str) -> Result<&'v str, String> {
    optional_str(obj, key, at)?.ok_or_else(|| format!("{}: missing (required)", join(at, key)))
}

/// An array member, empty when absent.
fn array_field<'v>(obj: &'v Value, key: &str, at: &str) -> Result<&'v [Value], String> {
    match obj.get(key) {
        None => Ok(&[]),
        Some(Value::Array(items)) => Ok(items),
        Some(v) => Err(format!(
            "{}: expected an array, found {}",
            join(at, key),
            describe(v)
        )),
    }
}

/// Entry `i` of the top-level array `what`, referred to at `at`.
fn entry<'v>(items: &'v [Value], i: usize, what: &str, at: &str) -> Result<&'v Value, String> {
    let singular = what.trim_end_matches('s');
    let value = items
        .get(i)
        .ok_or_else(|| out_of_range(at, singular, i, items.len()))?;
    expect_object(value, &format!("{what}[{i}]"))?;
    Ok(value)
}

fn out_of_range(at: &str, singular: &str, i: usize, len: usize) -> String {
    let has = match len {
        0 => format!("the file has no {singular}s"),
        1 => format!("the file has 1 {singular}"),
        n => format!("the file has {n} {singular}s"),
    };
    format!("{at}: {singular} {i} out of range ({has})")
}

fn floats_vec(v: &Value, at: &str) -> Result<Vec<f32>, String> {
    let items = v
        .as_array()
        .ok_or_else(|| format!("{at}: expected an array of numbers, found {}", describe(v)))?;
    items
        .iter()
        .map(|item| {
            item.as_f64()
                .map(|x| x as f32)
                .filter(|x| x.is_finite())
                .ok_or_else(|| format!("{at}: expected finite numbers, found {}", describe(item)))
        })
        .collect()
}

fn fixed<const N: usize>(values: Vec<f32>, at: &str) -> Result<[f32; N], String> {
    let len = values.len();
    values
        .try_into()
        .map_err(|_| format!("{at}: expected {N} numbers, found {len}"))
}

fn floats<const N: usize>(v: &Value, at: &str) -> Result<[f32; N], String> {
    fixed::<N>(floats_vec(v, at)?, at)
}
