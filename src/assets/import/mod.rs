//! The file readers: OBJ with its MTL (repairing what exporters write),
//! glTF 2.0 (GLB or .gltf with its buffers), and PNG and JPEG images, each
//! with its size limits, all reading through [`files::Files`]. Every failure
//! is a [`LoadError`], one line naming the file and the problem.

pub mod files;
pub mod gltf;
pub mod images;
pub mod obj;

use std::fmt;
use std::path::{Path, PathBuf};

/// Largest OBJ file read, in bytes: about what MAX_TRIANGLES take in text.
pub const MAX_OBJ_BYTES: u64 = 512 * 1024 * 1024;

/// Largest .glb or .gltf file, and largest external buffer, in bytes: a GLB
/// of MAX_TRIANGLES with normals and UVs is about 400 MiB, the same order
/// as such an OBJ.
pub const MAX_GLTF_BYTES: u64 = MAX_OBJ_BYTES;

/// Largest MTL file read, in bytes. Real ones are a few kilobytes.
pub const MAX_MTL_BYTES: u64 = 16 * 1024 * 1024;

/// Why a file could not be loaded; displays as one line, "PATH: problem".
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct LoadError {
    pub path: PathBuf,
    pub problem: String,
}

impl LoadError {
    pub fn new(path: &Path, problem: impl Into<String>) -> LoadError {
        LoadError {
            path: path.to_path_buf(),
            problem: problem.into(),
        }
    }
}

impl fmt::Display for LoadError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: {}", self.path.display(), self.problem)
    }
}

impl std::error::Error for LoadError {}
