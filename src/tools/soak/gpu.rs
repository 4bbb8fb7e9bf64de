//! The soak run's event handler: plays src/tools/soak/mod.rs's script into the one
//! Stage through the Stage's own event handlers, and measures. It draws
//! nothing itself: every frame is the Stage's `update` and `draw`.

use std::cell::RefCell;
use std::rc::Rc;
use std::time::Instant;

use miniquad::{window, EventHandler, KeyCode, KeyMods, MouseButton};

use crate::app::cli::Options;
use crate::app::controls::SceneState;
use crate::assets::HeadAssets;
use crate::gpu::gl::context;
use crate::gpu::stage::Stage;
use crate::shading::technique::Look;
use crate::tools::soak::plan::{self, Button, Check, Inject, Key, Measured, Plan, Report};
use crate::util::clock::Clock;

/// How often resident memory is sampled for the peak, in frames.
const RSS_SAMPLE_FRAMES: u64 = 500;
/// Fault-check failures kept word for word; later ones are only counted.
const MAX_FAILURE_LINES: usize = 8;

type Outcome = Rc<RefCell<Option<Result<Report, String>>>>;

struct SoakRun {
    stage: Stage,
    plan: Plan,
    frame: u64,
    script: Vec<Inject>,
    checks: Vec<Check>,
    m: Measured,
    started: Instant,
    last_start: Option<Instant>,
    last_model: crate::shading::Model,
    /// The Stage was last told its window is 0x0.
    zero_size: bool,
    done: bool,
    outcome: Outcome,
}

fn button(b: Button) -> MouseButton {
    match b {
        Button::Left => MouseButton::Left,
    }
}

fn key(k: Key) -> KeyCode {
    match k {
        Key::NextModel => KeyCode::M,
        Key::OrbitRight => KeyCode::Right,
        Key::Hud => KeyCode::H,
        Key::ResetCamera => KeyCode::R,
    }
}

impl SoakRun {
    fn new(mut stage: Stage, plan: Plan, outcome: Outcome) -> SoakRun {
        stage.enable_gl_checks();
        let last_model = stage.scene().model;
        let renderer = stage.gl_info().renderer.clone();
        SoakRun {
            stage,
            plan,
            frame: 0,
            // Reserved for the busiest frame (the extreme zoom), so that
            // playing the script never allocates.
            script: Vec::with_capacity(1024),
            checks: Vec::with_capacity(8),
            m: Measured {
                size: (plan.width, plan.height),
                renderer,
                // Written now, so its pages are resident before warm-up ends
                // and filling it in does not count as growth.
                frame_ms: vec![f64::NAN; plan.frames as usize],
                frame_look: vec![0; plan.frames as usize],
                ..Default::default()
            },
            started: Instant::now(),
            last_start: None,
            last_model,
            zero_size: false,
            done: false,
            outcome,
        }
    }

    fn play(&mut self, inject: Inject) {
        let s = &mut self.stage;
        let none = KeyMods::default();
        match inject {
            Inject::MouseDown(b, x, y) => s.mouse_button_down_event(button(b), x, y),
            Inject::MouseUp(b, x, y) => s.mouse_button_up_event(button(b), x, y),
            Inject::Motion(x, y) => s.mouse_motion_event(x, y),
            Inject::Wheel(dy) => s.mouse_wheel_event(0.0, dy),
            Inject::KeyDown(k, repeat) => s.key_down_event(key(k), none, repeat),
            Inject::KeyUp(k) => s.key_up_event(key(k), none),
            Inject::SetWindowSize(w, h) => window::set_window_size(w, h),
            Inject::ResizeEvent(w, h) => {
                self.zero_size = w <= 0.0 || h <= 0.0;
                s.resize_event(w, h);
            }
            Inject::FocusLost => s.window_minimized_event(),
            Inject::FocusGained => s.window_restored_event(),
            Inject::Suspend(seconds) => s.simulate_suspend(seconds),
            Inject::RestartLight => s.restart_light(),
            Inject::Check(c) => self.checks.push(c),
        }
    }

    fn fail(&mut self, line: String) {
        if self.m.fault_failures.len() < MAX_FAILURE_LINES {
            self.m
                .fault_failures
                .push(format!("frame {}: {line}", self.frame));
        }
    }

    /// The figures so far, judged; the run ends.
    fn finish(&mut self) {
        if self.done {
            return;
        }
        self.done = true;
        self.m.frames = self.frame;
        self.m.wall_s = self.started.elapsed().as_secs_f64();
        self.m.rss_end_kib = plan::rss_kib();
        self.m.gl_errors = self.stage.gl_check().total;
        self.m.gl_error_passes = self
            .stage
            .gl_check()
            .passes()
            .iter()
            .map(|p| p.to_string())
            .collect();
        let report = plan::judge(&self.plan, std::mem::take(&mut self.m));
        *self.outcome.borrow_mut() = Some(Ok(report));
        window::order_quit();
    }
}

impl EventHandler for SoakRun {
    fn update(&mut self) {
        if self.done {
            return;
        }
        let now = Instant::now();
        if let Some(t) = self.last_start {
            // The interval between frame starts belongs to the frame before.
            let ms = (now - t).as_secs_f64() * 1e3;
            if let Some(slot) = self.m.frame_ms.get_mut(self.frame as usize - 1) {
                *slot = ms;
            }
        }
        self.last_start = Some(now);

        let mut script = std::mem::take(&mut self.script);
        plan::script(&self.plan, self.frame, &mut script);
        for inject in &script {
            self.m.faults.count(inject);
            self.play(*inject);
        }
        self.script = script;
        let before: SceneState = *self.stage.scene();
        self.stage.update();
        let after = *self.stage.scene();
        for i in 0..self.checks.len() {
            if let Some(line) = self.checks[i].judge(&before, &after) {
                self.fail(line);
            }
        }
        self.checks.clear();
        if let Some(slot) = self.m.frame_look.get_mut(self.frame as usize) {
            *slot = Look::of(after.model, after.diffusion) as u8;
        }
        if after.model != self.last_model {
            self.m.model_switches += 1;
            self.last_model = after.model;
        }
    }

    fn draw(&mut self) {
        if self.done {
            return;
        }
        self.stage.draw();
        if self.zero_size {
            self.m.faults.zero_size_frames += 1;
        }
        self.frame += 1;
        if self.frame == self.plan.warmup_end {
            self.m.rss_warmup_kib = plan::rss_kib();
            self.m.rss_peak_kib = self.m.rss_warmup_kib;
        } else if self.frame > self.plan.warmup_end && self.frame.is_multiple_of(RSS_SAMPLE_FRAMES)
        {
            self.m.rss_peak_kib = self.m.rss_peak_kib.max(plan::rss_kib());
        }
        if self.frame >= self.plan.frames {
            self.finish();
        }
    }

    fn resize_event(&mut self, width: f32, height: f32) {
        self.zero_size = width <= 0.0 || height <= 0.0;
        self.stage.resize_event(width, height);
    }

    fn window_minimized_event(&mut self) {
        self.stage.window_minimized_event();
    }

    fn window_restored_event(&mut self) {
        self.stage.window_restored_event();
    }

    /// Closing the window ends the run early, judged (and failed) on what
    /// was drawn.
    fn quit_requested_event(&mut self) {
        self.finish();
    }
}

/// Stands in for the soak when the Stage could not be built, so miniquad
/// has a handler until the ordered quit.
struct Failed;

impl EventHandler for Failed {
    fn update(&mut self) {}
    fn draw(&mut self) {}
}

/// Opens the window, soaks, and returns the judged report once the window
/// has closed.
pub fn run(head: HeadAssets, opts: &Options, plan: Plan) -> Result<Report, String> {
    let outcome: Outcome = Rc::new(RefCell::new(None));
    // Never wait for a display: the soak measures the frame's cost.
    let conf = context::window_conf("skin-sample soak", (plan.width, plan.height), 0);
    let opts = opts.clone();
    let handed = outcome.clone();
    miniquad::start(conf, move || {
        match Stage::new(head, &opts, Clock::start()) {
            Ok(stage) => Box::new(SoakRun::new(stage, plan, handed)),
            Err(e) => {
                *handed.borrow_mut() = Some(Err(e));
                window::order_quit();
                Box::new(Failed)
            }
        }
    });
    let result = outcome.borrow_mut().take();
    result.unwrap_or_else(|| Err("soak: the window closed before the run began".into()))
}
