//! Wavefront OBJ: vertices (`v`) and faces (`f`), quads and polygons
//! triangulated as fans `(a, b, c), (a, c, d), ...`.
//!
//! Texture coordinates, normals, smoothing groups and materials (`vt`, `vn`,
//! `vp`, `s`, `usemtl`, `mtllib`, `o`) carry no geometry and are skipped;
//! `g` selects groups (see [`ObjOptions`]). Any other keyword, including the
//! line and point elements `l` and `p`, is an error naming its line: nothing
//! is dropped silently.

use super::{read_bytes, write_atomically};
use crate::error::Location;
use crate::{Mesh, MeshError};
use nalgebra::Vector3;
use std::path::Path;

/// What to read from an OBJ file.
///
/// # Example
///
/// ```
/// use lie_shapes::io::ObjOptions;
/// let body = ObjOptions { group: Some("body".into()) };
/// assert_eq!(ObjOptions::default().group, None);
/// # let _ = body;
/// ```
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct ObjOptions {
    /// Read only the faces of this group (`g NAME`), and only the vertices
    /// they use, keeping their order. `None`: every face and vertex.
    pub group: Option<String>,
}

/// Reads an OBJ file (all groups).
///
/// # Errors
/// [`MeshError::Io`] when the file cannot be read, [`MeshError::Parse`] with
/// the line for malformed content, [`MeshError::Invalid`] for an invalid mesh.
///
/// # Example
///
/// ```
/// let path = std::env::temp_dir().join("lie-shapes-doc-read-obj.obj");
/// std::fs::write(&path, "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n").unwrap();
/// let mesh = lie_shapes::io::read_obj(&path)?;
/// assert_eq!(mesh.triangles(), &[[0, 1, 2], [0, 2, 3]]);
/// # std::fs::remove_file(&path).unwrap();
/// # Ok::<(), lie_shapes::MeshError>(())
/// ```
pub fn read_obj(path: &Path) -> Result<Mesh, MeshError> {
    read_obj_with(path, &ObjOptions::default())
}

/// Reads an OBJ file with options (e.g. one group).
///
/// # Errors
/// As [`read_obj`]; also [`MeshError::Parse`] when the group has no faces.
///
/// # Example
///
/// ```
/// use lie_shapes::io::{read_obj_with, ObjOptions};
/// let path = std::env::temp_dir().join("lie-shapes-doc-read-obj-with.obj");
/// std::fs::write(&path, "v 9 9 9\nv 0 0 0\nv 1 0 0\nv 0 1 0\ng a\nf 2 3 4\ng b\nf 1 2 3\n").unwrap();
/// let a = read_obj_with(&path, &ObjOptions { group: Some("a".into()) })?;
/// assert_eq!(a.vertex_count(), 3);
/// assert_eq!(a.triangles(), &[[0, 1, 2]]);
/// # std::fs::remove_file(&path).unwrap();
/// # Ok::<(), lie_shapes::MeshError>(())
/// ```
pub fn read_obj_with(path: &Path, options: &ObjOptions) -> Result<Mesh, MeshError> {
    parse_obj(&read_bytes(path)?, path, options)
}

/// Parses OBJ content; `path` only names the source in errors.
///
/// # Errors
/// As [`read_obj_with`], less I/O.
///
/// # Example
///
/// ```
/// use lie_shapes::io::{parse_obj, ObjOptions};
/// let err = parse_obj(b"v 0 0 0\nv 1 0 x\n", "mem.obj".as_ref(), &ObjOptions::default()).unwrap_err();
/// assert_eq!(err.to_string(), "mem.obj, line 2: coordinate 'x' is not a number");
/// ```
pub fn parse_obj(bytes: &[u8], path: &Path, options: &ObjOptions) -> Result<Mesh, MeshError> {
    let text = std::str::from_utf8(bytes).map_err(|e| {
        MeshError::parse(
            path,
            Location::Byte(e.valid_up_to()),
            "the file is not UTF-8 text",
        )
    })?;
    let text = super::strip_byte_order_mark(text);
    let mut vertices: Vec<Vector3<f64>> = Vec::new();
    let mut triangles: Vec<[u32; 3]> = Vec::new();
    let mut in_group = options.group.is_none();
    for (number, line) in text.lines().enumerate() {
        let at = Location::Line(number + 1);
        let line = line.split('#').next().unwrap_or("");
        let mut tokens = line.split_whitespace();
        let Some(keyword) = tokens.next() else {
            continue;
        };
        match keyword {
            "v" => vertices.push(parse_vertex(&mut tokens, path, &at)?),
            "f" => {
                let corners = parse_face(tokens, vertices.len(), path, &at)?;
                if in_group {
                    triangles.extend(
                        (1..corners.len() - 1).map(|k| [corners[0], corners[k], corners[k + 1]]),
                    );
                }
            }
            "g" => {
                if let Some(wanted) = &options.group {
                    in_group = tokens.any(|name| name == wanted);
                }
            }
            "vt" | "vn" | "vp" | "s" | "usemtl" | "mtllib" | "o" => {}
            other => {
                return Err(MeshError::parse(
                    path,
                    at,
                    format!("unsupported keyword '{other}'"),
                ));
            }
        }
    }
    if triangles.is_empty() {
        let what = match &options.group {
            Some(group) => format!("group '{group}' has no faces"),
            None => "the file has no faces".to_string(),
        };
        return Err(MeshError::parse(path, Location::File, what));
    }
    if options.group.is_some() {
        compact(&mut vertices, &mut triangles);
    }
    Mesh::new(vertices, triangles)
        .map_err(|e| MeshError::parse(path, Location::File, e.to_string()))
}

fn parse_vertex<'a>(
    tokens: &mut impl Iterator<Item = &'a str>,
    path: &Path,
    at: &Location,
) -> Result<Vector3<f64>, MeshError> {
    let mut coordinate = || -> Result<f64, MeshError> {
        let token = tokens
            .next()
            .ok_or_else(|| MeshError::parse(path, *at, "a vertex needs three coordinates"))?;
        let value: f64 = token.parse().map_err(|_| {
            MeshError::parse(path, *at, format!("coordinate '{token}' is not a number"))
        })?;
        if value.is_finite() {
            Ok(value)
        } else {
            Err(MeshError::parse(
                path,
                *at,
                format!("coordinate '{token}' is not finite"),
            ))
        }
    };
    Ok(Vector3::new(coordinate()?, coordinate()?, coordinate()?))
}

fn parse_face<'a>(
    tokens: impl Iterator<Item = &'a str>,
    vertex_count: usize,
    path: &Path,
    at: &Location,
) -> Result<Vec<u32>, MeshError> {
    let corners = tokens
        .map(|token| {
            let index_text = token.split('/').next().unwrap_or("");
            let index: i64 = index_text.parse().map_err(|_| {
                MeshError::parse(path, *at, format!("face index '{token}' is not an integer"))
            })?;
            // OBJ indices are 1-based; negative ones count back from the last vertex.
            let resolved = if index > 0 {
                index - 1
            } else {
                vertex_count as i64 + index
            };
            if index == 0 || resolved < 0 || resolved >= vertex_count as i64 {
                return Err(MeshError::parse(
                    path,
                    *at,
                    format!("face index {index} is out of range ({vertex_count} vertices so far)"),
                ));
            }
            Ok(resolved as u32)
        })
        .collect::<Result<Vec<u32>, MeshError>>()?;
    if corners.len() < 3 {
        return Err(MeshError::parse(
            path,
            *at,
            format!(
                "a face needs at least three vertices, found {}",
                corners.len()
            ),
        ));
    }
    Ok(corners)
}

/// Keeps only the vertices the triangles use, in their order, and renumbers.
fn compact(vertices: &mut Vec<Vector3<f64>>, triangles: &mut [[u32; 3]]) {
    let mut new_index = vec![u32::MAX; vertices.len()];
    for &i in triangles.iter().flatten() {
        new_index[i as usize] = 0;
    }
    let mut kept = Vec::new();
    for (old, slot) in new_index.iter_mut().enumerate() {
        if *slot == 0 {
            *slot = kept.len() as u32;
            kept.push(vertices[old]);
        }
    }
    for i in triangles.iter_mut().flatten() {
        *i = new_index[*i as usize];
    }
    *vertices = kept;
}

/// The mesh as OBJ text (coordinates printed to round-trip exactly, in the
/// shorter of the plain and the exponent form: at most 24 bytes each).
///
/// # Example
///
/// ```
/// use lie_shapes::{io::obj_text, Mesh};
/// use nalgebra::Vector3;
/// let mesh = Mesh::new(vec![Vector3::zeros(), Vector3::x(), Vector3::y()], vec![[0, 1, 2]])?;
/// assert_eq!(obj_text(&mesh), "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
/// # Ok::<(), lie_shapes::MeshError>(())
/// ```
pub fn obj_text(mesh: &Mesh) -> String {
    use std::fmt::Write;
    let mut out = String::with_capacity(mesh.vertex_count() * 40 + mesh.triangle_count() * 24);
    for v in mesh.vertices() {
        out.push('v');
        for x in [v[0], v[1], v[2]] {
            out.push(' ');
            super::push_number(&mut out, x);
        }
        out.push('\n');
    }
    for [a, b, c] in mesh.triangles() {
        let _ = writeln!(out, "f {} {} {}", a + 1, b + 1, c + 1);
    }
    out
}

/// Writes the mesh as an OBJ file (through a temporary file, then a rename).
///
/// # Errors
/// [`MeshError::Io`] when the file cannot be written.
///
/// # Example
///
/// ```
/// use lie_shapes::{io, Mesh};
/// use nalgebra::Vector3;
/// let mesh = Mesh::new(vec![Vector3::zeros(), Vector3::x(), Vector3::y()], vec![[0, 1, 2]])?;
/// let path = std::env::temp_dir().join("lie-shapes-doc-write.obj");
/// io::write_obj(&path, &mesh)?;
/// assert_eq!(io::read_obj(&path)?, mesh);
/// # std::fs::remove_file(&path).unwrap();
/// # Ok::<(), lie_shapes::MeshError>(())
/// ```
pub fn write_obj(path: &Path, mesh: &Mesh) -> Result<(), MeshError> {
    write_atomically(path, obj_text(mesh).as_bytes())
}
