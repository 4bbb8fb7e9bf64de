//! Bad input never panics: it loads with notes saying what was repaired, or
//! fails with a one-line `PATH: problem` error.
//!
//! Table-driven cases for OBJ, MTL and image files written to a temporary
//! folder, then property tests that feed malformed OBJ text and arbitrary
//! arrays through the loader and the generators.

mod common;

use std::io::Cursor;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::{Path, PathBuf};

use glam::{Vec2, Vec3};
use proptest::prelude::*;
use proptest::test_runner::Config;
use skin_sample::assets::import::images::{decode_image, load_image, Image};
use skin_sample::assets::import::obj::{load_obj, LoadedObj};
use skin_sample::assets::mesh::build::build_mesh;
use skin_sample::assets::mesh::tangents::{generate_normals, generate_tangents, unit};
use skin_sample::assets::mesh::Mesh;

/// Unit length and orthogonality bound for generated frames, as in heads.rs.
const FRAME_TOLERANCE: f32 = 1e-4;

fn scratch_dir(case: &str) -> PathBuf {
    common::scratch_dir("bad-input", case)
}

/// Every value finite, every index in range, every frame orthonormal.
fn assert_mesh_sound(mesh: &Mesh, what: &str) {
    let n = mesh.positions.len();
    assert!(mesh.triangle_count() > 0, "{what}: no triangles");
    assert_eq!(mesh.indices.len() % 3, 0, "{what}");
    assert!(mesh.indices.iter().all(|&i| (i as usize) < n), "{what}");
    assert_eq!(mesh.normals.len(), n, "{what}");
    assert_eq!(mesh.uvs.len(), n, "{what}");
    assert_eq!(mesh.tangents.len(), n, "{what}");
    assert!(mesh.positions.iter().all(|p| p.is_finite()), "{what}");
    assert!(mesh.uvs.iter().all(|uv| uv.is_finite()), "{what}");
    for (nrm, t) in mesh.normals.iter().zip(&mesh.tangents) {
        let xyz = t.truncate();
        assert!(nrm.is_finite() && t.is_finite(), "{what}: {nrm} {t}");
        assert!(
            (nrm.length() - 1.0).abs() < FRAME_TOLERANCE,
            "{what}: {nrm}"
        );
        assert!((xyz.length() - 1.0).abs() < FRAME_TOLERANCE, "{what}: {t}");
        assert!(xyz.dot(*nrm).abs() < FRAME_TOLERANCE, "{what}: {nrm} {t}");
        assert!(t.w == 1.0 || t.w == -1.0, "{what}: {t}");
    }
}

// ---------------------------------------------------------------- OBJ table

/// What a case must do.
enum Expect {
    /// Loads, with this many triangles, and some note containing the text.
    Loads {
        triangles: usize,
        note: Option<&'static str>,
    },
    /// Fails with an error naming the file and containing the text.
    Fails(&'static str),
}

struct ObjCase {
    name: &'static str,
    /// Files to write: (name, contents). The first is the one loaded, unless
    /// `load` names another.
    files: Vec<(&'static str, Vec<u8>)>,
    load: Option<&'static str>,
    expect: Expect,
}

const SQUARE: &str = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n\
vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nvn 0 0 1\n\
f 1/1/1 2/2/1 3/3/1\nf 1/1/1 3/3/1 4/4/1\n";

fn loads(triangles: usize, note: &'static str) -> Expect {
    Expect::Loads {
        triangles,
        note: Some(note),
    }
}

fn random_bytes(count: usize, seed: u64) -> Vec<u8> {
    // A fixed LCG (Knuth's MMIX constants): the same "random" file every run.
    let mut state = seed;
    (0..count)
        .map(|_| {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (state >> 56) as u8
        })
        .collect()
}

fn png_bytes(img: image::DynamicImage) -> Vec<u8> {
    let mut bytes = Vec::new();
    img.write_to(&mut Cursor::new(&mut bytes), image::ImageFormat::Png)
        .unwrap();
    bytes
}

fn obj_cases() -> Vec<ObjCase> {
    let tiny_png = png_bytes(image::DynamicImage::new_rgba8(1, 1));
    let textured = format!("mtllib skin.mtl\nusemtl skin\n{SQUARE}");
    let case = |name, files: Vec<(&'static str, Vec<u8>)>, expect| ObjCase {
        name,
        files,
        load: None,
        expect,
    };
    let text = |s: &str| s.as_bytes().to_vec();
    vec![
        case("missing file", vec![], Expect::Fails("cannot open")),
        case("empty file", vec![("a.obj", vec![])], Expect::Fails("empty file")),
        case(
            "only whitespace and NULs",
            vec![("a.obj", b" \r\n\t\0\n".to_vec())],
            Expect::Fails("empty file"),
        ),
        case(
            "random binary",
            vec![("a.obj", random_bytes(4096, 7))],
            Expect::Fails("is this an OBJ file?"),
        ),
        case(
            "a PNG renamed .obj",
            vec![("a.obj", tiny_png.clone())],
            Expect::Fails("this is a PNG image, not an OBJ file"),
        ),
        case(
            "a GLB renamed .obj",
            vec![("a.obj", b"glTF\x02\0\0\0....".to_vec())],
            Expect::Fails("binary glTF"),
        ),
        case(
            "vertices but no faces",
            vec![("a.obj", text("v 0 0 0\nv 1 0 0\nv 0 1 0\n"))],
            Expect::Fails("no faces found (3 v"),
        ),
        case(
            "truncated in a face line",
            vec![("a.obj", text(&SQUARE[..SQUARE.len() - 10]))],
            loads(1, "fewer than 3 corners"),
        ),
        case(
            "truncated in a vertex line",
            vec![("a.obj", text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nv 1 1"))],
            loads(1, "unreadable v lines"),
        ),
        case(
            "NUL bytes and CRLF",
            vec![("a.obj", [SQUARE.replace('\n', "\r\n").as_bytes(), b"\0\0"].concat())],
            loads(2, "2 NUL bytes ignored"),
        ),
        case(
            "CR-only line ends and a line continuation",
            vec![("a.obj", text("v 0 0 0\rv 1 0 0\rv 0 1 0\rf 1 \\\r2 3\r"))],
            loads(1, "no normals"),
        ),
        case(
            "n-gons: a pentagon and a hexagon",
            vec![(
                "a.obj",
                text(
                    "v 0 0 0\nv 2 0 0\nv 3 1 0\nv 1 3 0\nv -1 1 0\n\
                     v 0 0 1\nv 2 0 1\nv 3 1 1\nv 2 2 1\nv 0 2 1\nv -1 1 1\n\
                     f 1 2 3 4 5\nf 6 7 8 9 10 11\n",
                ),
            )],
            loads(7, "no UVs"),
        ),
        case(
            "face indices past the end",
            vec![("a.obj", text(&format!("{SQUARE}f 1 2 99\n")))],
            loads(2, "faces indexing past the end"),
        ),
        case(
            "index 0, huge and too negative indices",
            vec![(
                "a.obj",
                text(&format!(
                    "{SQUARE}f 0 1 2\nf 1 2 99999999999999999999999\nf -100 1 2\nf 1 2 x\n"
                )),
            )],
            loads(2, "4 faces with unreadable or out-of-range indices"),
        ),
        case(
            "relative indices",
            vec![("a.obj", text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf -3 -2 -1\n"))],
            loads(1, "no normals"),
        ),
        case(
            "every face out of range",
            vec![("a.obj", text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n"))],
            Expect::Fails("no faces left"),
        ),
        case(
            "no UVs",
            vec![("a.obj", text("v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\nf 1//1 2//1 3//1\n"))],
            loads(1, "no UVs: projected cylindrically"),
        ),
        case(
            "no normals",
            vec![("a.obj", text("v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nf 1/1 2/2 3/3\n"))],
            loads(1, "no normals: generated"),
        ),
        case(
            "some corners without vt or vn",
            vec![("a.obj", text(&format!("{SQUARE}v 2 0 0\nf 2 5 3\n")))],
            loads(3, "some face corners have a vt and others not"),
        ),
        case(
            "NaN and Inf coordinates",
            vec![(
                "a.obj",
                text(&format!("{SQUARE}v NaN 0 0\nv inf 1 0\nv 1e39 0 0\nf 1 2 5\nf 6 2 3\nf 7 1 2\n")),
            )],
            loads(2, "3 triangles with NaN, infinite"),
        ),
        case(
            "NaN UVs and normals",
            vec![(
                "a.obj",
                text("v 0 0 0\nv 1 0 0\nv 0 1 0\nvt nan 0\nvt 1 0\nvt 0 1\nvn 0 0 0\nvn inf 0 1\n\
                      f 1/1/1 2/2/2 3/3/1\n"),
            )],
            loads(1, "non-finite UVs set to (0, 0)"),
        ),
        case(
            "degenerate triangles",
            vec![(
                "a.obj",
                text(&format!("{SQUARE}v 2 0 0\nv 3 0 0\nf 1 1 2\nf 1 2 5\nf 1 5 6\n")),
            )],
            loads(2, "3 degenerate (zero-area) triangles dropped"),
        ),
        case(
            "only degenerate triangles",
            vec![("a.obj", text("v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\n"))],
            Expect::Fails("no usable triangles"),
        ),
        case(
            "zero-UV-area triangles",
            vec![("a.obj", text("v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0.5 0.5\nf 1/1 2/1 3/1\n"))],
            loads(1, "1 triangles with zero UV area"),
        ),
        case(
            "3-component UVs, w, double and trailing spaces, vertex colours",
            vec![(
                "a.obj",
                text("v  0 0 0 1 \nv  2 0 0 2\nv 0 1 0 0.5 0.5 0.5\nvt 0 0 0 \nvt 1 0 0\nvt 0 1 0\n\
                      f 1/1  2/2 3/3 \n"),
            )],
            Expect::Loads {
                triangles: 1,
                note: None,
            },
        ),
        case(
            "garbage lines between good ones",
            vec![("a.obj", [SQUARE.as_bytes(), b"\xff\xfe junk\nvx 1 2\n"].concat())],
            loads(2, "lines not understood"),
        ),
        case(
            "mtllib names a missing file",
            vec![("a.obj", text(&format!("mtllib nowhere.mtl\n{SQUARE}")))],
            loads(2, "material library nowhere.mtl not found"),
        ),
        case(
            "MTL that tobj would panic on (Kd with two numbers)",
            vec![
                ("a.obj", text(&textured)),
                ("skin.mtl", text("newmtl skin\nKd 1 1\nNs abc\nillum x\nmap_Kd skin.png\n")),
                ("skin.png", tiny_png.clone()),
            ],
            loads(2, "unreadable lines in"),
        ),
        case(
            "MTL is random binary",
            vec![("a.obj", text(&textured)), ("skin.mtl", random_bytes(2048, 3))],
            Expect::Loads {
                triangles: 2,
                note: None,
            },
        ),
        case(
            "MTL names a missing texture",
            vec![
                ("a.obj", text(&textured)),
                ("skin.mtl", text("newmtl skin\nmap_Kd gone.png\nnorm gone_n.png\n")),
            ],
            loads(2, "texture 'gone.png' not found"),
        ),
        case(
            "texture options, Windows path, wrong case",
            vec![
                ("a.obj", text(&textured)),
                (
                    "skin.mtl",
                    text("newmtl skin\nmap_Kd -s 1 1 1 -bm 0.5 C:\\art\\Skin.PNG\nmap_Kn normal.png\nbump height.png\n"),
                ),
                ("skin.png", tiny_png.clone()),
                ("normal.png", tiny_png.clone()),
                ("height.png", tiny_png.clone()),
            ],
            Expect::Loads {
                triangles: 2,
                note: None,
            },
        ),
        case(
            "no mtllib but a sibling MTL",
            vec![
                ("a.obj", text(SQUARE)),
                ("a.mtl", text("newmtl skin\nmap_Kd skin.png\n")),
                ("skin.png", tiny_png.clone()),
            ],
            loads(2, "no mtllib line; using a.mtl"),
        ),
        ObjCase {
            name: "a folder instead of a file",
            files: vec![("a.obj/inner.txt", vec![b'x'])],
            load: Some("a.obj"),
            expect: Expect::Fails("is a folder"),
        },
    ]
}

fn check_obj_case(case: &ObjCase) {
    let dir = scratch_dir("obj");
    for (name, bytes) in &case.files {
        let path = dir.join(name);
        std::fs::create_dir_all(path.parent().unwrap()).unwrap();
        std::fs::write(path, bytes).unwrap();
    }
    let target = case
        .load
        .or(case.files.first().map(|f| f.0))
        .unwrap_or("missing.obj");
    let path = dir.join(target);
    let result = catch_unwind(AssertUnwindSafe(|| load_obj(&path)))
        .unwrap_or_else(|_| panic!("case '{}' panicked", case.name));
    match (&case.expect, result) {
        (Expect::Loads { triangles, note }, Ok(loaded)) => {
            let LoadedObj { mesh, notes, .. } = &loaded;
            assert_mesh_sound(mesh, case.name);
            assert_eq!(
                mesh.triangle_count(),
                *triangles,
                "{}: {notes:#?}",
                case.name
            );
            assert!(notes.iter().all(|n| !n.contains('\n')), "{}", case.name);
            if let Some(note) = note {
                assert!(
                    notes.iter().any(|n| n.contains(note)),
                    "{}: no note with '{note}' in {notes:#?}",
                    case.name
                );
            }
            if case.name.starts_with("texture options") {
                assert!(loaded.albedo.is_some(), "{}: {notes:#?}", case.name);
                // norm/map_Kn is the normal map even when a bump map follows.
                let normal = loaded.normal_map.as_ref().unwrap();
                assert!(normal.ends_with("normal.png"), "{}", normal.display());
            }
        }
        (Expect::Fails(problem), Err(e)) => {
            let line = e.to_string();
            assert_eq!(e.path, path, "{}", case.name);
            assert!(line.starts_with(&path.display().to_string()), "{line}");
            assert!(
                line.contains(problem),
                "{}: '{line}' lacks '{problem}'",
                case.name
            );
            assert!(!line.contains('\n'), "{}: not one line: {line}", case.name);
        }
        (Expect::Loads { .. }, Err(e)) => panic!("{}: expected to load, got {e}", case.name),
        (Expect::Fails(problem), Ok(l)) => {
            panic!("{}: expected '{problem}', loaded {:?}", case.name, l.notes)
        }
    }
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn bad_obj_files_load_with_notes_or_fail_with_one_line() {
    for case in obj_cases() {
        check_obj_case(&case);
    }
}

// -------------------------------------------------------------- image table

enum ImageExpect {
    /// Decodes to this size; the bottom-left texel (row 0) is this colour.
    Decodes {
        size: (u32, u32),
        bottom_left: [u8; 4],
    },
    Fails(&'static str),
    /// Either is fine, as long as it does not panic: a corrupt body may or
    /// may not get past the decoder's checks.
    DecodesOrFails,
}

struct ImageCase {
    name: &'static str,
    /// None: the file is not written at all.
    bytes: Option<Vec<u8>>,
    expect: ImageExpect,
}

/// A picture whose bottom row is `bottom` and every other row `top`, to
/// check the flip to bottom-up rows.
fn two_tone(width: u32, height: u32, top: [u8; 4], bottom: [u8; 4]) -> image::RgbaImage {
    image::RgbaImage::from_fn(width, height, |_, y| {
        image::Rgba(if y == height - 1 { bottom } else { top })
    })
}

fn image_cases() -> Vec<ImageCase> {
    use image::DynamicImage as D;
    let red = [255, 0, 0, 255];
    let blue = [0, 0, 255, 255];
    let rgba = D::ImageRgba8(two_tone(3, 5, red, blue));
    let good_png = png_bytes(rgba.clone());
    let decodes = |size, bottom_left| ImageExpect::Decodes { size, bottom_left };
    let mut jpeg = Vec::new();
    D::ImageRgb8(rgba.to_rgb8())
        .write_to(&mut Cursor::new(&mut jpeg), image::ImageFormat::Jpeg)
        .unwrap();
    let mut grey_jpeg = Vec::new();
    D::ImageLuma8(rgba.to_luma8())
        .write_to(&mut Cursor::new(&mut grey_jpeg), image::ImageFormat::Jpeg)
        .unwrap();
    // Luma of pure blue, ITU-R BT.709 weights as the image crate uses them.
    let blue_luma = rgba.to_luma8().get_pixel(0, 4).0[0];
    vec![
        ImageCase {
            name: "missing",
            bytes: None,
            expect: ImageExpect::Fails("cannot open"),
        },
        ImageCase {
            name: "empty",
            bytes: Some(vec![]),
            expect: ImageExpect::Fails("empty file"),
        },
        ImageCase {
            name: "text named .png",
            bytes: Some(b"this is not an image\n".to_vec()),
            expect: ImageExpect::Fails("not a PNG or JPEG"),
        },
        ImageCase {
            name: "truncated PNG",
            bytes: Some(good_png[..good_png.len() / 2].to_vec()),
            expect: ImageExpect::Fails("cannot decode"),
        },
        ImageCase {
            name: "PNG with a corrupt body",
            bytes: Some({
                // Keep the signature and IHDR (33 bytes) and the last 12 (IEND).
                let mut b = good_png.clone();
                let body = 33..b.len() - 12;
                let noise = random_bytes(body.len(), 11);
                b[body].copy_from_slice(&noise);
                b
            }),
            expect: ImageExpect::DecodesOrFails,
        },
        ImageCase {
            name: "PNG header claiming 100000 x 100000",
            bytes: Some({
                let mut b = png_bytes(D::new_rgba8(1, 1));
                b[16..20].copy_from_slice(&100_000u32.to_be_bytes());
                b[20..24].copy_from_slice(&100_000u32.to_be_bytes());
                b
            }),
            expect: ImageExpect::Fails("cannot decode"),
        },
        ImageCase {
            name: "1x1",
            bytes: Some(png_bytes(D::ImageRgba8(two_tone(1, 1, red, blue)))),
            expect: decodes((1, 1), blue),
        },
        ImageCase {
            name: "non-power-of-two RGBA",
            bytes: Some(good_png.clone()),
            expect: decodes((3, 5), blue),
        },
        ImageCase {
            name: "16-bit RGB",
            bytes: Some(png_bytes(D::ImageRgb16(rgba.to_rgb16()))),
            expect: decodes((3, 5), blue),
        },
        ImageCase {
            name: "16-bit RGBA",
            bytes: Some(png_bytes(D::ImageRgba16(rgba.to_rgba16()))),
            expect: decodes((3, 5), blue),
        },
        ImageCase {
            name: "16-bit grey",
            bytes: Some(png_bytes(D::ImageLuma16(rgba.to_luma16()))),
            expect: decodes((3, 5), [blue_luma, blue_luma, blue_luma, 255]),
        },
        ImageCase {
            name: "8-bit grey",
            bytes: Some(png_bytes(D::ImageLuma8(rgba.to_luma8()))),
            expect: decodes((3, 5), [blue_luma, blue_luma, blue_luma, 255]),
        },
        ImageCase {
            name: "grey + alpha",
            bytes: Some(png_bytes(D::ImageLumaA8(
                D::ImageRgba8(two_tone(3, 5, red, [0, 0, 255, 7])).to_luma_alpha8(),
            ))),
            expect: decodes((3, 5), [blue_luma, blue_luma, blue_luma, 7]),
        },
        ImageCase {
            name: "RGB",
            bytes: Some(png_bytes(D::ImageRgb8(rgba.to_rgb8()))),
            expect: decodes((3, 5), blue),
        },
        ImageCase {
            name: "JPEG",
            bytes: Some(jpeg),
            expect: ImageExpect::Decodes {
                size: (3, 5),
                bottom_left: [0, 0, 0, 0],
            },
        },
        ImageCase {
            name: "grey JPEG",
            bytes: Some(grey_jpeg),
            expect: ImageExpect::Decodes {
                size: (3, 5),
                bottom_left: [0, 0, 0, 0],
            },
        },
    ]
}

#[test]
fn bad_images_decode_or_fail_with_one_line() {
    let dir = scratch_dir("images");
    for case in image_cases() {
        let path = dir.join(format!("{}.png", case.name.replace(' ', "_")));
        if let Some(bytes) = &case.bytes {
            std::fs::write(&path, bytes).unwrap();
        }
        let result = catch_unwind(|| load_image(&path))
            .unwrap_or_else(|_| panic!("image case '{}' panicked", case.name));
        match (&case.expect, result) {
            (ImageExpect::Decodes { size, bottom_left }, Ok(img)) => {
                assert_eq!((img.width, img.height), *size, "{}", case.name);
                assert_eq!(
                    img.rgba.len(),
                    (size.0 * size.1 * 4) as usize,
                    "{}",
                    case.name
                );
                // JPEG is lossy: only its size and the flip (bluer at row 0) count.
                if case.name.contains("JPEG") {
                    let top_row = ((size.1 - 1) * size.0 * 4) as usize;
                    let (bottom, top) = (&img.rgba[..4], &img.rgba[top_row..top_row + 4]);
                    assert!(bottom[0] < top[0], "{}: {bottom:?} vs {top:?}", case.name);
                } else {
                    // 16-bit channels round to 8 bits on their own path: 1 off is fine.
                    let close = img.rgba[..4]
                        .iter()
                        .zip(bottom_left)
                        .all(|(&a, &b)| a.abs_diff(b) <= 1);
                    assert!(
                        close,
                        "{}: {:?} vs {bottom_left:?}",
                        case.name,
                        &img.rgba[..4]
                    );
                }
            }
            (ImageExpect::Fails(problem), Err(e)) => {
                let line = e.to_string();
                assert!(line.starts_with(&path.display().to_string()), "{line}");
                assert!(
                    line.contains(problem),
                    "{}: '{line}' lacks '{problem}'",
                    case.name
                );
                assert!(!line.contains('\n'), "{line}");
            }
            (ImageExpect::DecodesOrFails, Ok(_)) => {}
            (ImageExpect::DecodesOrFails, Err(e)) => assert!(!e.to_string().contains('\n'), "{e}"),
            (ImageExpect::Decodes { .. }, Err(e)) => panic!("{}: {e}", case.name),
            (ImageExpect::Fails(p), Ok(_)) => panic!("{}: decoded, expected '{p}'", case.name),
        }
    }
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn decode_image_names_the_given_path() {
    let name = Path::new("textures/skin.png");
    let e = decode_image(b"\x89PNG\r\n\x1a\n broken", name).unwrap_err();
    assert_eq!(e.path, name);
    assert!(e.to_string().starts_with("textures/skin.png: "), "{e}");
}

// ----------------------------------------------------------- property tests

/// Mostly good numbers, so that many files load and the repairs run; the
/// rest NaN, infinities, overflow, subnormals and garbage.
fn number() -> impl Strategy<Value = String> {
    prop_oneof![
        12 => (-1000.0f32..1000.0).prop_map(|x| x.to_string()),
        2 => (-3i32..4).prop_map(|i| i.to_string()),
        1 => any::<f32>().prop_map(|x| x.to_string()),
        1 => prop_oneof![
            Just("NaN"),
            Just("inf"),
            Just("-inf"),
            Just("1e39"),
            Just("-0"),
            Just("1e-45"),
        ]
        .prop_map(str::to_owned),
        1 => "[a-z#/.+-]{0,3}",
    ]
}

/// Mostly indices of vertices that exist in a short file, then relative,
/// zero, huge, empty and garbage ones.
fn index() -> impl Strategy<Value = String> {
    prop_oneof![
        24 => (1i64..9).prop_map(|i| i.to_string()),
        4 => (-9i64..0).prop_map(|i| i.to_string()),
        1 => Just("0".to_owned()),
        1 => any::<i64>().prop_map(|i| i.to_string()),
        1 => Just(String::new()),
        1 => Just("99999999999999999999999".to_owned()),
        1 => "[a-z.]{1,2}",
    ]
}

fn corner() -> impl Strategy<Value = String> {
    prop_oneof![
        6 => index(),
        2 => (index(), index()).prop_map(|(v, vt)| format!("{v}/{vt}")),
        2 => (index(), index()).prop_map(|(v, vn)| format!("{v}//{vn}")),
        2 => (index(), index(), index()).prop_map(|(v, vt, vn)| format!("{v}/{vt}/{vn}")),
        1 => "[0-9/]{0,6}",
    ]
}

/// Eight good v, vt and vn lines that half the generated files start with,
/// so their faces have something to index.
const PRELUDE: &str = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nv 1 0 1\nv 1 1 1\nv 0 1 1\n\
vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nvt 0.5 0\nvt 0 0.5\nvt 0.5 0.5\nvt 1 0.5\n\
vn 0 0 1\nvn 0 1 0\nvn 1 0 0\nvn 0 0 -1\nvn 0 -1 0\nvn -1 0 0\nvn 0.6 0.8 0\nvn 0 0.6 0.8\n";

fn obj_line() -> impl Strategy<Value = String> {
    let numbers = |n: std::ops::Range<usize>| proptest::collection::vec(number(), n);
    prop_oneof![
        4 => numbers(2..6).prop_map(|n| format!("v {}", n.join(" "))),
        2 => numbers(0..4).prop_map(|n| format!("vt {}", n.join(" "))),
        2 => numbers(2..5).prop_map(|n| format!("vn {}", n.join("  "))),
        4 => proptest::collection::vec(corner(), 0..7).prop_map(|c| format!("f {} ", c.join(" "))),
        1 => "\\PC{0,24}",
        1 => prop_oneof![
            Just("g head"),
            Just("o x"),
            Just("usemtl"),
            Just("usemtl skin"),
            Just("mtllib nowhere.mtl"),
            Just("s off"),
            Just("# comment"),
            Just("f 1 2 3 \\"),
            Just("\0"),
        ]
        .prop_map(str::to_owned),
    ]
}

fn obj_text() -> impl Strategy<Value = Vec<u8>> {
    (
        prop_oneof![Just(""), Just(PRELUDE)],
        proptest::collection::vec(obj_line(), 0..48),
        prop_oneof![Just("\n"), Just("\r\n"), Just("\r")],
    )
        .prop_map(|(prelude, lines, end)| {
            (prelude.replace('\n', end) + &lines.join(end)).into_bytes()
        })
}

fn special_f32() -> impl Strategy<Value = f32> {
    prop_oneof![
        4 => -10.0f32..10.0,
        1 => any::<f32>(),
        1 => prop_oneof![
            Just(f32::NAN),
            Just(f32::INFINITY),
            Just(f32::NEG_INFINITY),
            Just(f32::MAX),
            Just(f32::MIN_POSITIVE),
            Just(0.0),
            Just(-0.0),
        ],
    ]
}

fn vec3s(len: std::ops::Range<usize>) -> impl Strategy<Value = Vec<Vec3>> {
    proptest::collection::vec(
        (special_f32(), special_f32(), special_f32()).prop_map(|(x, y, z)| Vec3::new(x, y, z)),
        len,
    )
}

fn vec2s(len: std::ops::Range<usize>) -> impl Strategy<Value = Vec<Vec2>> {
    proptest::collection::vec(
        (special_f32(), special_f32()).prop_map(|(x, y)| Vec2::new(x, y)),
        len,
    )
}

/// No regression files: a failure prints its minimal case instead of
/// writing into the source tree.
fn config() -> Config {
    Config {
        failure_persistence: None,
        ..Config::default()
    }
}

proptest! {
    #![proptest_config(config())]

    #[test]
    fn malformed_obj_never_panics(bytes in obj_text()) {
        let dir = scratch_dir("prop");
        let path = dir.join("m.obj");
        std::fs::write(&path, &bytes).unwrap();
        let result = catch_unwind(|| load_obj(&path));
        let _ = std::fs::remove_dir_all(&dir);
        let text = String::from_utf8_lossy(&bytes);
        match result {
            Err(_) => panic!("load_obj panicked on:\n{text}"),
            Ok(Ok(loaded)) => assert_mesh_sound(&loaded.mesh, &text),
            Ok(Err(e)) => {
                let line = e.to_string();
                prop_assert!(!line.contains('\n'), "{}", line);
                prop_assert!(line.starts_with(&path.display().to_string()), "{}", line);
            }
        }
    }

    #[test]
    fn build_mesh_never_panics(
        positions in vec3s(0..12),
        uvs in proptest::option::of(vec2s(0..12)),
        normals in proptest::option::of(vec3s(0..12)),
        indices in proptest::collection::vec(0u32..14, 0..40),
    ) {
        // Pair the optional arrays with the positions most of the time, so
        // the repairs run and not only the length check.
        let fit2 = |v: Vec<Vec2>| (0..positions.len()).map(|i| v.get(i).copied().unwrap_or(Vec2::NAN)).collect::<Vec<_>>();
        let fit3 = |v: Vec<Vec3>| (0..positions.len()).map(|i| v.get(i).copied().unwrap_or(Vec3::ZERO)).collect::<Vec<_>>();
        let uvs = uvs.map(fit2);
        let normals = normals.map(fit3);
        let result = catch_unwind(|| build_mesh(&positions, uvs.as_deref(), normals.as_deref(), &indices));
        match result {
            Err(_) => panic!("build_mesh panicked"),
            Ok(Ok((mesh, notes))) => {
                assert_mesh_sound(&mesh, &format!("{notes:?}"));
            }
            Ok(Err(problem)) => prop_assert!(!problem.is_empty()),
        }
    }

    #[test]
    fn generators_give_unit_frames_for_any_arrays(
        positions in vec3s(0..10),
        normals in vec3s(0..10),
        uvs in vec2s(0..10),
        indices in proptest::collection::vec(0u32..12, 0..30),
    ) {
        let generated = generate_normals(&positions, &indices);
        prop_assert_eq!(generated.len(), positions.len());
        for n in &generated {
            prop_assert!(n.is_finite() && (n.length() - 1.0).abs() < FRAME_TOLERANCE, "{}", n);
        }
        let tangents = generate_tangents(&positions, &normals, &uvs, &indices);
        prop_assert_eq!(tangents.len(), positions.len());
        for (v, t) in tangents.iter().enumerate() {
            let n = normals.get(v).and_then(|&n| unit(n)).unwrap_or(Vec3::Z);
            prop_assert!(t.is_finite(), "{}", t);
            prop_assert!((t.truncate().length() - 1.0).abs() < FRAME_TOLERANCE, "{}", t);
            prop_assert!(t.truncate().dot(n).abs() < FRAME_TOLERANCE, "{} vs {}", t, n);
            prop_assert!(t.w == 1.0 || t.w == -1.0, "{}", t);
        }
    }
}

/// The flat normal map and neutral skin fill are what heads without textures
/// get; they must be valid images.
#[test]
fn fallback_textures_are_valid() {
    let flat = skin_sample::assets::import::images::flat_normal_map();
    assert_eq!((flat.width, flat.height, flat.rgba.len()), (1, 1, 4));
    let skin = Image::filled(1, 1, skin_sample::assets::import::images::NEUTRAL_SKIN_SRGB);
    assert_eq!(
        skin.rgba,
        skin_sample::assets::import::images::NEUTRAL_SKIN_SRGB.to_vec()
    );
}

/// Windows tools start a UTF-8 text file with a byte order mark. Before the
/// first `v` it would hide that vertex (and every face using it).
#[test]
fn a_byte_order_mark_before_the_first_vertex_is_skipped() {
    let dir = scratch_dir("bom-obj");
    let obj = dir.join("a.obj");
    std::fs::write(&obj, format!("\u{feff}{SQUARE}")).unwrap();
    let loaded = load_obj(&obj).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(loaded.mesh.triangle_count(), 2, "{:#?}", loaded.notes);
    assert!(loaded.notes.is_empty(), "{:#?}", loaded.notes);
    let _ = std::fs::remove_dir_all(dir);
}

/// ... and before an MTL's first `newmtl`, the material and its maps.
#[test]
fn a_byte_order_mark_before_the_first_material_is_skipped() {
    let dir = scratch_dir("bom-mtl");
    std::fs::write(
        dir.join("a.obj"),
        format!("mtllib skin.mtl\nusemtl skin\n{SQUARE}"),
    )
    .unwrap();
    std::fs::write(
        dir.join("skin.mtl"),
        "\u{feff}newmtl skin\nmap_Kd skin.png\n",
    )
    .unwrap();
    std::fs::write(
        dir.join("skin.png"),
        png_bytes(image::DynamicImage::new_rgba8(1, 1)),
    )
    .unwrap();
    let loaded = load_obj(&dir.join("a.obj")).unwrap_or_else(|e| panic!("{e}"));
    let albedo = loaded.albedo.as_ref().expect("the material's map_Kd");
    assert!(albedo.ends_with("skin.png"), "{}", albedo.display());
    assert!(loaded.notes.is_empty(), "{:#?}", loaded.notes);
    let _ = std::fs::remove_dir_all(dir);
}
