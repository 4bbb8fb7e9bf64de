//! The diffusion part of `skin-sample accuracy` (docs/ACCURACY.md,
//! "Diffusion"): every real-time technique's final image against the
//! brute-force reference (src/shading/diffusion.rs), as RMSE, max LSB and a heat
//! map per pose. Plain Rust; the drawing is src/tools/accuracy/diffusion_gpu.rs.

use std::fmt::Write as _;
use std::path::Path;

use glam::Vec3;

use crate::assets::HeadAssets;
use crate::scene::camera::OrbitCamera;
use crate::scene::light::Light;
use crate::scene::shadow::LightView;
use crate::shading::diffusion::{self, SurfaceTexels};
use crate::shading::occlusion::DepthMap;
use crate::shading::occlusion::Occluders;
use crate::shading::technique::{Look, Specular, Technique};
use crate::tools::accuracy::diffusion_gpu::{Outcome, Pose, Request, Shot};
use crate::util::compare::{self, heat_map, Diff};
use crate::util::png::{self, Existing, Picture, Rows};

/// The reference's texture size: the full run, and `--quick` (CI).
pub const MAP_SIZE: u32 = diffusion::REFERENCE_SIZE;
pub const MAP_SIZE_QUICK: u32 = 256;
/// The frame's size: full and `--quick`.
pub const FRAME_SIZE: (u32, u32) = (640, 640);
pub const FRAME_SIZE_QUICK: (u32, u32) = (256, 256);
/// Each frame is drawn this many times larger in each direction and
/// resolved to its size by the mean of each block (util/compare.rs
/// resolve): a pixel is compared as the mean over its area. At one sample
/// a pixel, the two sides sample the normal map's relief differently (the
/// reference E at texel centres, filtered bilinearly; the GPU E at each
/// pixel centre from the mipmapped normal map), and that aliasing, not
/// diffusion, held much of the floor (docs/ACCURACY.md).
pub const SUPERSAMPLE: u32 = 2;

/// The poses compared: name, camera (yaw, pitch, distance mm), light
/// (azimuth, elevation, distance mm). A close-up lit from the side, where
/// the terminator crosses the face and diffusion shows most; and the
/// render tests' three-quarter view.
pub const POSES: [(&str, [f32; 3], [f32; 3]); 2] = [
    ("side_lit_closeup", [0.0, 0.0, 330.0], [1.57, 0.0, 400.0]),
    ("three_quarter", [0.45, 0.1, 560.0], [0.8, 0.5, 450.0]),
];

/// The settings every shot shares: the reference models neither
/// translucency nor tone mapping, so both are off; the specular is the
/// same lobe in every shot, so differences are the diffusion's.
pub fn compared_technique() -> Technique {
    Technique {
        translucency: false,
        hdr: false,
        specular: Specular::BlinnPhong,
        ..Technique::default()
    }
}

/// How the reference decides where the light is hidden, in the order of
/// each pose's maps. The share of the diffusion's effect is scored against
/// the first: with the same shadow on both sides, what the comparison
/// measures is the diffusion alone (a technique that diffused perfectly
/// would score 100 %). The second scores the depth map's resolution,
/// filter and bias as well, which no diffusion can make up for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Visibility {
    /// The light's depth map and its 2 x 2 filter, mirrored on the CPU
    /// (src/shading/occlusion/depth_map.rs).
    DepthMap,
    /// A ray from each sample to the light, cast against the mesh
    /// (src/shading/occlusion/ray_cast.rs).
    RayCast,
}

impl Visibility {
    pub const ALL: [Visibility; 2] = [Visibility::DepthMap, Visibility::RayCast];

    pub fn name(self) -> &'static str {
        match self {
            Visibility::DepthMap => "depth map",
            Visibility::RayCast => "ray cast",
        }
    }

    /// The reference shot's name.
    fn shot_name(self) -> String {
        match self {
            Visibility::DepthMap => REFERENCE.to_string(),
            v => format!("{REFERENCE}, {}", v.name()),
        }
    }
}

/// The reference shots' name.
const REFERENCE: &str = "reference";

/// The reference drawn without its diffusion: the depth-map-shadowed E of
/// the same texels, through the same texture and pass. No diffusion drawn
/// per pixel differs from it only by how each side samples the surface
/// (E at texel centres, filtered bilinearly, against E at every pixel from
/// the filtered normal map): the comparison's floor, which a technique's
/// error carries too.
pub const UNDIFFUSED: &str = "reference, not diffused";
/// The floor rows' reference name.
pub const FLOOR: &str = "not diffused";
/// Where the undiffused map sits among each pose's maps: after one per
/// [`Visibility`].
const UNDIFFUSED_MAP: usize = Visibility::ALL.len();

/// The shots, by name, in the order of the report: the references first,
/// one per [`Visibility`], then the undiffused one.
pub fn shots() -> Vec<(String, Shot)> {
    let t = compared_technique();
    let mut out: Vec<(String, Shot)> = Visibility::ALL
        .iter()
        .enumerate()
        .map(|(k, v)| (v.shot_name(), Shot::Reference(t, k)))
        .collect();
    out.extend([
        (UNDIFFUSED.to_string(), Shot::Reference(t, UNDIFFUSED_MAP)),
        (NO_DIFFUSION.to_string(), Shot::Local(t)),
        ("paper".to_string(), Shot::Look(Look::Paper, t)),
        ("corrected".to_string(), Shot::Look(Look::Corrected, t)),
        (
            "preintegrated".to_string(),
            Shot::Look(Look::PreIntegrated, t),
        ),
    ]);
    // Translucency is not in the reference: this row says how much light it
    // adds at these poses (lit from the front: little).
    let translucent = Technique {
        translucency: true,
        ..t
    };
    out.push((
        "preintegrated + translucency".to_string(),
        Shot::Look(Look::PreIntegrated, translucent),
    ));
    for n in crate::shading::technique::SSS_SAMPLE_COUNTS {
        let t = Technique {
            sss_samples: n,
            ..t
        };
        out.push((format!("sss {n}"), Shot::Look(Look::ScreenSpace, t)));
    }
    out.push(("tsd".to_string(), Shot::Look(Look::TextureSpace, t)));
    out
}

fn camera(c: [f32; 3]) -> OrbitCamera {
    let mut cam = OrbitCamera {
        target: Vec3::ZERO,
        yaw: 0.0,
        pitch: 0.0,
        distance: c[2],
    };
    cam.orbit(c[0], c[1]);
    cam.zoom(1.0);
    cam
}

fn light(l: [f32; 3]) -> Vec3 {
    let mut light = Light {
        azimuth: 0.0,
        elevation: 0.0,
        distance: l[2],
        orbiting: false,
    };
    light.turn(l[0], l[1]);
    light.push(1.0);
    light.position()
}

/// One technique's error against the reference over the head's pixels.
#[derive(Clone, Debug, PartialEq)]
pub struct Row {
    pub pose: &'static str,
    /// The reference's visibility ([`Visibility::name`]), or [`FLOOR`]:
    /// no diffusion against the undiffused reference.
    pub reference: &'static str,
    pub technique: String,
    pub rmse_lsb: f64,
    pub max_lsb: u8,
    pub over_2_lsb_percent: f64,
    /// Pixels more than [`LARGE_ERROR_LSB`] off, and their part of the
    /// squared error: how much of the RMSE a few pixels hold.
    pub over_4_lsb_percent: f64,
    pub squared_error_over_4_lsb_percent: f64,
    /// The share of the diffusion's effect the technique captures:
    /// 1 - RMSE(technique) / RMSE(no diffusion), as a percentage (the
    /// reference's own row, and a pose where no diffusion is exact, have
    /// none).
    pub share_percent: Option<f64>,
    /// The RMSE and the share of the same frames before the 8-bit target
    /// rounds them (None where the GPU wrote none): rounding two images
    /// that differ by a fraction of a step makes whole-step errors of a
    /// fraction of their pixels, an error that is the display's, not the
    /// diffusion's.
    pub rmse_unrounded_lsb: Option<f64>,
    pub share_unrounded_percent: Option<f64>,
    /// The unrounded RMSE per channel: where the error is.
    pub rmse_unrounded_rgb: Option<[f64; 3]>,
    /// How far the unrounded frame, rounded, is from the 8-bit one, LSB
    /// (the two are drawn by the app's renderer in two dialects).
    pub rounding_lsb: Option<u8>,
}

/// The row name of the shot without diffusion that [`Row::share_percent`]
/// divides by.
pub const NO_DIFFUSION: &str = "none (local)";

/// Fills in [`Row::share_percent`] and [`Row::share_unrounded_percent`]
/// for each pose and reference from its no-diffusion row.
fn fill_shares(rows: &mut [Row]) {
    type Base = (&'static str, &'static str, f64, Option<f64>);
    let none: Vec<Base> = rows
        .iter()
        .filter(|r| r.technique == NO_DIFFUSION && r.reference != FLOOR)
        .map(|r| (r.pose, r.reference, r.rmse_lsb, r.rmse_unrounded_lsb))
        .collect();
    let share =
        |base: Option<f64>, rmse: f64| base.filter(|&b| b > 0.0).map(|b| 100.0 * (1.0 - rmse / b));
    for r in rows.iter_mut().filter(|r| r.reference != FLOOR) {
        let base = none
            .iter()
            .find(|(p, v, ..)| *p == r.pose && *v == r.reference);
        r.share_percent = share(base.map(|n| n.2), r.rmse_lsb);
        r.share_unrounded_percent = r
            .rmse_unrounded_lsb
            .and_then(|rmse| share(base.and_then(|n| n.3), rmse));
    }
}

/// Per pose, the comparison's floor against what it scores: no diffusion
/// against the undiffused reference and against the depth-map reference,
/// and the share a technique would have if the floor were its only error,
/// 1 - floor / RMSE(no diffusion): 8-bit, then unrounded where drawn.
pub fn floor_lines(rows: &[Row]) -> Vec<String> {
    let find = |pose: &str, reference: &str| {
        rows.iter()
            .find(|r| r.pose == pose && r.reference == reference && r.technique == NO_DIFFUSION)
    };
    let poses = rows.iter().filter(|r| r.reference == FLOOR);
    poses
        .filter_map(|floor| {
            let none = find(floor.pose, Visibility::DepthMap.name())?;
            let left = |f: f64, n: f64| 100.0 * (1.0 - f / n);
            let unrounded = match (floor.rmse_unrounded_lsb, none.rmse_unrounded_lsb) {
                (Some(f), Some(n)) if n > 0.0 => {
                    format!(" (unrounded {f:.2} against {n:.2}: {:.0} %)", left(f, n))
                }
                _ => String::new(),
            };
            (none.rmse_lsb > 0.0).then(|| {
                format!(
                    "diffusion, {}: the comparison's floor: no diffusion is {:.2} LSB from the \
                     reference drawn without diffusion, {:.2} from the reference; a technique \
                     whose only error were the floor would capture {:.0} %{unrounded}",
                    floor.pose,
                    floor.rmse_lsb,
                    none.rmse_lsb,
                    left(floor.rmse_lsb, none.rmse_lsb)
                )
            })
        })
        .collect()
}

/// Pixels that are not the background in the reference: the head.
pub fn head_mask(rgba: &[u8]) -> Vec<bool> {
    compare::not_background(rgba, crate::scene::background_rgb8(), 1)
}

fn file_name(s: &str) -> String {
    // Each run of characters that are not letters or digits becomes one _.
    let mut out = String::new();
    for c in s.chars() {
        if c.is_ascii_alphanumeric() {
            out.push(c);
        } else if !out.ends_with('_') {
            out.push('_');
        }
    }
    out
}

/// The diffusion check's GPU request and what the report needs of it.
pub struct Prepared {
    pub request: Request,
    /// Per pose, the CPU's depth map (src/shading/occlusion/depth_map.rs), to hold
    /// against the GPU's.
    pub depth_maps: Vec<Option<DepthMap>>,
    pub shot_names: Vec<String>,
    pub map_size: u32,
    pub reference_s: f64,
}

/// Builds the brute-force reference for each pose (the CPU part).
pub fn prepare(head: &HeadAssets, quick: bool) -> Prepared {
    let size = if quick { MAP_SIZE_QUICK } else { MAP_SIZE };
    let (w, h) = if quick { FRAME_SIZE_QUICK } else { FRAME_SIZE };
    let start = std::time::Instant::now();
    let texels = SurfaceTexels::new(head, size);
    let occluders = Occluders::new(&head.mesh);
    let intensity = compared_technique().light_intensity;
    let depth_maps: Vec<Option<DepthMap>> = POSES
        .iter()
        .map(|(_, _, l)| DepthMap::new(&head.mesh, light(*l)))
        .collect();
    let poses: Vec<Pose> = POSES
        .iter()
        .zip(&depth_maps)
        .map(|((_, c, l), depth_map)| {
            let light = light(*l);
            let lit = diffusion::irradiance(&texels, light, [intensity; 3]);
            // E as each reference shadows it, one per Visibility.
            let shadowed = Visibility::ALL.map(|v| {
                let mut e = lit.clone();
                match v {
                    // No depth map (a light at or inside the head's
                    // sphere): the real-time looks cast no shadow either.
                    Visibility::DepthMap => {
                        if let Some(map) = depth_map {
                            diffusion::shadow_mapped(&texels, map, &mut e);
                        }
                    }
                    Visibility::RayCast => diffusion::shadow(&texels, &occluders, light, &mut e),
                }
                e
            });
            let mut maps: Vec<Vec<[f32; 3]>> = shadowed
                .iter()
                .map(|e| diffusion::to_texture(&texels, &diffusion::diffuse(&texels, e)))
                .collect();
            let depth_mapped = Visibility::ALL
                .iter()
                .position(|v| *v == Visibility::DepthMap);
            if let Some(k) = depth_mapped {
                maps.push(diffusion::to_texture(&texels, &shadowed[k]));
            }
            Pose {
                camera: camera(*c),
                light,
                maps,
                map_size: size,
            }
        })
        .collect();
    let shots = shots();
    Prepared {
        request: Request {
            head: head.clone(),
            poses,
            shots: shots.iter().map(|s| s.1).collect(),
            width: w * SUPERSAMPLE,
            height: h * SUPERSAMPLE,
        },
        shot_names: shots.into_iter().map(|s| s.0).collect(),
        depth_maps,
        map_size: size,
        reference_s: start.elapsed().as_secs_f64(),
    }
}

/// Compares every shot with the reference, writes the images, heat maps
/// and `diffusion.csv` into `out`, prints the table, returns the rows.
pub fn report(p: &Prepared, outcome: &Outcome, out: &Path) -> Result<Vec<Row>, String> {
    let (drawn_w, drawn_h) = (p.request.width, p.request.height);
    let (w, h) = (drawn_w / SUPERSAMPLE, drawn_h / SUPERSAMPLE);
    let resolved: Vec<Vec<Vec<u8>>> = outcome
        .images
        .iter()
        .map(|pose| {
            let each = |img: &Vec<u8>| compare::resolve_rgba8(img, drawn_w, drawn_h, SUPERSAMPLE);
            pose.iter().map(each).collect()
        })
        .collect();
    let resolved_unrounded: Vec<Vec<Vec<[f32; 3]>>> = outcome
        .unrounded
        .iter()
        .map(|pose| {
            let each =
                |img: &Vec<[f32; 3]>| compare::resolve_rgb(img, drawn_w, drawn_h, SUPERSAMPLE);
            pose.iter().map(each).collect()
        })
        .collect();
    println!(
        "diffusion: brute-force reference at {}² texels, {} poses, in {:.1} s; \
         frames {w}x{h} ({drawn_w}x{drawn_h} resolved) on {}{}",
        p.map_size,
        POSES.len(),
        p.reference_s,
        outcome.renderer,
        if outcome.float_targets {
            ""
        } else {
            " (no float targets: sss ran as preintegrated)"
        }
    );
    depth_map_agreement(p, outcome, out)?;
    let mut rows = Vec::new();
    // The shots after the references (the undiffused one included) are the
    // techniques.
    let references = Visibility::ALL.len() + 1;
    let index = |name: &str| p.shot_names.iter().position(|n| n == name);
    let (Some(undiffused), Some(none)) = (index(UNDIFFUSED), index(NO_DIFFUSION)) else {
        return Err("diffusion: no undiffused reference or no-diffusion shot".to_string());
    };
    // What each reference is compared with: (reference shot, its name, the
    // heat maps' prefix, the shots held against it).
    let techniques: Vec<usize> = (references..p.shot_names.len()).collect();
    let mut comparisons: Vec<(usize, &'static str, String, Vec<usize>)> = Visibility::ALL
        .iter()
        .enumerate()
        .map(|(i, v)| {
            let prefix = match v {
                Visibility::DepthMap => String::new(),
                v => format!("{}_", file_name(v.name())),
            };
            (i, v.name(), prefix, techniques.clone())
        })
        .collect();
    comparisons.push((
        undiffused,
        FLOOR,
        format!("{}_", file_name(FLOOR)),
        vec![none],
    ));
    for (k, ((pose, _, _), images)) in POSES.iter().zip(&resolved).enumerate() {
        let unrounded = resolved_unrounded.get(k);
        for (name, img) in p.shot_names.iter().zip(images) {
            // The run's own out folder: a later run replaces its images.
            let shot = Picture::rgba(w, h, Rows::TopDown, img);
            let path = out.join(format!("diffusion_{pose}_{}.png", file_name(name)));
            png::write(&path, &shot, Existing::Replace)?;
        }
        for (i, against, prefix, shots) in &comparisons {
            let reference = &images[*i];
            let mask = head_mask(reference);
            let unrounded_reference = unrounded.map(|u| &u[*i]);
            let drawn_mask = head_mask(&outcome.images[k][*i]);
            for &s in shots {
                let (name, img) = (&p.shot_names[s], &images[s]);
                let diff = Diff::of(reference, img, 4, Some(&mask));
                let unrounded_rmse = unrounded
                    .zip(unrounded_reference)
                    .map(|(u, r)| compare::rmse_unrounded(r, &u[s], &mask));
                // How far the two dialects draw apart: on the frames as drawn.
                let rounding_lsb = outcome.unrounded.get(k).map(|u| {
                    let drawn = &outcome.images[k][s];
                    rounding_disagreement(&u[s], drawn, &drawn_mask)
                });
                let err: Vec<f64> = diff.worst.iter().map(|&e| e as f64).collect();
                let heat = heat_map(w, h, &err, &mask);
                let heat = Picture::rgba(w, h, Rows::TopDown, &heat);
                let path = out.join(format!(
                    "heat_diffusion_{pose}_{prefix}{}.png",
                    file_name(name)
                ));
                png::write(&path, &heat, Existing::Replace)?;
                rows.push(Row {
                    pose,
                    reference: against,
                    technique: name.clone(),
                    rmse_lsb: diff.rmse(),
                    max_lsb: diff.max,
                    over_2_lsb_percent: 100.0 * diff.share_over(2),
                    over_4_lsb_percent: 100.0 * diff.share_over(LARGE_ERROR_LSB),
                    squared_error_over_4_lsb_percent: 100.0
                        * diff.squared_share_over(reference, img, 4, LARGE_ERROR_LSB),
                    share_percent: None,
                    rmse_unrounded_lsb: unrounded_rmse.map(|r| r.all),
                    share_unrounded_percent: None,
                    rmse_unrounded_rgb: unrounded_rmse.map(|r| r.rgb),
                    rounding_lsb,
                });
            }
        }
    }
    if let Some(lsb) = rows.iter().filter_map(|r| r.rounding_lsb).max() {
        println!(
            "diffusion: the unrounded frames (the same looks drawn in the float-output \
             dialect), rounded, are within {lsb} LSB of the 8-bit frames"
        );
    }
    fill_shares(&mut rows);
    let mut csv = String::from(
        "pose,reference,technique,rmse_lsb,max_lsb,over_2_lsb_percent,over_4_lsb_percent,\
         squared_error_over_4_lsb_percent,share_percent,rmse_unrounded_lsb,\
         share_unrounded_percent,rmse_unrounded_red,rmse_unrounded_green,rmse_unrounded_blue,\
         rounding_lsb\n",
    );
    let opt = |x: Option<f64>, digits: usize| x.map_or(String::new(), |x| format!("{x:.digits$}"));
    for r in &rows {
        let share = opt(r.share_percent, 1);
        let _ = writeln!(
            csv,
            "{},{},{},{:.3},{},{:.3},{:.3},{:.1},{share},{},{},{},{}",
            r.pose,
            r.reference,
            r.technique,
            r.rmse_lsb,
            r.max_lsb,
            r.over_2_lsb_percent,
            r.over_4_lsb_percent,
            r.squared_error_over_4_lsb_percent,
            opt(r.rmse_unrounded_lsb, 3),
            opt(r.share_unrounded_percent, 1),
            match r.rmse_unrounded_rgb {
                Some([red, green, blue]) => format!("{red:.3},{green:.3},{blue:.3}"),
                None => ",,".to_string(),
            },
            r.rounding_lsb.map_or(String::new(), |l| l.to_string())
        );
    }
    std::fs::write(out.join("diffusion.csv"), csv)
        .map_err(|e| format!("{}: {e}", out.display()))?;
    print!("{}", table(&rows));
    for line in floor_lines(&rows) {
        println!("{line}");
    }
    Ok(rows)
}

/// The largest difference, in LSB, between an unrounded frame rounded to
/// 8 bits and the 8-bit frame of the same shot, over the head: how far the
/// two dialects' renderers draw apart.
fn rounding_disagreement(unrounded: &[[f32; 3]], rgba: &[u8], mask: &[bool]) -> u8 {
    let pixels = unrounded.iter().zip(rgba.chunks_exact(4)).zip(mask);
    pixels
        .filter(|(_, &m)| m)
        .flat_map(|((u, p), _)| (0..3).map(move |c| ((255.0 * u[c]).round() as u8).abs_diff(p[c])))
        .max()
        .unwrap_or(0)
}

/// A pixel this many LSB off in some channel is a large error.
pub const LARGE_ERROR_LSB: u8 = 4;

/// One step of the 16-bit depth target: two roundings of the same depth
/// can differ by it.
pub const DEPTH_MAP_STEP: f32 = 1.0 / 65535.0;

/// How far the CPU's depth map is from the GPU's.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct MapAgreement {
    pub texels: usize,
    /// Texels where one has a surface and the other none.
    pub coverage_differs: usize,
    /// Texels where both have one, their depths more than a
    /// [`DEPTH_MAP_STEP`] apart.
    pub farther_than_a_step: usize,
    /// The largest difference where both have a surface, in mm of the
    /// light's view depth.
    pub max_mm: f32,
}

/// Compares two depth maps of `view` texel by texel (window depths; 1:
/// no surface).
pub fn compare_depth_maps(cpu: &[f32], gpu: &[f32], view: &LightView) -> MapAgreement {
    let mut a = MapAgreement {
        texels: cpu.len().min(gpu.len()),
        ..MapAgreement::default()
    };
    // Half a step of slack for the f32 sums that round to a step.
    let apart = 1.5 * DEPTH_MAP_STEP;
    for (&c, &g) in cpu.iter().zip(gpu) {
        match (c < 1.0, g < 1.0) {
            (true, true) => {
                let mm = (view.view_depth_mm(c) - view.view_depth_mm(g)).abs();
                a.max_mm = a.max_mm.max(mm);
                if (c - g).abs() > apart {
                    a.farther_than_a_step += 1;
                }
            }
            (false, false) => {}
            _ => a.coverage_differs += 1,
        }
    }
    a
}

/// Prints and writes (`depth_map.csv`) how the reference's CPU depth map
/// agrees with the one the GPU drew for the same light.
fn depth_map_agreement(p: &Prepared, outcome: &Outcome, out: &Path) -> Result<(), String> {
    let mut csv = String::from("pose,texels,coverage_differs,farther_than_a_step,max_mm\n");
    for (((pose, _, _), cpu), gpu) in POSES.iter().zip(&p.depth_maps).zip(&outcome.depth_maps) {
        let (Some(cpu), Some(gpu)) = (cpu, gpu) else {
            println!("depth map, {pose}: not drawn on one side; not compared");
            continue;
        };
        let a = compare_depth_maps(cpu.depth(), gpu, cpu.view());
        let percent = |n: usize| 100.0 * n as f64 / a.texels.max(1) as f64;
        println!(
            "depth map, {pose}: the CPU's against the GPU's over {} texels: coverage differs \
             at {} ({:.3} %), depth by more than a 16-bit step at {} ({:.3} %), \
             at most {:.4} mm",
            a.texels,
            a.coverage_differs,
            percent(a.coverage_differs),
            a.farther_than_a_step,
            percent(a.farther_than_a_step),
            a.max_mm
        );
        let _ = writeln!(
            csv,
            "{pose},{},{},{},{:.5}",
            a.texels, a.coverage_differs, a.farther_than_a_step, a.max_mm
        );
    }
    std::fs::write(out.join("depth_map.csv"), csv).map_err(|e| format!("{}: {e}", out.display()))
}

/// The rows as a Markdown table.
pub fn table(rows: &[Row]) -> String {
    let mut s = String::from(
        "| pose | reference's shadow | technique | RMSE (LSB) | max (LSB) | pixels over 2 LSB | share of diffusion | unrounded: RMSE, share |\n\
         |---|---|---|---|---|---|---|---|\n",
    );
    let percent = |x: Option<f64>| x.map_or("-".to_string(), |s| format!("{s:.0}%"));
    for r in rows {
        let unrounded = match r.rmse_unrounded_lsb {
            Some(rmse) => format!("{rmse:.2}, {}", percent(r.share_unrounded_percent)),
            None => "-".to_string(),
        };
        let _ = writeln!(
            s,
            "| {} | {} | {} | {:.2} | {} | {:.2}% | {} | {unrounded} |",
            r.pose,
            r.reference,
            r.technique,
            r.rmse_lsb,
            r.max_lsb,
            r.over_2_lsb_percent,
            percent(r.share_percent)
        );
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_references_come_first_and_every_sss_count_is_shot() {
        let s = shots();
        for (k, v) in Visibility::ALL.iter().enumerate() {
            assert!(matches!(s[k].1, Shot::Reference(_, i) if i == k), "{v:?}");
        }
        assert_eq!(s[0].0, "reference");
        assert_eq!(file_name(&s[1].0), "reference_ray_cast");
        let undiffused = Visibility::ALL.len();
        assert_eq!(s[undiffused].0, UNDIFFUSED);
        assert!(matches!(
            s[undiffused].1,
            Shot::Reference(_, UNDIFFUSED_MAP)
        ));
        assert!(!matches!(s[undiffused + 1].1, Shot::Reference(..)));
        for n in crate::shading::technique::SSS_SAMPLE_COUNTS {
            assert!(s.iter().any(|(name, _)| *name == format!("sss {n}")));
        }
        assert_eq!(file_name("sss 17"), "sss_17");
        assert_eq!(file_name(NO_DIFFUSION), "none_local_");
        assert!(s.iter().any(|(name, _)| name == "tsd"));
        assert_eq!(
            file_name("preintegrated + translucency"),
            "preintegrated_translucency"
        );
    }

    #[test]
    fn depth_maps_agree_where_coverage_matches_and_depths_are_a_step_apart() {
        let view = crate::scene::shadow::LightView {
            view_proj: glam::Mat4::IDENTITY,
            near_mm: 300.0,
            far_mm: 600.0,
        };
        let s = DEPTH_MAP_STEP;
        let cpu = [1.0, 0.5, 0.5, 0.5, 1.0];
        let gpu = [1.0, 0.5 + s, 0.5 + 3.0 * s, 1.0, 0.25];
        let a = compare_depth_maps(&cpu, &gpu, &view);
        assert_eq!(a.texels, 5);
        assert_eq!(a.coverage_differs, 2);
        assert_eq!(a.farther_than_a_step, 1);
        let mm = view.view_depth_mm(0.5 + 3.0 * s) - view.view_depth_mm(0.5);
        assert!((a.max_mm - mm).abs() < 1e-4, "{} {mm}", a.max_mm);
    }

    /// A row of `rmse_lsb` (unrounded: half of it) and nothing else.
    fn scored(pose: &'static str, reference: &'static str, technique: &str, rmse_lsb: f64) -> Row {
        Row {
            pose,
            reference,
            technique: technique.to_string(),
            rmse_lsb,
            max_lsb: 0,
            over_2_lsb_percent: 0.0,
            over_4_lsb_percent: 0.0,
            squared_error_over_4_lsb_percent: 0.0,
            share_percent: None,
            rmse_unrounded_lsb: Some(rmse_lsb / 2.0),
            share_unrounded_percent: None,
            rmse_unrounded_rgb: None,
            rounding_lsb: None,
        }
    }

    #[test]
    fn the_share_is_one_minus_the_rmse_ratio_per_pose_and_reference() {
        let row = |pose, technique: &str, rmse_lsb| scored(pose, "depth map", technique, rmse_lsb);
        let mut rows = vec![
            row("a", NO_DIFFUSION, 2.0),
            row("a", "sss 17", 0.5),
            row("b", NO_DIFFUSION, 0.0),
            row("b", "sss 17", 0.5),
            Row {
                reference: "ray cast",
                ..row("a", NO_DIFFUSION, 1.0)
            },
            Row {
                reference: "ray cast",
                ..row("a", "sss 17", 0.5)
            },
        ];
        fill_shares(&mut rows);
        assert_eq!(rows[0].share_percent, Some(0.0));
        assert_eq!(rows[1].share_percent, Some(75.0));
        assert_eq!(rows[3].share_percent, None);
        assert_eq!(rows[5].share_percent, Some(50.0));
        assert_eq!(rows[1].share_unrounded_percent, Some(75.0));
        assert_eq!(rows[3].share_unrounded_percent, None);
        rows[1].rmse_unrounded_lsb = None;
        fill_shares(&mut rows);
        assert_eq!(rows[1].share_unrounded_percent, None);
        assert_eq!(rows[1].share_percent, Some(75.0));
    }

    #[test]
    fn the_floor_has_no_share_and_says_what_it_leaves_of_one() {
        let row = |reference, rmse_lsb| scored("a", reference, NO_DIFFUSION, rmse_lsb);
        let mut rows = vec![row(Visibility::DepthMap.name(), 2.0), row(FLOOR, 0.5)];
        fill_shares(&mut rows);
        assert_eq!(rows[0].share_percent, Some(0.0));
        assert_eq!(rows[1].share_percent, None);
        assert_eq!(rows[1].share_unrounded_percent, None);
        let lines = floor_lines(&rows);
        assert_eq!(lines.len(), 1);
        assert!(lines[0].contains("0.50 LSB"), "{}", lines[0]);
        assert!(lines[0].contains("capture 75 %"), "{}", lines[0]);
        assert!(
            lines[0].contains("unrounded 0.25 against 1.00: 75 %"),
            "{}",
            lines[0]
        );
        // A pose where no diffusion is exact has nothing to divide by.
        rows[0].rmse_lsb = 0.0;
        assert!(floor_lines(&rows).is_empty());
    }

    #[test]
    fn the_rounding_disagreement_is_the_largest_step_over_the_head() {
        let unrounded = [[0.5, 0.2, 1.0], [0.0, 0.0, 0.0]];
        let rgba = [128, 51, 253, 255, 40, 40, 40, 255];
        // 0.5 rounds to 128 and 0.2 to 51; 1.0 is 255, two off; the second
        // pixel is not compared.
        assert_eq!(rounding_disagreement(&unrounded, &rgba, &[true, false]), 2);
    }
}
