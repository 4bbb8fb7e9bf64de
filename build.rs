//! Build steps: fail the build on a shader that does not compile for every
//! GLSL dialect the sample emits, and generate the default head (src/head)
//! into OUT_DIR, where src/default_head.rs embeds it.

use std::path::Path;
use std::process::Command;

#[path = "src/glsl.rs"]
#[allow(dead_code)]
mod glsl;

// build.rs uses only write_assets of the module's public API.
#[allow(dead_code)]
#[path = "src/head/mod.rs"]
mod head;

fn main() {
    println!("cargo:rerun-if-changed=shaders");
    println!("cargo:rerun-if-changed=src/glsl.rs");
    println!("cargo:rerun-if-env-changed=CI");
    let out_dir = std::env::var_os("OUT_DIR").expect("cargo sets OUT_DIR for build scripts");
    validate_shaders(Path::new(&out_dir));
    write_default_head(Path::new(&out_dir));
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
/// src/default_head.rs embeds them.
fn write_default_head(out_dir: &Path) {
    println!("cargo:rerun-if-changed=src/head");
    println!("cargo:rerun-if-changed=build.rs");
    head::write_assets(out_dir).expect("write the default head into OUT_DIR");
}
