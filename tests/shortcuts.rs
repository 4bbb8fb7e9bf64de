//! Each shortcut of the fast paths (docs/PERFORMANCE.md) stays within the error it claims: one short
//! benchmark run renders them beside the exact paper path at the same poses,
//! and each variant's RMSE over the head (in LSB) is held to the claim in
//! src/tools/bench/variants.rs. The compiled-out terms must equal the same terms
//! switched off by uniform.

mod common;

use common::*;

const SHORTCUTS: &str = "early-out,perm-light-fixed,fast,no-backface-cull,far,far-lod,\
away-culled,perm-no-noise,paper-no-noise,perm-no-ambient,paper-no-ambient";

/// A number of one variant's line of bench.json.
fn field(line: &str, key: &str) -> Option<f64> {
    let line = line.trim_end_matches(',');
    skin_sample::util::json::parse(line.as_bytes())
        .ok()?
        .get(key)?
        .as_f64()
}

#[test]
fn shortcuts_stay_within_their_claimed_error() {
    if !display_or_skip("shortcuts_stay_within_their_claimed_error") {
        return;
    }
    let dir = temp_dir("shortcuts");
    let o = run_sample(&[
        "bench",
        "--quick",
        "--frames",
        "2",
        "--warmup",
        "0",
        "--error-poses",
        "3",
        "--variants",
        SHORTCUTS,
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let json = std::fs::read_to_string(dir.join("bench.json")).unwrap();
    let mut rmse = std::collections::HashMap::new();
    let mut checked = 0;
    for line in json.lines().filter(|l| l.starts_with("{\"name\":")) {
        let name = line.split('"').nth(3).unwrap().to_string();
        let e = field(line, "rmse_lsb").unwrap_or_else(|| panic!("{name}: no error"));
        if let Some(claim) = field(line, "claim_rmse_lsb") {
            assert!(e <= claim, "{name}: RMSE {e} LSB over its claim {claim}");
            checked += 1;
        }
        rmse.insert(name, e);
    }
    assert!(checked >= 7, "{json}");
    for (compiled, uniform) in [
        ("perm-no-noise", "paper-no-noise"),
        ("perm-no-ambient", "paper-no-ambient"),
    ] {
        let (a, b) = (rmse[compiled], rmse[uniform]);
        assert!((a - b).abs() < 0.05, "{compiled} {a} vs {uniform} {b}");
    }
}

/// The app draws the paper's look through the fast path by default and says
/// so in the `--frames` summary; `--exact` and a term switched off run the
/// exact shader; the two images agree within the fast path's claim.
#[test]
fn the_app_runs_the_fast_paper_path_unless_asked_or_unable() {
    if !display_or_skip("the_app_runs_the_fast_paper_path_unless_asked_or_unable") {
        return;
    }
    // The bench's claim for `fast` (src/tools/bench/variants.rs).
    const MAX_RMSE_LSB: f64 = 1.0;
    let dir = temp_dir("paper-path");
    let shot = |name: &str, extra: &[&str]| {
        let out = dir.join(format!("{name}.png"));
        let mut args = vec![
            "--frames",
            "2",
            "--still",
            "--size",
            "320x240",
            "--screenshot",
            out.to_str().unwrap(),
        ];
        args.extend_from_slice(extra);
        let o = run_sample(&args);
        assert!(
            o.status.success(),
            "{name}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        let summary = String::from_utf8_lossy(&o.stdout).to_string();
        let path = skin_sample::util::json::parse(summary.trim().as_bytes())
            .ok()
            .and_then(|j| j.get("paper_path")?.as_str().map(str::to_string))
            .unwrap_or_else(|| panic!("{name}: no paper_path in {summary}"));
        (path, image::open(&out).unwrap().to_rgba8().into_raw())
    };
    let (fast_path, fast) = shot("default", &[]);
    let (exact_path, exact) = shot("exact", &["--exact"]);
    let (term_path, _) = shot("no_noise", &["--terms", "ads"]);
    assert_eq!(fast_path, "fast");
    assert_eq!(exact_path, "exact");
    assert_eq!(term_path, "exact", "the bake holds only with every term on");
    let head = skin_sample::util::compare::not_background(
        &exact,
        skin_sample::scene::background_rgb8(),
        1,
    );
    let rmse = skin_sample::util::compare::Diff::of(&fast, &exact, 4, Some(&head)).rmse();
    eprintln!("fast against exact at the still pose: {rmse:.3} LSB RMSE over the head");
    assert!(rmse <= MAX_RMSE_LSB, "{rmse} LSB");
}
