//! The soak's plan, script and verdict, no GL: where the phases of a run
//! fall, what is injected into the Stage each frame, what each check
//! watches, and how the measurements are judged. src/tools/soak/gpu.rs plays
//! the script into the Stage.

use crate::app::controls::{SceneState, MAX_DT_S};
use crate::app::stats;
use crate::scene::camera::{MAX_DISTANCE_MM, MIN_DISTANCE_MM, PITCH_LIMIT_RAD};
use crate::scene::light::LIGHT_ORBIT_SPEED_RAD_S;
use crate::shading::technique::Look;
use crate::util::json::{self, Object};

/// The long form: at least 100,000 frames (docs/ROBUSTNESS.md).
pub const DEFAULT_FRAMES: u64 = 100_000;
/// The CI form: long enough for a warm-up, the faults and two tenths.
pub const QUICK_FRAMES: u64 = 3_000;
/// Fewer frames leave no room for the warm-up, the faults and the tenths.
pub const MIN_FRAMES: u64 = 1_000;
/// A small window keeps llvmpipe's frames short (they are fill-bound): the
/// soak is about leaks and drift, not fill rate. At 128x72 the 100,000
/// frames took 16 minutes on the 2-core dev machine.
pub const DEFAULT_SIZE: (u32, u32) = (128, 72);

/// Resident memory may grow at most this much from the end of the warm-up
/// to the end of the run (docs/ROBUSTNESS.md: under 1 MB after warm-up).
pub const MAX_RSS_GROWTH_KIB: i64 = 1024;
/// The last tenth's median frame time over the first's, taken look by look,
/// may exceed 1 by at most this fraction in the median look. Each look is
/// timed on its own because the looks cost very different times per frame
/// (at 64x48, tsd's 256² UV passes and the depth map against a few thousand
/// pixels of paper): a median over all of them sits on the step between
/// two looks' costs and jumps across it with a little noise (1.31, 1.63 and
/// 1.83 in quick runs with flat memory). Of the looks' ratios the median is
/// judged: a cost that grows every frame grows in every look, while one
/// look's ratio alone reached 1.36 in a run where the light stood elsewhere
/// in the two tenths (the script restarts it each cycle so that it does
/// not). Measured on llvmpipe on the 2-core dev machine while other
/// builds ran (load average 3.5 to 9): 0.81 for a quick run at 256x144, 1.42
/// for the 100,000-frame run at 128x72, the latter with no growth in memory
/// and so read as load noise plus the light's own orbit (time-based, so the
/// two tenths see it at different angles). 1.5 is at the top of that
/// noise; a per-frame cost that grows (a list walked every frame) passes
/// it quickly. See docs/ROBUSTNESS.md.
pub const MAX_DRIFT_RATIO: f64 = 1.5;
/// How the drift failure's line starts, so that a caller can tell it from
/// the others.
pub const DRIFT_FAILURE: &str = "frame time drifted up";

/// The look switches (key M) every this many frames.
pub const MODEL_PERIOD_FRAMES: u64 = 25;
/// The regular script repeats every this many frames: one period per look,
/// so every tenth of a run (a whole number of cycles) sees the same poses
/// and each look for the same number of frames. The looks cost very
/// different times per frame, so a tenth with one more period of the
/// dearest look moves the median by more than the drift limit.
pub const CYCLE_FRAMES: u64 = MODEL_PERIOD_FRAMES * Look::ALL.len() as u64;
/// Pixels of drag per frame while the scripted mouse button is down.
const DRAG_PX_PER_FRAME: f32 = 3.0;
/// Frames of the resize storm: a new window size every frame.
pub const RESIZE_STORM_FRAMES: u64 = 120;
/// Frames drawn while the Stage believes the window is 0x0 and minimised.
pub const ZERO_SIZE_FRAMES: u64 = 20;
/// The simulated suspend, in seconds: a laptop lid closed for an hour.
pub const SUSPEND_S: f64 = 3600.0;
/// Wheel notches in one frame for the extreme zoom (each clamps to one).
const EXTREME_WHEEL_NOTCHES: u32 = 500;
/// Pixels of drag in one event for the extreme pitch.
const EXTREME_DRAG_PX: f32 = 1.0e6;
/// Frames the fault phase takes (the regular script pauses meanwhile).
pub const FAULT_FRAMES: u64 = 500;

/// Where the phases of a run fall, in frames.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Plan {
    pub frames: u64,
    pub width: u32,
    pub height: u32,
    /// A tenth of the run, rounded down to whole cycles.
    pub tenth: u64,
    /// The first tenth is warm-up: pipelines, caches, allocator pools.
    pub warmup_end: u64,
    /// The faults run from here for [`FAULT_FRAMES`], mid-run, clear of the
    /// first measured tenth and of the last.
    pub fault_start: u64,
}

impl Plan {
    pub fn new(frames: u64, width: u32, height: u32) -> Plan {
        let frames = frames.max(MIN_FRAMES);
        let tenth = (frames / 10 / CYCLE_FRAMES).max(1) * CYCLE_FRAMES;
        Plan {
            frames,
            width,
            height,
            tenth,
            warmup_end: tenth,
            fault_start: (frames * 4 / 10 / CYCLE_FRAMES) * CYCLE_FRAMES,
        }
    }

    /// The first measured tenth (right after warm-up) and the last.
    pub fn first_tenth(&self) -> std::ops::Range<u64> {
        self.warmup_end..self.warmup_end + self.tenth
    }

    pub fn last_tenth(&self) -> std::ops::Range<u64> {
        self.frames - self.tenth..self.frames
    }

    pub fn in_faults(&self, i: u64) -> bool {
        (self.fault_start..self.fault_start + FAULT_FRAMES).contains(&i)
    }
}

/// A mouse button of the script (the GL side maps it to miniquad's).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Button {
    Left,
}

/// A key of the script.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Key {
    /// M: next shading model.
    NextModel,
    /// Right arrow: orbit while held.
    OrbitRight,
    /// H: HUD on or off.
    Hud,
    /// R: camera back to its default.
    ResetCamera,
}

/// What the script asks of the Stage before a frame's update.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Inject {
    MouseDown(Button, f32, f32),
    MouseUp(Button, f32, f32),
    Motion(f32, f32),
    Wheel(f32),
    KeyDown(Key, bool),
    KeyUp(Key),
    /// A real resize of the window (miniquad::window::set_window_size); the
    /// Stage hears of it through its resize_event when X has done it.
    SetWindowSize(u32, u32),
    /// A resize event straight into the Stage: X cannot make a 0x0 window
    /// (the protocol forbids it), so a minimised 0x0 one is simulated.
    ResizeEvent(f32, f32),
    /// miniquad's window_minimized_event: on X11 also focus lost (FocusOut).
    FocusLost,
    /// window_restored_event (FocusIn).
    FocusGained,
    /// The next update sees `dt` grown by this many seconds.
    Suspend(f64),
    /// The light back at its start (Stage::restart_light).
    RestartLight,
    /// Judge the frame after its update (see [`Check`]).
    Check(Check),
}

/// What a fault must leave true, judged on the scene before and after one
/// update.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Check {
    /// After focus loss nothing stays held: the camera does not turn.
    NoOrbit,
    /// A huge dt moves the light at most one clamped step.
    SuspendClamped,
    /// Camera distance, pitch and eye stay in range and finite.
    CameraInRange,
}

impl Check {
    /// None when the check holds, else one line saying what went wrong.
    pub fn judge(self, before: &SceneState, after: &SceneState) -> Option<String> {
        let c = &after.camera;
        match self {
            Check::NoOrbit => {
                (c.yaw != before.camera.yaw || c.pitch != before.camera.pitch).then(|| {
                    format!(
                        "camera turned after focus loss: yaw {} -> {}, pitch {} -> {}",
                        before.camera.yaw, c.yaw, before.camera.pitch, c.pitch
                    )
                })
            }
            Check::SuspendClamped => {
                let step =
                    (after.light.azimuth - before.light.azimuth).rem_euclid(std::f32::consts::TAU);
                let limit = LIGHT_ORBIT_SPEED_RAD_S * MAX_DT_S + 1e-4;
                (step > limit || !after.light.position().is_finite()).then(|| {
                    format!(
                        "after a {SUSPEND_S} s suspend the light moved {step} rad (limit {limit})"
                    )
                })
            }
            Check::CameraInRange => {
                let ok = c.eye().is_finite()
                    && (MIN_DISTANCE_MM..=MAX_DISTANCE_MM).contains(&c.distance)
                    && c.pitch.abs() <= PITCH_LIMIT_RAD
                    && c.view_proj(0.0, 0.0).is_finite();
                (!ok).then(|| format!("camera out of range after extreme input: {c:?}"))
            }
        }
    }
}

/// How many of each fault the script injects over a run (the report's
/// "faults" object).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct FaultCounts {
    pub resizes: u64,
    pub zero_size_frames: u64,
    pub suspends: u64,
    pub focus_losses: u64,
    pub extreme_inputs: u64,
    pub checks: u64,
}

impl FaultCounts {
    pub fn count(&mut self, inject: &Inject) {
        match inject {
            Inject::SetWindowSize(..) => self.resizes += 1,
            Inject::Suspend(_) => self.suspends += 1,
            Inject::FocusLost => self.focus_losses += 1,
            Inject::Check(c) => {
                self.checks += 1;
                if *c == Check::CameraInRange {
                    self.extreme_inputs += 1;
                }
            }
            _ => {}
        }
    }
}

/// The script's input for frame `i`, appended to `out` (cleared first; the
/// caller keeps one buffer, so the soak itself allocates nothing per frame).
pub fn script(plan: &Plan, i: u64, out: &mut Vec<Inject>) {
    out.clear();
    if plan.in_faults(i) {
        faults(plan, i - plan.fault_start, out);
        return;
    }
    let (cx, cy) = (plan.width as f32 * 0.5, plan.height as f32 * 0.5);
    let c = i % CYCLE_FRAMES;
    // The light turns on the clock; from the same start each cycle it
    // covers the same arc, so the tenths see it alike.
    if c == 0 {
        out.push(Inject::RestartLight);
    }
    // The look switches once a period, so each cycle shows every look once.
    if i.is_multiple_of(MODEL_PERIOD_FRAMES) && i > 0 {
        out.push(Inject::KeyDown(Key::NextModel, false));
        out.push(Inject::KeyUp(Key::NextModel));
    }
    // Drag right for 40 frames, then left for 40: the camera comes back to
    // where the cycle began. The pitch sways with a sine that also returns.
    let half = CYCLE_FRAMES / 2;
    let (k, sign) = if c < half { (c, 1.0) } else { (c - half, -1.0) };
    let sway = |k: u64| 20.0 * (std::f32::consts::TAU * k as f32 / 40.0).sin();
    match k {
        0 => out.push(Inject::MouseDown(Button::Left, cx, cy)),
        1..=40 => out.push(Inject::Motion(
            cx + sign * DRAG_PX_PER_FRAME * k as f32,
            cy + sway(k),
        )),
        41 => out.push(Inject::MouseUp(
            Button::Left,
            cx + sign * DRAG_PX_PER_FRAME * 40.0,
            cy,
        )),
        _ => {}
    }
    // Three notches in, later three out.
    if c == 20 || c == 70 {
        let dy = if c == 20 { 1.0 } else { -1.0 };
        for _ in 0..3 {
            out.push(Inject::Wheel(dy));
        }
    }
}

/// The fault phase, `k` frames in. The regular script is paused, with no
/// button held (the phase starts on a cycle boundary).
fn faults(plan: &Plan, k: u64, out: &mut Vec<Inject>) {
    let (w, h) = (plan.width, plan.height);
    let (cx, cy) = (w as f32 * 0.5, h as f32 * 0.5);
    let storm_end = RESIZE_STORM_FRAMES;
    match k {
        // A new size every frame, down to 1x1 and up to the plan's size.
        0..RESIZE_STORM_FRAMES => {
            let f = k as u32;
            out.push(Inject::SetWindowSize(
                1 + (f * 37) % w.max(1),
                1 + (f * 23) % h.max(1),
            ));
        }
        _ if k == storm_end => out.push(Inject::SetWindowSize(w, h)),
        // Minimised to 0x0 for a while, then back.
        150 => {
            out.push(Inject::FocusLost);
            out.push(Inject::ResizeEvent(0.0, 0.0));
        }
        _ if k == 150 + ZERO_SIZE_FRAMES => {
            out.push(Inject::FocusGained);
            out.push(Inject::ResizeEvent(w as f32, h as f32));
        }
        // An hour-long suspend between two frames.
        200 => {
            out.push(Inject::Suspend(SUSPEND_S));
            out.push(Inject::Check(Check::SuspendClamped));
        }
        // Focus lost with the left button held mid-drag ...
        250 => {
            out.push(Inject::MouseDown(Button::Left, cx, cy));
            out.push(Inject::Motion(cx + 10.0, cy));
        }
        251 => {
            out.push(Inject::FocusLost);
            out.push(Inject::Motion(cx + 60.0, cy + 30.0));
            out.push(Inject::Check(Check::NoOrbit));
        }
        252 => {
            out.push(Inject::FocusGained);
            out.push(Inject::Motion(cx + 90.0, cy));
            out.push(Inject::Check(Check::NoOrbit));
        }
        // ... and with an orbit key held.
        260 => out.push(Inject::KeyDown(Key::OrbitRight, false)),
        261 => out.push(Inject::FocusLost),
        262 | 263 => out.push(Inject::Check(Check::NoOrbit)),
        264 => out.push(Inject::FocusGained),
        // Extreme zoom out, in, and pitch past both poles.
        300 => {
            for _ in 0..EXTREME_WHEEL_NOTCHES {
                out.push(Inject::Wheel(-1.0));
            }
            out.push(Inject::Check(Check::CameraInRange));
        }
        301 => {
            for _ in 0..EXTREME_WHEEL_NOTCHES {
                out.push(Inject::Wheel(1.0));
            }
            out.push(Inject::Check(Check::CameraInRange));
        }
        302 => {
            out.push(Inject::MouseDown(Button::Left, cx, cy));
            out.push(Inject::Motion(cx, cy + EXTREME_DRAG_PX));
            out.push(Inject::Check(Check::CameraInRange));
        }
        303 => {
            out.push(Inject::Motion(cx, cy - EXTREME_DRAG_PX));
            out.push(Inject::Check(Check::CameraInRange));
        }
        304 => out.push(Inject::MouseUp(Button::Left, cx, cy)),
        // The HUD off and on again.
        350 | 360 => {
            out.push(Inject::KeyDown(Key::Hud, false));
            out.push(Inject::KeyUp(Key::Hud));
        }
        // Back to the start pose, so the last tenth sees what the first saw.
        _ if k == FAULT_FRAMES - 1 => {
            out.push(Inject::KeyDown(Key::ResetCamera, false));
            out.push(Inject::KeyUp(Key::ResetCamera));
        }
        _ => {}
    }
}

/// Resident set size in KiB, from /proc/self/status (VmRSS is in kB
/// whatever the page size, unlike /proc/self/statm's pages). None where
/// there is no /proc.
///
/// Memory in use, not memory the allocator keeps: glibc gives each thread
/// that allocates (llvmpipe's rasterisers, the head's loading thread) an
/// arena of its own and holds freed pages in each, so with resizes and look
/// switches churning render targets the RSS of the same work varied by
/// 0.4 to 2.3 MB between runs (and by 0.44 MB, always, with one arena).
/// Returning the free pages first ([`release_free_memory`]) measures what a
/// leak would grow.
pub fn rss_kib() -> Option<i64> {
    release_free_memory();
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    status
        .lines()
        .find_map(|l| l.strip_prefix("VmRSS:"))
        .and_then(|v| v.trim().trim_end_matches("kB").trim().parse().ok())
}

/// Hands the allocator's free pages back to the system (glibc's
/// malloc_trim, which trims every arena); elsewhere nothing.
fn release_free_memory() {
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    {
        extern "C" {
            fn malloc_trim(pad: usize) -> i32;
        }
        // SAFETY: glibc's malloc_trim takes no pointers and may be called
        // at any time from any thread.
        unsafe {
            malloc_trim(0);
        }
    }
}

/// Everything measured over a run.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Measured {
    pub frames: u64,
    pub wall_s: f64,
    pub size: (u32, u32),
    pub renderer: String,
    pub rss_warmup_kib: Option<i64>,
    pub rss_end_kib: Option<i64>,
    pub rss_peak_kib: Option<i64>,
    pub gl_errors: u64,
    pub gl_error_passes: Vec<String>,
    /// Wall time between frame starts, ms, one per frame.
    pub frame_ms: Vec<f64>,
    /// The look each frame drew (its index in `Look::ALL`).
    pub frame_look: Vec<u8>,
    pub model_switches: u64,
    pub faults: FaultCounts,
    /// One line per failed fault check.
    pub fault_failures: Vec<String>,
}

/// The verdict and its figures.
#[derive(Clone, Debug, PartialEq)]
pub struct Report {
    pub m: Measured,
    /// Over every look, for the record (not judged).
    pub first_median_ms: f64,
    pub last_median_ms: f64,
    /// Per look (Look::ALL's order), the last tenth's median over the
    /// first's: None where neither tenth drew the look, NaN where only one
    /// did.
    pub drift_by_look: [Option<f64>; Look::ALL.len()],
    /// Their median (NaN where one is NaN or none was measured): what is
    /// judged.
    pub drift_ratio: f64,
    pub rss_growth_kib: Option<i64>,
    /// Empty when the run passed.
    pub failures: Vec<String>,
}

fn median(v: &[f64]) -> f64 {
    stats::summarize(v).map_or(f64::NAN, |s| s.p50)
}

pub fn judge(plan: &Plan, m: Measured) -> Report {
    // Frame times in `r`, of `look` only where given.
    let slice = |r: std::ops::Range<u64>, look: Option<u8>| -> Vec<f64> {
        let (a, b) = (r.start as usize, (r.end as usize).min(m.frame_ms.len()));
        (a..b)
            .filter(|&i| look.is_none() || m.frame_look.get(i).copied() == look)
            .map(|i| m.frame_ms[i])
            .collect()
    };
    let first_median_ms = median(&slice(plan.first_tenth(), None));
    let last_median_ms = median(&slice(plan.last_tenth(), None));
    let drift_by_look: [Option<f64>; Look::ALL.len()] = std::array::from_fn(|l| {
        let look = Some(l as u8);
        let (first, last) = (
            slice(plan.first_tenth(), look),
            slice(plan.last_tenth(), look),
        );
        (!first.is_empty() || !last.is_empty()).then(|| median(&last) / median(&first))
    });
    let judged: Vec<(usize, f64)> = (0..Look::ALL.len())
        .filter_map(|l| drift_by_look[l].map(|r| (l, r)))
        .collect();
    // NaN (a look in only one tenth, or no frames measured) fails too.
    let ratios: Vec<f64> = judged.iter().map(|&(_, r)| r).collect();
    let drift_ratio = if ratios.iter().any(|r| r.is_nan()) {
        f64::NAN
    } else {
        median(&ratios)
    };
    let per_look: Vec<String> = judged
        .iter()
        .map(|&(l, r)| format!("{} {r:.3}", Look::ALL[l].name()))
        .collect();
    let rss_growth_kib = m.rss_end_kib.zip(m.rss_warmup_kib).map(|(e, w)| e - w);
    let mut failures = Vec::new();
    if m.frames < plan.frames {
        failures.push(format!("only {} of {} frames drawn", m.frames, plan.frames));
    }
    match rss_growth_kib {
        Some(g) if g > MAX_RSS_GROWTH_KIB => failures.push(format!(
            "resident memory grew {g} KiB after warm-up (limit {MAX_RSS_GROWTH_KIB})"
        )),
        Some(_) => {}
        None => failures.push("no /proc/self/status: resident memory unknown".into()),
    }
    if m.gl_errors > 0 {
        failures.push(format!(
            "{} GL errors (passes: {})",
            m.gl_errors,
            m.gl_error_passes.join(", ")
        ));
    }
    if drift_ratio.is_nan() || drift_ratio > MAX_DRIFT_RATIO {
        failures.push(format!(
            "{DRIFT_FAILURE}: the last tenth's median over the first's, per look: {} \
             (their median {drift_ratio:.3}, limit {MAX_DRIFT_RATIO})",
            per_look.join(", ")
        ));
    }
    failures.extend(m.fault_failures.iter().cloned());
    if m.model_switches == 0 {
        failures.push("the shading model never switched".into());
    }
    Report {
        m,
        first_median_ms,
        last_median_ms,
        drift_by_look,
        drift_ratio,
        rss_growth_kib,
        failures,
    }
}

impl Report {
    pub fn passed(&self) -> bool {
        self.failures.is_empty()
    }

    /// One JSON object on one line.
    pub fn json(&self) -> String {
        let m = &self.m;
        let f = &m.faults;
        let kib = |v: Option<i64>| json::optional(v, |v| v.to_string());
        let mut faults = Object::new();
        faults
            .raw("resizes", f.resizes)
            .raw("zero_size_frames", f.zero_size_frames)
            .raw("suspends", f.suspends)
            .raw("focus_losses", f.focus_losses)
            .raw("extreme_inputs", f.extreme_inputs)
            .raw("checks", f.checks);
        let failures = self.failures.iter().map(|s| json::string(s));
        let mut by_look = Object::new();
        for (look, r) in Look::ALL.iter().zip(self.drift_by_look) {
            by_look.raw(look.name(), json::optional(r, |r| json::number(r, 4)));
        }
        let mut soak = Object::new();
        soak.raw("frames", m.frames)
            .num("wall_s", m.wall_s, 4)
            .raw("size", json::array([m.size.0, m.size.1]))
            .str("renderer", &m.renderer)
            .raw("rss_warmup_kib", kib(m.rss_warmup_kib))
            .raw("rss_end_kib", kib(m.rss_end_kib))
            .raw("rss_peak_kib", kib(m.rss_peak_kib))
            .raw("rss_growth_kib", kib(self.rss_growth_kib))
            .raw("gl_errors", m.gl_errors)
            .num("first_tenth_median_ms", self.first_median_ms, 4)
            .num("last_tenth_median_ms", self.last_median_ms, 4)
            .num("drift_ratio", self.drift_ratio, 4)
            .raw("drift_by_look", by_look.finish())
            .raw("model_switches", m.model_switches)
            .raw("faults", faults.finish())
            .raw("passed", self.passed())
            .raw("failures", json::array(failures));
        let mut o = Object::new();
        o.raw("soak", soak.finish());
        o.finish()
    }

    /// A few lines for a person.
    pub fn summary(&self) -> String {
        let m = &self.m;
        let kib = |v: Option<i64>| v.map_or("?".into(), |v| format!("{v} KiB"));
        let mut s = format!(
            "soak: {} frames in {:.1} s at {}x{} on {}\n\
             memory: {} after warm-up, {} at the end, peak {} (growth {}, limit {MAX_RSS_GROWTH_KIB} KiB)\n\
             frame time: median {:.3} ms in the first tenth, {:.3} ms in the last; per look, \
             last over first: {} (median {:.3}, limit {MAX_DRIFT_RATIO})\n\
             GL errors: {}; model switches: {}; faults: {} resizes, {} frames at 0x0, {} suspends, \
             {} focus losses, {} extreme inputs, {} checks\n",
            m.frames,
            m.wall_s,
            m.size.0,
            m.size.1,
            m.renderer,
            kib(m.rss_warmup_kib),
            kib(m.rss_end_kib),
            kib(m.rss_peak_kib),
            kib(self.rss_growth_kib),
            self.first_median_ms,
            self.last_median_ms,
            Look::ALL
                .iter()
                .zip(self.drift_by_look)
                .filter_map(|(l, r)| Some(format!("{} {:.2}", l.name(), r?)))
                .collect::<Vec<_>>()
                .join(", "),
            self.drift_ratio,
            m.gl_errors,
            m.model_switches,
            m.faults.resizes,
            m.faults.zero_size_frames,
            m.faults.suspends,
            m.faults.focus_losses,
            m.faults.extreme_inputs,
            m.faults.checks,
        );
        if self.passed() {
            s.push_str("soak: passed\n");
        } else {
            for f in &self.failures {
                s.push_str(&format!("soak: FAILED: {f}\n"));
            }
        }
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::shading::{Model, Terms};

    #[test]
    fn phases_do_not_overlap() {
        for frames in [MIN_FRAMES, QUICK_FRAMES, DEFAULT_FRAMES, 12_345] {
            let p = Plan::new(frames, 256, 144);
            let faults = p.fault_start..p.fault_start + FAULT_FRAMES;
            assert!(p.first_tenth().end <= faults.start, "{p:?}");
            assert!(faults.end <= p.last_tenth().start, "{p:?}");
            assert_eq!(p.fault_start % CYCLE_FRAMES, 0);
            assert_eq!(p.tenth % CYCLE_FRAMES, 0);
        }
    }

    #[test]
    fn the_script_injects_every_fault_and_returns_to_rest() {
        let p = Plan::new(QUICK_FRAMES, 256, 144);
        let mut counts = FaultCounts::default();
        let mut buf = Vec::new();
        let mut down = false;
        for i in 0..p.frames {
            script(&p, i, &mut buf);
            for inj in &buf {
                counts.count(inj);
                match inj {
                    Inject::MouseDown(..) => down = true,
                    // Focus loss releases the button in the Stage (release_all).
                    Inject::MouseUp(..) | Inject::FocusLost => down = false,
                    Inject::SetWindowSize(w, h) => assert!(*w >= 1 && *h >= 1),
                    _ => {}
                }
            }
            // A cycle boundary finds the button up, so the faults and the
            // measured tenths start from rest.
            if (i + 1).is_multiple_of(CYCLE_FRAMES) {
                assert!(!down, "button held at frame {i}");
            }
        }
        assert_eq!(counts.resizes, RESIZE_STORM_FRAMES + 1);
        assert_eq!(counts.suspends, 1);
        assert_eq!(counts.focus_losses, 3);
        assert!(counts.checks >= 7);
    }

    /// Frames of each look (index into Look::ALL) in a range of frames,
    /// following the script's key presses from the start as the Stage does.
    fn frames_per_look(p: &Plan, range: std::ops::Range<u64>) -> Vec<u64> {
        let (mut look, mut counts, mut buf) = (0, vec![0; Look::ALL.len()], Vec::new());
        for i in 0..range.end {
            script(p, i, &mut buf);
            if buf.contains(&Inject::KeyDown(Key::NextModel, false)) {
                look = (look + 1) % Look::ALL.len();
            }
            if range.contains(&i) {
                counts[look] += 1;
            }
        }
        counts
    }

    #[test]
    fn both_measured_tenths_show_every_look_equally() {
        for frames in [MIN_FRAMES, QUICK_FRAMES, 12_345] {
            let p = Plan::new(frames, 64, 48);
            let first = frames_per_look(&p, p.first_tenth());
            let last = frames_per_look(&p, p.last_tenth());
            assert_eq!(first, last, "{frames} frames");
            assert!(first.iter().all(|&n| n == first[0] && n > 0), "{first:?}");
        }
    }

    #[test]
    fn every_cycle_outside_the_faults_restarts_the_light() {
        let p = Plan::new(QUICK_FRAMES, 64, 48);
        let mut buf = Vec::new();
        for i in 0..p.frames {
            script(&p, i, &mut buf);
            let restarts = buf.iter().filter(|j| **j == Inject::RestartLight).count();
            let at_cycle_start = i % CYCLE_FRAMES == 0 && !p.in_faults(i);
            assert_eq!(restarts, usize::from(at_cycle_start), "frame {i}");
        }
    }

    #[test]
    fn checks_catch_what_they_are_for() {
        let s = SceneState::new(Model::Paper, Terms::ALL_ON, true);
        assert_eq!(Check::NoOrbit.judge(&s, &s), None);
        let mut turned = s;
        turned.camera.orbit(0.1, 0.0);
        assert!(Check::NoOrbit.judge(&s, &turned).is_some());
        let mut flung = s;
        flung.light.turn(1.0, 0.0);
        assert!(Check::SuspendClamped.judge(&s, &flung).is_some());
        assert_eq!(Check::CameraInRange.judge(&s, &s), None);
        let mut far = s;
        far.camera.distance = 1e9;
        assert!(Check::CameraInRange.judge(&s, &far).is_some());
    }

    /// The looks as the script switches them (one period each, in turn).
    fn script_looks(frames: usize) -> Vec<u8> {
        (0..frames)
            .map(|i| ((i as u64 / MODEL_PERIOD_FRAMES) % Look::ALL.len() as u64) as u8)
            .collect()
    }

    fn measured(frame_ms: Vec<f64>, growth: i64) -> Measured {
        Measured {
            frames: frame_ms.len() as u64,
            frame_look: script_looks(frame_ms.len()),
            rss_warmup_kib: Some(50_000),
            rss_end_kib: Some(50_000 + growth),
            frame_ms,
            model_switches: 10,
            ..Default::default()
        }
    }

    #[test]
    fn the_verdict_judges_memory_drift_and_errors() {
        let p = Plan::new(MIN_FRAMES, 64, 64);
        let flat = vec![2.0; MIN_FRAMES as usize];
        let r = judge(&p, measured(flat.clone(), 100));
        assert!(r.passed(), "{:?}", r.failures);
        assert!(r.json().contains("\"passed\":true") && !r.json().contains('\n'));
        assert!(!judge(&p, measured(flat.clone(), 2048)).passed());
        let rising: Vec<f64> = (0..MIN_FRAMES).map(|i| 1.0 + i as f64 * 0.01).collect();
        let r = judge(&p, measured(rising, 0));
        assert!(r.failures.iter().any(|f| f.contains("drifted")), "{r:?}");
        let mut m = measured(flat, 0);
        m.gl_errors = 3;
        m.gl_error_passes = vec!["scene".into()];
        assert!(judge(&p, m).failures[0].contains("scene"));
        let short = judge(&p, measured(vec![2.0; 10], 0));
        assert!(!short.passed());
    }

    #[test]
    fn drift_is_judged_look_by_look() {
        let p = Plan::new(MIN_FRAMES, 64, 64);
        let n = MIN_FRAMES as usize;
        let looks = script_looks(n);
        let last = |i: usize| i as u64 >= p.last_tenth().start;
        // Looks of very different costs, none drifting, pass.
        let steps: Vec<f64> = looks.iter().map(|&l| 1.0 + 5.0 * l as f64).collect();
        let r = judge(&p, measured(steps, 0));
        assert!(r.passed(), "{:?}", r.failures);
        assert!(
            r.json().contains("\"drift_by_look\":{\"paper\":1.0000"),
            "{}",
            r.json()
        );
        // Every look 60 % dearer at the end fails, named look by look.
        let grown: Vec<f64> = (0..n)
            .map(|i| (1.0 + 5.0 * looks[i] as f64) * if last(i) { 1.6 } else { 1.0 })
            .collect();
        let r = judge(&p, measured(grown, 0));
        assert!((r.drift_ratio - 1.6).abs() < 1e-9, "{r:?}");
        assert!(r.failures.iter().any(|f| f.contains("tsd 1.600")), "{r:?}");
        // One look alone twice as dear is reported, and is not a drift.
        let tsd = Look::TextureSpace as usize;
        let one: Vec<f64> = (0..n)
            .map(|i| {
                if looks[i] as usize == tsd && last(i) {
                    20.0
                } else {
                    10.0
                }
            })
            .collect();
        let r = judge(&p, measured(one, 0));
        assert_eq!(r.drift_by_look[tsd], Some(2.0));
        assert!(r.passed(), "{:?}", r.failures);
    }

    #[test]
    fn rss_is_read_where_there_is_proc() {
        if std::path::Path::new("/proc/self/status").exists() {
            assert!(rss_kib().is_some_and(|k| k > 0));
        }
    }
}
