//! Build steps: fail the build on a shader that does not compile for every
//! GLSL dialect the sample emits, and generate the default head (src/assets/head)
//! and its derived skin layers (src/assets/layers.rs) into OUT_DIR, where
//! src/assets/default_head.rs embeds them.

use std::path::Path;
use std::process::Command;

#[path = "src/shading/glsl.rs"]
#[allow(dead_code)]
mod glsl;

// glsl.rs writes the skin profile's table into the shaders, and Penner's
// pre-integrated table is integrated from it here, once (it was 12 % of
// start-up: docs/PERFORMANCE.md).
#[path = "src/shading/profile.rs"]
#[allow(dead_code)]
mod profile;

#[path = "src/shading/preintegrated.rs"]
#[allow(dead_code)]
mod preintegrated;

// build.rs uses only write_assets of the module's public API.
#[allow(dead_code)]
#[path = "src/assets/head/mod.rs"]
mod head;

// The default head's epidermal and sub-dermal layers are derived here, once,
// instead of at every start-up (about half of the start-up was this
// derivation: docs/PERFORMANCE.md, "Start-up"). The same code as at run time, so the
// embedded layers are the ones a run would derive (tests/default_head.rs).
#[allow(dead_code)]
#[path = "src/assets/layers.rs"]
mod layers;

// The sRGB and Fresnel functions the table, the head's textures and the
// layers share with the shaders' CPU side.
#[path = "src/util/colour.rs"]
#[allow(dead_code)]
mod colour;

// The PNG writer and row flip the library uses.
#[path = "src/util/png.rs"]
#[allow(dead_code)]
mod png;

// The files above name each other by their place in the library
// (`crate::shading::profile`, `crate::assets::import::images`): mirror those
// parents here.
mod shading {
    pub(crate) use super::profile;
}

mod util {
    pub(crate) use super::{colour, png};
}

#[path = "src/assets/texels.rs"]
#[allow(dead_code)]
mod texels;

mod assets {
    pub(crate) use super::texels;
    pub mod import {
        /// What src/assets/layers.rs needs of src/assets/import/images.rs
        /// (which brings in the mesh loader): the image type, rows bottom-up.
        pub mod images {
            #[derive(Clone, Debug, PartialEq)]
            pub struct Image {
                pub width: u32,
                pub height: u32,
                pub rgba: Vec<u8>,
            }
        }
    }
}

fn main() {
    println!("cargo:rerun-if-changed=shaders");
    println!("cargo:rerun-if-changed=src/shading/glsl.rs");
    println!("cargo:rerun-if-changed=src/shading/profile.rs");
    println!("cargo:rerun-if-changed=src/util/colour.rs");
    println!("cargo:rerun-if-changed=src/util/png.rs");
    println!("cargo:rerun-if-env-changed=CI");
    let out_dir = std::env::var_os("OUT_DIR").expect("cargo sets OUT_DIR for build scripts");
    validate_shaders(Path::new(&out_dir));
    write_default_head(Path::new(&out_dir));
    write_preintegrated_table(Path::new(&out_dir));
}

/// `preintegrated.rgba`: [`preintegrated::table`] as raw RGBA8 bytes, which
/// src/gpu/programs/physical.rs embeds (a test checks they are what the function
/// gives at run time).
fn write_preintegrated_table(out_dir: &Path) {
    println!("cargo:rerun-if-changed=src/shading/preintegrated.rs");
    let bytes: Vec<u8> = preintegrated::table().into_iter().flatten().collect();
    std::fs::write(out_dir.join("preintegrated.rgba"), bytes).expect("write preintegrated.rgba");
}

/// Runs glslangValidator (Debian: glslang-tools) over every program in every
/// dialect. Missing, it is a warning on a developer's machine and an error
/// in CI, where an unchecked shader must not pass.
fn validate_shaders(out_dir: &Path) {
    let validator = "glslangValidator";
    if Command::new(validator).arg("--version").output().is_err() {
        let msg = "glslangValidator not found (apt install glslang-tools): shaders not validated";
        if std::env::var_os("CI").is_some() {
            panic!("{msg}");
        }
        println!("cargo:warning={msg}");
        return;
    }
    // Representative values: validation checks syntax and types, not numbers.
    let k = glsl::SkinConstants {
        noise_tiling: 4.0,
        noise_mean: 0.5,
        min_length_squared: 1e-30,
    };
    let dir = out_dir.join("shader-check");
    std::fs::create_dir_all(&dir).expect("create OUT_DIR/shader-check");
    let mut failures = Vec::new();
    for dialect in glsl::Dialect::ALL {
        for (name, vs, fs) in glsl::all_programs(dialect, &k) {
            for (ext, src) in [("vert", vs), ("frag", fs)] {
                let tag = dialect.name().replace(' ', "");
                let file = dir.join(format!("{name}.{tag}.{ext}"));
                std::fs::write(&file, src).expect("write shader for validation");
                let out = Command::new(validator)
                    .arg(&file)
                    .output()
                    .expect("run glslangValidator");
                if !out.status.success() {
                    failures.push(format!(
                        "{} (GLSL {}):\n{}{}",
                        file.display(),
                        dialect.name(),
                        String::from_utf8_lossy(&out.stdout),
                        String::from_utf8_lossy(&out.stderr)
                    ));
                }
            }
        }
    }
    if !failures.is_empty() {
        panic!("shader validation failed:\n{}", failures.join("\n"));
    }
}

/// Generate the head mesh and its textures into `out_dir`, where
/// src/assets/default_head.rs embeds them, then the layers derived from them.
fn write_default_head(out_dir: &Path) {
    println!("cargo:rerun-if-changed=src/assets/head");
    println!("cargo:rerun-if-changed=src/assets/layers.rs");
    println!("cargo:rerun-if-changed=src/assets/texels.rs");
    println!("cargo:rerun-if-changed=build.rs");
    // Timed here, where every build pays for it; cargo keeps lines without
    // the `cargo:` prefix in target/*/build/skin-sample-*/output and does
    // not print them (docs/HEAD.md, "Generation time").
    let start = std::time::Instant::now();
    head::write_assets(out_dir).expect("write the default head into OUT_DIR");
    let generated = start.elapsed().as_secs_f64();
    write_default_layers(out_dir);
    let layers = start.elapsed().as_secs_f64() - generated;
    println!(
        "default head: generated and encoded in {generated:.2} s, layers derived in {layers:.2} s"
    );
}

/// `head_epidermal.png` and `head_subdermal.png`: [`layers::derive`] of the
/// albedo just written, over the mesh's UV coverage, as src/assets/load.rs does
/// for a head without painted layers.
fn write_default_layers(out_dir: &Path) {
    let read = |name: &str| std::fs::read(out_dir.join(name)).expect("read back the default head");
    let mesh = head::decode_mesh(&read("head_mesh.bin"));
    let albedo =
        image::load_from_memory_with_format(&read("head_albedo.png"), image::ImageFormat::Png)
            .expect("decode the default head's albedo")
            .to_rgba8();
    let (width, height) = albedo.dimensions();
    // src/assets/layers.rs works bottom-up (row 0 is v = 0); PNG rows are top-down.
    let dermal = assets::import::images::Image {
        width,
        height,
        rgba: png::flip_rows(albedo.as_raw(), width as usize * 4),
    };
    let uvs: Vec<glam::Vec2> = mesh
        .uvs
        .iter()
        .map(|t| glam::Vec2::from_array(*t))
        .collect();
    let coverage = layers::uv_coverage(&uvs, &mesh.indices, width, height);
    let derived = layers::derive(&dermal, Some(&coverage));
    for (name, layer) in [
        ("head_epidermal.png", derived.epidermal),
        ("head_subdermal.png", derived.subdermal),
    ] {
        let rgb: Vec<u8> = layer
            .rgba
            .chunks_exact(4)
            .flat_map(|t| [t[0], t[1], t[2]])
            .collect();
        // Opaque (alpha is always 255), so RGB. The layers are blurred, so
        // zlib's default level nearly halves the fast level's size: 320 KB
        // for the two instead of 569 KB (both go into the web page), for
        // about a second of build time (docs/PERFORMANCE.md, "Start-up").
        let picture = png::Picture::rgb(width, height, png::Rows::BottomUp, &rgb);
        let bytes = png::encode(&picture, png::Compression::Small).expect("encode a layer");
        std::fs::write(out_dir.join(name), bytes).expect("write a default head layer");
    }
}
