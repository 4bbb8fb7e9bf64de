//! The head and neck as a signed distance field (millimetres, +Y up, the face
//! looks toward +Z), and the ray cast that turns it into a surface.
//!
//! The shape is a smooth union of ellipsoids and capsules in the manner of
//! Quilez, "Smooth minimum" and "Distance functions"
//! (iquilezles.org/articles/smin, iquilezles.org/articles/distfunctions).
//! Ellipsoid distances are Quilez's bound `k0 * (k0 - 1) / k1`, which is not
//! exact away from the surface: [`first_exit`] steps conservatively for that.
//!
//! Proportions follow adult anthropometry (Farkas, "Anthropometry of the Head
//! and Face", 1994): about 230 mm chin to crown, 150 mm wide, 190 mm deep,
//! eyes half way between chin and crown, the face in thirds.

use glam::Vec3;

/// The point every surface ray starts from: inside the cranium, above the
/// nose and the mouth so that rays reach the undersides of the nose, lips and
/// jaw from above-inside and the surface is star-shaped around it.
pub const STAR_CENTRE_MM: Vec3 = Vec3::new(0.0, 0.0, 0.0);

/// Where the neck is cut off: the bottom of the bust.
pub const NECK_BOTTOM_Y_MM: f32 = -195.0;

/// Polynomial smooth minimum (Quilez): blends over a band `k` mm wide.
fn smin(a: f32, b: f32, k: f32) -> f32 {
    let h = (k - (a - b).abs()).max(0.0) / k;
    a.min(b) - h * h * k * 0.25
}

/// Smooth subtraction of `b` from `a` over a band `k` mm wide.
fn ssub(a: f32, b: f32, k: f32) -> f32 {
    -smin(-a, b, k)
}

/// Quilez's ellipsoid bound: exact on the surface, approximate elsewhere.
fn ellipsoid(p: Vec3, centre: Vec3, radii: Vec3) -> f32 {
    let q = p - centre;
    let k0 = (q / radii).length();
    let k1 = (q / (radii * radii)).length();
    if k1 < 1e-6 {
        return -radii.min_element();
    }
    k0 * (k0 - 1.0) / k1
}

/// A capsule whose radius goes linearly from `ra` at `a` to `rb` at `b`
/// (not exact for unequal radii, close enough for a nose bridge).
fn cone_capsule(p: Vec3, a: Vec3, b: Vec3, ra: f32, rb: f32) -> f32 {
    let pa = p - a;
    let ba = b - a;
    let h = (pa.dot(ba) / ba.length_squared()).clamp(0.0, 1.0);
    (pa - ba * h).length() - (ra + (rb - ra) * h)
}

/// Mirror to the +X side: the head is symmetric.
fn sym(p: Vec3) -> Vec3 {
    Vec3::new(p.x.abs(), p.y, p.z)
}

/// Signed distance to the head and neck in mm, negative inside.
pub fn head_sdf(p: Vec3) -> f32 {
    let s = sym(p);

    // Cranium: the braincase, widest at the parietals above the ears.
    let mut d = ellipsoid(p, Vec3::new(0.0, 34.0, -8.0), Vec3::new(76.0, 88.0, 94.0));
    // Forehead: a flatter, more upright front than the ellipsoid gives.
    d = smin(
        d,
        ellipsoid(p, Vec3::new(0.0, 40.0, 30.0), Vec3::new(60.0, 55.0, 58.0)),
        20.0,
    );
    // Brow ridge (supraorbital torus) over both eyes.
    d = smin(
        d,
        ellipsoid(s, Vec3::new(22.0, 21.0, 78.0), Vec3::new(30.0, 10.0, 13.0)),
        10.0,
    );
    // Mid-face (maxilla) under the eyes, carrying nose and upper lip.
    d = smin(
        d,
        ellipsoid(p, Vec3::new(0.0, -28.0, 40.0), Vec3::new(52.0, 42.0, 50.0)),
        22.0,
    );
    // Cheekbones (zygomatic arches).
    d = smin(
        d,
        ellipsoid(s, Vec3::new(46.0, -4.0, 52.0), Vec3::new(20.0, 13.0, 22.0)),
        14.0,
    );
    // The outer rims of the eye sockets and the temples behind them.
    d = smin(
        d,
        ellipsoid(s, Vec3::new(45.0, 8.0, 56.0), Vec3::new(12.0, 18.0, 17.0)),
        14.0,
    );
    // Zygomatic arches from the cheekbones back toward the ears, blended
    // wide so the temple above stays only slightly hollow, and the jaw's
    // ramus under them with the chewing muscle (masseter) over it.
    d = smin(
        d,
        cone_capsule(
            s,
            Vec3::new(48.0, -8.0, 44.0),
            Vec3::new(60.0, -8.0, 8.0),
            7.0,
            5.0,
        ),
        24.0,
    );
    d = smin(
        d,
        ellipsoid(s, Vec3::new(46.0, -48.0, 12.0), Vec3::new(12.0, 34.0, 28.0)),
        20.0,
    );
    // Jaw (mandible): a rounded fill, and the jawline along its lower
    // border from the chin back to the jaw angles (gonion) below the ears.
    d = smin(
        d,
        ellipsoid(p, Vec3::new(0.0, -62.0, 24.0), Vec3::new(50.0, 38.0, 58.0)),
        18.0,
    );
    d = smin(
        d,
        cone_capsule(
            s,
            Vec3::new(12.0, -103.0, 64.0),
            Vec3::new(45.0, -84.0, -4.0),
            12.0,
            11.0,
        ),
        18.0,
    );
    // Chin (mental protuberance).
    d = smin(
        d,
        ellipsoid(p, Vec3::new(0.0, -100.0, 68.0), Vec3::new(18.0, 12.0, 11.0)),
        14.0,
    );

    // Eye sockets, then the closed lids over the eyeballs inside them.
    d = ssub(
        d,
        ellipsoid(s, Vec3::new(31.0, 6.0, 92.0), Vec3::new(15.0, 11.0, 14.0)),
        10.0,
    );
    let lids = ellipsoid(s, Vec3::new(31.0, 5.0, 74.0), Vec3::new(14.5, 10.5, 13.0));
    d = smin(d, lids, 4.0);
    // The lid line where the upper lid meets the lower one.
    d = ssub(
        d,
        ellipsoid(s, Vec3::new(31.0, 3.5, 88.0), Vec3::new(12.5, 0.9, 4.0)),
        1.2,
    );

    // Nose: bridge from between the eyes to the tip, the tip, the wings
    // (alae), blended wide so the sides run smoothly into the cheeks.
    d = smin(
        d,
        cone_capsule(
            p,
            Vec3::new(0.0, 14.0, 84.0),
            Vec3::new(0.0, -20.0, 104.0),
            5.0,
            8.0,
        ),
        12.0,
    );
    d = smin(
        d,
        ellipsoid(p, Vec3::new(0.0, -23.0, 104.0), Vec3::new(9.5, 8.5, 9.0)),
        8.0,
    );
    d = smin(
        d,
        ellipsoid(s, Vec3::new(11.5, -29.0, 94.0), Vec3::new(7.0, 6.5, 8.0)),
        8.0,
    );
    // Nostrils: pits in the underside of the nose.
    d = ssub(
        d,
        ellipsoid(s, Vec3::new(6.5, -33.5, 98.0), Vec3::new(3.2, 2.6, 5.0)),
        1.5,
    );

    // Lips: the upper lip over the lower one, a groove between them.
    d = smin(
        d,
        ellipsoid(p, Vec3::new(0.0, -50.0, 85.0), Vec3::new(22.0, 7.0, 9.0)),
        10.0,
    );
    d = smin(
        d,
        ellipsoid(p, Vec3::new(0.0, -62.0, 82.0), Vec3::new(19.0, 7.0, 9.0)),
        10.0,
    );
    d = ssub(
        d,
        ellipsoid(p, Vec3::new(0.0, -56.0, 93.0), Vec3::new(21.0, 1.4, 6.0)),
        2.5,
    );

    // Neck: an elliptic column leaning forward as it goes down, rounded off
    // at the cut so the bottom edge shades smoothly.
    let neck_z = -22.0 + (-60.0 - p.y) * 0.12;
    let q = Vec3::new(p.x / 56.0, 0.0, (p.z - neck_z) / 52.0);
    let side = (q.length() - 1.0) * 52.0;
    let bottom = NECK_BOTTOM_Y_MM - p.y;
    let top = p.y - 10.0; // the column ends inside the skull
    let neck = -smin(smin(-side, -bottom, 12.0), -top, 12.0);
    d = smin(d, neck, 24.0);
    // The muscles from behind the ears to the collarbones
    // (sternocleidomastoids) that give the neck its shape.
    d = smin(
        d,
        cone_capsule(
            s,
            Vec3::new(44.0, -62.0, -18.0),
            Vec3::new(14.0, -190.0, 34.0),
            12.0,
            9.0,
        ),
        16.0,
    );
    // Larynx (Adam's apple).
    d = smin(
        d,
        ellipsoid(p, Vec3::new(0.0, -135.0, 32.0), Vec3::new(9.0, 11.0, 8.0)),
        10.0,
    );
    d
}

/// How far from the star centre a ray in `dir` (unit) leaves the head: the
/// first crossing from inside to outside, found by conservative stepping and
/// then bisection.
pub fn first_exit(origin: Vec3, dir: Vec3) -> f32 {
    // The ellipsoid bound can overestimate distance by this factor or so.
    const STEP_SAFETY: f32 = 0.6;
    const MIN_STEP_MM: f32 = 0.25;
    const MAX_RAY_MM: f32 = 400.0;
    const BISECTION_STEPS: usize = 22;

    let mut t = 0.0;
    let mut inside_t = 0.0;
    loop {
        let d = head_sdf(origin + dir * t);
        if d > 0.0 {
            break;
        }
        inside_t = t;
        t += (-d * STEP_SAFETY).max(MIN_STEP_MM);
        if t > MAX_RAY_MM {
            return MAX_RAY_MM;
        }
    }
    let (mut lo, mut hi) = (inside_t, t);
    for _ in 0..BISECTION_STEPS {
        let mid = 0.5 * (lo + hi);
        if head_sdf(origin + dir * mid) > 0.0 {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    0.5 * (lo + hi)
}

/// Gradient of [`head_sdf`] by central differences.
fn gradient(p: Vec3) -> Vec3 {
    const H_MM: f32 = 0.05;
    let d = |o: Vec3| head_sdf(p + o) - head_sdf(p - o);
    Vec3::new(d(Vec3::X * H_MM), d(Vec3::Y * H_MM), d(Vec3::Z * H_MM)) / (2.0 * H_MM)
}

/// The nearest point of the surface to `p`, by Newton steps along the
/// gradient (enough for points within a few mm of it).
/// The gradient is taken once: it barely turns over the few mm moved.
pub fn project(mut p: Vec3) -> Vec3 {
    const STEPS: usize = 3;
    let g = gradient(p);
    let inv = 1.0 / g.length_squared().max(1e-6);
    for _ in 0..STEPS {
        p -= g * (head_sdf(p) * inv);
    }
    p
}
