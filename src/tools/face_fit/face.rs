//! The MediaPipe canonical face (an average adult face mask: 468 vertices,
//! centimetres, from MediaPipe's face_geometry module, Apache 2.0; the copy
//! the tests read is ../shared/heads/mediapipe_canonical_face/) and the
//! parts of it the fit reports on.
//!
//! Landmarks are MediaPipe's own vertex numbers (0-based, the order of the
//! `v` lines), as in its face_mesh_connections.py and the canonical model's
//! UV visualisation.

use std::collections::BTreeMap;
use std::path::Path;

use glam::Vec3;

use crate::assets::import::obj;

/// The canonical model is in centimetres; the fit works in millimetres.
pub const MM_PER_CM: f32 = 10.0;
/// Vertices of the canonical face model.
pub const VERTICES: usize = 468;

/// The most anterior vertex of the canonical face, the pronasale: vertex 4
/// (z = 7.59 cm). MediaPipe's "nose tip", vertex 1, lies 6.6 mm below it on
/// the tip's underside.
pub const NOSE_TIP: usize = 4;

/// Landmark pairs of the proportions, each divided by the face width
/// (234-454, the face oval at the tragi's height).
pub const FACE_TOP: usize = 10;
pub const CHIN: usize = 152;
pub const FACE_RIGHT: usize = 234;
pub const FACE_LEFT: usize = 454;
pub const EYE_OUTER_RIGHT: usize = 33;
pub const EYE_OUTER_LEFT: usize = 263;
pub const MOUTH_RIGHT: usize = 61;
pub const MOUTH_LEFT: usize = 291;

/// Landmarks the region rules use (the subject's left side, +x).
const EYE_INNER_LEFT: usize = 362;
const NASION: usize = 168;
const SUBNASALE: usize = 2;
/// The right nose wing's outer point; the rules use |x|.
const ALA: usize = 64;
const LOWER_LIP_BOTTOM: usize = 17;
const LOWER_LID_MIDDLE: usize = 145;
const BROW_TOP: usize = 105;

/// Where a canonical vertex belongs.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Region {
    Eyes,
    Nose,
    Mouth,
    ChinJaw,
    Cheeks,
    /// Forehead and temples: in the inner face, in no reported region.
    Upper,
    /// The rest of the face oval's outline: in no region.
    Rim,
}

impl Region {
    /// The regions the fit reports, in its table's order.
    pub const REPORTED: [Region; 5] = [
        Region::Eyes,
        Region::Nose,
        Region::Mouth,
        Region::ChinJaw,
        Region::Cheeks,
    ];

    pub fn name(self) -> &'static str {
        match self {
            Region::Eyes => "eyes",
            Region::Nose => "nose",
            Region::Mouth => "mouth",
            Region::ChinJaw => "chin-jaw",
            Region::Cheeks => "cheeks",
            Region::Upper => "forehead-temples",
            Region::Rim => "rim",
        }
    }
}

// Margins of the region rules, mm on the canonical face. They were set so
// that the Lee Perry-Smith scan's region figures come out as in the
// reference measurement the head's target was set by, within about 5 %
// (docs/HEAD.md, "Face fit"); the shapes follow the features.
/// The eyes: from the inner canthus to past the outer one, from below the
/// lower lid (the lid and the orbit's rim under it) up to the brow.
const EYE_BEYOND_OUTER_CANTHUS_MM: f32 = 6.0;
const EYE_BELOW_LOWER_LID_MM: f32 = 12.0;
const EYE_BELOW_BROW_TOP_MM: f32 = 5.0;
/// The nose: from the nasion to just below the subnasale, widening from
/// this half-width at the root to past the alae at the base.
const NOSE_ROOT_HALF_WIDTH_MM: f32 = 4.0;
const NOSE_BEYOND_ALA_MM: f32 = 8.0;
const NOSE_BELOW_SUBNASALE_MM: f32 = 1.0;
/// The mouth: the lips and the skin from the nose down to the labiomental
/// fold, a little past the corners.
const MOUTH_BEYOND_CORNER_MM: f32 = 4.0;
const MOUTH_BELOW_LOWER_LIP_MM: f32 = 8.0;
/// The cheeks reach this far above the eyes' lower bound, beside them.
const CHEEK_ABOVE_EYE_REGION_MM: f32 = 20.0;
/// The rim's chin outline belongs to the chin-jaw region, though not to the
/// inner face: rim vertices below the mouth corners this close to the
/// midline (7 vertices, MediaPipe's jaw contour 149-176-148-152-377-400-378).
const CHIN_OUTLINE_HALF_WIDTH_MM: f32 = 36.0;

/// The canonical face in millimetres, each vertex with its region.
pub struct CanonicalFace {
    pub vertices: Vec<Vec3>,
    pub regions: Vec<Region>,
    /// On the mask's outline (the face oval): not in the inner face.
    pub rim: Vec<bool>,
}

impl CanonicalFace {
    /// Reads the canonical face model; Err is one line naming the file.
    pub fn load(path: &Path) -> Result<CanonicalFace, String> {
        let geometry = obj::load_geometry(path).map_err(|e| e.to_string())?;
        if geometry.positions.len() != VERTICES {
            return Err(format!(
                "{}: {} vertices; the MediaPipe canonical face has {VERTICES}",
                path.display(),
                geometry.positions.len()
            ));
        }
        if geometry.positions.iter().any(|p| !p.is_finite()) {
            return Err(format!("{}: a vertex is not a number", path.display()));
        }
        Ok(CanonicalFace::new(&geometry.positions, &geometry.indices))
    }

    /// The face from its 468 vertices (cm) and triangles.
    fn new(positions_cm: &[Vec3], indices: &[u32]) -> CanonicalFace {
        let vertices: Vec<Vec3> = positions_cm.iter().map(|&p| p * MM_PER_CM).collect();
        let rim = boundary_vertices(vertices.len(), indices);
        let regions = (0..vertices.len())
            .map(|i| classify(&vertices, vertices[i], rim[i]))
            .collect();
        CanonicalFace {
            vertices,
            regions,
            rim,
        }
    }

    /// Whether vertex `i` is in the inner face (not on the outline).
    pub fn inner(&self, i: usize) -> bool {
        !self.rim[i]
    }

    /// The three proportions on the canonical face itself.
    pub fn proportions(&self) -> [f32; 3] {
        proportions(|a, b| self.vertices[a].distance(self.vertices[b]))
    }
}

/// Face height, biocular width (outer canthi) and mouth width, each over
/// the face width, with `d(a, b)` the distance between two landmarks.
pub fn proportions(d: impl Fn(usize, usize) -> f32) -> [f32; 3] {
    let width = d(FACE_RIGHT, FACE_LEFT);
    [
        d(FACE_TOP, CHIN) / width,
        d(EYE_OUTER_RIGHT, EYE_OUTER_LEFT) / width,
        d(MOUTH_RIGHT, MOUTH_LEFT) / width,
    ]
}

/// Vertices on an edge that only one triangle uses: the mask's outline
/// (MediaPipe's FACEMESH_FACE_OVAL, 36 vertices).
fn boundary_vertices(count: usize, indices: &[u32]) -> Vec<bool> {
    let mut edges = BTreeMap::new();
    for t in indices.chunks_exact(3) {
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            *edges.entry((a.min(b), a.max(b))).or_insert(0u32) += 1;
        }
    }
    let mut rim = vec![false; count];
    for (&(a, b), &uses) in &edges {
        if uses == 1 {
            rim[a as usize] = true;
            rim[b as usize] = true;
        }
    }
    rim
}

/// Which region a canonical vertex (mm) belongs to, by rules on the
/// landmarks: the first rule that matches wins.
fn classify(v: &[Vec3], p: Vec3, on_rim: bool) -> Region {
    let x = p.x.abs();
    if on_rim {
        return if x < CHIN_OUTLINE_HALF_WIDTH_MM && p.y < v[MOUTH_LEFT].y {
            Region::ChinJaw
        } else {
            Region::Rim
        };
    }
    let (root, base) = (v[NASION].y, v[SUBNASALE].y);
    if p.y <= root && p.y >= base - NOSE_BELOW_SUBNASALE_MM {
        let t = ((root - p.y) / (root - base)).clamp(0.0, 1.0);
        let half = NOSE_ROOT_HALF_WIDTH_MM
            + t * (v[ALA].x.abs() + NOSE_BEYOND_ALA_MM - NOSE_ROOT_HALF_WIDTH_MM);
        if x <= half {
            return Region::Nose;
        }
    }
    let eye_low = v[LOWER_LID_MIDDLE].y - EYE_BELOW_LOWER_LID_MM;
    let eye_high = v[BROW_TOP].y - EYE_BELOW_BROW_TOP_MM;
    if x >= v[EYE_INNER_LEFT].x
        && x <= v[EYE_OUTER_LEFT].x + EYE_BEYOND_OUTER_CANTHUS_MM
        && p.y >= eye_low
        && p.y <= eye_high
    {
        return Region::Eyes;
    }
    let mouth_x = v[MOUTH_LEFT].x + MOUTH_BEYOND_CORNER_MM;
    let mouth_low = v[LOWER_LIP_BOTTOM].y - MOUTH_BELOW_LOWER_LIP_MM;
    if x <= mouth_x && p.y < base && p.y >= mouth_low {
        return Region::Mouth;
    }
    // Below the mouth, and the lower face beside it below the corners.
    if p.y < mouth_low || (p.y < v[MOUTH_LEFT].y && x > mouth_x) {
        return Region::ChinJaw;
    }
    if p.y < eye_low + CHEEK_ABOVE_EYE_REGION_MM {
        return Region::Cheeks;
    }
    Region::Upper
}
