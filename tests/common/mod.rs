//! Shared helpers of the tests that drive the sample's binary under a
//! display, and of those that read ../shared/heads.

#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::Mutex;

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
