//! Input, recorded by the event handlers and applied once per frame in
//! `update(dt)`. Keys scale by dt (they are held over time); mouse and touch
//! deltas do not (each event already is a motion), see bevyengine/bevy#15109.

use glam::Vec2;
use miniquad::{KeyCode, KeyMods, MouseButton, TouchPhase};

use crate::scene::camera::OrbitCamera;
use crate::scene::light::Light;
use crate::shading::technique::{Diffusion, Look, Specular, Technique};
use crate::shading::{Model, Terms};

/// Radians of orbit per pixel of drag.
pub const ORBIT_RAD_PER_PX: f32 = 0.006;
/// Radians of light motion per pixel of drag.
pub const LIGHT_RAD_PER_PX: f32 = 0.008;
/// Zoom factor per wheel notch (< 1: closer).
pub const ZOOM_PER_NOTCH: f32 = 0.9;
/// Held-key rates.
pub const KEY_ORBIT_RAD_S: f32 = 1.5;
pub const KEY_ZOOM_PER_S: f32 = 2.0;
pub const KEY_PAN_MM_S: f32 = 150.0;
pub const KEY_LIGHT_RAD_S: f32 = 1.5;
pub const KEY_LIGHT_PUSH_PER_S: f32 = 1.8;
/// dt is clamped: miniquad's desktop clock is not monotonic, and a resume
/// from suspend must not fling the light a full turn.
pub const MAX_DT_S: f32 = 0.1;

/// Everything the user can change.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SceneState {
    pub camera: OrbitCamera,
    /// Where R puts the camera back: the head's start framing.
    pub home: OrbitCamera,
    pub light: Light,
    pub model: Model,
    /// How light diffuses under the skin: with `model` it names the look
    /// (src/shading/technique.rs Look).
    pub diffusion: Diffusion,
    pub technique: Technique,
    pub terms: Terms,
    pub hud: bool,
    /// The HUD's full panel (every key and setting) instead of its compact
    /// corner (look, frame time, fps).
    pub hud_keys: bool,
}

impl SceneState {
    pub fn look(&self) -> Look {
        Look::of(self.model, self.diffusion)
    }

    pub fn new(model: Model, terms: Terms, hud: bool) -> SceneState {
        SceneState {
            camera: OrbitCamera::default(),
            home: OrbitCamera::default(),
            light: Light::default(),
            model,
            diffusion: Diffusion::None,
            technique: Technique::default(),
            terms,
            hud,
            hud_keys: false,
        }
    }
}

/// One-shot commands from key presses.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Action {
    ResetCamera,
    ToggleLightOrbit,
    NextModel,
    ToggleAmbient,
    ToggleDiffuse,
    ToggleSpecular,
    ToggleNoise,
    /// H: compact, then the full panel, then hidden.
    CycleHud,
    /// F1 and ?: the full panel on or off.
    ToggleKeyList,
    ToggleTranslucency,
    ToggleSpecularLobe,
    ToggleHdr,
    TogglePaperPath,
    Exposure(i8),
    LightIntensity(i8),
    NextSssSamples,
    Quit,
}

/// Presses queued between two frames; more than this in one frame are
/// dropped (nobody types that fast), so recording never allocates.
const MAX_ACTIONS: usize = 16;
const MAX_TOUCHES: usize = 2;

#[derive(Clone, Copy, Debug, Default, PartialEq)]
struct Held {
    orbit: Vec2, // yaw, pitch, each -1..1
    zoom: f32,
    pan: Vec2,
    light: Vec2,
    light_push: f32,
}

#[derive(Clone, Copy, Debug, Default)]
struct Touch {
    id: u64,
    pos: Vec2,
}

/// Recorded input, applied and cleared by [`Controls::apply`].
#[derive(Clone, Debug, Default)]
pub struct Controls {
    keys: [bool; 16],
    mouse: Vec2,
    buttons: [bool; 3], // left, right, middle
    shift: bool,
    orbit_px: Vec2,
    pan_px: Vec2,
    light_px: Vec2,
    wheel: f32,
    pinch_ln: f32, // ln of the zoom factor accumulated from pinches
    actions: [Option<Action>; MAX_ACTIONS],
    touches: [Option<Touch>; MAX_TOUCHES],
    /// Whether anything was recorded since the last apply: a frame with no
    /// input and nothing animating needs no re-render.
    pub dirty: bool,
}

/// The held keys the controls track, as indices into `Controls::keys`.
fn held_index(key: KeyCode) -> Option<usize> {
    use KeyCode::*;
    Some(match key {
        Left => 0,
        Right => 1,
        Up => 2,
        Down => 3,
        Equal | KpAdd | PageUp => 4,
        Minus | KpSubtract | PageDown => 5,
        A => 6,
        D => 7,
        W => 8,
        S => 9,
        J => 10,
        L => 11,
        I => 12,
        K => 13,
        U => 14,
        O => 15,
        _ => return None,
    })
}

fn action_for(key: KeyCode) -> Option<Action> {
    use KeyCode::*;
    Some(match key {
        R => Action::ResetCamera,
        Space => Action::ToggleLightOrbit,
        M => Action::NextModel,
        Key1 => Action::ToggleAmbient,
        Key2 => Action::ToggleDiffuse,
        Key3 => Action::ToggleSpecular,
        Key4 => Action::ToggleNoise,
        H => Action::CycleHud,
        F1 | Slash => Action::ToggleKeyList,
        T => Action::ToggleTranslucency,
        P => Action::ToggleSpecularLobe,
        X => Action::ToggleHdr,
        E => Action::TogglePaperPath,
        LeftBracket => Action::Exposure(-1),
        RightBracket => Action::Exposure(1),
        Comma => Action::LightIntensity(-1),
        Period => Action::LightIntensity(1),
        G => Action::NextSssSamples,
        Escape => Action::Quit,
        _ => return None,
    })
}

impl Controls {
    pub fn key_down(&mut self, key: KeyCode, mods: KeyMods, repeat: bool) {
        self.shift = mods.shift;
        if let Some(i) = held_index(key) {
            self.keys[i] = true;
            self.dirty = true;
        }
        if !repeat {
            if let Some(a) = action_for(key) {
                self.push_action(a);
            }
        }
    }

    pub fn key_up(&mut self, key: KeyCode, mods: KeyMods) {
        self.shift = mods.shift;
        if let Some(i) = held_index(key) {
            self.keys[i] = false;
        }
    }

    /// Focus lost: nothing stays held, or the camera would spin forever.
    pub fn release_all(&mut self) {
        self.keys = [false; 16];
        self.buttons = [false; 3];
        self.touches = [None; MAX_TOUCHES];
    }

    fn push_action(&mut self, a: Action) {
        if let Some(slot) = self.actions.iter_mut().find(|s| s.is_none()) {
            *slot = Some(a);
            self.dirty = true;
        }
    }

    pub fn mouse_button(
        &mut self,
        button: MouseButton,
        down: bool,
        x: f32,
        y: f32,
        mods: Option<KeyMods>,
    ) {
        if let Some(m) = mods {
            self.shift = m.shift;
        }
        let i = match button {
            MouseButton::Left => 0,
            MouseButton::Right => 1,
            MouseButton::Middle => 2,
            MouseButton::Unknown => return,
        };
        self.buttons[i] = down;
        self.mouse = Vec2::new(x, y);
    }

    pub fn mouse_motion(&mut self, x: f32, y: f32) {
        let p = Vec2::new(x, y);
        let d = p - self.mouse;
        self.mouse = p;
        if !d.is_finite() {
            return;
        }
        if self.buttons[0] && self.shift {
            self.light_px += d;
        } else if self.buttons[0] {
            self.orbit_px += d;
        } else if self.buttons[1] || self.buttons[2] {
            self.pan_px += d;
        } else {
            return;
        }
        self.dirty = true;
    }

    pub fn set_shift(&mut self, shift: bool) {
        self.shift = shift;
    }

    pub fn wheel(&mut self, dy: f32) {
        if dy.is_finite() {
            // Browsers report pixels, desktops notches: only the sign and a
            // bounded size count.
            self.wheel += dy.clamp(-3.0, 3.0).signum();
            self.dirty = true;
        }
    }

    /// One finger orbits; two pinch (zoom) and pan with their midpoint.
    pub fn touch(&mut self, phase: TouchPhase, id: u64, x: f32, y: f32) {
        let p = Vec2::new(x, y);
        if !p.is_finite() {
            return;
        }
        let before = self.touch_points();
        match phase {
            TouchPhase::Started => {
                if let Some(slot) = self.touches.iter_mut().find(|t| t.is_none()) {
                    *slot = Some(Touch { id, pos: p });
                }
                return;
            }
            TouchPhase::Ended | TouchPhase::Cancelled => {
                for t in self.touches.iter_mut() {
                    if t.is_some_and(|t| t.id == id) {
                        *t = None;
                    }
                }
                return;
            }
            TouchPhase::Moved => {
                for t in self.touches.iter_mut().flatten() {
                    if t.id == id {
                        t.pos = p;
                    }
                }
            }
        }
        let after = self.touch_points();
        match (before, after) {
            ((Some(a0), None), (Some(a1), None)) | ((None, Some(a0)), (None, Some(a1))) => {
                self.orbit_px += a1 - a0;
            }
            ((Some(a0), Some(b0)), (Some(a1), Some(b1))) => {
                let (d0, d1) = (a0.distance(b0), a1.distance(b1));
                if d0 > 1.0 && d1 > 1.0 {
                    self.pinch_ln += (d0 / d1).ln();
                }
                self.pan_px += (a1 + b1 - a0 - b0) * 0.5;
            }
            _ => return,
        }
        self.dirty = true;
    }

    fn touch_points(&self) -> (Option<Vec2>, Option<Vec2>) {
        (
            self.touches[0].map(|t| t.pos),
            self.touches[1].map(|t| t.pos),
        )
    }

    /// Whether a held key will move something next frame.
    pub fn any_held(&self) -> bool {
        self.keys.iter().any(|&k| k)
    }

    fn held(&self) -> Held {
        let k = |i: usize| if self.keys[i] { 1.0 } else { 0.0 };
        Held {
            orbit: Vec2::new(k(1) - k(0), k(2) - k(3)),
            zoom: k(5) - k(4),
            pan: Vec2::new(k(7) - k(6), k(8) - k(9)),
            light: Vec2::new(k(11) - k(10), k(12) - k(13)),
            light_push: k(15) - k(14),
        }
    }

    /// Applies what was recorded to the scene and clears it. Returns false
    /// when Quit was asked for.
    pub fn apply(&mut self, s: &mut SceneState, dt: f32, viewport_height_px: f32) -> bool {
        let dt = if dt.is_finite() {
            dt.clamp(0.0, MAX_DT_S)
        } else {
            0.0
        };
        let h = self.held();
        let c = &mut s.camera;
        c.orbit(
            -self.orbit_px.x * ORBIT_RAD_PER_PX + h.orbit.x * KEY_ORBIT_RAD_S * dt,
            self.orbit_px.y * ORBIT_RAD_PER_PX + h.orbit.y * KEY_ORBIT_RAD_S * dt,
        );
        c.zoom(ZOOM_PER_NOTCH.powf(self.wheel) * self.pinch_ln.exp());
        c.zoom(KEY_ZOOM_PER_S.powf(h.zoom * dt));
        let mm = c.mm_per_pixel(viewport_height_px);
        c.pan(-self.pan_px.x * mm, self.pan_px.y * mm);
        c.pan(h.pan.x * KEY_PAN_MM_S * dt, h.pan.y * KEY_PAN_MM_S * dt);
        s.light.turn(
            self.light_px.x * LIGHT_RAD_PER_PX + h.light.x * KEY_LIGHT_RAD_S * dt,
            -self.light_px.y * LIGHT_RAD_PER_PX + h.light.y * KEY_LIGHT_RAD_S * dt,
        );
        s.light.push(KEY_LIGHT_PUSH_PER_S.powf(h.light_push * dt));
        s.light.update(dt);

        let mut keep_running = true;
        for a in self.actions.iter_mut().filter_map(Option::take) {
            match a {
                Action::ResetCamera => s.camera = s.home,
                Action::ToggleLightOrbit => s.light.orbiting = !s.light.orbiting,
                Action::NextModel => (s.model, s.diffusion) = s.look().next().split(),
                Action::ToggleAmbient => s.terms.ambient = !s.terms.ambient,
                Action::ToggleDiffuse => s.terms.diffuse = !s.terms.diffuse,
                Action::ToggleSpecular => s.terms.specular = !s.terms.specular,
                Action::ToggleNoise => s.terms.noise = !s.terms.noise,
                Action::CycleHud => {
                    (s.hud, s.hud_keys) = match (s.hud, s.hud_keys) {
                        (true, false) => (true, true),
                        (true, true) => (false, false),
                        (false, _) => (true, false),
                    }
                }
                Action::ToggleKeyList => (s.hud, s.hud_keys) = (true, !(s.hud && s.hud_keys)),
                Action::ToggleTranslucency => s.technique.translucency = !s.technique.translucency,
                Action::ToggleSpecularLobe => {
                    s.technique.specular = match s.technique.specular {
                        Specular::BlinnPhong => Specular::Kelemen,
                        Specular::Kelemen => Specular::BlinnPhong,
                    }
                }
                Action::ToggleHdr => s.technique.hdr = !s.technique.hdr,
                Action::TogglePaperPath => s.technique.exact = !s.technique.exact,
                Action::Exposure(steps) => s.technique.step_exposure(steps as f32),
                Action::LightIntensity(steps) => s.technique.step_intensity(steps as f32),
                Action::NextSssSamples => s.technique.next_sss_samples(),
                Action::Quit => keep_running = false,
            }
        }
        self.orbit_px = Vec2::ZERO;
        self.pan_px = Vec2::ZERO;
        self.light_px = Vec2::ZERO;
        self.wheel = 0.0;
        self.pinch_ln = 0.0;
        self.dirty = false;
        keep_running
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scene() -> SceneState {
        let mut s = SceneState::new(Model::Paper, Terms::ALL_ON, true);
        s.light.orbiting = false;
        s
    }

    fn no_mods() -> KeyMods {
        KeyMods::default()
    }

    #[test]
    fn drag_orbits_by_pixels_not_by_dt() {
        let (mut a, mut b) = (scene(), scene());
        for (s, dt) in [(&mut a, 0.001), (&mut b, 0.05)] {
            let mut c = Controls::default();
            c.mouse_button(MouseButton::Left, true, 100.0, 100.0, None);
            c.mouse_motion(150.0, 100.0);
            c.apply(s, dt, 720.0);
        }
        assert_eq!(a.camera.yaw, b.camera.yaw);
        assert_ne!(a.camera.yaw, scene().camera.yaw);
    }

    #[test]
    fn shift_drag_moves_the_light_and_right_drag_pans() {
        let mut s = scene();
        let mut c = Controls::default();
        c.set_shift(true);
        c.mouse_button(MouseButton::Left, true, 0.0, 0.0, None);
        c.mouse_motion(40.0, 0.0);
        c.apply(&mut s, 0.016, 720.0);
        assert_ne!(s.light.azimuth, scene().light.azimuth);
        assert_eq!(s.camera, scene().camera);

        let mut c = Controls::default();
        c.mouse_button(MouseButton::Right, true, 0.0, 0.0, None);
        c.mouse_motion(40.0, 0.0);
        c.apply(&mut s, 0.016, 720.0);
        assert_ne!(s.camera.target, scene().camera.target);
    }

    #[test]
    fn keys_scale_by_dt_and_actions_fire_once() {
        let mut s = scene();
        let mut c = Controls::default();
        c.key_down(KeyCode::Right, no_mods(), false);
        c.key_down(KeyCode::M, no_mods(), false);
        c.key_down(KeyCode::M, no_mods(), true); // auto-repeat: ignored
        let yaw0 = s.camera.yaw;
        c.apply(&mut s, 0.1, 720.0);
        assert!((s.camera.yaw - yaw0 - KEY_ORBIT_RAD_S * 0.1).abs() < 1e-5);
        assert_eq!(s.model, Model::Corrected);
        c.apply(&mut s, 0.1, 720.0);
        assert_eq!(s.model, Model::Corrected);
        c.release_all();
        let yaw1 = s.camera.yaw;
        c.apply(&mut s, 0.1, 720.0);
        assert_eq!(s.camera.yaw, yaw1);
    }

    #[test]
    fn huge_and_bad_dt_are_clamped() {
        let mut s = scene();
        s.light.orbiting = true;
        let az = s.light.azimuth;
        Controls::default().apply(&mut s, 1e6, 720.0);
        let moved = (s.light.azimuth - az).abs();
        assert!(moved <= crate::scene::light::LIGHT_ORBIT_SPEED_RAD_S * MAX_DT_S + 1e-5);
        Controls::default().apply(&mut s, f32::NAN, 0.0);
        assert!(s.light.position().is_finite() && s.camera.eye().is_finite());
    }

    #[test]
    fn toggles_and_reset() {
        let mut s = scene();
        let mut c = Controls::default();
        for k in [KeyCode::Key1, KeyCode::Key2, KeyCode::Key3, KeyCode::Key4] {
            c.key_down(k, no_mods(), false);
        }
        c.apply(&mut s, 0.0, 720.0);
        assert_eq!(s.terms.as_vec4(), [0.0; 4]);
        // H: compact, full, hidden, compact again.
        assert!(s.hud && !s.hud_keys);
        for want in [(true, true), (false, false), (true, false)] {
            c.key_down(KeyCode::H, no_mods(), false);
            c.apply(&mut s, 0.0, 720.0);
            assert_eq!((s.hud, s.hud_keys), want);
        }
        // F1 (and ?) the key list, from anywhere.
        c.key_down(KeyCode::F1, no_mods(), false);
        c.apply(&mut s, 0.0, 720.0);
        assert_eq!((s.hud, s.hud_keys), (true, true));
        c.key_down(KeyCode::Slash, no_mods(), false);
        c.apply(&mut s, 0.0, 720.0);
        assert_eq!((s.hud, s.hud_keys), (true, false));
        s.camera.orbit(1.0, 1.0);
        c.key_down(KeyCode::R, no_mods(), false);
        c.apply(&mut s, 0.0, 720.0);
        assert_eq!(s.camera, OrbitCamera::default());
        c.key_down(KeyCode::Escape, no_mods(), false);
        assert!(!c.apply(&mut s, 0.0, 720.0));
    }

    #[test]
    fn technique_keys_switch_the_look_and_settings() {
        let mut s = scene();
        let t0 = s.technique;
        let mut c = Controls::default();
        for k in [
            KeyCode::T,
            KeyCode::P,
            KeyCode::X,
            KeyCode::RightBracket,
            KeyCode::Period,
            KeyCode::G,
        ] {
            c.key_down(k, no_mods(), false);
        }
        c.apply(&mut s, 0.0, 720.0);
        let t = s.technique;
        assert_eq!(t.translucency, !t0.translucency);
        assert_ne!(t.specular, t0.specular);
        assert_eq!(t.hdr, !t0.hdr);
        assert!(t.exposure_ev > t0.exposure_ev && t.light_intensity > t0.light_intensity);
        assert_ne!(t.sss_samples, t0.sss_samples);
        let mut looks = vec![s.look()];
        for _ in 0..Look::ALL.len() {
            c.key_down(KeyCode::M, no_mods(), false);
            c.apply(&mut s, 0.0, 720.0);
            looks.push(s.look());
        }
        assert_eq!(looks.first(), looks.last());
        assert!(looks.contains(&Look::ScreenSpace) && looks.contains(&Look::PreIntegrated));
    }

    #[test]
    fn pinch_zooms_and_one_finger_orbits() {
        let mut s = scene();
        let mut c = Controls::default();
        c.touch(TouchPhase::Started, 1, 100.0, 100.0);
        c.touch(TouchPhase::Moved, 1, 130.0, 100.0);
        c.apply(&mut s, 0.016, 720.0);
        assert_ne!(s.camera.yaw, scene().camera.yaw);
        let d0 = s.camera.distance;
        c.touch(TouchPhase::Started, 2, 200.0, 100.0);
        c.touch(TouchPhase::Moved, 2, 300.0, 100.0); // fingers apart: closer
        c.apply(&mut s, 0.016, 720.0);
        assert!(s.camera.distance < d0);
        c.touch(TouchPhase::Ended, 1, 0.0, 0.0);
        c.touch(TouchPhase::Ended, 2, 0.0, 0.0);
        c.touch(TouchPhase::Moved, 2, 0.0, 0.0);
        c.apply(&mut s, 0.016, 720.0);
        assert!(s.camera.eye().is_finite());
    }
}
