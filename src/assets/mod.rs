//! The head as the renderer takes it: a mesh and its textures, all on the
//! CPU ([`HeadAssets`]), built from the embedded default head or from files
//! the user names ([`load`]).
//!
//! - import/: the file readers (OBJ and MTL, PNG and JPEG) and their limits.
//! - mesh/: the mesh type, its builder and repairs, tangents, curvature.
//! - head/: the generator of the built-in head (run by build.rs).
//! - the layers derived from a colour map, the noise texture, the texel
//!   rasteriser they share, the embedded default head and its export as
//!   OBJ, MTL and PNGs.
//!
//! No GL; uses util only.

pub mod default_head;
pub mod export;
pub mod head;
pub mod import;
pub mod layers;
pub mod load;
pub mod mesh;
pub mod noise;
pub mod texels;

use std::path::Path;

use crate::assets::import::images::{downscale_to_fit, Image};
use crate::assets::mesh::Mesh;
use crate::util::png;

/// Everything the skin shader reads for one head.
#[derive(Clone, Debug)]
pub struct HeadAssets {
    pub mesh: Mesh,
    /// The three painted layers, sRGB colour (Maj's Cdiffuse, Cscatter1,
    /// Cscatter2).
    pub dermal: Image,
    pub epidermal: Image,
    pub subdermal: Image,
    /// Tangent-space normal map: data, never linearised.
    pub normal: Image,
    /// Gaussian noise for the specular term: data.
    pub noise: Image,
    /// Tissue thickness for translucency: R = thickness, 255 =
    /// [`crate::assets::head::THICKNESS_MM_AT_255`]. The default head has one; a
    /// loaded head has one only from `--thickness`.
    pub thickness: Option<Image>,
    /// Lines for stderr about what was repaired or assumed.
    pub notes: Vec<String>,
}

/// Each layer's side in the sheet, texels: large enough to see the filters.
pub const LAYER_SHEET_SIDE_PX: u32 = 512;

impl HeadAssets {
    /// Writes the three painted layers side by side (dermal, epidermal,
    /// sub-dermal), each scaled to fit [`LAYER_SHEET_SIDE_PX`]: what the
    /// layer filters did (`--write-layers`). Never overwrites a file.
    pub fn write_layer_sheet(&self, path: &Path) -> Result<(), String> {
        png::check_target(path)?;
        let side = LAYER_SHEET_SIDE_PX;
        let layers: Vec<Image> = [&self.dermal, &self.epidermal, &self.subdermal]
            .iter()
            .map(|img| downscale_to_fit((*img).clone(), side))
            .collect();
        let (w, h) = (side * 3, side);
        let mut rgba = vec![0u8; (w * h * 4) as usize];
        for (k, img) in layers.iter().enumerate() {
            for y in 0..img.height.min(h) {
                for x in 0..img.width.min(side) {
                    let src = ((y * img.width + x) * 4) as usize;
                    let dst = ((y * w + k as u32 * side + x) * 4) as usize;
                    rgba[dst..dst + 4].copy_from_slice(&img.rgba[src..src + 4]);
                }
            }
        }
        let sheet = png::Picture::rgba(w, h, png::Rows::BottomUp, &rgba);
        png::write(path, &sheet, png::Existing::Refuse)
    }
}
