//! What the frame can skip (docs/PERFORMANCE.md): the head's draw when its bounding
//! sphere lies outside the view, and full detail when it is small on screen.
//! Plain maths, no GL: src/gpu/stage.rs asks these each frame.

use glam::{Mat4, Vec3, Vec4};

/// Below this on-screen radius, in pixels, the head is drawn with the
/// decimated index buffer (src/shading/bake.rs): a seventh of a 720-pixel-high
/// window, where a cluster cell is about a pixel wide.
pub const LOD_RADIUS_PX: f32 = 50.0;

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sphere {
    pub centre: Vec3,
    pub radius: f32,
}

/// A sphere around every point: the box's centre and the farthest point.
pub fn bounding_sphere(points: &[Vec3]) -> Sphere {
    let (lo, hi) = points.iter().fold(
        (Vec3::splat(f32::MAX), Vec3::splat(f32::MIN)),
        |(lo, hi), p| (lo.min(*p), hi.max(*p)),
    );
    if points.is_empty() {
        return Sphere {
            centre: Vec3::ZERO,
            radius: 0.0,
        };
    }
    let centre = (lo + hi) * 0.5;
    let radius = points
        .iter()
        .map(|p| p.distance(centre))
        .fold(0.0f32, f32::max);
    Sphere { centre, radius }
}

/// Whether the sphere meets the view volume of `view_proj` (OpenGL clip
/// space). The six planes are the rows' sums and differences (Gribb and
/// Hartmann 2001, "Fast extraction of viewing frustum planes from the
/// world-view-projection matrix"); conservative near the frustum's corners.
pub fn sphere_visible(view_proj: &Mat4, s: &Sphere) -> bool {
    let r = |i: usize| view_proj.row(i);
    let planes = [
        r(3) + r(0),
        r(3) - r(0),
        r(3) + r(1),
        r(3) - r(1),
        r(3) + r(2),
        r(3) - r(2),
    ];
    let c = Vec4::new(s.centre.x, s.centre.y, s.centre.z, 1.0);
    planes.iter().all(|p| {
        let len = p.truncate().length();
        len == 0.0 || p.dot(c) / len >= -s.radius
    })
}

/// The sphere's radius on screen in pixels, for a viewport `height_px`
/// high; infinite when the camera is inside it.
pub fn projected_radius_px(view_proj: &Mat4, s: &Sphere, height_px: f32) -> f32 {
    let c = Vec4::new(s.centre.x, s.centre.y, s.centre.z, 1.0);
    let w = view_proj.row(3).dot(c);
    if w <= s.radius {
        return f32::INFINITY;
    }
    // Row 1's xyz has the length of the projection's y scale, 1/tan(fov/2).
    let y_scale = view_proj.row(1).truncate().length();
    s.radius * y_scale / w * height_px * 0.5
}

/// The pixels the sphere can cover in a `width` x `height` target, as a GL
/// scissor rectangle (x, y from the bottom-left, width, height), grown by a
/// pixel for rounding; None where the camera is inside or behind it (then
/// every pixel may be the head's). The full-screen passes shade only there.
pub fn screen_rect(view_proj: &Mat4, s: &Sphere, width: u32, height: u32) -> Option<[i32; 4]> {
    let (w, h) = (width as f32, height as f32);
    let (mut lo, mut hi) = (Vec3::splat(f32::MAX), Vec3::splat(f32::MIN));
    for k in 0..8 {
        let corner = |bit: usize| if k & bit == 0 { -s.radius } else { s.radius };
        let p = s.centre + Vec3::new(corner(1), corner(2), corner(4));
        let c = *view_proj * p.extend(1.0);
        if c.w <= 1e-6 || !c.is_finite() {
            return None;
        }
        let ndc = c.truncate() / c.w;
        lo = lo.min(ndc);
        hi = hi.max(ndc);
    }
    let x0 = (((lo.x * 0.5 + 0.5) * w).floor() as i32 - 1).clamp(0, width as i32);
    let y0 = (((lo.y * 0.5 + 0.5) * h).floor() as i32 - 1).clamp(0, height as i32);
    let x1 = (((hi.x * 0.5 + 0.5) * w).ceil() as i32 + 1).clamp(0, width as i32);
    let y1 = (((hi.y * 0.5 + 0.5) * h).ceil() as i32 + 1).clamp(0, height as i32);
    Some([x0, y0, x1 - x0, y1 - y0])
}

/// Whether to draw the decimated mesh.
pub fn use_lod(view_proj: &Mat4, s: &Sphere, height_px: f32) -> bool {
    projected_radius_px(view_proj, s, height_px) < LOD_RADIUS_PX
}

#[cfg(test)]
mod tests {
    #[test]
    fn the_screen_rect_holds_the_sphere_and_little_else() {
        use crate::scene::camera::OrbitCamera;
        let cam = OrbitCamera::default();
        let vp = cam.view_proj(1280.0, 720.0);
        let s = super::Sphere {
            centre: Vec3::ZERO,
            radius: 120.0,
        };
        let [x, y, w, h] = super::screen_rect(&vp, &s, 1280, 720).unwrap();
        assert!(x > 0 && y > 0 && w > 0 && h > 0 && x + w < 1280 && y + h <= 720);
        // The sphere's centre and rim points land inside.
        for p in [
            Vec3::ZERO,
            Vec3::new(119.0, 0.0, 0.0),
            Vec3::new(0.0, -119.0, 0.0),
        ] {
            let c = vp * p.extend(1.0);
            let px = (c.x / c.w * 0.5 + 0.5) * 1280.0;
            let py = (c.y / c.w * 0.5 + 0.5) * 720.0;
            assert!(
                px >= x as f32 && px <= (x + w) as f32 && py >= y as f32 && py <= (y + h) as f32
            );
        }
        // Well under the whole screen at the default view.
        assert!(((w * h) as f32) < 0.6 * 1280.0 * 720.0, "{w} x {h}");
        let inside = super::Sphere {
            centre: cam.eye(),
            radius: 50.0,
        };
        assert!(super::screen_rect(&vp, &inside, 1280, 720).is_none());
    }

    use super::*;
    use crate::scene::camera::OrbitCamera;

    fn head() -> Sphere {
        Sphere {
            centre: Vec3::ZERO,
            radius: 120.0,
        }
    }

    #[test]
    fn the_default_view_sees_the_head_at_full_detail() {
        let vp = OrbitCamera::default().view_proj(1280.0, 720.0);
        assert!(sphere_visible(&vp, &head()));
        let r = projected_radius_px(&vp, &head(), 720.0);
        assert!(r > LOD_RADIUS_PX && r < 720.0, "{r}");
        assert!(!use_lod(&vp, &head(), 720.0));
    }

    #[test]
    fn a_head_behind_or_beside_the_camera_is_culled() {
        let vp = OrbitCamera::default().view_proj(1280.0, 720.0);
        let eye = OrbitCamera::default().eye();
        let behind = Sphere {
            centre: eye * 2.0,
            radius: 120.0,
        };
        assert!(!sphere_visible(&vp, &behind));
        let beside = Sphere {
            centre: Vec3::new(5000.0, 0.0, 0.0),
            radius: 120.0,
        };
        assert!(!sphere_visible(&vp, &beside));
    }

    #[test]
    fn far_away_the_head_is_small() {
        let c = OrbitCamera {
            distance: 2900.0,
            ..Default::default()
        };
        let vp = c.view_proj(1280.0, 720.0);
        let small = Sphere {
            radius: 100.0,
            ..head()
        };
        assert!(use_lod(&vp, &small, 720.0));
    }

    #[test]
    fn bounding_sphere_holds_every_point() {
        let pts = [Vec3::new(-1.0, 0.0, 0.0), Vec3::new(3.0, 2.0, 1.0), Vec3::Y];
        let s = bounding_sphere(&pts);
        assert!(pts.iter().all(|p| p.distance(s.centre) <= s.radius + 1e-5));
    }
}
