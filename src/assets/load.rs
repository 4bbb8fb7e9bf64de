//! Assembling a head from the embedded default or from the user's files:
//! the mesh, the three layers, the normal map and the noise. Every failure
//! is one line naming the file and the problem.

use std::path::{Path, PathBuf};

use glam::{Vec2, Vec3};

use crate::assets::import::images::{self, Image};
use crate::assets::import::obj;
use crate::assets::mesh::{self, build};
use crate::assets::HeadAssets;
use crate::assets::{default_head, layers, noise};
use crate::util::clock::Clock;
use crate::util::phases::{self, Phases};

/// The files a head is read from: the mesh and the textures given beside
/// it. All `None`: the built-in head.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct HeadFiles {
    /// The mesh (`--head`).
    pub head: Option<PathBuf>,
    /// Texture files that replace what the mesh's own material names, or
    /// that the built-in head's would be derived into.
    pub albedo: Option<PathBuf>,
    pub normal: Option<PathBuf>,
    pub epidermal: Option<PathBuf>,
    pub subdermal: Option<PathBuf>,
    pub thickness: Option<PathBuf>,
    /// Keep the mesh's own size and place, read as millimetres
    /// (`--real-size`), instead of centring it and scaling it to
    /// [`mesh::HEAD_HEIGHT_MM`] tall: for a head measured in mm, such as the
    /// built-in head's export (src/assets/export.rs).
    pub real_size: bool,
}

/// The embedded default head, made by build.rs (src/assets/head).
pub fn default_head() -> Result<HeadAssets, String> {
    default_head_timed(&mut Phases::new(Clock::start()))
}

/// [`default_head`], its phases marked on `phases` (src/util/phases.rs).
///
/// Nothing is derived here: build.rs made the two scatter layers from the
/// albedo, so start-up only decodes. On the desktop the mesh (normals and
/// tangents) and the noise are built on a second thread while this one
/// decodes the five PNGs: the two halves took about the same time
/// (docs/PERFORMANCE.md, "Start-up").
pub fn default_head_timed(phases: &mut Phases) -> Result<HeadAssets, String> {
    let build_mesh = || {
        let raw = default_head::mesh();
        let positions: Vec<Vec3> = raw.positions.iter().map(|p| Vec3::from_array(*p)).collect();
        let uvs: Vec<Vec2> = raw.uvs.iter().map(|t| Vec2::from_array(*t)).collect();
        build::build_mesh(&positions, Some(&uvs), None, &raw.indices)
            .map_err(|e| format!("built-in head: {e}"))
    };
    let geometry = || {
        let (mesh, mesh_ms) = phases::timed(build_mesh);
        let (noise, noise_ms) =
            phases::timed(|| noise::gaussian_texture(noise::NOISE_SIZE, noise::NOISE_SEED));
        (mesh, noise, mesh_ms, noise_ms)
    };
    let decode_all = || {
        phases::timed(|| -> Result<[Image; 5], String> {
            let decode = |name: &str, bytes: &[u8]| {
                images::decode_image(bytes, Path::new(name)).map_err(|e| e.to_string())
            };
            Ok([
                decode("built-in head albedo", default_head::albedo_png())?,
                decode("built-in head normal map", default_head::normal_png())?,
                decode(
                    "built-in head epidermal layer",
                    default_head::epidermal_png(),
                )?,
                decode(
                    "built-in head sub-dermal layer",
                    default_head::subdermal_png(),
                )?,
                decode("built-in head thickness map", default_head::thickness_png())?,
            ])
        })
    };
    let ((mesh, noise, mesh_ms, noise_ms), (images, decode_ms)) = join(geometry, decode_all);
    phases.task("mesh: decode, normals, tangents", mesh_ms);
    phases.task("noise texture", noise_ms);
    phases.task(
        "PNG decodes: albedo, normal, 2 layers, thickness",
        decode_ms,
    );
    phases.mark(if cfg!(target_arch = "wasm32") {
        "default head (one thread)"
    } else {
        "default head (two threads)"
    });
    let (mesh, notes) = mesh?;
    let [dermal, normal, epidermal, subdermal, thickness] = images?;
    Ok(HeadAssets {
        thickness: Some(thickness),
        ..finish(mesh, [dermal, epidermal, subdermal], normal, noise, notes)
    })
}

/// Runs `a` on a second thread and `b` on this one, where there are threads
/// (the web build has one).
fn join<A: Send, B: Send>(a: impl FnOnce() -> A + Send, b: impl FnOnce() -> B + Send) -> (A, B) {
    #[cfg(not(target_arch = "wasm32"))]
    {
        std::thread::scope(|scope| {
            let worker = scope.spawn(a);
            let b = b();
            // The worker only builds a mesh and a noise texture; a panic
            // there is a bug, and is passed on as one.
            let a = worker
                .join()
                .unwrap_or_else(|e| std::panic::resume_unwind(e));
            (a, b)
        })
    }
    #[cfg(target_arch = "wasm32")]
    {
        (a(), b())
    }
}

/// A head from `--head FILE.obj` and the texture options, falling back to
/// the textures its MTL names, then to neutral skin and a flat normal map.
pub fn user_head(obj: &Path, o: &HeadFiles) -> Result<HeadAssets, String> {
    user_head_timed(obj, o, &mut Phases::new(Clock::start()))
}

/// [`user_head`], its phases marked on `phases`.
pub fn user_head_timed(
    obj: &Path,
    o: &HeadFiles,
    phases: &mut Phases,
) -> Result<HeadAssets, String> {
    let loaded = obj::load_obj(obj).map_err(|e| e.to_string())?;
    let mut m = loaded.mesh;
    if !o.real_size {
        build::normalize(&mut m);
    }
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
    let thickness = o.thickness.as_deref().map(load).transpose()?;
    phases.mark("mesh and image files");
    let mut head = derive_and_finish(m, dermal, normal, epidermal, subdermal, notes, phases)?;
    head.thickness = thickness;
    Ok(head)
}

/// Derives what the user did not paint, and adds the noise texture.
fn derive_and_finish(
    mesh: mesh::Mesh,
    dermal: Image,
    normal: Image,
    epidermal: Option<Image>,
    subdermal: Option<Image>,
    notes: Vec<String>,
    phases: &mut Phases,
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
    phases.mark("layers: UV coverage, derive");
    let noise = noise::gaussian_texture(noise::NOISE_SIZE, noise::NOISE_SEED);
    phases.mark("noise texture");
    Ok(finish(
        mesh,
        [dermal, epidermal, subdermal],
        normal,
        noise,
        notes,
    ))
}

/// The head from its parts, without a thickness map.
fn finish(
    mesh: mesh::Mesh,
    [dermal, epidermal, subdermal]: [Image; 3],
    normal: Image,
    noise: Image,
    notes: Vec<String>,
) -> HeadAssets {
    HeadAssets {
        mesh,
        dermal,
        epidermal,
        subdermal,
        normal,
        noise,
        thickness: None,
        notes,
    }
}

/// The head `o` names: a file, or the built-in one.
pub fn head(o: &HeadFiles) -> Result<HeadAssets, String> {
    head_timed(o, &mut Phases::new(Clock::start()))
}

/// [`head`], its phases marked on `phases`.
pub fn head_timed(o: &HeadFiles, phases: &mut Phases) -> Result<HeadAssets, String> {
    match &o.head {
        Some(p) => user_head_timed(p, o, phases),
        None => default_head_timed(phases),
    }
}
