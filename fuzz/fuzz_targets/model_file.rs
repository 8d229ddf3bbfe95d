//! The model-file loader on arbitrary bytes, and on truncations and bit
//! flips of a valid model: a typed error or a model, never a panic.

#![no_main]

use libfuzzer_sys::fuzz_target;
use lie_shapes::{Encoding, Mesh, ShapeModel};
use lie_stats::ComponentCount;
use nalgebra::Vector3;
use std::sync::OnceLock;

fn valid_model() -> &'static [u8] {
    static BYTES: OnceLock<Vec<u8>> = OnceLock::new();
    BYTES.get_or_init(|| {
        let t = Mesh::new(
            vec![
                Vector3::x(),
                -Vector3::x(),
                Vector3::y(),
                -Vector3::y(),
                Vector3::z(),
                -Vector3::z(),
            ],
            vec![
                [0, 2, 4],
                [2, 1, 4],
                [1, 3, 4],
                [3, 0, 4],
                [2, 0, 5],
                [1, 2, 5],
                [3, 1, 5],
                [0, 3, 5],
            ],
        )
        .expect("octahedron");
        let meshes: Vec<Mesh> = (0..4)
            .map(|k| {
                t.with_vertices(
                    t.vertices()
                        .iter()
                        .map(|v| v * (1.0 + 0.1 * k as f64) + Vector3::x() * v.y * 0.05 * k as f64)
                        .collect(),
                )
                .expect("finite")
            })
            .collect();
        ShapeModel::fit(&t, &meshes, Encoding::Lie, ComponentCount::Count(2))
            .expect("fits")
            .to_bytes()
    })
}

fuzz_target!(|data: &[u8]| {
    let _ = ShapeModel::from_bytes(data);
    let valid = valid_model();
    if data.len() >= 4 {
        let position =
            u32::from_le_bytes([data[0], data[1], data[2], data[3]]) as usize % valid.len();
        let _ = ShapeModel::from_bytes(&valid[..position]);
        let mut flipped = valid.to_vec();
        flipped[position] ^= data.get(4).copied().unwrap_or(1) | 1;
        let _ = ShapeModel::from_bytes(&flipped);
    }
});
