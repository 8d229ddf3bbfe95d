//! Crafted input folders for the tests and fuzz targets of the `lie-bodies`
//! program: meshes the library would refuse to build, written as raw text,
//! the inputs every hostile scene starts from, and a snapshot of a folder's
//! entries (to check that a failed run left every file as it was).
//!
//! # Example
//!
//! ```
//! use lie_shapes::testing::scene::{Entry, snapshot, write_crafted_inputs};
//! let dir = std::env::temp_dir().join(format!("lie-doc-scene-{}", std::process::id()));
//! write_crafted_inputs(&dir, 3, 0.2)?;
//! let entries = snapshot(&dir)?;
//! assert!(matches!(entries[&dir.join("meshes/m2.obj")], Entry::File(_)));
//! assert!(matches!(entries[&dir.join("old")], Entry::Folder));
//! std::fs::remove_dir_all(&dir)?;
//! # Ok::<(), std::io::Error>(())
//! ```

use super::octahedron;
use nalgebra::Vector3;
use std::collections::BTreeMap;
use std::io;
use std::path::{Path, PathBuf};

/// The OBJ text of the given vertices and triangles, unchecked (for meshes
/// the library would refuse to build: a zero edge, a vertex no triangle
/// uses). Coordinates are written so that they read back to the bit.
///
/// # Example
///
/// ```
/// let text = lie_shapes::testing::scene::raw_obj(&[nalgebra::Vector3::new(0.1, 2.0, 3.0)], &[[0, 0, 0]]);
/// assert_eq!(text, "v 0.1 2.0 3.0\nf 1 1 1\n");
/// ```
///
/// # Panics
/// Never.
pub fn raw_obj(vertices: &[Vector3<f64>], triangles: &[[u32; 3]]) -> String {
    let mut text = String::new();
    for v in vertices {
        text.push_str(&format!("v {:?} {:?} {:?}\n", v.x, v.y, v.z));
    }
    for t in triangles {
        text.push_str(&format!("f {} {} {}\n", t[0] + 1, t[1] + 1, t[2] + 1));
    }
    text
}

/// Writes [`raw_obj`] to `path`.
///
/// # Errors
/// The I/O error of writing the file.
pub fn write_raw_obj(
    path: &Path,
    vertices: &[Vector3<f64>],
    triangles: &[[u32; 3]],
) -> io::Result<()> {
    std::fs::write(path, raw_obj(vertices, triangles))
}

/// Writes the inputs every hostile scene holds into `dir` (created):
/// `meshes/m0.obj`... (`meshes` registered octahedra, mesh `k` stretched by
/// `1 + stretch_step k`), `degenerate.obj` (triangle 0 has a zero edge),
/// `seven.obj` (a vertex more than the octahedron's six), `garbage.obj` (a
/// vertex of two coordinates), an earlier run's `old/report.md` and
/// `old.obj`, and a crafted asset folder `assets/` holding only `base.obj`.
///
/// # Errors
/// The I/O error of creating a folder or writing a file.
pub fn write_crafted_inputs(dir: &Path, meshes: usize, stretch_step: f64) -> io::Result<()> {
    std::fs::create_dir_all(dir.join("meshes"))?;
    for k in 0..meshes {
        let mesh = octahedron(1.0 + stretch_step * k as f64);
        crate::io::write_mesh(&dir.join(format!("meshes/m{k}.obj")), &mesh)
            .map_err(io::Error::other)?;
    }
    let base = octahedron(1.0);
    let mut v = base.vertices().to_vec();
    v[2] = v[0];
    write_raw_obj(&dir.join("degenerate.obj"), &v, base.triangles())?;
    let mut v = base.vertices().to_vec();
    v.push(Vector3::new(5.0, 5.0, 5.0));
    write_raw_obj(&dir.join("seven.obj"), &v, base.triangles())?;
    std::fs::write(dir.join("garbage.obj"), "v 1 2\nf 1 2 3\n")?;
    std::fs::write(dir.join("old.obj"), "an earlier mesh")?;
    std::fs::create_dir_all(dir.join("old"))?;
    std::fs::write(dir.join("old/report.md"), "an earlier good run")?;
    std::fs::create_dir_all(dir.join("assets"))?;
    crate::io::write_mesh(&dir.join("assets/base.obj"), &base).map_err(io::Error::other)
}

/// One entry of a folder's [`snapshot`].
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Entry {
    /// A folder (its entries are entries of the snapshot).
    Folder,
    /// A file, with its bytes.
    File(Vec<u8>),
    /// A symbolic link (never followed), with its target.
    Link(PathBuf),
}

/// Every entry under `dir`, hidden ones too, links as links.
///
/// # Errors
/// The I/O error of reading a folder, a file or a link.
pub fn snapshot(dir: &Path) -> io::Result<BTreeMap<PathBuf, Entry>> {
    let mut all = BTreeMap::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(folder) = stack.pop() {
        for entry in std::fs::read_dir(&folder)? {
            let path = entry?.path();
            let meta = std::fs::symlink_metadata(&path)?;
            let entry = if meta.is_symlink() {
                Entry::Link(std::fs::read_link(&path)?)
            } else if meta.is_dir() {
                stack.push(path.clone());
                Entry::Folder
            } else {
                Entry::File(std::fs::read(&path)?)
            };
            all.insert(path, entry);
        }
    }
    Ok(all)
}
