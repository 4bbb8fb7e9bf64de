//! `--write-head DIR` (src/assets/export.rs): the built-in head as OBJ, MTL
//! and PNGs. The files load through the same reader as any head, the
//! command never overwrites anything, and the export loaded back with
//! `--head` renders the same image as the built-in head.

mod common;

use std::path::{Path, PathBuf};

use common::*;
use skin_sample::assets::default_head;
use skin_sample::assets::export;
use skin_sample::assets::import::obj::load_obj;
use skin_sample::util::compare::Diff;

/// Writes the built-in head into a fresh folder `name` under the temp dir.
fn export_into(name: &str) -> PathBuf {
    let dir = temp_dir(name).join("head");
    let out = run_sample(&["--write-head", dir.to_str().unwrap()]);
    assert!(
        out.status.success(),
        "--write-head {}: {}",
        dir.display(),
        String::from_utf8_lossy(&out.stderr)
    );
    dir
}

#[test]
fn the_export_is_the_built_in_head_as_files() {
    let dir = export_into("write-head-files");
    let built_in = default_head::mesh();
    let loaded = load_obj(&dir.join(export::OBJ_FILE)).expect("the export loads");
    assert_eq!(
        loaded.mesh.indices.len(),
        built_in.indices.len(),
        "triangles"
    );
    // Welded by position in the file, split again by UV on load: the same
    // vertices as the built-in mesh, exactly (the file keeps every bit), UVs
    // with v = 0 at the bottom of the image as in OBJ and in the sample.
    let key = |p: [f32; 3], t: [f32; 2]| (p.map(f32::to_bits), t.map(f32::to_bits));
    let mut theirs: Vec<_> = loaded
        .mesh
        .positions
        .iter()
        .zip(&loaded.mesh.uvs)
        .map(|(p, t)| key(p.to_array(), t.to_array()))
        .collect();
    let mut ours: Vec<_> = built_in
        .positions
        .iter()
        .zip(&built_in.uvs)
        .map(|(&p, &t)| key(p, t))
        .collect();
    theirs.sort_unstable();
    ours.sort_unstable();
    assert!(theirs == ours, "vertices differ from the built-in head's");
    // The MTL names both maps, and the PNGs are the embedded ones.
    let name = |p: &Option<PathBuf>| p.as_ref().and_then(|p| p.file_name()).map(|n| n.to_owned());
    assert_eq!(name(&loaded.albedo), Some(export::ALBEDO_FILE.into()));
    assert_eq!(name(&loaded.normal_map), Some(export::NORMAL_FILE.into()));
    for (file, bytes) in [
        (export::ALBEDO_FILE, default_head::albedo_png()),
        (export::NORMAL_FILE, default_head::normal_png()),
        (export::THICKNESS_FILE, default_head::thickness_png()),
        (export::EPIDERMAL_FILE, default_head::epidermal_png()),
        (export::SUBDERMAL_FILE, default_head::subdermal_png()),
    ] {
        assert!(std::fs::read(dir.join(file)).unwrap() == bytes, "{file}");
    }
    let _ = std::fs::remove_dir_all(dir.parent().unwrap());
}

#[test]
fn it_never_overwrites() {
    let dir = export_into("write-head-refuses");
    let before: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| {
            let p = e.unwrap().path();
            (p.clone(), std::fs::read(&p).unwrap())
        })
        .collect();
    let file = dir.join(export::OBJ_FILE);
    for (target, needle) in [(&dir, "not empty"), (&file, "not a folder")] {
        let out = run_sample(&["--write-head", target.to_str().unwrap()]);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{stderr}");
        let line = stderr.lines().last().unwrap_or("");
        assert!(
            stderr.lines().count() == 1 && line.contains(needle),
            "{stderr}"
        );
        assert!(line.contains(&target.display().to_string()), "{line}");
    }
    for (path, bytes) in before {
        assert!(std::fs::read(&path).unwrap() == bytes, "{}", path.display());
    }
    let out = run_sample(&["--write-head", "x", "--head", file.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    let _ = std::fs::remove_dir_all(dir.parent().unwrap());
}

/// Renders with `args` plus the common still-frame options into `out`.
fn shot(out: &Path, args: &[&str]) -> Vec<[u8; 3]> {
    let mut all = vec![
        "--frames",
        "3",
        "--still",
        "--no-hud",
        "--size",
        "320x240",
        "--screenshot",
        out.to_str().unwrap(),
    ];
    all.extend_from_slice(args);
    run_sample_ok(&all);
    read_rgb(out).2
}

#[test]
fn the_export_loaded_back_renders_the_same_image() {
    // What may differ: the loader renormalises the written normals and
    // recomputes the tangents from them, and tobj numbers the vertices in
    // the order the faces use them. The triangles keep their order, the
    // positions and UVs every bit, the maps every byte, and layers derived
    // from the albedo are the ones build.rs derived. Measured: identical
    // images (0 pixels differ) in both cases below on llvmpipe. The bound
    // leaves a renderer room for a last-bit difference in a normal to flip
    // the rounding of a pixel, and no more.
    const MAX_LSB: u8 = 1;
    const MAX_DIFFERING_SHARE: f64 = 0.001;
    if !display_or_skip("the_export_loaded_back_renders_the_same_image") {
        return;
    }
    let dir = export_into("write-head-round-trip");
    let file = |name: &str| dir.join(name).to_string_lossy().into_owned();
    let (obj, thickness) = (file(export::OBJ_FILE), file(export::THICKNESS_FILE));
    let (epidermal, subdermal) = (file(export::EPIDERMAL_FILE), file(export::SUBDERMAL_FILE));
    let loaded = ["--head", &obj, "--real-size", "--thickness", &thickness];
    let painted = ["--epidermal", epidermal.as_str(), "--subdermal", &subdermal];
    // The three-quarter front view with the layers derived again, and the
    // back-lit ear (translucency through the thickness map) with the
    // exported layers.
    let front = ["--model", "corrected", "--camera", "0.45,0.08,620"];
    let ear = [
        "--model",
        "sss",
        "--hdr",
        "--light-intensity",
        "4",
        "--camera",
        "1.3,0.1,380",
        "--light",
        "-2.0,0.2,400",
    ];
    for (case, view, layers) in [("front", &front[..], &[][..]), ("ear", &ear, &painted)] {
        let built_in = shot(&dir.join(format!("built_in_{case}.png")), view);
        let back = shot(
            &dir.join(format!("loaded_{case}.png")),
            &[view, &loaded[..], layers].concat(),
        );
        let diff = Diff::of(built_in.as_flattened(), back.as_flattened(), 3, None);
        let share = diff.share_over(0);
        eprintln!("{case}: {:.4}% pixels differ", share * 100.0);
        assert!(
            share <= MAX_DIFFERING_SHARE && diff.share_over(MAX_LSB) == 0.0,
            "{case}: {:.3}% of pixels differ, {:.3}% by more than {MAX_LSB} LSB",
            share * 100.0,
            diff.share_over(MAX_LSB) * 100.0
        );
    }
    let _ = std::fs::remove_dir_all(dir.parent().unwrap());
}
