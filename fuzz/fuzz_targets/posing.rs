//! The rig loader, the pose JSON and pose-table readers on arbitrary bytes,
//! and posing a small valid rig with arbitrary vertices and angles: Ok or a
//! typed error; a posed vertex is always finite; and a pose table read
//! writes and reads back to itself.

#![no_main]

mod numbers;

use libfuzzer_sys::fuzz_target;
use lie_shapes::app::makehuman::{
    Pose, Rig, RigFiles, parse_pose_table, read_pose_table, write_pose_table,
};
use std::path::Path;

const CHAIN_RIG: &str = r#"{"root": {"parent": "", "roll": 0.3, "head": {"strategy": "VERTEX", "vertex_index": 0}, "tail": {"strategy": "MEAN", "vertex_indices": [1, 2]}},
 "arm": {"parent": "root", "roll": -1.0, "head": {"strategy": "VERTEX", "vertex_index": 1}, "tail": {"strategy": "CUBE", "cube_name": "hand"}}}"#;
const CHAIN_WEIGHTS: &str =
    r#"{"weights": {"root": [[0, 1.0], [1, 0.5]], "arm": [[1, 0.5], [2, 1.0], [3, 1.0]]}}"#;
const CHAIN_OBJ: &str = "v 0 0 0\nv 0 10 0\nv 0 20 1\nv 1 30 0\ng hand\nf 2 3 4\n";

fuzz_target!(|data: &[u8]| {
    let files = RigFiles {
        rig: "fuzz-rig.json".into(),
        weights: "fuzz-weights.json".into(),
        base: "fuzz.obj".into(),
    };
    let text = String::from_utf8_lossy(data);
    // Arbitrary text in each of the three files, and split across them.
    let _ = Rig::parse(&text, CHAIN_WEIGHTS, CHAIN_OBJ, &files);
    let _ = Rig::parse(CHAIN_RIG, &text, CHAIN_OBJ, &files);
    let _ = Rig::parse(CHAIN_RIG, CHAIN_WEIGHTS, &text, &files);
    let parts: Vec<&str> = text.splitn(3, '\u{1}').collect();
    if let [rig, weights, obj] = parts[..] {
        let _ = Rig::parse(rig, weights, obj, &files);
    }
    if let Ok(poses) = parse_pose_table(&text, Path::new("fuzz.csv")) {
        // The writer prints each angle's shortest round-tripping decimal and
        // every bone in every row (the reader gives every row every bone).
        let path = std::env::temp_dir().join(format!("fuzz-poses-{}.csv", std::process::id()));
        write_pose_table(&path, &poses).expect("a table that was read writes");
        let back = read_pose_table(&path).expect("a written table reads back");
        let _ = std::fs::remove_file(&path);
        assert_eq!(back, poses, "the pose table's round trip changed it");
    }
    let pose = Pose::parse_json(&text, Path::new("fuzz-pose.json"));
    let Ok(chain) = Rig::parse(CHAIN_RIG, CHAIN_WEIGHTS, CHAIN_OBJ, &files) else {
        panic!("the chain rig is valid");
    };
    // Arbitrary vertices (12 numbers) and angles (the next 6) on the chain.
    let x = numbers::numbers(data);
    if x.len() >= 18 {
        let vertices: Vec<nalgebra::Vector3<f64>> = x[..12]
            .chunks(3)
            .map(|c| nalgebra::Vector3::new(c[0], c[1], c[2]))
            .collect();
        let mut angles = Pose::default();
        angles
            .rotations
            .insert("root".into(), [x[12], x[13], x[14]]);
        angles.rotations.insert("arm".into(), [x[15], x[16], x[17]]);
        if let Ok(posed) = chain.pose_vertices(&vertices, &angles) {
            assert!(posed.iter().all(|v| v.iter().all(|c| c.is_finite())));
        }
    }
    if let Ok(pose) = pose {
        let vertices: Vec<nalgebra::Vector3<f64>> = CHAIN_OBJ
            .lines()
            .filter_map(|l| l.strip_prefix("v "))
            .map(|l| {
                let c: Vec<f64> = l.split(' ').map(|t| t.parse().unwrap_or(0.0)).collect();
                nalgebra::Vector3::new(c[0], c[1], c[2])
            })
            .collect();
        if let Ok(posed) = chain.pose_vertices(&vertices, &pose) {
            assert!(posed.iter().all(|v| v.iter().all(|c| c.is_finite())));
        }
    }
});
