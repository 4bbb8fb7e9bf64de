//! The head's triangle mesh and its UV layout.
//!
//! The head and neck are one star-shaped surface around
//! [`shape::STAR_CENTRE_MM`], sampled by rays at (azimuth, elevation):
//! - a band from the bottom of the neck to high on the forehead, one row per
//!   elevation and one column per azimuth, unwrapped like a cylinder with the
//!   seam at the back of the head; where the mouth line and the lid lines,
//!   grooves narrower than two rows, cross a column, a row is moved onto
//!   each of them so that they run along rows;
//! - a cap on the crown and one under the neck, each a square grid bent
//!   onto a disc by Shirley and Chiu's concentric map ("A Low Distortion Map
//!   Between Disk and Square", 1997), whose boundary points fall at equal
//!   angles so that they meet the band's columns one to one.
//!
//! The ears are separate closed shells (a thin cartilage plate with a rolled
//! rim and the auricle's landmarks as relief on its front), each side its
//! own disc island, pushed into the side of the head.
//! Every island is laid out at one common scale (texels per mm) so texture
//! detail is the same size everywhere.

use super::shape::{
    first_exit, head_sdf, lid_line_y, mouth_line_y, project, FISSURE_HALF_LENGTH_MM, SHAPE,
    STAR_CENTRE_MM,
};
use super::HeadMesh;
use glam::{Vec2, Vec3};
use std::f64::consts::{FRAC_PI_2, PI, TAU};

/// Grid cells per side of a cap; the band has four times as many columns.
/// Must be even so the cap boundary falls on the band's columns.
const CAP_CELLS: usize = 44;
const BAND_COLUMNS: usize = 4 * CAP_CELLS;
/// Rows of the band: what the tests' budget of 60 000 triangles leaves after
/// the caps and the ears, less a margin. With the columns crowded onto the
/// face as the rows are (see [`detail`]), the face's cells are near square.
const BAND_ROWS: usize = 120;
/// Elevation where the band meets the crown cap, degrees.
const BAND_TOP_DEG: f64 = 52.0;
/// Elevation where the band meets the cap under the neck, degrees (below the
/// neck's rounded bottom edge, so the cap is flat).
const BAND_BOTTOM_DEG: f64 = -83.0;
/// Elevations sampled to place the rows at equal mean arc length.
const PILOT_ROWS: usize = 240;
const PILOT_COLUMNS: usize = 32;

/// Ear shell grid cells per side of each of its two disc islands.
const EAR_CELLS: usize = 30;
/// Rows crowd toward the ear's rim, where the rolled edge turns fast:
/// rho = 1 - (1 - r)^EAR_RIM_CROWDING.
const EAR_RIM_CROWDING: f32 = 1.15;
/// Half the ear's width and height, mm (an adult ear is about 60 x 32 mm).
const EAR_HALF_WIDTH_MM: f32 = 17.5;
const EAR_HALF_HEIGHT_MM: f32 = 31.0;
/// Radius of the rolled rim (helix), mm: the rim is twice this thick.
const EAR_RIM_RADIUS_MM: f32 = 2.6;
/// Half-thickness of the cartilage plate and of the fleshy lobe, mm.
const EAR_PLATE_HALF_MM: f32 = 1.0;
const EAR_LOBE_HALF_MM: f32 = 2.6;
/// How far the rim stands out from the bowl of the ear, mm.
const EAR_CUP_MM: f32 = 7.5;
/// The ear's attachment: the direction from the star centre to where its
/// front edge meets the head (so that the ear's top is level with the
/// brows and its lobe with the base of the nose), how deep the edge sinks
/// into the head, and its angles: swung out from the head (yaw; the
/// auricle stands 20 to 30 degrees off the skull) and leaning back (tilt).
const EAR_FRONT_EDGE_DIR: Vec3 = Vec3::new(1.0, -0.13, -0.05);
const EAR_EMBED_MM: f32 = 3.0;
const EAR_YAW_DEG: f32 = 25.0;
const EAR_TILT_DEG: f32 = 14.0;

/// Empty texels around each island, so mipmaps down to 1/8 size do not mix
/// islands.
const ISLAND_GAP_TEXELS: f32 = 8.0;

/// Which island a triangle belongs to (index into [`Built::islands`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Part {
    Band,
    Crown,
    NeckBottom,
    EarFront,
    EarBack,
}

/// One UV island: a contiguous range of triangles.
#[derive(Clone, Debug)]
pub struct Island {
    pub part: Part,
    pub triangles: std::ops::Range<usize>,
}

/// The mesh plus what the texture stages need to know about it.
pub struct Built {
    pub mesh: HeadMesh,
    pub islands: Vec<Island>,
    /// UV units per mm, the same on every island.
    pub uv_per_mm: f32,
}

/// Unit ray direction at azimuth `theta` (0 = toward the back, pi = toward
/// the face) and elevation `elev` (radians, +pi/2 straight up).
fn ray_dir(theta: f64, elev: f64) -> Vec3 {
    let (st, ct) = theta.sin_cos();
    let (se, ce) = elev.sin_cos();
    Vec3::new((-st * ce) as f32, se as f32, (-ct * ce) as f32)
}

fn surface_point(theta: f64, elev: f64) -> Vec3 {
    let dir = ray_dir(theta, elev);
    STAR_CENTRE_MM + dir * first_exit(STAR_CENTRE_MM, dir)
}

/// How many times more columns per degree of azimuth the band has across
/// the face than at the back of the head, and the azimuths from the face's
/// midline (degrees) where that starts to fall off and where it reaches 1.
/// The same in every row, so the columns run straight from the neck to the
/// crown and the unwrap is not sheared.
const COLUMN_DETAIL: f64 = 2.4;
const COLUMN_DETAIL_FULL_DEG: f64 = 40.0;
const COLUMN_DETAIL_END_DEG: f64 = 95.0;
/// Steps of the table that inverts the columns' cumulative density.
const AZIMUTH_TABLE_STEPS: usize = 4096;

/// The azimuth of `p` about the star centre, as [`ray_dir`] counts it.
fn azimuth(p: Vec3) -> f64 {
    let d = p - STAR_CENTRE_MM;
    (-d.x as f64).atan2(-d.z as f64).rem_euclid(TAU)
}

/// Relative column density at azimuth `theta` (0 = the back, pi = the face).
fn column_density(theta: f64) -> f64 {
    let from_face = (theta - PI).abs().to_degrees();
    let t = ((COLUMN_DETAIL_END_DEG - from_face)
        / (COLUMN_DETAIL_END_DEG - COLUMN_DETAIL_FULL_DEG))
        .clamp(0.0, 1.0);
    1.0 + (COLUMN_DETAIL - 1.0) * t * t * (3.0 - 2.0 * t)
}

/// The azimuth at `t` of the way round (0..1) by column density: columns at
/// equal steps of `t` crowd toward the face. Inverts the cumulative density
/// by a table, so caps and band agree on every column.
struct Azimuths {
    cumulative: Vec<f64>,
}

impl Azimuths {
    fn new() -> Azimuths {
        let step = TAU / AZIMUTH_TABLE_STEPS as f64;
        let mut cumulative = vec![0.0];
        for k in 0..AZIMUTH_TABLE_STEPS {
            let mid = (k as f64 + 0.5) * step;
            cumulative.push(cumulative[k] + column_density(mid) * step);
        }
        let total = cumulative[AZIMUTH_TABLE_STEPS];
        cumulative.iter_mut().for_each(|c| *c /= total);
        Azimuths { cumulative }
    }

    fn theta(&self, t: f64) -> f64 {
        let t = t.rem_euclid(1.0);
        let k = self
            .cumulative
            .partition_point(|&c| c <= t)
            .clamp(1, AZIMUTH_TABLE_STEPS)
            - 1;
        let (a, b) = (self.cumulative[k], self.cumulative[k + 1]);
        let f = ((t - a) / (b - a).max(1e-12)).clamp(0.0, 1.0);
        TAU * (k as f64 + f) / AZIMUTH_TABLE_STEPS as f64
    }

    fn column(&self, j: usize) -> f64 {
        self.theta(j as f64 / BAND_COLUMNS as f64)
    }
}

/// Elevations of the band rows, bottom to top, at equal arc length averaged
/// over azimuth and weighted by [`detail`].
fn band_rows() -> Vec<f64> {
    let lo = BAND_BOTTOM_DEG.to_radians();
    let hi = BAND_TOP_DEG.to_radians();
    let elev = |k: usize| lo + (hi - lo) * k as f64 / PILOT_ROWS as f64;
    let mut prev: Vec<Vec3> = (0..PILOT_COLUMNS)
        .map(|c| surface_point(TAU * c as f64 / PILOT_COLUMNS as f64, lo))
        .collect();
    let mut arc = vec![0.0f64];
    for k in 1..=PILOT_ROWS {
        let row: Vec<Vec3> = (0..PILOT_COLUMNS)
            .map(|c| surface_point(TAU * c as f64 / PILOT_COLUMNS as f64, elev(k)))
            .collect();
        let step: f64 = row
            .iter()
            .zip(&prev)
            .map(|(a, b)| (a.distance(*b) * detail(a.lerp(*b, 0.5))) as f64)
            .sum::<f64>()
            / PILOT_COLUMNS as f64;
        arc.push(arc[k - 1] + step);
        prev = row;
    }
    let total = arc[PILOT_ROWS];
    let rows = BAND_ROWS;
    let mut elevs = Vec::with_capacity(rows + 1);
    let mut k = 0;
    for i in 0..=rows {
        let target = total * i as f64 / rows as f64;
        while k + 1 < PILOT_ROWS && arc[k + 1] < target {
            k += 1;
        }
        let f = ((target - arc[k]) / (arc[k + 1] - arc[k])).clamp(0.0, 1.0);
        elevs.push(elev(k) + (elev(k + 1) - elev(k)) * f);
    }
    // End rows exactly on the cap boundaries.
    elevs[0] = lo;
    elevs[rows] = hi;
    elevs
}

/// Shirley-Chiu concentric map of (a, b) in [-1, 1]^2 to polar (r, phi).
fn concentric(a: f64, b: f64) -> (f64, f64) {
    if a == 0.0 && b == 0.0 {
        return (0.0, 0.0);
    }
    let (r, phi) = if a.abs() > b.abs() {
        (a, PI / 4.0 * (b / a))
    } else {
        (b, FRAC_PI_2 - PI / 4.0 * (a / b))
    };
    if r < 0.0 {
        (-r, (phi + PI).rem_euclid(TAU))
    } else {
        (r, phi.rem_euclid(TAU))
    }
}

/// Triangles of an (n+1)^2 concentric disc grid whose vertex (i, j) is
/// `first + i * (n + 1) + j`. Each cell is split along the diagonal through
/// the square's corner in its quadrant, so the corner cells, whose outer
/// vertices all land on the circle, do not flatten into slivers.
fn disc_triangles(n: usize, first: u32, out: &mut Vec<u32>) {
    let id = |i: usize, j: usize| first + (i * (n + 1) + j) as u32;
    for i in 0..n {
        for j in 0..n {
            let a = 2.0 * i as f64 + 1.0 - n as f64;
            let b = 2.0 * j as f64 + 1.0 - n as f64;
            let (v00, v10, v01, v11) = (id(i, j), id(i + 1, j), id(i, j + 1), id(i + 1, j + 1));
            if a * b > 0.0 {
                out.extend_from_slice(&[v00, v10, v11, v00, v11, v01]);
            } else {
                out.extend_from_slice(&[v00, v10, v01, v10, v11, v01]);
            }
        }
    }
}

/// Grid coordinate in [-1, 1] of index `i` of `n` cells.
fn grid(i: usize, n: usize) -> f64 {
    -1.0 + 2.0 * i as f64 / n as f64
}

/// A disc cap of the star surface from the pole at elevation `pole` to the
/// band row `ring` at elevation `edge`. Returns positions and UVs in mm.
fn cap(pole: f64, edge: f64, ring: &[Vec3], azimuths: &Azimuths) -> (Vec<Vec3>, Vec<Vec2>) {
    let n = CAP_CELLS;
    let pole_point = surface_point(0.0, pole);
    let mut positions = Vec::with_capacity((n + 1) * (n + 1));
    let mut uvs = Vec::with_capacity((n + 1) * (n + 1));
    for i in 0..=n {
        for j in 0..=n {
            let (r, phi) = concentric(grid(i, n), grid(j, n));
            let theta = azimuths.theta(phi / TAU);
            let p = if i == 0 || j == 0 || i == n || j == n {
                // On the boundary: the band's own vertex, bit for bit.
                let k = (phi / TAU * BAND_COLUMNS as f64).round() as usize % BAND_COLUMNS;
                ring[k]
            } else {
                surface_point(theta, pole + (edge - pole) * r)
            };
            // Distance from the pole stands in for geodesic distance: the
            // caps are nearly spherical (crown) or flat (neck).
            let rho = p.distance(pole_point);
            positions.push(p);
            uvs.push(Vec2::new(
                rho * theta.cos() as f32,
                rho * theta.sin() as f32,
            ));
        }
    }
    (positions, uvs)
}

/// The right ear's local frame: `w` from the front edge backward and out,
/// `up` along its length, `n` out of its front face.
struct EarFrame {
    centre: Vec3,
    w: Vec3,
    up: Vec3,
    n: Vec3,
}

fn ear_frame() -> EarFrame {
    let yaw = EAR_YAW_DEG.to_radians();
    let tilt = EAR_TILT_DEG.to_radians();
    let up = Vec3::new(0.0, tilt.cos(), -tilt.sin());
    let w0 = Vec3::new(yaw.sin(), 0.0, -yaw.cos());
    let w = (w0 - up * w0.dot(up)).normalize();
    let n = w.cross(up);
    let dir = EAR_FRONT_EDGE_DIR.normalize();
    let edge = STAR_CENTRE_MM + dir * (first_exit(STAR_CENTRE_MM, dir) - EAR_EMBED_MM);
    EarFrame {
        centre: edge + w * EAR_HALF_WIDTH_MM,
        w,
        up,
        n,
    }
}

fn smoothstep(e0: f32, e1: f32, x: f32) -> f32 {
    let t = ((x - e0) / (e1 - e0)).clamp(0.0, 1.0);
    t * t * (3.0 - 2.0 * t)
}

/// Outline radius of the ear at angle `phi` (0 = toward the back edge):
/// an ellipse, fuller at the top back (the helix), narrower at the lobe.
fn ear_outline(phi: f32) -> f32 {
    let (s, c) = phi.sin_cos();
    let ellipse = 1.0 / ((c / EAR_HALF_WIDTH_MM).powi(2) + (s / EAR_HALF_HEIGHT_MM).powi(2)).sqrt();
    let helix = 1.0 + 0.12 * (phi - 0.9).cos().max(0.0).powi(2);
    let lobe = 1.0 - 0.18 * (phi + 2.0).cos().max(0.0).powi(3);
    ellipse * helix * lobe
}

/// A point of the ear shell in the right ear's frame: `front` picks the face
/// toward the front-outside or the one toward the head; (rho, phi) is polar
/// on the outline, rho = 1 on the rim, where both faces meet exactly.
fn ear_point(f: &EarFrame, front: bool, rho: f32, phi: f32) -> Vec3 {
    let radius = ear_outline(phi);
    let (s, c) = phi.sin_cos();
    let (x, y) = (rho * radius * c, rho * radius * s);
    let edge = (1.0 - rho) * radius; // mm from the rim
    let lobe = smoothstep(-12.0, -24.0, y);
    let plate = EAR_PLATE_HALF_MM + (EAR_LOBE_HALF_MM - EAR_PLATE_HALF_MM) * lobe;
    // A round rim, blending into the plate with zero slope.
    let r = EAR_RIM_RADIUS_MM;
    let half = if edge < r {
        (r * r - (r - edge) * (r - edge)).max(0.0).sqrt()
    } else {
        plate + (r - plate) * (-((edge - r) / 2.5).powi(2)).exp()
    };
    // The plate cups forward toward the rim, less so at the lobe, and the
    // concha sinks toward the head in front of the antihelix.
    let cup = EAR_CUP_MM * rho * rho * (1.0 - 0.7 * lobe);
    let q = Vec2::new(x / EAR_HALF_WIDTH_MM, y / EAR_HALF_HEIGHT_MM);
    let offset = cup - EAR_CONCHA_DEPTH_MM * concha(q);
    let normal = if front {
        // The cartilage's relief stands out of the front face only.
        offset + half + ear_relief(q) * smoothstep(r, r + 2.0, edge)
    } else {
        offset - half
    };
    f.centre + f.w * x + f.up * y + f.n * normal
}

/// How deep the concha, the bowl in front of the ear canal, sinks toward
/// the head, mm.
const EAR_CONCHA_DEPTH_MM: f32 = 6.0;

/// A soft bump in the ear's unit coordinates (x over the half-width, y over
/// the half-height).
fn ear_bump(q: Vec2, centre: Vec2, radii: Vec2) -> f32 {
    (-((q - centre) / radii).length_squared()).exp()
}

/// A ridge along the segment `a`-`b` in the ear's unit coordinates, of
/// half-width `w` (unit coordinates scaled to mm by the ear's size).
fn ear_ridge(q: Vec2, a: Vec2, b: Vec2, w_mm: f32) -> f32 {
    let scale = Vec2::new(EAR_HALF_WIDTH_MM, EAR_HALF_HEIGHT_MM);
    let (qa, ba) = ((q - a) * scale, (b - a) * scale);
    let h = (qa.dot(ba) / ba.length_squared()).clamp(0.0, 1.0);
    (-((qa - ba * h).length() / w_mm).powi(2)).exp()
}

/// The concha's shape, 1 at its deepest: the cavum below the helix's crus
/// and the smaller cymba above it.
fn concha(q: Vec2) -> f32 {
    let cavum = ear_bump(q, Vec2::new(-0.22, -0.17), Vec2::new(0.4, 0.2));
    let cymba = 0.55 * ear_bump(q, Vec2::new(-0.1, 0.17), Vec2::new(0.38, 0.16));
    cavum.max(cymba)
}

/// Heights of the ear's cartilage landmarks on its front face, mm (Gray's
/// Anatomy, the auricle): the antihelix and its two crura around the
/// fossa triangularis, the helix's crus dividing the concha, the tragus in
/// front of the concha and the antitragus behind the intertragic notch. The
/// lobe below has none.
fn ear_relief(q: Vec2) -> f32 {
    let fork = Vec2::new(0.28, 0.3);
    let antihelix = ear_ridge(q, Vec2::new(0.1, -0.4), Vec2::new(0.42, -0.05), 3.0).max(ear_ridge(
        q,
        Vec2::new(0.42, -0.05),
        fork,
        3.0,
    ));
    let superior_crus = ear_ridge(q, fork, Vec2::new(0.05, 0.66), 2.6);
    let inferior_crus = ear_ridge(q, fork, Vec2::new(-0.4, 0.4), 3.2);
    let crura = superior_crus.max(inferior_crus);
    let helix_crus = ear_ridge(q, Vec2::new(-0.72, 0.08), Vec2::new(-0.25, 0.05), 2.0);
    let tragus = ear_bump(q, Vec2::new(-0.68, -0.2), Vec2::new(0.2, 0.14));
    let antitragus = ear_bump(q, Vec2::new(0.02, -0.43), Vec2::new(0.22, 0.1));
    let fossa = ear_bump(q, Vec2::new(-0.08, 0.47), Vec2::new(0.22, 0.1));
    3.2 * antihelix.max(0.8 * crura) + 1.4 * helix_crus + 4.5 * tragus + 3.0 * antitragus
        - 1.0 * fossa
}

/// One face of the right ear: positions and UVs (mm, arc length from the
/// centre along the face, so the rolled rim is not squeezed).
fn ear_face(f: &EarFrame, front: bool) -> (Vec<Vec3>, Vec<Vec2>) {
    const ARC_STEPS: usize = 24;
    let n = EAR_CELLS;
    let mut positions = Vec::new();
    let mut uvs = Vec::new();
    for i in 0..=n {
        for j in 0..=n {
            let (r, phi) = concentric(grid(i, n), grid(j, n));
            let rho = 1.0 - (1.0 - r as f32).powf(EAR_RIM_CROWDING);
            let phi = phi as f32;
            let mut arc = 0.0;
            let mut prev = ear_point(f, front, 0.0, phi);
            for k in 1..=ARC_STEPS {
                let p = ear_point(f, front, rho * k as f32 / ARC_STEPS as f32, phi);
                arc += p.distance(prev);
                prev = p;
            }
            positions.push(ear_point(f, front, rho, phi));
            uvs.push(Vec2::new(arc * phi.cos(), arc * phi.sin()));
        }
    }
    (positions, uvs)
}

/// Islands in mm before layout.
struct Raw {
    part: Part,
    positions: Vec<Vec3>,
    uvs: Vec<Vec2>,
    indices: Vec<u32>, // local to the island
    /// How far a triangle (centroid, normal) faces outward; its sign votes.
    outward: Box<dyn Fn(Vec3, Vec3) -> f32>,
}

/// Points at equal arc length along a polyline (`closed`: back to the
/// start), the length of each piece weighted by `weight` at its middle so
/// that points crowd where it is high; the first point kept bit for bit.
fn resample(poly: &[Vec3], closed: bool, count: usize, weight: &dyn Fn(Vec3) -> f32) -> Vec<Vec3> {
    let n = poly.len();
    let segments = if closed { n } else { n - 1 };
    let mut arc = vec![0.0f32];
    for k in 0..segments {
        let (a, b) = (poly[k], poly[(k + 1) % n]);
        arc.push(arc[k] + a.distance(b) * weight(a.lerp(b, 0.5)));
    }
    let total = arc[segments];
    let steps = if closed { count } else { count - 1 };
    let mut out = Vec::with_capacity(count);
    let mut k = 0;
    for i in 0..count {
        let target = total * i as f32 / steps as f32;
        while k + 1 < segments && arc[k + 1] < target {
            k += 1;
        }
        let f = ((target - arc[k]) / (arc[k + 1] - arc[k]).max(1e-9)).clamp(0.0, 1.0);
        out.push(poly[k].lerp(poly[(k + 1) % n], f));
    }
    out[0] = poly[0];
    if !closed {
        out[count - 1] = poly[n - 1];
    }
    out
}

/// How many times more rows per mm the band has at the face's heights
/// (chin to brows) than on the scalp and the neck: lids, lip lines and the
/// alar creases are 1 to 3 mm features. A function of height alone, as the
/// columns' density is of azimuth alone, so the rows stay level and the
/// unwrap is not sheared. UVs stay proportional to arc length: texel
/// density does not follow.
const ROW_DETAIL: f32 = 2.0;
/// Heights where the rows are at [`ROW_DETAIL`] (chin to brows) and where
/// they are back to 1 (under the jaw, on the forehead), mm.
const ROW_DETAIL_FULL_Y_MM: (f32, f32) = (-95.0, 25.0);
const ROW_DETAIL_END_Y_MM: (f32, f32) = (-130.0, 60.0);

/// Relative row density at `p`: 1 on the scalp and the neck,
/// [`ROW_DETAIL`] at the face's heights, smooth in between so that the
/// cells grade over several rows.
fn detail(p: Vec3) -> f32 {
    let inside = smoothstep(ROW_DETAIL_END_Y_MM.0, ROW_DETAIL_FULL_Y_MM.0, p.y)
        * smoothstep(ROW_DETAIL_END_Y_MM.1, ROW_DETAIL_FULL_Y_MM.1, p.y);
    1.0 + (ROW_DETAIL - 1.0) * inside
}

/// Rounds of resampling the band's columns at equal arc length (weighted
/// by [`detail`]), each point pulled back onto the surface. Rays from one
/// centre graze the underside of the nose, the lips and the jaw, leaving
/// long thin quads there; this moves rows onto those slopes.
const RESAMPLE_ROUNDS: usize = 2;
/// Rounds of weighted umbrella smoothing after that. Resampling a whole
/// column shifts every row of a column that crosses the nose, so the
/// columns beside it are kinked against it and show as streaks down the
/// lips; smoothing spreads the kink over several columns. Each neighbour
/// pulls in proportion to the sampling density between them ([`detail`]
/// along the columns, [`column_density`] along the rows), so the smoothing
/// keeps the grading toward the face.
const SMOOTH_ROUNDS: usize = 5;
/// How far each smoothing round moves a point toward its neighbours'
/// weighted mean.
const SMOOTH_STEP: f32 = 0.6;
/// Rows on either side over which the band's row lengths are averaged for
/// its outline in UV.
const ROW_LENGTH_SMOOTHING: usize = 12;

/// A groove narrower than two rows, which the mesh puts a row along: its
/// height at a mirrored x, over which mirrored x it runs, and how far above
/// and below it the rows next to it go, mm.
struct Groove {
    y: fn(f32) -> f32,
    x: (f32, f32),
    wall_mm: f32,
}

/// How far past the mouth's corners its groove's row runs, as a share of
/// the mouth's half-width: on past the groove's end, so that the corner is
/// sampled like the rest of the line.
const MOUTH_GROOVE_REACH: f32 = 1.25;
/// How far above and below the mouth line and the lid lines the rows next
/// to them go, mm: on the grooves' walls, where they are steepest.
const MOUTH_GROOVE_WALL_MM: f32 = 1.1;
const LID_GROOVE_WALL_MM: f32 = 0.9;

/// The grooves: the mouth line and the lid lines. Each is about as wide as
/// a row is tall, so it falls between rows and steps from one row to the
/// next along its length, and the steps show as teeth in it.
fn grooves() -> [Groove; 2] {
    [
        Groove {
            y: mouth_line_y,
            x: (0.0, SHAPE.mouth_half_width * MOUTH_GROOVE_REACH),
            wall_mm: MOUTH_GROOVE_WALL_MM,
        },
        Groove {
            y: lid_line_y,
            x: (
                SHAPE.eye_x - FISSURE_HALF_LENGTH_MM,
                SHAPE.eye_x + FISSURE_HALF_LENGTH_MM,
            ),
            wall_mm: LID_GROOVE_WALL_MM,
        },
    ]
}

/// Only points in front of this depth are moved onto a groove, mm: the
/// face, not the back of the head at the same heights.
const GROOVE_MIN_Z_MM: f32 = 60.0;

/// In each column that crosses a groove, moves the point nearest to it onto
/// its bottom, and the points either side to fixed heights on its walls,
/// so that every column samples the groove alike.
fn snap_grooves(rows: &mut [Vec<Vec3>]) {
    for groove in grooves() {
        let crosses =
            |p: Vec3| p.z > GROOVE_MIN_Z_MM && (groove.x.0..groove.x.1).contains(&p.x.abs());
        let gap = |p: Vec3| (p.y - (groove.y)(p.x.abs())).abs();
        for j in 0..rows[0].len() {
            let nearest = (3..rows.len() - 3)
                .filter(|&i| crosses(rows[i][j]))
                .min_by(|&a, &b| gap(rows[a][j]).total_cmp(&gap(rows[b][j])));
            let Some(i) = nearest else { continue };
            let line = (groove.y)(rows[i][j].x.abs());
            // Only where the rows either side are clear of the walls' new
            // heights, so no cell folds.
            let clear = |k: usize| (rows[k][j].y - line).abs() > 1.5 * groove.wall_mm;
            let (below, above) = (rows[i - 1][j].y, rows[i + 1][j].y);
            if line <= below || line >= above || !clear(i - 3) || !clear(i + 3) {
                continue;
            }
            rows[i][j] = front_at(rows[i][j], line);
            for (wall, next, beyond) in [(i - 1, i - 2, i - 3), (i + 1, i + 2, i + 3)] {
                let side = if wall < i { -1.0 } else { 1.0 };
                let wall_y = line + side * groove.wall_mm;
                rows[wall][j] = front_at(rows[wall][j], wall_y);
                let next_y = 0.5 * (wall_y + rows[beyond][j].y);
                rows[next][j] = front_at(rows[next][j], next_y);
            }
        }
    }
}

/// How far in front of and behind a point the face's surface is looked for
/// at a fixed height, mm, and the bisection steps that find it (to well
/// under a micrometre).
const FRONT_SEARCH_MM: f32 = 6.0;
const FRONT_BISECTION_STEPS: usize = 24;

/// The surface point at (`p.x`, `y`) nearest `p` in depth. The face's
/// relief is a height field in z, so the point found is where a groove's
/// wall is at that height; neither the ray from the centre (the lower wall
/// is partly hidden behind the groove's bottom) nor the gradient (it moves
/// the point up or down the wall) keeps the height.
fn front_at(p: Vec3, y: f32) -> Vec3 {
    let at = |z: f32| Vec3::new(p.x, y, z);
    let (mut inside, mut outside) = (p.z - FRONT_SEARCH_MM, p.z + FRONT_SEARCH_MM);
    if head_sdf(at(inside)) > 0.0 || head_sdf(at(outside)) < 0.0 {
        return project(at(p.z));
    }
    for _ in 0..FRONT_BISECTION_STEPS {
        let mid = 0.5 * (inside + outside);
        if head_sdf(at(mid)) < 0.0 {
            inside = mid;
        } else {
            outside = mid;
        }
    }
    at(0.5 * (inside + outside))
}

fn relax(rows: &mut [Vec<Vec3>]) {
    let (m, cols) = (rows.len(), rows[0].len());
    for _ in 0..RESAMPLE_ROUNDS {
        for j in 0..cols {
            let column: Vec<Vec3> = rows.iter().map(|r| r[j]).collect();
            let even = resample(&column, false, m, &detail);
            for i in 1..m - 1 {
                rows[i][j] = project(even[i]);
            }
        }
    }
    let across = |p: Vec3| column_density(azimuth(p)) as f32;
    for _ in 0..SMOOTH_ROUNDS {
        let before = rows.to_vec();
        for i in 1..m - 1 {
            for j in 0..cols {
                let p = before[i][j];
                let mean = |a: Vec3, b: Vec3, weight: &dyn Fn(Vec3) -> f32| {
                    let (wa, wb) = (weight(p.lerp(a, 0.5)), weight(p.lerp(b, 0.5)));
                    (a * wa + b * wb) / (wa + wb)
                };
                let up_down = mean(before[i - 1][j], before[i + 1][j], &detail);
                let sides = mean(
                    before[i][(j + cols - 1) % cols],
                    before[i][(j + 1) % cols],
                    &across,
                );
                rows[i][j] = project(p.lerp(0.5 * (up_down + sides), SMOOTH_STEP));
            }
        }
    }
}

fn raw_band(azimuths: &Azimuths) -> (Raw, Vec<Vec3>, Vec<Vec3>) {
    let elevs = band_rows();
    let cols = BAND_COLUMNS;
    let mut rows: Vec<Vec<Vec3>> = elevs
        .iter()
        .map(|&e| {
            (0..cols)
                .map(|j| surface_point(azimuths.column(j), e))
                .collect()
        })
        .collect();
    relax(&mut rows);
    snap_grooves(&mut rows);
    let m = rows.len();
    // v: arc length up each column, scaled so all columns end at their mean
    // length (the top row is straight in UV).
    let mut climb = vec![vec![0.0f32; cols]; m];
    for i in 1..m {
        for j in 0..cols {
            climb[i][j] = climb[i - 1][j] + rows[i][j].distance(rows[i - 1][j]);
        }
    }
    let mean_climb = climb[m - 1].iter().sum::<f32>() / cols as f32;
    // u: arc length along each row, centred on the face, with the row's
    // length smoothed over neighbouring rows so that the sides of the
    // unwrapped band slant smoothly instead of zig-zagging row by row.
    let lengths: Vec<f32> = rows
        .iter()
        .map(|r| (0..cols).map(|j| r[j].distance(r[(j + 1) % cols])).sum())
        .collect();
    let widths: Vec<f32> = (0..m)
        .map(|i| {
            let (mut sum, mut weight) = (0.0, 0.0);
            let first = i.saturating_sub(ROW_LENGTH_SMOOTHING);
            let last = (i + ROW_LENGTH_SMOOTHING).min(m - 1);
            for (k, length) in lengths.iter().enumerate().take(last + 1).skip(first) {
                let w = 1.0 - (k as f32 - i as f32).abs() / (ROW_LENGTH_SMOOTHING as f32 + 1.0);
                sum += w * length;
                weight += w;
            }
            sum / weight
        })
        .collect();
    let mut positions = Vec::new();
    let mut uvs = Vec::new();
    for (i, row) in rows.iter().enumerate() {
        let mut s = 0.0f32;
        for j in 0..=cols {
            if j > 0 {
                s += row[j - 1].distance(row[j % cols]);
            }
            let v = climb[i][j % cols] * mean_climb / climb[m - 1][j % cols];
            positions.push(row[j % cols]);
            uvs.push(Vec2::new((s / lengths[i] - 0.5) * widths[i], v));
        }
    }
    let width = cols + 1;
    let split = other_diagonals(&positions, &uvs, width, m);
    let mut indices = Vec::new();
    for i in 0..rows.len() - 1 {
        for j in 0..cols {
            indices.extend(
                cell_triangles(i, j, width, &split)
                    .iter()
                    .flatten()
                    .map(|&v| v as u32),
            );
        }
    }
    relax_uvs(&positions, &mut uvs, cols + 1, m, &split);
    let bottom_ring = positions[..cols].to_vec();
    let top_ring = positions[(rows.len() - 1) * width..][..cols].to_vec();
    let raw = Raw {
        part: Part::Band,
        positions,
        uvs,
        indices,
        outward: Box::new(|p, n| n.dot(p - STAR_CENTRE_MM)),
    };
    (raw, bottom_ring, top_ring)
}

/// A cell is split along its other diagonal only where that one's middle is
/// nearer the surface by more than this, mm: on smooth skin both are about
/// as near, and the usual split keeps the UV unwrap's cells alike.
const DIAGONAL_MARGIN_MM: f32 = 0.05;

/// For each cell of a `width` by `height` grid of points, whether it is
/// split along its other diagonal, from (i, j + 1) to (i + 1, j): where
/// that one's middle is nearer the surface, as where the mouth line steps
/// from one row to the next and the usual one bridges the groove (it shows
/// as a spike in the line); and where the cell in the unwrap `uvs` is not
/// convex and only the other split keeps both triangles the right way
/// round.
fn other_diagonals(positions: &[Vec3], uvs: &[Vec2], width: usize, height: usize) -> Vec<bool> {
    let off = |a: usize, b: usize| head_sdf(positions[a].lerp(positions[b], 0.5)).abs();
    let area = |t: [usize; 3]| (uvs[t[1]] - uvs[t[0]]).perp_dot(uvs[t[2]] - uvs[t[0]]);
    (0..height - 1)
        .flat_map(|i| (0..width - 1).map(move |j| (i, j)))
        .map(|(i, j)| {
            let v = i * width + j;
            let (v00, v10, v01, v11) = (v, v + 1, v + width, v + width + 1);
            // The way round the whole cell goes (either, as orient() sets
            // the winding later); a triangle turning the other way is
            // flipped.
            let cell = area([v00, v10, v11]) + area([v00, v11, v01]);
            let turns = |t: [usize; 3]| area(t) * cell > 0.0;
            let usual = turns([v00, v10, v11]) && turns([v00, v11, v01]);
            let other = turns([v00, v10, v01]) && turns([v10, v11, v01]);
            if usual != other {
                return other;
            }
            off(v10, v01) + DIAGONAL_MARGIN_MM < off(v00, v11)
        })
        .collect()
}

/// The two triangles of cell (i, j) of a grid `width` points wide, split
/// as `split` says.
fn cell_triangles(i: usize, j: usize, width: usize, split: &[bool]) -> [[usize; 3]; 2] {
    let v = i * width + j;
    let (v00, v10, v01, v11) = (v, v + 1, v + width, v + width + 1);
    if split[i * (width - 1) + j] {
        [[v00, v10, v01], [v10, v11, v01]]
    } else {
        [[v00, v10, v11], [v00, v11, v01]]
    }
}

/// Jacobi iterations of the band's UV springs; enough to settle the local
/// shear the row and column unwrap leaves around eyes, nose and jaw.
const UV_SPRING_ITERATIONS: usize = 150;
/// Rounds of undoing flipped cells after the springs (each widens the
/// undone patch).
const UV_UNFLIP_ROUNDS: usize = 40;

/// Make the band's UV map closer to an isometry: every grid edge and both
/// diagonals of every cell become springs whose rest length is the 3D
/// length (a mass-spring flattening, as in Maillot, Yahia and Verroust,
/// "Interactive Texture Mapping", 1993). The diagonals resist shear.
fn relax_uvs(positions: &[Vec3], uvs: &mut [Vec2], width: usize, height: usize, split: &[bool]) {
    let mut springs: Vec<(usize, usize, f32)> = Vec::new();
    let mut add = |a: usize, b: usize| springs.push((a, b, positions[a].distance(positions[b])));
    for i in 0..height {
        for j in 0..width {
            let v = i * width + j;
            if j + 1 < width {
                add(v, v + 1);
            }
            if i + 1 < height {
                add(v, v + width);
                if j + 1 < width {
                    add(v, v + width + 1);
                    add(v + 1, v + width);
                }
            }
        }
    }
    let start = uvs.to_vec();
    let mut delta = vec![Vec2::ZERO; uvs.len()];
    let mut count = vec![0.0f32; uvs.len()];
    for _ in 0..UV_SPRING_ITERATIONS {
        delta.iter_mut().for_each(|d| *d = Vec2::ZERO);
        count.iter_mut().for_each(|c| *c = 0.0);
        for &(a, b, rest) in &springs {
            let d = uvs[b] - uvs[a];
            let len = d.length().max(1e-6);
            let fix = d * (0.5 * (len - rest) / len);
            delta[a] += fix;
            delta[b] -= fix;
            count[a] += 1.0;
            count[b] += 1.0;
        }
        for ((uv, d), c) in uvs.iter_mut().zip(&delta).zip(&count) {
            *uv += *d / *c;
        }
    }
    // Where the surface folds tightly (the mouth line, the creases beside
    // the nose) springs can flip a cell over: put the cells there and
    // around them back to the row and column unwrap, which cannot flip.
    let cells = |i: usize, j: usize| cell_triangles(i, j, width, split);
    let flipped = |uvs: &[Vec2], t: [usize; 3]| {
        (uvs[t[1]] - uvs[t[0]]).perp_dot(uvs[t[2]] - uvs[t[0]]) <= 0.0
    };
    for _ in 0..UV_UNFLIP_ROUNDS {
        let mut bad = Vec::new();
        for i in 0..height - 1 {
            for j in 0..width - 1 {
                for t in cells(i, j) {
                    // Either orientation of the initial layout counts as
                    // "not flipped"; orient() decides the winding later.
                    if flipped(uvs, t) != flipped(&start, t) {
                        bad.push((i, j));
                    }
                }
            }
        }
        if bad.is_empty() {
            break;
        }
        for (i, j) in bad {
            for ii in i.saturating_sub(1)..(i + 3).min(height) {
                for jj in j.saturating_sub(1)..(j + 3).min(width) {
                    uvs[ii * width + jj] = start[ii * width + jj];
                }
            }
        }
    }
}

/// Fix winding (counter-clockwise from outside) and UV mirroring of an
/// island by majority vote, so each stage above can ignore orientation.
fn orient(raw: &mut Raw) {
    let tri = |ix: &[u32]| {
        let p = [0, 1, 2].map(|k| raw.positions[ix[k] as usize]);
        let t = [0, 1, 2].map(|k| raw.uvs[ix[k] as usize]);
        let n = (p[1] - p[0]).cross(p[2] - p[0]);
        let uv_area = (t[1] - t[0]).perp_dot(t[2] - t[0]);
        ((raw.outward)((p[0] + p[1] + p[2]) / 3.0, n), uv_area)
    };
    let facing: f32 = raw.indices.chunks(3).map(|ix| tri(ix).0.signum()).sum();
    if facing < 0.0 {
        for ix in raw.indices.chunks_mut(3) {
            ix.swap(1, 2);
        }
    }
    let mirrored: f32 = raw.indices.chunks(3).map(|ix| tri(ix).1.signum()).sum();
    if mirrored < 0.0 {
        for uv in &mut raw.uvs {
            uv.x = -uv.x;
        }
    }
}

/// Build the mesh and lay out its UV islands.
pub fn build() -> Built {
    let azimuths = Azimuths::new();
    let (band, bottom_ring, top_ring) = raw_band(&azimuths);
    let crown = {
        let (positions, uvs) = cap(FRAC_PI_2, BAND_TOP_DEG.to_radians(), &top_ring, &azimuths);
        let mut indices = Vec::new();
        disc_triangles(CAP_CELLS, 0, &mut indices);
        Raw {
            part: Part::Crown,
            positions,
            uvs,
            indices,
            outward: Box::new(|p, n| n.dot(p - STAR_CENTRE_MM)),
        }
    };
    let neck_bottom = {
        let (positions, uvs) = cap(
            -FRAC_PI_2,
            BAND_BOTTOM_DEG.to_radians(),
            &bottom_ring,
            &azimuths,
        );
        let mut indices = Vec::new();
        disc_triangles(CAP_CELLS, 0, &mut indices);
        Raw {
            part: Part::NeckBottom,
            positions,
            uvs,
            indices,
            outward: Box::new(|_, n| -n.y),
        }
    };
    let mut raws = vec![band, crown, neck_bottom];
    let frame = ear_frame();
    for mirror in [false, true] {
        for front in [true, false] {
            let (mut positions, uvs) = ear_face(&frame, front);
            if mirror {
                for p in &mut positions {
                    p.x = -p.x;
                }
            }
            let mut indices = Vec::new();
            disc_triangles(EAR_CELLS, 0, &mut indices);
            let side = if front { 1.0 } else { -1.0 };
            let mirror_x = Vec3::new(if mirror { -1.0 } else { 1.0 }, 1.0, 1.0);
            let facing = frame.n * mirror_x * side;
            let outward = Box::new(move |_: Vec3, n: Vec3| n.dot(facing));
            raws.push(Raw {
                part: if front { Part::EarFront } else { Part::EarBack },
                positions,
                uvs,
                indices,
                outward,
            });
        }
    }
    for raw in &mut raws {
        orient(raw);
    }
    layout(raws)
}

/// Two shelves: the band across the top of the texture, the caps and ears
/// in a row beneath it, all at the largest common scale that fits.
fn layout(raws: Vec<Raw>) -> Built {
    let bounds: Vec<(Vec2, Vec2)> = raws
        .iter()
        .map(|r| {
            let lo = r.uvs.iter().fold(Vec2::splat(f32::MAX), |a, &b| a.min(b));
            let hi = r.uvs.iter().fold(Vec2::splat(f32::MIN), |a, &b| a.max(b));
            (lo, hi)
        })
        .collect();
    let size = |k: usize| bounds[k].1 - bounds[k].0;
    let gap = ISLAND_GAP_TEXELS / super::TEXTURE_SIZE as f32;
    let shelf_width: f32 = (1..raws.len()).map(|k| size(k).x).sum();
    let shelf_height = (1..raws.len()).map(|k| size(k).y).fold(0.0, f32::max);
    let gaps_in_shelf = raws.len() as f32; // n - 1 islands, n gaps
    let uv_per_mm = ((1.0 - 2.0 * gap) / size(0).x)
        .min((1.0 - gaps_in_shelf * gap) / shelf_width)
        .min((1.0 - 3.0 * gap) / (size(0).y + shelf_height));
    // Spread the shelf's spare width evenly between its islands.
    let spare = 1.0 - uv_per_mm * shelf_width;
    let shelf_gap = spare / gaps_in_shelf;

    let mut mesh = HeadMesh {
        positions: Vec::new(),
        uvs: Vec::new(),
        indices: Vec::new(),
    };
    let mut islands = Vec::new();
    let mut shelf_x = shelf_gap;
    let band_top = 1.0 - gap;
    let shelf_top = band_top - uv_per_mm * size(0).y - gap;
    for (k, raw) in raws.into_iter().enumerate() {
        let origin = if k == 0 {
            Vec2::new(
                0.5 - 0.5 * uv_per_mm * size(0).x,
                band_top - uv_per_mm * size(0).y,
            )
        } else {
            let o = Vec2::new(shelf_x, shelf_top - uv_per_mm * size(k).y);
            shelf_x += uv_per_mm * size(k).x + shelf_gap;
            o
        };
        let first = mesh.positions.len();
        let first_tri = mesh.indices.len() / 3;
        for (p, t) in raw.positions.iter().zip(&raw.uvs) {
            let uv = origin + (*t - bounds[k].0) * uv_per_mm;
            mesh.positions.push(p.to_array());
            mesh.uvs.push(uv.to_array());
        }
        mesh.indices
            .extend(raw.indices.iter().map(|&i| i + first as u32));
        islands.push(Island {
            part: raw.part,
            triangles: first_tri..mesh.indices.len() / 3,
        });
    }
    Built {
        mesh,
        islands,
        uv_per_mm,
    }
}
