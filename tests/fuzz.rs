//! The fuzz run over mesh import (OBJ and glTF), the JSON reader and
//! tangent generation (docs/ROBUSTNESS.md), bounded in time, plus every
//! input a fuzz run ever failed on, kept as a regression test
//! (tests/fuzz_regressions/).
//!
//! Why proptest and not cargo-fuzz: cargo-fuzz needs a nightly toolchain and
//! libFuzzer, and compiling them takes minutes on the 2-core CI machine,
//! while proptest is already a dev-dependency, runs on stable inside
//! `cargo test`, and shrinks a failure to a small input by itself. What it
//! lacks is coverage guidance; the mutations below start from real-looking
//! files to make up for some of that.
//!
//! Budget: `SKIN_FUZZ_SECONDS` seconds per target (default
//! [`DEFAULT_SECONDS`]), in batches of [`BATCH_CASES`] cases. Each batch has
//! its own seed, printed, so a failure can be rerun with
//! `SKIN_FUZZ_SEED=<seed> SKIN_FUZZ_SECONDS=1 cargo test --release --test fuzz`.
//! A failing input is shrunk, written to the temp folder and printed; copy
//! it into tests/fuzz_regressions/ so it stays a test for good.

mod common;

use std::io::Cursor;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use common::gltf::{base64, glb, quad_bin, quad_json, Rng, QUAD_JSON};
use glam::{Vec2, Vec3};
use proptest::prelude::*;
use proptest::test_runner::{Config, RngAlgorithm, TestCaseError, TestRng, TestRunner};
use skin_sample::assets::import::files::Table;
use skin_sample::assets::import::gltf::{parse_with, GltfHead, Limits};
use skin_sample::assets::import::images::decode_image;
use skin_sample::assets::import::obj::load_obj;
use skin_sample::assets::load::HeadFiles as SourceFiles;
use skin_sample::assets::mesh::build::build_mesh;
use skin_sample::assets::mesh::tangents::{generate_normals, generate_tangents};
use skin_sample::util::clock::Clock;
use skin_sample::util::json::{self, Value};
use skin_sample::util::phases::Phases;

/// Seconds per target when SKIN_FUZZ_SECONDS is not set: short enough for
/// every `cargo test`, long enough for a few thousand files.
const DEFAULT_SECONDS: f64 = 10.0;
/// Cases per batch: each batch is one proptest run, with shrinking.
const BATCH_CASES: u32 = 64;
/// Frames must be unit length and orthogonal to this bound (as in tests/heads.rs).
const FRAME_TOLERANCE: f32 = 1e-4;

fn budget() -> Duration {
    let s = std::env::var("SKIN_FUZZ_SECONDS")
        .ok()
        .and_then(|v| v.parse::<f64>().ok())
        .filter(|s| s.is_finite() && *s >= 0.0)
        .unwrap_or(DEFAULT_SECONDS);
    Duration::from_secs_f64(s)
}

/// The first batch's seed: SKIN_FUZZ_SEED, else the clock, so every CI run
/// explores new inputs while staying reproducible from its printed seed.
fn base_seed() -> u64 {
    std::env::var("SKIN_FUZZ_SEED")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or_else(|| {
            std::time::SystemTime::now()
                .duration_since(std::time::UNIX_EPOCH)
                .map_or(0, |d| d.as_nanos() as u64)
        })
}

fn scratch_dir(case: &str) -> PathBuf {
    common::scratch_dir("fuzz", case)
}

/// Runs `test` over `strategy` in seeded batches until the budget is spent;
/// panics with the seed and the shrunk input on the first failure.
fn fuzz<S: Strategy>(
    target: &str,
    strategy: S,
    save: impl Fn(&S::Value) -> String,
    test: impl Fn(&S::Value) -> Result<(), TestCaseError>,
) where
    S::Value: std::fmt::Debug,
{
    let deadline = Instant::now() + budget();
    let seed = base_seed();
    let mut batches = 0u64;
    loop {
        let batch_seed = seed.wrapping_add(batches);
        let mut bytes = [0u8; 32];
        bytes[..8].copy_from_slice(&batch_seed.to_le_bytes());
        let config = Config {
            cases: BATCH_CASES,
            failure_persistence: None,
            // Shrinking a failure may take this long before it is reported.
            max_shrink_time: 30_000,
            ..Config::default()
        };
        let mut runner =
            TestRunner::new_with_rng(config, TestRng::from_seed(RngAlgorithm::ChaCha, &bytes));
        let result = runner.run(&strategy, |v| {
            catch_unwind(AssertUnwindSafe(|| test(&v)))
                .unwrap_or_else(|_| Err(TestCaseError::fail("panicked")))
        });
        batches += 1;
        if let Err(e) = result {
            let detail = match &e {
                proptest::test_runner::TestError::Fail(why, v) => {
                    let path = std::env::temp_dir()
                        .join(format!("skin-sample-fuzz-{target}-{batch_seed}.txt"));
                    let _ = std::fs::write(&path, save(v));
                    format!(
                        "{why}; input written to {} (copy it into tests/fuzz_regressions/)",
                        path.display()
                    )
                }
                other => other.to_string(),
            };
            panic!("fuzz {target}: SKIN_FUZZ_SEED={batch_seed} failed: {detail}");
        }
        if Instant::now() >= deadline {
            break;
        }
    }
    eprintln!(
        "fuzz {target}: {} cases in {batches} batches from seed {seed}, no failure",
        batches * BATCH_CASES as u64
    );
}

// ------------------------------------------------------------- the inputs

/// Real-looking files the mutations start from: a textured quad, n-gons,
/// relative indices, groups and materials.
const SEEDS: [&str; 3] = [
    "mtllib m.mtl\nusemtl skin\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n\
     vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nvn 0 0 1\n\
     f 1/1/1 2/2/1 3/3/1\nf 1/1/1 3/3/1 4/4/1\n",
    "o head\ng a\nv 0 0 0\nv 2 0 0\nv 3 1 0\nv 1 3 0\nv -1 1 0\n\
     s 1\nf 1 2 3 4 5\nf -5 -4 -3\n",
    "v 0 0 0 1 0 0\nv 1 0 0 0 1 0\nv 0 1 0 0 0 1\nv 0 0 1\nvt 0 0 0\nvt 1 0\n\
     vt 0 1\nf 1/1 2/2 3/3\nf 1/1 3/3 4/2\nf 2//1 3//1 4//1\n",
];

const MTL_SEED: &str = "newmtl skin\nKd 1 1 1\nNs 20\nmap_Kd -s 1 1 1 albedo.png\n\
                        norm normal.png\nbump -bm 0.5 normal.png\n";

/// Byte-level edits of a seed file: what truncation, disk corruption or a
/// buggy exporter do.
#[derive(Clone, Debug)]
enum Edit {
    Flip(usize, u8),
    Insert(usize, Vec<u8>),
    Delete(usize, usize),
    /// Copies a span to another place (duplicated or spliced lines).
    Splice(usize, usize, usize),
    Truncate(usize),
}

fn edit() -> impl Strategy<Value = Edit> {
    let tokens = prop_oneof![
        Just(b"\0".to_vec()),
        Just(b"\r".to_vec()),
        Just(b"\\\n".to_vec()),
        Just(b"/".to_vec()),
        Just(b"-".to_vec()),
        Just(b" nan".to_vec()),
        Just(b" 1e39".to_vec()),
        Just(b" 99999999999".to_vec()),
        Just(b"\nf 1 2 3 4 5 6 7 8 9\n".to_vec()),
        Just(b"\nf -1 -2 -3\n".to_vec()),
        Just(b"\nv 1 2\n".to_vec()),
        Just(b"\nusemtl nothing\n".to_vec()),
        Just("\u{feff}\u{00e9}".as_bytes().to_vec()),
        proptest::collection::vec(any::<u8>(), 1..8),
    ];
    prop_oneof![
        4 => (any::<usize>(), any::<u8>()).prop_map(|(i, b)| Edit::Flip(i, b)),
        4 => (any::<usize>(), tokens).prop_map(|(i, t)| Edit::Insert(i, t)),
        2 => (any::<usize>(), 1usize..16).prop_map(|(i, n)| Edit::Delete(i, n)),
        2 => (any::<usize>(), 1usize..64, any::<usize>()).prop_map(|(a, n, b)| Edit::Splice(a, n, b)),
        1 => any::<usize>().prop_map(Edit::Truncate),
    ]
}

fn apply(mut bytes: Vec<u8>, edits: &[Edit]) -> Vec<u8> {
    for e in edits {
        let len = bytes.len();
        let at = |i: usize| if len == 0 { 0 } else { i % (len + 1) };
        match e {
            Edit::Flip(i, b) if len > 0 => bytes[i % len] ^= b | 1,
            Edit::Flip(..) => {}
            Edit::Insert(i, t) => {
                let i = at(*i);
                bytes.splice(i..i, t.iter().copied());
            }
            Edit::Delete(i, n) => {
                let i = at(*i);
                bytes.drain(i..(i + n).min(len));
            }
            Edit::Splice(a, n, b) => {
                let a = at(*a);
                let span: Vec<u8> = bytes[a..(a + n).min(len)].to_vec();
                let b = at(*b);
                bytes.splice(b..b, span);
            }
            Edit::Truncate(i) => bytes.truncate(at(*i)),
        }
    }
    bytes
}

fn mutated(seed: impl Strategy<Value = Vec<u8>>) -> impl Strategy<Value = Vec<u8>> {
    (seed, proptest::collection::vec(edit(), 0..12)).prop_map(|(s, e)| apply(s, &e))
}

fn png(img: image::DynamicImage) -> Vec<u8> {
    let mut bytes = Vec::new();
    img.write_to(&mut Cursor::new(&mut bytes), image::ImageFormat::Png)
        .unwrap();
    bytes
}

fn jpeg(img: image::DynamicImage) -> Vec<u8> {
    let mut bytes = Vec::new();
    img.to_rgb8()
        .write_to(&mut Cursor::new(&mut bytes), image::ImageFormat::Jpeg)
        .unwrap();
    bytes
}

/// Small valid images of every kind the loader widens (grey, 16-bit,
/// alpha), as PNG and JPEG, for the mutations to break.
fn image_seed() -> impl Strategy<Value = Vec<u8>> {
    use image::DynamicImage as D;
    (1u32..9, 1u32..9, 0usize..6).prop_map(|(w, h, kind)| {
        let rgba = image::RgbaImage::from_fn(w, h, |x, y| {
            image::Rgba([(x * 40) as u8, (y * 30) as u8, 200, 255 - x as u8])
        });
        let d = D::ImageRgba8(rgba);
        match kind {
            0 => png(d),
            1 => png(D::ImageLuma8(d.to_luma8())),
            2 => png(D::ImageRgb16(d.to_rgb16())),
            3 => png(D::ImageLumaA8(d.to_luma_alpha8())),
            4 => jpeg(d),
            _ => png(D::ImageRgba16(d.to_rgba16())),
        }
    })
}

/// An OBJ, its MTL and its two textures, all possibly broken.
#[derive(Clone, Debug)]
struct HeadFiles {
    obj: Vec<u8>,
    mtl: Vec<u8>,
    albedo: Vec<u8>,
    normal: Vec<u8>,
}

fn head_files() -> impl Strategy<Value = HeadFiles> {
    let obj_seed = (0..SEEDS.len()).prop_map(|i| SEEDS[i].as_bytes().to_vec());
    (
        mutated(obj_seed),
        mutated(Just(MTL_SEED.as_bytes().to_vec())),
        mutated(image_seed()),
        mutated(image_seed()),
    )
        .prop_map(|(obj, mtl, albedo, normal)| HeadFiles {
            obj,
            mtl,
            albedo,
            normal,
        })
}

fn one_line_naming(e: &str, dir: &Path) -> Result<(), TestCaseError> {
    prop_assert!(!e.contains('\n'), "not one line: {}", e);
    prop_assert!(
        e.contains(&*dir.to_string_lossy()),
        "error names no file: {}",
        e
    );
    Ok(())
}

/// The full import path of `--head`: the OBJ, its MTL, decoding both
/// textures, deriving the layers, checking the normal map.
fn import_head(f: &HeadFiles) -> Result<(), TestCaseError> {
    let dir = scratch_dir("head");
    let write = |name: &str, b: &[u8]| std::fs::write(dir.join(name), b).unwrap();
    write("h.obj", &f.obj);
    write("m.mtl", &f.mtl);
    write("albedo.png", &f.albedo);
    write("normal.png", &f.normal);
    let result = skin_sample::assets::load::user_head(&dir.join("h.obj"), &SourceFiles::default());
    let checked = match result {
        Ok(head) => check_mesh(&head.mesh).and_then(|()| {
            for img in [&head.dermal, &head.epidermal, &head.subdermal, &head.normal] {
                prop_assert!(img.width > 0 && img.height > 0);
                prop_assert_eq!(img.rgba.len(), (img.width * img.height * 4) as usize);
            }
            prop_assert!(head.notes.iter().all(|n| !n.contains('\n')));
            Ok(())
        }),
        Err(e) => one_line_naming(&e, &dir),
    };
    let _ = std::fs::remove_dir_all(&dir);
    checked
}

/// Every value finite, every index in range, every frame orthonormal.
fn check_mesh(m: &skin_sample::assets::mesh::Mesh) -> Result<(), TestCaseError> {
    let n = m.positions.len();
    prop_assert!(m.triangle_count() > 0);
    prop_assert!(m.indices.iter().all(|&i| (i as usize) < n));
    prop_assert_eq!(m.normals.len(), n);
    prop_assert_eq!(m.uvs.len(), n);
    prop_assert_eq!(m.tangents.len(), n);
    prop_assert!(m.positions.iter().all(|p| p.is_finite()));
    prop_assert!(m.uvs.iter().all(|p| p.is_finite()));
    for (nrm, t) in m.normals.iter().zip(&m.tangents) {
        prop_assert!((nrm.length() - 1.0).abs() < FRAME_TOLERANCE, "{}", nrm);
        prop_assert!(
            (t.truncate().length() - 1.0).abs() < FRAME_TOLERANCE,
            "{}",
            t
        );
        prop_assert!(
            t.truncate().dot(*nrm).abs() < FRAME_TOLERANCE,
            "{} {}",
            nrm,
            t
        );
        prop_assert!(t.w == 1.0 || t.w == -1.0, "{}", t);
    }
    Ok(())
}

fn save_head(f: &HeadFiles) -> String {
    format!(
        "--- h.obj\n{}\n--- m.mtl\n{}\n--- albedo.png (hex)\n{:02x?}\n--- normal.png (hex)\n{:02x?}\n",
        String::from_utf8_lossy(&f.obj),
        String::from_utf8_lossy(&f.mtl),
        f.albedo,
        f.normal
    )
}

#[test]
fn fuzz_head_import() {
    fuzz("head_import", head_files(), save_head, import_head);
}

#[test]
fn fuzz_image_decode() {
    fuzz(
        "image_decode",
        mutated(image_seed()),
        |b| format!("{b:02x?}"),
        |bytes| match decode_image(bytes, Path::new("fuzz.png")) {
            Ok(img) => {
                prop_assert_eq!(img.rgba.len(), (img.width * img.height * 4) as usize);
                Ok(())
            }
            Err(e) => {
                let line = e.to_string();
                prop_assert!(
                    line.starts_with("fuzz.png: ") && !line.contains('\n'),
                    "{}",
                    line
                );
                Ok(())
            }
        },
    );
}

/// Floats that break arithmetic: NaN, infinities, the extremes, subnormals.
fn float() -> impl Strategy<Value = f32> {
    prop_oneof![
        6 => -100.0f32..100.0,
        1 => any::<f32>(),
        1 => prop_oneof![
            Just(f32::NAN),
            Just(f32::INFINITY),
            Just(f32::NEG_INFINITY),
            Just(f32::MAX),
            Just(-f32::MAX),
            Just(1e-40),
            Just(0.0),
        ],
    ]
}

/// Arrays bigger than bad_input.rs's, with shared and coincident vertices
/// (indices drawn from a few), mirrored UVs and zero-area UV triangles.
#[derive(Clone, Debug)]
struct Arrays {
    positions: Vec<Vec3>,
    uvs: Option<Vec<Vec2>>,
    normals: Option<Vec<Vec3>>,
    indices: Vec<u32>,
}

fn arrays() -> impl Strategy<Value = Arrays> {
    (1usize..64).prop_flat_map(|n| {
        let v3 = move || {
            proptest::collection::vec(
                (float(), float(), float()).prop_map(|(x, y, z)| Vec3::new(x, y, z)),
                n,
            )
        };
        let v2 =
            proptest::collection::vec((float(), float()).prop_map(|(u, v)| Vec2::new(u, v)), n);
        (
            v3(),
            proptest::option::of(v2),
            proptest::option::of(v3()),
            proptest::collection::vec(0u32..(n as u32 + 2), 0..192),
        )
            .prop_map(|(positions, uvs, normals, indices)| Arrays {
                positions,
                uvs,
                normals,
                indices,
            })
    })
}

#[test]
fn fuzz_mesh_and_tangents() {
    fuzz(
        "mesh_and_tangents",
        arrays(),
        |a| format!("{a:?}"),
        |a| {
            match build_mesh(
                &a.positions,
                a.uvs.as_deref(),
                a.normals.as_deref(),
                &a.indices,
            ) {
                Ok((mesh, notes)) => {
                    check_mesh(&mesh)?;
                    prop_assert!(notes.iter().all(|n| !n.contains('\n')));
                }
                Err(problem) => prop_assert!(!problem.is_empty() && !problem.contains('\n')),
            }
            // The generators alone, on the raw (unrepaired) arrays.
            let normals = generate_normals(&a.positions, &a.indices);
            prop_assert!(normals.iter().all(|n| n.is_finite()));
            if let Some(uvs) = &a.uvs {
                let t = generate_tangents(&a.positions, &normals, uvs, &a.indices);
                prop_assert_eq!(t.len(), a.positions.len());
                prop_assert!(t.iter().all(|t| t.is_finite()));
            }
            Ok(())
        },
    );
}

// ------------------------------------------------------------------ glTF

/// A case slower than this counts as a hang: the Lee Perry-Smith GLB takes
/// about 20 ms through the whole head path in a release build.
const CASE_TIMEOUT: Duration = Duration::from_secs(2);

/// Numbers that stress bounds checks when they replace one in the JSON.
const HOSTILE_NUMBERS: [&str; 14] = [
    "0",
    "1",
    "-1",
    "3",
    "65535",
    "4294967295",
    "4294967296",
    "9007199254740993",
    "18446744073709551616",
    "1e308",
    "0.5",
    "-0",
    "99999999",
    "12000001",
];

/// Strings that change an accessor, a mode or a uri when they replace one.
const HOSTILE_STRINGS: [&str; 9] = [
    "\"VEC2\"",
    "\"SCALAR\"",
    "\"MAT4\"",
    "\"\"",
    "\"data:application/octet-stream;base64,AAAA\"",
    "\"data:,x\"",
    "\"../../x.bin\"",
    "null",
    "[]",
];

/// A glTF seed: its JSON and BIN kept apart, so that mutations can edit the
/// JSON and rebuild consistent chunk lengths, or edit the raw bytes.
struct GltfSeed {
    name: &'static str,
    json: String,
    bin: Option<Vec<u8>>,
    /// Written as a .gltf (JSON alone) rather than as a GLB.
    text: bool,
    /// Files beside it, by name.
    files: Vec<(&'static str, Vec<u8>)>,
    /// The real files, a hundred times slower to read than the crafted ones.
    big: bool,
}

impl GltfSeed {
    fn bytes(&self, json: &str) -> Vec<u8> {
        if self.text {
            json.as_bytes().to_vec()
        } else {
            glb(json, self.bin.as_deref())
        }
    }

    fn file_name(&self) -> &'static str {
        if self.text {
            "h.gltf"
        } else {
            "h.glb"
        }
    }
}

/// The crafted quad (GLB, .gltf with data: URIs, a sparse strip), and the
/// Lee Perry-Smith GLB and Suzanne .gltf from ../shared/heads when there.
fn gltf_seeds() -> Vec<GltfSeed> {
    let albedo = png(image::DynamicImage::new_rgba8(2, 2));
    let quad_files = vec![("albedo map.png", albedo.clone())];
    let mut seeds = vec![
        GltfSeed {
            name: "quad.glb",
            json: quad_json(),
            bin: Some(quad_bin()),
            text: false,
            files: quad_files.clone(),
            big: false,
        },
        GltfSeed {
            name: "quad.gltf",
            json: QUAD_JSON.replace(
                " BUFFER",
                &format!(
                    ", \"uri\": \"data:application/octet-stream;base64,{}\"",
                    base64(&quad_bin())
                ),
            ),
            bin: None,
            text: true,
            files: quad_files.clone(),
            big: false,
        },
        GltfSeed {
            name: "quad-sparse-strip.glb",
            json: quad_json()
                .replace("\"indices\": 3,", "\"indices\": 3, \"mode\": 5,")
                .replace(
                    "\"count\": 4, \"type\": \"VEC3\"}",
                    "\"count\": 4, \"type\": \"VEC3\", \"sparse\": {\"count\": 1, \
                     \"indices\": {\"bufferView\": 3, \"componentType\": 5121}, \
                     \"values\": {\"bufferView\": 0}}}",
                ),
            bin: Some(quad_bin()),
            text: false,
            files: quad_files,
            big: false,
        },
    ];
    let heads = Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/heads");
    match std::fs::read(heads.join("lee_perry_smith/original/LeePerrySmith.glb")) {
        Ok(bytes) => {
            let json_len = u32::from_le_bytes(bytes[12..16].try_into().unwrap()) as usize;
            let json = String::from_utf8(bytes[20..20 + json_len].to_vec()).unwrap();
            let bin = bytes[20 + json_len + 8..].to_vec();
            seeds.push(GltfSeed {
                name: "LeePerrySmith.glb",
                json,
                bin: Some(bin),
                text: false,
                files: Vec::new(),
                big: true,
            });
        }
        Err(_) => eprintln!("note: the Lee Perry-Smith GLB is absent: not fuzzed"),
    }
    let suzanne = heads.join("suzanne/original");
    match (
        std::fs::read_to_string(suzanne.join("Suzanne.gltf")),
        std::fs::read(suzanne.join("Suzanne.bin")),
    ) {
        (Ok(json), Ok(bin)) => seeds.push(GltfSeed {
            name: "Suzanne.gltf",
            json,
            bin: None,
            text: true,
            files: vec![("Suzanne.bin", bin), ("Suzanne_BaseColor.png", albedo)],
            big: true,
        }),
        _ => eprintln!("note: Suzanne's .gltf is absent: not fuzzed"),
    }
    seeds
}

/// One mutated file from `seed`, and what was done to it.
fn mutate_gltf(seed: &GltfSeed, rng: &mut Rng) -> (Vec<u8>, String) {
    match rng.below(8) {
        0 => {
            // Replace a number in the JSON.
            let json = &seed.json;
            let starts: Vec<usize> = json
                .char_indices()
                .filter(|&(i, c)| {
                    c.is_ascii_digit() && (i == 0 || !json.as_bytes()[i - 1].is_ascii_digit())
                })
                .map(|(i, _)| i)
                .collect();
            let at = starts[rng.below(starts.len())];
            let end = json[at..]
                .find(|c: char| !(c.is_ascii_digit() || c == '.' || c == 'e' || c == '-'))
                .map_or(json.len(), |e| at + e);
            let number = HOSTILE_NUMBERS[rng.below(HOSTILE_NUMBERS.len())];
            let edited = format!("{}{number}{}", &json[..at], &json[end..]);
            (seed.bytes(&edited), format!("number at {at} -> {number}"))
        }
        1 => {
            // Replace a string value (or a whole value) in the JSON.
            let json = &seed.json;
            let quotes: Vec<usize> = json.match_indices(": \"").map(|(i, _)| i + 2).collect();
            let quotes = if quotes.is_empty() {
                json.match_indices(":\"").map(|(i, _)| i + 1).collect()
            } else {
                quotes
            };
            if quotes.is_empty() {
                return (seed.bytes(json), "unchanged".to_owned());
            }
            let at = quotes[rng.below(quotes.len())];
            let end = json[at + 1..].find('"').map_or(json.len(), |e| at + e + 2);
            let value = HOSTILE_STRINGS[rng.below(HOSTILE_STRINGS.len())];
            let edited = format!("{}{value}{}", &json[..at], &json[end..]);
            (seed.bytes(&edited), format!("string at {at} -> {value}"))
        }
        2 => {
            // Delete a stretch of the JSON (a member, a bracket, half a key).
            let json = seed.json.as_bytes();
            let at = rng.below(json.len());
            let len = 1 + rng.below(40);
            let mut edited = json[..at].to_vec();
            edited.extend_from_slice(&json[(at + len).min(json.len())..]);
            let edited = String::from_utf8_lossy(&edited).into_owned();
            (seed.bytes(&edited), format!("JSON cut {at}+{len}"))
        }
        3 => {
            // Bit flips anywhere.
            let mut bytes = seed.bytes(&seed.json);
            let flips = 1 + rng.below(8);
            for _ in 0..flips {
                let at = rng.below(bytes.len());
                bytes[at] ^= 1 << rng.below(8);
            }
            (bytes, format!("{flips} bit flips"))
        }
        4 => {
            // Truncation.
            let bytes = seed.bytes(&seed.json);
            let at = rng.below(bytes.len());
            (bytes[..at].to_vec(), format!("truncated at {at}"))
        }
        5 if !seed.text => {
            // A length field: the header's, or a chunk's.
            let mut bytes = seed.bytes(&seed.json);
            let json_len = u32::from_le_bytes(bytes[12..16].try_into().unwrap()) as usize;
            let fields = [8, 12, 20 + json_len];
            let field = fields[rng.below(fields.len())];
            let old = u32::from_le_bytes(bytes[field..field + 4].try_into().unwrap());
            let new = match rng.below(6) {
                0 => 0,
                1 => old.wrapping_add(1 + rng.below(8) as u32),
                2 => old.wrapping_sub(1 + rng.below(8) as u32),
                3 => u32::MAX,
                4 => 0x7FFF_FFFF,
                _ => rng.next() as u32,
            };
            bytes[field..field + 4].copy_from_slice(&new.to_le_bytes());
            (bytes, format!("length at {field}: {old} -> {new}"))
        }
        6 => {
            // Random bytes over a stretch.
            let mut bytes = seed.bytes(&seed.json);
            let at = rng.below(bytes.len());
            let len = 1 + rng.below(16);
            for b in bytes.iter_mut().skip(at).take(len) {
                *b = rng.next() as u8;
            }
            (bytes, format!("random bytes {at}+{len}"))
        }
        _ => {
            // Splice: a stretch copied over another.
            let mut bytes = seed.bytes(&seed.json);
            let from = rng.below(bytes.len());
            let to = rng.below(bytes.len());
            let len = (1 + rng.below(64))
                .min(bytes.len() - from)
                .min(bytes.len() - to);
            let piece = bytes[from..from + len].to_vec();
            bytes[to..to + len].copy_from_slice(&piece);
            (bytes, format!("splice {from}+{len} -> {to}"))
        }
    }
}

/// What the reader gives must be sound: every index in range, the arrays
/// paired one to one.
fn check_gltf(head: &GltfHead) -> Result<(), TestCaseError> {
    let n = head.positions.len();
    prop_assert!(!head.indices.is_empty() && head.indices.len().is_multiple_of(3));
    prop_assert!(head.indices.iter().all(|&i| (i as usize) < n));
    prop_assert!(head.normals.as_ref().is_none_or(|v| v.len() == n));
    prop_assert!(head.uvs.as_ref().is_none_or(|v| v.len() == n));
    prop_assert!(head.notes.iter().all(|l| !l.contains('\n')));
    Ok(())
}

/// The reader alone, then the whole `--head` path from a table of files in
/// memory (as the web page hands them over): the mesh repaired and fitted,
/// the textures decoded, the layers derived. Each loads soundly or fails
/// with one line naming the file, within [`CASE_TIMEOUT`].
#[test]
fn fuzz_gltf_import() {
    let seeds = gltf_seeds();
    let (big, small): (Vec<usize>, Vec<usize>) = (0..seeds.len()).partition(|&i| seeds[i].big);
    // The real files a fifth of the time, so they get a share of the cases
    // without taking most of the budget.
    let pick = move |choice: u8, k: usize| {
        if !big.is_empty() && choice.is_multiple_of(5) {
            big[k % big.len()]
        } else {
            small[k % small.len()]
        }
    };
    let seeds = &seeds;
    fuzz(
        "gltf_import",
        (any::<u8>(), any::<usize>(), any::<u64>()),
        |&(c, k, seed)| {
            let s = &seeds[pick(c, k)];
            let (bytes, what) = mutate_gltf(s, &mut Rng(seed | 1));
            format!("{} ({what}), {} bytes:\n{bytes:02x?}", s.name, bytes.len())
        },
        |&(c, k, seed)| {
            let s = &seeds[pick(c, k)];
            let (bytes, what) = mutate_gltf(s, &mut Rng(seed | 1));
            let start = Instant::now();
            let resolve = |uri: &str| match s.files.iter().find(|(name, _)| *name == uri) {
                Some((_, bytes)) => Ok(bytes.clone()),
                None => Err(format!("no file '{uri}' in the fuzz run")),
            };
            match parse_with(&bytes, &resolve, &Limits::DEFAULT) {
                Ok(head) => check_gltf(&head)?,
                Err(e) => prop_assert!(!e.is_empty() && !e.contains('\n'), "{}", e),
            }
            let mut table = Table::new();
            let dir = Path::new("fuzz");
            table.insert(dir.join(s.file_name()), bytes);
            for (name, file) in &s.files {
                table.insert(dir.join(name), file.clone());
            }
            let result = skin_sample::assets::load::user_head_from(
                &table,
                &dir.join(s.file_name()),
                &SourceFiles::default(),
                &mut Phases::new(Clock::start()),
            );
            match result {
                Ok(head) => check_mesh(&head.mesh)?,
                Err(e) => one_line_naming(&e, dir)?,
            }
            let took = start.elapsed();
            prop_assert!(
                took < CASE_TIMEOUT,
                "{} ({}): {:?}, a hang",
                s.name,
                what,
                took
            );
            Ok(())
        },
    );
}

/// `value` as JSON text, for the round trip.
fn write_json(value: &Value, out: &mut String) {
    match value {
        Value::Null => out.push_str("null"),
        Value::Bool(b) => out.push_str(if *b { "true" } else { "false" }),
        // Debug prints the shortest text that reads back to the same f64.
        Value::Number(x) => out.push_str(&format!("{x:?}")),
        Value::String(s) => out.push_str(&json::string(s)),
        Value::Array(items) => {
            out.push('[');
            for (i, item) in items.iter().enumerate() {
                if i > 0 {
                    out.push(',');
                }
                write_json(item, out);
            }
            out.push(']');
        }
        Value::Object(members) => {
            out.push('{');
            for (i, (key, item)) in members.iter().enumerate() {
                if i > 0 {
                    out.push(',');
                }
                out.push_str(&json::string(key));
                out.push(':');
                write_json(item, out);
            }
            out.push('}');
        }
    }
}

/// Pieces of JSON syntax that, inserted anywhere, make near misses.
const JSON_TOKENS: [&[u8]; 24] = [
    b"\"",
    b"\\",
    b"\\u",
    b"\\uD800",
    b"\\uDC00",
    b"\\uD83D\\uDE00",
    b",",
    b":",
    b"[",
    b"]",
    b"{",
    b"}",
    b"-",
    b"01",
    b".",
    b"e+",
    b"1e400",
    b"tru",
    b"\x00",
    b"\x1f",
    b"\xff",
    b"\xed\xa0\x80",
    b"\xef\xbb\xbf",
    b"NaN",
];

/// The JSON reader (glTF documents, the tools' own lines): mutated text
/// parses or fails with one line at a byte offset inside the text; what
/// parses, written back, parses to the same value.
#[test]
fn fuzz_json() {
    let texts = vec![
        quad_json().into_bytes(),
        br#"{"a":[1,-2.5e3,"x\u00e9\ud83d\ude00",true,null,{}],"b":"","c":[[[]]]}"#.to_vec(),
    ];
    let edits =
        proptest::collection::vec((any::<usize>(), 0u8..3, any::<usize>(), any::<u8>()), 1..4);
    let texts = &texts;
    let mutated = move |(t, edits): &(usize, Vec<(usize, u8, usize, u8)>)| {
        let mut text = texts[t % texts.len()].clone();
        for &(at, op, k, b) in edits {
            let at = at % (text.len() + 1);
            match op {
                0 => {
                    let token = JSON_TOKENS[k % JSON_TOKENS.len()];
                    text.splice(at..at, token.iter().copied());
                }
                1 => {
                    let end = (at + 1 + k % 5).min(text.len());
                    text.drain(at.min(end)..end);
                }
                _ => {
                    if let Some(c) = text.get_mut(at) {
                        *c = b;
                    }
                }
            }
        }
        text
    };
    fuzz(
        "json",
        (any::<usize>(), edits),
        |case| String::from_utf8_lossy(&mutated(case)).into_owned(),
        |case| {
            let text = mutated(case);
            match json::parse(&text) {
                Ok(value) => {
                    let mut again = String::new();
                    write_json(&value, &mut again);
                    let back = json::parse(again.as_bytes());
                    prop_assert_eq!(back.as_ref(), Ok(&value));
                }
                Err(e) => {
                    prop_assert!(e.offset <= text.len());
                    prop_assert!(!e.to_string().contains('\n'), "{}", e);
                }
            }
            Ok(())
        },
    );
}

// ------------------------------------------------------------ regressions

/// Every file in tests/fuzz_regressions/: an input that once made the
/// loader panic or return something unsound. By extension: .obj through
/// load_obj (its .mtl siblings come along), .glb/.gltf through the head
/// path, .png/.jpg through the decoder.
#[test]
fn fuzz_regressions_stay_fixed() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fuzz_regressions");
    let mut ran = 0;
    let mut entries: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.unwrap().path())
        .collect();
    entries.sort();
    for path in entries {
        let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("");
        let name = path.display().to_string();
        match ext {
            "obj" => {
                let r = catch_unwind(|| load_obj(&path))
                    .unwrap_or_else(|_| panic!("{name}: load_obj panicked"));
                match r {
                    Ok(l) => check_mesh(&l.mesh).unwrap_or_else(|e| panic!("{name}: {e}")),
                    Err(e) => {
                        let line = e.to_string();
                        assert!(line.starts_with(&name) && !line.contains('\n'), "{line}");
                    }
                }
                let r = catch_unwind(|| {
                    skin_sample::assets::load::user_head(&path, &SourceFiles::default())
                })
                .unwrap_or_else(|_| panic!("{name}: user_head panicked"));
                if let Err(e) = r {
                    assert!(!e.contains('\n'), "{e}");
                }
            }
            "glb" | "gltf" => {
                let r = catch_unwind(|| {
                    skin_sample::assets::load::user_head(&path, &SourceFiles::default())
                })
                .unwrap_or_else(|_| panic!("{name}: user_head panicked"));
                match r {
                    Ok(head) => check_mesh(&head.mesh).unwrap_or_else(|e| panic!("{name}: {e}")),
                    Err(e) => assert!(e.starts_with(&name) && !e.contains('\n'), "{e}"),
                }
            }
            "png" | "jpg" => {
                let bytes = std::fs::read(&path).unwrap();
                let r = catch_unwind(|| decode_image(&bytes, &path))
                    .unwrap_or_else(|_| panic!("{name}: decode_image panicked"));
                if let Err(e) = r {
                    assert!(!e.to_string().contains('\n'), "{e}");
                }
            }
            _ => continue,
        }
        ran += 1;
    }
    assert!(ran > 0, "no regression inputs in {}", dir.display());
}

/// Found by `fuzz_mesh_and_tangents` (seed 1797281349255353233), shrunk:
/// a given normal nearly parallel to the summed tangent left the tangent
/// 1.6e-4 off orthogonal after one Gram-Schmidt pass (src/assets/mesh/tangents.rs now
/// makes two).
#[test]
fn found_tangent_nearly_parallel_to_its_normal() {
    let positions = [
        Vec3::new(0.0, 0.0, 0.0),
        Vec3::new(0.0, 90.87739, 0.0),
        Vec3::new(0.0, 0.0, 88.75933),
        Vec3::ZERO,
        Vec3::ZERO,
    ];
    let normals = [
        Vec3::ZERO,
        Vec3::ZERO,
        Vec3::new(0.0, 1.6004534e18, 9.963048e21),
        Vec3::ZERO,
        Vec3::ZERO,
    ];
    let indices = [
        0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 6, 5, 5, 6, 0, 3, 6, 5, 2, 0, 5,
        4, 4, 0, 1, 2, 0,
    ];
    let (mesh, _) = build_mesh(&positions, None, Some(&normals), &indices).unwrap();
    check_mesh(&mesh).unwrap();
}
