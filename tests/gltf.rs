//! The glTF reader on crafted files (one per error it words, and the
//! features it reads) and on the Lee Perry-Smith GLB; then the whole
//! `--head` path for glTF, from the disk and from memory.

mod common;

use std::path::{Path, PathBuf};

use common::gltf::*;
use skin_sample::assets::import::files::Table;
use skin_sample::assets::import::gltf::{
    decode_base64, parse_glb, parse_glb_with, parse_gltf_json, read_gltf, uri_to_path, GltfHead,
    Limits, Texture,
};
use skin_sample::assets::load::{user_head, user_head_from, HeadFiles};
use skin_sample::util::clock::Clock;
use skin_sample::util::phases::Phases;

fn glb_error(json: &str) -> String {
    let e = parse_glb(&glb(json, Some(&quad_bin())), None).expect_err("should fail");
    assert!(!e.contains('\n'), "one line: {e}");
    e
}

fn assert_error(e: &str, words: &str) {
    // Shown with --nocapture: NOTES.md lists these lines.
    println!("error line: {e}");
    assert!(e.contains(words), "expected '{words}' in: {e}");
    assert!(!e.contains('\n'), "one line: {e}");
}

fn quad_edit(from: &str, to: &str) -> String {
    edit(&quad_json(), from, to)
}

#[test]
fn the_quad_reads_with_its_textures() {
    let head = parse_glb(&quad_glb(), None).unwrap();
    assert_eq!(head.positions, QUAD_POSITIONS.to_vec());
    assert_eq!(head.normals, Some(vec![[0.0, 0.0, 1.0]; 4]));
    // OBJ convention: the bottom corners are at v = 0.
    assert_eq!(
        head.uvs,
        Some(vec![[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
    );
    assert_eq!(head.indices, vec![0, 1, 2, 0, 2, 3]);
    assert_eq!(
        head.albedo,
        Some(Texture::External("albedo%20map.png".to_owned()))
    );
    assert_eq!(
        head.normal_map,
        Some(Texture::Embedded {
            bytes: PNG_SIGNATURE.to_vec(),
            mime: "image/png".to_owned(),
            name: "normal".to_owned()
        })
    );
    assert!(head.notes.is_empty(), "{:?}", head.notes);
    // The caller resolves the external image; the URI is percent-encoded.
    let path = uri_to_path(Path::new("heads"), "albedo%20map.png").unwrap();
    assert_eq!(path, Path::new("heads/albedo map.png"));
}

// Errors, in the order NOTES.md lists them.

#[test]
fn a_truncated_glb_is_an_error() {
    let file = quad_glb();
    let e = parse_glb(&file[..file.len() - 10], None).unwrap_err();
    assert_error(
        &e,
        &format!(
            "truncated: the GLB header says {} bytes, the file has {}",
            file.len(),
            file.len() - 10
        ),
    );
    let e = parse_glb(&file[..7], None).unwrap_err();
    assert_error(
        &e,
        "truncated: 7 bytes, shorter than the 12-byte GLB header",
    );
    // Cut inside a chunk header, with the total length fixed to match.
    let mut cut = file[..16].to_vec();
    cut[8..12].copy_from_slice(&16u32.to_le_bytes());
    let e = parse_glb(&cut, None).unwrap_err();
    assert_error(
        &e,
        "truncated: 4 bytes at byte 12 are too few for a chunk header",
    );
}

#[test]
fn a_wrong_magic_or_version_is_an_error() {
    let mut file = quad_glb();
    file[0] = b'g';
    file[1] = b'l';
    file[2] = b'T';
    file[3] = b'X';
    assert_error(
        &parse_glb(&file, None).unwrap_err(),
        "not a GLB file: it starts with 'glTX', not the magic 'glTF'",
    );
    let mut file = quad_glb();
    file[4] = 1;
    assert_error(
        &parse_glb(&file, None).unwrap_err(),
        "GLB version 1: only version 2 (glTF 2.0) is read",
    );
    let e = skin_sample::assets::import::gltf::parse_with(
        b"\x89PNG\r\n",
        &|_| Err(String::new()),
        &Limits::DEFAULT,
    )
    .unwrap_err();
    assert_error(&e, "not a glTF file");
}

#[test]
fn a_chunk_past_the_end_is_an_error() {
    let mut file = quad_glb();
    file[12..16].copy_from_slice(&100_000u32.to_le_bytes());
    assert_error(
        &parse_glb(&file, None).unwrap_err(),
        &format!(
            "chunk 0 (JSON) at byte 12 claims 100000 bytes, but only {} follow",
            file.len() - 20
        ),
    );
    // The BIN chunk's length: where it starts depends on the JSON's length.
    let mut file = quad_glb();
    let json_len = u32::from_le_bytes(file[12..16].try_into().unwrap()) as usize;
    let bin_at = 20 + json_len;
    file[bin_at..bin_at + 4].copy_from_slice(&u32::MAX.to_le_bytes());
    assert_error(
        &parse_glb(&file, None).unwrap_err(),
        &format!("chunk 1 (BIN) at byte {bin_at} claims 4294967295 bytes"),
    );
    // A first chunk that is not JSON.
    let mut file = quad_glb();
    file[16..20].copy_from_slice(b"BIN\0");
    assert_error(
        &parse_glb(&file, None).unwrap_err(),
        "the first chunk is BIN, not JSON",
    );
}

#[test]
fn a_buffer_shorter_than_its_byte_length_is_an_error() {
    let json = quad_edit("\"byteLength\": 148", "\"byteLength\": 400");
    assert_error(
        &glb_error(&json),
        "buffers[0]: byteLength is 400, but the GLB's BIN chunk holds 148 bytes",
    );
    let e = parse_glb(&glb(&quad_json(), None), None).unwrap_err();
    assert_error(
        &e,
        "buffers[0] has no uri, and there is no GLB BIN chunk to hold it",
    );
}

#[test]
fn a_buffer_view_past_its_buffer_is_an_error() {
    let json = quad_edit(
        "\"byteOffset\": 48, \"byteLength\": 48",
        "\"byteOffset\": 120, \"byteLength\": 48",
    );
    assert_error(
        &glb_error(&json),
        "bufferViews[1]: bytes 120..168 run past the end of buffer 0 (148 bytes)",
    );
    // An offset near 2^53 must not wrap around.
    let json = quad_edit("\"byteOffset\": 48,", "\"byteOffset\": 9007199254740000,");
    assert_error(
        &glb_error(&json),
        "bufferViews[1]: bytes 9007199254740000..",
    );
}

#[test]
fn an_accessor_past_its_view_is_an_error() {
    let json = quad_edit(
        "{\"bufferView\": 1, \"componentType\": 5126, \"count\": 4,",
        "{\"bufferView\": 1, \"byteOffset\": 4, \"componentType\": 5126, \"count\": 4,",
    );
    assert_error(
        &glb_error(&json),
        "accessors[1]: 4 elements of VEC3 of float from byte 4, 12 apart, need 52 bytes, \
         but bufferViews[1] has 48",
    );
    let json = quad_edit(
        "{\"buffer\": 0, \"byteOffset\": 48, \"byteLength\": 48}",
        "{\"buffer\": 0, \"byteOffset\": 48, \"byteLength\": 48, \"byteStride\": 16}",
    );
    assert_error(
        &glb_error(&json),
        "need 60 bytes, but bufferViews[1] has 48",
    );
    let json = quad_edit(
        "{\"buffer\": 0, \"byteOffset\": 48, \"byteLength\": 48}",
        "{\"buffer\": 0, \"byteOffset\": 48, \"byteLength\": 48, \"byteStride\": 8}",
    );
    assert_error(
        &glb_error(&json),
        "accessors[1]: bufferViews[1].byteStride 8 is less than its 12-byte elements",
    );
}

#[test]
fn count_times_stride_overflow_is_an_error_not_a_wrap() {
    // Limits opened up so that only the arithmetic stands in the way.
    let limits = Limits {
        max_vertices: usize::MAX,
        max_triangles: usize::MAX,
        ..Limits::DEFAULT
    };
    let json = quad_json()
        .replace("\"count\": 4,", "\"count\": 4000000000,")
        .replace(
            "{\"buffer\": 0, \"byteOffset\": 0, \"byteLength\": 48}",
            "{\"buffer\": 0, \"byteOffset\": 0, \"byteLength\": 48, \"byteStride\": 1099511627776}",
        );
    let json = edit(&json, "\"indices\": 3, ", "");
    let file = glb(&json, Some(&quad_bin()));
    let e = parse_glb_with(&file, &|_| Err(String::new()), &limits).unwrap_err();
    assert_error(
        &e,
        "accessors[0]: 4000000000 elements of VEC3 of float from byte 0, 1099511627776 apart",
    );
}

#[test]
fn an_accessor_of_the_wrong_type_is_an_error() {
    let json = quad_edit(
        "{\"bufferView\": 0, \"componentType\": 5126, \"count\": 4, \"type\": \"VEC3\"}",
        "{\"bufferView\": 0, \"componentType\": 5126, \"count\": 4, \"type\": \"VEC2\"}",
    );
    assert_error(
        &glb_error(&json),
        "meshes[0].primitives[0].attributes.POSITION: accessor 0 is VEC2 of float, \
         but POSITION must be VEC3 of float",
    );
    let json = quad_edit(
        "{\"bufferView\": 0, \"componentType\": 5126",
        "{\"bufferView\": 0, \"componentType\": 5123",
    );
    assert_error(
        &glb_error(&json),
        "accessor 0 is VEC3 of unsigned short, but POSITION must be VEC3 of float \
         (integer attributes need KHR_mesh_quantization in extensionsUsed)",
    );
    let json = quad_edit("\"componentType\": 5123", "\"componentType\": 5126");
    assert_error(
        &glb_error(&json),
        "meshes[0].primitives[0].indices: accessor 3 is SCALAR of float, \
         but indices must be SCALAR of unsigned byte, short or int",
    );
    let json = quad_edit("\"componentType\": 5123", "\"componentType\": 5124");
    assert_error(
        &glb_error(&json),
        "accessors[3].componentType: 5124 is not a glTF component type",
    );
}

#[test]
fn an_index_out_of_range_is_an_error() {
    let mut bin = quad_bin();
    bin[130..132].copy_from_slice(&4u16.to_le_bytes());
    let e = parse_glb(&glb(&quad_json(), Some(&bin)), None).unwrap_err();
    assert_error(
        &e,
        "meshes[0].primitives[0].indices: index 4 out of range: POSITION has 4 vertices",
    );
    let json = quad_edit("\"POSITION\": 0", "\"POSITION\": 7");
    assert_error(
        &glb_error(&json),
        "meshes[0].primitives[0].attributes.POSITION: accessor 7 out of range \
         (the file has 4 accessors)",
    );
    let json = quad_edit("\"nodes\": [0]", "\"nodes\": [3]");
    assert_error(
        &glb_error(&json),
        "scenes[0].nodes[0]: node 3 out of range (the file has 1 node)",
    );
}

#[test]
fn texture_references_out_of_range_are_errors() {
    let json = quad_edit("[{\"source\": 0}", "[{\"source\": 5}");
    assert_error(
        &glb_error(&json),
        "textures[0].source: image 5 out of range (the file has 2 images)",
    );
    let json = quad_edit(
        "\"normalTexture\": {\"index\": 1}",
        "\"normalTexture\": {\"index\": 2}",
    );
    assert_error(
        &glb_error(&json),
        "materials[0].normalTexture.index: texture 2 out of range (the file has 2 textures)",
    );
    let json = quad_edit(
        "{\"buffer\": 0, \"byteOffset\": 140, \"byteLength\": 8}",
        "{\"buffer\": 0, \"byteOffset\": 140, \"byteLength\": 9}",
    );
    assert_error(
        &glb_error(&json),
        "bufferViews[4]: bytes 140..149 run past the end of buffer 0 (148 bytes)",
    );
}

#[test]
fn a_missing_texture_file_is_for_the_caller() {
    // The reader names the image; whether it exists is the caller's to say,
    // since on the web the page fetches it.
    let head = parse_glb(&quad_glb(), Some(Path::new("/nonexistent"))).unwrap();
    let Some(Texture::External(uri)) = head.albedo else {
        panic!("an external albedo")
    };
    assert!(!uri_to_path(Path::new("/nonexistent"), &uri)
        .unwrap()
        .exists());
}

#[test]
fn no_triangles_is_an_error() {
    let json = quad_edit("\"indices\": 3,", "\"indices\": 3, \"mode\": 0,");
    assert_error(
        &glb_error(&json),
        "no triangles in any mesh primitive: meshes[0].primitives[0]: points: skipped",
    );
    let json = quad_edit(
        "\"nodes\": [{\"mesh\": 0, \"name\": \"quad\"}]",
        "\"nodes\": [{}]",
    );
    assert_error(
        &glb_error(&json),
        "no triangles in any mesh primitive: the scene has no node with a mesh",
    );
}

#[test]
fn invalid_json_is_an_error_with_its_offset() {
    let json = quad_edit("\"scene\": 0,", "\"scene\": 0,,");
    let offset = json.find(",,").unwrap() + 1;
    let e = glb_error(&json);
    assert_error(
        &e,
        &format!(
            "JSON chunk: invalid JSON at byte {offset}: expected a member name in double \
             quotes, found ',' (byte {} of the file)",
            offset + 20
        ),
    );
    let e = parse_gltf_json(json.as_bytes(), None).unwrap_err();
    assert_error(
        &e,
        &format!("invalid JSON at byte {offset}: expected a member name"),
    );
    let e = parse_gltf_json(b"[1, 2]", None).unwrap_err();
    assert_error(&e, "the JSON is an array, not a glTF object");
}

#[test]
fn missing_required_fields_are_errors() {
    for (from, to, words) in [
        (
            "\"asset\": {\"version\": \"2.0\", \"generator\": \"skin-sample tests\"},",
            "",
            "asset: missing (required): is this a glTF 2.0 file?",
        ),
        (
            "\"version\": \"2.0\"",
            "\"version\": \"1.0\"",
            "asset.version is '1.0': only glTF 2.0 is read",
        ),
        (
            "\"version\": \"2.0\"",
            "\"minVersion\": \"2.0\"",
            "asset.version: missing (required)",
        ),
        (
            "\"componentType\": 5123, ",
            "",
            "accessors[3].componentType: missing (required)",
        ),
        (
            "\"count\": 6, ",
            "",
            "accessors[3].count: missing (required)",
        ),
        (
            "\"type\": \"SCALAR\"",
            "\"type\": \"SCALAR\", \"count\": -1",
            "accessors[3].count: expected a non-negative integer, found -1",
        ),
        (
            "\"byteLength\": 148",
            "\"byteLength\": \"148\"",
            "buffers[0].byteLength: expected a non-negative integer, found the string \"148\"",
        ),
        (
            "{\"buffer\": 0, \"byteOffset\": 0, \"byteLength\": 48}",
            "{\"byteOffset\": 0, \"byteLength\": 48}",
            "bufferViews[0].buffer: missing (required)",
        ),
        (
            "\"attributes\": {\"POSITION\": 0, \"NORMAL\": 1, \"TEXCOORD_0\": 2},",
            "",
            "meshes[0].primitives[0].attributes: missing (required)",
        ),
        (
            "{\"primitives\": [{",
            "{\"p\": [{",
            "meshes[0].primitives: missing (required)",
        ),
        (
            "\"baseColorTexture\": {\"index\": 0}",
            "\"baseColorTexture\": {}",
            "materials[0].pbrMetallicRoughness.baseColorTexture.index: missing (required)",
        ),
        (
            "{\"uri\": \"albedo%20map.png\"}",
            "{\"name\": \"x\"}",
            "images[0]: neither a uri nor a bufferView",
        ),
    ] {
        let json = quad_edit(from, to);
        assert_error(&glb_error(&json), words);
    }
}

#[test]
fn mesh_compression_is_refused_by_name() {
    for (name, what) in [
        ("KHR_draco_mesh_compression", "Draco-compressed meshes"),
        (
            "EXT_meshopt_compression",
            "meshoptimizer-compressed buffers",
        ),
    ] {
        let json = quad_edit(
            "\"scene\": 0,",
            &format!("\"scene\": 0, \"extensionsUsed\": [\"{name}\"], \"extensionsRequired\": [\"{name}\"],"),
        );
        assert_error(
            &glb_error(&json),
            &format!("needs {name} ({what}), which this reader does not decode"),
        );
    }
    // Draco used but not required: fine while the accessors have data; a
    // primitive whose POSITION has none is refused by name.
    let json = quad_edit(
        "\"indices\": 3,",
        "\"indices\": 3, \"extensions\": {\"KHR_draco_mesh_compression\": {}},",
    );
    assert!(parse_glb(&glb(&json, Some(&quad_bin())), None).is_ok());
    let json = edit(
        &json,
        "{\"bufferView\": 0, \"componentType\": 5126",
        "{\"componentType\": 5126",
    );
    assert_error(
        &glb_error(&json),
        "meshes[0].primitives[0] is stored with KHR_draco_mesh_compression",
    );
    // Another required extension is read past, with a note.
    let json = quad_edit(
        "\"scene\": 0,",
        "\"scene\": 0, \"extensionsRequired\": [\"KHR_materials_unlit\"],",
    );
    let head = parse_glb(&glb(&json, Some(&quad_bin())), None).unwrap();
    assert!(
        head.notes[0].contains("requires extension KHR_materials_unlit"),
        "{:?}",
        head.notes
    );
}

#[test]
fn over_the_limits_is_an_error() {
    let d = Limits::DEFAULT;
    for (limits, expected) in [
        (
            Limits {
                max_vertices: 3,
                ..d
            },
            "meshes[0].primitives[0]: 4 vertices in all, over the limit of 3",
        ),
        (
            Limits {
                max_triangles: 1,
                ..d
            },
            "meshes[0].primitives[0].indices: 6 indices in all, over the limit of 1 triangles",
        ),
        (
            Limits {
                max_buffer_bytes: 100,
                ..d
            },
            "buffers[0]: the buffers add up to more than 100 bytes, over the limit",
        ),
    ] {
        let e = parse_glb_with(&quad_glb(), &|_| Err(String::new()), &limits).unwrap_err();
        assert_error(&e, expected);
    }
    // The quad drawn by three nodes passes a limit of 8 vertices at the third.
    let json = quad_edit(
        "\"nodes\": [{\"mesh\": 0, \"name\": \"quad\"}]",
        "\"nodes\": [{\"mesh\": 0}, {\"mesh\": 0}, {\"mesh\": 0}]",
    );
    let json = edit(&json, "\"nodes\": [0]", "\"nodes\": [0, 1, 2]");
    let limits = Limits {
        max_vertices: 8,
        ..Limits::DEFAULT
    };
    let e = parse_glb_with(
        &glb(&json, Some(&quad_bin())),
        &|_| Err(String::new()),
        &limits,
    )
    .unwrap_err();
    assert_error(
        &e,
        "meshes[0].primitives[0]: 12 vertices in all, over the limit of 8",
    );
}

#[test]
fn a_node_reached_twice_is_an_error() {
    let json = quad_edit(
        "\"nodes\": [{\"mesh\": 0, \"name\": \"quad\"}]",
        "\"nodes\": [{\"mesh\": 0, \"children\": [1]}, {\"children\": [0]}]",
    );
    assert_error(
        &glb_error(&json),
        "nodes[0] is reached twice from the scene (by nodes[1].children[0])",
    );
}

// What it reads.

/// The quad's document with its primitive's `mode` and index list replaced.
fn quad_with_indices(mode: u32, indices: &[u16]) -> GltfHead {
    // Up to six indices fit where the quad's are, so no offset moves.
    assert!(indices.len() <= 6);
    let mut bin = quad_bin();
    let mut slot = [0u8; 12];
    for (k, i) in indices.iter().enumerate() {
        slot[2 * k..2 * k + 2].copy_from_slice(&i.to_le_bytes());
    }
    bin[128..140].copy_from_slice(&slot);
    let json = quad_edit(
        "\"indices\": 3,",
        &format!("\"indices\": 3, \"mode\": {mode},"),
    );
    let json = edit(
        &json,
        "\"count\": 6",
        &format!("\"count\": {}", indices.len()),
    );
    parse_glb(&glb(&json, Some(&bin)), None).unwrap()
}

#[test]
fn strips_and_fans_become_triangle_lists() {
    // A strip 0 1 3 2 is the quad: (0 1 3) and, odd so reversed, (1 2 3).
    let strip = quad_with_indices(5, &[0, 1, 3, 2]);
    assert_eq!(strip.indices, vec![0, 1, 3, 1, 2, 3]);
    let fan = quad_with_indices(6, &[0, 1, 2, 3]);
    assert_eq!(fan.indices, vec![1, 2, 0, 2, 3, 0]);
    // Every triangle faces +Z, as the list does.
    for head in [&strip, &fan] {
        for t in head.indices.chunks(3) {
            let [a, b, c] =
                [t[0], t[1], t[2]].map(|i| glam::Vec3::from(head.positions[i as usize]));
            assert!((b - a).cross(c - a).z > 0.0, "{t:?}");
        }
    }
}

#[test]
fn lines_are_skipped_with_a_note_when_triangles_remain() {
    let json = quad_edit(
        "\"indices\": 3, \"material\": 0}]",
        "\"indices\": 3, \"material\": 0}, {\"attributes\": {\"POSITION\": 0}, \"mode\": 1}, {\"attributes\": {\"POSITION\": 0}, \"mode\": 3}]",
    );
    let head = parse_glb(&glb(&json, Some(&quad_bin())), None).unwrap();
    assert_eq!(head.indices.len(), 6);
    assert!(
        head.notes.contains(
            &"2 primitives skipped, lines (the first: meshes[0].primitives[1])".to_owned()
        ),
        "{:?}",
        head.notes
    );
}

#[test]
fn no_indices_means_sequential() {
    let json = quad_edit("\"indices\": 3, ", "");
    let head = parse_glb(&glb(&json, Some(&quad_bin())), None).unwrap();
    // Four vertices as a list: one triangle and one index left over.
    assert_eq!(head.indices, vec![0, 1, 2]);
    assert!(
        head.notes.iter().any(|n| n.contains("1 trailing indices")),
        "{:?}",
        head.notes
    );
}

#[test]
fn the_hierarchy_transforms_positions_and_normals() {
    // Parent: translate (10, 0, 0); child: scale (2, 1, 1) then a quarter
    // turn about Y. The child's world matrix is T * R * S.
    let json = quad_edit(
        "\"nodes\": [{\"mesh\": 0, \"name\": \"quad\"}]",
        "\"nodes\": [{\"translation\": [10, 0, 0], \"children\": [1]}, \
          {\"mesh\": 0, \"scale\": [2, 1, 1], \"rotation\": [0, 0.70710678, 0, 0.70710678]}]",
    );
    let head = parse_glb(&glb(&json, Some(&quad_bin())), None).unwrap();
    let expected = [
        [10.0, 0.0, 0.0],
        [10.0, 0.0, -2.0],
        [10.0, 1.0, -2.0],
        [10.0, 1.0, 0.0],
    ];
    for (p, e) in head.positions.iter().zip(expected) {
        for k in 0..3 {
            assert!((p[k] - e[k]).abs() < 1e-5, "{p:?} vs {e:?}");
        }
    }
    // The +Z normal turns to +X; the scale along X does not tilt it.
    let n = head.normals.unwrap()[0];
    assert!(
        (n[0] - 1.0).abs() < 1e-6 && n[1].abs() < 1e-6 && n[2].abs() < 1e-6,
        "{n:?}"
    );
    assert_eq!(head.indices, vec![0, 1, 2, 0, 2, 3]);

    // A shear-free non-uniform scale: a 45-degree normal in a mesh squashed
    // in X leans towards X (inverse transpose), not away from it.
    let matrix = "\"matrix\": [0.5,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,0,1]";
    let json = quad_edit(
        "{\"mesh\": 0, \"name\": \"quad\"}",
        &format!("{{\"mesh\": 0, {matrix}}}"),
    );
    let mut bin = quad_bin();
    let tilted = [
        std::f32::consts::FRAC_1_SQRT_2,
        0.0,
        std::f32::consts::FRAC_1_SQRT_2,
    ];
    bin[48..60].copy_from_slice(
        &tilted
            .iter()
            .flat_map(|x| x.to_le_bytes())
            .collect::<Vec<_>>(),
    );
    let head = parse_glb(&glb(&json, Some(&bin)), None).unwrap();
    let n = head.normals.unwrap()[0];
    let expected = glam::Vec3::new(2.0, 0.0, 1.0).normalize();
    assert!((glam::Vec3::from(n) - expected).length() < 1e-6, "{n:?}");
}

#[test]
fn a_mirroring_node_flips_the_winding() {
    let json = quad_edit(
        "{\"mesh\": 0, \"name\": \"quad\"}",
        "{\"mesh\": 0, \"scale\": [-1, 1, 1]}",
    );
    let head = parse_glb(&glb(&json, Some(&quad_bin())), None).unwrap();
    assert_eq!(head.indices, vec![0, 2, 1, 0, 3, 2]);
    // Still counter-clockwise seen from where the normal points.
    let normal = glam::Vec3::from(head.normals.as_ref().unwrap()[0]);
    let [a, b, c] = [0, 2, 1].map(|i| glam::Vec3::from(head.positions[i]));
    assert!((b - a).cross(c - a).dot(normal) > 0.0);
    assert_eq!(normal, glam::Vec3::Z);
}

#[test]
fn primitives_of_several_nodes_merge_into_one_index_space() {
    let json = quad_edit(
        "\"nodes\": [{\"mesh\": 0, \"name\": \"quad\"}]",
        "\"nodes\": [{\"mesh\": 0}, {\"mesh\": 0, \"translation\": [0, 0, 5]}, {\"mesh\": 0}]",
    );
    // Node 2 is in no scene: not drawn.
    let json = edit(&json, "\"nodes\": [0]", "\"nodes\": [0, 1]");
    let head = parse_glb(&glb(&json, Some(&quad_bin())), None).unwrap();
    assert_eq!(head.positions.len(), 8);
    assert_eq!(head.indices, vec![0, 1, 2, 0, 2, 3, 4, 5, 6, 4, 6, 7]);
    assert_eq!(head.positions[4], [0.0, 0.0, 5.0]);
    assert!(head
        .notes
        .contains(&"2 primitives merged into one mesh".to_owned()));

    // With no scenes at all, every root node is drawn.
    let json = quad_json().replace("\"scene\": 0,\n  \"scenes\": [{\"nodes\": [0]}],", "");
    let json = edit(
        &json,
        "\"nodes\": [{\"mesh\": 0, \"name\": \"quad\"}]",
        "\"nodes\": [{\"mesh\": 0, \"children\": [1]}, {\"mesh\": 0}, {\"mesh\": 0}]",
    );
    let head = parse_glb(&glb(&json, Some(&quad_bin())), None).unwrap();
    assert_eq!(head.positions.len(), 12);
    assert!(
        head.notes
            .contains(&"no scenes: drawing all 2 root nodes".to_owned()),
        "{:?}",
        head.notes
    );
}

#[test]
fn a_primitive_without_normals_or_uvs_drops_them_for_all() {
    let json = quad_edit(
        "\"indices\": 3, \"material\": 0}]",
        "\"indices\": 3, \"material\": 0}, {\"attributes\": {\"POSITION\": 0}, \"indices\": 3}]",
    );
    let head = parse_glb(&glb(&json, Some(&quad_bin())), None).unwrap();
    assert_eq!(head.positions.len(), 8);
    assert_eq!(head.normals, None);
    assert_eq!(head.uvs, None);
    assert!(
        head.notes.iter().any(|n| n.contains("has no NORMAL")),
        "{:?}",
        head.notes
    );
    assert!(
        head.notes.iter().any(|n| n.contains("has no TEXCOORD_0")),
        "{:?}",
        head.notes
    );
    // The same when the primitive without them comes first.
    let json = quad_edit(
        "{\"primitives\": [{",
        "{\"primitives\": [{\"attributes\": {\"POSITION\": 0}, \"indices\": 3}, {",
    );
    let head = parse_glb(&glb(&json, Some(&quad_bin())), None).unwrap();
    assert_eq!((head.normals, head.uvs), (None, None));
    assert!(
        head.notes.contains(
            &"meshes[0].primitives[0] has no NORMAL: normals are generated for the whole mesh"
                .to_owned()
        ),
        "{:?}",
        head.notes
    );
}

#[test]
fn sparse_accessors_are_applied() {
    // Move vertex 2 to (1, 2, 0) through a sparse substitution: index (u8)
    // and value appended to the buffer.
    let mut bin = quad_bin();
    let sparse_at = bin.len();
    bin.extend([2u8, 0, 0, 0]);
    bin.extend([1.0f32, 2.0, 0.0].iter().flat_map(|x| x.to_le_bytes()));
    let json = quad_edit(
        "{\"bufferView\": 0, \"componentType\": 5126, \"count\": 4, \"type\": \"VEC3\"}",
        "{\"bufferView\": 0, \"componentType\": 5126, \"count\": 4, \"type\": \"VEC3\", \
          \"sparse\": {\"count\": 1, \"indices\": {\"bufferView\": 5, \"componentType\": 5121}, \
          \"values\": {\"bufferView\": 5, \"byteOffset\": 4}}}",
    );
    let json = edit(&json, "\"byteLength\": 8}]", &format!("\"byteLength\": 8}}, {{\"buffer\": 0, \"byteOffset\": {sparse_at}, \"byteLength\": 16}}]"));
    let json = edit(
        &json,
        "\"byteLength\": 148",
        &format!("\"byteLength\": {}", bin.len()),
    );
    let head = parse_glb(&glb(&json, Some(&bin)), None).unwrap();
    assert_eq!(head.positions[2], [1.0, 2.0, 0.0]);
    assert_eq!(head.positions[3], [0.0, 1.0, 0.0]);

    // A substitution past the accessor's end is an error.
    let mut bad = bin.clone();
    bad[sparse_at] = 9;
    let e = parse_glb(&glb(&json, Some(&bad)), None).unwrap_err();
    assert_error(
        &e,
        "accessors[0].sparse.indices: index 9 past the accessor's 4 elements",
    );
}

#[test]
fn quantized_attributes_are_read_with_khr_mesh_quantization() {
    // Positions as unsigned shorts (not normalized), UVs as normalized
    // unsigned bytes (core glTF), normals as normalized bytes.
    let mut bin = Vec::new();
    for p in QUAD_POSITIONS {
        bin.extend(p.iter().flat_map(|&x| (x as u16).to_le_bytes()));
        bin.extend([0, 0]);
    }
    for _ in 0..4 {
        bin.extend([0u8, 0, 127, 0]);
    }
    for t in QUAD_UVS {
        bin.extend(t.map(|x| (x * 255.0) as u8));
    }
    bin.extend(QUAD_INDICES.iter().flat_map(|i| i.to_le_bytes()));
    let json = format!(
        r#"{{"asset": {{"version": "2.0"}}, "extensionsUsed": ["KHR_mesh_quantization"],
        "extensionsRequired": ["KHR_mesh_quantization"],
        "nodes": [{{"mesh": 0}}],
        "meshes": [{{"primitives": [{{"attributes": {{"POSITION": 0, "NORMAL": 1, "TEXCOORD_0": 2}}, "indices": 3}}]}}],
        "accessors": [
          {{"bufferView": 0, "componentType": 5123, "count": 4, "type": "VEC3"}},
          {{"bufferView": 1, "componentType": 5120, "normalized": true, "count": 4, "type": "VEC3"}},
          {{"bufferView": 2, "componentType": 5121, "normalized": true, "count": 4, "type": "VEC2"}},
          {{"bufferView": 3, "componentType": 5123, "count": 6, "type": "SCALAR"}}],
        "bufferViews": [
          {{"buffer": 0, "byteOffset": 0, "byteLength": 32, "byteStride": 8}},
          {{"buffer": 0, "byteOffset": 32, "byteLength": 16, "byteStride": 4}},
          {{"buffer": 0, "byteOffset": 48, "byteLength": 8}},
          {{"buffer": 0, "byteOffset": 56, "byteLength": 12}}],
        "buffers": [{{"byteLength": {}}}]}}"#,
        bin.len()
    );
    let head = parse_glb(&glb(&json, Some(&bin)), None).unwrap();
    assert_eq!(head.positions, QUAD_POSITIONS.to_vec());
    assert_eq!(head.normals, Some(vec![[0.0, 0.0, 1.0]; 4]));
    assert_eq!(head.uvs.unwrap()[1], [1.0, 0.0]);
    // Without the extension the same file is refused by name.
    let json = json.replace("\"KHR_mesh_quantization\"", "\"KHR_other\"");
    let e = parse_glb(&glb(&json, Some(&bin)), None).unwrap_err();
    assert_error(&e, "integer attributes need KHR_mesh_quantization");
}

#[test]
fn texture_notes_and_choices() {
    let json = quad_edit(
        "\"baseColorTexture\": {\"index\": 0}",
        "\"baseColorTexture\": {\"index\": 0, \"extensions\": {\"KHR_texture_transform\": {\"scale\": [2, 2]}}}",
    );
    let head = parse_glb(&glb(&json, Some(&quad_bin())), None).unwrap();
    assert!(
        head.notes.contains(
            &"materials[0].pbrMetallicRoughness.baseColorTexture: KHR_texture_transform ignored"
                .to_owned()
        ),
        "{:?}",
        head.notes
    );

    // A WebP-only texture is no texture, with a note.
    let json = quad_edit(
        "[{\"source\": 0}",
        "[{\"extensions\": {\"EXT_texture_webp\": {\"source\": 0}}}",
    );
    let head = parse_glb(&glb(&json, Some(&quad_bin())), None).unwrap();
    assert_eq!(head.albedo, None);
    assert!(
        head.notes.iter().any(|n| n.contains("only a WebP image")),
        "{:?}",
        head.notes
    );

    // Two materials: the first textured one wins, with a note.
    let json = quad_edit(
        "\"indices\": 3, \"material\": 0}]",
        "\"indices\": 3, \"material\": 1}, {\"attributes\": {\"POSITION\": 0, \"NORMAL\": 1, \"TEXCOORD_0\": 2}, \"indices\": 3, \"material\": 0}]",
    );
    let json = edit(&json, "\"materials\": [", "\"materials\": [");
    let json = edit(
        &json,
        "\"normalTexture\": {\"index\": 1}}]",
        "\"normalTexture\": {\"index\": 1}}, {\"name\": \"plain\"}]",
    );
    let head = parse_glb(&glb(&json, Some(&quad_bin())), None).unwrap();
    assert!(head.albedo.is_some());
    assert!(
        head.notes.contains(
            &"2 materials in use; the whole mesh takes the textures of 'skin'".to_owned()
        ),
        "{:?}",
        head.notes
    );
}

// The .gltf path: data: URIs and external files.

#[test]
fn a_gltf_with_data_uris_round_trips() {
    let bin = quad_bin();
    let uri = format!("data:application/octet-stream;base64,{}", base64(&bin));
    let image_uri = format!("data:image/png;base64,{}", base64(&PNG_SIGNATURE));
    let json = QUAD_JSON
        .replace(" BUFFER", &format!(", \"uri\": \"{uri}\""))
        .replace(
            "\"uri\": \"albedo%20map.png\"",
            &format!("\"uri\": \"{image_uri}\""),
        );
    let head = parse_gltf_json(json.as_bytes(), None).unwrap();
    let from_glb = parse_glb(&quad_glb(), None).unwrap();
    assert_eq!(head.positions, from_glb.positions);
    assert_eq!(head.normals, from_glb.normals);
    assert_eq!(head.uvs, from_glb.uvs);
    assert_eq!(head.indices, from_glb.indices);
    assert_eq!(
        head.albedo,
        Some(Texture::Embedded {
            bytes: PNG_SIGNATURE.to_vec(),
            mime: "image/png".to_owned(),
            name: "images[0]".to_owned()
        })
    );
    // The other spelling of the buffer type, unpadded base64 too.
    let json2 = json.replace("application/octet-stream", "application/gltf-buffer");
    assert!(parse_gltf_json(json2.as_bytes(), None).is_ok());
    // A corrupt data: URI is an error naming the buffer.
    let json3 = edit(&json, "octet-stream;base64,A", "octet-stream;base64,*");
    assert_error(
        &parse_gltf_json(json3.as_bytes(), None).unwrap_err(),
        "buffers[0].uri: base64 has '*' at byte 0, not a base64 digit",
    );
}

#[test]
fn a_gltf_reads_its_buffer_from_the_next_file() {
    let dir = common::scratch_dir("gltf", "external_buffer");
    std::fs::write(dir.join("quad data.bin"), quad_bin()).unwrap();
    let json = QUAD_JSON.replace(" BUFFER", ", \"uri\": \"quad%20data.bin\"");
    std::fs::write(dir.join("quad.gltf"), &json).unwrap();
    let head = read_gltf(&dir.join("quad.gltf")).unwrap();
    assert_eq!(head.positions, QUAD_POSITIONS.to_vec());

    // Missing, given without a folder, or a URL: one line each.
    let missing = json.replace("quad%20data.bin", "gone.bin");
    std::fs::write(dir.join("missing.gltf"), &missing).unwrap();
    let e = read_gltf(&dir.join("missing.gltf")).unwrap_err();
    assert_error(&e, "buffers[0]: ");
    assert_error(&e, "gone.bin: cannot open: ");
    let e = parse_gltf_json(json.as_bytes(), None).unwrap_err();
    assert_error(&e, "buffers[0]: 'quad%20data.bin' is an external file, and this glTF was given without a folder");
    let url = json.replace("quad%20data.bin", "https://example.com/quad.bin");
    let e = parse_gltf_json(url.as_bytes(), Some(&dir)).unwrap_err();
    assert_error(
        &e,
        "uri 'https://example.com/quad.bin' is not a file next to the glTF",
    );
    // A buffer file shorter than its byteLength.
    std::fs::write(dir.join("quad data.bin"), &quad_bin()[..100]).unwrap();
    let e = read_gltf(&dir.join("quad.gltf")).unwrap_err();
    assert_error(
        &e,
        "buffers[0]: byteLength is 148, but 'quad%20data.bin' holds 100 bytes",
    );

    // Files that are not glTF at all.
    std::fs::write(dir.join("empty.gltf"), "  \n").unwrap();
    assert_error(
        &read_gltf(&dir.join("empty.gltf")).unwrap_err(),
        "empty file",
    );
    assert_error(
        &read_gltf(&dir.join("none.glb")).unwrap_err(),
        "cannot open: ",
    );
    assert_error(
        &read_gltf(&dir).unwrap_err(),
        "is a folder, not a glTF file",
    );
}

#[test]
fn a_byte_order_mark_and_nul_padding_are_read_with_a_note() {
    let mut text = b"\xEF\xBB\xBF".to_vec();
    let bin = quad_bin();
    let uri = format!("data:application/octet-stream;base64,{}", base64(&bin));
    text.extend(
        QUAD_JSON
            .replace(" BUFFER", &format!(", \"uri\": \"{uri}\""))
            .bytes(),
    );
    let head = parse_gltf_json(&text, None).unwrap();
    assert!(head
        .notes
        .contains(&"UTF-8 byte order mark at the start ignored".to_owned()));

    let mut json = quad_json().into_bytes();
    while json.len() % 4 != 3 {
        json.push(b' ');
    }
    json.push(0);
    let file = glb(std::str::from_utf8(&json).unwrap(), Some(&bin));
    let head = parse_glb(&file, None).unwrap();
    assert!(
        head.notes.iter().any(|n| n.contains("padded with NUL")),
        "{:?}",
        head.notes
    );
}

#[test]
fn base64_decodes_and_refuses_garbage() {
    assert_eq!(decode_base64("").unwrap(), b"");
    assert_eq!(decode_base64("TWFu").unwrap(), b"Man");
    assert_eq!(decode_base64("TWE=").unwrap(), b"Ma");
    assert_eq!(decode_base64("TWE").unwrap(), b"Ma");
    assert_eq!(decode_base64("TQ==").unwrap(), b"M");
    assert_eq!(decode_base64("TQ").unwrap(), b"M");
    let all: Vec<u8> = (0..=255).collect();
    assert_eq!(decode_base64(&base64(&all)).unwrap(), all);
    assert!(decode_base64("T")
        .unwrap_err()
        .contains("single stray character"));
    assert!(decode_base64("TQ===").unwrap_err().contains("padding"));
    assert!(decode_base64("T=Q=").unwrap_err().contains("'='"));
    assert!(decode_base64("TW\nF")
        .unwrap_err()
        .contains("'\\n' at byte 2"));
    assert!(decode_base64("TWé").is_err());
}

// The Lee Perry-Smith scan (CC BY 3.0, Infinite-Realities): read from
// shared/, never copied.

const LPS_GLB: &str = "lee_perry_smith/original/LeePerrySmith.glb";
const LPS_OBJ: &str = "lee_perry_smith/LeePerrySmith.obj";

/// The OBJ as written from the GLB: v, vt, vn and one `v/vt/vn` triple
/// per corner (0-based).
struct Obj {
    v: Vec<[f32; 3]>,
    vt: Vec<[f32; 2]>,
    vn: Vec<[f32; 3]>,
    corners: Vec<[usize; 3]>,
}

fn read_obj(path: &Path) -> Obj {
    let text = std::fs::read_to_string(path).unwrap();
    let mut obj = Obj {
        v: vec![],
        vt: vec![],
        vn: vec![],
        corners: vec![],
    };
    for line in text.lines() {
        let mut words = line.split_whitespace();
        let key = words.next();
        let numbers =
            |w: std::str::SplitWhitespace| w.map(|x| x.parse::<f32>().unwrap()).collect::<Vec<_>>();
        match key {
            Some("v") => obj.v.push(numbers(words).try_into().unwrap()),
            Some("vt") => obj.vt.push(numbers(words)[..2].try_into().unwrap()),
            Some("vn") => obj.vn.push(numbers(words).try_into().unwrap()),
            Some("f") => {
                let corners: Vec<[usize; 3]> = words
                    .map(|c| {
                        let i: Vec<usize> = c
                            .split('/')
                            .map(|x| x.parse::<usize>().unwrap() - 1)
                            .collect();
                        [i[0], i[1], i[2]]
                    })
                    .collect();
                assert_eq!(corners.len(), 3, "the OBJ has triangles only");
                obj.corners.extend(corners);
            }
            _ => {}
        }
    }
    obj
}

#[test]
fn lee_perry_smith_glb_matches_its_obj() {
    let Some(heads) = common::shared_heads("lee_perry_smith_glb_matches_its_obj") else {
        return;
    };
    let (glb_path, obj_path): (PathBuf, PathBuf) = (heads.join(LPS_GLB), heads.join(LPS_OBJ));
    let head = read_gltf(&glb_path).unwrap();
    println!("notes: {:?}", head.notes);
    let obj = read_obj(&obj_path);

    // Counts: 9279 vertices in the GLB, 8844 once bit-identical positions
    // are welded (as the OBJ was), 17684 triangles.
    assert_eq!(head.positions.len(), 9279);
    let mut welded: Vec<[u32; 3]> = head.positions.iter().map(|p| p.map(f32::to_bits)).collect();
    welded.sort_unstable();
    welded.dedup();
    assert_eq!(welded.len(), 8844);
    assert_eq!(obj.v.len(), 8844);
    assert_eq!(head.indices.len() / 3, 17684);
    assert_eq!(obj.corners.len(), head.indices.len());
    let normals = head.normals.as_ref().expect("normals");
    let uvs = head.uvs.as_ref().expect("UVs");

    // No textures in this GLB: three.js's skin example loads the JPEGs
    // itself. The material has a base colour factor only.
    assert_eq!(head.albedo, None);
    assert_eq!(head.normal_map, None);
    assert!(head.notes.is_empty(), "{:?}", head.notes);

    // Positions: the best scale from the GLB (node transform applied) to the
    // OBJ, by least squares, then the largest difference after it.
    let (mut dot, mut norm) = (0.0f64, 0.0f64);
    for (&i, c) in head.indices.iter().zip(&obj.corners) {
        let g = head.positions[i as usize];
        let o = obj.v[c[0]];
        for k in 0..3 {
            dot += f64::from(g[k]) * f64::from(o[k]);
            norm += f64::from(g[k]) * f64::from(g[k]);
        }
    }
    let scale = dot / norm;
    let mut worst = [0.0f32; 3];
    for (&i, c) in head.indices.iter().zip(&obj.corners) {
        let g = head.positions[i as usize];
        let o = obj.v[c[0]];
        let n = normals[i as usize];
        let t = uvs[i as usize];
        let (on, ot) = (obj.vn[c[2]], obj.vt[c[1]]);
        for k in 0..3 {
            worst[0] = worst[0].max((g[k] * scale as f32 - o[k]).abs());
            worst[1] = worst[1].max((n[k] - on[k]).abs());
        }
        // The GLB's TEXCOORD_0 is already in OBJ convention (v = 0 at the
        // bottom: the scalp, high in the model, has v near 1), against glTF's;
        // read as glTF asks, ours is the OBJ's upside down.
        worst[2] = worst[2]
            .max((t[0] - ot[0]).abs())
            .max((t[1] - (1.0 - ot[1])).abs());
    }
    println!("scale GLB -> OBJ {scale:.9}; largest differences: position {:.2e}, normal {:.2e}, uv {:.2e}", worst[0], worst[1], worst[2]);
    assert!((scale - 1.0).abs() < 1e-6, "scale {scale}");
    // 6 decimals in the OBJ: 5e-7 of rounding, plus the f32 of values near 4.
    assert!(worst[0] < 1.5e-6, "{worst:?}");
    // The GLB's normals are 0.99995 to 0.9999994 long; ours are normalised.
    assert!(worst[1] < 1e-4, "{worst:?}");
    assert!(worst[2] < 1e-6, "{worst:?}");

    // Parse time, for NOTES.md (meaningful in --release): the median of
    // runs from memory, so the disk cache is out of it.
    let bytes = std::fs::read(&glb_path).unwrap();
    let mut ms: Vec<f64> = (0..31)
        .map(|_| {
            let start = std::time::Instant::now();
            std::hint::black_box(parse_glb(&bytes, None).unwrap());
            start.elapsed().as_secs_f64() * 1e3
        })
        .collect();
    ms.sort_by(f64::total_cmp);
    println!(
        "parse_glb of the LPS GLB: median {:.3} ms, fastest {:.3}, slowest {:.3} (31 runs)",
        ms[15], ms[0], ms[30]
    );
}

// Suzanne (CC0, the Khronos sample): a .gltf with an external .bin and
// external textures, the shape a browser hands over as fetched files.

const SUZANNE_GLTF: &str = "suzanne/original/Suzanne.gltf";
const SUZANNE_OBJ: &str = "suzanne/Suzanne.obj";

#[test]
fn suzanne_gltf_matches_its_obj() {
    let Some(heads) = common::shared_heads("suzanne_gltf_matches_its_obj") else {
        return;
    };
    let gltf_path = heads.join(SUZANNE_GLTF);
    let head = read_gltf(&gltf_path).unwrap();
    assert_eq!(head.positions.len(), 11808);
    assert_eq!(head.indices.len() / 3, 3936);
    assert!(head.notes.is_empty(), "{:?}", head.notes);
    assert_eq!(
        head.albedo,
        Some(Texture::External("Suzanne_BaseColor.png".to_owned()))
    );
    assert_eq!(head.normal_map, None);
    // Relative to the .gltf the image is not there: shared/ keeps the PNGs
    // one folder up. Resolving (and saying so) is the caller's part.
    let dir = gltf_path.parent().unwrap();
    assert!(!uri_to_path(dir, "Suzanne_BaseColor.png").unwrap().exists());

    // The OBJ was written with v flipped to its convention, so ours match.
    let obj = read_obj(&heads.join(SUZANNE_OBJ));
    let uvs = head.uvs.as_ref().unwrap();
    let mut worst = [0.0f32; 2];
    for (&i, c) in head.indices.iter().zip(&obj.corners) {
        let (p, o) = (head.positions[i as usize], obj.v[c[0]]);
        let (t, ot) = (uvs[i as usize], obj.vt[c[1]]);
        for k in 0..3 {
            worst[0] = worst[0].max((p[k] - o[k]).abs());
        }
        worst[1] = worst[1].max((t[0] - ot[0]).abs()).max((t[1] - ot[1]).abs());
    }
    println!(
        "Suzanne: largest differences from the OBJ: position {:.2e}, uv {:.2e}",
        worst[0], worst[1]
    );
    assert!(worst[0] < 1e-6 && worst[1] < 1e-6, "{worst:?}");

    // The same file from memory, with the .bin handed over by a resolver,
    // as the web build would after fetching it.
    let bin = std::fs::read(dir.join("Suzanne.bin")).unwrap();
    let text = std::fs::read(&gltf_path).unwrap();
    let resolve = |uri: &str| match uri {
        "Suzanne.bin" => Ok(bin.clone()),
        _ => Err(format!("'{uri}' was not fetched")),
    };
    let from_memory =
        skin_sample::assets::import::gltf::parse_gltf_json_with(&text, &resolve, &Limits::DEFAULT)
            .unwrap();
    assert_eq!(from_memory, head);
}

// The `--head` path: the reader's arrays through build_mesh and the fit,
// textures decoded, errors as one line starting with the file's path.

/// A valid 2x2 PNG, standing in for a colour map.
fn small_png() -> Vec<u8> {
    let mut bytes = Vec::new();
    image::DynamicImage::new_rgba8(2, 2)
        .write_to(
            &mut std::io::Cursor::new(&mut bytes),
            image::ImageFormat::Png,
        )
        .unwrap();
    bytes
}

/// Files to write into a folder: (name, contents).
type Files = Vec<(&'static str, Vec<u8>)>;

/// The quad GLB whose embedded "normal map" is a real PNG, with its albedo
/// beside it, through `user_head`.
fn good_quad_files() -> Files {
    let png = small_png();
    let mut bin = quad_bin();
    bin.truncate(140);
    bin.extend(&png);
    let json = quad_json()
        .replace(
            "{\"buffer\": 0, \"byteOffset\": 140, \"byteLength\": 8}",
            &format!(
                "{{\"buffer\": 0, \"byteOffset\": 140, \"byteLength\": {}}}",
                png.len()
            ),
        )
        .replace(
            "\"byteLength\": 148}",
            &format!("\"byteLength\": {}}}", bin.len()),
        );
    vec![("h.glb", glb(&json, Some(&bin))), ("albedo map.png", png)]
}

#[test]
fn a_glb_head_loads_with_its_textures_through_the_head_path() {
    let dir = common::scratch_dir("gltf", "head-path");
    for (name, bytes) in good_quad_files() {
        std::fs::write(dir.join(name), bytes).unwrap();
    }
    let head =
        user_head(&dir.join("h.glb"), &HeadFiles::default()).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(head.mesh.triangle_count(), 2);
    assert_eq!((head.dermal.width, head.dermal.height), (2, 2));
    assert_eq!((head.normal.width, head.normal.height), (2, 2));
    // The same files from memory (the web page's table) give the same head.
    let mut table = Table::new();
    for (name, bytes) in good_quad_files() {
        table.insert(Path::new("page").join(name), bytes);
    }
    let from_table = user_head_from(
        &table,
        Path::new("page/h.glb"),
        &HeadFiles::default(),
        &mut Phases::new(Clock::start()),
    )
    .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(from_table.mesh.positions, head.mesh.positions);
    assert_eq!(from_table.dermal, head.dermal);
    let _ = std::fs::remove_dir_all(dir);
}

/// docs/ROBUSTNESS.md's glTF rows: each is one line naming the file.
#[test]
fn bad_gltf_heads_fail_with_one_line_naming_the_file() {
    let good = good_quad_files();
    let glb_bytes = good[0].1.clone();
    let json_of = |bytes: &[u8]| {
        let n = u32::from_le_bytes(bytes[12..16].try_into().unwrap()) as usize;
        String::from_utf8(bytes[20..20 + n].to_vec()).unwrap()
    };
    let bin_of = |bytes: &[u8]| {
        let n = u32::from_le_bytes(bytes[12..16].try_into().unwrap()) as usize;
        bytes[20 + n + 8..].to_vec()
    };
    let rebuilt = |from: &str, to: &str| {
        glb(
            &edit(&json_of(&glb_bytes), from, to),
            Some(&bin_of(&glb_bytes)),
        )
    };
    let mut magic = glb_bytes.clone();
    magic[..4].copy_from_slice(b"glTX");
    let mut version = glb_bytes.clone();
    version[4..8].copy_from_slice(&1u32.to_le_bytes());
    let mut undecodable = good.clone();
    undecodable[1].1 = b"\x89PNG\r\n\x1a\n not really".to_vec();
    let cases: Vec<(&str, Files, &str)> = vec![
        (
            "truncated",
            vec![("h.glb", glb_bytes[..glb_bytes.len() - 10].to_vec())],
            "truncated: the GLB header says",
        ),
        (
            "wrong magic",
            vec![("h.glb", magic)],
            "not a glTF file: it starts with neither the GLB magic 'glTF' nor a JSON object",
        ),
        ("wrong version", vec![("h.glb", version)], "GLB version 1"),
        (
            "buffer view past its buffer",
            vec![(
                "h.glb",
                rebuilt(
                    "\"byteOffset\": 48, \"byteLength\": 48",
                    "\"byteOffset\": 48, \"byteLength\": 4800",
                ),
            )],
            "run past the end of buffer 0",
        ),
        (
            "accessor of the wrong type",
            vec![(
                "h.glb",
                rebuilt(
                    "\"count\": 4, \"type\": \"VEC3\"}",
                    "\"count\": 4, \"type\": \"VEC2\"}",
                ),
            )],
            "but POSITION must be VEC3 of float",
        ),
        (
            "missing texture",
            vec![good[0].clone()],
            "albedo map.png: cannot open",
        ),
        ("undecodable texture", undecodable, "cannot decode"),
        (
            "no triangles",
            vec![(
                "h.glb",
                rebuilt("\"indices\": 3,", "\"indices\": 3, \"mode\": 0,"),
            )],
            "no triangles in any mesh primitive",
        ),
        (
            "a folder",
            vec![("h.glb/inner.bin", vec![0])],
            "is a folder, not a glTF file",
        ),
        ("empty", vec![("h.glb", b"  \n".to_vec())], "empty file"),
    ];
    for (name, files, expected) in cases {
        let dir = common::scratch_dir("gltf", &name.replace(' ', "-"));
        for (file, bytes) in files {
            let path = dir.join(file);
            std::fs::create_dir_all(path.parent().unwrap()).unwrap();
            std::fs::write(path, bytes).unwrap();
        }
        if !name.ends_with("texture") {
            std::fs::write(dir.join(good[1].0), &good[1].1).unwrap();
        }
        let head = dir.join("h.glb");
        let Err(e) = user_head(&head, &HeadFiles::default()) else {
            panic!("{name}: loaded");
        };
        println!("{name}: {e}");
        assert!(e.starts_with(&*dir.to_string_lossy()), "{name}: {e}");
        assert!(e.contains(expected), "{name}: '{expected}' not in: {e}");
        assert!(!e.contains('\n'), "{name}: not one line: {e}");
        // A map the file names: the line says which file named it.
        if name.ends_with("texture") {
            assert!(
                e.ends_with("h.glb names)"),
                "{name}: the glTF not named: {e}"
            );
        }
        let _ = std::fs::remove_dir_all(dir);
    }
}
