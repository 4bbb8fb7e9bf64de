//! The frame's own CPU work, without GL (docs/PERFORMANCE.md): what src/gpu/stage.rs
//! computes each frame before it hands anything to the driver. On llvmpipe
//! the draw calls themselves do the vertex shading on the submitting
//! thread, so the Stage's `cpu_ms` is mostly the driver's; this measures our
//! share alone, on the same default scene (the fixed path, HUD on), and
//! `bench` prints it beside the measured submit time.
//!
//! Per frame, as the Stage does it: the pose on the path (or the controls
//! applied, for an interactive frame), the change test for idle frames, the
//! camera and light maths, the skin and marker uniforms, the culling and
//! level-of-detail tests, the HUD layout (text and the 300-column graph) and
//! the frame statistics.

use std::hint::black_box;

use glam::{Mat4, Vec3};

use crate::app::controls::{Controls, SceneState};
use crate::app::font;
use crate::app::hud::{HudInfo, HudLayout};
use crate::app::stats::{summarize, FrameStats, FrameTimes, Summary, HISTORY_LEN};
use crate::scene::camera::OrbitCamera;
use crate::scene::light::Light;
use crate::scene::path;
use crate::scene::visibility::{self, Sphere};
use crate::shading::{Model, Terms};
use crate::util::clock::Clock;

/// Frames timed together: one frame is a few microseconds, near the clock's
/// own cost, so each sample is the mean of a batch.
pub const FRAMES_PER_BATCH: usize = 50;

/// The own-work budget per frame, in ms (docs/PERFORMANCE.md).
pub const OWN_WORK_BUDGET_MS: f64 = 0.1;

/// What one run measured: per-frame times in ms, each a batch's mean.
#[derive(Clone, Copy, Debug)]
pub struct OwnWork {
    /// Everything below, one frame after another.
    pub total: Summary,
    /// The pose, camera, light, uniforms and culling tests.
    pub scene: Summary,
    /// The HUD layout alone.
    pub hud: Summary,
    /// An interactive frame's `Controls::apply` with no input (the path's
    /// pose in the total stands for it in a `--frames` run).
    pub controls: Summary,
    pub frames: usize,
}

/// The scene's per-frame maths: the values the Stage hands to the GPU.
fn scene_frame(
    start: &(OrbitCamera, Light),
    sphere: &Sphere,
    i: u64,
    last: &mut Option<SceneState>,
    scene: &mut SceneState,
    size: (f32, f32),
) -> bool {
    let (camera, light) = path::pose(&start.0, &start.1, i);
    scene.camera = camera;
    scene.light = light;
    let moved = *last != Some(*scene);
    *last = Some(*scene);
    let (w, h) = size;
    let view_proj = scene.camera.view_proj(w, h);
    let u = crate::gpu::programs::skin::Uniforms::paper(
        view_proj,
        scene.light.position(),
        scene.camera.eye(),
        scene.terms,
        crate::shading::LIGHT_COLOR,
    );
    black_box(&u);
    let visible = visibility::sphere_visible(&view_proj, sphere);
    let lod = visibility::use_lod(&view_proj, sphere, h);
    black_box(marker_uniforms(view_proj, scene.light.position(), w / h));
    moved && visible && !lod
}

/// The marker's uniform values (src/gpu/programs/marker.rs draw).
fn marker_uniforms(view_proj: Mat4, light: Vec3, aspect: f32) -> (Mat4, Vec3, [f32; 2]) {
    let r = crate::gpu::programs::marker::MARKER_RADIUS_OF_HEIGHT * 2.0;
    (view_proj, light, [r / aspect.max(1e-3), r])
}

/// Runs `batches` x [`FRAMES_PER_BATCH`] frames of the default scene's own
/// work for a `width` x `height` window and a head in `sphere`.
pub fn measure(batches: usize, width: u32, height: u32, sphere: Sphere) -> Option<OwnWork> {
    let clock = Clock::start();
    let size = (width as f32, height as f32);
    let mut scene = SceneState::new(Model::Paper, Terms::ALL_ON, true);
    // The full panel: the most text the HUD lays out.
    scene.hud_keys = true;
    let start = (scene.camera, scene.light);
    let (aw, ah, _) = font::atlas();
    let mut layout = HudLayout::new(aw, ah);
    let mut stats = FrameStats::new(0);
    // A full history, as after the first five seconds at 60 Hz, so the graph
    // draws all of its columns.
    for k in 0..HISTORY_LEN {
        stats.push(FrameTimes {
            interval_ms: 16.0 + (k % 7) as f64,
            cpu_ms: 3.0,
            gpu_ms: Some(5.0),
        });
    }
    let info = HudInfo {
        renderer: "LLVMPIPE",
        glsl: "330",
        gpu_timer: true,
        look: scene.look(),
        technique: scene.technique,
        paper_path: None,
    };
    let mut controls = Controls::default();
    let mut interactive = scene;
    let mut last = None;
    let (mut total, mut scene_ms, mut hud_ms, mut controls_ms) =
        (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    let per_frame = |t0: f64, t1: f64| (t1 - t0) * 1e3 / FRAMES_PER_BATCH as f64;
    let mut frame = 0u64;
    for _ in 0..batches {
        // The whole frame: scene maths, HUD layout, statistics.
        let t0 = clock.now_s();
        for _ in 0..FRAMES_PER_BATCH {
            let now = clock.now_s();
            black_box(scene_frame(
                &start, &sphere, frame, &mut last, &mut scene, size,
            ));
            layout.build(&scene, &stats, &info, width as f32, height as f32);
            black_box(layout.quad_count());
            stats.push(FrameTimes {
                interval_ms: 16.0,
                cpu_ms: (clock.now_s() - now) * 1e3,
                gpu_ms: None,
            });
            frame += 1;
        }
        let t1 = clock.now_s();
        total.push(per_frame(t0, t1));

        // The parts on their own.
        for _ in 0..FRAMES_PER_BATCH {
            black_box(scene_frame(
                &start, &sphere, frame, &mut last, &mut scene, size,
            ));
            frame += 1;
        }
        let t2 = clock.now_s();
        scene_ms.push(per_frame(t1, t2));
        for _ in 0..FRAMES_PER_BATCH {
            layout.build(&scene, &stats, &info, width as f32, height as f32);
            black_box(layout.quad_count());
        }
        let t3 = clock.now_s();
        hud_ms.push(per_frame(t2, t3));
        for _ in 0..FRAMES_PER_BATCH {
            black_box(controls.apply(&mut interactive, 1.0 / 60.0, size.1));
        }
        let t4 = clock.now_s();
        controls_ms.push(per_frame(t3, t4));
    }
    Some(OwnWork {
        total: summarize(&total)?,
        scene: summarize(&scene_ms)?,
        hud: summarize(&hud_ms)?,
        controls: summarize(&controls_ms)?,
        frames: batches * FRAMES_PER_BATCH,
    })
}

/// The report's lines: our own work per frame, beside the driver-inclusive
/// submit time the bench measured for the same scene (`submit_p50_ms`).
pub fn markdown(w: &OwnWork, submit_p50_ms: Option<f64>) -> String {
    let us = |s: Summary| format!("{:.1} / {:.1} µs", s.p50 * 1e3, s.p95 * 1e3);
    let mut s = format!(
        "\ncpu (own work, no GL), p50 / p95 per frame over {} frames in batches of {}: \
         total {} ({} the {:.1} ms budget); scene maths {}, HUD layout {}, \
         controls (interactive) {}\n",
        w.frames,
        FRAMES_PER_BATCH,
        us(w.total),
        if w.total.p50 <= OWN_WORK_BUDGET_MS {
            "within"
        } else {
            "OVER"
        },
        OWN_WORK_BUDGET_MS,
        us(w.scene),
        us(w.hud),
        us(w.controls),
    );
    if let Some(submit) = submit_p50_ms {
        s.push_str(&format!(
            "cpu (submit, own work + driver) p50 {submit:.3} ms for the paper draw: \
             own work is {:.1}% of it\n",
            100.0 * w.total.p50 / submit.max(1e-9)
        ));
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn it_measures_every_part_and_reports_against_the_budget() {
        let sphere = Sphere {
            centre: Vec3::ZERO,
            radius: 120.0,
        };
        let w = measure(3, 640, 360, sphere).unwrap();
        assert_eq!(w.frames, 3 * FRAMES_PER_BATCH);
        for s in [w.total, w.scene, w.hud, w.controls] {
            assert_eq!(s.count, 3);
            assert!(s.p50 >= 0.0 && s.p50.is_finite());
        }
        let md = markdown(&w, Some(1.5));
        assert!(md.contains("cpu (own work"), "{md}");
        assert!(md.contains("of it"), "{md}");
    }
}
