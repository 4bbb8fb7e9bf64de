//! Shared helpers of the tests that drive the sample's binary under a
//! display, and of those that read ../shared/heads.

#![allow(dead_code)]

pub mod gltf;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::Mutex;

use skin_sample::util::compare::Diff;

/// One GL test at a time: llvmpipe already uses every core, and parallel
/// windows would only make each other's timings and start-up slower.
static GL_LOCK: Mutex<()> = Mutex::new(());

pub fn in_ci() -> bool {
    std::env::var_os("CI").is_some()
}

/// Whether GL tests can run. Without a display they skip with a note on a
/// developer's machine, and fail in CI, where a silent skip would hide them.
pub fn display_or_skip(test: &str) -> bool {
    if std::env::var_os("DISPLAY").is_some() {
        return true;
    }
    assert!(
        !in_ci(),
        "{test}: no DISPLAY in CI; run the tests under xvfb-run (README)"
    );
    eprintln!("note: {test} skipped: no DISPLAY (run under xvfb-run, see README)");
    false
}

/// ../shared/heads, or None (skipping with a note) outside CI where it is
/// absent. In CI its absence fails the test.
pub fn shared_heads(test: &str) -> Option<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/heads");
    if dir.is_dir() {
        return Some(dir);
    }
    assert!(!in_ci(), "{test}: ../shared/heads is missing in CI");
    eprintln!("note: {test} skipped: ../shared/heads not found beside the clone");
    None
}

pub fn bin() -> &'static str {
    env!("CARGO_BIN_EXE_skin-sample")
}

/// Runs the sample with the GL lock held.
pub fn run_sample(args: &[&str]) -> Output {
    let _guard = GL_LOCK.lock().unwrap_or_else(|e| e.into_inner());
    Command::new(bin())
        .args(args)
        .output()
        .expect("run skin-sample")
}

/// [`run_sample`], failing the test with the command and its stderr unless
/// it succeeds.
pub fn run_sample_ok(args: &[&str]) -> Output {
    let o = run_sample(args);
    assert!(
        o.status.success(),
        "skin-sample {args:?} failed:\n{}",
        String::from_utf8_lossy(&o.stderr)
    );
    o
}

/// A fresh temporary folder for one test.
pub fn temp_dir(test: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("skin-sample-{test}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("create temp dir");
    dir
}

/// A fresh, empty folder for one case, unique across calls in this process
/// (property tests make many).
pub fn scratch_dir(prefix: &str, case: &str) -> PathBuf {
    use std::sync::atomic::{AtomicUsize, Ordering};
    static NEXT: AtomicUsize = AtomicUsize::new(0);
    let n = NEXT.fetch_add(1, Ordering::Relaxed);
    let dir = std::env::temp_dir().join(format!(
        "skin-sample-{prefix}-{}-{n}-{case}",
        std::process::id()
    ));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("create scratch dir");
    dir
}

pub fn read_rgb(path: &Path) -> (u32, u32, Vec<[u8; 3]>) {
    let img = image::open(path)
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
        .to_rgb8();
    let (w, h) = img.dimensions();
    (w, h, img.pixels().map(|p| p.0).collect())
}

/// The window's clear colour (src/scene/mod.rs BACKGROUND) in 8-bit steps.
pub fn background_rgb() -> [u8; 3] {
    skin_sample::scene::background_rgb8()
}

/// Agreement with a golden image. On the machine that made it (llvmpipe)
/// the difference is 0; other renderers (SwiftShader, GPUs) round texture
/// filtering and pow differently, by a few LSB on most pixels and more
/// along silhouettes, where a pixel flips between head and background.
/// Mean over all channels of all pixels, in 8-bit steps:
pub const MAX_MEAN_ABS_LSB: f64 = 1.5;
/// Share of pixels whose largest channel difference exceeds OUTLIER_LSB.
pub const OUTLIER_LSB: u8 = 24;
pub const MAX_OUTLIER_SHARE: f64 = 0.01;

pub fn golden_path(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("tests/golden/{name}.png"))
}

/// Checks `shot` against tests/golden/`name`.png, or with UPDATE_GOLDEN
/// set, makes it the golden (look at it before keeping it).
pub fn check_against_golden(name: &str, shot: &Path) {
    let golden = golden_path(name);
    if std::env::var_os("UPDATE_GOLDEN").is_some() {
        std::fs::copy(shot, &golden).expect("write golden");
        eprintln!("note: wrote {}", golden.display());
        return;
    }
    assert!(
        golden.exists(),
        "{}: no golden image (see the test file's header)",
        golden.display()
    );
    let (w0, h0, a) = read_rgb(&golden);
    let (w1, h1, b) = read_rgb(shot);
    assert_eq!((w0, h0), (w1, h1), "{name}: size differs from the golden");
    let diff = Diff::of(a.as_flattened(), b.as_flattened(), 3, None);
    let mean = diff.mean_abs();
    let share = diff.share_over(OUTLIER_LSB);
    eprintln!(
        "{name}: mean |diff| {mean:.3} LSB, {:.3}% pixels over {OUTLIER_LSB} LSB",
        share * 100.0
    );
    assert!(
        mean <= MAX_MEAN_ABS_LSB && share <= MAX_OUTLIER_SHARE,
        "{name}: differs from {}: mean {mean:.3} LSB (max {MAX_MEAN_ABS_LSB}), \
         {:.3}% outliers (max {:.1}%); the new image is {}",
        golden.display(),
        share * 100.0,
        MAX_OUTLIER_SHARE * 100.0,
        shot.display()
    );
}
