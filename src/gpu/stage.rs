//! The one Stage: owns the GPU resources and the scene, records input in the
//! event handlers, applies it in `update`, and draws pass by pass.

use std::path::PathBuf;

use glam::{Mat4, Vec3};
use miniquad::{
    window, EventHandler, KeyCode, KeyMods, MouseButton, PassAction, RenderPass, RenderingBackend,
    TextureAccess, TextureFormat, TextureId, TextureParams, TouchPhase,
};

use crate::assets::HeadAssets;
use crate::camera::OrbitCamera;
use crate::cli::Options;
use crate::clock::Clock;
use crate::controls::{Controls, SceneState};
use crate::gpu::context::{self, GlInfo};
use crate::gpu::{hud::Hud, marker::Marker, skin, skin::Skin, timer, timer::GpuTimer};
use crate::hud::HudInfo;
use crate::light::Light;
use crate::path;
use crate::shading::{self, PAPER_MATERIAL};
use crate::stats::{self, FrameStats, FrameTimes};

/// Behind the head: a dark neutral grey, so silhouettes and the dark side
/// both read.
pub const BACKGROUND: (f32, f32, f32, f32) = (0.09, 0.09, 0.1, 1.0);
/// Frames left out of the `--frames` summary: start-up and warm-up.
pub const SUMMARY_SKIP_FRAMES: usize = 3;

/// A `--frames N` run: the fixed path, a summary, an optional screenshot.
struct Scripted {
    frames: u64,
    still: bool,
    screenshot: Option<PathBuf>,
}

/// An offscreen colour + depth target, for screenshots.
struct Capture {
    pass: RenderPass,
    color: TextureId,
    width: u32,
    height: u32,
}

pub struct Stage {
    ctx: Box<dyn RenderingBackend>,
    gl: GlInfo,
    skin: Skin,
    marker: Marker,
    hud: Hud,
    timer: Option<GpuTimer>,
    scene: SceneState,
    start_pose: (OrbitCamera, Light),
    controls: Controls,
    stats: FrameStats,
    scripted: Option<Scripted>,
    frame: u64,
    window_size: (f32, f32),
    capture_size: (u32, u32),
    /// Started with the process.
    clock: Clock,
    /// Seconds on `clock`: when the previous and the current frame began.
    last_frame_start: Option<f64>,
    frame_start: f64,
    startup_ms: Option<f64>,
    renderer_label: String,
}

impl Stage {
    /// Builds every GPU resource. An error here (a shader the driver
    /// rejects) is one line on stderr and exit status 1.
    /// `clock` started with the process, so the start-up time it gives at
    /// the first frame counts loading the head and opening the window.
    pub fn new(head: HeadAssets, opts: &Options, clock: Clock) -> Result<Stage, String> {
        let mut ctx = window::new_rendering_backend();
        let gl = context::query(&*ctx, opts.glsl);
        let skin = Skin::new(&mut *ctx, gl.dialect, &head)?;
        let marker = Marker::new(&mut *ctx, gl.dialect)?;
        let hud = Hud::new(&mut *ctx, gl.dialect)?;
        let timer = timer::supported(&gl.version).then(GpuTimer::new);

        let mut scene = SceneState::new(opts.model, opts.terms, opts.hud);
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
        let scripted = opts.frames.map(|frames| Scripted {
            frames,
            still: opts.still,
            screenshot: opts.screenshot.clone(),
        });
        let record = opts.frames.unwrap_or(0) as usize;
        let renderer_label = gl
            .renderer
            .split_whitespace()
            .next()
            .unwrap_or("GL")
            .to_uppercase();
        Ok(Stage {
            ctx,
            gl,
            skin,
            marker,
            hud,
            timer,
            start_pose: (scene.camera, scene.light),
            scene,
            controls: Controls::default(),
            stats: FrameStats::new(record),
            scripted,
            frame: 0,
            window_size: window::screen_size(),
            capture_size: (opts.width, opts.height),
            clock,
            last_frame_start: None,
            frame_start: 0.0,
            startup_ms: None,
            renderer_label,
        })
    }

    /// The scene pass: the head, then the light marker. Into `pass` (None:
    /// the window) at `width` x `height`.
    fn draw_scene(&mut self, pass: Option<RenderPass>, width: f32, height: f32) {
        let s = &self.scene;
        let view_proj = s.camera.view_proj(width, height);
        let light = s.light.position();
        let m = PAPER_MATERIAL;
        let u = skin::Uniforms {
            u_model: Mat4::IDENTITY,
            u_view_proj: view_proj,
            u_light_pos: light,
            u_eye_pos: s.camera.eye(),
            u_ambient: m.ambient,
            u_diffuse: m.diffuse,
            u_specular: m.specular,
            u_light_color: shading::LIGHT_COLOR,
            u_specular_power: m.specular_power,
            u_terms: s.terms.as_vec4(),
        };
        let ctx = &mut *self.ctx;
        let (r, g, b, a) = BACKGROUND;
        ctx.begin_pass(pass, PassAction::clear_color(r, g, b, a));
        self.skin.draw(ctx, s.model, &u);
        self.marker.draw(
            ctx,
            view_proj,
            light,
            width / height.max(1.0),
            [1.0, 0.95, 0.8, 1.0],
        );
        ctx.end_render_pass();
    }

    /// Renders the current pose offscreen at the capture size and writes it.
    fn write_screenshot(&mut self, path: &PathBuf) -> Result<(), String> {
        let (w, h) = self.capture_size;
        let capture = self.new_capture(w, h);
        self.draw_scene(Some(capture.pass), w as f32, h as f32);
        let mut rgba = vec![0u8; (capture.width * capture.height * 4) as usize];
        self.ctx.texture_read_pixels(capture.color, &mut rgba);
        crate::screenshot::write_png(path, capture.width, capture.height, &rgba)
    }

    fn new_capture(&mut self, width: u32, height: u32) -> Capture {
        let params = |format| TextureParams {
            format,
            width,
            height,
            ..Default::default()
        };
        let color = self.ctx.new_render_texture(params(TextureFormat::RGBA8));
        let depth = self.ctx.new_render_texture(params(TextureFormat::Depth));
        let _ = TextureAccess::RenderTarget;
        let pass = self.ctx.new_render_pass(color, Some(depth));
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
            if let Err(e) = self.write_screenshot(path) {
                eprintln!("skin-sample: {e}");
                std::process::exit(1);
            }
        }
        let extra = [
            ("renderer", json_string(&self.gl.renderer)),
            ("gl_version", json_string(&self.gl.version)),
            ("glsl", json_string(self.gl.dialect.name())),
            ("model", json_string(self.scene.model.name())),
            (
                "size",
                format!("[{},{}]", self.window_size.0, self.window_size.1),
            ),
            (
                "startup_ms",
                format!("{:.2}", self.startup_ms.unwrap_or(0.0)),
            ),
        ];
        println!(
            "{}",
            stats::summary_report(self.stats.recorded(), SUMMARY_SKIP_FRAMES, &extra)
        );
        window::order_quit();
    }
}

fn json_string(s: &str) -> String {
    let escaped: String = s
        .chars()
        .flat_map(|c| match c {
            '"' => vec!['\\', '"'],
            '\\' => vec!['\\', '\\'],
            c if (c as u32) < 0x20 => vec![' '],
            c => vec![c],
        })
        .collect();
    format!("\"{escaped}\"")
}

impl EventHandler for Stage {
    fn update(&mut self) {
        let now = self.clock.now_s();
        let dt = self
            .last_frame_start
            .map(|t| (now - t) as f32)
            .unwrap_or(0.0);
        self.frame_start = now;
        if let Some(run) = &self.scripted {
            let i = if run.still { 0 } else { self.frame };
            let (camera, light) = path::pose(&self.start_pose.0, &self.start_pose.1, i);
            self.scene.camera = camera;
            self.scene.light = light;
        } else if !self.controls.apply(&mut self.scene, dt, self.window_size.1) {
            window::order_quit();
        }
    }

    fn draw(&mut self) {
        if let Some(t) = &mut self.timer {
            let stats = &mut self.stats;
            t.collect(|age, ms| stats.set_gpu_ms(age, ms));
            t.begin();
        }
        let (w, h) = self.window_size;
        self.draw_scene(None, w, h);
        if self.scene.hud {
            let info = HudInfo {
                renderer: &self.renderer_label,
                glsl: self.gl.dialect.name(),
                gpu_timer: self.timer.is_some(),
            };
            self.hud.layout.build(&self.scene, &self.stats, &info);
            self.ctx.begin_default_pass(PassAction::Nothing);
            self.hud.draw(&mut *self.ctx, w, h);
            self.ctx.end_render_pass();
        }
        if let Some(t) = &mut self.timer {
            t.end();
        }
        self.ctx.commit_frame();

        let end = self.clock.now_s();
        let interval_ms = self
            .last_frame_start
            .map(|t| (self.frame_start - t) * 1e3)
            .unwrap_or(0.0);
        self.last_frame_start = Some(self.frame_start);
        self.stats.push(FrameTimes {
            interval_ms,
            cpu_ms: (end - self.frame_start) * 1e3,
            gpu_ms: None,
        });
        if self.startup_ms.is_none() {
            self.startup_ms = Some(end * 1e3);
        }
        self.frame += 1;
        if self
            .scripted
            .as_ref()
            .is_some_and(|r| self.frame >= r.frames)
        {
            self.finish_scripted();
        }
    }

    fn resize_event(&mut self, width: f32, height: f32) {
        self.window_size = (width.max(0.0), height.max(0.0));
    }

    fn mouse_motion_event(&mut self, x: f32, y: f32) {
        self.controls.mouse_motion(x, y);
    }

    fn mouse_wheel_event(&mut self, _x: f32, y: f32) {
        self.controls.wheel(y);
    }

    fn mouse_button_down_event(&mut self, button: MouseButton, x: f32, y: f32) {
        self.controls.mouse_button(button, true, x, y, None);
    }

    fn mouse_button_up_event(&mut self, button: MouseButton, x: f32, y: f32) {
        self.controls.mouse_button(button, false, x, y, None);
    }

    fn key_down_event(&mut self, key: KeyCode, mods: KeyMods, repeat: bool) {
        self.controls.key_down(key, mods, repeat);
        if matches!(key, KeyCode::LeftShift | KeyCode::RightShift) {
            self.controls.set_shift(true);
        }
    }

    fn key_up_event(&mut self, key: KeyCode, mods: KeyMods) {
        self.controls.key_up(key, mods);
        if matches!(key, KeyCode::LeftShift | KeyCode::RightShift) {
            self.controls.set_shift(false);
        }
    }

    fn touch_event(&mut self, phase: TouchPhase, id: u64, x: f32, y: f32) {
        self.controls.touch(phase, id, x, y);
    }

    fn window_minimized_event(&mut self) {
        self.controls.release_all();
    }

    fn mouse_leave_event(&mut self) {
        self.controls.release_all();
    }
}
