//! Where the readers get their bytes. The OBJ, MTL, image and glTF readers
//! ask a [`Files`] for every file, so they read the same whether the files
//! lie on a disk ([`Disk`], the desktop) or were handed over by a web page
//! (fetched or dropped: src/main.rs, module `web`) or built in memory
//! ([`Table`], the tests).
//!
//! The readers also look files up by name alone and ignoring case (MTLs
//! written on another machine), so a [`Files`] can list a folder.

use std::collections::BTreeMap;
use std::path::{Component, Path, PathBuf};

use crate::assets::import::LoadError;

/// What is at a path.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Entry {
    /// A file of this many bytes.
    File(u64),
    Folder,
}

/// A source of files, named by path.
pub trait Files {
    /// What `path` is, or why it cannot be opened ("cannot open: ...").
    fn entry(&self, path: &Path) -> Result<Entry, String>;
    /// The whole file, or the problem on one line ("cannot read: ...").
    fn read(&self, path: &Path) -> Result<Vec<u8>, String>;
    /// The files in folder `dir` ("" is the current one), as `dir` joined
    /// with each name; empty when it cannot be listed.
    fn list(&self, dir: &Path) -> Vec<PathBuf>;

    fn is_file(&self, path: &Path) -> bool {
        matches!(self.entry(path), Ok(Entry::File(_)))
    }
}

/// Reads a whole file of at most `limit` bytes, refusing folders, missing
/// files and larger files before reading, each with one line naming the path.
/// `kind` names what the file should be ("OBJ", "image").
pub fn read_limited(
    files: &dyn Files,
    path: &Path,
    limit: u64,
    kind: &str,
) -> Result<Vec<u8>, LoadError> {
    let error = |problem: String| LoadError::new(path, problem);
    let article = if kind.starts_with(['A', 'E', 'I', 'O', 'U', 'a', 'e', 'i', 'o', 'u']) {
        "an"
    } else {
        "a"
    };
    match files.entry(path).map_err(error)? {
        Entry::Folder => Err(error(format!("is a folder, not {article} {kind} file"))),
        Entry::File(size) if size > limit => Err(error(format!(
            "{size} bytes, over the {limit}-byte limit for {article} {kind} file"
        ))),
        Entry::File(_) => files.read(path).map_err(error),
    }
}

/// The files of the file system, as the desktop reads them.
#[derive(Clone, Copy, Debug, Default)]
pub struct Disk;

impl Files for Disk {
    fn entry(&self, path: &Path) -> Result<Entry, String> {
        let meta = std::fs::metadata(path).map_err(|e| format!("cannot open: {e}"))?;
        Ok(if meta.is_dir() {
            Entry::Folder
        } else {
            Entry::File(meta.len())
        })
    }

    fn read(&self, path: &Path) -> Result<Vec<u8>, String> {
        std::fs::read(path).map_err(|e| format!("cannot read: {e}"))
    }

    fn list(&self, dir: &Path) -> Vec<PathBuf> {
        let listed = if dir.as_os_str().is_empty() {
            Path::new(".")
        } else {
            dir
        };
        let Ok(entries) = std::fs::read_dir(listed) else {
            return Vec::new();
        };
        let mut names: Vec<PathBuf> = entries
            .filter_map(|e| e.ok())
            .filter(|e| e.file_type().is_ok_and(|t| !t.is_dir()))
            .map(|e| dir.join(e.file_name()))
            .collect();
        names.sort();
        names
    }
}

/// Files held in memory, by path: what a test builds, and the shape of the
/// web page's table of fetched and dropped files. Paths are compared after
/// [`lexical`], so `a/./b` and `a/c/../b` name the same file.
#[derive(Clone, Debug, Default)]
pub struct Table {
    files: BTreeMap<PathBuf, Vec<u8>>,
}

impl Table {
    pub fn new() -> Table {
        Table::default()
    }

    /// Adds (or replaces) a file.
    pub fn insert(&mut self, path: impl AsRef<Path>, bytes: Vec<u8>) {
        self.files.insert(lexical(path.as_ref()), bytes);
    }
}

impl Files for Table {
    fn entry(&self, path: &Path) -> Result<Entry, String> {
        let key = lexical(path);
        if let Some(bytes) = self.files.get(&key) {
            return Ok(Entry::File(bytes.len() as u64));
        }
        if self.files.keys().any(|k| k.starts_with(&key) && *k != key) {
            return Ok(Entry::Folder);
        }
        Err("cannot open: no such file among the files given".to_owned())
    }

    fn read(&self, path: &Path) -> Result<Vec<u8>, String> {
        self.files
            .get(&lexical(path))
            .cloned()
            .ok_or_else(|| "cannot read: no such file among the files given".to_owned())
    }

    fn list(&self, dir: &Path) -> Vec<PathBuf> {
        let dir = lexical(dir);
        self.files
            .keys()
            .filter(|k| k.parent().unwrap_or(Path::new("")) == dir)
            .cloned()
            .collect()
    }
}

/// `path` with `.` components dropped and each `..` taking away the
/// component before it (lexically, as a URL's path is resolved; a `..` with
/// nothing before it is kept).
pub fn lexical(path: &Path) -> PathBuf {
    let mut out: Vec<Component> = Vec::new();
    for c in path.components() {
        match c {
            Component::CurDir => {}
            Component::ParentDir => match out.last() {
                Some(Component::Normal(_)) => {
                    out.pop();
                }
                _ => out.push(c),
            },
            _ => out.push(c),
        }
    }
    out.iter().collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_table_reads_lists_and_refuses_like_a_disk() {
        let mut t = Table::new();
        t.insert("heads/a.obj", b"v 0 0 0".to_vec());
        t.insert("heads/maps/skin.png", vec![1, 2, 3]);
        assert_eq!(t.entry(Path::new("heads/./a.obj")), Ok(Entry::File(7)));
        assert_eq!(t.entry(Path::new("heads/maps")), Ok(Entry::Folder));
        assert_eq!(
            t.read(Path::new("heads/maps/../maps/skin.png")),
            Ok(vec![1, 2, 3])
        );
        assert_eq!(
            t.list(Path::new("heads")),
            vec![PathBuf::from("heads/a.obj")]
        );
        let e = read_limited(&t, Path::new("heads/b.obj"), 100, "OBJ").unwrap_err();
        assert_eq!(
            e.to_string(),
            "heads/b.obj: cannot open: no such file among the files given"
        );
        let e = read_limited(&t, Path::new("heads/a.obj"), 3, "OBJ").unwrap_err();
        assert!(e
            .to_string()
            .ends_with("7 bytes, over the 3-byte limit for an OBJ file"));
        let e = read_limited(&t, Path::new("heads/maps"), 3, "image").unwrap_err();
        assert!(e.to_string().ends_with("is a folder, not an image file"));
        let e = read_limited(&t, Path::new("heads"), 3, "glTF").unwrap_err();
        assert!(e.to_string().ends_with("is a folder, not a glTF file"));
    }

    #[test]
    fn lexical_resolves_dots() {
        for (given, want) in [
            ("a/./b", "a/b"),
            ("a/c/../b", "a/b"),
            ("./a", "a"),
            ("../a", "../a"),
            ("a/../../b", "../b"),
        ] {
            assert_eq!(lexical(Path::new(given)), PathBuf::from(want), "{given}");
        }
    }
}
