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
use crate::shading::diffusion::{self, SurfaceTexels};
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

/// The shots, by name, in the order of the report: the reference first.
pub fn shots() -> Vec<(String, Shot)> {
    let t = compared_technique();
    let mut out = vec![
        ("reference".to_string(), Shot::Reference(t)),
        (NO_DIFFUSION.to_string(), Shot::Local(t)),
        ("paper".to_string(), Shot::Look(Look::Paper, t)),
        ("corrected".to_string(), Shot::Look(Look::Corrected, t)),
        (
            "preintegrated".to_string(),
            Shot::Look(Look::PreIntegrated, t),
        ),
    ];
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
    pub technique: String,
    pub rmse_lsb: f64,
    pub max_lsb: u8,
    pub over_2_lsb_percent: f64,
    /// The share of the diffusion's effect the technique captures:
    /// 1 - RMSE(technique) / RMSE(no diffusion), as a percentage (the
    /// reference's own row, and a pose where no diffusion is exact, have
    /// none).
    pub share_percent: Option<f64>,
}

/// The row name of the shot without diffusion that [`Row::share_percent`]
/// divides by.
pub const NO_DIFFUSION: &str = "none (local)";

/// Fills in [`Row::share_percent`] for each pose from its no-diffusion row.
fn fill_shares(rows: &mut [Row]) {
    let none: Vec<(&'static str, f64)> = rows
        .iter()
        .filter(|r| r.technique == NO_DIFFUSION)
        .map(|r| (r.pose, r.rmse_lsb))
        .collect();
    for r in rows.iter_mut() {
        let base = none.iter().find(|(p, _)| *p == r.pose).map(|n| n.1);
        r.share_percent = base
            .filter(|&b| b > 0.0)
            .map(|b| 100.0 * (1.0 - r.rmse_lsb / b));
    }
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
    let poses: Vec<Pose> = POSES
        .iter()
        .map(|(_, c, l)| {
            let light = light(*l);
            let mut e = diffusion::irradiance(&texels, light, [intensity; 3]);
            diffusion::shadow(&texels, &occluders, light, &mut e);
            let d = diffusion::diffuse(&texels, &e);
            Pose {
                camera: camera(*c),
                light,
                map: diffusion::to_texture(&texels, &d),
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
            width: w,
            height: h,
        },
        shot_names: shots.into_iter().map(|s| s.0).collect(),
        map_size: size,
        reference_s: start.elapsed().as_secs_f64(),
    }
}

/// Compares every shot with the reference, writes the images, heat maps
/// and `diffusion.csv` into `out`, prints the table, returns the rows.
pub fn report(p: &Prepared, outcome: &Outcome, out: &Path) -> Result<Vec<Row>, String> {
    let (w, h) = (p.request.width, p.request.height);
    println!(
        "diffusion: brute-force reference at {}² texels, {} poses, in {:.1} s; \
         frames {w}x{h} on {}{}",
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
    let mut rows = Vec::new();
    for ((pose, _, _), images) in POSES.iter().zip(&outcome.images) {
        let reference = &images[0];
        let mask = head_mask(reference);
        for (name, img) in p.shot_names.iter().zip(images) {
            let stem = format!("diffusion_{pose}_{}", file_name(name));
            // The run's own out folder: a later run replaces its images.
            let shot = Picture::rgba(w, h, Rows::TopDown, img);
            png::write(&out.join(format!("{stem}.png")), &shot, Existing::Replace)?;
            if name == "reference" {
                continue;
            }
            let diff = Diff::of(reference, img, 4, Some(&mask));
            let err: Vec<f64> = diff.worst.iter().map(|&e| e as f64).collect();
            let heat = heat_map(w, h, &err, &mask);
            let heat = Picture::rgba(w, h, Rows::TopDown, &heat);
            png::write(
                &out.join(format!("heat_{stem}.png")),
                &heat,
                Existing::Replace,
            )?;
            rows.push(Row {
                pose,
                technique: name.clone(),
                rmse_lsb: diff.rmse(),
                max_lsb: diff.max,
                over_2_lsb_percent: 100.0 * diff.share_over(2),
                share_percent: None,
            });
        }
    }
    fill_shares(&mut rows);
    let mut csv =
        String::from("pose,technique,rmse_lsb,max_lsb,over_2_lsb_percent,share_percent\n");
    for r in &rows {
        let share = r.share_percent.map_or(String::new(), |s| format!("{s:.1}"));
        let _ = writeln!(
            csv,
            "{},{},{:.3},{},{:.3},{share}",
            r.pose, r.technique, r.rmse_lsb, r.max_lsb, r.over_2_lsb_percent
        );
    }
    std::fs::write(out.join("diffusion.csv"), csv)
        .map_err(|e| format!("{}: {e}", out.display()))?;
    print!("{}", table(&rows));
    Ok(rows)
}

/// The rows as a Markdown table.
pub fn table(rows: &[Row]) -> String {
    let mut s = String::from(
        "| pose | technique | RMSE (LSB) | max (LSB) | pixels over 2 LSB | share of diffusion |\n\
         |---|---|---|---|---|---|\n",
    );
    for r in rows {
        let share = r
            .share_percent
            .map_or("-".to_string(), |s| format!("{s:.0}%"));
        let _ = writeln!(
            s,
            "| {} | {} | {:.2} | {} | {:.2}% | {share} |",
            r.pose, r.technique, r.rmse_lsb, r.max_lsb, r.over_2_lsb_percent
        );
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_reference_comes_first_and_every_sss_count_is_shot() {
        let s = shots();
        assert!(matches!(s[0].1, Shot::Reference(_)));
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
    fn the_share_is_one_minus_the_rmse_ratio_per_pose() {
        let row = |pose, technique: &str, rmse_lsb| Row {
            pose,
            technique: technique.to_string(),
            rmse_lsb,
            max_lsb: 0,
            over_2_lsb_percent: 0.0,
            share_percent: None,
        };
        let mut rows = vec![
            row("a", NO_DIFFUSION, 2.0),
            row("a", "sss 17", 0.5),
            row("b", NO_DIFFUSION, 0.0),
            row("b", "sss 17", 0.5),
        ];
        fill_shares(&mut rows);
        assert_eq!(rows[0].share_percent, Some(0.0));
        assert_eq!(rows[1].share_percent, Some(75.0));
        assert_eq!(rows[3].share_percent, None);
    }
}
