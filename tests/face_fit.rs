//! The built-in head's face against the average face: the MediaPipe
//! canonical face fitted to it (src/tools/face_fit, method in docs/HEAD.md)
//! lies as close to its surface as to a real scan's, region by region, and
//! the face's proportions are the average face's within 5 %. The same fit
//! on the Lee Perry-Smith scan calibrates the method, and on a sphere shows
//! that it tells a face from no face.
//!
//! The canonical face and the scan are in ../shared/heads (not in the
//! repository): without it the tests pass with a note, except under CI.

mod common;

use std::path::Path;
use std::process::Command;
use std::sync::OnceLock;

use glam::Vec3;
use skin_sample::tools::face_fit::face::CanonicalFace;
use skin_sample::tools::face_fit::fit::{self, Report};
use skin_sample::tools::face_fit::{self as face_fit, face::Region};

/// The Lee Perry-Smith scan's inner-face RMS, mm: the figure the built-in
/// head must not exceed, measured by this method (and by the one that set
/// the target, 1.68 mm too).
const SCAN_INNER_RMS_MM: f32 = 1.68;
/// How closely the method must reproduce the scan's figure: the fit's
/// calibration. Measured here 1.68; the rules' margins were set to
/// reproduce it, and a change that moves it more than this changed the
/// method.
const CALIBRATION_TOLERANCE_MM: f32 = 0.1;
/// The built-in head's own bounds, set from its measurement (inner RMS
/// 1.23 mm, P90 2.08 mm) with about a tenth to spare: a change to the shape
/// that moves the face away from the average shows here long before it
/// reaches the scan's figure.
const BUILT_IN_MAX_INNER_RMS_MM: f32 = 1.35;
const BUILT_IN_MAX_P90_MM: f32 = 2.3;
/// No region of the built-in head may be further than this from the average
/// face, RMS mm.
const MAX_REGION_RMS_MM: f32 = 2.5;
/// Each proportion within this share of the average face's.
const MAX_PROPORTION_OFF: f32 = 0.05;

fn canonical_face(test: &str) -> Option<&'static CanonicalFace> {
    static FACE: OnceLock<CanonicalFace> = OnceLock::new();
    let dir = common::shared_heads(test)?;
    Some(FACE.get_or_init(|| {
        CanonicalFace::load(&dir.join("mediapipe_canonical_face/canonical_face_model.obj"))
            .expect("the canonical face loads")
    }))
}

fn measure(face: &CanonicalFace, head: Option<&Path>) -> Report {
    let (positions, indices) = face_fit::head_geometry(head).expect("the head loads");
    fit::measure(face, &positions, &indices).expect("the fit runs")
}

#[test]
fn the_canonical_face_has_its_regions() {
    let Some(face) = canonical_face("the_canonical_face_has_its_regions") else {
        return;
    };
    // MediaPipe's face oval is 36 vertices; the region counts are what the
    // rules give on this model (docs/HEAD.md), so a change to a rule or a
    // landmark number shows here first.
    let count = |r: Region| face.regions.iter().filter(|&&x| x == r).count();
    assert_eq!(face.rim.iter().filter(|&&r| r).count(), 36);
    let counts = Region::REPORTED.map(count);
    assert_eq!(
        counts,
        [88, 90, 100, 42, 80],
        "eyes, nose, mouth, chin-jaw, cheeks"
    );
}

#[test]
fn the_built_in_head_is_as_close_to_the_average_face_as_a_scan() {
    let Some(face) = canonical_face("the_built_in_head_is_as_close") else {
        return;
    };
    let r = measure(face, None);
    eprintln!("built-in head: {r:?}");
    // Measured: inner RMS 1.23 mm, P90 2.08; regions 0.86 / 1.62 / 1.10 /
    // 1.10 / 1.42; proportions -2.1 %, -1.8 %, -4.4 %.
    assert!(
        r.inner_rms_mm <= SCAN_INNER_RMS_MM.min(BUILT_IN_MAX_INNER_RMS_MM),
        "inner face RMS {} mm, over {BUILT_IN_MAX_INNER_RMS_MM} (the scan: {SCAN_INNER_RMS_MM})",
        r.inner_rms_mm
    );
    assert!(
        r.inner_p90_mm <= BUILT_IN_MAX_P90_MM,
        "inner face P90 {} mm, over {BUILT_IN_MAX_P90_MM}",
        r.inner_p90_mm
    );
    for (region, rms) in Region::REPORTED.iter().zip(r.region_rms_mm) {
        assert!(
            rms <= MAX_REGION_RMS_MM,
            "{}: {rms} mm RMS, over {MAX_REGION_RMS_MM}",
            region.name()
        );
    }
    let names = ["face height", "eye width", "mouth width"];
    for ((name, head), mean) in names.iter().zip(r.proportions).zip(face.proportions()) {
        let off = head / mean - 1.0;
        assert!(
            off.abs() <= MAX_PROPORTION_OFF,
            "{name} over face width: {head:.3} against the average face's {mean:.3} ({:+.1} %)",
            off * 100.0
        );
    }
}

#[test]
fn the_method_reproduces_the_scans_figure() {
    let Some(face) = canonical_face("the_method_reproduces_the_scans_figure") else {
        return;
    };
    let dir = common::shared_heads("the_method_reproduces_the_scans_figure").unwrap();
    let r = measure(face, Some(&dir.join("lee_perry_smith/LeePerrySmith.obj")));
    eprintln!("Lee Perry-Smith: {r:?}");
    assert!(
        (r.inner_rms_mm - SCAN_INNER_RMS_MM).abs() <= CALIBRATION_TOLERANCE_MM,
        "the scan's inner face RMS {} mm, not {SCAN_INNER_RMS_MM} +- {CALIBRATION_TOLERANCE_MM}",
        r.inner_rms_mm
    );
}

/// A sphere of `radius` mm around the origin: `rings` x `segments` quads.
fn sphere(radius: f32, rings: u32, segments: u32) -> (Vec<Vec3>, Vec<u32>) {
    let mut positions = Vec::new();
    for i in 0..=rings {
        let theta = std::f32::consts::PI * i as f32 / rings as f32;
        for j in 0..segments {
            let phi = std::f32::consts::TAU * j as f32 / segments as f32;
            positions.push(
                radius
                    * Vec3::new(
                        theta.sin() * phi.sin(),
                        theta.cos(),
                        theta.sin() * phi.cos(),
                    ),
            );
        }
    }
    let mut indices = Vec::new();
    for i in 0..rings {
        for j in 0..segments {
            let (a, b) = (i * segments + j, i * segments + (j + 1) % segments);
            let (c, d) = (a + segments, b + segments);
            indices.extend([a, c, b, b, c, d]);
        }
    }
    (positions, indices)
}

#[test]
fn a_sphere_is_far_from_a_face() {
    /// A head-sized ball. Measured inner RMS 8.1 mm; the bound is three
    /// times the scan's, so the method plainly tells a face from none.
    const SPHERE_RADIUS_MM: f32 = 95.0;
    const NO_FACE_MIN_RMS_MM: f32 = 3.0 * SCAN_INNER_RMS_MM;
    let Some(face) = canonical_face("a_sphere_is_far_from_a_face") else {
        return;
    };
    let (positions, indices) = sphere(SPHERE_RADIUS_MM, 64, 128);
    let r = fit::measure(face, &positions, &indices).unwrap();
    eprintln!("sphere: {r:?}");
    assert!(
        r.inner_rms_mm > NO_FACE_MIN_RMS_MM,
        "a sphere measures {} mm",
        r.inner_rms_mm
    );
}

#[test]
fn the_command_prints_the_table_and_bad_input_is_one_line() {
    let Some(dir) = common::shared_heads("the_command_prints_the_table") else {
        return;
    };
    let face = dir.join("mediapipe_canonical_face/canonical_face_model.obj");
    let face = face.to_str().unwrap();
    let out = Command::new(common::bin())
        .args(["face-fit", "--face", face])
        .output()
        .unwrap();
    let table = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    for row in [
        "inner face RMS (mm)",
        "chin-jaw RMS (mm)",
        "mouth (ch-ch) / width",
    ] {
        assert!(table.contains(row), "no '{row}' in:\n{table}");
    }
    let scratch = common::temp_dir("face-fit");
    let not_obj = scratch.join("head.obj");
    std::fs::write(&not_obj, b"\x89PNG\r\n\x1a\n").unwrap();
    let not_obj = not_obj.to_str().unwrap();
    for (args, needle) in [
        (vec!["face-fit", "--face", "missing.obj"], "missing.obj"),
        (vec!["face-fit", not_obj, "--face", face], not_obj),
        (vec!["face-fit", "--face", not_obj], not_obj),
        (vec!["face-fit", "a.obj", "b.obj"], "one head"),
        (vec!["face-fit", "--bogus"], "--bogus"),
    ] {
        let out = Command::new(common::bin()).args(&args).output().unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{args:?}: {stderr}");
        assert_eq!(stderr.lines().count(), 1, "{args:?}: {stderr}");
        assert!(
            stderr.contains(needle) && !stderr.contains("panicked"),
            "{args:?}: {stderr}"
        );
    }
    let _ = std::fs::remove_dir_all(scratch);
}
