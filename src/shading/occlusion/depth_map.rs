//! The light's depth map and its percentage-closer filter on the CPU: a
//! mirror of what the real-time looks shadow with (src/gpu/frame.rs
//! depth_map_pass, shaders/shadow.frag, shaders/skin_physical.frag
//! light_visibility), for the brute-force reference's second kind of
//! visibility (docs/DIFFUSION.md, "Visibility"). With the same visibility
//! on both sides, what the comparison scores is the diffusion alone; with
//! the ray cast (ray_cast.rs) it scores the depth map's
//! resolution, filter and bias too. No GL.

use glam::{Vec3, Vec4Swizzles};

use crate::assets::mesh::Mesh;
use crate::assets::texels;
use crate::scene::shadow::{light_view, LightView, SHADOW_MAP_SIZE};
use crate::scene::visibility;

/// skin_physical.glsl's shadow bias (shadow_bias_mm): a constant, and a
/// slope term in tan(angle to the light) capped where the light grazes.
/// The shader's values; a unit test reads them back from the GLSL.
pub const SHADOW_BIAS_MM: f32 = 1.0;
pub const SHADOW_SLOPE_MM: f32 = 1.0;
pub const SHADOW_SLOPE_MAX: f32 = 8.0;
/// The smallest N.L the bias's slope takes (its clamp in the shader).
const MIN_COSINE: f32 = 1e-3;

/// The depth target's steps: 16-bit unsigned normalised.
const DEPTH_STEPS: f32 = 65535.0;

/// The light's view of one head from one light position.
pub struct DepthMap {
    view: LightView,
    light: Vec3,
    /// Per texel, row 0 at the bottom (GL's window order), the window depth
    /// of the first surface facing the light, in the target's 16-bit
    /// steps; 1 (the far plane, the clear value) where it meets none.
    depth: Vec<f32>,
}

impl DepthMap {
    /// Rasterises `mesh` from `light` (mesh space, mm) as the GPU pass does:
    /// the light's frustum around the head's bounding sphere, back faces
    /// culled, the nearest surface kept per texel centre. None where the
    /// GPU draws no depth map either (the light inside or at the sphere).
    pub fn new(mesh: &Mesh, light: Vec3) -> Option<DepthMap> {
        let sphere = visibility::bounding_sphere(&mesh.positions);
        let view = light_view(light, sphere)?;
        let view_proj = view.view_proj;
        let size = SHADOW_MAP_SIZE;
        let s = size as f64;
        let mut depth = vec![1.0f32; (size * size) as usize];
        for tri in mesh.indices.chunks_exact(3) {
            let p = [0, 1, 2].map(|c| mesh.positions[tri[c] as usize]);
            // Culled as the GPU culls back faces: in a perspective view a
            // triangle winds clockwise exactly where its face turns from the
            // eye.
            let face = (p[1] - p[0]).cross(p[2] - p[0]);
            if face.dot(light - p[0]) <= 0.0 {
                continue;
            }
            let clip = p.map(|x| view_proj * x.extend(1.0));
            if clip.iter().any(|c| c.w.is_nan() || c.w <= 0.0) {
                continue;
            }
            let q = clip.map(|c| {
                let ndc = c.xy() / c.w;
                [
                    (ndc.x as f64 * 0.5 + 0.5) * s,
                    (ndc.y as f64 * 0.5 + 0.5) * s,
                ]
            });
            let clip_box = Some((size as usize, size as usize));
            texels::for_each_centre(q, 0.0, clip_box, |c| {
                if c.bary.iter().any(|&b| b < 0.0) {
                    return;
                }
                // z / w is linear in window space, as the GPU interpolates
                // depth; then rounded to the target's steps.
                let z = (0..3)
                    .map(|k| c.bary[k] * (clip[k].z / clip[k].w) as f64)
                    .sum::<f64>();
                let d = ((z * 0.5 + 0.5) as f32 * DEPTH_STEPS).round() / DEPTH_STEPS;
                let slot = &mut depth[(c.y as u32 * size + c.x as u32) as usize];
                *slot = slot.min(d);
            });
        }
        Some(DepthMap { view, light, depth })
    }

    /// Per texel (rows bottom first), the window depth of the first
    /// surface; 1 where none.
    pub fn depth(&self) -> &[f32] {
        &self.depth
    }

    /// The light's view it was drawn with.
    pub fn view(&self) -> &LightView {
        &self.view
    }

    /// How much of the light reaches `x` with geometric normal `n_geo`:
    /// skin_physical.frag's light_visibility, the 2 x 2 texels around the
    /// point, each lit where its first surface is not nearer than the point
    /// less the bias (compared as window depths along the point's ray, as
    /// the shader's depth_of does), blended bilinearly; 1 facing away from
    /// the light.
    pub fn visibility(&self, x: Vec3, n_geo: Vec3) -> f32 {
        let to_light = self.light - x;
        let z_mm = to_light.length();
        let n_go_l = n_geo.dot(to_light / z_mm);
        // As the shader: only a normal facing away returns early.
        if n_go_l <= 0.0 {
            return 1.0;
        }
        let clip = self.view.view_proj * x.extend(1.0);
        let uv = clip.xy() / clip.w * 0.5 + 0.5;
        // mm of distance per mm of view depth along the point's ray.
        let mm_per_view = z_mm / clip.w;
        let z = self
            .view
            .window_depth((z_mm - shadow_bias_mm(n_go_l)) / mm_per_view);
        let size = SHADOW_MAP_SIZE as i64;
        let texel = uv * size as f32 - 0.5;
        let base = texel.floor();
        let f = texel - base;
        let last = size - 1;
        let lit = |dx: i64, dy: i64| {
            // Clamp to edge, as the texture's wrap.
            let i = (base.x as i64 + dx).clamp(0, last);
            let j = (base.y as i64 + dy).clamp(0, last);
            let first = self.depth[(j * size + i) as usize];
            if z <= first {
                1.0
            } else {
                0.0
            }
        };
        let lerp = |a: f32, b: f32, t: f32| a + (b - a) * t;
        lerp(
            lerp(lit(0, 0), lit(1, 0), f.x),
            lerp(lit(0, 1), lit(1, 1), f.x),
            f.y,
        )
    }
}

/// skin_physical.glsl shadow_bias_mm.
pub fn shadow_bias_mm(n_go_l: f32) -> f32 {
    let c = n_go_l.clamp(MIN_COSINE, 1.0);
    let tan_angle = (1.0 - c * c).sqrt() / c;
    SHADOW_BIAS_MM + SHADOW_SLOPE_MM * tan_angle.min(SHADOW_SLOPE_MAX)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::assets::mesh::build::build_mesh;
    use glam::Vec2;

    const LIGHT: Vec3 = Vec3::new(0.0, 0.0, 400.0);

    /// Squares facing +Z (toward the light), each (centre, half side).
    fn squares(s: &[(Vec3, f32)]) -> Mesh {
        let (mut p, mut uv, mut idx) = (Vec::new(), Vec::new(), Vec::new());
        for &(c, h) in s {
            let base = p.len() as u32;
            for (x, y) in [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)] {
                p.push(c + Vec3::new(x * h, y * h, 0.0));
                uv.push(Vec2::new(0.5 + 0.5 * x, 0.5 + 0.5 * y));
            }
            // Counter-clockwise seen from +Z.
            idx.extend([0, 1, 2, 0, 2, 3].map(|k| base + k));
        }
        let normals = vec![Vec3::Z; p.len()];
        build_mesh(&p, Some(&uv), Some(&normals), &idx).unwrap().0
    }

    #[test]
    fn an_occluder_shadows_the_floor_behind_it_and_the_edge_is_filtered() {
        // A 20 mm square 50 mm above a 100 mm floor: from 400 mm its shadow
        // spans |x| < 10 * 400 / 350 = 11.43 mm.
        let mesh = squares(&[(Vec3::ZERO, 50.0), (Vec3::new(0.0, 0.0, 50.0), 10.0)]);
        let map = DepthMap::new(&mesh, LIGHT).expect("the light is outside");
        let at = |x: f32| map.visibility(Vec3::new(x, 0.0, 0.0), Vec3::Z);
        assert_eq!(at(0.0), 0.0);
        assert_eq!(at(8.0), 0.0);
        assert_eq!(at(20.0), 1.0);
        assert_eq!(map.visibility(Vec3::new(0.0, 0.0, 50.0), Vec3::Z), 1.0);
        // Across the edge the 2 x 2 filter ramps over about a texel
        // (0.3 mm here), monotonically.
        let ramp: Vec<f32> = (0..40).map(|i| at(11.0 + 0.02 * i as f32)).collect();
        assert!(ramp.windows(2).all(|w| w[1] >= w[0]), "{ramp:?}");
        assert!(ramp.iter().any(|&v| v > 0.05 && v < 0.95), "{ramp:?}");
        // Facing away, the surface shades itself: the filter says lit.
        assert_eq!(map.visibility(Vec3::ZERO, -Vec3::Z), 1.0);
    }

    #[test]
    fn where_the_light_met_no_surface_is_lit_and_back_faces_cast_nothing() {
        let mesh = squares(&[(Vec3::new(0.0, 0.0, 50.0), 10.0)]);
        let map = DepthMap::new(&mesh, LIGHT).unwrap();
        assert!(map.depth().contains(&1.0));
        // The square lies 350 mm down the light's axis: every covered
        // texel holds that view depth, to the 16-bit steps.
        let v = map.view();
        let covered: Vec<f32> = map.depth().iter().copied().filter(|&d| d < 1.0).collect();
        assert!(!covered.is_empty());
        for d in covered {
            let z = v.view_depth_mm(d);
            assert!((z - 350.0).abs() < 0.01, "{z}");
        }
        // A point inside the head's sphere (all a shaded point can be)
        // whose ray meets neither the occluder nor the half floor: lit.
        let half_floor = squares(&[
            (Vec3::new(-30.0, 0.0, 0.0), 20.0),
            (Vec3::new(0.0, 0.0, 50.0), 10.0),
        ]);
        let open = DepthMap::new(&half_floor, LIGHT).unwrap();
        assert_eq!(open.visibility(Vec3::new(20.0, 0.0, 10.0), Vec3::Z), 1.0);
        assert_eq!(open.visibility(Vec3::new(-5.0, 0.0, 0.0), Vec3::Z), 0.0);
        // The same square seen from below faces away: culled, no shadow.
        let below = DepthMap::new(&mesh, -LIGHT).unwrap();
        assert!(below.depth().iter().all(|&d| d == 1.0));
    }

    #[test]
    fn no_map_where_the_gpu_draws_none() {
        let mesh = squares(&[(Vec3::ZERO, 50.0)]);
        assert!(DepthMap::new(&mesh, Vec3::new(0.0, 0.0, 10.0)).is_none());
        assert!(DepthMap::new(&mesh, Vec3::splat(f32::NAN)).is_none());
    }

    #[test]
    fn the_bias_is_the_shaders() {
        let src = crate::shading::glsl::SKIN_PHYSICAL;
        for (name, value) in [
            ("SHADOW_BIAS_MM", SHADOW_BIAS_MM),
            ("SHADOW_SLOPE_MM", SHADOW_SLOPE_MM),
            ("SHADOW_SLOPE_MAX", SHADOW_SLOPE_MAX),
        ] {
            let glsl = crate::shading::glsl::float_constant(src, name);
            assert_eq!(glsl, Some(value as f64), "{name}");
        }
        assert!(src.contains(&format!("clamp(NgoL, {MIN_COSINE:e}, 1.0)")));
        assert_eq!(shadow_bias_mm(1.0), SHADOW_BIAS_MM);
        assert_eq!(
            shadow_bias_mm(0.0),
            SHADOW_BIAS_MM + SHADOW_SLOPE_MM * SHADOW_SLOPE_MAX
        );
    }
}
