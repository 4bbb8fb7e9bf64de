//! Zero heap allocations per frame in steady state: the binary's counting
//! allocator (src/main.rs) counts the frames after warm-up of a `--frames`
//! run, HUD included, and the summary reports them as `steady_allocs`.

mod common;

use common::*;

#[test]
fn steady_state_frames_allocate_nothing() {
    if !display_or_skip("steady_state_frames_allocate_nothing") {
        return;
    }
    let o = run_sample(&["--frames", "40", "--size", "320x180"]);
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(stdout.contains("\"steady_frames\":37"), "{stdout}");
    assert!(stdout.contains("\"steady_allocs\":0,"), "{stdout}");
}
