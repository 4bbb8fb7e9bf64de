//! Trimmed ICP of the canonical face onto a head, over similarity
//! transforms (Besl and McKay, "A Method for Registration of 3-D Shapes",
//! IEEE PAMI 14(2), 1992; the trimming as in Chetverikov et al., "The
//! Trimmed Iterative Closest Point Algorithm", ICPR 2002), and the report
//! of how far the face is from the head afterwards.

use glam::{DQuat, Vec3};

use crate::assets::mesh::closest::Bvh;
use crate::tools::face_fit::face::{self, CanonicalFace, Region};
use crate::tools::face_fit::similarity::Similarity;

/// Share of the worst-matched vertices left out of each ICP step, so that
/// the mask's rim, where a head may have an ear or hair, does not drag the
/// fit.
pub const TRIM_FRACTION: f32 = 0.1;
/// ICP stops after this many steps, or when the trimmed mean square changes
/// by less than `CONVERGED` of itself. The heads measured converge in 60
/// to 160 steps.
const MAX_STEPS: usize = 200;
const CONVERGED: f64 = 1e-7;
/// Starting scales tried, as multiples of the guess from the head's width;
/// the best final fit wins. A single start can settle a little too small or
/// too large on a head of unknown units.
const START_SCALES: [f32; 6] = [0.7, 0.85, 1.0, 1.2, 1.45, 1.75];
/// How wide an adult head is at the height of the nose tip, ears included,
/// mm, for the starting scale: a head breadth (eu-eu) of about 150 mm
/// (Farkas 1994) plus two ears standing 20 mm off the skull. A bounding box
/// may hold shoulders (the Lee Perry-Smith bust); a slice at the nose does
/// not.
const HEAD_WIDTH_AT_NOSE_MM: f32 = 190.0;
/// Half-height of that slice, as a share of the bounding box's height.
const SLICE_HALF_HEIGHT: f32 = 0.05;
/// The scale may move this far from that guess, either way. A head's fit
/// ends within 15 % of it; on a shape with no face (a sphere, Suzanne) the
/// mask would otherwise shrink onto a small patch, which fits a surface the
/// better the smaller it is.
const SCALE_RANGE: f64 = 2.0;
/// The inner-face share below which the P90 lies.
const P90: f32 = 0.9;

/// The canonical face placed on a head.
pub struct Fitted {
    /// Canonical mm to head units.
    pub transform: Similarity,
    /// Per canonical vertex: its distance to the head, canonical mm.
    pub distances: Vec<f32>,
    /// Per canonical vertex: the closest head point, head units.
    pub closest: Vec<Vec3>,
    pub steps: usize,
}

/// The head's nose tip: its most anterior vertex (a head looks toward +Z,
/// as every head the sample loads does).
fn nose_tip(positions: &[Vec3]) -> Option<Vec3> {
    positions
        .iter()
        .copied()
        .filter(|p| p.is_finite())
        .max_by(|a, b| a.z.total_cmp(&b.z))
}

/// Fits `face` to the head whose triangles `indices` index `positions`
/// (any units). Err when the mesh has no finite vertex or no width at the
/// nose.
pub fn fit(face: &CanonicalFace, positions: &[Vec3], indices: &[u32]) -> Result<Fitted, String> {
    let tip = nose_tip(positions).ok_or("no vertices to fit to")?;
    let (lo, hi) = positions.iter().filter(|p| p.is_finite()).fold(
        (Vec3::splat(f32::MAX), Vec3::splat(f32::MIN)),
        |(lo, hi), &p| (lo.min(p), hi.max(p)),
    );
    let band = SLICE_HALF_HEIGHT * (hi.y - lo.y);
    let (left, right) = positions
        .iter()
        .filter(|p| p.is_finite() && (p.y - tip.y).abs() < band)
        .fold((f32::MAX, f32::MIN), |(a, b), p| (a.min(p.x), b.max(p.x)));
    let guess = (right - left) / HEAD_WIDTH_AT_NOSE_MM;
    if !(guess.is_finite() && guess > 0.0) {
        return Err("the head has no width at its nose tip's height".into());
    }
    let bvh = Bvh::new(positions, indices);
    let bounds = (guess as f64 / SCALE_RANGE, guess as f64 * SCALE_RANGE);
    let fits = START_SCALES.iter().map(|&k| {
        let scale = (guess * k) as f64;
        let start = Similarity {
            rotation: DQuat::IDENTITY,
            scale,
            translation: tip.as_dvec3() - face.vertices[face::NOSE_TIP].as_dvec3() * scale,
        };
        icp(face, &bvh, start, bounds)
    });
    fits.min_by(|a, b| trimmed_rms(&a.distances).total_cmp(&trimmed_rms(&b.distances)))
        .ok_or_else(|| "no start".into())
}

/// RMS of all but the worst [`TRIM_FRACTION`] of `distances`.
fn trimmed_rms(distances: &[f32]) -> f32 {
    let mut d = distances.to_vec();
    d.sort_by(f32::total_cmp);
    d.truncate(kept(d.len()));
    rms(&d)
}

fn kept(n: usize) -> usize {
    ((1.0 - TRIM_FRACTION) * n as f32).round() as usize
}

fn icp(face: &CanonicalFace, bvh: &Bvh, mut t: Similarity, scale_bounds: (f64, f64)) -> Fitted {
    let keep = kept(face.vertices.len());
    let mut previous = f64::MAX;
    let mut steps = 0;
    loop {
        let hits: Vec<_> = face
            .vertices
            .iter()
            .map(|&v| bvh.closest(t.apply(v)))
            .collect();
        let mut order: Vec<usize> = (0..hits.len()).collect();
        order.sort_by(|&a, &b| hits[a].distance.total_cmp(&hits[b].distance));
        let kept = &order[..keep];
        let error = kept
            .iter()
            .map(|&k| (hits[k].distance as f64).powi(2))
            .sum::<f64>()
            / t.scale.powi(2);
        steps += 1;
        if steps >= MAX_STEPS || (previous - error).abs() <= CONVERGED * error {
            let scale = t.scale as f32;
            return Fitted {
                transform: t,
                distances: hits.iter().map(|h| h.distance / scale).collect(),
                closest: hits.iter().map(|h| h.point).collect(),
                steps,
            };
        }
        previous = error;
        let source: Vec<Vec3> = kept.iter().map(|&k| face.vertices[k]).collect();
        let target: Vec<Vec3> = kept.iter().map(|&k| hits[k].point).collect();
        t = Similarity::best(&source, &target).with_scale_within(&source, scale_bounds);
    }
}

pub fn rms(d: &[f32]) -> f32 {
    if d.is_empty() {
        return f32::NAN;
    }
    (d.iter().map(|&x| (x as f64).powi(2)).sum::<f64>() / d.len() as f64).sqrt() as f32
}

/// The value below which `share` of the values lie (nearest rank).
pub fn percentile(d: &[f32], share: f32) -> f32 {
    let mut d = d.to_vec();
    d.sort_by(f32::total_cmp);
    let rank = ((share * d.len() as f32).ceil() as usize).clamp(1, d.len().max(1));
    d.get(rank - 1).copied().unwrap_or(f32::NAN)
}

/// How far a head's face is from the average face, canonical mm.
#[derive(Clone, Debug)]
pub struct Report {
    /// Over the inner face: the 432 vertices off the mask's outline.
    pub inner_rms_mm: f32,
    pub inner_p90_mm: f32,
    /// In the order of [`Region::REPORTED`].
    pub region_rms_mm: [f32; 5],
    /// Face height, biocular width (outer canthi) and mouth width over the
    /// face width, between the head points closest to the fitted landmarks.
    pub proportions: [f32; 3],
    /// Canonical mm to head units.
    pub scale: f64,
    pub steps: usize,
}

impl Report {
    pub fn new(face: &CanonicalFace, f: &Fitted) -> Report {
        let pick = |keep: &dyn Fn(usize) -> bool| -> Vec<f32> {
            (0..face.vertices.len())
                .filter(|&i| keep(i))
                .map(|i| f.distances[i])
                .collect()
        };
        let inner = pick(&|i| face.inner(i));
        Report {
            inner_rms_mm: rms(&inner),
            inner_p90_mm: percentile(&inner, P90),
            region_rms_mm: Region::REPORTED.map(|r| rms(&pick(&|i| face.regions[i] == r))),
            proportions: face::proportions(|a, b| f.closest[a].distance(f.closest[b])),
            scale: f.transform.scale,
            steps: f.steps,
        }
    }
}

/// Fit and report in one call.
pub fn measure(
    face: &CanonicalFace,
    positions: &[Vec3],
    indices: &[u32],
) -> Result<Report, String> {
    Ok(Report::new(face, &fit(face, positions, indices)?))
}
