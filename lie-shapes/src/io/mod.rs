//! Reading and writing meshes: OBJ and PLY (ASCII and binary), and
//! directories of registered meshes that share one topology.

mod obj;
mod ply;
pub(crate) mod temporary;

pub use obj::{ObjOptions, obj_text, parse_obj, read_obj, read_obj_with, write_obj};
pub use ply::{PlyFormat, parse_ply, ply_bytes, read_ply, write_ply};

use crate::{Mesh, MeshError};
use std::path::{Path, PathBuf};

/// The mesh formats the writers know: [`write_mesh`] picks one by a
/// path's extension.
///
/// # Example
///
/// ```
/// use lie_shapes::io::MeshFormat;
/// assert_eq!(MeshFormat::Ply.extension(), "ply");
/// assert_eq!("OBJ".parse::<MeshFormat>(), Ok(MeshFormat::Obj));
/// assert!("stl".parse::<MeshFormat>().is_err());
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MeshFormat {
    /// OBJ text (exact: each number in its shortest round-trip form).
    Obj,
    /// Binary little-endian PLY with `double` coordinates (exact, and about
    /// half the bytes of OBJ for a MakeHuman body).
    Ply,
}

impl MeshFormat {
    /// The file extension, without the dot.
    ///
    /// # Example
    ///
    /// See [`MeshFormat`].
    ///
    /// # Panics
    /// Never.
    pub fn extension(self) -> &'static str {
        match self {
            MeshFormat::Obj => "obj",
            MeshFormat::Ply => "ply",
        }
    }
}

impl std::str::FromStr for MeshFormat {
    type Err = String;

    /// `obj` or `ply`, in any case.
    fn from_str(text: &str) -> Result<Self, String> {
        match text.to_ascii_lowercase().as_str() {
            "obj" => Ok(MeshFormat::Obj),
            "ply" => Ok(MeshFormat::Ply),
            _ => Err(format!(
                "unknown mesh format '{text}' (expected obj or ply)"
            )),
        }
    }
}

/// Reads a mesh, choosing the format by the extension (`.obj` or `.ply`).
///
/// # Errors
/// [`MeshError::Parse`] for another extension; otherwise as [`read_obj`] or
/// [`read_ply`].
///
/// # Example
///
/// ```
/// use lie_shapes::{io, Mesh};
/// use nalgebra::Vector3;
/// let mesh = Mesh::new(vec![Vector3::zeros(), Vector3::x(), Vector3::y()], vec![[0, 1, 2]])?;
/// let path = std::env::temp_dir().join("lie-shapes-doc-read-mesh.ply");
/// io::write_mesh(&path, &mesh)?;
/// assert_eq!(io::read_mesh(&path)?, mesh);
/// assert!(io::read_mesh("mesh.stl".as_ref()).is_err());
/// # std::fs::remove_file(&path).unwrap();
/// # Ok::<(), lie_shapes::MeshError>(())
/// ```
pub fn read_mesh(path: &Path) -> Result<Mesh, MeshError> {
    match extension(path).as_deref() {
        Some("obj") => read_obj(path),
        Some("ply") => read_ply(path),
        _ => Err(MeshError::parse(
            path,
            crate::error::Location::File,
            "unknown mesh format (use .obj or .ply)",
        )),
    }
}

/// Writes a mesh, choosing the format by the extension (`.obj`, or `.ply`
/// as binary little-endian).
///
/// # Errors
/// [`MeshError::Parse`] for another extension, [`MeshError::Io`] when the
/// file cannot be written.
///
/// # Example
///
/// ```
/// use lie_shapes::{io, Mesh};
/// use nalgebra::Vector3;
/// let mesh = Mesh::new(vec![Vector3::zeros(), Vector3::x(), Vector3::y()], vec![[0, 1, 2]])?;
/// let path = std::env::temp_dir().join("lie-shapes-doc-write-mesh.obj");
/// io::write_mesh(&path, &mesh)?;
/// assert_eq!(io::read_mesh(&path)?, mesh);
/// # std::fs::remove_file(&path).unwrap();
/// # Ok::<(), lie_shapes::MeshError>(())
/// ```
pub fn write_mesh(path: &Path, mesh: &Mesh) -> Result<(), MeshError> {
    write_atomically(path, &mesh_bytes(path, mesh)?)
}

/// The bytes [`write_mesh`] writes for `path`: OBJ text, or binary
/// little-endian PLY, by the extension.
///
/// # Errors
/// [`MeshError::Parse`] for another extension.
///
/// # Example
///
/// ```
/// use lie_shapes::{io, Mesh};
/// use nalgebra::Vector3;
/// let mesh = Mesh::new(vec![Vector3::zeros(), Vector3::x(), Vector3::y()], vec![[0, 1, 2]])?;
/// let bytes = io::mesh_bytes("a.ply".as_ref(), &mesh)?;
/// assert_eq!(io::parse_ply(&bytes, "a.ply".as_ref())?, mesh);
/// assert!(io::mesh_bytes("a.stl".as_ref(), &mesh).is_err());
/// # Ok::<(), lie_shapes::MeshError>(())
/// ```
pub fn mesh_bytes(path: &Path, mesh: &Mesh) -> Result<Vec<u8>, MeshError> {
    match extension(path).as_deref() {
        Some("obj") => Ok(obj_text(mesh).into_bytes()),
        Some("ply") => Ok(ply_bytes(mesh, PlyFormat::BinaryLittleEndian)),
        _ => Err(MeshError::parse(
            path,
            crate::error::Location::File,
            "unknown mesh format (use .obj or .ply)",
        )),
    }
}

/// Registered meshes: one topology, read from a directory.
///
/// # Example
///
/// ```
/// use lie_shapes::{io, Mesh};
/// use nalgebra::Vector3;
/// let dir = std::env::temp_dir().join("lie-shapes-doc-registered");
/// std::fs::create_dir_all(&dir).unwrap();
/// let mesh = Mesh::new(vec![Vector3::zeros(), Vector3::x(), Vector3::y()], vec![[0, 1, 2]])?;
/// io::write_mesh(&dir.join("a.obj"), &mesh)?;
/// io::write_mesh(&dir.join("b.ply"), &mesh)?;
/// let set = io::read_registered(&dir)?;
/// assert_eq!(set.meshes.len(), 2);
/// assert_eq!(set.paths[0].file_name().unwrap(), "a.obj");
/// # std::fs::remove_dir_all(&dir).unwrap();
/// # Ok::<(), lie_shapes::MeshError>(())
/// ```
#[derive(Clone, Debug)]
pub struct RegisteredMeshes {
    /// The files, sorted by name.
    pub paths: Vec<PathBuf>,
    /// Their meshes, in the same order.
    pub meshes: Vec<Mesh>,
}

/// Reads every `.obj` and `.ply` file of a directory (sorted by name) and
/// checks that all share the first one's topology.
///
/// # Errors
/// [`MeshError::Io`] when the directory or a file cannot be read (a
/// `.obj`/`.ply` entry that is a dangling link, say),
/// [`MeshError::EmptyDirectory`] when it holds no mesh file, a parse error
/// naming the file, or [`MeshError::TopologyMismatch`] naming the file that
/// differs and how.
pub fn read_registered(directory: &Path) -> Result<RegisteredMeshes, MeshError> {
    let paths = registered_paths(directory)?;
    let template = read_mesh(&paths[0])?;
    let mut meshes = vec![template];
    for path in &paths[1..] {
        meshes.push(read_registered_mesh(path, &meshes[0], &paths[0])?);
    }
    Ok(RegisteredMeshes { paths, meshes })
}

/// The `.obj` and `.ply` files of a directory, sorted by name (what
/// [`read_registered`] reads), none of them read.
///
/// # Errors
/// As [`read_registered`], for listing: [`MeshError::Io`] and
/// [`MeshError::EmptyDirectory`].
///
/// # Panics
/// Never.
///
/// # Example
///
/// ```
/// use lie_shapes::{Mesh, io};
/// use nalgebra::Vector3;
/// let dir = std::env::temp_dir().join(format!("lie-shapes-paths-doc-{}", std::process::id()));
/// std::fs::create_dir_all(&dir).unwrap();
/// let mesh = Mesh::new(vec![Vector3::zeros(), Vector3::x(), Vector3::y()], vec![[0, 1, 2]])?;
/// io::write_mesh(&dir.join("b.ply"), &mesh)?;
/// io::write_mesh(&dir.join("a.obj"), &mesh)?;
/// let paths = io::registered_paths(&dir)?;
/// assert_eq!(paths, [dir.join("a.obj"), dir.join("b.ply")]);
/// # std::fs::remove_dir_all(&dir).unwrap();
/// # Ok::<(), lie_shapes::MeshError>(())
/// ```
pub fn registered_paths(directory: &Path) -> Result<Vec<PathBuf>, MeshError> {
    let mut paths = Vec::new();
    for entry in std::fs::read_dir(directory).map_err(|e| MeshError::io(directory, e))? {
        let path = entry.map_err(|e| MeshError::io(directory, e))?.path();
        if !matches!(extension(&path).as_deref(), Some("obj" | "ply")) {
            continue;
        }
        // A mesh file that cannot be looked at (a dangling link, say) is an
        // error, not a mesh fewer; a folder named `x.obj` is no mesh file.
        let meta = std::fs::metadata(&path).map_err(|e| {
            let dangling = e.kind() == std::io::ErrorKind::NotFound;
            let e = if dangling {
                std::io::Error::new(e.kind(), "a symbolic link to nothing")
            } else {
                e
            };
            MeshError::io(&path, e)
        })?;
        if !meta.is_dir() {
            paths.push(path);
        }
    }
    paths.sort();
    if paths.is_empty() {
        return Err(MeshError::EmptyDirectory {
            path: directory.to_path_buf(),
        });
    }
    Ok(paths)
}

/// The mesh of `path`, checked to have the topology of `template` (read
/// from `template_path`).
///
/// # Errors
/// A read or parse error naming the file, or [`MeshError::TopologyMismatch`]
/// naming it and how it differs.
///
/// # Panics
/// Never.
///
/// # Example
///
/// ```
/// use lie_shapes::{Mesh, io};
/// use nalgebra::Vector3;
/// let dir = std::env::temp_dir().join(format!("lie-shapes-checked-doc-{}", std::process::id()));
/// std::fs::create_dir_all(&dir).unwrap();
/// let one = Mesh::new(vec![Vector3::zeros(), Vector3::x(), Vector3::y()], vec![[0, 1, 2]])?;
/// let other = Mesh::new(vec![Vector3::zeros(), Vector3::x(), Vector3::y()], vec![[0, 2, 1]])?;
/// io::write_mesh(&dir.join("other.obj"), &other)?;
/// let refused = io::read_registered_mesh(&dir.join("other.obj"), &one, &dir.join("one.obj"));
/// assert!(refused.unwrap_err().to_string().contains("other.obj"));
/// # std::fs::remove_dir_all(&dir).unwrap();
/// # Ok::<(), lie_shapes::MeshError>(())
/// ```
pub fn read_registered_mesh(
    path: &Path,
    template: &Mesh,
    template_path: &Path,
) -> Result<Mesh, MeshError> {
    let mesh = read_mesh(path)?;
    match template.topology_difference(&mesh) {
        Some(reason) => Err(MeshError::TopologyMismatch {
            path: path.to_path_buf(),
            template: template_path.to_path_buf(),
            reason,
        }),
        None => Ok(mesh),
    }
}

fn extension(path: &Path) -> Option<String> {
    path.extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase)
}

pub(crate) fn read_bytes(path: &Path) -> Result<Vec<u8>, MeshError> {
    std::fs::read(path).map_err(|e| MeshError::io(path, e))
}

/// The longest text `push_number` writes for a finite `f64`
/// (`-2.2250738585072014e-308`).
pub const MAX_NUMBER_TEXT: usize = 24;

/// Appends `x` in the shorter of its plain and exponent forms, both of which
/// read back to the same bits (the plain form alone spells out every digit of
/// `1e-300`).
pub(crate) fn push_number(out: &mut String, x: f64) {
    use std::fmt::Write as _;
    let start = out.len();
    let _ = write!(out, "{x}");
    if out.len() - start > 17 {
        let exponent = format!("{x:e}");
        if exponent.len() < out.len() - start {
            out.truncate(start);
            out.push_str(&exponent);
        }
    }
}

/// `x` as `push_number` writes it: for messages, where `1e300` must not
/// print 301 digits.
///
/// # Example
///
/// ```
/// assert_eq!(lie_shapes::io::number_text(1e300), "1e300");
/// assert_eq!(lie_shapes::io::number_text(0.25), "0.25");
/// ```
pub fn number_text(x: f64) -> String {
    let mut text = String::new();
    push_number(&mut text, x);
    text
}

/// An upper bound of the bytes of [`obj_text`] of a mesh with `vertices`
/// vertices and `triangles` triangles: `v` lines of three numbers of at most
/// [`MAX_NUMBER_TEXT`] bytes, `f` lines of three indices of the digits of
/// `vertices`.
///
/// # Example
///
/// ```
/// use lie_shapes::{io, Mesh};
/// use nalgebra::Vector3;
/// let tiny = Vector3::repeat(-2.2250738585072014e-308);
/// let mesh = Mesh::new(vec![tiny, Vector3::x(), Vector3::y()], vec![[0, 1, 2]])?;
/// assert!(io::obj_text(&mesh).len() as u128 <= io::obj_size_bound(3, 1));
/// # Ok::<(), lie_shapes::MeshError>(())
/// ```
pub fn obj_size_bound(vertices: usize, triangles: usize) -> u128 {
    let digits = vertices.max(1).to_string().len();
    let vertex_line = 2 + 3 * MAX_NUMBER_TEXT + 2 + 1;
    let face_line = 2 + 3 * digits + 2 + 1;
    (vertices as u128) * (vertex_line as u128) + (triangles as u128) * (face_line as u128)
}

/// `text` without a leading UTF-8 byte-order mark (which some editors write
/// at the start of text files, and which is no part of the content).
///
/// # Example
///
/// ```
/// assert_eq!(lie_shapes::io::strip_byte_order_mark("\u{feff}v 1 2 3"), "v 1 2 3");
/// assert_eq!(lie_shapes::io::strip_byte_order_mark("v 1 2 3"), "v 1 2 3");
/// ```
pub fn strip_byte_order_mark(text: &str) -> &str {
    text.strip_prefix('\u{feff}').unwrap_or(text)
}

/// Writes `bytes` to a temporary file beside `path`, then renames it over
/// `path`, so that no half-written file is ever left under the final name.
///
/// The temporary name is short (`.lie-PID-N.tmp`, whatever the target's
/// length), so that any legal file name can be written, and the file is
/// locked while it is written, so that the `lie-bodies` program can tell a
/// dead writer's leftover from a live one's; every error names `path`, the
/// file the caller asked for, not the temporary one.
pub(crate) fn write_atomically(path: &Path, bytes: &[u8]) -> Result<(), MeshError> {
    use std::io::Write as _;
    let (temporary, mut file) =
        temporary::create_locked_file(path).map_err(|e| MeshError::io(path, e))?;
    let written = file
        .write_all(bytes)
        .and_then(|()| std::fs::rename(&temporary, path));
    written.map_err(|e| {
        let _ = std::fs::remove_file(&temporary);
        MeshError::io(path, e)
    })
}
