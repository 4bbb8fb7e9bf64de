//! Writing what the GPU rendered to PNG. Never overwrites a file.

use std::path::Path;

/// Checks, before any rendering, that a screenshot can be written there:
/// the folder exists and no file is in the way.
pub fn check_target(path: &Path) -> Result<(), String> {
    if path.exists() {
        return Err(format!(
            "{}: already exists (screenshots never overwrite a file)",
            path.display()
        ));
    }
    let dir = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    if !dir.is_dir() {
        return Err(format!(
            "{}: folder {} does not exist",
            path.display(),
            dir.display()
        ));
    }
    Ok(())
}

/// `rgba` as GL reads it back: bottom row first.
pub fn write_png(path: &Path, width: u32, height: u32, rgba: &[u8]) -> Result<(), String> {
    let row = width as usize * 4;
    let mut top_down = Vec::with_capacity(rgba.len());
    for y in (0..height as usize).rev() {
        top_down.extend_from_slice(&rgba[y * row..(y + 1) * row]);
    }
    let file = std::fs::OpenOptions::new()
        .write(true)
        .create_new(true)
        .open(path)
        .map_err(|e| format!("{}: {e}", path.display()))?;
    let encoder = image::codecs::png::PngEncoder::new(std::io::BufWriter::new(file));
    image::ImageEncoder::write_image(
        encoder,
        &top_down,
        width,
        height,
        image::ExtendedColorType::Rgba8,
    )
    .map_err(|e| format!("{}: {e}", path.display()))
}
