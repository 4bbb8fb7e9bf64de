//! The orbit camera: yaw and pitch around a target, a distance, a pan.
//! Units are millimetres, like the head.

use glam::camera::rh::{proj::opengl::perspective, view::look_at_mat4};
use glam::{Mat4, Vec3};

/// Pitch stops short of the poles, where the view's up vector would flip.
pub const PITCH_LIMIT_RAD: f32 = 1.45;
/// Closest and farthest orbit distances, from the target.
pub const MIN_DISTANCE_MM: f32 = 120.0;
pub const MAX_DISTANCE_MM: f32 = 3000.0;
/// The view before a head is measured: a 240 mm tall head fills about 60%
/// of the height, with room for the neck and the light's orbit.
pub const DEFAULT_DISTANCE_MM: f32 = 650.0;
/// The start view of a measured head ([`OrbitCamera::framing`]): its crown
/// to chin fills this share of the view's height, leaving room above the
/// crown and for the neck below. Chosen so the built-in head (160 mm broad,
/// so 240 mm crown to chin) keeps [`DEFAULT_DISTANCE_MM`].
pub const HEAD_FILL: f32 = 0.585;
pub const DEFAULT_YAW_RAD: f32 = 0.35;
pub const DEFAULT_PITCH_RAD: f32 = 0.08;
pub const FOV_Y_RAD: f32 = 0.611; // 35 degrees
pub const NEAR_MM: f32 = 10.0;
pub const FAR_MM: f32 = 10000.0;
/// Pan is limited so the target cannot wander off and be lost.
pub const MAX_PAN_MM: f32 = 400.0;

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OrbitCamera {
    pub target: Vec3,
    pub yaw: f32,
    pub pitch: f32,
    pub distance: f32,
}

impl Default for OrbitCamera {
    fn default() -> Self {
        OrbitCamera {
            target: Vec3::ZERO,
            yaw: DEFAULT_YAW_RAD,
            pitch: DEFAULT_PITCH_RAD,
            distance: DEFAULT_DISTANCE_MM,
        }
    }
}

impl OrbitCamera {
    /// The default view of a head `crown_to_chin_mm` tall whose middle is at
    /// the origin: the default angles, at the distance where the head fills
    /// [`HEAD_FILL`] of the view's height (clamped to the orbit's range).
    pub fn framing(crown_to_chin_mm: f32) -> OrbitCamera {
        let distance = crown_to_chin_mm / (2.0 * HEAD_FILL * (FOV_Y_RAD * 0.5).tan());
        let mut c = OrbitCamera::default();
        if distance.is_finite() && distance > 0.0 {
            c.distance = distance.clamp(MIN_DISTANCE_MM, MAX_DISTANCE_MM);
        }
        c
    }

    /// Turns by the given angles, clamping the pitch. Non-finite input is
    /// ignored: one bad event must not leave the camera at NaN for good.
    pub fn orbit(&mut self, d_yaw: f32, d_pitch: f32) {
        if d_yaw.is_finite() && d_pitch.is_finite() {
            self.yaw = (self.yaw + d_yaw).rem_euclid(std::f32::consts::TAU);
            self.pitch = (self.pitch + d_pitch).clamp(-PITCH_LIMIT_RAD, PITCH_LIMIT_RAD);
        }
    }

    /// Zooms by a factor (< 1 moves closer), clamped.
    pub fn zoom(&mut self, factor: f32) {
        if factor.is_finite() && factor > 0.0 {
            self.distance = (self.distance * factor).clamp(MIN_DISTANCE_MM, MAX_DISTANCE_MM);
        }
    }

    /// Moves the target in the view plane by (right, up) in millimetres.
    pub fn pan(&mut self, right: f32, up: f32) {
        if right.is_finite() && up.is_finite() {
            let (r, u) = self.right_up();
            let t = self.target + r * right + u * up;
            self.target = t.clamp_length_max(MAX_PAN_MM);
        }
    }

    /// Millimetres one screen pixel spans at the target, for pans that stick
    /// to the cursor.
    pub fn mm_per_pixel(&self, viewport_height_px: f32) -> f32 {
        2.0 * self.distance * (FOV_Y_RAD * 0.5).tan() / viewport_height_px.max(1.0)
    }

    pub fn eye(&self) -> Vec3 {
        let (sy, cy) = self.yaw.sin_cos();
        let (sp, cp) = self.pitch.sin_cos();
        self.target + self.distance * Vec3::new(sy * cp, sp, cy * cp)
    }

    fn right_up(&self) -> (Vec3, Vec3) {
        let forward = (self.target - self.eye()).normalize();
        let right = forward.cross(Vec3::Y).normalize();
        (right, right.cross(forward))
    }

    pub fn view(&self) -> Mat4 {
        look_at_mat4(self.eye(), self.target, Vec3::Y)
    }

    /// The projection for a viewport; a zero-sized (minimised) window gets
    /// aspect 1 rather than a division by zero.
    pub fn projection(&self, width: f32, height: f32) -> Mat4 {
        let aspect = if width > 0.0 && height > 0.0 {
            width / height
        } else {
            1.0
        };
        perspective(FOV_Y_RAD, aspect, NEAR_MM, FAR_MM)
    }

    pub fn view_proj(&self, width: f32, height: f32) -> Mat4 {
        self.projection(width, height) * self.view()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_eye_looks_at_the_face() {
        let c = OrbitCamera::default();
        // The face looks toward +Z: the default eye is in front of it.
        assert!(c.eye().z > 0.0);
        assert!((c.eye().distance(c.target) - DEFAULT_DISTANCE_MM).abs() < 1e-3);
    }

    #[test]
    fn framing_fills_the_share_of_the_view() {
        let c = OrbitCamera::framing(225.0);
        // Half the head's height over the distance is tan of the half angle
        // it spans: HEAD_FILL of the view's half angle's tangent.
        let spans = 112.5 / c.distance;
        assert!((spans / (FOV_Y_RAD * 0.5).tan() - HEAD_FILL).abs() < 1e-4);
        assert_eq!(OrbitCamera::framing(f32::NAN), OrbitCamera::default());
        assert_eq!(OrbitCamera::framing(1e9).distance, MAX_DISTANCE_MM);
    }

    #[test]
    fn pitch_and_distance_are_clamped() {
        let mut c = OrbitCamera::default();
        c.orbit(0.0, 100.0);
        assert_eq!(c.pitch, PITCH_LIMIT_RAD);
        c.orbit(0.0, -100.0);
        assert_eq!(c.pitch, -PITCH_LIMIT_RAD);
        c.zoom(1e-9);
        assert_eq!(c.distance, MIN_DISTANCE_MM);
        c.zoom(1e9);
        assert_eq!(c.distance, MAX_DISTANCE_MM);
    }

    #[test]
    fn bad_input_leaves_the_camera_finite() {
        let mut c = OrbitCamera::default();
        c.orbit(f32::NAN, 1.0);
        c.zoom(f32::INFINITY);
        c.zoom(0.0);
        c.pan(f32::NAN, 0.0);
        c.pan(1e30, 1e30);
        assert!(c.eye().is_finite());
        assert!(c.target.length() <= MAX_PAN_MM + 1e-3);
        assert!(c.view_proj(0.0, 0.0).is_finite());
    }

    #[test]
    fn projection_maps_the_target_to_the_centre() {
        let c = OrbitCamera::default();
        let p = c.view_proj(1280.0, 720.0).project_point3(c.target);
        assert!(p.x.abs() < 1e-5 && p.y.abs() < 1e-5);
    }
}
