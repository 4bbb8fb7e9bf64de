//! GPU tests of the techniques beyond the paper (docs/MODEL.md): translucency,
//! pre-integrated and screen-space scattering, the HDR pipeline and the
//! Kelemen specular, rendered through the sample's binary.
//!
//! Every bound below was measured on llvmpipe (Mesa 22.3.6, LLVM 15, 2
//! cores, Xvfb) at 320x180; each says what it measured. Regenerate the
//! goldens (then look at them!) with
//! `UPDATE_GOLDEN=1 xvfb-run -a cargo test --release --test beyond`.

mod common;

use std::path::{Path, PathBuf};

use common::*;

/// Small, like the render test's goldens: a face's features still show.
const SIZE: &str = "320x180";
/// The render test's fixed view (tests/render.rs CAMERA, LIGHT).
const CAMERA: &str = "0.45,0.1,560";
const LIGHT: &str = "0.8,0.5,450";
/// The head in profile, its left ear towards the camera, and a light
/// behind the head, so the ear is lit from behind.
const EAR_CAMERA: &str = "1.3,0.1,450";
const BACK_LIGHT: &str = "-2.0,0.2,400";
/// The face close up: the head crosses three sides of the screen.
const CLOSE_CAMERA: &str = "0.5,0.0,260";
const CLOSE_LIGHT: &str = "1.2,0.3,400";
/// Three-quarter view with the nose over the cheek and the ear over the
/// back of the head: silhouettes in front of skin.
const NOSE_CAMERA: &str = "0.9,0.05,400";

struct Img {
    w: usize,
    h: usize,
    px: Vec<[u8; 3]>,
    path: PathBuf,
}

impl Img {
    fn at(&self, x: usize, y: usize) -> [u8; 3] {
        self.px[y * self.w + x]
    }

    /// Where this render shows the exact background colour.
    fn background(&self) -> Vec<bool> {
        let bg = background_rgb();
        self.px.iter().map(|p| *p == bg).collect()
    }

    /// Head pixels whose four neighbours are head too: silhouettes, where a
    /// pixel mixes head and background, are left out.
    fn interior(&self) -> Vec<bool> {
        let bg = self.background();
        let w = self.w;
        (0..self.px.len())
            .map(|i| {
                let (x, y) = (i % w, i / w);
                x > 0
                    && y > 0
                    && x + 1 < w
                    && y + 1 < self.h
                    && [i, i - 1, i + 1, i - w, i + w].iter().all(|&j| !bg[j])
            })
            .collect()
    }
}

/// Renders `args` after the fixed options into `dir`/`name`.png.
fn shot(dir: &Path, name: &str, args: &[&str]) -> Img {
    let out = dir.join(format!("{name}.png"));
    let mut all = vec![
        "--frames",
        "2",
        "--still",
        "--size",
        SIZE,
        "--screenshot",
        out.to_str().unwrap(),
    ];
    all.extend_from_slice(args);
    run_sample_ok(&all);
    let (w, h, px) = read_rgb(&out);
    Img {
        w: w as usize,
        h: h as usize,
        px,
        path: out,
    }
}

fn with<'a>(base: &[&'a str], extra: &[&'a str]) -> Vec<&'a str> {
    [base, extra].concat()
}

/// Rec. 709 luma of the encoded values, in 8-bit steps.
fn luma(p: [u8; 3]) -> f64 {
    0.2126 * p[0] as f64 + 0.7152 * p[1] as f64 + 0.0722 * p[2] as f64
}

fn max_channel_diff(p: [u8; 3], q: [u8; 3]) -> u8 {
    (0..3).map(|c| p[c].abs_diff(q[c])).max().unwrap_or(0)
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// Head pixels shown as black: NaN (which the clamp and ACES turn into 0),
/// a zero normal or a missing texture. Ambient light keeps skin above.
fn black_pixels(img: &Img, head: &[bool]) -> Vec<(usize, usize)> {
    (0..img.px.len())
        .filter(|&i| head[i] && img.px[i].iter().all(|&c| c < 6))
        .map(|i| (i % img.w, i / img.w))
        .collect()
}

/// Where `reference_bg` has the background, `img` must show exactly the
/// background colour: a message saying where it does not, or None.
fn background_errors(tag: &str, img: &Img, reference_bg: &[bool]) -> Option<String> {
    let bg = background_rgb();
    let wrong: Vec<usize> = (0..img.px.len())
        .filter(|&i| reference_bg[i] && img.px[i] != bg)
        .collect();
    let n_bg = reference_bg.iter().filter(|&&b| b).count();
    let far: Vec<usize> = wrong
        .iter()
        .copied()
        .filter(|&i| max_channel_diff(img.px[i], bg) > 1)
        .collect();
    let &first = far.first().or(wrong.first())?;
    Some(format!(
        "{tag}: {} of {n_bg} background pixels are not the background {bg:?} ({} by more \
         than 1 LSB); e.g. ({}, {}) is {:?}; {}",
        wrong.len(),
        far.len(),
        first % img.w,
        first / img.w,
        img.px[first],
        img.path.display()
    ))
}

/// Back-lit ears glow red, and only the ears: translucency adds light
/// through thin parts and nowhere else.
#[test]
fn back_lit_ears_glow_red() {
    if !display_or_skip("back_lit_ears_glow_red") {
        return;
    }
    let dir = temp_dir("beyond-ears");
    let pose = [
        "--camera",
        EAR_CAMERA,
        "--light",
        BACK_LIGHT,
        "--light-intensity",
        "4",
    ];
    // The ear in this pose, from the pixels that changed by more than 1 LSB
    // (x 174..=200, y 76..=117 in all four cases, 663 to 670 of them),
    // widened by 8 px: the sss blur's reach at 450 mm is 3 px.
    const EAR_X: std::ops::Range<usize> = 166..209;
    const EAR_Y: std::ops::Range<usize> = 68..126;
    // Measured: 663-670 changed pixels; mean rise of red 33.1-33.2 LSB
    // without HDR, 27.3-27.4 with; of green 0.1-0.2; of blue 0.0-0.01.
    // Red carries the glow: d'Eon's profile reaches farthest in red.
    const MIN_CHANGED: usize = 400;
    const MIN_RED_RISE_LSB: f64 = 15.0;
    for (model, hdr) in [
        ("preintegrated", false),
        ("preintegrated", true),
        ("sss", false),
        ("sss", true),
    ] {
        let tag = format!("{model}{}", if hdr { "_hdr" } else { "" });
        let mut on = with(&pose, &["--model", model]);
        if hdr {
            on.push("--hdr");
        }
        let off = with(&on, &["--no-translucency"]);
        let lit = shot(&dir, &format!("ear_{tag}"), &on);
        let dark = shot(&dir, &format!("ear_{tag}_off"), &off);
        let mut changed = 0usize;
        let mut rise = [0f64; 3];
        for y in 0..lit.h {
            for x in 0..lit.w {
                let (p, q) = (lit.at(x, y), dark.at(x, y));
                let d = max_channel_diff(p, q);
                let in_ear = EAR_X.contains(&x) && EAR_Y.contains(&y);
                assert!(
                    in_ear || d <= 1,
                    "{tag}: translucency changed ({x}, {y}) away from the ear by {d} LSB: \
                     {q:?} -> {p:?} ({} against {})",
                    lit.path.display(),
                    dark.path.display()
                );
                // Translucency only adds light.
                assert!(
                    (0..3).all(|c| p[c] as i32 >= q[c] as i32 - 1),
                    "{tag}: translucency darkened ({x}, {y}): {q:?} -> {p:?}"
                );
                if d > 1 {
                    changed += 1;
                    for c in 0..3 {
                        rise[c] += p[c] as f64 - q[c] as f64;
                    }
                }
            }
        }
        let [r, g, b] = rise.map(|s| s / changed.max(1) as f64);
        eprintln!("{tag}: {changed} ear pixels changed, mean rise R {r:.2} G {g:.2} B {b:.2}");
        assert!(
            changed >= MIN_CHANGED,
            "{tag}: only {changed} pixels lit through the ear (min {MIN_CHANGED}); {}",
            lit.path.display()
        );
        assert!(
            r >= MIN_RED_RISE_LSB && r > g + MIN_RED_RISE_LSB / 2.0,
            "{tag}: red rises {r:.2} LSB, green {g:.2} (want red >= {MIN_RED_RISE_LSB}, \
             well above green)"
        );
        // "About as much": within half an LSB on average.
        assert!(g >= b - 0.5, "{tag}: green rises {g:.2}, blue {b:.2}");
    }
    // The paper's two models have no translucency: the switch is a no-op.
    for model in ["paper", "corrected"] {
        let on = with(&pose, &["--model", model]);
        let a = shot(&dir, &format!("ear_{model}"), &on);
        let b = shot(
            &dir,
            &format!("ear_{model}_off"),
            &with(&on, &["--no-translucency"]),
        );
        assert!(
            a.px == b.px,
            "{model}: --no-translucency changed the image ({} against {})",
            a.path.display(),
            b.path.display()
        );
    }
}

/// Screen-space scattering keeps its light on the skin: the background
/// stays exactly the background, and silhouettes get no dark rim.
#[test]
fn sss_does_not_bleed_or_darken_silhouettes() {
    if !display_or_skip("sss_does_not_bleed") {
        return;
    }
    let dir = temp_dir("beyond-bleed");
    let mut problems = Vec::new();
    for (pose, camera, light) in [
        ("close", CLOSE_CAMERA, CLOSE_LIGHT),
        ("nose", NOSE_CAMERA, LIGHT),
    ] {
        let base = ["--camera", camera, "--light", light];
        // Where the background is: a direct LDR render, where the head
        // draws over the window's clear colour.
        let reference = shot(
            &dir,
            &format!("{pose}_corrected"),
            &with(&base, &["--model", "corrected"]),
        );
        let ref_bg = reference.background();
        let n_bg = ref_bg.iter().filter(|&&b| b).count();
        assert!(
            n_bg > ref_bg.len() / 10 && n_bg < ref_bg.len(),
            "{pose}: the head should cross the view; {}",
            reference.path.display()
        );
        for hdr in [false, true] {
            let tag = format!("{pose}{}", if hdr { "_hdr" } else { "" });
            let flags: &[&str] = if hdr { &["--hdr"] } else { &[] };
            let pi = shot(
                &dir,
                &format!("{tag}_preintegrated"),
                &with(&base, &with(&["--model", "preintegrated"], flags)),
            );
            let sss = shot(
                &dir,
                &format!("{tag}_sss"),
                &with(&base, &with(&["--model", "sss"], flags)),
            );
            problems.extend(background_errors(&tag, &sss, &ref_bg));
            // No dark rim: compared with the pre-integrated look (the same
            // shader without the blur), over the head and at its outline.
            // Measured: at most 9-25 LSB darker in one channel (25: the nose
            // pose, on the lit rim of the ear, which shares light with the
            // skin behind it, within the blur's 8 mm depth threshold);
            // 1.8-2.8 LSB of luma at the outline. A blur that took the background's zero
            // irradiance would halve the outline (60+ LSB).
            const MAX_DARKER_LSB: u8 = 32;
            const MAX_OUTLINE_DARKER_LSB: f64 = 6.0;
            let interior = reference.interior();
            let mut worst = (0u8, 0usize);
            let mut worst_outline = (f64::MIN, 0usize);
            for i in 0..pi.px.len() {
                if ref_bg[i] {
                    continue;
                }
                let darker = (0..3)
                    .map(|c| pi.px[i][c].saturating_sub(sss.px[i][c]))
                    .max()
                    .unwrap_or(0);
                if darker > worst.0 {
                    worst = (darker, i);
                }
                // The outline is the head's edge against the background;
                // where the frame cuts the head (its border rows) the
                // blur's taps are clamped, and a shadow's softened edge
                // may cross there.
                let (x, y) = (i % pi.w, i / pi.w);
                let border = x == 0 || y == 0 || x + 1 == pi.w || y + 1 == pi.h;
                if !interior[i] && !border {
                    let d = luma(pi.px[i]) - luma(sss.px[i]);
                    if d > worst_outline.0 {
                        worst_outline = (d, i);
                    }
                }
            }
            eprintln!(
                "{tag}: sss at most {} LSB darker than preintegrated, {:.2} at the outline",
                worst.0, worst_outline.0
            );
            let xy = |i: usize| (i % pi.w, i / pi.w);
            assert!(
                worst.0 <= MAX_DARKER_LSB,
                "{tag}: sss is {} LSB darker than preintegrated at {:?}; {}",
                worst.0,
                xy(worst.1),
                sss.path.display()
            );
            assert!(
                worst_outline.0 <= MAX_OUTLINE_DARKER_LSB,
                "{tag}: sss's outline is {:.2} LSB darker than preintegrated at {:?}; {}",
                worst_outline.0,
                xy(worst_outline.1),
                sss.path.display()
            );
        }
    }
    assert!(problems.is_empty(), "{}", problems.join("\n"));
}

/// Mean absolute Laplacian of luma over `mask`: the image's
/// high-frequency energy, in 8-bit steps.
fn laplacian_energy(img: &Img, mask: &[bool]) -> f64 {
    let w = img.w;
    let l = |j: usize| luma(img.px[j]);
    let (sum, n) = (0..img.px.len())
        .filter(|&i| mask[i])
        .map(|i| (4.0 * l(i) - l(i - 1) - l(i + 1) - l(i - w) - l(i + w)).abs())
        .fold((0.0, 0usize), |(s, n), v| (s + v, n + 1));
    sum / n.max(1) as f64
}

/// The blur softens the lighting of the face, more (or as much) with
/// more taps, and every tap count renders.
#[test]
fn sss_softens_the_face() {
    if !display_or_skip("sss_softens_the_face") {
        return;
    }
    let dir = temp_dir("beyond-soft");
    let base = ["--camera", CLOSE_CAMERA, "--light", CLOSE_LIGHT];
    let corrected = shot(&dir, "corrected", &with(&base, &["--model", "corrected"]));
    let mask = corrected.interior();
    let e_corrected = laplacian_energy(&corrected, &mask);
    // Measured: corrected 4.32 LSB; sss without HDR 3.73, 3.62, 3.61 with
    // 11, 17, 25 taps, with HDR 3.31, 3.19, 3.17. The blur spreads only the
    // irradiance (the albedo's detail stays sharp), so the drop is modest:
    // 15-25%. More taps sample the same profile more finely, so 17 -> 25
    // barely moves; "stays" allows 0.5% either way.
    const MAX_RATIO_TO_CORRECTED: f64 = 0.92;
    const STAYS: f64 = 1.005;
    for hdr in [false, true] {
        let mut last = f64::INFINITY;
        for taps in ["11", "17", "25"] {
            let mut args = with(&base, &["--model", "sss", "--sss-samples", taps]);
            if hdr {
                args.push("--hdr");
            }
            let name = format!("sss{taps}{}", if hdr { "_hdr" } else { "" });
            let img = shot(&dir, &name, &args);
            let e = laplacian_energy(&img, &mask);
            eprintln!("{name}: Laplacian {e:.3} LSB (corrected {e_corrected:.3})");
            assert!(
                e <= e_corrected * MAX_RATIO_TO_CORRECTED,
                "{name}: Laplacian {e:.3} is not below corrected's {e_corrected:.3}; {}",
                img.path.display()
            );
            assert!(
                e <= last * STAYS,
                "{name}: Laplacian {e:.3} rose from {last:.3} with fewer taps"
            );
            assert!(
                black_pixels(&img, &mask).is_empty(),
                "{name}: black pixels in the face; {}",
                img.path.display()
            );
            last = e;
        }
    }
}

/// The HDR pipeline tone maps the head only, rolls highlights off where
/// the clamped path clips, and exposure brightens.
#[test]
fn hdr_tone_maps_the_head_and_rolls_off() {
    if !display_or_skip("hdr_tone_maps") {
        return;
    }
    let dir = temp_dir("beyond-hdr");
    let mut problems = Vec::new();
    // Measured share of head pixels at 255 in all three channels with the
    // light at 8: paper 49.3% and preintegrated 52.1% clamped, 0.0% both
    // with HDR. Median head luma 175 -> 196 (paper) and 158 -> 181
    // (preintegrated) from LDR to HDR at intensity 1; +1 EV: 226 and 216.
    const MAX_HDR_CLIPPED: f64 = 0.005;
    const MIN_LDR_CLIPPED: f64 = 0.30;
    const MIN_EV_RISE_LSB: f64 = 10.0;
    for model in ["paper", "preintegrated"] {
        let base = ["--camera", CAMERA, "--light", LIGHT, "--model", model];
        let ldr1 = shot(&dir, &format!("{model}_ldr1"), &base);
        let hdr1 = shot(
            &dir,
            &format!("{model}_hdr1"),
            &with(
                &base,
                &["--hdr", "--light-intensity", "1", "--exposure", "0"],
            ),
        );
        let ldr8 = shot(
            &dir,
            &format!("{model}_ldr8"),
            &with(&base, &["--light-intensity", "8"]),
        );
        let hdr8 = shot(
            &dir,
            &format!("{model}_hdr8"),
            &with(&base, &["--hdr", "--light-intensity", "8"]),
        );
        let ev1 = shot(
            &dir,
            &format!("{model}_hdr1_ev1"),
            &with(&base, &["--hdr", "--exposure", "1"]),
        );
        let ref_bg = ldr1.background();
        let head = ldr1.interior();
        let n_head = head.iter().filter(|&&h| h).count();
        let differ = (0..head.len())
            .filter(|&i| head[i] && ldr1.px[i] != hdr1.px[i])
            .count();
        // ACES lifts the mid-tones (0.18 -> 0.27): nearly every pixel moves.
        assert!(
            differ * 10 >= n_head * 9,
            "{model}: only {differ} of {n_head} head pixels changed with --hdr"
        );
        for (tag, img) in [("hdr x1", &hdr1), ("hdr x8", &hdr8), ("hdr +1 EV", &ev1)] {
            problems.extend(background_errors(&format!("{model} {tag}"), img, &ref_bg));
        }
        let clipped = |img: &Img| {
            (0..head.len())
                .filter(|&i| head[i] && img.px[i] == [255; 3])
                .count() as f64
                / n_head as f64
        };
        let (c_hdr, c_ldr) = (clipped(&hdr8), clipped(&ldr8));
        let med = |img: &Img| {
            median(
                (0..head.len())
                    .filter(|&i| head[i])
                    .map(|i| luma(img.px[i]))
                    .collect(),
            )
        };
        let (m1, m_ev) = (med(&hdr1), med(&ev1));
        eprintln!(
            "{model}: clipped at x8: HDR {:.2}%, LDR {:.2}%; median luma {m1:.1} -> {m_ev:.1} at +1 EV",
            c_hdr * 100.0,
            c_ldr * 100.0
        );
        assert!(
            c_hdr <= MAX_HDR_CLIPPED,
            "{model}: {:.2}% of the head clips with --hdr at x8; {}",
            c_hdr * 100.0,
            hdr8.path.display()
        );
        assert!(
            c_ldr >= MIN_LDR_CLIPPED,
            "{model}: only {:.2}% clips without --hdr at x8",
            c_ldr * 100.0
        );
        assert!(
            m_ev >= m1 + MIN_EV_RISE_LSB,
            "{model}: +1 EV moved the median head luma {m1:.1} -> {m_ev:.1}"
        );
    }
    assert!(problems.is_empty(), "{}", problems.join("\n"));
}

/// With HDR on and the curve a clamp, each model keeps its own display
/// encoding: the paper's pow 1/2.2, exact sRGB for the others. The HDR
/// picture then matches the LDR one but for the float target's rounding.
#[test]
fn hdr_keeps_each_models_encoding() {
    if !display_or_skip("hdr_keeps_each_models_encoding") {
        return;
    }
    let dir = temp_dir("beyond-hdr-encoding");
    // Measured (llvmpipe, 320x240): at most 1 LSB on any interior head pixel,
    // the half-float target's rounding; the paper's look encoded by exact
    // sRGB instead moved its dark tones by 3 LSB.
    const MAX_DIFF_LSB: u8 = 1;
    for model in ["paper", "corrected"] {
        // Diffuse only: the terminator's dark tones, where the encodings
        // part most.
        let base = [
            "--camera", CAMERA, "--light", LIGHT, "--model", model, "--terms", "d",
        ];
        let ldr = shot(&dir, &format!("{model}_ldr"), &base);
        let hdr = shot(
            &dir,
            &format!("{model}_hdr_clamp"),
            &with(&base, &["--hdr", "--tone-map", "clamp"]),
        );
        let head = ldr.interior();
        let worst = (0..head.len())
            .filter(|&i| head[i])
            .max_by_key(|&i| max_channel_diff(ldr.px[i], hdr.px[i]))
            .expect("the head is on screen");
        let d = max_channel_diff(ldr.px[worst], hdr.px[worst]);
        eprintln!("{model}: LDR against HDR + clamp: at most {d} LSB");
        assert!(
            d <= MAX_DIFF_LSB,
            "{model}: HDR + clamp differs from LDR by {d} LSB at ({}, {}): {:?} against {:?}; {}",
            worst % ldr.w,
            worst / ldr.w,
            hdr.px[worst],
            ldr.px[worst],
            hdr.path.display()
        );
    }
}

/// The diffusion techniques at the render test's fixed view, against
/// goldens made by the program (the tolerance rule of tests/render.rs).
#[test]
fn techniques_match_their_goldens() {
    if !display_or_skip("techniques_match_their_goldens") {
        return;
    }
    let dir = temp_dir("beyond-golden");
    let base = ["--camera", CAMERA, "--light", LIGHT];
    let mut head = None;
    for (name, extra) in [
        ("default_preintegrated", &["--model", "preintegrated"][..]),
        ("default_sss_hdr", &["--model", "sss", "--hdr"][..]),
        ("default_tsd", &["--model", "tsd"][..]),
        // The same without shadows (`--shadows off`): what a context
        // without a depth map runs.
        (
            "default_preintegrated_unshadowed",
            &["--model", "preintegrated", "--shadows", "off"][..],
        ),
    ] {
        let img = shot(&dir, name, &with(&base, extra));
        check_against_golden(name, &img.path);
        // The head's pixels from the direct (LDR) render, the first: the
        // exact background marks where it is not.
        let head = head.get_or_insert_with(|| img.interior());
        let holes = black_pixels(&img, head);
        assert!(holes.is_empty(), "{name}: black pixels at {holes:?}");
    }
}

/// The techniques through each GLSL dialect agree: the same maths through
/// different front ends.
#[test]
fn techniques_agree_across_glsl_dialects() {
    if !display_or_skip("techniques_agree_across_glsl_dialects") {
        return;
    }
    let dir = temp_dir("beyond-dialects");
    // Measured against GLSL 100: preintegrated (Blinn-Phong and Kelemen)
    // 0 LSB; sss with and without HDR 1 LSB on ~1400 pixels, and 3 LSB on
    // one pixel of the ear, where the depth-aware blur's weight falls off
    // across the step from the helix into the concha and a last-bit
    // difference in depth tips it. The render test allows 2 for the paper
    // model.
    const MAX_LSB: u8 = 3;
    for (tag, extra) in [
        (
            "preintegrated_kelemen",
            &["--model", "preintegrated", "--specular", "kelemen"][..],
        ),
        ("sss", &["--model", "sss"][..]),
        ("sss_hdr", &["--model", "sss", "--hdr"][..]),
    ] {
        let base = with(&["--camera", CAMERA, "--light", LIGHT], extra);
        let shots: Vec<Img> = ["100", "330", "300es"]
            .iter()
            .map(|d| shot(&dir, &format!("{tag}_{d}"), &with(&base, &["--glsl", d])))
            .collect();
        for s in &shots[1..] {
            let max = shots[0]
                .px
                .iter()
                .zip(&s.px)
                .map(|(p, q)| max_channel_diff(*p, *q))
                .max()
                .unwrap_or(0);
            assert!(
                max <= MAX_LSB,
                "{tag}: {} differs from GLSL 100 by {max} LSB",
                s.path.display()
            );
        }
    }
}

/// Kelemen's specular changes the highlights only, and stays finite.
#[test]
fn kelemen_changes_only_the_highlights() {
    if !display_or_skip("kelemen_changes_only_the_highlights") {
        return;
    }
    let dir = temp_dir("beyond-kelemen");
    // Measured on the built-in head: the darkest pixel (brightest channel
    // of the two renders) that differs by more than 1 LSB is at 161
    // (preintegrated) and 152 (sss); below, both lobes are nil (N.L <= 0)
    // or tiny.
    const DARK_LEVEL: u8 = 140;
    let base = ["--camera", CAMERA, "--light", LIGHT];
    // Head pixels from a direct render of the same pose: the exact
    // background there marks where no head is.
    let reference = shot(
        &dir,
        "reference",
        &with(&base, &["--model", "preintegrated"]),
    );
    let head = reference.interior();
    for (tag, extra) in [
        ("preintegrated", &["--model", "preintegrated"][..]),
        ("sss", &["--model", "sss"][..]),
        ("sss_hdr", &["--model", "sss", "--hdr"][..]),
    ] {
        let args = with(&base, extra);
        let blinn = shot(&dir, &format!("{tag}_blinn"), &args);
        let kelemen = shot(
            &dir,
            &format!("{tag}_kelemen"),
            &with(&args, &["--specular", "kelemen"]),
        );
        let mut highlights = 0;
        for (i, _) in head.iter().enumerate().filter(|(_, h)| **h) {
            let (b, k) = (blinn.px[i], kelemen.px[i]);
            let level = b.iter().chain(&k).copied().max().unwrap_or(0);
            let d = max_channel_diff(b, k);
            assert!(
                level >= DARK_LEVEL || d <= 1,
                "{tag}: a dark pixel at ({}, {}) changed by {d} LSB: {b:?} -> {k:?}; {}",
                i % blinn.w,
                i / blinn.w,
                kelemen.path.display()
            );
            if d > 1 {
                highlights += 1;
            }
            assert_ne!(k, [255; 3], "{tag}: kelemen clips to white at {i}");
        }
        // Measured: 659-677 pixels differ; the lobes are not the same.
        assert!(highlights > 100, "{tag}: kelemen changed only {highlights}");
        let holes = black_pixels(&kelemen, &head);
        assert!(
            holes.is_empty(),
            "{tag}: black (NaN?) pixels at {holes:?}; {}",
            kelemen.path.display()
        );
    }
}

/// A loaded head has no thickness map: translucency goes through the
/// light's depth map (src/scene/shadow.rs). The Lee Perry-Smith scan from the
/// side, lit from behind on the camera's side: only the ear changes, and
/// it turns red. Measured at 320x180: see the bounds.
#[test]
fn back_lit_ear_of_a_loaded_head_through_the_depth_map() {
    if !display_or_skip("back_lit_ear_of_a_loaded_head_through_the_depth_map") {
        return;
    }
    let Some(heads) = shared_heads("back_lit_ear_of_a_loaded_head_through_the_depth_map") else {
        return;
    };
    let obj = heads.join("lee_perry_smith/LeePerrySmith.obj");
    let obj = obj.to_str().unwrap();
    let dir = temp_dir("beyond-depth-map");
    let base = [
        "--head",
        obj,
        "--camera",
        "1.4,0.1,420",
        "--light",
        "2.9,0.1,475",
        "--model",
        "sss",
        "--hdr",
        "--light-intensity",
        "4",
    ];
    let on = shot(&dir, "on", &base);
    let off = shot(&dir, "off", &with(&base, &["--no-translucency"]));
    let (mut n, mut rise) = (0usize, [0.0f64; 3]);
    let (mut x0, mut x1, mut y0, mut y1) = (usize::MAX, 0, usize::MAX, 0);
    for (i, (p, q)) in off.px.iter().zip(&on.px).enumerate() {
        if max_channel_diff(*p, *q) <= 1 {
            continue;
        }
        n += 1;
        for c in 0..3 {
            rise[c] += q[c] as f64 - p[c] as f64;
        }
        let (x, y) = (i % on.w, i / on.w);
        (x0, x1, y0, y1) = (x0.min(x), x1.max(x), y0.min(y), y1.max(y));
    }
    let mean = rise.map(|r| r / n.max(1) as f64);
    eprintln!("depth map: {n} pixels changed, mean rise {mean:?}, box x {x0}-{x1} y {y0}-{y1}");
    // Measured at 320x180, the head at its real size (150 mm broad): 54
    // pixels, red +15.9, green +6.5, blue +6.4 LSB, all on the ear's rim
    // (x 170-180, y 92-125). The light stands 475 mm off, outside the bust's
    // bounding sphere (a radius of about 305 mm), or there is no depth map
    // at all. Bounds: at least 20 pixels, red at least 5 LSB and twice
    // green, and a box no larger than an ear.
    assert!(n >= 20, "only {n} pixels changed; {}", on.path.display());
    assert!(
        mean[0] >= 5.0 && mean[0] >= 2.0 * mean[1],
        "not red: {mean:?}; {}",
        on.path.display()
    );
    assert!(
        x1 - x0 <= on.w / 5 && y1 - y0 <= on.h / 5 + on.h / 10,
        "changes spread over x {x0}-{x1} y {y0}-{y1}: not just the ear; {}",
        on.path.display()
    );
}
