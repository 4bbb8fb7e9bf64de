//! The light's view of the head, for translucency through a loaded head
//! that has no thickness map (docs/MODEL.md, "Translucency"): a depth pass from the light stores
//! the distance to the first surface it meets; a fragment's thickness is
//! then its own distance to the light less that (Jimenez et al. 2010,
//! "Real-Time Realistic Skin Translucency", section 3). Plain maths, no GL;
//! src/gpu/frame.rs draws the pass.

use glam::camera::rh::{proj::opengl::perspective, view::look_at_mat4};
use glam::{Mat4, Vec3};

use crate::scene::visibility::Sphere;

/// The depth map's edge in texels: 512 spans the built-in 240 mm head at
/// about 0.5 mm a texel, the precision the RGBA16F distances also have at
/// 500 mm.
pub const SHADOW_MAP_SIZE: u32 = 512;
/// A light this close to the head's bounding sphere (as a multiple of its
/// radius) sees it at more than a hemisphere: no depth map then.
pub const MIN_DISTANCE_RADII: f32 = 1.05;

/// The light's view-projection, framing the head's bounding sphere: a
/// square frustum from the light toward the centre, just wide enough for
/// the sphere, near and far planes touching it. None when the light is
/// inside or at the sphere.
pub fn light_view_proj(light: Vec3, head: Sphere) -> Option<Mat4> {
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
    let proj = perspective(fov, 1.0, (d - r).max(1.0), d + r);
    Some(proj * view)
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
            let vp = light_view_proj(light, head()).expect("outside the sphere");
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
        assert!(light_view_proj(Vec3::new(0.0, 10.0, 100.0), head()).is_none());
        assert!(light_view_proj(Vec3::splat(f32::NAN), head()).is_none());
        assert!(light_view_proj(Vec3::new(0.0, 10.0, 0.0), head()).is_none());
    }
}
