//! Every real head set in ../shared/heads loads, with its textures, the
//! triangle count its README gives, and clean tangent frames.
//!
//! The sets are not in the repository (see ../shared/heads/README.md). When
//! the folder is missing the tests pass with a note, except under CI, where
//! a missing folder is a failure.

use std::path::{Path, PathBuf};
use std::sync::OnceLock;
use std::time::Instant;

use glam::Vec3;
use skin_sample::assets::import::images::{load_image, looks_like_normal_map};
use skin_sample::assets::import::obj::{load_obj, LoadedObj};
use skin_sample::assets::load::{user_head, HeadFiles};
use skin_sample::assets::mesh::fit::{self, HEAD_BREADTH_MM};

/// Unit length and orthogonality of normals and tangents. The generators
/// normalise in f32 (a few ulps off); OBJ normals are given to 6 decimals,
/// and are renormalised on load, so 1e-4 is the bound the brief asks for
/// with a wide margin.
const FRAME_TOLERANCE: f32 = 1e-4;

/// The size check's own measure of a loaded head's skull breadth: the X
/// extent of the vertices this far below the crown, in mm. On a head of
/// real size that band lies above the ears (they start about 95 mm down on
/// the Lee Perry-Smith scan); on one too small it takes in the ears.
const BREADTH_BAND_MM: (f32, f32) = (40.0, 80.0);

/// How far that breadth may be from [`HEAD_BREADTH_MM`]: adults' heads
/// vary by about 4% (one standard deviation, Pheasant's table), so 10%
/// tells a head of real size from one scaled by its bust's bounding box
/// (37% too small).
const BREADTH_TOLERANCE: f32 = 0.10;

struct HeadSet {
    obj: &'static str,
    triangles: usize,
    albedo: Option<&'static str>,
    normal_map: Option<&'static str>,
}

/// Triangle counts from the README; the ZBrush file has 8842 quads (two
/// triangles each), and the iris model, which the README gives no count for,
/// has 906 `f` lines, all triangles.
const SETS: [HeadSet; 6] = [
    HeadSet {
        obj: "lee_perry_smith/LeePerrySmith.obj",
        triangles: 17684,
        albedo: Some("Map-COL.png"),
        normal_map: Some("Infinite-Level_02_Tangent_SmoothUV.png"),
    },
    HeadSet {
        obj: "lee_perry_smith_native/head_3dsmax.obj",
        triangles: 17684,
        albedo: Some("Map-COL.png"),
        normal_map: Some("Infinite-Level_02_Tangent_SmoothUV.png"),
    },
    HeadSet {
        obj: "lee_perry_smith_native/head_zbrush.OBJ",
        triangles: 2 * 8842,
        albedo: Some("Map-COL.png"),
        normal_map: Some("Infinite-Level_02_Tangent_SmoothUV.png"),
    },
    HeadSet {
        obj: "mediapipe_canonical_face/canonical_face_model.obj",
        triangles: 898,
        albedo: Some("canonical_face_model_uv_visualization.png"),
        normal_map: None,
    },
    HeadSet {
        obj: "mediapipe_canonical_face/face_model_with_iris.obj",
        triangles: 906,
        albedo: Some("canonical_face_model_uv_visualization.png"),
        normal_map: None,
    },
    HeadSet {
        obj: "suzanne/Suzanne.obj",
        triangles: 3936,
        albedo: Some("Suzanne_BaseColor.png"),
        normal_map: None,
    },
];

/// The shared heads folder, or None (after a note) when it is absent and
/// this is not CI.
fn heads_dir() -> Option<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/heads");
    if dir.is_dir() {
        return Some(dir);
    }
    assert!(
        std::env::var_os("CI").is_none(),
        "{} is missing; CI must have the shared head sets",
        dir.display()
    );
    eprintln!("note: {} not found; head tests skipped", dir.display());
    None
}

/// Every set loaded once, shared by the tests (they run in parallel; the
/// first one in loads, the others wait).
fn loaded(dir: &Path) -> &'static [LoadedObj] {
    static LOADED: OnceLock<Vec<LoadedObj>> = OnceLock::new();
    LOADED.get_or_init(|| {
        SETS.iter()
            .map(|set| {
                let path = dir.join(set.obj);
                let start = Instant::now();
                let loaded = load_obj(&path).unwrap_or_else(|e| panic!("{e}"));
                eprintln!(
                    "{}: {} triangles in {:.1} ms; notes: {:#?}",
                    set.obj,
                    loaded.mesh.triangle_count(),
                    start.elapsed().as_secs_f64() * 1e3,
                    loaded.notes
                );
                loaded
            })
            .collect()
    })
}

#[test]
fn every_head_loads_with_the_readme_triangle_count() {
    let Some(dir) = heads_dir() else { return };
    for (set, loaded) in SETS.iter().zip(loaded(&dir)) {
        assert_eq!(loaded.mesh.triangle_count(), set.triangles, "{}", set.obj);
    }
}

#[test]
fn every_head_finds_its_textures_through_the_mtl() {
    let Some(dir) = heads_dir() else { return };
    for (set, loaded) in SETS.iter().zip(loaded(&dir)) {
        let name = |p: &Option<PathBuf>| {
            p.as_ref()
                .and_then(|p| p.file_name())
                .map(|n| n.to_string_lossy().into_owned())
        };
        assert_eq!(name(&loaded.albedo).as_deref(), set.albedo, "{}", set.obj);
        assert_eq!(
            name(&loaded.normal_map).as_deref(),
            set.normal_map,
            "{}",
            set.obj
        );
        for path in loaded.albedo.iter().chain(&loaded.normal_map) {
            assert!(path.is_file(), "{}", path.display());
        }
    }
}

#[test]
fn every_head_has_orthonormal_finite_frames() {
    let Some(dir) = heads_dir() else { return };
    for (set, loaded) in SETS.iter().zip(loaded(&dir)) {
        let mesh = &loaded.mesh;
        let n = mesh.positions.len();
        assert!(n > 0, "{}", set.obj);
        assert_eq!(mesh.normals.len(), n, "{}", set.obj);
        assert_eq!(mesh.uvs.len(), n, "{}", set.obj);
        assert_eq!(mesh.tangents.len(), n, "{}", set.obj);
        assert!(
            mesh.indices.iter().all(|&i| (i as usize) < n),
            "{}",
            set.obj
        );
        assert!(mesh.positions.iter().all(|p| p.is_finite()), "{}", set.obj);
        assert!(mesh.uvs.iter().all(|uv| uv.is_finite()), "{}", set.obj);
        for (v, (normal, tangent)) in mesh.normals.iter().zip(&mesh.tangents).enumerate() {
            let t = tangent.truncate();
            let at = || format!("{} vertex {v}: n {normal}, t {tangent}", set.obj);
            assert!(normal.is_finite() && tangent.is_finite(), "{}", at());
            assert!((normal.length() - 1.0).abs() < FRAME_TOLERANCE, "{}", at());
            assert!((t.length() - 1.0).abs() < FRAME_TOLERANCE, "{}", at());
            assert!(t.dot(*normal).abs() < FRAME_TOLERANCE, "{}", at());
            assert!(tangent.w == 1.0 || tangent.w == -1.0, "{}", at());
        }
    }
}

/// The skull's breadth as [`BREADTH_BAND_MM`] says, from the vertices.
fn band_breadth(positions: &[Vec3]) -> f32 {
    let crown = positions.iter().map(|p| p.y).fold(f32::MIN, f32::max);
    let (lo, hi) = positions
        .iter()
        .filter(|p| (BREADTH_BAND_MM.0..=BREADTH_BAND_MM.1).contains(&(crown - p.y)))
        .fold((f32::MAX, f32::MIN), |(lo, hi), p| {
            (lo.min(p.x), hi.max(p.x))
        });
    hi - lo
}

/// The Lee Perry-Smith scan as the sample loads it (OBJ from three.js's GLB,
/// the 3ds Max and ZBrush exports, the GLB itself with its maps beside it).
const LPS_HEADS: [(&str, Option<&str>); 4] = [
    ("lee_perry_smith/LeePerrySmith.obj", None),
    ("lee_perry_smith_native/head_3dsmax.obj", None),
    ("lee_perry_smith_native/head_zbrush.OBJ", None),
    (
        "lee_perry_smith/original/LeePerrySmith.glb",
        Some("lee_perry_smith/Map-COL.png"),
    ),
];

#[test]
fn the_scan_comes_out_at_an_adults_skull_breadth() {
    let Some(dir) = heads_dir() else { return };
    for (file, albedo) in LPS_HEADS {
        let path = dir.join(file);
        let o = HeadFiles {
            albedo: albedo.map(|a| dir.join(a)),
            ..HeadFiles::default()
        };
        let start = Instant::now();
        let head = user_head(&path, &o).unwrap_or_else(|e| panic!("{e}"));
        let ms = start.elapsed().as_secs_f64() * 1e3;
        let breadth = band_breadth(&head.mesh.positions);
        let note = head.notes.iter().find(|n| n.contains("skull breadth"));
        eprintln!("{file}: skull breadth {breadth:.1} mm ({ms:.0} ms to load); {note:?}");
        assert!(
            (breadth / HEAD_BREADTH_MM - 1.0).abs() < BREADTH_TOLERANCE,
            "{file}: skull breadth {breadth} mm, expected {HEAD_BREADTH_MM} mm within {}%",
            BREADTH_TOLERANCE * 100.0
        );
        let m = fit::measure(&head.mesh.positions, &head.mesh.indices).unwrap();
        assert!(m.found, "{file}: {m:?}");
        // The middle of the head is at the origin, where the camera looks.
        assert!(m.centre().length() < 1.0, "{file}: centre {}", m.centre());
    }
}

/// The same head written in other units (x 1000, as a file in micrometres
/// would be) comes out the same size, and `--units` takes the file at its
/// word.
#[test]
fn a_head_scaled_in_its_file_comes_out_the_same_size() {
    let Some(dir) = heads_dir() else { return };
    let original = dir.join("lee_perry_smith/LeePerrySmith.obj");
    let text = std::fs::read_to_string(&original).unwrap();
    let scaled: String = text
        .lines()
        .map(|line| match line.strip_prefix("v ") {
            Some(rest) => {
                let xyz: Vec<String> = rest
                    .split_whitespace()
                    .map(|w| format!("{}", w.parse::<f64>().unwrap() * 1000.0))
                    .collect();
                format!("v {}\n", xyz.join(" "))
            }
            None => format!("{line}\n"),
        })
        .collect();
    let tmp = std::env::temp_dir().join(format!("skin-sample-heads-scaled-{}", std::process::id()));
    std::fs::create_dir_all(&tmp).unwrap();
    let copy = tmp.join("scaled.obj");
    std::fs::write(&copy, scaled).unwrap();
    let head = user_head(&copy, &HeadFiles::default()).unwrap_or_else(|e| panic!("{e}"));
    let breadth = band_breadth(&head.mesh.positions);
    eprintln!("x1000 copy: skull breadth {breadth:.1} mm");
    assert!(
        (breadth / HEAD_BREADTH_MM - 1.0).abs() < BREADTH_TOLERANCE,
        "{breadth}"
    );
    let before = user_head(&original, &HeadFiles::default()).unwrap();
    let crown = |p: &[Vec3]| p.iter().map(|p| p.y).fold(f32::MIN, f32::max);
    let (a, b) = (crown(&before.mesh.positions), crown(&head.mesh.positions));
    assert!((a - b).abs() < 0.01, "crown {a} mm and {b} mm");
    // --units mm: the file's own size, 1000 times the original file's.
    let as_mm = user_head(
        &copy,
        &HeadFiles {
            scale: fit::Scale::units("mm").unwrap(),
            ..HeadFiles::default()
        },
    )
    .unwrap();
    let note = as_mm
        .notes
        .iter()
        .find(|n| n.contains("--units mm"))
        .unwrap();
    eprintln!("x1000 copy with --units mm: {note}");
    let breadth_of = |m: &skin_sample::assets::mesh::Mesh| {
        fit::measure(&m.positions, &m.indices).unwrap().breadth
    };
    let file = breadth_of(&load_obj(&original).unwrap().mesh);
    let kept = breadth_of(&as_mm.mesh);
    assert!(
        (kept / (1000.0 * file) - 1.0).abs() < 1e-3,
        "{kept} mm, file {file}"
    );
    let _ = std::fs::remove_dir_all(&tmp);
}

/// Every PNG and JPEG in the sets decodes, originals included.
#[test]
fn every_image_in_the_sets_decodes() {
    let Some(dir) = heads_dir() else { return };
    let mut images = Vec::new();
    let mut folders = vec![dir];
    while let Some(folder) = folders.pop() {
        for entry in std::fs::read_dir(&folder).unwrap() {
            let path = entry.unwrap().path();
            let ext = path.extension().map(|e| e.to_ascii_lowercase());
            if path.is_dir() {
                folders.push(path);
            } else if matches!(
                ext.as_deref().and_then(|e| e.to_str()),
                Some("png" | "jpg" | "jpeg")
            ) {
                images.push(path);
            }
        }
    }
    images.sort();
    assert!(images.len() >= 10, "found only {images:?}");
    for path in &images {
        let start = Instant::now();
        let img = load_image(path).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(img.rgba.len(), img.width as usize * img.height as usize * 4);
        eprintln!(
            "{}: {}x{} in {:.0} ms, normal map: {}",
            path.display(),
            img.width,
            img.height,
            start.elapsed().as_secs_f64() * 1e3,
            looks_like_normal_map(&img)
        );
        let name = path.file_name().unwrap().to_string_lossy();
        if name.contains("Tangent") {
            assert!(
                looks_like_normal_map(&img),
                "{name} should read as a normal map"
            );
        }
        if name.starts_with("Map-COL") {
            assert!(
                !looks_like_normal_map(&img),
                "{name} should not read as a normal map"
            );
        }
    }
}
