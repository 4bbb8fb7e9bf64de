//! The light's view of the head, for its shadows and for translucency
//! through a loaded head that has no thickness map (docs/MODEL.md,
//! "Shadows", "Translucency"): a depth-only pass from the light keeps the
//! depth of the first surface it meets; a fragment is in shadow where that
//! is nearer than itself, and its thickness is its own distance to the
//! light less the first surface's (Jimenez et al. 2010, "Real-Time Realistic
//! Skin Translucency", section 3). Plain maths, no GL; src/gpu/frame.rs
//! draws the pass.

use glam::camera::rh::{proj::opengl::perspective, view::look_at_mat4};
use glam::{Mat4, Vec3};

use crate::scene::visibility::Sphere;

/// The depth map's edge in texels: 512 spans the built-in 240 mm head at
/// about 0.5 mm a texel. Its 16-bit depths step by under 0.01 mm at the
/// far plane (z² (f - n) / (n f 65535), 600 mm with the planes 300 mm apart).
pub const SHADOW_MAP_SIZE: u32 = 512;
/// A light this close to the head's bounding sphere (as a multiple of its
/// radius) sees it at more than a hemisphere: no depth map then.
pub const MIN_DISTANCE_RADII: f32 = 1.05;

/// The light's view of the head: its view-projection and the depth planes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LightView {
    pub view_proj: Mat4,
    pub near_mm: f32,
    pub far_mm: f32,
}

impl LightView {
    /// The depth planes as the shaders read them (skin_physical.glsl
    /// first_surface_mm): near far, far - near, far, 0.
    pub fn depth_range(&self) -> [f32; 4] {
        let (n, f) = (self.near_mm, self.far_mm);
        [n * f, f - n, f, 0.0]
    }

    /// The view depth (mm along the light's axis) of a window depth in
    /// [0, 1]: the inverse of the perspective's z / w.
    pub fn view_depth_mm(&self, window_depth: f32) -> f32 {
        let [nf, span, f, _] = self.depth_range();
        nf / (f - window_depth * span)
    }

    /// The window depth of a view depth: what the depth pass stores.
    pub fn window_depth(&self, view_mm: f32) -> f32 {
        let [nf, span, f, _] = self.depth_range();
        (f - nf / view_mm) / span
    }
}

/// The light's view of `head`: a square frustum from the light toward the
/// centre, just wide enough for the bounding sphere, near and far planes
/// touching it. None when the light is inside or at the sphere.
pub fn light_view(light: Vec3, head: Sphere) -> Option<LightView> {
    let to_head = head.centre - light;
    let d = to_head.length();
    let r = head.radius.max(f32::MIN_POSITIVE);
    if !(d.is_finite() && d > r * MIN_DISTANCE_RADII) {
        return None;
    }
    let fov = 2.0 * (r / d).asin();
    // Any up that is not along the view.
    let dir = to_head / d;
    let up = if dir.y.abs() < 0.99 { Vec3::Y } else { Vec3::Z };
    let view = look_at_mat4(light, head.centre, up);
    let (near_mm, far_mm) = ((d - r).max(1.0), d + r);
    let proj = perspective(fov, 1.0, near_mm, far_mm);
    Some(LightView {
        view_proj: proj * view,
        near_mm,
        far_mm,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn head() -> Sphere {
        Sphere {
            centre: Vec3::new(0.0, 10.0, 0.0),
            radius: 150.0,
        }
    }

    #[test]
    fn the_head_fits_the_light_view() {
        for light in [
            Vec3::new(400.0, 0.0, 0.0),
            Vec3::new(0.0, 500.0, 0.0),
            Vec3::new(-200.0, -300.0, 350.0),
        ] {
            let vp = light_view(light, head())
                .expect("outside the sphere")
                .view_proj;
            let s = head();
            // The sphere's centre and the points of the sphere seen edge-on
            // from the light project inside the clip square.
            let to = (s.centre - light).normalize();
            let side = to.cross(Vec3::Y.lerp(Vec3::Z, 0.5)).normalize();
            for p in [
                s.centre,
                s.centre + side * s.radius * 0.99,
                s.centre - to * s.radius * 0.99,
            ] {
                let c = vp * p.extend(1.0);
                let ndc = c.truncate() / c.w;
                assert!(
                    ndc.abs().max_element() <= 1.0 + 1e-4,
                    "{light}: {p} -> {ndc}"
                );
            }
        }
    }

    #[test]
    fn no_view_from_inside_or_from_nowhere() {
        assert!(light_view(Vec3::new(0.0, 10.0, 100.0), head()).is_none());
        assert!(light_view(Vec3::splat(f32::NAN), head()).is_none());
        assert!(light_view(Vec3::new(0.0, 10.0, 0.0), head()).is_none());
    }

    #[test]
    fn window_depth_and_view_depth_are_inverses_and_match_the_projection() {
        let light = Vec3::new(0.0, 10.0, 450.0);
        let v = light_view(light, head()).unwrap();
        assert_eq!((v.near_mm, v.far_mm), (300.0, 600.0));
        assert_eq!(v.window_depth(v.near_mm), 0.0);
        assert!((v.window_depth(v.far_mm) - 1.0).abs() < 1e-6);
        for z in [300.0f32, 333.0, 450.0, 599.0] {
            let back = v.view_depth_mm(v.window_depth(z));
            assert!((back - z).abs() < 1e-3 * z / 300.0, "{z} -> {back}");
            // A point on the axis at view depth z: GL's window depth is
            // (ndc z + 1) / 2.
            let p = light + (head().centre - light).normalize() * z;
            let c = v.view_proj * p.extend(1.0);
            let window = (c.z / c.w + 1.0) * 0.5;
            assert!((window - v.window_depth(z)).abs() < 1e-5, "{z}: {window}");
        }
    }
}
