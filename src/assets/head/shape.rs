//! The head and neck as an implicit surface (millimetres, +Y up, the face
//! looks toward +Z), and the ray cast that turns it into a surface.
//!
//! Three solids, smoothly united (Quilez, "Smooth minimum",
//! iquilezles.org/articles/smin):
//! - the face, lofted from horizontal cross-sections: at each height a
//!   superellipse, polar about a vertical axis behind the face, whose
//!   front follows the midline profile (forehead, glabella, nasion, lips,
//!   chin) and whose sides follow the face's width at that height (temples,
//!   cheekbones, jaw); the nose, eyes, brows, cheekbones, lips, folds and
//!   chin are relief on it, and an inclined cut under it makes the jaw's
//!   lower border and the floor of the chin;
//! - the braincase (vault, parietal bosses, occiput, mastoids);
//! - the neck: a leaning elliptic column with the sternocleidomastoids,
//!   the larynx and the trapezius flare at its base.
//!
//! The lid lines, the lid creases, the mouth line and the nasolabial folds
//! are modelled as grooves as wide as the face's 2 mm mesh cells can carry;
//! their sharp lines, the pores and the wrinkles are in the normal map.
//!
//! Sizes follow adult male anthropometry (Farkas, "Anthropometry of the
//! Head and Face", 2nd ed., Raven Press 1994, the norms of North American
//! Caucasian men aged 18 to 25): the figures that are norms say so where
//! they are set. The rest of the form (how far each feature stands out, how
//! the sections curve) was set by measuring the head against the MediaPipe
//! canonical face, an average adult face (docs/HEAD.md).
//!
//! The surface is star-shaped about [`STAR_CENTRE_MM`]: every ray from it
//! leaves the head once, which is what [`first_exit`] relies on.

use glam::{Vec2, Vec3};

/// The point every surface ray starts from: inside the cranium, above the
/// nose and the mouth so that rays reach the undersides of the nose, lips and
/// jaw from above-inside and the surface is star-shaped around it.
pub const STAR_CENTRE_MM: Vec3 = Vec3::new(0.0, 0.0, 0.0);

/// Where the neck is cut off: the bottom of the bust.
pub const NECK_BOTTOM_Y_MM: f32 = -195.0;

/// Declares [`Shape`], one field per number of the form, and [`SHAPE`],
/// the values the head is generated with: one list, so that each number is
/// named and documented once, where its value is set.
macro_rules! tunables {
    ($( $(#[$doc:meta])* $name:ident = $value:expr; )*) => {
        /// Every number that sets the head's form, mm unless named
        /// otherwise.
        #[derive(Clone, Debug, PartialEq)]
        pub struct Shape { $( $(#[$doc])* pub $name: f32, )* }

        /// The default head's form.
        pub const SHAPE: Shape = Shape { $( $name: $value, )* };
    };
}

tunables! {
    // Heights of the midline landmarks (y). Farkas's male norms: forehead
    // height tr-n about 62, nose height n-sn 55, upper lip sn-sto 22,
    // lower face sto-gn 45, face height n-gn 121 (1994, appendix A).
    /// Trichion: where the forehead meets the hairline.
    trichion_y = 71.4;
    /// Glabella: the most prominent point between the brows.
    glabella_y = 36.3;
    /// Nasion: the deepest point of the nose root.
    nasion_y = 15.9;
    /// Pronasale: the nose tip.
    pronasale_y = -26.3;
    /// Subnasale: where the columella meets the upper lip.
    subnasale_y = -37.4;
    /// Labrale superius and inferius: the vermilion borders at the midline.
    labrale_superius_y = -50.5;
    stomion_y = -59.2;
    labrale_inferius_y = -68.8;
    /// Sublabiale: the deepest point of the fold between lip and chin.
    sublabiale_y = -79.3;
    /// Pogonion: the chin's most prominent point.
    pogonion_y = -87.2;
    /// Gnathion: the chin's lowest point on the midline.
    gnathion_y = -106.0;

    // Depth (z) of the midline profile without the nose and the lips, at
    // those heights: the forehead, the nose root, the maxilla and the
    // dental arch under the lips, the chin.
    /// The forehead at the hairline, at its middle, and the glabella: the
    /// forehead slopes back about 15 degrees from the brows.
    trichion_z = 72.0;
    forehead_z = 92.1;
    glabella_z = 93.8;
    /// The nose root's depression between the eyes: how deep below the
    /// profile, and its half-width.
    nasion_depth = 1.5;
    nasion_half_width = 8.0;
    /// The profile at the nasion's height, the depression aside.
    nasion_z = 99.0;
    /// The maxilla behind the nose, halfway from nasion to subnasale.
    maxilla_z = 90.1;
    subnasale_z = 100.5;
    /// The arch over the teeth at the mouth's height, and over the roots
    /// of the lower teeth at the fold under the lip.
    mouth_arch_z = 95.4;
    chin_root_z = 92.7;
    pogonion_z = 92.6;
    gnathion_z = 88.6;

    // The lips over the arch, at the midline, mm in front of it (the fold
    // under the lower lip behind it), fading out at the corners.
    labrale_superius_height = 5.3;
    stomion_height = 3.2;
    labrale_inferius_height = 5.6;
    sublabiale_height = -0.5;

    // Half-width of the face's sections where they turn to the side, at
    // the height of each landmark group. Farkas's male norms: minimum
    // frontal width ft-ft 112, bizygomatic width zy-zy 137, bigonial width
    // go-go 97; the soft tissue over the arch and the ramus adds to the
    // sections' sides, which lie a little behind those points.
    forehead_half_width = 55.4;
    temple_half_width = 58.1;
    zygion_half_width = 66.0;
    /// The height of the cheekbones' widest point, zygion.
    zygion_y = -12.0;
    /// The face's half-width at the chin's bottom: a little wider than the
    /// mouth, so that the chin is broad and the jaw line runs back from it
    /// instead of meeting it in a point.
    chin_level_half_width = 32.0;
    mouth_level_half_width = 66.0;
    gonion_half_width = 52.4;
    /// The jaw angle, gonion: height and how far forward of the face axis.
    gonion_y = -78.0;
    gonion_z = -4.0;

    /// How square the sections are (2 = an ellipse), at the forehead, the
    /// eyes, the mouth and the jaw.
    forehead_squareness = 2.60;
    eye_squareness = 2.73;
    mouth_squareness = 1.93;
    jaw_squareness = 2.60;

    // The nose: a ridge along the midline from the root to the tip, its
    // cross-section widening to the alae; the tip lobule and the alae are
    // relief on it. Farkas's male norms: nose width al-al 35, nasal tip
    // protrusion sn-prn 20, root width about 18.
    /// How far the dorsum stands in front of the maxilla at the rhinion
    /// (halfway down) and at the tip.
    dorsum_height = 16.8;
    tip_height = 25.2;
    /// Half-width of the nose's ridge at the root, the dorsum and the tip.
    root_half_width = 7.5;
    dorsum_half_width = 12.0;
    tip_half_width = 14.7;
    /// Half of al-al, the width across the alae.
    alar_half_width = 17.5;
    /// How full the ridge's section is: (1 - u^2)^this across it.
    nose_section_power = 1.20;
    /// How far the alae stand out from the cheek, and their size.
    alar_height = 3.0;
    alar_radius = 6.0;

    // Eyes: the orbits sunk into the face and the closed lids bulging
    // over the eyeballs. Farkas's male norms: intercanthal width en-en 33,
    // biocular width ex-ex 91, so the eye centres about 31 from the
    // midline; the eyeball is 24 across (Bekerman et al. 2014, "Variations
    // in eyeball diameters of the healthy adults"), and a closed lid is an
    // oval about as wide as the eye (ex-en 30) and two thirds as high.
    eye_x = 31.0;
    eye_y = -1.2;
    /// How deep the orbit sinks at its middle, and its half-sizes.
    orbit_depth = 9.0;
    orbit_half_width = 24.0;
    orbit_half_height = 11.4;
    /// How far the closed lids bulge out of the orbit, and their half-sizes.
    lid_height = 3.8;
    lid_half_width = 14.5;
    lid_half_height = 13.0;

    // Relief of the brows, the cheekbones, the lips and the chin.
    brow_height = 1.0;
    brow_x = 22.0;
    brow_y = 16.0;
    cheekbone_height = 6.1;
    cheekbone_x = 48.7;
    cheekbone_y = 2.9;
    cheekbone_radius = 19.2;
    /// The hollow of the temple behind the orbit's outer rim.
    temple_hollow = 6.0;
    /// The lips' half-width, and how flat across they are before they round
    /// off to the corners. Farkas's male mouth width ch-ch is about 53; 49
    /// is within his spread and nearer the canonical face, whose mouth is
    /// narrower for its face (a wide mouth reads as a mannequin's).
    mouth_half_width = 24.5;
    lip_squareness = 1.50;
    /// The chin's roundness: how far the mental protuberance stands out of
    /// the arch, and its half-width.
    chin_height = 6.0;
    chin_half_width = 21.0;

    // The jaw's lower border and the floor of the mouth.
    /// How the border rises from the chin to the gonion: y = gnathion +
    /// (gonion - gnathion) * (|x| / gonion half-width)^jaw_curve.
    jaw_curve = 2.4;
    /// How steeply the floor under the chin falls toward the throat, mm of
    /// y per mm of z.
    floor_slope = 0.30;
    /// Blend of the cut, mm: small keeps the jaw line defined.
    jaw_blend = 5.0;
}

/// The face's cross-sections are polar about this vertical line (x = 0),
/// behind the face, in front of the ears.
const FACE_AXIS_Z_MM: f32 = -10.0;
/// Depth of the face solid behind its axis: small, so that behind the
/// face it stays inside the braincase and the neck.
const FACE_BACK_DEPTH_MM: f32 = 20.0;
/// Where the face solid ends above: inside the vault, which carries on.
const FACE_TOP_Y_MM: f32 = 100.0;

/// Polynomial smooth minimum (Quilez): blends over a band `k` mm wide.
fn smin(a: f32, b: f32, k: f32) -> f32 {
    let h = (k - (a - b).abs()).max(0.0) / k;
    a.min(b) - h * h * k * 0.25
}

/// Polynomial smooth maximum (smooth intersection) over a band `k` mm wide.
fn smax(a: f32, b: f32, k: f32) -> f32 {
    -smin(-a, -b, k)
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

/// A capsule whose radius goes linearly from `ra` at `a` to `rb` at `b`.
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

fn smoothstep(e0: f32, e1: f32, x: f32) -> f32 {
    let t = ((x - e0) / (e1 - e0)).clamp(0.0, 1.0);
    t * t * (3.0 - 2.0 * t)
}

/// A soft bump: 1 at `centre`, falling off as a Gaussian over `radii`.
fn bump(q: Vec2, centre: Vec2, radii: Vec2) -> f32 {
    (-((q - centre) / radii).length_squared()).exp()
}

/// A smooth curve through `knots` (x ascending), Catmull-Rom tangents from
/// the neighbouring knots, held flat beyond the ends.
fn spline(knots: &[(f32, f32)], x: f32) -> f32 {
    let n = knots.len();
    if x <= knots[0].0 {
        return knots[0].1;
    }
    if x >= knots[n - 1].0 {
        return knots[n - 1].1;
    }
    let k = knots.windows(2).position(|w| x < w[1].0).unwrap_or(n - 2);
    let (x0, y0) = knots[k];
    let (x1, y1) = knots[k + 1];
    let slope = |i: usize| {
        if i == 0 || i == n - 1 {
            0.0
        } else {
            (knots[i + 1].1 - knots[i - 1].1) / (knots[i + 1].0 - knots[i - 1].0)
        }
    };
    let h = x1 - x0;
    let t = (x - x0) / h;
    let (t2, t3) = (t * t, t * t * t);
    (2.0 * t3 - 3.0 * t2 + 1.0) * y0
        + (t3 - 2.0 * t2 + t) * h * slope(k)
        + (-2.0 * t3 + 3.0 * t2) * y1
        + (t3 - t2) * h * slope(k + 1)
}

/// The midline profile's depth without the nose, at height `y`, averaged
/// over a few mm so that its knots (continuous in slope, not in curvature)
/// do not show as level lines across the face.
fn midline_z(k: &Shape, y: f32) -> f32 {
    blurred(|y| midline_knots(k, y), y, MIDLINE_BLUR_MM)
}

/// How far either way the midline profile is averaged, mm.
const MIDLINE_BLUR_MM: f32 = 2.5;

fn midline_knots(k: &Shape, y: f32) -> f32 {
    spline(
        &[
            (k.gnathion_y - 8.0, k.gnathion_z - 10.0),
            (k.gnathion_y, k.gnathion_z),
            (k.pogonion_y, k.pogonion_z),
            (k.sublabiale_y, k.chin_root_z),
            (k.stomion_y, k.mouth_arch_z),
            (k.subnasale_y, k.subnasale_z),
            (0.5 * (k.subnasale_y + k.nasion_y), k.maxilla_z),
            (k.nasion_y, k.nasion_z),
            (k.glabella_y, k.glabella_z),
            (0.5 * (k.glabella_y + k.trichion_y), k.forehead_z),
            (k.trichion_y, k.trichion_z),
            (FACE_TOP_Y_MM, k.trichion_z - 20.0),
        ],
        y,
    )
}

/// How far either way the face's width and squareness profiles are
/// averaged, mm: their knots are close together between the mouth and the
/// jaw angle, and unsmoothed the bend there reads as a crease across the
/// cheeks.
const SECTION_BLUR_MM: f32 = 6.0;

/// `f` averaged over a triangle window of +-2 `b` about `y`.
fn blurred(f: impl Fn(f32) -> f32, y: f32, b: f32) -> f32 {
    (f(y - 2.0 * b) + 2.0 * f(y - b) + 3.0 * f(y) + 2.0 * f(y + b) + f(y + 2.0 * b)) / 9.0
}

/// Half-width of the face's section at height `y`.
fn half_width(k: &Shape, y: f32) -> f32 {
    blurred(|y| half_width_knots(k, y), y, SECTION_BLUR_MM)
}

fn half_width_knots(k: &Shape, y: f32) -> f32 {
    spline(
        &[
            (k.gnathion_y, k.chin_level_half_width),
            (k.gonion_y, k.gonion_half_width),
            (k.stomion_y, k.mouth_level_half_width),
            (k.zygion_y, k.zygion_half_width),
            (k.glabella_y, k.temple_half_width),
            (k.trichion_y, k.forehead_half_width),
            (FACE_TOP_Y_MM, k.forehead_half_width - 8.0),
        ],
        y,
    )
}

/// The superellipse exponent of the section at height `y`.
fn squareness(k: &Shape, y: f32) -> f32 {
    blurred(|y| squareness_knots(k, y), y, SECTION_BLUR_MM)
}

fn squareness_knots(k: &Shape, y: f32) -> f32 {
    spline(
        &[
            (k.gonion_y, k.jaw_squareness),
            (k.stomion_y, k.mouth_squareness),
            (k.eye_y, k.eye_squareness),
            (k.trichion_y, k.forehead_squareness),
        ],
        y,
    )
}

// The nose, as relief on the face (a height over the maxilla, so that
// every ray from the star centre still leaves the head once): the bony
// bridge, a ridge with a rounded crest and sloping sidewalls; the tip's
// lobule over the columella; the alae either side, blended into the cheek
// tightly enough to leave the alar crease; and the nostrils, troughs
// between the columella and the alae seen from below.

/// Rounding of the bridge's crest at the root, the rhinion and the
/// supratip, mm: the bony bridge is narrow (its crest about 6 mm across),
/// the cartilage above the tip broader.
const DORSUM_CREST_MM: [f32; 3] = [2.2, 2.6, 4.0];
/// The tip's lobule: two domes (the alar cartilages' domes) either side of
/// the midline, mm apart from it, and each dome's half-sizes (x, y), mm.
/// Farkas's male tip is about 20 mm across; the domes show as two soft
/// highlights.
const TIP_DOME_X_MM: f32 = 2.7;
const TIP_DOME_RADII_MM: Vec2 = Vec2::new(7.4, 9.5);
/// How far the domes reach below their middle, mm: further than above, so
/// that the lobule's underside slopes down and back to the columella's
/// base instead of ending in a wall that the rays under the nose graze.
const TIP_DOME_BELOW_MM: f32 = 13.0;
/// How the domes round off below their middle: more slowly than above,
/// so that the underside meets the lip without a cliff.
const TIP_DOME_POWER_BELOW: f32 = 1.3;
/// How the domes round off: (1 - r^2)^this (0.5 would be an ellipsoid,
/// sharper at the top; less is rounder on top and steeper at the rim).
const TIP_DOME_POWER: f32 = 0.55;
/// How widely the two domes blend at the midline, mm: wide enough that the
/// notch between them is a soft dip, not a cleft in the tip's outline.
const TIP_DOMES_BLEND_MM: f32 = 5.0;
/// The columella: how far up from the subnasale it meets the lobule, how
/// high it stands there (share of the tip's height), and its half-width,
/// mm. It is 6 to 8 mm across and rises about 20 degrees from the lip
/// toward the tip.
const COLUMELLA_RISE_MM: f32 = 5.5;
const COLUMELLA_SHARE: f32 = 0.62;
const COLUMELLA_HALF_WIDTH_MM: f32 = 3.5;
/// The alae: each wing's half-sizes (x, y), how far above the subnasale
/// its middle lies and how high it stands over the cheek, mm.
const ALA_RADII_MM: Vec2 = Vec2::new(6.4, 6.2);
const ALA_ABOVE_SUBNASALE_MM: f32 = 5.0;
const ALA_HEIGHT_MM: f32 = 9.0;
/// Blends of the parts' heights, mm: the lobule into the bridge (wide: one
/// form), the columella into the lobule, the alae into the rest (tight:
/// the alar crease).
const LOBULE_BLEND_MM: f32 = 4.0;
const COLUMELLA_BLEND_MM: f32 = 2.0;
const ALAR_CREASE_BLEND_MM: f32 = 1.8;
/// The nostrils: centre (x from the midline, y above the subnasale), half
/// sizes (across, along) and depth, mm, and how far their long axis turns
/// from straight up toward the midline, degrees. Seen from below they are
/// ovals pointing toward the tip.
pub const NOSTRIL_CENTRE_MM: Vec2 = Vec2::new(7.2, 1.6);
pub const NOSTRIL_RADII_MM: Vec2 = Vec2::new(2.4, 3.4);
const NOSTRIL_DEPTH_MM: f32 = 3.5;
const NOSTRIL_TURN_DEG: f32 = 35.0;
/// How the troughs' walls round into the underside: (1 - r^2)^this, soft
/// enough that the rays grazing the underside sample them smoothly.
const NOSTRIL_POWER: f32 = 1.0;
/// How the alae's sides round off: (1 - r^2)^this; a half would be a
/// vertical wall at the rim, which the grazing rows under the nose cut
/// into facets.
const ALA_POWER: f32 = 0.7;

/// The bridge's height above the maxilla at `y` along the midline, the
/// half-width of its base and the rounding of its crest there.
fn nose_ridge(k: &Shape, y: f32) -> (f32, f32, f32) {
    let rhinion_y = 0.5 * (k.nasion_y + k.pronasale_y);
    let supratip_y = k.pronasale_y + 7.0;
    let height = spline(
        &[
            (k.pronasale_y - 4.0, 0.70 * k.tip_height),
            (k.pronasale_y, 0.84 * k.tip_height),
            (supratip_y, 0.80 * k.tip_height),
            (rhinion_y, k.dorsum_height),
            (k.nasion_y, 0.0),
        ],
        y,
    ) * smoothstep(k.pronasale_y - 7.0, k.pronasale_y, y);
    let base = spline(
        &[
            (k.pronasale_y, k.tip_half_width),
            (rhinion_y, k.dorsum_half_width),
            (k.nasion_y, k.root_half_width),
        ],
        y,
    );
    let crest = spline(
        &[
            (supratip_y, DORSUM_CREST_MM[2]),
            (rhinion_y, DORSUM_CREST_MM[1]),
            (k.nasion_y, DORSUM_CREST_MM[0]),
        ],
        y,
    );
    (height, base, crest)
}

/// A dome of `height` over the ellipse at `centre` with half-sizes `radii`.
fn dome(q: Vec2, centre: Vec2, radii: Vec2, height: f32, power: f32) -> f32 {
    let r2 = ((q - centre) / radii).length_squared();
    height * (1.0 - r2).max(0.0).powf(power)
}

/// The nose's height over the face at mirrored `q`.
fn nose(k: &Shape, q: Vec2) -> f32 {
    let (x, y) = (q.x, q.y);
    let (height, base, crest) = nose_ridge(k, y);
    let soft_abs = (x * x + crest * crest).sqrt() - crest;
    let bridge = height * (1.0 - soft_abs / base).max(0.0).powf(k.nose_section_power);
    // Both domes, mirrored: the far one matters near the midline.
    let centre_y = k.pronasale_y - 1.0;
    let radii = if y < centre_y {
        Vec2::new(TIP_DOME_RADII_MM.x, TIP_DOME_BELOW_MM)
    } else {
        TIP_DOME_RADII_MM
    };
    // Continuous through the middle, or the tip would have a crease there.
    let below = smoothstep(centre_y, centre_y - TIP_DOME_BELOW_MM, y);
    let power = TIP_DOME_POWER + (TIP_DOME_POWER_BELOW - TIP_DOME_POWER) * below;
    let lobule = |dx: f32| {
        dome(
            Vec2::new(x, y),
            Vec2::new(dx, centre_y),
            radii,
            k.tip_height,
            power,
        )
    };
    let tip = smax(
        lobule(TIP_DOME_X_MM),
        lobule(-TIP_DOME_X_MM),
        TIP_DOMES_BLEND_MM,
    );
    let mut h = smax(bridge, tip, LOBULE_BLEND_MM);
    let rise = ((y - k.subnasale_y) / COLUMELLA_RISE_MM).clamp(0.0, 1.0);
    let columella = COLUMELLA_SHARE
        * k.tip_height
        * rise.sqrt()
        * (1.0 - (x / COLUMELLA_HALF_WIDTH_MM).powi(2))
            .max(0.0)
            .sqrt()
        * smoothstep(k.pronasale_y + 2.0, k.pronasale_y - 3.0, y);
    h = smax(h, columella, COLUMELLA_BLEND_MM);
    // Each ala runs from its base on the cheek forward to the lobule's
    // side, narrowing and rising toward the tip (the alar rim).
    let base = Vec2::new(
        k.alar_half_width - ALA_RADII_MM.x,
        k.subnasale_y + ALA_ABOVE_SUBNASALE_MM,
    );
    let front = Vec2::new(
        TIP_DOME_X_MM + 4.5,
        k.subnasale_y + ALA_ABOVE_SUBNASALE_MM + 2.5,
    );
    let along = (q - base).dot(front - base) / (front - base).length_squared();
    let t = along.clamp(0.0, 1.0);
    let radius = ALA_RADII_MM.x * (1.0 - 0.3 * t);
    let reach = ((q - base.lerp(front, t)).length() / radius).min(1.0);
    let ala_height = (ALA_HEIGHT_MM + k.alar_height - 4.0) * (1.0 + 0.5 * t);
    let ala = ala_height * (1.0 - reach * reach).max(0.0).powf(ALA_POWER);
    h = smax(h, ala, ALAR_CREASE_BLEND_MM);
    // The nostrils, in the underside between the columella and the alae.
    let (sin, cos) = NOSTRIL_TURN_DEG.to_radians().sin_cos();
    let n = q - Vec2::new(NOSTRIL_CENTRE_MM.x, k.subnasale_y + NOSTRIL_CENTRE_MM.y);
    let local = Vec2::new(n.x * cos - n.y * sin, n.x * sin + n.y * cos);
    h - NOSTRIL_DEPTH_MM * dome(local, Vec2::ZERO, NOSTRIL_RADII_MM, 1.0, NOSTRIL_POWER)
}

// The closed eyes. Over each eyeball the lids make a dome inside the
// orbit's hollow; on it, the line where the lid margins meet runs from the
// inner to the outer canthus, sagging a little; the upper lid's crease
// follows it 7 to 8 mm higher, and the lower lid's roll and its junction
// with the cheek lie under it.

/// The lid line's depth at its middle below the eye's centre, and how much
/// higher its ends are (the inner and outer canthus), mm. The outer end is
/// a little higher than the inner: the canthal tilt.
const LID_LINE_DROP_MM: f32 = 1.8;
const LID_LINE_RISE_MM: f32 = 1.6;
const CANTHAL_TILT_MM: f32 = 0.8;
/// Half the palpebral fissure's length, en to ex, mm (Farkas's male
/// ex-en is about 31).
pub const FISSURE_HALF_LENGTH_MM: f32 = 15.0;
/// The groove where the lid margins meet: depth and half-width, mm; the
/// sharp line itself is in the normal map.
const LID_LINE_DEPTH_MM: f32 = 1.1;
const LID_LINE_HALF_WIDTH_MM: f32 = 1.6;
/// The upper lid's crease: height above the lid line at its middle, depth
/// and half-width, mm.
const LID_CREASE_HEIGHT_MM: f32 = 7.5;
const LID_CREASE_DEPTH_MM: f32 = 0.5;
const LID_CREASE_HALF_WIDTH_MM: f32 = 2.2;
/// The lower lid: the roll of the tarsal plate under the line, and the
/// lid-cheek junction (deepest toward the nose: the tear trough), mm.
const LOWER_LID_ROLL_MM: f32 = 0.35;
const LID_CHEEK_JUNCTION_BELOW_MM: f32 = 9.0;
const LID_CHEEK_JUNCTION_DEPTH_MM: f32 = 0.9;
/// The inner canthus: a small deep corner toward the nose, mm.
const INNER_CANTHUS_DEPTH_MM: f32 = 1.0;
/// How the dome over the eyeball falls to its rim: (1 - r^2)^this, where 1
/// would be a paraboloid and 0.5 a sphere.
const LID_DOME_POWER: f32 = 1.0;
/// How far above the eye's centre the orbit's hollow is deepest, mm: under
/// the brow, where the upper lid's sulcus is.
const ORBIT_RAISE_MM: f32 = 2.5;

/// Height (y) of the line where the closed lids meet, at mirrored `x`.
pub fn lid_line_y(x: f32) -> f32 {
    let k = &SHAPE;
    lid_line(k, x)
}

fn lid_line(k: &Shape, x: f32) -> f32 {
    let u = ((x - k.eye_x) / FISSURE_HALF_LENGTH_MM).clamp(-1.3, 1.3);
    k.eye_y - LID_LINE_DROP_MM + LID_LINE_RISE_MM * u * u + 0.5 * CANTHAL_TILT_MM * u
}

/// The eyes' relief at mirrored `q`: orbit, lid dome, lid line, crease,
/// lower lid.
fn eyes(k: &Shape, q: Vec2) -> f32 {
    let eye = Vec2::new(k.eye_x, k.eye_y);
    let e = q - eye;
    let mut r = -k.orbit_depth
        * bump(
            q,
            eye + Vec2::new(0.0, ORBIT_RAISE_MM),
            Vec2::new(k.orbit_half_width, k.orbit_half_height),
        );
    let g = (e / Vec2::new(k.lid_half_width, k.lid_half_height)).length_squared();
    let dome = (1.0 - g).max(0.0);
    // Smooth at the rim: the dome's edge is under the orbit's soft tissue.
    r += k.lid_height * dome.powf(LID_DOME_POWER) * smoothstep(0.0, 0.25, dome);
    let u = e.x / FISSURE_HALF_LENGTH_MM;
    let line_y = lid_line(k, q.x);
    let along = smoothstep(1.12, 0.9, u.abs());
    let gauss = |d: f32, w: f32| (-(d / w) * (d / w)).exp();
    r -= LID_LINE_DEPTH_MM * along * gauss(q.y - line_y, LID_LINE_HALF_WIDTH_MM);
    let inner = Vec2::new(
        k.eye_x - FISSURE_HALF_LENGTH_MM - 0.5,
        lid_line(k, q.x) - 0.3,
    );
    r -= INNER_CANTHUS_DEPTH_MM * bump(q, inner, Vec2::new(2.0, 1.6));
    let arch = (1.0 - (u / 1.05).powi(2)).max(0.0).sqrt();
    let crease_y = line_y + LID_CREASE_HEIGHT_MM * arch;
    let crease_along = smoothstep(1.2, 0.8, u.abs());
    r -= LID_CREASE_DEPTH_MM * crease_along * gauss(q.y - crease_y, LID_CREASE_HALF_WIDTH_MM);
    r += LOWER_LID_ROLL_MM * along * gauss(q.y - line_y + 3.0, 2.0);
    let junction_y = line_y - LID_CHEEK_JUNCTION_BELOW_MM * (1.0 - 0.25 * u);
    let medial = smoothstep(1.3, -0.6, u);
    r -= LID_CHEEK_JUNCTION_DEPTH_MM
        * medial
        * smoothstep(-1.6, -0.9, u)
        * gauss(q.y - junction_y, 2.6);
    r
}

// The lips. Their midline profile (the tuned heights) is spread across
// the mouth between three lines that vary with x: the upper vermilion
// border with the Cupid's bow, the mouth line, and the lower border; the
// vermilion's fullness falls off toward the corners, which tuck in.

/// The Cupid's bow: how much higher its two peaks are than the border at
/// the midline, and how far from the midline they are, mm (the philtral
/// columns come down to them).
const CUPIDS_BOW_MM: f32 = 1.3;
const PHILTRUM_HALF_WIDTH_MM: f32 = 5.0;
/// The philtrum's groove between its columns: depth, mm; and the columns'
/// height.
const PHILTRUM_DEPTH_MM: f32 = 0.7;
const PHILTRAL_COLUMN_MM: f32 = 0.35;
/// How much lower the mouth's corners are than the stomion, mm.
const MOUTH_CORNER_DROP_MM: f32 = 1.0;
/// The line where the closed lips meet: depth and half-width at the
/// middle, mm; it deepens toward the corners.
const MOUTH_LINE_DEPTH_MM: f32 = 1.8;
const MOUTH_LINE_HALF_WIDTH_MM: f32 = 2.0;
/// The corners' pits (the commissures), mm deep.
const COMMISSURE_DEPTH_MM: f32 = 1.0;
/// The vermilion's "white roll": a slight ridge along the upper border, mm.
const WHITE_ROLL_MM: f32 = 0.4;
/// The lower lip is fullest this share of the way from the mouth line to
/// its border, and stands this much higher there than at the border, mm:
/// the border lies on the lip's underside, turning back toward the chin.
const LOWER_LIP_PEAK_SHARE: f32 = 0.6;
const LOWER_LIP_PEAK_MM: f32 = 0.85;
/// How much higher the upper vermilion stands halfway down to the mouth
/// line than at its border, mm: little, over an arch that recedes about
/// 0.3 mm per mm, so that the vermilion rolls in toward the mouth line
/// rather than bulging.
const UPPER_VERMILION_MM: f32 = 0.7;
/// The philtrum's skin halfway from the nose to the border, as a share of
/// the border's height: under a half, so that the skin runs straight from
/// the subnasale to the border in profile instead of bulging.
const PHILTRUM_SHARE: f32 = 0.44;

/// Height (y) of the line where the closed lips meet, at mirrored `x`: the
/// mesh puts a row along it and the textures shade it.
pub fn mouth_line_y(x: f32) -> f32 {
    lip_lines(&SHAPE, x).0
}

/// The mouth line (y) at mirrored `x`, and the upper and lower vermilion
/// borders there.
fn lip_lines(k: &Shape, x: f32) -> (f32, f32, f32) {
    let u = (x / k.mouth_half_width).min(1.0);
    // Never quite closed at the corners, so the lips' profile keeps its
    // knots apart.
    let taper = (1.0 - u * u).max(0.0).powf(0.6).max(0.15);
    let mouth = k.stomion_y - MOUTH_CORNER_DROP_MM * u * u;
    let bow = CUPIDS_BOW_MM * (-((x - PHILTRUM_HALF_WIDTH_MM) / 3.5).powi(2)).exp();
    let upper = mouth + (k.labrale_superius_y - k.stomion_y) * taper + bow * taper;
    let lower = mouth - (k.stomion_y - k.labrale_inferius_y) * taper;
    (mouth, upper, lower)
}

/// The lips' relief at mirrored `q`.
fn lips(k: &Shape, q: Vec2) -> f32 {
    let (x, y) = (q.x, q.y);
    let u = x / k.mouth_half_width;
    if u > 1.6 {
        return 0.0;
    }
    let (mouth, upper, lower) = lip_lines(k, x);
    // Fullness across: flat over the middle, rounding off to the corners.
    // Not a square root: its infinite slope at the corners would show as a
    // vertical crease below each.
    let full = (1.0 - (u.min(1.0)).powf(k.lip_squareness))
        .max(0.0)
        .powf(0.9);
    let skin = smoothstep(1.35, 0.7, u);
    // The skin above and below the lips, and between them a straight run
    // that the profile falls back onto past the corners, where the
    // vermilion's heights have gone: otherwise a valley at the mouth's
    // height would carry the mouth line on across the cheeks.
    let philtrum = (
        0.5 * (upper + k.subnasale_y),
        PHILTRUM_SHARE * k.labrale_superius_height * skin,
    );
    let sublabiale = (k.sublabiale_y, k.sublabiale_height * skin);
    let past_corner = smoothstep(0.85, 1.25, u);
    let lip = |y: f32, height: f32| {
        let run = sublabiale.1
            + (philtrum.1 - sublabiale.1) * (y - sublabiale.0) / (philtrum.0 - sublabiale.0);
        (y, height * full + run * past_corner)
    };
    let profile = spline(
        &[
            (k.pogonion_y, 0.0),
            sublabiale,
            lip(lower, k.labrale_inferius_height),
            lip(
                mouth - LOWER_LIP_PEAK_SHARE * (mouth - lower),
                k.labrale_inferius_height + LOWER_LIP_PEAK_MM,
            ),
            lip(mouth, k.stomion_height),
            lip(
                0.5 * (upper + mouth),
                k.labrale_superius_height + UPPER_VERMILION_MM,
            ),
            lip(upper, k.labrale_superius_height),
            philtrum,
            (k.subnasale_y, 0.0),
        ],
        y,
    );
    let gauss = |d: f32, w: f32| (-(d / w) * (d / w)).exp();
    let mut r = profile;
    // The white roll along the upper border.
    r += WHITE_ROLL_MM * full * gauss(y - upper - 0.4, 0.8);
    // The philtrum: a groove between two columns from the nose to the bow.
    let above =
        smoothstep(upper - 0.5, upper + 1.5, y) * smoothstep(k.subnasale_y, k.subnasale_y - 2.0, y);
    r -= PHILTRUM_DEPTH_MM * above * gauss(x, 0.55 * PHILTRUM_HALF_WIDTH_MM);
    r += PHILTRAL_COLUMN_MM * above * gauss(x - PHILTRUM_HALF_WIDTH_MM, 1.6);
    // The mouth line, deeper toward the corners, and the corners' pits.
    let line = smoothstep(1.15, 0.95, u);
    r -= MOUTH_LINE_DEPTH_MM * (1.0 + 0.2 * u) * line * gauss(y - mouth, MOUTH_LINE_HALF_WIDTH_MM);
    r -= COMMISSURE_DEPTH_MM
        * bump(
            q,
            Vec2::new(k.mouth_half_width + 0.5, mouth - 0.3),
            Vec2::new(3.5, 2.5),
        );
    r
}

// Soft folds of the cheek.

/// The nasolabial fold from above the ala to beside the mouth's corner:
/// its groove's depth and half-width, and how much fuller the cheek is
/// outside it, mm.
const NASOLABIAL_DEPTH_MM: f32 = 0.5;
const NASOLABIAL_HALF_WIDTH_MM: f32 = 3.5;
const NASOLABIAL_CHEEK_MM: f32 = 0.8;
/// How far outside the mouth's corner the fold passes, mm.
const NASOLABIAL_OUTSIDE_CORNER_MM: f32 = 8.0;

/// The nasolabial fold at mirrored `q`.
fn nasolabial(k: &Shape, q: Vec2) -> f32 {
    let top = Vec2::new(k.alar_half_width + 1.5, k.subnasale_y + 9.0);
    let bottom = Vec2::new(
        k.mouth_half_width + NASOLABIAL_OUTSIDE_CORNER_MM,
        k.stomion_y - 9.0,
    );
    let t = ((q.y - top.y) / (bottom.y - top.y)).clamp(0.0, 1.0);
    // Bowed outward a little, as the cheek's fat pad pushes it.
    let x = top.x + (bottom.x - top.x) * t + 3.0 * (std::f32::consts::PI * t).sin();
    let d = q.x - x;
    let along =
        smoothstep(top.y + 4.0, top.y - 4.0, q.y) * smoothstep(bottom.y - 6.0, bottom.y + 6.0, q.y);
    let gauss = (-(d / NASOLABIAL_HALF_WIDTH_MM).powi(2)).exp();
    along
        * (NASOLABIAL_CHEEK_MM * smoothstep(-1.0, 7.0, d) * smoothstep(22.0, 8.0, d)
            - NASOLABIAL_DEPTH_MM * gauss)
}

/// How far the face's relief stands out of the lofted sections at `q`
/// (x mirrored, y): the bridge of the nose, the eyes, brows, cheekbones,
/// temples, lips, folds and chin.
fn relief(k: &Shape, q: Vec2) -> f32 {
    let mut r = nose(k, q);
    r -= k.nasion_depth
        * bump(
            q,
            Vec2::new(0.0, k.nasion_y),
            Vec2::new(k.nasion_half_width, 8.0),
        );
    r += eyes(k, q);
    r += k.brow_height * bump(q, Vec2::new(k.brow_x, k.brow_y), Vec2::new(20.0, 5.0));
    r += k.cheekbone_height
        * bump(
            q,
            Vec2::new(k.cheekbone_x, k.cheekbone_y),
            Vec2::splat(k.cheekbone_radius),
        );
    r -= k.temple_hollow * bump(q, Vec2::new(60.0, 28.0), Vec2::new(10.0, 18.0));
    r += lips(k, q);
    r += nasolabial(k, q);
    // The chin's mental protuberance.
    r += k.chin_height
        * bump(
            q,
            Vec2::new(0.0, k.pogonion_y - 2.0),
            Vec2::new(k.chin_half_width, 10.0),
        );
    r
}

/// The face solid: lofted sections plus relief, cut under the jaw.
fn face(k: &Shape, p: Vec3, s: Vec3) -> f32 {
    let y = p.y.clamp(k.gnathion_y - 8.0, FACE_TOP_Y_MM);
    let front = midline_z(k, y) - FACE_AXIS_Z_MM;
    let side = half_width(k, y);
    let n = squareness(k, y);
    let dz = p.z - FACE_AXIS_Z_MM;
    let rho = (p.x * p.x + dz * dz).sqrt().max(1e-6);
    let (sin, cos) = (s.x / rho, dz / rho);
    let depth = if cos >= 0.0 {
        front
    } else {
        FACE_BACK_DEPTH_MM
    };
    // Superellipse radius along the direction (sin, cos).
    let radius = ((sin / side).powf(n) + (cos.abs() / depth).powf(n)).powf(-1.0 / n);
    // Relief fades out toward the side of the face.
    let relief = relief(k, Vec2::new(s.x, p.y)) * smoothstep(-0.1, 0.5, cos);
    let d = rho - (radius + relief);
    // The jaw's lower border, rising from the gnathion to the gonion, and
    // the floor of the chin falling back from it toward the throat.
    // Beyond the gonion's half-width the border climbs on, up the ramus's
    // back edge toward the ear.
    let t = (s.x / k.gonion_half_width).min(1.8);
    let border_y = k.gnathion_y + (k.gonion_y - k.gnathion_y) * t.powf(k.jaw_curve);
    // Smooth across the midline: t^2 / (t + 0.15) behaves as t away from it.
    let tz = t.min(1.0);
    let border_z = k.gnathion_z + (k.gonion_z - k.gnathion_z) * (tz * tz / (tz + 0.15)) * 1.15;
    let floor = border_y + k.floor_slope * (p.z - border_z).min(0.0) - p.y;
    let d = smax(d, floor, k.jaw_blend);
    smax(d, p.y - FACE_TOP_Y_MM, 10.0)
}

/// The occipital bulge: centre and half-sizes, mm. Its back (z = -102)
/// keeps the head's length g-op at Farkas's 197; its underside curves in
/// under the bulge toward the nape.
const OCCIPUT_CENTRE_MM: Vec3 = Vec3::new(0.0, 2.0, -60.0);
const OCCIPUT_RADII_MM: Vec3 = Vec3::new(56.0, 46.0, 42.0);

/// The parietal bosses' distance from the midline, and how wide the
/// rounding of their mirror across it is, mm: the soft |x| runs this much
/// behind |x| away from the midline, so the bosses' centres are set in by
/// as much to stay where they were.
const PARIETAL_BOSS_X_MM: f32 = 32.0;
const PARIETAL_MIDLINE_SOFTNESS_MM: f32 = 8.0;

/// The braincase: the vault, rounded out by the parietal bosses and the
/// occiput (so it reads round from the front and the back, not as an
/// egg), and the mastoid processes behind the ears. Farkas's male norms:
/// head breadth eu-eu 151, head length g-op 197, so the vault's back
/// (opisthocranion) is 197 behind the glabella.
fn cranium(p: Vec3, s: Vec3) -> f32 {
    let mut d = ellipsoid(p, Vec3::new(0.0, 33.0, -6.0), Vec3::new(70.0, 92.0, 95.0));
    // The bosses reach across the midline; mirrored with a plain |x| their
    // union would have a crease there, a groove from the crown down the
    // back of the skull.
    let soft = Vec3::new(
        (p.x * p.x + PARIETAL_MIDLINE_SOFTNESS_MM.powi(2)).sqrt() - PARIETAL_MIDLINE_SOFTNESS_MM,
        p.y,
        p.z,
    );
    d = smin(
        d,
        ellipsoid(
            soft,
            Vec3::new(
                PARIETAL_BOSS_X_MM - PARIETAL_MIDLINE_SOFTNESS_MM,
                52.0,
                -28.0,
            ),
            Vec3::new(40.0, 56.0, 62.0),
        ),
        30.0,
    );
    // The occiput: rounder and lower than the vault's back, so that from
    // the side and from behind the skull bulges out over the nape.
    d = smin(d, ellipsoid(p, OCCIPUT_CENTRE_MM, OCCIPUT_RADII_MM), 24.0);
    smin(
        d,
        ellipsoid(
            s,
            Vec3::new(52.0, -30.0, -30.0),
            Vec3::new(14.0, 22.0, 18.0),
        ),
        16.0,
    )
}

/// Where the neck's column leans: its axis at `NECK_TOP_Y_MM` lies at
/// `NECK_TOP_Z_MM` and moves back `NECK_LEAN` mm per mm down, as the
/// cervical spine carries the head in front of the shoulders.
const NECK_TOP_Y_MM: f32 = -70.0;
const NECK_TOP_Z_MM: f32 = -10.0;
const NECK_LEAN: f32 = 0.18;
/// Half-width and half-depth of the neck: a male neck is about 105 to 120
/// mm across and 370 to 400 mm round, clearly narrower than the skull's
/// 151.
const NECK_HALF_WIDTH_MM: f32 = 53.0;
const NECK_HALF_DEPTH_MM: f32 = 56.0;
/// How much wider the neck is under the ears than at its middle, toward
/// the front only: the ramus and the parotid glands, not the nape.
const NECK_UPPER_WIDENING_MM: f32 = 8.0;
/// How far the neck widens toward the shoulders at the cut (trapezius),
/// across and front to back, mm.
const TRAPEZIUS_FLARE_MM: Vec2 = Vec2::new(16.0, 6.0);
/// The nape's hollow between the two columns of the neck's extensors:
/// depth and half-width, mm.
const NAPE_HOLLOW_DEPTH_MM: f32 = 3.0;
const NAPE_HOLLOW_HALF_WIDTH_MM: f32 = 9.0;

/// The neck with its muscles: a leaning elliptic column that flares toward
/// its base (trapezius), the sternocleidomastoids from behind the ears
/// toward the top of the breastbone (ending above the cut, which would
/// otherwise show their rounded ends as lumps), and the larynx.
fn neck(p: Vec3, s: Vec3) -> f32 {
    let axis_z = NECK_TOP_Z_MM + (p.y - NECK_TOP_Y_MM) * NECK_LEAN;
    let flare = smoothstep(-140.0, -195.0, p.y);
    // Under the ears the neck is at its widest above the shoulders: the
    // jaw's ramus, the parotid glands and the muscles' origins fill it out
    // to meet the jaw without a step.
    let upper = smoothstep(-120.0, -70.0, p.y) * smoothstep(-45.0, 0.0, p.z - axis_z);
    let radii = Vec2::new(
        NECK_HALF_WIDTH_MM + TRAPEZIUS_FLARE_MM.x * flare + NECK_UPPER_WIDENING_MM * upper,
        NECK_HALF_DEPTH_MM + TRAPEZIUS_FLARE_MM.y * flare,
    );
    let q = Vec2::new(p.x / radii.x, (p.z - axis_z) / radii.y);
    let side = (q.length() - 1.0) * radii.min_element();
    let bottom = NECK_BOTTOM_Y_MM - p.y;
    let top = p.y + 10.0; // the column ends inside the skull
    let mut d = -smin(smin(-side, -bottom, 12.0), -top, 12.0);
    // The nape's hollow, from under the occiput down the back of the neck.
    let nape = smoothstep(-60.0, -80.0, p.y)
        * smoothstep(-170.0, -130.0, p.y)
        * smoothstep(-20.0, -45.0, p.z - axis_z);
    d += NAPE_HOLLOW_DEPTH_MM * nape * (-(p.x / NAPE_HOLLOW_HALF_WIDTH_MM).powi(2)).exp();
    d = smin(
        d,
        cone_capsule(
            s,
            Vec3::new(50.0, -42.0, -28.0),
            Vec3::new(16.0, -172.0, 30.0),
            10.0,
            6.0,
        ),
        16.0,
    );
    smin(
        d,
        ellipsoid(p, Vec3::new(0.0, -136.0, 31.0), Vec3::new(8.0, 11.0, 6.0)),
        10.0,
    )
}

/// The depth (z) of the face's midline profile at height `y`, the nose
/// and lips aside: the textures place their regions from it.
pub fn face_front_z(y: f32) -> f32 {
    midline_z(&SHAPE, y)
}

/// How far inside the lips' vermilion `p` is: below 1 inside, growing
/// outward. The colour map paints the lips from this.
pub fn lip_radius(p: Vec3) -> f32 {
    let k = &SHAPE;
    let x = p.x.abs();
    let (mouth, upper, lower) = lip_lines(k, x);
    let v = if p.y > mouth {
        (p.y - mouth) / (upper - mouth).max(0.3)
    } else {
        (mouth - p.y) / (mouth - lower).max(0.3)
    };
    v.max(x / k.mouth_half_width)
}

/// Signed distance to the head and neck in mm, negative inside (a bound,
/// not exact away from the surface).
pub fn head_sdf(p: Vec3) -> f32 {
    sdf(&SHAPE, p)
}

/// [`head_sdf`] of the form `k`.
fn sdf(k: &Shape, p: Vec3) -> f32 {
    let s = sym(p);
    let skull = cranium(p, s);
    let face = face(k, p, s);
    // The face flows into the braincase widely at the temples.
    let d = smin(skull, face, 16.0);
    // The neck joins the jaw at the front without a shelf, and the skull
    // at the back tightly enough that the occiput stands out over the
    // nape.
    let blend = 18.0 - 6.0 * smoothstep(10.0, -50.0, p.z);
    smin(d, neck(p, s), blend)
}

/// How far from `origin` a ray in `dir` (unit) leaves the head: the first
/// crossing from inside to outside, found by conservative stepping and
/// then bisection.
pub fn first_exit(origin: Vec3, dir: Vec3) -> f32 {
    // The bounds can overestimate distance by this factor or so.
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

/// Gradient of [`sdf`] by central differences.
pub fn gradient(k: &Shape, p: Vec3) -> Vec3 {
    const H_MM: f32 = 0.05;
    let d = |o: Vec3| sdf(k, p + o) - sdf(k, p - o);
    Vec3::new(d(Vec3::X * H_MM), d(Vec3::Y * H_MM), d(Vec3::Z * H_MM)) / (2.0 * H_MM)
}

/// The nearest point of the surface to `p`, by Newton steps along the
/// gradient (enough for points within a few mm of it). The gradient is
/// taken once, as it barely turns over the few mm moved, and a step is
/// never more than twice the distance bound: in the narrow pockets of the
/// nostrils and the lid and mouth lines the blends' gradients nearly
/// cancel, and a plain Newton step there would fly off.
pub fn project(mut p: Vec3) -> Vec3 {
    const STEPS: usize = 3;
    const MIN_GRADIENT: f32 = 0.5;
    let g = gradient(&SHAPE, p);
    let length = g.length().max(1e-6);
    let step = g / (length * length.max(MIN_GRADIENT));
    for _ in 0..STEPS {
        p -= step * head_sdf(p);
    }
    p
}
