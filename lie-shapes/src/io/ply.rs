//! Stanford PLY, ASCII and binary (both byte orders): the `vertex` element's
//! `x`, `y`, `z` and the `face` element's index list (`vertex_indices` or
//! `vertex_index`); polygons are triangulated as fans. Other properties and
//! elements are read past. Element counts are checked against the bytes left,
//! so a header that claims billions of elements fails at once instead of
//! allocating.

use super::{read_bytes, write_atomically};
use crate::error::Location;
use crate::{Mesh, MeshError};
use nalgebra::Vector3;
use std::path::Path;

/// The encoding of a PLY file's body.
///
/// # Example
///
/// ```
/// assert_ne!(lie_shapes::io::PlyFormat::Ascii, lie_shapes::io::PlyFormat::BinaryLittleEndian);
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PlyFormat {
    /// Text.
    Ascii,
    /// Binary, little-endian.
    BinaryLittleEndian,
    /// Binary, big-endian.
    BinaryBigEndian,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Scalar {
    I8,
    U8,
    I16,
    U16,
    I32,
    U32,
    F32,
    F64,
}

impl Scalar {
    fn parse(name: &str) -> Option<Scalar> {
        Some(match name {
            "char" | "int8" => Scalar::I8,
            "uchar" | "uint8" => Scalar::U8,
            "short" | "int16" => Scalar::I16,
            "ushort" | "uint16" => Scalar::U16,
            "int" | "int32" => Scalar::I32,
            "uint" | "uint32" => Scalar::U32,
            "float" | "float32" => Scalar::F32,
            "double" | "float64" => Scalar::F64,
            _ => return None,
        })
    }

    fn size(self) -> usize {
        match self {
            Scalar::I8 | Scalar::U8 => 1,
            Scalar::I16 | Scalar::U16 => 2,
            Scalar::I32 | Scalar::U32 | Scalar::F32 => 4,
            Scalar::F64 => 8,
        }
    }
}

#[derive(Clone, Debug)]
enum Property {
    Scalar {
        name: String,
        kind: Scalar,
    },
    List {
        name: String,
        count: Scalar,
        item: Scalar,
    },
}

#[derive(Clone, Debug)]
struct Element {
    name: String,
    count: usize,
    properties: Vec<Property>,
}

/// Reads a PLY file.
///
/// # Errors
/// [`MeshError::Io`] when the file cannot be read, [`MeshError::Parse`] with
/// the line (header, ASCII body) or byte offset (binary body) for malformed
/// content, [`MeshError::Invalid`] for an invalid mesh.
///
/// # Example
///
/// ```
/// let path = std::env::temp_dir().join("lie-shapes-doc-read.ply");
/// let text = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
/// std::fs::write(&path, text).unwrap();
/// assert_eq!(lie_shapes::io::read_ply(&path)?.triangles(), &[[0, 1, 2]]);
/// # std::fs::remove_file(&path).unwrap();
/// # Ok::<(), lie_shapes::MeshError>(())
/// ```
pub fn read_ply(path: &Path) -> Result<Mesh, MeshError> {
    parse_ply(&read_bytes(path)?, path)
}

/// Parses PLY content; `path` only names the source in errors.
///
/// # Errors
/// As [`read_ply`], less I/O.
///
/// # Example
///
/// ```
/// let err = lie_shapes::io::parse_ply(b"ply\nformat ascii 1.0\nelement vertex 99999999999\nend_header\n", "m.ply".as_ref()).unwrap_err();
/// assert!(err.to_string().contains("line 3"));
/// ```
pub fn parse_ply(bytes: &[u8], path: &Path) -> Result<Mesh, MeshError> {
    let (format, elements, body_start, body_line) = parse_header(bytes, path)?;
    let mut reader = body_reader(format, bytes, body_start, body_line, path)?;
    let mut body = Body::default();
    for element in &elements {
        body.read_element(element, reader.as_mut(), path)?;
    }
    let mut triangles: Vec<[u32; 3]> = Vec::new();
    for (start, n, location) in &body.faces {
        let indices = &body.face_indices[*start..start + n];
        triangles.extend(fan(indices, body.vertices.len(), path, *location)?);
    }
    if !body.saw_faces || triangles.is_empty() {
        return Err(MeshError::parse(
            path,
            Location::File,
            "the file has no faces",
        ));
    }
    Mesh::new(body.vertices, triangles)
        .map_err(|e| MeshError::parse(path, Location::File, e.to_string()))
}

/// The reader of the body after the header, in the header's format.
fn body_reader<'a>(
    format: PlyFormat,
    bytes: &'a [u8],
    body_start: usize,
    body_line: usize,
    path: &'a Path,
) -> Result<Box<dyn ValueReader + 'a>, MeshError> {
    let body = &bytes[body_start..];
    let binary = |little| -> Box<dyn ValueReader + 'a> {
        Box::new(BinaryReader {
            bytes: body,
            offset: 0,
            start: body_start,
            little,
            path,
        })
    };
    Ok(match format {
        PlyFormat::Ascii => Box::new(AsciiReader::new(body, body_line, path)?),
        PlyFormat::BinaryLittleEndian => binary(true),
        PlyFormat::BinaryBigEndian => binary(false),
    })
}

/// What the body's elements gave: the vertices, and the faces to triangulate
/// once every vertex is read (a file may give its face element before its
/// vertex element): their indices, flat, and per face where its list
/// starts, its length and its place in the file.
#[derive(Default)]
struct Body {
    vertices: Vec<Vector3<f64>>,
    face_indices: Vec<f64>,
    faces: Vec<(usize, usize, Location)>,
    saw_faces: bool,
}

/// Where an element's parts are: the vertex coordinates' properties (for
/// the vertex element) and the face list's property (for the face element).
struct Roles {
    xyz: Option<[usize; 3]>,
    face_list: Option<usize>,
}

impl Roles {
    fn of(element: &Element, path: &Path) -> Result<Roles, MeshError> {
        let position_of = |wanted: &str| {
            element
                .properties
                .iter()
                .position(|p| matches!(p, Property::Scalar { name, .. } if name == wanted))
        };
        let xyz = if element.name == "vertex" {
            match [position_of("x"), position_of("y"), position_of("z")] {
                [Some(x), Some(y), Some(z)] => Some([x, y, z]),
                _ => {
                    return Err(MeshError::parse(
                        path,
                        Location::File,
                        "the vertex element lacks x, y or z",
                    ));
                }
            }
        } else {
            None
        };
        let list = element.properties.iter().position(
            |p| matches!(p, Property::List { name, .. } if name == "vertex_indices" || name == "vertex_index"),
        );
        let face_list = if element.name == "face" { list } else { None };
        Ok(Roles { xyz, face_list })
    }
}

impl Body {
    /// Reads every item of `element`, keeping what a mesh needs.
    fn read_element(
        &mut self,
        element: &Element,
        reader: &mut dyn ValueReader,
        path: &Path,
    ) -> Result<(), MeshError> {
        let roles = Roles::of(element, path)?;
        self.saw_faces |= roles.face_list.is_some();
        if roles.xyz.is_some() {
            self.vertices.reserve(element.count);
        }
        for _ in 0..element.count {
            let mut position = [0.0; 3];
            for (k, property) in element.properties.iter().enumerate() {
                match property {
                    Property::Scalar { kind, .. } => {
                        let value = reader.scalar(*kind)?;
                        if let Some(axis) =
                            roles.xyz.and_then(|xyz| xyz.iter().position(|&p| p == k))
                        {
                            position[axis] = value;
                        }
                    }
                    Property::List { count, item, .. } => {
                        let keep = roles.face_list == Some(k);
                        self.read_list(*count, *item, keep, reader, path)?;
                    }
                }
            }
            if roles.xyz.is_some() {
                if position.iter().any(|c| !c.is_finite()) {
                    return Err(MeshError::parse(
                        path,
                        reader.last_location(),
                        format!("vertex {} is not finite", self.vertices.len()),
                    ));
                }
                self.vertices.push(Vector3::from(position));
            }
        }
        Ok(())
    }

    /// Reads one list property's value, kept as a face when `keep`.
    fn read_list(
        &mut self,
        count: Scalar,
        item: Scalar,
        keep: bool,
        reader: &mut dyn ValueReader,
        path: &Path,
    ) -> Result<(), MeshError> {
        let location = reader.location();
        let n = reader.scalar(count)?;
        if !(n >= 0.0 && n.fract() == 0.0) {
            return Err(MeshError::parse(
                path,
                location,
                format!("list length {n} is not a count"),
            ));
        }
        let n = n as usize;
        if !reader.has_room(n, item) {
            return Err(MeshError::parse(
                path,
                location,
                format!("a list of {n} items runs past the end of the file"),
            ));
        }
        let start = self.face_indices.len();
        for _ in 0..n {
            let value = reader.scalar(item)?;
            if keep {
                self.face_indices.push(value);
            }
        }
        if keep {
            self.faces.push((start, n, location));
        }
        Ok(())
    }
}

/// The fan triangulation of one face's index list.
fn fan(
    indices: &[f64],
    vertex_count: usize,
    path: &Path,
    at: Location,
) -> Result<Vec<[u32; 3]>, MeshError> {
    if indices.len() < 3 {
        return Err(MeshError::parse(
            path,
            at,
            format!(
                "a face needs at least three vertices, found {}",
                indices.len()
            ),
        ));
    }
    let corners = indices
        .iter()
        .map(|&i| {
            if i >= 0.0 && i.fract() == 0.0 && (i as usize) < vertex_count {
                Ok(i as u32)
            } else {
                Err(MeshError::parse(
                    path,
                    at,
                    format!("face index {i} is out of range ({vertex_count} vertices)"),
                ))
            }
        })
        .collect::<Result<Vec<u32>, MeshError>>()?;
    Ok((1..corners.len() - 1)
        .map(|k| [corners[0], corners[k], corners[k + 1]])
        .collect())
}

type Header = (PlyFormat, Vec<Element>, usize, usize);

fn parse_header(bytes: &[u8], path: &Path) -> Result<Header, MeshError> {
    let mut offset = 0;
    let mut line_number = 0;
    let mut header = HeaderLines::default();
    loop {
        let rest = &bytes[offset..];
        let end = rest.iter().position(|&b| b == b'\n').ok_or_else(|| {
            MeshError::parse(
                path,
                Location::Line(line_number + 1),
                "the header does not end (no end_header)",
            )
        })?;
        line_number += 1;
        let at = Location::Line(line_number);
        let line = std::str::from_utf8(&rest[..end])
            .map_err(|_| MeshError::parse(path, at, "the header is not text"))?
            .trim_end_matches('\r');
        offset += end + 1;
        if line_number == 1 {
            // A byte-order mark before the magic is no part of it.
            if super::strip_byte_order_mark(line) != "ply" {
                return Err(MeshError::parse(
                    path,
                    at,
                    "not a PLY file (the first line is not 'ply')",
                ));
            }
            continue;
        }
        let error = |message: String| MeshError::parse(path, at, message);
        if header.read(line, bytes.len()).map_err(error)? {
            break;
        }
    }
    let format = header
        .format
        .ok_or_else(|| MeshError::parse(path, Location::File, "the header has no format line"))?;
    if !header.elements.iter().any(|e| e.name == "vertex") {
        return Err(MeshError::parse(
            path,
            Location::File,
            "the header has no vertex element",
        ));
    }
    Ok((format, header.elements, offset, line_number + 1))
}

/// The header read so far: its format and elements.
#[derive(Default)]
struct HeaderLines {
    format: Option<PlyFormat>,
    elements: Vec<Element>,
}

impl HeaderLines {
    /// Takes one header line after the magic (`file_size`: the file's bytes);
    /// `Ok(true)` at `end_header`, `Err` with what is wrong in the line.
    fn read(&mut self, line: &str, file_size: usize) -> Result<bool, String> {
        let tokens: Vec<&str> = line.split_whitespace().collect();
        match tokens.as_slice() {
            [] | ["comment", ..] | ["obj_info", ..] => {}
            ["format", kind, version] => self.format = Some(body_format(kind, version)?),
            ["element", name, count] => {
                let count: usize = count
                    .parse()
                    .map_err(|_| format!("element count '{count}' is not a count"))?;
                // Every element takes at least one byte: more than the file holds is a lie.
                if count > file_size {
                    return Err(format!(
                        "element '{name}' claims {count} items, more than the file's {file_size} bytes"
                    ));
                }
                self.elements.push(Element {
                    name: name.to_string(),
                    count,
                    properties: Vec::new(),
                });
            }
            ["property", "list", count, item, name] => {
                let (Some(count), Some(item)) = (Scalar::parse(count), Scalar::parse(item)) else {
                    return Err("unknown property type".into());
                };
                self.last_element()?.properties.push(Property::List {
                    name: name.to_string(),
                    count,
                    item,
                });
            }
            ["property", kind, name] => {
                let kind =
                    Scalar::parse(kind).ok_or_else(|| format!("unknown property type '{kind}'"))?;
                self.last_element()?.properties.push(Property::Scalar {
                    name: name.to_string(),
                    kind,
                });
            }
            ["end_header"] => return Ok(true),
            _ => return Err(format!("unexpected header line '{line}'")),
        }
        Ok(false)
    }

    /// The element a property line belongs to.
    fn last_element(&mut self) -> Result<&mut Element, String> {
        self.elements
            .last_mut()
            .ok_or_else(|| "a property before any element".to_string())
    }
}

/// The body's format of a `format KIND VERSION` line.
fn body_format(kind: &str, version: &str) -> Result<PlyFormat, String> {
    if version != "1.0" {
        return Err(format!("unsupported PLY version {version}"));
    }
    match kind {
        "ascii" => Ok(PlyFormat::Ascii),
        "binary_little_endian" => Ok(PlyFormat::BinaryLittleEndian),
        "binary_big_endian" => Ok(PlyFormat::BinaryBigEndian),
        other => Err(format!("unknown format '{other}'")),
    }
}

/// Reads the body's values one at a time.
trait ValueReader {
    fn scalar(&mut self, kind: Scalar) -> Result<f64, MeshError>;
    /// Where the next value is.
    fn location(&self) -> Location;
    /// Where the last value read is (in ASCII its line: the element that
    /// ended there is on it, not on the next one's).
    fn last_location(&self) -> Location {
        self.location()
    }
    /// Whether `n` more values of `kind` can remain.
    fn has_room(&self, n: usize, kind: Scalar) -> bool;
}

struct BinaryReader<'a> {
    bytes: &'a [u8],
    offset: usize,
    start: usize,
    little: bool,
    path: &'a Path,
}

impl BinaryReader<'_> {
    fn take<const N: usize>(&mut self) -> Result<[u8; N], MeshError> {
        let chunk = self
            .bytes
            .get(self.offset..self.offset + N)
            .ok_or_else(|| {
                MeshError::parse(self.path, self.location(), "the file ends inside the data")
            })?;
        self.offset += N;
        let mut array: [u8; N] = chunk.try_into().unwrap_or([0; N]);
        if !self.little {
            array.reverse();
        }
        Ok(array)
    }
}

impl ValueReader for BinaryReader<'_> {
    fn scalar(&mut self, kind: Scalar) -> Result<f64, MeshError> {
        Ok(match kind {
            Scalar::I8 => f64::from(i8::from_le_bytes(self.take()?)),
            Scalar::U8 => f64::from(u8::from_le_bytes(self.take()?)),
            Scalar::I16 => f64::from(i16::from_le_bytes(self.take()?)),
            Scalar::U16 => f64::from(u16::from_le_bytes(self.take()?)),
            Scalar::I32 => f64::from(i32::from_le_bytes(self.take()?)),
            Scalar::U32 => f64::from(u32::from_le_bytes(self.take()?)),
            Scalar::F32 => f64::from(f32::from_le_bytes(self.take()?)),
            Scalar::F64 => f64::from_le_bytes(self.take()?),
        })
    }

    fn location(&self) -> Location {
        Location::Byte(self.start + self.offset)
    }

    fn has_room(&self, n: usize, kind: Scalar) -> bool {
        n.saturating_mul(kind.size()) <= self.bytes.len() - self.offset
    }
}

struct AsciiReader<'a> {
    tokens: Vec<(&'a str, usize)>,
    next: usize,
    path: &'a Path,
    last_line: usize,
}

impl<'a> AsciiReader<'a> {
    fn new(body: &'a [u8], first_line: usize, path: &'a Path) -> Result<Self, MeshError> {
        let text = std::str::from_utf8(body).map_err(|e| {
            MeshError::parse(
                path,
                Location::Byte(e.valid_up_to()),
                "the ASCII body is not text",
            )
        })?;
        let tokens = text
            .lines()
            .enumerate()
            .flat_map(|(i, line)| line.split_whitespace().map(move |t| (t, first_line + i)))
            .collect();
        Ok(AsciiReader {
            tokens,
            next: 0,
            path,
            last_line: first_line,
        })
    }
}

impl ValueReader for AsciiReader<'_> {
    fn scalar(&mut self, kind: Scalar) -> Result<f64, MeshError> {
        let (token, line) = *self.tokens.get(self.next).ok_or_else(|| {
            MeshError::parse(
                self.path,
                Location::Line(self.last_line),
                "the file ends inside the data",
            )
        })?;
        self.next += 1;
        self.last_line = line;
        let value: f64 = token.parse().map_err(|_| {
            MeshError::parse(
                self.path,
                Location::Line(line),
                format!("'{token}' is not a number"),
            )
        })?;
        let integral = !matches!(kind, Scalar::F32 | Scalar::F64);
        if integral && value.fract() != 0.0 {
            return Err(MeshError::parse(
                self.path,
                Location::Line(line),
                format!("'{token}' is not an integer"),
            ));
        }
        Ok(value)
    }

    fn last_location(&self) -> Location {
        Location::Line(self.last_line)
    }

    fn location(&self) -> Location {
        let line = self
            .tokens
            .get(self.next)
            .map_or(self.last_line, |&(_, l)| l);
        Location::Line(line)
    }

    fn has_room(&self, n: usize, _kind: Scalar) -> bool {
        n <= self.tokens.len() - self.next
    }
}

/// The mesh as PLY bytes: `double` coordinates, `uint` indices.
///
/// # Example
///
/// ```
/// use lie_shapes::{io, Mesh};
/// use nalgebra::Vector3;
/// let mesh = Mesh::new(vec![Vector3::zeros(), Vector3::x(), Vector3::y()], vec![[0, 1, 2]])?;
/// for format in [io::PlyFormat::Ascii, io::PlyFormat::BinaryLittleEndian, io::PlyFormat::BinaryBigEndian] {
///     let bytes = io::ply_bytes(&mesh, format);
///     assert_eq!(io::parse_ply(&bytes, "m.ply".as_ref())?, mesh);
/// }
/// # Ok::<(), lie_shapes::MeshError>(())
/// ```
pub fn ply_bytes(mesh: &Mesh, format: PlyFormat) -> Vec<u8> {
    let name = match format {
        PlyFormat::Ascii => "ascii",
        PlyFormat::BinaryLittleEndian => "binary_little_endian",
        PlyFormat::BinaryBigEndian => "binary_big_endian",
    };
    let mut out = format!(
        "ply\nformat {name} 1.0\ncomment written by lie-shapes\nelement vertex {}\nproperty double x\nproperty double y\nproperty double z\nelement face {}\nproperty list uchar uint vertex_indices\nend_header\n",
        mesh.vertex_count(),
        mesh.triangle_count()
    )
    .into_bytes();
    let big = format == PlyFormat::BinaryBigEndian;
    for v in mesh.vertices() {
        match format {
            PlyFormat::Ascii => {
                let mut line = String::new();
                for (k, x) in [v[0], v[1], v[2]].into_iter().enumerate() {
                    if k > 0 {
                        line.push(' ');
                    }
                    super::push_number(&mut line, x);
                }
                line.push('\n');
                out.extend(line.bytes());
            }
            _ => v.iter().for_each(|c| {
                out.extend(if big {
                    c.to_be_bytes()
                } else {
                    c.to_le_bytes()
                })
            }),
        }
    }
    for triangle in mesh.triangles() {
        match format {
            PlyFormat::Ascii => {
                out.extend(format!("3 {} {} {}\n", triangle[0], triangle[1], triangle[2]).bytes())
            }
            _ => {
                out.push(3);
                for &i in triangle {
                    out.extend(if big {
                        i.to_be_bytes()
                    } else {
                        i.to_le_bytes()
                    });
                }
            }
        }
    }
    out
}

/// Writes the mesh as a PLY file (through a temporary file, then a rename).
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
/// let path = std::env::temp_dir().join("lie-shapes-doc-write.ply");
/// io::write_ply(&path, &mesh, io::PlyFormat::BinaryLittleEndian)?;
/// assert_eq!(io::read_ply(&path)?, mesh);
/// # std::fs::remove_file(&path).unwrap();
/// # Ok::<(), lie_shapes::MeshError>(())
/// ```
pub fn write_ply(path: &Path, mesh: &Mesh, format: PlyFormat) -> Result<(), MeshError> {
    write_atomically(path, &ply_bytes(mesh, format))
}
