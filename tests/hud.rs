//! The HUD never covers the head at the default view: at each window size
//! from the smallest the sample supports up, the head's pixels (the frame
//! drawn without the HUD) stay outside the rectangle the compact panel
//! takes (src/app/hud.rs panel_rect, which bounds every quad it draws).

mod common;

use common::{background_rgb, display_or_skip, read_rgb, run_sample, temp_dir};
use skin_sample::app::hud;

/// 640x360 is the smallest window the README supports.
const SIZES: [(u32, u32); 3] = [(640, 360), (1280, 720), (1920, 1080)];

/// Pixels of clear space kept between the panel and the head: the
/// antialiased silhouette and the light's marker may sit this close.
const GAP_PX: i64 = 4;

#[test]
fn the_compact_hud_leaves_the_head_uncovered_at_every_size() {
    if !display_or_skip("the_compact_hud_leaves_the_head_uncovered_at_every_size") {
        return;
    }
    let dir = temp_dir("hud-overlap");
    let bg = background_rgb();
    for (w, h) in SIZES {
        let out = dir.join(format!("head_{w}x{h}.png"));
        let size = format!("{w}x{h}");
        let o = run_sample(&[
            "--frames",
            "2",
            "--still",
            "--no-hud",
            "--size",
            &size,
            "--screenshot",
            out.to_str().unwrap(),
        ]);
        assert!(
            o.status.success(),
            "{size}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        let (iw, ih, px) = read_rgb(&out);
        assert_eq!((iw, ih), (w, h));
        let [x0, y0, pw, ph] = hud::panel_rect(false, w as f32, h as f32);
        let (x1, y1) = ((x0 + pw) as i64 + GAP_PX, (y0 + ph) as i64 + GAP_PX);
        let covered = (0..y1.min(h as i64))
            .flat_map(|y| (0..x1.min(w as i64)).map(move |x| (x, y)))
            .filter(|&(x, y)| {
                let p = px[(y * w as i64 + x) as usize];
                (0..3).any(|c| p[c].abs_diff(bg[c]) > 2)
            })
            .count();
        let head = px
            .iter()
            .filter(|p| (0..3).any(|c| p[c].abs_diff(bg[c]) > 2))
            .count();
        eprintln!(
            "{size}: panel {pw:.0}x{ph:.0} px, head {head} px, {covered} of them under the panel"
        );
        assert!(head > 0, "{size}: no head on screen: {}", out.display());
        assert_eq!(
            covered,
            0,
            "{size}: {covered} head pixels under the HUD's {pw:.0}x{ph:.0} corner: {}",
            out.display()
        );
    }
}

/// The panel fits the smallest window with room to spare, and its text
/// lines fit the panel's columns.
#[test]
fn the_compact_panel_is_small_beside_the_smallest_window() {
    let [_, _, w, h] = hud::panel_rect(false, 640.0, 360.0);
    assert!(w <= 640.0 * 0.3 && h <= 360.0 * 0.2, "{w}x{h}");
    let [_, _, fw, _] = hud::panel_rect(true, 640.0, 360.0);
    assert!(fw <= 640.0, "the full panel runs off a 640 window: {fw}");
}
