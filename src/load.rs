//! Assembling a head from the embedded default or from the user's files:
//! the mesh, the three layers, the normal map and the noise. Every failure
//! is one line naming the file and the problem.

use std::path::Path;

use glam::{Vec2, Vec3};

use crate::assets::HeadAssets;
use crate::cli::Options;
use crate::images::{self, Image};
use crate::{default_head, layers, mesh, noise};

/// The embedded default head, made by build.rs (src/head).
pub fn default_head() -> Result<HeadAssets, String> {
    let raw = default_head::mesh();
    let positions: Vec<Vec3> = raw.positions.iter().map(|p| Vec3::from_array(*p)).collect();
    let uvs: Vec<Vec2> = raw.uvs.iter().map(|t| Vec2::from_array(*t)).collect();
    let (mesh, notes) = mesh::build_mesh(&positions, Some(&uvs), None, &raw.indices)
        .map_err(|e| format!("built-in head: {e}"))?;
    let embedded = |name: &str, bytes: &[u8]| {
        images::decode_image(bytes, Path::new(name)).map_err(|e| e.to_string())
    };
    let dermal = embedded("built-in head albedo", default_head::albedo_png())?;
    let normal = embedded("built-in head normal map", default_head::normal_png())?;
    finish(mesh, dermal, normal, None, None, notes)
}

/// A head from `--head FILE.obj` and the texture options, falling back to
/// the textures its MTL names, then to neutral skin and a flat normal map.
pub fn user_head(obj: &Path, o: &Options) -> Result<HeadAssets, String> {
    let loaded = mesh::load_obj(obj).map_err(|e| e.to_string())?;
    let mut m = loaded.mesh;
    mesh::normalize(&mut m);
    let mut notes = loaded.notes;
    let load = |p: &Path| images::load_image(p).map_err(|e| e.to_string());

    let dermal = match o.albedo.as_deref().or(loaded.albedo.as_deref()) {
        Some(p) => load(p)?,
        None => {
            notes.push(format!(
                "{}: no colour map (no --albedo, none in the MTL): using a neutral skin colour",
                obj.display()
            ));
            Image::filled(1, 1, images::NEUTRAL_SKIN_SRGB)
        }
    };
    let normal = match o.normal.as_deref().or(loaded.normal_map.as_deref()) {
        Some(p) => {
            let n = load(p)?;
            if !images::looks_like_normal_map(&n) {
                notes.push(format!(
                    "{}: does not look like a tangent-space normal map (mostly blue): used anyway",
                    p.display()
                ));
            }
            n
        }
        None => {
            notes.push(format!(
                "{}: no normal map: using a flat one",
                obj.display()
            ));
            images::flat_normal_map()
        }
    };
    let epidermal = o.epidermal.as_deref().map(load).transpose()?;
    let subdermal = o.subdermal.as_deref().map(load).transpose()?;
    finish(m, dermal, normal, epidermal, subdermal, notes)
}

/// Derives what the user did not paint, and adds the noise texture.
fn finish(
    mesh: mesh::Mesh,
    dermal: Image,
    normal: Image,
    epidermal: Option<Image>,
    subdermal: Option<Image>,
    notes: Vec<String>,
) -> Result<HeadAssets, String> {
    let (epidermal, subdermal) = match (epidermal, subdermal) {
        (Some(e), Some(s)) => (e, s),
        (e, s) => {
            let coverage =
                layers::uv_coverage(&mesh.uvs, &mesh.indices, dermal.width, dermal.height);
            let derived = layers::derive(&dermal, Some(&coverage));
            (
                e.unwrap_or(derived.epidermal),
                s.unwrap_or(derived.subdermal),
            )
        }
    };
    Ok(HeadAssets {
        mesh,
        dermal,
        epidermal,
        subdermal,
        normal,
        noise: noise::gaussian_texture(noise::NOISE_SIZE, noise::NOISE_SEED),
        notes,
    })
}

/// The head the options ask for.
pub fn head(o: &Options) -> Result<HeadAssets, String> {
    match &o.head {
        Some(p) => user_head(p, o),
        None => default_head(),
    }
}
