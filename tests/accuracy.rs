//! The accuracy run (docs/ACCURACY.md) under a display: `skin-sample
//! accuracy --quick` once, then its CSV files checked against bounds set
//! from measurement on llvmpipe (Mesa 22.3.6, LLVM 15, this repository's
//! 2-core CI machine). Each bound says where it came from.

mod common;

use std::collections::HashMap;
use std::path::Path;

use common::*;

/// (comparison prefix, model) -> (max LSB, share over 1 LSB in %, nonfinite).
fn summary(dir: &Path) -> HashMap<(String, String), (f64, f64, usize)> {
    let text = std::fs::read_to_string(dir.join("summary.csv")).expect("summary.csv");
    text.lines()
        .skip(1)
        .map(|l| {
            // The first field is quoted and may hold commas: split from the right.
            let mut f: Vec<&str> = l.rsplitn(8, ',').collect();
            f.reverse();
            (
                (f[0].trim_matches('"').to_string(), f[1].to_string()),
                (
                    f[3].parse().unwrap(),
                    f[6].parse().unwrap(),
                    f[7].parse().unwrap(),
                ),
            )
        })
        .collect()
}

#[test]
fn gpu_matches_the_reference_within_measured_bounds() {
    if !display_or_skip("gpu_matches_the_reference_within_measured_bounds") {
        return;
    }
    let dir = temp_dir("accuracy");
    let out = dir.join("out");
    let o = run_sample(&["accuracy", "--quick", "--out", out.to_str().unwrap()]);
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(
        o.status.success(),
        "{stdout}\n{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let s = summary(&out);
    for ((cmp, model), (max, over, nonfinite)) in &s {
        assert_eq!(*nonfinite, 0, "{cmp} {model}: NaN/Inf");
        if cmp.starts_with("probe") && model == "paper" {
            // Measured max 0.109 LSB (--quick) / 0.220 (full run), both at
            // power 1e4: llvmpipe's pow.
            assert!(*max <= 0.25, "{cmp} {model}: {max} LSB");
        }
        if cmp.starts_with("probe") && model == "corrected" {
            // Measured max 0.458 LSB (power 1e4, --quick and full run), no
            // input over 1 LSB, since half_vector() returns its limit where
            // L = -V (before: 0.125 % of inputs up to 200 LSB, decided by
            // f32 rounding; docs/ACCURACY.md). Bound: measured + margin.
            assert!(*max <= 0.6, "{cmp} {model}: {max} LSB");
            assert_eq!(*over, 0.0, "{cmp} {model}: {over} %");
        }
        if cmp.starts_with("guards") {
            // The guards change nothing on the safe domain: 0 LSB.
            assert!(*max < 0.5, "{cmp} {model}: {max} LSB");
        }
        if cmp == "head, GPU-fetched texels" {
            // The maths alone (the reference shades the GPU's own filtered
            // samples): measured max 0 LSB (paper) / 1 LSB (corrected) in
            // --quick, 1 / 1 LSB in the full run, no pixel over 1 LSB. A
            // 1-LSB step is a value within rounding of a half level, so the
            // bound is the measurement itself, tighter than the 2 LSB aim (docs/ACCURACY.md).
            assert!(*max <= 1.0 + 1e-6, "{cmp} {model}: {max} LSB");
        }
        if cmp == "head, exact bilinear weights" {
            // Maths and texture filtering together: measured max 3 LSB and
            // 0.49 % (paper) / 0.28 % (corrected) over 1 LSB in --quick
            // (full run: 5 / 4 LSB, 0.59 % / 0.36 %). llvmpipe returns every
            // RGBA8 bilinear sample as a whole 8-bit level (texels.csv), up
            // to 1.25 levels from the exact value. Bounds: measured + margin.
            assert!(*max <= 4.0, "{cmp} {model}: {max} LSB");
            assert!(*over <= 1.0, "{cmp} {model}: {over} %");
        }
    }
    assert!(
        s.keys()
            .any(|(c, m)| c == "head, GPU-fetched texels" && m == "corrected"),
        "no GPU-fetched head row"
    );
    let texels = std::fs::read_to_string(out.join("texels.csv")).unwrap();
    assert_eq!(texels.lines().count(), 6, "{texels}");
    let guards = std::fs::read_to_string(out.join("guards.csv")).unwrap();
    for l in guards.lines().skip(1) {
        let f: Vec<usize> = l.split(',').skip(1).map(|x| x.parse().unwrap()).collect();
        assert!(f[0] > 100, "too few safe inputs: {l}");
        assert_eq!(f[0], f[2], "guards changed an 8-bit output: {l}");
    }
    let stress = std::fs::read_to_string(out.join("stress.csv")).unwrap();
    for l in stress.lines().skip(1) {
        assert!(l.contains(",true,true,true,"), "stress case failed: {l}");
    }
    for f in [
        "heat_head_paper.png",
        "heat_head_corrected.png",
        "heat_probe_paper.png",
        "heat_head_gpu_texels_paper.png",
        "heat_head_gpu_texels_corrected.png",
    ] {
        assert!(out.join(f).is_file(), "{f} missing");
    }
    diffusion_against_the_brute_force_reference(&out);
    physical_functions(&out);
    // A second run into the same folder is allowed (it holds the marker);
    // a foreign non-empty folder is refused before any window opens.
    let foreign = dir.join("foreign");
    std::fs::create_dir_all(&foreign).unwrap();
    std::fs::write(foreign.join("notes.txt"), "mine").unwrap();
    let o = run_sample(&["accuracy", "--quick", "--out", foreign.to_str().unwrap()]);
    assert!(!o.status.success());
    assert_eq!(
        std::fs::read_to_string(foreign.join("notes.txt")).unwrap(),
        "mine"
    );
}

/// Diffusion (docs/ACCURACY.md, "Diffusion"): every technique's final image against the brute-force
/// reference (diffusion.csv, src/tools/accuracy/diffusion.rs), whose shadow
/// is the light's depth map as the GPU draws it. Measured with --quick
/// (256² reference texels, 256x256 frames resolved from 512x512) on
/// llvmpipe:
///   side-lit close-up: none 1.92 RMSE / 76 max, preintegrated 1.89 / 74,
///   sss 11/17/25 1.52 / 1.50 / 1.49 (max 72-73), tsd 1.38, paper 64 / 113;
///   three-quarter: none 1.89 / 41, preintegrated 1.88 / 41, sss 1.40-1.38,
///   tsd 1.40.
/// The same rows against the ray-cast reference are there too, and every
/// row again for the frames before the 8-bit target rounds them
/// (unrounded: 0.01-0.05 LSB lower in every row; the two dialects' frames
/// within 1 LSB of each other), and per pose the comparison's floor: no
/// diffusion against the reference drawn without diffusion.
/// What must hold: screen-space scattering is closer to the reference
/// than no diffusion at all in every pose (the blur is what the reference
/// does); the pre-integrated lookup is not farther than no diffusion (it
/// only wraps light at curvature, which this head has little of); and the
/// paper's model, with no N.L, is far from all of them.
fn diffusion_against_the_brute_force_reference(out: &Path) {
    let text = std::fs::read_to_string(out.join("diffusion.csv")).expect("diffusion.csv");
    let mut rows: HashMap<(String, String), (f64, u32)> = HashMap::new();
    let mut ray_cast = 0;
    let mut floors: HashMap<String, f64> = HashMap::new();
    let header: Vec<&str> = text.lines().next().unwrap_or("").split(',').collect();
    let column = |name: &str| {
        (header.iter().position(|h| *h == name)).unwrap_or_else(|| panic!("no {name}: {text}"))
    };
    let (unrounded, rounding) = (column("rmse_unrounded_lsb"), column("rounding_lsb"));
    for l in text.lines().skip(1) {
        let f: Vec<&str> = l.split(',').collect();
        // llvmpipe writes highp floats (GLSL 330): every row has them.
        let rmse: f64 = f[3].parse().unwrap();
        let rmse_unrounded: f64 = f[unrounded].parse().unwrap_or(f64::NAN);
        assert!(
            rmse_unrounded <= rmse + 0.02,
            "rounding to 8 bits lowered the error: {l}"
        );
        assert!(f[rounding].parse::<u8>().is_ok_and(|lsb| lsb <= 1), "{l}");
        match f[1] {
            "depth map" => {
                rows.insert(
                    (f[0].to_string(), f[2].to_string()),
                    (f[3].parse().unwrap(), f[4].parse().unwrap()),
                );
            }
            "ray cast" => ray_cast += 1,
            "not diffused" => {
                assert_eq!(f[2], "none (local)", "the floor row is no diffusion's: {l}");
                floors.insert(f[0].to_string(), rmse);
            }
            other => panic!("reference {other}: {l}"),
        }
    }
    assert_eq!(ray_cast, rows.len(), "a ray-cast row for each: {text}");
    assert_eq!(floors.len(), 2, "a floor row per pose: {text}");
    let poses: std::collections::BTreeSet<String> = rows.keys().map(|k| k.0.clone()).collect();
    assert!(poses.len() >= 2, "{text}");
    for pose in &poses {
        let get = |t: &str| {
            *rows
                .get(&(pose.clone(), t.to_string()))
                .unwrap_or_else(|| panic!("{pose} {t} missing: {text}"))
        };
        let (none, _) = get("none (local)");
        let (pre, _) = get("preintegrated");
        let (paper, _) = get("paper");
        for n in [11, 17, 25] {
            let (sss, _) = get(&format!("sss {n}"));
            // Measured 0.40-0.51 LSB closer; 0.2 leaves room for noise.
            assert!(sss < none - 0.2, "{pose}: sss {n} {sss} vs none {none}");
        }
        // Texture-space diffusion: measured 0.54 and 0.49 LSB closer.
        let (tsd, _) = get("tsd");
        assert!(tsd < none - 0.2, "{pose}: tsd {tsd} vs none {none}");
        // Measured 0.03 and 0.01 closer.
        assert!(
            pre <= none + 0.05,
            "{pose}: preintegrated {pre} vs none {none}"
        );
        // The comparison's floor (no diffusion against the reference drawn
        // without it) is below what the comparison scores: measured 1.64 /
        // 1.53 against 1.92 / 1.89 with --quick's 2.3 mm texels, 0.34 /
        // 0.44 against 0.98 / 1.08 in the full run.
        let floor = floors[pose];
        assert!(
            floor > 0.0 && floor < none - 0.1,
            "{pose}: floor {floor} vs none {none}"
        );
        // Measured 28 and 64 LSB.
        assert!(paper > 10.0 * none, "{pose}: paper {paper} vs none {none}");
        // A local shading difference is never a few LSB over the whole
        // head: the techniques stay within 3 LSB RMSE (measured max 1.92).
        assert!(none < 3.0 && pre < 3.0, "{pose}: {none} {pre}");
    }
    for f in [
        "diffusion_side_lit_closeup_reference.png",
        "diffusion_side_lit_closeup_reference_ray_cast.png",
        "heat_diffusion_side_lit_closeup_sss_17.png",
        "heat_diffusion_side_lit_closeup_ray_cast_sss_17.png",
    ] {
        assert!(out.join(f).is_file(), "{f} missing");
    }
    reference_depth_map_is_the_gpus(out);
}

/// The reference's depth map (src/shading/occlusion/depth_map.rs, on the CPU)
/// against the one the GPU drew for the same light (depth_map.csv).
/// Measured on llvmpipe: coverage the same at every one of the 512²
/// texels, depths at most 0.008 / 0.010 mm apart (one 16-bit step),
/// at both poses. A texel or two of coverage may go either way where a
/// texel centre lies on an edge of the silhouette.
fn reference_depth_map_is_the_gpus(out: &Path) {
    let text = std::fs::read_to_string(out.join("depth_map.csv")).expect("depth_map.csv");
    let lines: Vec<&str> = text.lines().skip(1).collect();
    assert_eq!(lines.len(), 2, "{text}");
    for l in lines {
        let f: Vec<&str> = l.split(',').collect();
        let n = |i: usize| f[i].parse::<f64>().unwrap();
        assert_eq!(n(1), 512.0 * 512.0, "{l}");
        assert!(n(2) <= 8.0, "coverage differs: {l}");
        assert_eq!(n(3), 0.0, "depths more than a step apart: {l}");
        // Two 16-bit steps at 600 mm.
        assert!(n(4) <= 0.02, "{l}");
    }
}

/// One CSV line's fields; a quoted field may hold commas.
fn csv_fields(line: &str) -> Vec<String> {
    let mut fields = vec![String::new()];
    let mut quoted = false;
    for ch in line.chars() {
        match ch {
            '"' => quoted = !quoted,
            ',' if !quoted => fields.push(String::new()),
            _ => fields.last_mut().unwrap().push(ch),
        }
    }
    fields
}

/// The physical shader's functions (docs/ACCURACY.md, "Functions of the
/// physical shader"; functions.csv, src/tools/accuracy/functions.rs):
/// every case passes the run's own bounds, and llvmpipe stays within a
/// little of what it measured. Measured with --quick (the full run has the
/// same cases): D_Beckmann 1.8e-6 relative (m 0.1, N.H 0.99), exactly 0
/// below the underflow threshold and for N.H <= 0; transmittance 1.0e-7
/// absolute (0.25 mm, red); through an empty texel 0; through 2 mm of a
/// real texel 6.9e-9 (transmittance's own error at 2 mm).
fn physical_functions(out: &Path) {
    let text = std::fs::read_to_string(out.join("functions.csv")).expect("functions.csv");
    let mut lines = text.lines();
    let header = csv_fields(lines.next().expect("functions.csv header"));
    let col = |name: &str| {
        header
            .iter()
            .position(|h| h == name)
            .unwrap_or_else(|| panic!("functions.csv: no {name} column"))
    };
    let (function, kind, error, result) = (
        col("function"),
        col("error_kind"),
        col("error"),
        col("result"),
    );
    let mut rows = 0;
    for l in lines {
        rows += 1;
        let f = csv_fields(l);
        assert_eq!(f[result], "pass", "function case failed: {l}");
        let e: f64 = f[error].parse().unwrap();
        let bound = match (f[function].as_str(), f[kind].as_str()) {
            ("D_Beckmann", "zero") => 0.0,
            ("D_Beckmann", "relative") => 5e-6,
            ("transmittance", "absolute") => 3e-7,
            ("transmittance(thickness_through)", "at most") => 0.0,
            ("transmittance(thickness_through)", "absolute") => 3e-8,
            other => panic!("unexpected function case {other:?}: {l}"),
        };
        assert!(e <= bound, "{l}: error {e} over llvmpipe's {bound}");
    }
    // D_Beckmann: 3 roughnesses x 14 cosines; transmittance: 9 distances;
    // thickness_through: 3 light distances, empty texel and 2 mm of tissue.
    assert_eq!(rows, 3 * 14 + 9 + 2 * 3, "{text}");
}
