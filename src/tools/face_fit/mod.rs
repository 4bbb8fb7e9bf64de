//! `skin-sample face-fit [FILE.obj]`: how far a head's face is from an
//! average one. The MediaPipe canonical face (an average adult face mask)
//! is fitted to the head by trimmed ICP over similarity transforms
//! (rotation, translation, one scale, started at the nose tip); the
//! distances from its 468 vertices to the head's surface, overall and by
//! region, and three proportions say how far the head's face is from the
//! average face. Method, region rules and measured table: docs/HEAD.md.
//!
//! - face.rs: the canonical face, its landmarks and regions.
//! - fit.rs: the ICP and the report.
//! - similarity.rs: Horn's closed-form similarity of two point sets.
//!
//! The closest-point queries are src/assets/mesh/closest.rs. No GL.

pub mod face;
pub mod fit;
pub mod similarity;

use std::path::{Path, PathBuf};

use glam::Vec3;

use crate::assets::default_head;
use crate::assets::import::obj;
use crate::util::args::Args;
use face::{CanonicalFace, Region};
use fit::Report;

/// Where the canonical face is, from the project root: the shared heads
/// beside the clone (README, "Heads").
pub const DEFAULT_FACE: &str = "../shared/heads/mediapipe_canonical_face/canonical_face_model.obj";

pub const USAGE: &str = "\
skin-sample face-fit: how far a head's face is from the average face

usage: skin-sample face-fit [FILE.obj] [--face CANONICAL.obj]

  FILE.obj      the head to measure (default: the built-in head); any units,
                looking toward +Z with +Y up
  --face FILE   the MediaPipe canonical face model (default:
                ../shared/heads/mediapipe_canonical_face/canonical_face_model.obj)
  -h, --help    this text

Fits the canonical face to the head (trimmed ICP: rotation, translation, one
scale) and prints the distance from its vertices to the head's surface, in
the canonical face's millimetres, and three proportions (docs/HEAD.md).
";

/// What the command line asks for.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct FaceFitArgs {
    /// None: the built-in head.
    pub head: Option<PathBuf>,
    pub face: Option<PathBuf>,
}

/// None: `--help`.
pub fn parse(args: Vec<String>) -> Result<Option<FaceFitArgs>, String> {
    let mut a = FaceFitArgs::default();
    let mut args = Args::new("face-fit", args);
    while let Some(arg) = args.next_option() {
        let name = arg.as_str();
        match name {
            "-h" | "--help" => return Ok(None),
            "--face" => a.face = Some(args.path(name)?),
            other if other.starts_with('-') => return Err(args.unknown(other)),
            path if a.head.is_none() => a.head = Some(PathBuf::from(path)),
            extra => {
                return Err(format!(
                    "face-fit: one head at a time ('{extra}' is a second; see face-fit --help)"
                ))
            }
        }
    }
    Ok(Some(a))
}

/// The head's positions and triangles: from the file, or the built-in head.
pub fn head_geometry(head: Option<&Path>) -> Result<(Vec<Vec3>, Vec<u32>), String> {
    match head {
        Some(path) => {
            let g = obj::load_geometry(path).map_err(|e| e.to_string())?;
            Ok((g.positions, g.indices))
        }
        None => {
            let m = default_head::mesh();
            let positions = m.positions.iter().map(|&p| Vec3::from_array(p)).collect();
            Ok((positions, m.indices))
        }
    }
}

/// Runs the subcommand with its own arguments; Err is one line for stderr.
pub fn main(args: Vec<String>) -> Result<(), String> {
    let Some(a) = parse(args)? else {
        print!("{USAGE}");
        return Ok(());
    };
    let face_path = a
        .face
        .clone()
        .unwrap_or_else(|| PathBuf::from(DEFAULT_FACE));
    // The default gets a pointer to --face rather than the loader's plain
    // "cannot open".
    if a.face.is_none() && !face_path.exists() {
        return Err(format!(
            "face-fit: {}: not found (give the MediaPipe canonical face with --face; docs/HEAD.md)",
            face_path.display()
        ));
    }
    let face = CanonicalFace::load(&face_path)?;
    let (positions, indices) = head_geometry(a.head.as_deref())?;
    let name = a
        .head
        .as_ref()
        .map_or("the built-in head".to_string(), |p| p.display().to_string());
    let report =
        fit::measure(&face, &positions, &indices).map_err(|e| format!("face-fit: {name}: {e}"))?;
    print!("{}", table(&name, &face, &report));
    Ok(())
}

/// The printed table: one measure a line, the head's figure and the
/// average face's.
pub fn table(name: &str, face: &CanonicalFace, r: &Report) -> String {
    let mut out = format!(
        "face fit: {name} against the MediaPipe canonical face \
         (scale {:.4} head units per mm, {} ICP steps)\n",
        r.scale, r.steps
    );
    out += "measure                          head   average face\n";
    out += &format!("inner face RMS (mm)          {:>8.2}\n", r.inner_rms_mm);
    out += &format!("inner face P90 (mm)          {:>8.2}\n", r.inner_p90_mm);
    for (region, rms) in Region::REPORTED.iter().zip(r.region_rms_mm) {
        let label = format!("{} RMS (mm)", region.name());
        out += &format!("{label:<29}{rms:>8.2}\n");
    }
    let average = face.proportions();
    for ((label, head), mean) in [
        "face height / width",
        "eyes (ex-ex) / width",
        "mouth (ch-ch) / width",
    ]
    .iter()
    .zip(r.proportions)
    .zip(average)
    {
        let off = 100.0 * (head / mean - 1.0);
        out += &format!("{label:<29}{head:>8.3}   {mean:.3} ({off:+.1} %)\n");
    }
    out
}
