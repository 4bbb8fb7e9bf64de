//! The one Stage: owns the GPU resources and the scene, records input in the
//! event handlers, applies it in `update`, and draws pass by pass.
//!
//! A frame: an event reaches a handler below, which records it in
//! [`Controls`]; `update` applies it to the scene (or plays the fixed path
//! of a `--frames` run) and decides whether anything needs drawing; `draw`
//! hands the scene to the frame's pass script (src/gpu/frame.rs), then the
//! HUD, and records the frame's times.

use std::path::{Path, PathBuf};

use glam::Vec3;
use miniquad::{
    window, EventHandler, KeyCode, KeyMods, MouseButton, PassAction, RenderPass, RenderingBackend,
    TextureFormat, TextureId, TextureParams, TouchPhase,
};

use crate::app::cli::Options;
use crate::app::controls::{Controls, SceneState};
use crate::app::hud::HudInfo;
use crate::app::stats::{self, FrameStats, FrameTimes};
use crate::assets::mesh::{fit, Mesh};
use crate::assets::HeadAssets;
use crate::gpu::frame::{Frame, HeadRenderer};
use crate::gpu::gl::context::{self, GlInfo};
use crate::gpu::gl::glcheck::GlCheck;
use crate::gpu::gl::{textures, timer, timer::GpuTimer};
use crate::gpu::programs::{hud::Hud, marker::Marker};
use crate::scene::camera::OrbitCamera;
use crate::scene::light::Light;
use crate::scene::path;
use crate::shading::technique::{self, Look};
use crate::util::clock::Clock;
use crate::util::{json, png};

/// Frames left out of the `--frames` summary: start-up and warm-up.
pub const SUMMARY_SKIP_FRAMES: usize = 3;
/// Frames drawn after the last change before the Stage goes idle: two, so
/// that both buffers of a double-buffered window hold the final image and a
/// later swap without a draw shows it.
pub const IDLE_REDRAWS: u32 = 2;

/// The GPU side: the context, what it offers, and every program.
struct Gpu {
    ctx: Box<dyn RenderingBackend>,
    info: GlInfo,
    /// The head in every look: the paper's models and the techniques
    /// beyond it, with their float targets and full-screen passes.
    heads: HeadRenderer,
    marker: Marker,
    hud: Hud,
    timer: Option<GpuTimer>,
    /// The renderer's first word, for the HUD.
    renderer_label: String,
    /// GL errors after each pass: on in debug builds and in soak runs
    /// (src/gpu/gl/glcheck.rs); release builds skip the glGetError round trip.
    check_gl: bool,
    gl_check: GlCheck,
}

/// The frame clock and what it measured.
struct Timing {
    /// Started with the process.
    clock: Clock,
    frame: u64,
    /// Seconds on `clock`: when the previous and the current frame began.
    last_frame_start: Option<f64>,
    frame_start: f64,
    startup_ms: Option<f64>,
    stats: FrameStats,
}

/// Frames that need no work (docs/PERFORMANCE.md, idle frames).
struct Idle {
    /// The scene and window size last drawn.
    last_drawn: Option<(SceneState, (f32, f32))>,
    /// Frames still to draw before going idle.
    redraws_left: u32,
    idle: bool,
}

/// Heap allocations, where the binary counts them (src/main.rs).
#[derive(Default)]
struct Allocs {
    /// The allocations so far.
    counter: Option<fn() -> u64>,
    /// At the start of steady state, and over it.
    at_steady: Option<u64>,
    in_steady: Option<u64>,
}

/// A `--frames N` run: the fixed path, a summary, an optional screenshot.
struct Scripted {
    frames: u64,
    still: bool,
    /// The light stays at the path's start while the camera moves.
    hold_light: bool,
    screenshot: Option<PathBuf>,
    /// The screenshot's size.
    capture_size: (u32, u32),
}

/// An offscreen colour + depth target, for screenshots.
struct Capture {
    pass: RenderPass,
    color: TextureId,
    width: u32,
    height: u32,
}

pub struct Stage {
    gpu: Gpu,
    scene: SceneState,
    /// Where a `--frames` run's path and the R key start from.
    start_pose: (OrbitCamera, Light),
    controls: Controls,
    timing: Timing,
    idle: Idle,
    allocs: Allocs,
    scripted: Option<Scripted>,
    /// A `--frames` run is over: draw nothing more. On the desktop the quit
    /// is pending; on the web, where nothing quits, the page keeps showing
    /// the last frame for the browser test's screenshot.
    halted: bool,
    window_size: (f32, f32),
}

/// Frame statistics for the page's JavaScript (web/skin_web.js), where the
/// browser test reads them: the desktop prints the same summary on stdout.
#[cfg(target_arch = "wasm32")]
mod js {
    extern "C" {
        fn skin_web_frame(
            frame: f64,
            interval_ms: f64,
            cpu_ms: f64,
            yaw: f32,
            pitch: f32,
            distance: f32,
        );
        fn skin_web_summary(json: *const u8, len: usize);
    }

    pub fn frame(
        frame: u64,
        interval_ms: f64,
        cpu_ms: f64,
        camera: &crate::scene::camera::OrbitCamera,
    ) {
        // SAFETY: plain numbers into a JS import (web/skin_web.js).
        unsafe {
            skin_web_frame(
                frame as f64,
                interval_ms,
                cpu_ms,
                camera.yaw,
                camera.pitch,
                camera.distance,
            )
        }
    }

    pub fn summary(json: &str) {
        // SAFETY: the import copies the bytes before returning.
        unsafe { skin_web_summary(json.as_ptr(), json.len()) }
    }
}

/// The scene the options start with: their look, terms and technique, the
/// camera framing the head (crown to chin, as measured) unless the options
/// place it, and the light.
fn start_scene(opts: &Options, head: &Mesh) -> SceneState {
    let mut scene = SceneState::new(opts.model, opts.terms, opts.hud);
    scene.diffusion = opts.diffusion;
    scene.technique = opts.technique;
    if let Some(m) = fit::measure(&head.positions, &head.indices) {
        scene.home = OrbitCamera::framing(m.crown_to_chin());
        scene.camera = scene.home;
    }
    if let Some([yaw, pitch, distance]) = opts.camera {
        scene.camera = OrbitCamera {
            target: Vec3::ZERO,
            yaw: 0.0,
            pitch: 0.0,
            distance,
        };
        scene.camera.orbit(yaw, pitch);
        scene.camera.zoom(1.0);
    }
    if let Some([az, el, dist]) = opts.light {
        scene.light = Light {
            azimuth: 0.0,
            elevation: 0.0,
            distance: dist,
            orbiting: true,
        };
        scene.light.turn(az, el);
        scene.light.push(1.0);
    }
    scene
}

impl Stage {
    /// Builds every GPU resource. An error here (a shader the driver
    /// rejects) is one line on stderr and exit status 1.
    /// `clock` started with the process, so the start-up time it gives at
    /// the first frame counts loading the head and opening the window.
    pub fn new(head: HeadAssets, opts: &Options, clock: Clock) -> Result<Stage, String> {
        let mut ctx = window::new_rendering_backend();
        let info = context::query(&*ctx, opts.glsl);
        let mut head = head;
        for note in textures::fit_head(&mut head, info.max_texture_size) {
            eprintln!("note: {note}");
        }
        let heads = HeadRenderer::new(&mut *ctx, &info, &head)?;
        let marker = Marker::new(&mut *ctx, info.dialect)?;
        let hud = Hud::new(&mut *ctx, info.dialect)?;
        let timer = timer::supported(&info.version).then(GpuTimer::create);
        let renderer_label = info
            .renderer
            .split_whitespace()
            .next()
            .unwrap_or("GL")
            .to_uppercase();
        let scene = start_scene(opts, &head.mesh);
        let scripted = opts.frames.map(|frames| Scripted {
            frames,
            still: opts.still,
            hold_light: opts.hold_light,
            screenshot: opts.screenshot.clone(),
            capture_size: (opts.width, opts.height),
        });
        let record = opts.frames.unwrap_or(0) as usize;
        Ok(Stage {
            gpu: Gpu {
                ctx,
                info,
                heads,
                marker,
                hud,
                timer,
                renderer_label,
                check_gl: cfg!(debug_assertions),
                gl_check: GlCheck::default(),
            },
            start_pose: (scene.camera, scene.light),
            scene,
            controls: Controls::default(),
            timing: Timing {
                clock,
                frame: 0,
                last_frame_start: None,
                frame_start: 0.0,
                startup_ms: None,
                stats: FrameStats::new(record),
            },
            idle: Idle {
                last_drawn: None,
                redraws_left: IDLE_REDRAWS,
                idle: false,
            },
            allocs: Allocs::default(),
            scripted,
            halted: false,
            window_size: window::screen_size(),
        })
    }

    /// The scene: the head and the light marker (src/gpu/frame.rs), into
    /// `pass` (None: the window) at `width` x `height`.
    fn draw_scene(&mut self, pass: Option<RenderPass>, width: f32, height: f32) {
        let s = &self.scene;
        let frame = Frame {
            view_proj: s.camera.view_proj(width, height),
            eye: s.camera.eye(),
            light: s.light.position(),
            look: s.look(),
            technique: s.technique,
            terms: s.terms,
            head_pass: None,
        };
        let g = &mut self.gpu;
        g.heads
            .draw(&mut *g.ctx, &frame, pass, width, height, Some(&g.marker));
        self.check_gl("scene");
    }

    /// The paper's path that runs, where `look` (after the fallbacks) is
    /// the paper's: for the HUD and the `--frames` summary.
    fn paper_path(&self, look: Look, ran: &technique::Technique) -> Option<technique::PaperPath> {
        (look == Look::Paper).then(|| technique::paper_path(ran, self.scene.terms))
    }

    /// The HUD over the frame just drawn.
    fn draw_hud(&mut self, width: f32, height: f32) {
        let (look, technique) =
            technique::effective(self.scene.look(), self.scene.technique, self.gpu.heads.caps);
        let paper_path = self.paper_path(look, &technique);
        let g = &mut self.gpu;
        let info = HudInfo {
            renderer: &g.renderer_label,
            glsl: g.info.dialect.name(),
            gpu_timer: g.timer.is_some(),
            look,
            technique,
            paper_path,
        };
        g.hud
            .layout
            .build(&self.scene, &self.timing.stats, &info, width, height);
        g.ctx.begin_default_pass(PassAction::Nothing);
        g.hud.draw(&mut *g.ctx, width, height);
        g.ctx.end_render_pass();
        self.check_gl("hud");
    }

    /// GL errors the pass just drawn left, when checks are on.
    fn check_gl(&mut self, pass: &'static str) {
        if self.gpu.check_gl {
            self.gpu.gl_check.check_gl(pass);
        }
    }

    /// Checks GL errors after every pass from now on, also in release
    /// builds (the soak run), after draining what start-up left.
    pub fn enable_gl_checks(&mut self) {
        self.gpu.check_gl = true;
        self.gpu.gl_check.check_gl("start-up");
    }

    pub fn gl_check(&self) -> &GlCheck {
        &self.gpu.gl_check
    }

    pub fn gl_info(&self) -> &GlInfo {
        &self.gpu.info
    }

    /// Counts heap allocations for the `--frames` summary: `counter`
    /// returns the allocations so far (the binary's counting allocator).
    pub fn with_alloc_counter(mut self, counter: fn() -> u64) -> Stage {
        self.allocs.counter = Some(counter);
        self
    }

    pub fn scene(&self) -> &SceneState {
        &self.scene
    }

    /// A fault hook for the soak run: the next update sees a frame interval
    /// `seconds` longer, as after a suspend.
    pub fn simulate_suspend(&mut self, seconds: f64) {
        if let Some(t) = &mut self.timing.last_frame_start {
            *t -= seconds;
        }
    }

    /// A hook for the soak run: the light back where it starts (its orbit
    /// left on or off), so that every cycle of the script sees it on the
    /// same arc: the light turns on the clock, and the looks' costs depend
    /// on where it stands.
    pub fn restart_light(&mut self) {
        let orbiting = self.scene.light.orbiting;
        self.scene.light = crate::scene::light::Light {
            orbiting,
            ..Default::default()
        };
    }

    /// Renders the current pose offscreen at `(w, h)` and writes it.
    fn write_screenshot(&mut self, path: &Path, (w, h): (u32, u32)) -> Result<(), String> {
        let capture = self.new_capture(w, h);
        self.draw_scene(Some(capture.pass), w as f32, h as f32);
        let mut rgba = vec![0u8; (capture.width * capture.height * 4) as usize];
        self.gpu.ctx.texture_read_pixels(capture.color, &mut rgba);
        self.check_gl("screenshot");
        let shot = png::Picture::rgba(capture.width, capture.height, png::Rows::BottomUp, &rgba);
        png::write(path, &shot, png::Existing::Refuse)
    }

    fn new_capture(&mut self, width: u32, height: u32) -> Capture {
        // A zero-size render target is incomplete (GL_INVALID_FRAMEBUFFER_OPERATION).
        let (width, height) = (width.max(1), height.max(1));
        let params = |format| TextureParams {
            format,
            width,
            height,
            ..Default::default()
        };
        let ctx = &mut self.gpu.ctx;
        let color = ctx.new_render_texture(params(TextureFormat::RGBA8));
        let depth = ctx.new_render_texture(params(TextureFormat::Depth));
        let pass = ctx.new_render_pass(color, Some(depth));
        Capture {
            pass,
            color,
            width,
            height,
        }
    }

    fn finish_scripted(&mut self) {
        let Some(run) = self.scripted.take() else {
            return;
        };
        if let Some(path) = &run.screenshot {
            if let Err(e) = self.write_screenshot(path, run.capture_size) {
                eprintln!("skin-sample: {e}");
                std::process::exit(1);
            }
        }
        let summary = self.summary(&run);
        println!("{summary}");
        #[cfg(target_arch = "wasm32")]
        js::summary(&summary);
        self.halted = true;
        window::order_quit();
    }

    /// The `--frames` summary: the frame times, and what ran after the
    /// context's fallbacks beside what was asked.
    fn summary(&self, run: &Scripted) -> String {
        let g = &self.gpu;
        let (look, ran) =
            technique::effective(self.scene.look(), self.scene.technique, g.heads.caps);
        let extra = [
            ("renderer", json::string(&g.info.renderer)),
            ("gl_version", json::string(&g.info.version)),
            ("glsl", json::string(g.info.dialect.name())),
            ("model", json::string(self.scene.look().name())),
            ("look", json::string(look.name())),
            (
                "paper_path",
                json::string(self.paper_path(look, &ran).map_or("none", |p| p.name())),
            ),
            ("hdr", ran.hdr.to_string()),
            ("float_targets", g.heads.caps.float_targets.to_string()),
            (
                "size",
                json::array([self.window_size.0, self.window_size.1]),
            ),
            (
                "startup_ms",
                json::number(self.timing.startup_ms.unwrap_or(0.0), 2),
            ),
            (
                "steady_allocs",
                json::optional(self.allocs.in_steady, |n| n.to_string()),
            ),
            (
                "steady_frames",
                (run.frames as usize)
                    .saturating_sub(SUMMARY_SKIP_FRAMES)
                    .to_string(),
            ),
        ];
        stats::summary_report(self.timing.stats.recorded(), SUMMARY_SKIP_FRAMES, &extra)
    }

    /// Whether this frame draws anything: a frame that would draw what is
    /// already shown is skipped, and no further update is asked for; with
    /// the blocking event loop (src/main.rs) an idle window costs nothing
    /// until the next event.
    fn update_idle(&mut self) {
        let state = (self.scene, self.window_size);
        let idle = &mut self.idle;
        let moving = self.scripted.is_some()
            || self.scene.light.orbiting
            || self.controls.any_held()
            || idle.last_drawn != Some(state);
        if moving {
            idle.redraws_left = IDLE_REDRAWS;
        }
        idle.idle = idle.redraws_left == 0;
        if !idle.idle {
            idle.redraws_left -= 1;
            idle.last_drawn = Some(state);
            // Only where it is needed: miniquad sends each request through a
            // std channel, which allocates a block every 31 messages.
            if window::blocking_event_loop() {
                window::schedule_update();
            }
        }
    }

    /// Records the frame just drawn: its interval, its own CPU time, and the
    /// start-up time at the first.
    fn record_frame(&mut self) {
        let t = &mut self.timing;
        let end = t.clock.now_s();
        let interval_ms = t
            .last_frame_start
            .map(|s| (t.frame_start - s) * 1e3)
            .unwrap_or(0.0);
        t.last_frame_start = Some(t.frame_start);
        let cpu_ms = (end - t.frame_start) * 1e3;
        t.stats.push(FrameTimes {
            interval_ms,
            cpu_ms,
            gpu_ms: None,
        });
        #[cfg(target_arch = "wasm32")]
        js::frame(t.frame, interval_ms, cpu_ms, &self.scene.camera);
        if t.startup_ms.is_none() {
            t.startup_ms = Some(end * 1e3);
        }
        t.frame += 1;
    }
}

impl EventHandler for Stage {
    fn update(&mut self) {
        if self.halted {
            return;
        }
        let now = self.timing.clock.now_s();
        let dt = self
            .timing
            .last_frame_start
            .map(|t| (now - t) as f32)
            .unwrap_or(0.0);
        self.timing.frame_start = now;
        if self.timing.frame == SUMMARY_SKIP_FRAMES as u64 {
            self.allocs.at_steady = self.allocs.counter.map(|f| f());
        }
        if let Some(run) = &self.scripted {
            let i = if run.still { 0 } else { self.timing.frame };
            let (camera, light) = path::pose(&self.start_pose.0, &self.start_pose.1, i);
            self.scene.camera = camera;
            self.scene.light = if run.hold_light {
                path::pose(&self.start_pose.0, &self.start_pose.1, 0).1
            } else {
                light
            };
        } else if !self.controls.apply(&mut self.scene, dt, self.window_size.1) {
            window::order_quit();
        }
        self.update_idle();
    }

    fn draw(&mut self) {
        if self.halted || self.idle.idle {
            return;
        }
        if let Some(t) = &mut self.gpu.timer {
            let stats = &mut self.timing.stats;
            t.collect(|age, ms| stats.set_gpu_ms(age, ms));
            t.begin();
        }
        let (w, h) = self.window_size;
        self.draw_scene(None, w, h);
        if self.scene.hud {
            self.draw_hud(w, h);
        }
        if let Some(t) = &mut self.gpu.timer {
            t.end();
        }
        self.gpu.ctx.commit_frame();
        self.record_frame();
        if self
            .scripted
            .as_ref()
            .is_some_and(|r| self.timing.frame >= r.frames)
        {
            if let (Some(f), Some(at)) = (self.allocs.counter, self.allocs.at_steady) {
                self.allocs.in_steady = Some(f() - at);
            }
            self.finish_scripted();
        }
    }

    fn resize_event(&mut self, width: f32, height: f32) {
        // Input may move something: let update decide (idle frames).
        window::schedule_update();
        self.window_size = (width.max(0.0), height.max(0.0));
    }

    fn mouse_motion_event(&mut self, x: f32, y: f32) {
        window::schedule_update();
        self.controls.mouse_motion(x, y);
    }

    fn mouse_wheel_event(&mut self, _x: f32, y: f32) {
        window::schedule_update();
        self.controls.wheel(y);
    }

    fn mouse_button_down_event(&mut self, button: MouseButton, x: f32, y: f32) {
        window::schedule_update();
        self.controls.mouse_button(button, true, x, y, None);
    }

    fn mouse_button_up_event(&mut self, button: MouseButton, x: f32, y: f32) {
        window::schedule_update();
        self.controls.mouse_button(button, false, x, y, None);
    }

    fn key_down_event(&mut self, key: KeyCode, mods: KeyMods, repeat: bool) {
        window::schedule_update();
        self.controls.key_down(key, mods, repeat);
        if matches!(key, KeyCode::LeftShift | KeyCode::RightShift) {
            self.controls.set_shift(true);
        }
    }

    fn key_up_event(&mut self, key: KeyCode, mods: KeyMods) {
        window::schedule_update();
        self.controls.key_up(key, mods);
        if matches!(key, KeyCode::LeftShift | KeyCode::RightShift) {
            self.controls.set_shift(false);
        }
    }

    fn touch_event(&mut self, phase: TouchPhase, id: u64, x: f32, y: f32) {
        window::schedule_update();
        self.controls.touch(phase, id, x, y);
    }

    fn window_minimized_event(&mut self) {
        window::schedule_update();
        self.controls.release_all();
    }

    fn mouse_leave_event(&mut self) {
        window::schedule_update();
        self.controls.release_all();
    }
}
