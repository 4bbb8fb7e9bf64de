//! Bad input at the binary level (docs/ROBUSTNESS.md): the sample exits non-zero with
//! exactly one line on stderr, naming the file or option, and no panic or
//! backtrace, even with RUST_BACKTRACE set. Loading happens before any
//! window opens, so none of these needs a display.

mod common;

use std::io::Cursor;
use std::path::Path;
use std::process::Command;

/// A tiny textured triangle that loads.
const GOOD_OBJ: &str = "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nf 1/1 2/2 3/3\n";

fn png_bytes() -> Vec<u8> {
    let mut b = Vec::new();
    image::DynamicImage::new_rgba8(2, 2)
        .write_to(&mut Cursor::new(&mut b), image::ImageFormat::Png)
        .unwrap();
    b
}

/// Runs the binary; returns (exit code, stderr).
fn run(args: &[&str]) -> (Option<i32>, String) {
    let out = Command::new(common::bin())
        .args(args)
        .env("RUST_BACKTRACE", "1")
        .output()
        .expect("run skin-sample");
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn expect_one_line(args: &[&str], code: i32, needle: &str) {
    let (status, stderr) = run(args);
    assert_eq!(status, Some(code), "{args:?}: stderr {stderr:?}");
    let lines: Vec<&str> = stderr.lines().collect();
    assert_eq!(lines.len(), 1, "{args:?}: not one line: {stderr:?}");
    let line = lines[0];
    assert!(line.starts_with("skin-sample: "), "{args:?}: {line}");
    assert!(line.contains(needle), "{args:?}: '{line}' lacks '{needle}'");
    for bad in ["panicked", "backtrace", "RUST_BACKTRACE"] {
        assert!(!stderr.contains(bad), "{args:?}: {stderr}");
    }
}

#[test]
fn bad_files_exit_1_with_one_line_naming_the_file() {
    let dir = common::temp_dir("cli-errors");
    let p = |name: &str| dir.join(name).to_string_lossy().into_owned();
    let write = |name: &str, bytes: &[u8]| std::fs::write(dir.join(name), bytes).unwrap();
    write("good.obj", GOOD_OBJ.as_bytes());
    write("png.obj", &png_bytes());
    write("empty.obj", b"");
    write("text.png", b"not an image\n");
    let png = png_bytes();
    write("truncated.png", &png[..png.len() / 2]);
    write("truncated.jpg", b"\xff\xd8\xff");
    write("exists.png", &png);
    // A GLB header that claims 255 bytes, and a glTF that is an array.
    write("truncated.glb", b"glTF\x02\0\0\0\xff\0\0\0");
    write("array.gltf", b"[1, 2]");

    let (missing, png_obj, empty) = (p("missing.obj"), p("png.obj"), p("empty.obj"));
    let (good, text, trunc, jpg) = (
        p("good.obj"),
        p("text.png"),
        p("truncated.png"),
        p("truncated.jpg"),
    );
    let exists = p("exists.png");
    let (glb, gltf) = (p("truncated.glb"), p("array.gltf"));
    for (args, needle) in [
        (vec!["--head", &missing], missing.as_str()),
        (
            vec!["--head", &png_obj],
            "this is a PNG image, not an OBJ file",
        ),
        (vec!["--head", &empty], "empty file"),
        (
            vec!["--head", &good, "--albedo", &text],
            "not a PNG or JPEG",
        ),
        (vec!["--head", &good, "--albedo", &trunc], trunc.as_str()),
        // The decoder's own message ends in a newline (tests/fuzz_regressions).
        (vec!["--head", &good, "--normal", &jpg], jpg.as_str()),
        (
            vec!["--head", &good, "--epidermal", &missing],
            missing.as_str(),
        ),
        (
            vec!["--frames", "1", "--screenshot", &exists],
            "already exists",
        ),
        (
            vec!["--head", &glb],
            "truncated: the GLB header says 255 bytes, the file has 12",
        ),
        (
            vec!["--head", &gltf],
            "neither the GLB magic 'glTF' nor a JSON object",
        ),
    ] {
        expect_one_line(&args, 1, needle);
    }
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn option_mistakes_exit_2_with_one_line_naming_the_option() {
    for (args, needle) in [
        (&["--size", "0x0"][..], "--size"),
        (&["--size", "99999x2"], "--size"),
        (&["--frames", "many"], "--frames"),
        (&["--frames"], "missing value"),
        (&["--model", "pbr"], "--model"),
        (&["--camera", "1,nan,3"], "--camera"),
        (&["--glsl", "450"], "--glsl"),
        (&["--head", "h.obj", "--units", "ft"], "--units"),
        (&["--head", "h.obj", "--flip-v", "maybe"], "--flip-v"),
        (&["--bogus"], "--bogus"),
        (&["--screenshot", "x.png"], "--frames"),
    ] {
        expect_one_line(args, 2, needle);
    }
}

#[test]
fn soak_option_mistakes_exit_1_with_one_line() {
    for (args, needle) in [
        (&["soak", "--frames", "5"][..], "--frames"),
        (&["soak", "--size", "0x1"], "--size"),
        (&["soak", "--bogus"], "--bogus"),
    ] {
        expect_one_line(args, 1, needle);
    }
}

#[test]
fn help_is_not_an_error() {
    let out = Command::new(common::bin()).arg("--help").output().unwrap();
    assert!(out.status.success() && out.stderr.is_empty());
    let out = Command::new(common::bin())
        .args(["soak", "--help"])
        .output()
        .unwrap();
    assert!(out.status.success());
    assert!(String::from_utf8_lossy(&out.stdout).contains("--quick"));
    let _ = Path::new("");
}
