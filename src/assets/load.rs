//! Assembling a head from the embedded default or from the user's files:
//! the mesh (OBJ or glTF, at its real size), the three layers, the normal
//! map and the noise. Every failure is one line naming the file and the
//! problem. Files are read through [`Files`]: the disk on the desktop, the
//! page's table on the web.

use std::path::{Path, PathBuf};

use glam::{Vec2, Vec3};

use crate::assets::import::files::{Disk, Files};
use crate::assets::import::gltf::{self, Texture};
use crate::assets::import::images::{self, Image};
use crate::assets::import::{obj, LoadError};
use crate::assets::mesh::fit::{self, Scale};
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
    /// (`--real-size`), instead of fitting it ([`fit::fit`]): for a head
    /// measured in mm and placed as the built-in one, such as its export
    /// (src/assets/export.rs).
    pub real_size: bool,
    /// How the mesh's units become millimetres (`--units`, `--scale`).
    pub scale: Scale,
    /// Whether the mesh's texture coordinates count v the other way
    /// (`--flip-v`).
    pub flip_v: FlipV,
}

/// `--flip-v auto|yes|no`: whether a head's v runs the other way up its
/// textures than its format says.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum FlipV {
    /// Only a glTF head drawn with maps from outside the file, whose UV
    /// layout puts the crown at the bottom of the image ([`upside_down`]).
    #[default]
    Auto,
    Yes,
    No,
}

impl FlipV {
    pub const NAMES: &'static str = "auto, yes or no";

    pub fn parse(v: &str) -> Option<FlipV> {
        match v {
            "auto" => Some(FlipV::Auto),
            "yes" => Some(FlipV::Yes),
            "no" => Some(FlipV::No),
            _ => None,
        }
    }
}

/// A head's UV layout is upside down when v falls as the height rises this
/// strongly (Pearson's correlation of vertex height and v, -1 to 1). Heads
/// are painted upright: the scans in ../shared/heads give +0.85 (Lee
/// Perry-Smith, all three exports) and +1.00 (the MediaPipe face), an
/// atlas such as Suzanne's +0.41; the Lee Perry-Smith GLB read as glTF says
/// gives -0.85.
pub const UPSIDE_DOWN_CORRELATION: f32 = -0.5;

/// Whether `mesh`'s UVs put its crown toward the bottom of the image
/// (OBJ convention, v = 0 at the bottom): the correlation of height and v
/// is below [`UPSIDE_DOWN_CORRELATION`].
pub fn upside_down(mesh: &mesh::Mesh) -> bool {
    height_v_correlation(mesh).is_some_and(|r| r < UPSIDE_DOWN_CORRELATION)
}

/// Pearson's correlation of vertex height (y) and texture v, or None when
/// either does not vary.
pub fn height_v_correlation(mesh: &mesh::Mesh) -> Option<f32> {
    let n = mesh.positions.len().min(mesh.uvs.len());
    if n < 2 {
        return None;
    }
    let (mut sy, mut sv) = (0.0f64, 0.0f64);
    for i in 0..n {
        sy += mesh.positions[i].y as f64;
        sv += mesh.uvs[i].y as f64;
    }
    let (my, mv) = (sy / n as f64, sv / n as f64);
    let (mut cov, mut vy, mut vv) = (0.0f64, 0.0f64, 0.0f64);
    for i in 0..n {
        let (dy, dv) = (mesh.positions[i].y as f64 - my, mesh.uvs[i].y as f64 - mv);
        cov += dy * dv;
        vy += dy * dy;
        vv += dv * dv;
    }
    let r = cov / (vy * vv).sqrt();
    r.is_finite().then_some(r as f32)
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

/// A head from `--head FILE` (OBJ, or glTF by its extension) on the disk
/// and the texture options, falling back to the textures the file names,
/// then to neutral skin and a flat normal map.
pub fn user_head(path: &Path, o: &HeadFiles) -> Result<HeadAssets, String> {
    user_head_from(&Disk, path, o, &mut Phases::new(Clock::start()))
}

/// Where a texture comes from: a file, or bytes inside the head's file.
enum Source {
    File(PathBuf),
    Embedded { bytes: Vec<u8>, name: String },
}

/// What the mesh file gave: the mesh at file size, its own textures, notes.
struct MeshFile {
    mesh: mesh::Mesh,
    albedo: Option<Source>,
    normal_map: Option<Source>,
    notes: Vec<String>,
}

/// Whether `path` names a glTF file (`.glb`, `.gltf`, any case).
pub fn is_gltf(path: &Path) -> bool {
    path.extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| e.eq_ignore_ascii_case("glb") || e.eq_ignore_ascii_case("gltf"))
}

/// [`user_head`] from `files`, its phases marked on `phases`.
pub fn user_head_from(
    files: &dyn Files,
    path: &Path,
    o: &HeadFiles,
    phases: &mut Phases,
) -> Result<HeadAssets, String> {
    let MeshFile {
        mut mesh,
        albedo,
        normal_map,
        mut notes,
    } = if is_gltf(path) {
        read_gltf(files, path)?
    } else {
        read_obj(files, path)?
    };
    let outside_maps = o.albedo.is_some() || o.normal.is_some();
    let flip = match o.flip_v {
        FlipV::Yes => true,
        FlipV::No => false,
        FlipV::Auto => is_gltf(path) && outside_maps && upside_down(&mesh),
    };
    if flip {
        mesh.flip_v();
        notes.push(match o.flip_v {
            FlipV::Yes => format!("{}: v flipped (--flip-v yes)", path.display()),
            _ => format!(
                "{}: its UVs put the crown at the bottom of the maps given (the file counts v \
                 up the image, as OBJ does, not down as glTF does): v flipped back; \
                 --flip-v no keeps the file's",
                path.display()
            ),
        });
    }
    if o.real_size {
        notes.push(format!(
            "{}: kept at its own size and place, read as mm (--real-size)",
            path.display()
        ));
    } else {
        let fitted = fit::fit(&mut mesh, &o.scale);
        notes.push(format!("{}: {}", path.display(), fitted.note));
    }
    let load = |p: &Path| images::load_image_from(files, p).map_err(|e| e.to_string());
    let decode = |source: &Source| match source {
        Source::File(p) => load(p),
        Source::Embedded { bytes, name } => {
            images::decode_image(bytes, &embedded_name(path, name)).map_err(|e| e.to_string())
        }
    };
    // A map the head's file names, not an option, says which file named it.
    let decode_own = |source: &Source, what: &str, own: bool| {
        decode(source).map_err(|e| match (own, source) {
            (true, Source::File(_)) => format!("{e} (the {what} {} names)", path.display()),
            _ => e,
        })
    };
    let albedo_given = o.albedo.clone().map(Source::File).or(albedo);
    let dermal = match &albedo_given {
        Some(source) => decode_own(source, "colour map", o.albedo.is_none())?,
        None => {
            notes.push(format!(
                "{}: no colour map (no --albedo, none in the file): using a neutral skin colour",
                path.display()
            ));
            Image::filled(1, 1, images::NEUTRAL_SKIN_SRGB)
        }
    };
    let normal_given = o.normal.clone().map(Source::File).or(normal_map);
    let normal = match &normal_given {
        Some(source) => {
            let n = decode_own(source, "normal map", o.normal.is_none())?;
            if !images::looks_like_normal_map(&n) {
                let shown = match source {
                    Source::File(p) => p.clone(),
                    Source::Embedded { name, .. } => embedded_name(path, name),
                };
                notes.push(format!(
                    "{}: does not look like a tangent-space normal map (mostly blue): used anyway",
                    shown.display()
                ));
            }
            n
        }
        None => {
            notes.push(format!(
                "{}: no normal map: using a flat one",
                path.display()
            ));
            images::flat_normal_map()
        }
    };
    let epidermal = o.epidermal.as_deref().map(load).transpose()?;
    let subdermal = o.subdermal.as_deref().map(load).transpose()?;
    let thickness = o.thickness.as_deref().map(load).transpose()?;
    phases.mark("mesh and image files");
    let mut head = derive_and_finish(mesh, dermal, normal, epidermal, subdermal, notes, phases)?;
    head.thickness = thickness;
    Ok(head)
}

/// How an image inside a head's file is named in messages: `FILE[image]`.
fn embedded_name(file: &Path, image: &str) -> PathBuf {
    PathBuf::from(format!("{}[{image}]", file.display()))
}

fn read_obj(files: &dyn Files, path: &Path) -> Result<MeshFile, String> {
    let loaded = obj::load_obj_from(files, path).map_err(|e| e.to_string())?;
    Ok(MeshFile {
        mesh: loaded.mesh,
        albedo: loaded.albedo.map(Source::File),
        normal_map: loaded.normal_map.map(Source::File),
        notes: loaded.notes,
    })
}

/// A glTF head: the reader's arrays through build_mesh (the repairs of the
/// OBJ path), its textures as bytes or as files beside it.
fn read_gltf(files: &dyn Files, path: &Path) -> Result<MeshFile, String> {
    let error = |problem: String| LoadError::new(path, problem).to_string();
    let head = gltf::read_gltf_from(files, path, &gltf::Limits::DEFAULT).map_err(error)?;
    let positions: Vec<Vec3> = head
        .positions
        .iter()
        .map(|p| Vec3::from_array(*p))
        .collect();
    let normals: Option<Vec<Vec3>> = head
        .normals
        .as_ref()
        .map(|n| n.iter().map(|v| Vec3::from_array(*v)).collect());
    let uvs: Option<Vec<Vec2>> = head
        .uvs
        .as_ref()
        .map(|t| t.iter().map(|v| Vec2::from_array(*v)).collect());
    let (mesh, build_notes) = build::build_mesh(
        &positions,
        uvs.as_deref(),
        normals.as_deref(),
        &head.indices,
    )
    .map_err(error)?;
    let dir = path.parent().unwrap_or(Path::new(""));
    let source = |t: Option<Texture>| -> Result<Option<Source>, String> {
        Ok(match t {
            None => None,
            Some(Texture::Embedded { bytes, name, .. }) => Some(Source::Embedded { bytes, name }),
            Some(Texture::External(uri)) => Some(Source::File(
                gltf::uri_to_path(dir, &uri).map_err(|e| error(format!("image: {e}")))?,
            )),
        })
    };
    let mut notes: Vec<String> = head
        .notes
        .iter()
        .map(|n| format!("{}: {n}", path.display()))
        .collect();
    notes.extend(build_notes);
    Ok(MeshFile {
        mesh,
        albedo: source(head.albedo)?,
        normal_map: source(head.normal_map)?,
        notes,
    })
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

/// The head `o` names: a file on the disk, or the built-in one.
pub fn head(o: &HeadFiles) -> Result<HeadAssets, String> {
    head_from(o, &Disk, &mut Phases::new(Clock::start()))
}

/// [`head`] with its files read from `files`, its phases marked on `phases`.
pub fn head_from(
    o: &HeadFiles,
    files: &dyn Files,
    phases: &mut Phases,
) -> Result<HeadAssets, String> {
    match &o.head {
        Some(p) => user_head_from(files, p, o, phases),
        None => default_head_timed(phases),
    }
}
