//! Small glTF files built in the tests: a textured quad in a GLB or a .gltf,
//! and helpers to edit them (tests/gltf.rs and tests/fuzz.rs).

/// The quad's corners, counter-clockwise seen from +Z, in the XY plane.
pub const QUAD_POSITIONS: [[f32; 3]; 4] = [
    [0.0, 0.0, 0.0],
    [1.0, 0.0, 0.0],
    [1.0, 1.0, 0.0],
    [0.0, 1.0, 0.0],
];

/// glTF UVs: v = 0 at the top of the image, so the bottom corners have v = 1.
pub const QUAD_UVS: [[f32; 2]; 4] = [[0.0, 1.0], [1.0, 1.0], [1.0, 0.0], [0.0, 0.0]];

pub const QUAD_INDICES: [u16; 6] = [0, 1, 2, 0, 2, 3];

/// The first bytes of a PNG, standing in for the embedded normal map.
pub const PNG_SIGNATURE: [u8; 8] = *b"\x89PNG\r\n\x1a\n";

/// The quad's binary buffer: positions (0..48), normals (48..96), UVs
/// (96..128), u16 indices (128..140), image (140..148).
pub fn quad_bin() -> Vec<u8> {
    let mut bin = Vec::new();
    for p in QUAD_POSITIONS {
        bin.extend(p.iter().flat_map(|x| x.to_le_bytes()));
    }
    for _ in 0..4 {
        bin.extend([0.0f32, 0.0, 1.0].iter().flat_map(|x| x.to_le_bytes()));
    }
    for t in QUAD_UVS {
        bin.extend(t.iter().flat_map(|x| x.to_le_bytes()));
    }
    bin.extend(QUAD_INDICES.iter().flat_map(|i| i.to_le_bytes()));
    bin.extend(PNG_SIGNATURE);
    bin
}

/// The quad's document. `BUFFER` stands for the buffer's extra members
/// (none in a GLB; a uri in a .gltf).
pub const QUAD_JSON: &str = r#"{
  "asset": {"version": "2.0", "generator": "skin-sample tests"},
  "scene": 0,
  "scenes": [{"nodes": [0]}],
  "nodes": [{"mesh": 0, "name": "quad"}],
  "meshes": [{"primitives": [{
    "attributes": {"POSITION": 0, "NORMAL": 1, "TEXCOORD_0": 2},
    "indices": 3, "material": 0}]}],
  "materials": [{"name": "skin",
    "pbrMetallicRoughness": {"baseColorTexture": {"index": 0}},
    "normalTexture": {"index": 1}}],
  "textures": [{"source": 0}, {"source": 1}],
  "images": [{"uri": "albedo%20map.png"}, {"bufferView": 4, "mimeType": "image/png", "name": "normal"}],
  "accessors": [
    {"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3"},
    {"bufferView": 1, "componentType": 5126, "count": 4, "type": "VEC3"},
    {"bufferView": 2, "componentType": 5126, "count": 4, "type": "VEC2"},
    {"bufferView": 3, "componentType": 5123, "count": 6, "type": "SCALAR"}],
  "bufferViews": [
    {"buffer": 0, "byteOffset": 0, "byteLength": 48},
    {"buffer": 0, "byteOffset": 48, "byteLength": 48},
    {"buffer": 0, "byteOffset": 96, "byteLength": 32},
    {"buffer": 0, "byteOffset": 128, "byteLength": 12},
    {"buffer": 0, "byteOffset": 140, "byteLength": 8}],
  "buffers": [{"byteLength": 148 BUFFER}]
}"#;

/// The quad as a .gltf JSON with no buffer uri filled in.
pub fn quad_json() -> String {
    QUAD_JSON.replace(" BUFFER", "")
}

/// The quad GLB.
pub fn quad_glb() -> Vec<u8> {
    glb(&quad_json(), Some(&quad_bin()))
}

/// A GLB of `json` and an optional BIN chunk, padded as the format asks
/// (JSON with spaces, BIN with zeros).
pub fn glb(json: &str, bin: Option<&[u8]>) -> Vec<u8> {
    let mut json = json.as_bytes().to_vec();
    while !json.len().is_multiple_of(4) {
        json.push(b' ');
    }
    let mut body = Vec::new();
    body.extend((json.len() as u32).to_le_bytes());
    body.extend(b"JSON");
    body.extend(&json);
    if let Some(bin) = bin {
        let mut bin = bin.to_vec();
        while !bin.len().is_multiple_of(4) {
            bin.push(0);
        }
        body.extend((bin.len() as u32).to_le_bytes());
        body.extend(b"BIN\0");
        body.extend(&bin);
    }
    let mut out = Vec::new();
    out.extend(b"glTF");
    out.extend(2u32.to_le_bytes());
    out.extend((12 + body.len() as u32).to_le_bytes());
    out.extend(body);
    out
}

/// `text` with `from` replaced by `to`; panics if `from` is not there, so
/// an edit that silently does nothing cannot pass a test.
pub fn edit(text: &str, from: &str, to: &str) -> String {
    assert!(text.contains(from), "'{from}' is not in the document");
    text.replacen(from, to, 1)
}

/// Standard base64 with padding, to build data: URIs.
pub fn base64(bytes: &[u8]) -> String {
    const DIGITS: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut out = String::new();
    for chunk in bytes.chunks(3) {
        let b = [
            chunk[0],
            *chunk.get(1).unwrap_or(&0),
            *chunk.get(2).unwrap_or(&0),
        ];
        let n = u32::from(b[0]) << 16 | u32::from(b[1]) << 8 | u32::from(b[2]);
        for k in 0..4 {
            if k <= chunk.len() {
                out.push(DIGITS[(n >> (18 - 6 * k) & 63) as usize] as char);
            } else {
                out.push('=');
            }
        }
    }
    out
}

/// A small deterministic generator (xorshift64*), so a fuzz case can be
/// rerun from its seed without a dependency.
pub struct Rng(pub u64);

impl Rng {
    pub fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }

    pub fn below(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }
}
