//! OBJ and PLY readers on arbitrary bytes: Ok or a typed error, never a
//! panic, never an allocation beyond the input's size; and every mesh read
//! writes and reads back to itself, bit for bit, in every format.

#![no_main]

use libfuzzer_sys::fuzz_target;
use lie_shapes::Mesh;
use lie_shapes::io::{ObjOptions, PlyFormat, obj_text, parse_obj, parse_ply, ply_bytes};
use std::path::Path;

/// The coordinates' bits (`-0.0 == 0.0` as `f64`, not in a file).
fn bits(mesh: &Mesh) -> Vec<[u64; 3]> {
    mesh.vertices()
        .iter()
        .map(|v| [v.x.to_bits(), v.y.to_bits(), v.z.to_bits()])
        .collect()
}

/// The writers print each coordinate's shortest round-tripping decimal (OBJ,
/// ASCII PLY) or its bytes (binary PLY): what they write reads back exactly.
fn round_trips(mesh: &Mesh) {
    let back = parse_obj(
        obj_text(mesh).as_bytes(),
        Path::new("fuzz.obj"),
        &ObjOptions::default(),
    )
    .expect("a written OBJ reads back");
    assert!(
        back.triangles() == mesh.triangles() && bits(&back) == bits(mesh),
        "OBJ round trip changed the mesh"
    );
    for format in [
        PlyFormat::Ascii,
        PlyFormat::BinaryLittleEndian,
        PlyFormat::BinaryBigEndian,
    ] {
        let back = parse_ply(&ply_bytes(mesh, format), Path::new("fuzz.ply"))
            .expect("a written PLY reads back");
        assert!(
            back.triangles() == mesh.triangles() && bits(&back) == bits(mesh),
            "{format:?} round trip changed the mesh"
        );
    }
}

fuzz_target!(|data: &[u8]| {
    let read = [
        parse_obj(data, Path::new("fuzz.obj"), &ObjOptions::default()),
        parse_obj(
            data,
            Path::new("fuzz.obj"),
            &ObjOptions {
                group: Some("body".into()),
            },
        ),
        parse_ply(data, Path::new("fuzz.ply")),
    ];
    for mesh in read.iter().flatten() {
        round_trips(mesh);
    }
    // Behind a valid header, so that the body parsers are reached.
    for format in ["ascii", "binary_little_endian", "binary_big_endian"] {
        let mut bytes = format!(
            "ply\nformat {format} 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nelement face 2\nproperty list uchar int vertex_indices\nend_header\n"
        )
        .into_bytes();
        bytes.extend_from_slice(data);
        if let Ok(mesh) = parse_ply(&bytes, Path::new("fuzz.ply")) {
            round_trips(&mesh);
        }
    }
});
