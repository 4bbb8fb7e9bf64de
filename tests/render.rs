//! Rendering tests: the sample's binary renders heads at a fixed camera and
//! light into an offscreen target, and the images are checked for coverage,
//! holes and agreement with golden images made by the program itself.
//!
//! Regenerate the goldens (then look at them!) with
//! `UPDATE_GOLDEN=1 xvfb-run -a cargo test --release --test render`.

mod common;

use common::*;
use skin_sample::util::compare::Diff;

/// Golden size: small enough to keep in the repository, large enough to
/// see the features of a face.
const GOLDEN_SIZE: &str = "320x180";
/// A fixed view: three-quarter left, light high on the camera's side.
const CAMERA: &str = "0.45,0.1,560";
const LIGHT: &str = "0.8,0.5,450";

fn is_background(p: [u8; 3]) -> bool {
    let bg = background_rgb();
    (0..3).all(|i| p[i].abs_diff(bg[i]) <= 1)
}

struct Shot {
    pixels: Vec<[u8; 3]>,
}

impl Shot {
    fn coverage(&self) -> f64 {
        self.pixels.iter().filter(|p| !is_background(**p)).count() as f64 / self.pixels.len() as f64
    }

    /// Head pixels that are black: NaN, a normalised zero vector or a
    /// missing texture show as these. Ambient light keeps real skin above.
    fn black_holes(&self) -> usize {
        self.pixels
            .iter()
            .filter(|p| !is_background(**p) && p.iter().all(|&c| c < 6))
            .count()
    }
}

fn render(name: &str, extra: &[&str]) -> Shot {
    let (out, shot) = shoot(name, extra);
    check_against_golden(name, &out);
    shot
}

/// The fixed view of `extra`'s head, without a golden: the image's path and
/// pixels.
fn shoot(name: &str, extra: &[&str]) -> (std::path::PathBuf, Shot) {
    let dir = temp_dir(name);
    let out = dir.join(format!("{name}.png"));
    let out_s = out.to_str().unwrap();
    let mut args = vec![
        "--frames",
        "3",
        "--still",
        "--size",
        GOLDEN_SIZE,
        "--camera",
        CAMERA,
        "--light",
        LIGHT,
        "--screenshot",
        out_s,
    ];
    args.extend_from_slice(extra);
    run_sample_ok(&args);
    let (_, _, pixels) = read_rgb(&out);
    (out, Shot { pixels })
}

fn check_head(name: &str, shot: &Shot, coverage: (f64, f64)) {
    let c = shot.coverage();
    assert!(
        (coverage.0..=coverage.1).contains(&c),
        "{name}: the head covers {:.1}% of the image, expected {:.0}%-{:.0}%",
        c * 100.0,
        coverage.0 * 100.0,
        coverage.1 * 100.0
    );
    assert_eq!(
        shot.black_holes(),
        0,
        "{name}: black pixels inside the head"
    );
}

#[test]
fn default_head_renders_and_matches_its_golden() {
    if !display_or_skip("default_head_renders") {
        return;
    }
    for model in ["paper", "corrected"] {
        let name = format!("default_{model}");
        let shot = render(&name, &["--model", model]);
        check_head(&name, &shot, (0.10, 0.45));
    }
}

/// Every set in ../shared/heads, through `--head FILE` alone.
#[test]
fn shared_heads_render_and_match_their_goldens() {
    if !display_or_skip("shared_heads_render") {
        return;
    }
    let Some(dir) = shared_heads("shared_heads_render") else {
        return;
    };
    for (name, file, coverage) in [
        (
            "lee_perry_smith",
            "lee_perry_smith/LeePerrySmith.obj",
            (0.08, 0.45),
        ),
        (
            "head_3dsmax",
            "lee_perry_smith_native/head_3dsmax.obj",
            (0.08, 0.45),
        ),
        (
            "head_zbrush",
            "lee_perry_smith_native/head_zbrush.OBJ",
            (0.08, 0.45),
        ),
        (
            "mediapipe_face",
            "mediapipe_canonical_face/canonical_face_model.obj",
            (0.05, 0.45),
        ),
        ("suzanne", "suzanne/Suzanne.obj", (0.08, 0.50)),
    ] {
        let obj = dir.join(file);
        let shot = render(name, &["--head", obj.to_str().unwrap()]);
        check_head(name, &shot, coverage);
    }
}

/// The Lee Perry-Smith scan as three.js ships it, a GLB without textures,
/// given the maps beside it, renders as the OBJ written from it (whose MTL
/// names the same maps): the reader, the fit and the UV rule agree with the
/// OBJ path. The GLB's UVs count v up the image, as OBJ does; the rule in
/// src/assets/load.rs (`--flip-v auto`) turns them back, and without it
/// (`--flip-v no`) the maps land upside down.
#[test]
fn the_scans_glb_renders_like_its_obj() {
    if !display_or_skip("the_scans_glb_renders_like_its_obj") {
        return;
    }
    let Some(dir) = shared_heads("the_scans_glb_renders_like_its_obj") else {
        return;
    };
    let set = dir.join("lee_perry_smith");
    let path = |f: &str| set.join(f).to_str().unwrap().to_owned();
    let (obj, glb) = (
        path("LeePerrySmith.obj"),
        path("original/LeePerrySmith.glb"),
    );
    let (albedo, normal) = (
        path("Map-COL.png"),
        path("Infinite-Level_02_Tangent_SmoothUV.png"),
    );
    let (obj_png, obj_shot) = shoot("lps_obj", &["--head", &obj]);
    let glb_args = ["--head", &glb, "--albedo", &albedo, "--normal", &normal];
    let (glb_png, glb_shot) = shoot("lps_glb", &glb_args);
    let diff = |shot: &Shot| {
        Diff::of(
            obj_shot.pixels.as_flattened(),
            shot.pixels.as_flattened(),
            3,
            None,
        )
    };
    let d = diff(&glb_shot);
    eprintln!(
        "GLB against OBJ: mean |diff| {:.5} LSB, {:.3}% pixels over {OUTLIER_LSB} LSB ({} and {})",
        d.mean_abs(),
        d.share_over(OUTLIER_LSB) * 100.0,
        obj_png.display(),
        glb_png.display()
    );
    // Measured on llvmpipe: 5e-5 to 6e-5 LSB, no pixel over 24 LSB (the two
    // meshes are the same to 1e-6 mm; the GLB's normals are normalised on
    // load). The bound is a thousandth of the upside-down maps' difference.
    assert!(
        d.mean_abs() <= GLB_MAX_MEAN_ABS_LSB && d.share_over(OUTLIER_LSB) == 0.0,
        "the GLB differs from the OBJ: mean {:.4} LSB; {}",
        d.mean_abs(),
        glb_png.display()
    );
    let mut kept = glb_args.to_vec();
    kept.extend(["--flip-v", "no"]);
    let (kept_png, kept_shot) = shoot("lps_glb_kept_v", &kept);
    let d = diff(&kept_shot);
    eprintln!("GLB with --flip-v no: mean |diff| {:.3} LSB", d.mean_abs());
    // Measured: 3.18 LSB, 5.6% of the pixels over 24 LSB.
    assert!(
        d.mean_abs() >= UPSIDE_DOWN_MIN_MEAN_ABS_LSB,
        "--flip-v no should show the maps upside down: mean {:.3} LSB; {}",
        d.mean_abs(),
        kept_png.display()
    );
}

/// How far the scan's GLB may render from its OBJ, mean over all channels,
/// in 8-bit steps.
const GLB_MAX_MEAN_ABS_LSB: f64 = 0.003;
/// ... and how far at least the same GLB with its maps upside down does.
const UPSIDE_DOWN_MIN_MEAN_ABS_LSB: f64 = 1.0;

/// The same frame through each GLSL dialect the context offers agrees
/// with the GLSL 100 one (same maths, different front ends).
#[test]
fn glsl_dialects_agree() {
    if !display_or_skip("glsl_dialects_agree") {
        return;
    }
    let dir = temp_dir("dialects");
    let mut shots = Vec::new();
    for dialect in ["100", "330", "300es"] {
        let out = dir.join(format!("{dialect}.png"));
        let o = run_sample(&[
            "--frames",
            "2",
            "--still",
            "--size",
            GOLDEN_SIZE,
            "--camera",
            CAMERA,
            "--light",
            LIGHT,
            "--glsl",
            dialect,
            "--screenshot",
            out.to_str().unwrap(),
        ]);
        assert!(
            o.status.success(),
            "GLSL {dialect}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        shots.push(read_rgb(&out).2);
    }
    for (i, s) in shots.iter().enumerate().skip(1) {
        let max = shots[0]
            .iter()
            .zip(s)
            .flat_map(|(p, q)| (0..3).map(move |c| p[c].abs_diff(q[c])))
            .max()
            .unwrap_or(0);
        assert!(max <= 2, "dialect {i} differs from GLSL 100 by {max} LSB");
    }
}

#[test]
fn frames_prints_one_json_summary() {
    if !display_or_skip("frames_prints_one_json_summary") {
        return;
    }
    let o = run_sample(&["--frames", "12", "--size", "320x180"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let stdout = String::from_utf8_lossy(&o.stdout);
    let line = stdout.lines().last().unwrap_or("");
    assert!(
        line.starts_with('{') && line.ends_with('}'),
        "not one JSON object: {stdout}"
    );
    for key in [
        "\"frames\":12",
        "\"interval_ms\":{",
        "\"cpu_ms\":{",
        "\"gpu_ms\":",
        "\"p99\":",
        "\"renderer\":",
        "\"startup_ms\":",
    ] {
        assert!(line.contains(key), "summary lacks {key}: {line}");
    }
}

#[test]
fn screenshots_never_overwrite() {
    let dir = temp_dir("no_overwrite");
    let out = dir.join("taken.png");
    std::fs::write(&out, b"the user's file").unwrap();
    let o = run_sample(&["--frames", "1", "--screenshot", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("already exists") && err.lines().count() == 1,
        "{err}"
    );
    assert_eq!(std::fs::read(&out).unwrap(), b"the user's file");
}
