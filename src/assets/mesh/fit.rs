//! Heads at their real size. The skin model works in millimetres (the
//! diffusion profile, the light's distance, the thickness map), so a loaded
//! head must come out as large as a real one. A file's units are rarely
//! known, and a scan is often a bust, so the size is taken from the head
//! itself: the skull's breadth, measured in the top part of the mesh (above
//! the ears), is set to an adult's [`HEAD_BREADTH_MM`]. When the user knows
//! the file's units (`--units`, `--scale`), those are used instead.
//!
//! The frame is the sample's: +Y up, the face toward +Z (the shared heads
//! and the built-in one use it), so the breadth is a slice's extent along X.
//! A head facing +X would measure its length instead, about 1.3 times too
//! wide; `--units` is the way out for such a file.

use glam::{DVec3, Vec3};

use crate::assets::mesh::Mesh;

/// An adult's head breadth (the maximum above the ears), in mm: the mean of
/// the median British man's 155 mm and woman's 145 mm (Pheasant and
/// Haslegrave, "Bodyspace", 3rd ed., 2006, British adults aged 19-65,
/// dimension 27 "head breadth"; tabled online at
/// personal.cityu.edu.hk/meachan/Online%20Anthropometry/Chapter2/Ch2-27.htm).
pub const HEAD_BREADTH_MM: f32 = 150.0;

/// Crown (vertex) to chin (menton) per head breadth. Measured on the Lee
/// Perry-Smith scan, whose chin ends 1.46 breadths below the crown, and
/// rounded up so the frame keeps the chin's underside: what the start camera
/// frames, from the crown down.
pub const CROWN_TO_CHIN_PER_BREADTH: f32 = 1.5;

/// How far below the crown the skull's breadth is sought, per breadth. A
/// skull is widest at about half its breadth below the crown; the ears
/// start lower (0.62 breadths on the Lee Perry-Smith scan, the shoulders of
/// a bust far lower), so the search stops before they widen it.
pub const BREADTH_DEPTH_PER_BREADTH: f32 = 0.5;

/// Ears stick out of the skull: the first slice through them is wider than
/// the widest above it by more than this share (11% on the Lee Perry-Smith
/// scan, 45% on Suzanne's ears), while a skull grows by under 3% a slice
/// once [`EAR_MIN_DEPTH_PER_BREADTH`] below the crown. The search stops
/// above such a slice.
pub const EAR_JUMP: f32 = 0.08;

/// Below the crown by this many breadths the skull widens smoothly enough
/// for [`EAR_JUMP`] to tell an ear: nearer the crown a slice may be 12%
/// wider than the one above (the curvature of the top of the head). Ears
/// start lower: 0.62 breadths on the Lee Perry-Smith scan, 0.30 on Suzanne.
pub const EAR_MIN_DEPTH_PER_BREADTH: f32 = 0.25;

/// No vertex ends up farther than this from the head's middle, in mm: 1 km,
/// a hundred times the camera's far plane. A broken file's stray vertex
/// (found by tests/fuzz.rs: one at 1e38 in an otherwise sound scan) would
/// otherwise overflow f32 once scaled; the mesh is scaled down to fit, with
/// a note.
pub const MAX_REACH_MM: f64 = 1e6;

/// Horizontal slices the mesh's height is cut into to measure it: 1/256 of
/// a bust 2.5 head breadths tall is about 1.5 mm.
const SLICES: usize = 256;

/// How the file's units become millimetres.
#[derive(Clone, Debug, Default, PartialEq)]
pub enum Scale {
    /// The skull's breadth becomes [`HEAD_BREADTH_MM`].
    #[default]
    ByHead,
    /// This many millimetres a file unit; `said` is the option that gave it
    /// (`--units cm`, `--scale 2.5`), for the note.
    MmPerUnit { mm: f32, said: String },
}

/// Millimetres per unit of `--units NAME`.
pub const UNITS: [(&str, f32); 4] = [("mm", 1.0), ("cm", 10.0), ("m", 1000.0), ("in", 25.4)];

/// `--scale F` takes F from this range (mm a file unit): a micrometre to a
/// kilometre, so a typo cannot make a head of zero or infinite size.
pub const SCALE_RANGE: (f64, f64) = (1e-3, 1e6);

impl Scale {
    /// `--units NAME`.
    pub fn units(name: &str) -> Option<Scale> {
        UNITS
            .iter()
            .find(|(n, _)| *n == name)
            .map(|&(n, mm)| Scale::MmPerUnit {
                mm,
                said: format!("--units {n}"),
            })
    }
}

/// What the top of a mesh measures, in its own units.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HeadMeasure {
    /// Highest y of any triangle.
    pub crown_y: f32,
    /// Skull breadth: the widest slice down to [`BREADTH_DEPTH_PER_BREADTH`]
    /// breadths below the crown.
    pub breadth: f32,
    /// Depth below the crown where the search stopped.
    pub depth: f32,
    /// Horizontal centre (x, z) of the slices searched.
    pub centre_xz: (f32, f32),
    /// False when the whole height was searched without reaching the stop
    /// (a face mask, a flat or very wide mesh): the breadth is then the
    /// widest slice of all, a guess.
    pub found: bool,
}

impl HeadMeasure {
    /// Crown to chin, in the mesh's units.
    pub fn crown_to_chin(&self) -> f32 {
        self.breadth * CROWN_TO_CHIN_PER_BREADTH
    }

    /// The middle of the head, crown to chin: where the camera looks.
    pub fn centre(&self) -> Vec3 {
        Vec3::new(
            self.centre_xz.0,
            self.crown_y - 0.5 * self.crown_to_chin(),
            self.centre_xz.1,
        )
    }
}

/// Measures the skull's breadth from horizontal slices of the triangles,
/// from the crown down, stopping at the first slice at least
/// [`BREADTH_DEPTH_PER_BREADTH`] times the widest so far below the crown, or
/// above the first that an ear widens ([`EAR_JUMP`]). Slices cut triangles,
/// not vertices, so a coarse mesh measures as a fine one. None for a mesh
/// with no extent.
pub fn measure(positions: &[Vec3], indices: &[u32]) -> Option<HeadMeasure> {
    let corner = |i: u32| positions.get(i as usize).copied().filter(|p| p.is_finite());
    let triangles = || {
        indices
            .chunks_exact(3)
            .filter_map(move |t| Some([corner(t[0])?, corner(t[1])?, corner(t[2])?]))
    };
    let (mut top, mut bottom) = (f32::NEG_INFINITY, f32::INFINITY);
    for t in triangles() {
        for p in t {
            top = top.max(p.y);
            bottom = bottom.min(p.y);
        }
    }
    let height = top - bottom;
    if !(height.is_finite() && height > 0.0) {
        return None;
    }
    let step = height / SLICES as f32;
    // Per slice: min and max of x and z where the plane y = crown - depth
    // cuts the surface.
    let mut lo = vec![[f32::INFINITY; 2]; SLICES];
    let mut hi = vec![[f32::NEG_INFINITY; 2]; SLICES];
    let depth = |i: usize| (i as f32 + 0.5) * step;
    for t in triangles() {
        let y_max = t.iter().map(|p| p.y).fold(f32::NEG_INFINITY, f32::max);
        let y_min = t.iter().map(|p| p.y).fold(f32::INFINITY, f32::min);
        let first = ((top - y_max) / step - 0.5).ceil().max(0.0) as usize;
        let last = (((top - y_min) / step - 0.5).floor() as usize).min(SLICES - 1);
        for i in first..=last {
            let y = top - depth(i);
            for k in 0..3 {
                let (a, b) = (t[k], t[(k + 1) % 3]);
                if (a.y - y) * (b.y - y) > 0.0 || a.y == b.y {
                    continue;
                }
                let s = (y - a.y) / (b.y - a.y);
                let p = a + (b - a) * s;
                lo[i] = [lo[i][0].min(p.x), lo[i][1].min(p.z)];
                hi[i] = [hi[i][0].max(p.x), hi[i][1].max(p.z)];
            }
        }
    }
    let mut widest = 0.0f32;
    let mut box_lo = [f32::INFINITY; 2];
    let mut box_hi = [f32::NEG_INFINITY; 2];
    let mut stop = None;
    for i in 0..SLICES {
        if lo[i][0] <= hi[i][0] {
            let width = hi[i][0] - lo[i][0];
            let ear = widest > 0.0
                && depth(i) >= EAR_MIN_DEPTH_PER_BREADTH * widest
                && width > widest * (1.0 + EAR_JUMP);
            if ear {
                stop = Some(i.saturating_sub(1));
                break;
            }
            widest = widest.max(width);
            box_lo = [box_lo[0].min(lo[i][0]), box_lo[1].min(lo[i][1])];
            box_hi = [box_hi[0].max(hi[i][0]), box_hi[1].max(hi[i][1])];
        }
        if widest > 0.0 && depth(i) >= BREADTH_DEPTH_PER_BREADTH * widest {
            stop = Some(i);
            break;
        }
    }
    if !(widest > 0.0 && widest.is_finite()) {
        return None;
    }
    let last = stop.unwrap_or(SLICES - 1);
    Some(HeadMeasure {
        crown_y: top,
        breadth: widest,
        depth: depth(last),
        centre_xz: (
            box_lo[0] * 0.5 + box_hi[0] * 0.5,
            box_lo[1] * 0.5 + box_hi[1] * 0.5,
        ),
        found: stop.is_some(),
    })
}

/// What [`fit`] did.
#[derive(Clone, Debug, PartialEq)]
pub struct Fitted {
    /// Millimetres per file unit: new = (old - centre) * mm_per_unit.
    pub mm_per_unit: f32,
    /// The head as it now stands, in mm (crown, breadth, centre at the origin).
    pub measure: Option<HeadMeasure>,
    /// One line for stderr: what was measured and chosen.
    pub note: String,
}

impl Fitted {
    /// Crown to chin in mm, what the start camera frames; None when the
    /// mesh had no extent to measure.
    pub fn crown_to_chin_mm(&self) -> Option<f32> {
        self.measure.map(|m| m.crown_to_chin())
    }
}

/// Scales `mesh` to millimetres as `scale` says and moves the middle of the
/// head (crown to chin, the skull's horizontal centre) to the origin, where
/// the camera and the light orbit. Normals and tangents are unchanged by a
/// uniform scale and a move.
pub fn fit(mesh: &mut Mesh, scale: &Scale) -> Fitted {
    let Some(m) = measure(&mesh.positions, &mesh.indices) else {
        let centre = bounding_centre(&mesh.positions).as_dvec3();
        let mut note =
            "the mesh has no height to measure: drawn as it is, in file units as mm".to_owned();
        let mm = within_reach(&mesh.positions, centre, 1.0, &mut note);
        move_and_scale(&mut mesh.positions, centre, mm);
        return Fitted {
            mm_per_unit: mm,
            measure: None,
            note,
        };
    };
    let guess = if m.found {
        String::new()
    } else {
        " (no skull found above a widening: the widest slice of all, a guess)".to_owned()
    };
    let (mm, note) = match scale {
        Scale::ByHead => {
            let mm = HEAD_BREADTH_MM / m.breadth;
            (
                mm,
                format!(
                    "skull breadth {} file units{guess}: scaled by {} to an adult's \
                     {HEAD_BREADTH_MM} mm (--units or --scale to use the file's own size)",
                    significant(m.breadth),
                    significant(mm)
                ),
            )
        }
        Scale::MmPerUnit { mm, said } => (
            *mm,
            format!(
                "{said}: {} mm a file unit; skull breadth {} mm{guess}",
                significant(*mm),
                significant(m.breadth * mm)
            ),
        ),
    };
    let mm = if mm.is_finite() && mm > 0.0 { mm } else { 1.0 };
    let mut note = note;
    // Measured in f32, the centre of a mesh spanning most of f32's range
    // can overflow; the bounding box's cannot.
    let measured = m.centre().is_finite();
    let centre = Some(m.centre())
        .filter(|_| measured)
        .unwrap_or_else(|| bounding_centre(&mesh.positions))
        .as_dvec3();
    let mm = within_reach(&mesh.positions, centre, mm, &mut note);
    move_and_scale(&mut mesh.positions, centre, mm);
    let centre = centre.as_vec3();
    Fitted {
        mm_per_unit: mm,
        measure: measured.then_some(HeadMeasure {
            crown_y: (m.crown_y - centre.y) * mm,
            breadth: m.breadth * mm,
            depth: m.depth * mm,
            centre_xz: (0.0, 0.0),
            found: m.found,
        }),
        note,
    }
}

/// `mm`, or less where a vertex would land farther than MAX_REACH_MM from
/// `centre` (said in `note`). In f64: a finite f32 less another can
/// overflow.
fn within_reach(points: &[Vec3], centre: DVec3, mm: f32, note: &mut String) -> f32 {
    let reach = points
        .iter()
        .map(|p| (p.as_dvec3() - centre).length())
        .fold(0.0, f64::max);
    if reach * mm as f64 <= MAX_REACH_MM {
        return mm;
    }
    let mm = (MAX_REACH_MM / reach) as f32;
    *note += &format!(
        "; a vertex lies {} file units from the head: scaled by {} instead, to keep \
         the mesh within {} mm",
        significant(reach as f32),
        significant(mm),
        MAX_REACH_MM
    );
    mm
}

/// Each point less `centre`, times `mm`, in f64.
fn move_and_scale(points: &mut [Vec3], centre: DVec3, mm: f32) {
    for p in points {
        *p = ((p.as_dvec3() - centre) * mm as f64).as_vec3();
    }
}

/// The bounding box's centre (halves first: min + max can overflow).
fn bounding_centre(points: &[Vec3]) -> Vec3 {
    let mut it = points.iter().filter(|p| p.is_finite());
    let Some(&first) = it.next() else {
        return Vec3::ZERO;
    };
    let (lo, hi) = it.fold((first, first), |(lo, hi), &p| (lo.min(p), hi.max(p)));
    lo * 0.5 + hi * 0.5
}

/// Three significant digits, for the note.
fn significant(x: f32) -> String {
    let digits = (2 - x.abs().log10().floor() as i32).clamp(0, 6) as usize;
    format!("{x:.digits$}")
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A UV sphere of radius `r` (a skull) on a wide box (shoulders) below.
    fn bust(r: f32) -> (Vec<Vec3>, Vec<u32>) {
        let (rings, segments) = (32u32, 48u32);
        let mut p = Vec::new();
        let mut idx = Vec::new();
        for i in 0..=rings {
            let theta = std::f32::consts::PI * i as f32 / rings as f32;
            for j in 0..segments {
                let phi = std::f32::consts::TAU * j as f32 / segments as f32;
                p.push(Vec3::new(
                    r * theta.sin() * phi.cos(),
                    r * theta.cos(),
                    1.3 * r * theta.sin() * phi.sin(),
                ));
            }
        }
        for i in 0..rings {
            for j in 0..segments {
                let a = i * segments + j;
                let b = i * segments + (j + 1) % segments;
                idx.extend([a, a + segments, b, b, a + segments, b + segments]);
            }
        }
        // Shoulders: a box 4r wide, from 1.2r to 2.5r below the centre.
        let base = p.len() as u32;
        for &(x, y, z) in &[
            (-2.0, -1.2, -0.8),
            (2.0, -1.2, -0.8),
            (2.0, -2.5, -0.8),
            (-2.0, -2.5, -0.8),
            (-2.0, -1.2, 0.8),
            (2.0, -1.2, 0.8),
            (2.0, -2.5, 0.8),
            (-2.0, -2.5, 0.8),
        ] {
            p.push(Vec3::new(x, y, z) * r);
        }
        for q in [
            [0, 1, 2, 3],
            [4, 5, 6, 7],
            [0, 1, 5, 4],
            [3, 2, 6, 7],
            [0, 3, 7, 4],
            [1, 2, 6, 5],
        ] {
            idx.extend([q[0], q[1], q[2], q[0], q[2], q[3]].map(|k| base + k));
        }
        (p, idx)
    }

    #[test]
    fn the_skull_is_measured_above_the_shoulders() {
        for r in [0.5, 75.0, 7500.0] {
            let (p, idx) = bust(r);
            let m = measure(&p, &idx).unwrap();
            assert!(m.found);
            // The ellipsoid's x extent: 2r (its z extent is 2.6r).
            assert!((m.breadth / (2.0 * r) - 1.0).abs() < 0.01, "r {r}: {m:?}");
            assert!((m.crown_y / r - 1.0).abs() < 1e-4);
        }
    }

    #[test]
    fn ears_do_not_widen_the_skull() {
        // Flat ears 0.6r wide on both sides, 0.7r to 1.2r below the crown:
        // inside the search, which runs to 1r below it for a skull 2r wide.
        let r = 10.0;
        let (mut p, mut idx) = bust(r);
        for side in [-1.0f32, 1.0] {
            let base = p.len() as u32;
            for &(x, y) in &[(0.95, 0.3), (1.55, 0.3), (1.55, -0.2), (0.95, -0.2)] {
                p.push(Vec3::new(side * x * r, y * r, 0.0));
            }
            idx.extend([0, 1, 2, 0, 2, 3].map(|k| base + k));
        }
        let m = measure(&p, &idx).unwrap();
        assert!(m.found);
        // The skull just above the ears, 2 sqrt(1 - 0.3^2) r = 1.91r, not
        // the 3.1r across the ears.
        assert!((m.breadth / (1.908 * r) - 1.0).abs() < 0.02, "{m:?}");
    }

    #[test]
    fn fitting_scales_the_breadth_and_centres_the_head() {
        let (positions, indices) = bust(3.0);
        let mut mesh = Mesh {
            positions,
            indices,
            ..Mesh::default()
        };
        let fitted = fit(&mut mesh, &Scale::ByHead);
        let again = measure(&mesh.positions, &mesh.indices).unwrap();
        assert!(
            (again.breadth / HEAD_BREADTH_MM - 1.0).abs() < 0.01,
            "{again:?}"
        );
        let centre = again.centre();
        assert!(centre.length() < 1.0, "centre {centre}");
        assert!(fitted.note.contains("skull breadth 6.0"), "{}", fitted.note);
        let mut inches = Mesh {
            positions: bust(3.0).0,
            indices: bust(3.0).1,
            ..Mesh::default()
        };
        let fitted = fit(&mut inches, &Scale::units("in").unwrap());
        assert_eq!(fitted.mm_per_unit, 25.4);
        assert!(
            fitted
                .note
                .starts_with("--units in: 25.4 mm a file unit; skull breadth 152 mm"),
            "{}",
            fitted.note
        );
    }

    #[test]
    fn a_stray_vertex_cannot_overflow_the_scaled_mesh() {
        let (mut positions, mut indices) = bust(1.0);
        // A sliver from the shoulders to 1e38: finite, but no head's.
        let base = positions.len() as u32;
        positions.extend([
            Vec3::new(-2.0, -2.5, 0.0),
            Vec3::new(2.0, -2.5, 0.0),
            Vec3::new(0.0, -2.5, 1e38),
        ]);
        indices.extend([base, base + 1, base + 2]);
        let mut mesh = Mesh {
            positions,
            indices,
            ..Mesh::default()
        };
        let fitted = fit(&mut mesh, &Scale::ByHead);
        assert!(mesh.positions.iter().all(|p| p.is_finite()), "{fitted:?}");
        let reach = mesh
            .positions
            .iter()
            .map(|p| p.length())
            .fold(0.0, f32::max);
        assert!(reach as f64 <= MAX_REACH_MM * 1.001, "{reach}");
        assert!(
            fitted.note.contains("to keep the mesh within"),
            "{}",
            fitted.note
        );
    }

    #[test]
    fn meshes_without_height_are_left_as_they_are() {
        let mut flat = Mesh {
            positions: vec![Vec3::ZERO, Vec3::X, Vec3::Z],
            indices: vec![0, 1, 2],
            ..Mesh::default()
        };
        let fitted = fit(&mut flat, &Scale::ByHead);
        assert_eq!(fitted.mm_per_unit, 1.0);
        assert!(fitted.measure.is_none());
        assert!(flat.positions.iter().all(|p| p.is_finite()));
    }
}
