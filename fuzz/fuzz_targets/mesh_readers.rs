//! OBJ and PLY readers on arbitrary bytes: Ok or a typed error, never a
//! panic, never an allocation beyond the input's size.

#![no_main]

use libfuzzer_sys::fuzz_target;
use lie_shapes::io::{ObjOptions, parse_obj, parse_ply};
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    let _ = parse_obj(data, Path::new("fuzz.obj"), &ObjOptions::default());
    let _ = parse_obj(
        data,
        Path::new("fuzz.obj"),
        &ObjOptions {
            group: Some("body".into()),
        },
    );
    let _ = parse_ply(data, Path::new("fuzz.ply"));
    // Behind a valid header, so that the body parsers are reached.
    for format in ["ascii", "binary_little_endian", "binary_big_endian"] {
        let mut bytes = format!(
            "ply\nformat {format} 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nelement face 2\nproperty list uchar int vertex_indices\nend_header\n"
        )
        .into_bytes();
        bytes.extend_from_slice(data);
        let _ = parse_ply(&bytes, Path::new("fuzz.ply"));
    }
});
