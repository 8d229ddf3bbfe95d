//! The model-file loader on arbitrary bytes, and on truncations and bit
//! flips of a valid model: a typed error or a model, never a panic. The
//! inputs and the valid model's mutations are also tried re-signed (their
//! checksum recomputed), so that the parser behind the checksum is reached:
//! and a model it accepts must project, synthesize and save without a
//! panic, reading back to the same bytes.

#![no_main]

use libfuzzer_sys::fuzz_target;
use lie_shapes::testing::octahedron;
use lie_shapes::{Encoding, Mesh, MeshEncoder, ModelOptions, ShapeModel};
use lie_stats::ComponentCount;
use nalgebra::Vector3;
use std::sync::OnceLock;

fn valid_model() -> &'static [u8] {
    static BYTES: OnceLock<Vec<u8>> = OnceLock::new();
    BYTES.get_or_init(|| {
        let t = octahedron(1.0);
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
        let encoder = MeshEncoder::new(&t, Encoding::Lie).expect("a template");
        let options = ModelOptions::new(Encoding::Lie, ComponentCount::Count(2));
        ShapeModel::fit(encoder, &meshes, &options)
            .expect("fits")
            .model
            .to_bytes()
    })
}

/// `file` with its last 8 bytes replaced by the checksum of the others.
fn resigned(file: &[u8]) -> Vec<u8> {
    let mut body = file[..file.len().saturating_sub(8)].to_vec();
    let checksum = lie_shapes::model_file_checksum(&body);
    body.extend(checksum.to_le_bytes());
    body
}

/// Loads `bytes`; a model that loads is used and saved again.
fn exercise(bytes: &[u8]) {
    if let Ok(model) = ShapeModel::from_bytes(bytes) {
        let k = model.component_count();
        let _ = model.synthesize(&vec![0.5; k]);
        if let Ok(mean) = model.mean_mesh() {
            let _ = model.project(&mean);
        }
        let saved = model.to_bytes();
        assert_eq!(
            ShapeModel::from_bytes(&saved).map(|m| m.to_bytes()).ok(),
            Some(saved)
        );
    }
}

fuzz_target!(|data: &[u8]| {
    exercise(data);
    exercise(&resigned(data));
    let valid = valid_model();
    if data.len() >= 4 {
        let position =
            u32::from_le_bytes([data[0], data[1], data[2], data[3]]) as usize % valid.len();
        let _ = ShapeModel::from_bytes(&valid[..position]);
        let mut flipped = valid.to_vec();
        flipped[position] ^= data.get(4).copied().unwrap_or(1) | 1;
        let _ = ShapeModel::from_bytes(&flipped);
        // Behind the checksum: the rest of the input written over the valid
        // model at `position`, re-signed.
        let mut patched = valid.to_vec();
        for (slot, &b) in patched[position..].iter_mut().zip(&data[4..]) {
            *slot = b;
        }
        exercise(&resigned(&patched));
        // A truncation or extension, re-signed (the size checks).
        let mut resized = valid[..position].to_vec();
        resized.extend(&data[4..]);
        resized.extend([0; 8]);
        exercise(&resigned(&resized));
    }
});
