//! Mesh files: round trips, every kind of bad input, the real MakeHuman body.

mod common;

use lie_shapes::io::{self, ObjOptions, PlyFormat, parse_obj, parse_ply, ply_bytes};
use lie_shapes::{Location, Mesh, MeshError};
use nalgebra::Vector3;
use proptest::prelude::*;
use std::path::Path;

fn obj(text: &str) -> Result<Mesh, MeshError> {
    parse_obj(text.as_bytes(), Path::new("t.obj"), &ObjOptions::default())
}

fn parse_error_at(result: Result<Mesh, MeshError>) -> (Location, String) {
    match result {
        Err(MeshError::Parse {
            location, message, ..
        }) => (location, message),
        other => panic!("expected a parse error, got {other:?}"),
    }
}

#[test]
fn obj_quads_and_polygons_are_fans_and_extras_are_skipped() {
    let text = "# a comment\nmtllib x.mtl\no thing\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0.5 1.5 0 1.0\nvt 0 0\nvn 0 0 1\ns off\nusemtl m\nf 1/1/1 2/1/1 3/1/1 4/1/1\nf -5 -1 -2\nf 1 2 3 4 5 # pentagon\n";
    let mesh = obj(text).unwrap();
    assert_eq!(
        mesh.triangles(),
        &[
            [0, 1, 2],
            [0, 2, 3],
            [0, 4, 3],
            [0, 1, 2],
            [0, 2, 3],
            [0, 3, 4]
        ]
    );
    assert_eq!(mesh.vertices()[4], Vector3::new(0.5, 1.5, 0.0));
}

#[test]
fn obj_bad_input_names_the_line() {
    let cases = [
        ("v 0 0\nf 1 1 1\n", 1, "a vertex needs three coordinates"),
        ("v 0 0 zero\n", 1, "coordinate 'zero' is not a number"),
        ("v 0 0 0\nv nan 0 0\n", 2, "coordinate 'nan' is not finite"),
        ("v 0 0 0\nv inf 0 0\n", 2, "coordinate 'inf' is not finite"),
        (
            "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n",
            4,
            "face index 4 is out of range (3 vertices so far)",
        ),
        (
            "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n",
            4,
            "face index 0 is out of range (3 vertices so far)",
        ),
        (
            "v 0 0 0\nv 1 0 0\nv 0 1 0\nf -4 1 2\n",
            4,
            "face index -4 is out of range (3 vertices so far)",
        ),
        (
            "v 0 0 0\nv 1 0 0\nf 1 2\n",
            3,
            "a face needs at least three vertices, found 2",
        ),
        (
            "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 x\n",
            4,
            "face index 'x' is not an integer",
        ),
        ("v 0 0 0\nv 1 0 0\nl 1 2\n", 3, "unsupported keyword 'l'"),
        (
            "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 99999999999999999999\n",
            4,
            "face index '99999999999999999999' is not an integer",
        ),
    ];
    for (text, line, message) in cases {
        let (location, got) = parse_error_at(obj(text));
        assert_eq!(
            (location, got.as_str()),
            (Location::Line(line), message),
            "input {text:?}"
        );
    }
}

#[test]
fn obj_empty_and_invalid_meshes_are_errors() {
    let (location, message) = parse_error_at(obj(""));
    assert_eq!(
        (location, message.as_str()),
        (Location::File, "the file has no faces")
    );
    let (_, message) = parse_error_at(obj("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 1 2\n"));
    assert!(message.contains("repeats a vertex"), "{message}");
    let (location, _) = parse_error_at(parse_obj(
        b"v 0 0 0\n\xff\n",
        Path::new("t.obj"),
        &ObjOptions::default(),
    ));
    assert_eq!(location, Location::Byte(8));
    let groups = ObjOptions {
        group: Some("missing".into()),
    };
    let (_, message) = parse_error_at(parse_obj(
        b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n",
        Path::new("t.obj"),
        &groups,
    ));
    assert_eq!(message, "group 'missing' has no faces");
}

#[test]
fn errors_name_the_file() {
    let err = io::read_obj(Path::new("/nonexistent/mesh.obj")).unwrap_err();
    assert!(matches!(err, MeshError::Io { .. }));
    assert!(
        err.to_string().starts_with("/nonexistent/mesh.obj: "),
        "{err}"
    );
    let err = obj("v 0 0\n").unwrap_err();
    assert_eq!(
        err.to_string(),
        "t.obj, line 1: a vertex needs three coordinates"
    );
}

fn ply_header(format: &str, vertices: usize, faces: usize) -> String {
    format!(
        "ply\nformat {format} 1.0\nelement vertex {vertices}\nproperty float x\nproperty float y\nproperty float z\nelement face {faces}\nproperty list uchar int vertex_indices\nend_header\n"
    )
}

fn ply(bytes: &[u8]) -> Result<Mesh, MeshError> {
    parse_ply(bytes, Path::new("t.ply"))
}

#[test]
fn ply_ascii_bad_input_names_the_line() {
    let good_body = "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
    assert!(ply(format!("{}{good_body}", ply_header("ascii", 3, 1)).as_bytes()).is_ok());
    // The header is 9 lines: the body's vertices are lines 10-12, the face
    // line 13; each error names the line it is on (a missing field: the last
    // line, where the input ends).
    let cases = [
        (
            format!("{}0 0 0\n1 0 0\n0 1\n", ply_header("ascii", 3, 1)),
            "the file ends inside the data",
            12,
        ),
        (
            format!(
                "{}0 0 0\n1 0 x\n0 1 0\n3 0 1 2\n",
                ply_header("ascii", 3, 1)
            ),
            "'x' is not a number",
            11,
        ),
        (
            format!(
                "{}0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n",
                ply_header("ascii", 3, 1)
            ),
            "face index 7 is out of range (3 vertices)",
            13,
        ),
        (
            format!("{}0 0 0\n1 0 0\n0 1 0\n2 0 1\n", ply_header("ascii", 3, 1)),
            "a face needs at least three vertices, found 2",
            13,
        ),
        (
            format!(
                "{}0 0 0\n1 0 0\n0 1 0\n3 0 1.5 2\n",
                ply_header("ascii", 3, 1)
            ),
            "'1.5' is not an integer",
            13,
        ),
        (
            format!(
                "{}0 0 0\n1 0 0\nnan 1 0\n3 0 1 2\n",
                ply_header("ascii", 3, 1)
            ),
            "vertex 2 is not finite",
            12,
        ),
    ];
    assert_eq!(ply_header("ascii", 3, 1).lines().count(), 9);
    for (text, wanted, line) in &cases {
        let (location, message) = parse_error_at(ply(text.as_bytes()));
        assert_eq!(location, Location::Line(*line), "{text:?}: {message}");
        assert_eq!(&message, wanted);
    }
}

#[test]
fn ply_header_lies_fail_fast_without_allocating() {
    let huge = ply_header("binary_little_endian", 4_000_000_000, 1);
    let (location, message) = parse_error_at(ply(huge.as_bytes()));
    assert_eq!(location, Location::Line(3));
    assert!(message.contains("claims 4000000000 items"), "{message}");
    // A face list that claims 255 indices in a file that has room for fewer.
    let mut bytes = ply_header("binary_little_endian", 3, 1).into_bytes();
    for v in [[0.0f32, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]] {
        v.iter().for_each(|c| bytes.extend(c.to_le_bytes()));
    }
    let offset = bytes.len();
    bytes.push(255);
    let (location, message) = parse_error_at(ply(&bytes));
    assert_eq!(location, Location::Byte(offset));
    assert!(message.contains("runs past the end"), "{message}");
}

#[test]
fn ply_truncated_binary_names_the_byte() {
    let mesh = Mesh::new(
        vec![Vector3::zeros(), Vector3::x(), Vector3::y()],
        vec![[0, 1, 2]],
    )
    .unwrap();
    let bytes = ply_bytes(&mesh, PlyFormat::BinaryLittleEndian);
    let (location, message) = parse_error_at(ply(&bytes[..bytes.len() - 2]));
    assert!(
        message.contains("end of the file") || message.contains("ends inside"),
        "{message}"
    );
    assert!(
        matches!(location, Location::Byte(b) if b > 100 && b <= bytes.len()),
        "{location:?}"
    );
    // Cut inside the vertices instead.
    let (location, message) = parse_error_at(ply(&bytes[..bytes.len() - 20]));
    assert_eq!(message, "the file ends inside the data");
    assert!(matches!(location, Location::Byte(_)), "{location:?}");
}

#[test]
fn ply_header_errors() {
    let cases: [(&str, &str); 6] = [
        ("plx\n", "not a PLY file"),
        (
            "ply\nformat ascii 2.0\nend_header\n",
            "unsupported PLY version 2.0",
        ),
        (
            "ply\nformat weird 1.0\nend_header\n",
            "unknown format 'weird'",
        ),
        (
            "ply\nformat ascii 1.0\nproperty float x\nend_header\n",
            "a property before any element",
        ),
        (
            "ply\nformat ascii 1.0\nelement vertex 0\nproperty float x\n",
            "the header does not end",
        ),
        (
            "ply\nformat ascii 1.0\nelement vertex 3\nproperty quad x\nend_header\n",
            "unknown property type 'quad'",
        ),
    ];
    for (text, wanted) in cases {
        let (_, message) = parse_error_at(ply(text.as_bytes()));
        assert!(message.contains(wanted), "{message} for {text:?}");
    }
    let no_faces = format!("{}0 0 0\n1 0 0\n0 1 0\n", ply_header("ascii", 3, 0));
    assert_eq!(
        parse_error_at(ply(no_faces.as_bytes())).1,
        "the file has no faces"
    );
}

#[test]
fn ply_reads_past_other_properties_and_elements() {
    let text = "ply\nformat ascii 1.0\ncomment x\nelement vertex 3\nproperty float x\nproperty uchar red\nproperty float y\nproperty float z\nelement edge 1\nproperty int a\nproperty int b\nelement face 1\nproperty uchar flags\nproperty list uchar int vertex_index\nend_header\n0 9 0 0\n1 9 0 0\n0 9 1 0\n0 1\n7 3 0 1 2\n";
    let mesh = ply(text.as_bytes()).unwrap();
    assert_eq!(mesh.vertices()[2], Vector3::new(0.0, 1.0, 0.0));
    assert_eq!(mesh.triangles(), &[[0, 1, 2]]);
}

/// Coordinates of every kind a file can hold: moderate ones, any finite
/// double (subnormals and both zeros among them), and the extremes.
fn coordinate() -> impl Strategy<Value = f64> {
    use proptest::num::f64 as float;
    prop_oneof![
        -1e6f64..1e6,
        float::POSITIVE | float::NEGATIVE | float::NORMAL | float::SUBNORMAL | float::ZERO,
        float::POSITIVE | float::NEGATIVE | float::SUBNORMAL,
        prop::sample::select(vec![
            -0.0,
            0.0,
            f64::MAX,
            f64::MIN,
            f64::MIN_POSITIVE,
            -f64::MIN_POSITIVE,
            5e-324,
            -5e-324,
            f64::EPSILON,
        ]),
    ]
}

/// The coordinates' bits: `-0.0 == 0.0` for `f64`, not for a file's reader.
fn bits(mesh: &Mesh) -> Vec<[u64; 3]> {
    mesh.vertices()
        .iter()
        .map(|v| [v.x.to_bits(), v.y.to_bits(), v.z.to_bits()])
        .collect()
}

fn arbitrary_mesh() -> impl Strategy<Value = Mesh> {
    (3usize..30).prop_flat_map(|n| {
        (
            proptest::collection::vec(proptest::array::uniform3(coordinate()), n),
            proptest::collection::vec((0..n as u32, 0..n as u32, 0..n as u32), 1..40),
        )
            .prop_filter_map("distinct corners", |(vertices, triangles)| {
                let triangles: Vec<[u32; 3]> = triangles
                    .into_iter()
                    .filter(|(a, b, c)| a != b && b != c && a != c)
                    .map(|(a, b, c)| [a, b, c])
                    .collect();
                Mesh::new(vertices.into_iter().map(Vector3::from).collect(), triangles).ok()
            })
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]
    #[test]
    fn every_format_round_trips_exactly(mesh in arbitrary_mesh()) {
        let read = obj(&io::obj_text(&mesh)).unwrap();
        prop_assert_eq!(&read, &mesh);
        prop_assert_eq!(bits(&read), bits(&mesh));
        for format in [PlyFormat::Ascii, PlyFormat::BinaryLittleEndian, PlyFormat::BinaryBigEndian] {
            let read = ply(&ply_bytes(&mesh, format)).unwrap();
            prop_assert_eq!(&read, &mesh);
            prop_assert_eq!(bits(&read), bits(&mesh), "{:?}", format);
        }
    }

    #[test]
    fn arbitrary_bytes_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..400)) {
        let _ = ply(&bytes);
        let _ = parse_obj(&bytes, Path::new("t.obj"), &ObjOptions::default());
        let mut with_header = b"ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n".to_vec();
        with_header.extend(&bytes);
        let _ = ply(&with_header);
    }
}

#[test]
fn registered_directories_check_topology() {
    let dir = common::Scratch::new("registered");
    assert!(matches!(
        io::read_registered(&dir),
        Err(MeshError::EmptyDirectory { .. })
    ));
    let mesh = Mesh::new(
        vec![Vector3::zeros(), Vector3::x(), Vector3::y(), Vector3::z()],
        vec![[0, 1, 2], [0, 2, 3]],
    )
    .unwrap();
    io::write_mesh(&dir.join("a.obj"), &mesh).unwrap();
    io::write_mesh(&dir.join("b.ply"), &mesh).unwrap();
    std::fs::write(dir.join("notes.txt"), "not a mesh").unwrap();
    let set = io::read_registered(&dir).unwrap();
    assert_eq!(set.meshes.len(), 2);
    let other = Mesh::new(mesh.vertices().to_vec(), vec![[0, 1, 2], [0, 3, 2]]).unwrap();
    io::write_mesh(&dir.join("c.obj"), &other).unwrap();
    let err = io::read_registered(&dir).unwrap_err();
    assert!(matches!(&err, MeshError::TopologyMismatch { path, .. } if path.ends_with("c.obj")));
    assert!(
        err.to_string()
            .contains("triangle 1 is [0, 3, 2], in the template [0, 2, 3]"),
        "{err}"
    );
    let fewer = Mesh::new(mesh.vertices()[..3].to_vec(), vec![[0, 1, 2]]).unwrap();
    io::write_mesh(&dir.join("c.obj"), &fewer).unwrap();
    let err = io::read_registered(&dir).unwrap_err();
    assert!(
        err.to_string()
            .contains("it has 3 vertices, the template 4"),
        "{err}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn the_makehuman_body_reads_as_documented() {
    let Some(body) = common::makehuman_body() else {
        return;
    };
    assert_eq!(body.vertex_count(), 13_380);
    assert_eq!(body.triangle_count(), 26_756);
    // The body group's vertices are the first 13,380 of the file, in order.
    let dir = common::makehuman_dir().unwrap();
    let all = io::read_obj(&dir.join("base.obj")).unwrap();
    assert_eq!(all.vertex_count(), 19_158);
    assert_eq!(&all.vertices()[..13_380], body.vertices());
    // Closed surface: every edge is shared by exactly two triangles.
    assert_eq!(body.edges().len() * 2, body.triangle_count() * 3);
}
