//! The poser against the reference `makehuman_pose.py`'s check values, and
//! its bad-input errors.
#![cfg(feature = "app")]

mod common;

use lie_shapes::app::makehuman::{
    Assets, GeneratedBodies, JOINT_LIMITS, MakeHumanError, Pose, Rig, RigError, RigFiles,
    parse_pose_table, posed_population, read_parameters, read_pose_table, sample_parameters,
    sample_poses, write_pose_table,
};
use nalgebra::Vector3;
use proptest::prelude::*;

fn vector(value: &serde_json::Value) -> Vector3<f64> {
    let a = value.as_array().expect("array");
    Vector3::new(
        a[0].as_f64().unwrap(),
        a[1].as_f64().unwrap(),
        a[2].as_f64().unwrap(),
    )
}

fn pose_of(value: &serde_json::Value) -> Pose {
    Pose::parse_json(&value.to_string(), "expected-posed.json".as_ref()).unwrap()
}

#[test]
fn posed_bodies_match_the_reference_poser() {
    let Some(dir) = common::makehuman_dir() else {
        return;
    };
    let assets = Assets::load(&dir).unwrap();
    let rig = Rig::load(&dir).unwrap();
    assert_eq!(rig.len(), 163);
    let table = read_parameters(&dir.join("reference/population-500-params.csv")).unwrap();
    let expected: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(dir.join("reference/expected-posed.json")).unwrap(),
    )
    .unwrap();
    assert_eq!(expected["bones"].as_u64(), Some(163));
    let t_pose = Pose::read(&dir.join("rigs/t-pose.json")).unwrap();
    let bend = pose_of(&expected["bend_pose"]);
    // Both posers compute each vertex as a blend of the skinning transforms
    // of chains of at most `depth` bones, in different orders: each chain's
    // product is within 3 eps per bone of the exact one (3-term dot
    // products), and the blend and the action add 6 eps more, relative to
    // the largest coordinate `X` (rotations have unit norm, translations are
    // below X). So the two agree per coordinate within 2 (3 depth + 6) eps X.
    let depth = (0..rig.len())
        .map(|b| std::iter::successors(Some(b), |&b| rig.parent(b)).count())
        .max()
        .unwrap() as f64;
    let mut worst: f64 = 0.0;
    for case in expected["cases"].as_array().unwrap() {
        let row = case["row"].as_i64().unwrap();
        let vertices = if row < 0 {
            assets.base_vertices().to_vec()
        } else {
            assets
                .full_vertices(&table[row as usize], row as usize)
                .unwrap()
        };
        let pose = match case["pose"].as_str().unwrap() {
            "identity" => Pose::default(),
            "t-pose" => t_pose.clone(),
            "bend" => bend.clone(),
            other => panic!("unknown case {other}"),
        };
        let posed = rig.pose_vertices(&vertices, &pose).unwrap();
        assert_eq!(posed.len(), 13_380);
        let largest = common::largest_coordinate(&posed);
        let per_vertex = 2.0 * (3.0 * depth + 6.0) * f64::EPSILON * largest;
        let sum: Vector3<f64> = posed.iter().sum();
        let (low, high) = posed
            .iter()
            .fold((posed[0], posed[0]), |(lo, hi), p| (lo.inf(p), hi.sup(p)));
        // The sums (both recursive: numpy's along axis 0 and this one)
        // differ by the N vertices' differences and by each sum's rounding,
        // at most (N - 1) eps sum |p_i| per coordinate.
        let n = posed.len() as f64;
        let magnitudes: f64 = posed.iter().map(|p| p.amax()).sum();
        let sum_bound = n * per_vertex + 2.0 * (n - 1.0) * f64::EPSILON * magnitudes;
        let sum_error = (sum - vector(&case["vertex_sum"])).amax();
        assert!(
            sum_error <= sum_bound,
            "row {row} {}: sum {sum_error:e} > {sum_bound:e}",
            case["pose"]
        );
        let mut checks = vec![
            (low, vector(&case["bbox_min"]), "bbox_min".to_string()),
            (high, vector(&case["bbox_max"]), "bbox_max".into()),
        ];
        for (index, value) in case["vertices"].as_object().unwrap() {
            checks.push((
                posed[index.parse::<usize>().unwrap()],
                vector(value),
                format!("vertex {index}"),
            ));
        }
        let rest = rig.rest_frames(&vertices).unwrap();
        for (bone, value) in case["joint_heads_m"].as_object().unwrap() {
            // Heads are in metres; compare in decimetres.
            let b = rig.bone_index(bone).unwrap();
            checks.push((
                rest.heads[b] * 10.0,
                vector(value) * 10.0,
                format!("head of {bone}"),
            ));
        }
        for (got, want, what) in checks {
            let error = (got - want).amax();
            worst = worst.max(error);
            assert!(
                error <= per_vertex,
                "row {row} {}: {what}: {got} vs {want} ({error:e} > {per_vertex:e})",
                case["pose"]
            );
        }
    }
    eprintln!("largest difference from the reference poser: {worst:e} dm (depth {depth})");
}

#[test]
fn the_identity_pose_returns_the_rest_body() {
    let Some(dir) = common::makehuman_dir() else {
        return;
    };
    let assets = Assets::load(&dir).unwrap();
    let rig = Rig::load(&dir).unwrap();
    let table = sample_parameters(3, 5, &assets.measure_names());
    // Rest frames compose to T = W P^-1 = I up to a few roundings of unit
    // rotations and metre-scale translations (1e-16 relative), and the frame
    // change scales by 0.1 and 10: vertices of ~10 dm move by ~1e-14 dm.
    let spread_zero = sample_poses(1, 9, 0.0).unwrap().remove(0);
    for pose in [Pose::default(), spread_zero] {
        for (i, p) in table.iter().enumerate() {
            let rest = assets.body(p, i).unwrap();
            let posed = rig.pose_body(&assets, p, &pose, i).unwrap();
            assert_eq!(posed.triangles().len(), 26_756);
            assert_eq!(posed.triangles(), rest.triangles());
            let error = posed
                .vertices()
                .iter()
                .zip(rest.vertices())
                .map(|(a, b)| (a - b).amax())
                .fold(0.0, f64::max);
            assert!(error < 1e-12, "body {i}: {error:e}");
        }
    }
}

/// A two-bone chain standing on +Z of the rig frame: `root` from v0 to v1,
/// `arm` from v1 to v2 (1 m each), v2 weighted to `arm`, the rest to `root`;
/// a fourth vertex below the origin centres the root's cube.
fn chain(arm_parent: &str, weight_index: u64) -> Result<Rig, RigError> {
    let files = RigFiles {
        rig: "chain.json".into(),
        weights: "chain-weights.json".into(),
        base: "chain.obj".into(),
    };
    // OBJ frame (decimetres, Y up) of rig points (0,0,0), (0,0,1), (0,0,2)
    // and (0,0,-1); the cube's mean is the origin.
    let obj = "v 0 0 0\nv 0 10 0\nv 0 20 0\nv 0 -10 0\ng cube\nf 1 2 4\n";
    let vertex = |i: u32| format!(r#"{{"strategy": "VERTEX", "vertex_index": {i}}}"#);
    let rig = format!(
        r#"{{"root": {{"parent": "", "roll": 0.0, "head": {{"strategy": "CUBE", "cube_name": "cube"}}, "tail": {}}},
            "arm": {{"parent": "{arm_parent}", "roll": 0.0, "head": {}, "tail": {}}}}}"#,
        vertex(1),
        vertex(1),
        vertex(2)
    );
    let weights = format!(
        r#"{{"weights": {{"root": [[0, 1.0], [1, 2.0], [3, 1.0]], "arm": [[{weight_index}, 0.5]]}}}}"#
    );
    Rig::parse(&rig, &weights, obj, &files)
}

fn chain_vertices() -> Vec<Vector3<f64>> {
    [0.0, 10.0, 20.0, -10.0]
        .map(|y| Vector3::new(0.0, y, 0.0))
        .to_vec()
}

#[test]
fn a_chain_bends_as_the_rotation_says() {
    let rig = chain("root", 2).unwrap();
    assert_eq!(rig.bone_names().collect::<Vec<_>>(), ["root", "arm"]);
    let vertices = chain_vertices();
    let rest = rig.rest_frames(&vertices).unwrap();
    // The root's head is the cube's mean, the origin.
    assert!(rest.heads[0].norm() < 1e-15);
    let theta: f64 = 0.7;
    let mut pose = Pose::default();
    pose.rotations.insert("arm".into(), [0.0, 0.0, theta]);
    let posed = rig.pose_vertices(&vertices, &pose).unwrap();
    // The bone's local z is the rest rotation (Y onto +Z: +90 about X) of
    // e_z, i.e. -Y: v2 - v1 = (0, 0, 1) m turns to (-sin, 0, cos), which is
    // (-10 sin, 10 cos, 0) dm in the OBJ frame.
    let expected = Vector3::new(-10.0 * theta.sin(), 10.0 + 10.0 * theta.cos(), 0.0);
    assert!((posed[2] - expected).norm() < 1e-13, "{}", posed[2]);
    assert!((posed[0] - vertices[0]).norm() < 1e-13);
    assert!((posed[1] - vertices[1]).norm() < 1e-13);
    // Rotating the root turns the whole chain about the root's head (the
    // origin): v2 = (0, 0, 2) m goes to (-2 sin, 0, 2 cos).
    let mut pose = Pose::default();
    pose.rotations.insert("root".into(), [0.0, 0.0, theta]);
    let posed = rig.pose_vertices(&vertices, &pose).unwrap();
    let expected = Vector3::new(-20.0 * theta.sin(), 20.0 * theta.cos(), 0.0);
    assert!((posed[2] - expected).norm() < 1e-13, "{}", posed[2]);
}

#[test]
fn bad_rigs_and_poses_are_typed_errors_naming_the_culprit() {
    // A parent that is no bone, and a cycle (arm is its own parent).
    match chain("ghost", 2).unwrap_err() {
        RigError::MissingParent { bone, parent } => {
            assert_eq!((bone.as_str(), parent.as_str()), ("arm", "ghost"))
        }
        other => panic!("{other}"),
    }
    match chain("arm", 2).unwrap_err() {
        RigError::Cycle { bone } => assert_eq!(bone, "arm"),
        other => panic!("{other}"),
    }
    // A weight index past the mesh.
    match chain("root", 7).unwrap_err() {
        RigError::VertexOutOfRange {
            bone,
            index,
            vertices,
            ..
        } => {
            assert_eq!((bone.as_str(), index, vertices), ("arm", 7, 4))
        }
        other => panic!("{other}"),
    }
    let rig = chain("root", 2).unwrap();
    let vertices = chain_vertices();
    // A pose naming a bone the rig lacks, and a non-finite angle.
    let mut pose = Pose::default();
    pose.rotations.insert("tail".into(), [0.1, 0.0, 0.0]);
    let err = rig.pose_vertices(&vertices, &pose).unwrap_err();
    assert!(
        matches!(&err, RigError::UnknownBone { bone, .. } if bone == "tail"),
        "{err}"
    );
    let mut pose = Pose::default();
    pose.rotations.insert("arm".into(), [0.1, f64::NAN, 0.0]);
    let err = rig.pose_vertices(&vertices, &pose).unwrap_err();
    assert!(
        matches!(&err, RigError::NonFinitePose { bone, .. } if bone == "arm"),
        "{err}"
    );
    assert!(
        pose.write(&std::env::temp_dir().join("lie-shapes-nan-pose.json"))
            .is_err()
    );
    // A bone whose head and tail coincide, and the wrong vertex count.
    let flat = vec![Vector3::zeros(); 4];
    assert!(matches!(
        rig.pose_vertices(&flat, &Pose::default()),
        Err(RigError::DegenerateBone { .. })
    ));
    assert!(matches!(
        rig.pose_vertices(&flat[..2], &Pose::default()),
        Err(RigError::VertexCount { given: 2, .. })
    ));
    // Bad JSON and bad pose values name the file.
    for text in [
        "{",
        r#"{"bone_rotations": {"arm": [1, 2]}}"#,
        r#"{"bone_rotations": []}"#,
        r#"{"original_spine_length": -1}"#,
    ] {
        let err = Pose::parse_json(text, "bad.json".as_ref()).unwrap_err();
        assert!(err.to_string().starts_with("bad.json"), "{err}");
    }
    // A missing rig file is named.
    let err = Rig::load("/nonexistent".as_ref()).unwrap_err();
    assert!(err.to_string().contains("rig.default.json"), "{err}");
}

#[test]
fn the_real_rig_refuses_broken_edits() {
    let Some(dir) = common::makehuman_dir() else {
        return;
    };
    let files = RigFiles::find(&dir).unwrap();
    let read = |p: &std::path::Path| std::fs::read_to_string(p).unwrap();
    let (rig, weights, base) = (read(&files.rig), read(&files.weights), read(&files.base));
    let mut json: serde_json::Value = serde_json::from_str(&rig).unwrap();
    json["spine05"]["parent"] = "spine01".into();
    let err = Rig::parse(&json.to_string(), &weights, &base, &files).unwrap_err();
    assert!(matches!(err, RigError::Cycle { .. }), "{err}");
    let mut json: serde_json::Value = serde_json::from_str(&weights).unwrap();
    json["weights"]["head"]
        .as_array_mut()
        .unwrap()
        .push(serde_json::json!([19_158, 0.5]));
    let err = Rig::parse(&rig, &json.to_string(), &base, &files).unwrap_err();
    assert!(
        matches!(&err, RigError::VertexOutOfRange { bone, index: 19_158, .. } if bone == "head"),
        "{err}"
    );
    // The reference skips pose bones the rig lacks; this port refuses them.
    let assets = Assets::load(&dir).unwrap();
    let rig = Rig::load(&dir).unwrap();
    let mut pose = Pose::default();
    pose.rotations.insert("toe6-1.L".into(), [0.1, 0.0, 0.0]);
    let err = rig
        .pose_body(&assets, &sample_parameters(1, 1, &[])[0], &pose, 0)
        .unwrap_err();
    assert!(
        matches!(&err, MakeHumanError::Rig(RigError::UnknownBone { bone, .. }) if bone == "toe6-1.L"),
        "{err}"
    );
}

#[test]
fn random_poses_stay_within_the_limits_and_name_real_bones() {
    let Some(dir) = common::makehuman_dir() else {
        return;
    };
    let assets = Assets::load(&dir).unwrap();
    let rig = Rig::load(&dir).unwrap();
    let poses = sample_poses(6, 11, 1.0).unwrap();
    let table = sample_parameters(6, 11, &assets.measure_names());
    let bodies = posed_population(&assets, &rig, &table, &poses).unwrap();
    assert_eq!(bodies.len(), 6);
    for body in &bodies {
        assert_eq!(body.triangles().len(), 26_756);
    }
    assert!(posed_population(&assets, &rig, &table[..2], &poses).is_err());
    // Every sampled bone is a bone of the rig; the joints the issue names are sampled.
    for bone in poses[0].rotations.keys() {
        assert!(rig.bone_index(bone).is_some(), "{bone}");
    }
    for joint in [
        "spine01",
        "neck01",
        "head",
        "clavicle.L",
        "upperarm01.R",
        "lowerarm01.L",
        "wrist.R",
        "upperleg01.L",
        "lowerleg01.R",
        "foot.L",
    ] {
        assert!(poses[0].rotations.contains_key(joint), "{joint}");
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// Every angle lies within spread x its range, the right side mirrors
    /// the left's range, and the table round-trips exactly.
    #[test]
    fn sampled_poses_respect_spread_and_round_trip(seed in any::<u64>(), spread in 0.0..=1.0f64) {
        let poses = sample_poses(3, seed, spread).unwrap();
        for pose in &poses {
            for joint in &JOINT_LIMITS {
                for (bone, ranges) in joint.bones() {
                    let angles = pose.rotations[&bone];
                    for (angle, (low, high)) in angles.iter().zip(ranges) {
                        // spread * (low + (high - low) u), u in [0, 1): within
                        // [spread low, spread high] up to one rounding.
                        let slack = 1e-15 * (high - low).abs();
                        prop_assert!(*angle >= spread * low - slack && *angle <= spread * high + slack,
                            "{bone}: {angle} not in {spread} x [{low}, {high}]");
                    }
                }
            }
        }
        let path = std::env::temp_dir().join(format!("lie-shapes-poses-{seed}.csv"));
        write_pose_table(&path, &poses).unwrap();
        let back = read_pose_table(&path).unwrap();
        let _ = std::fs::remove_file(&path);
        prop_assert_eq!(back, poses);
    }

    /// A pose table parser never panics on arbitrary text.
    #[test]
    fn pose_tables_parse_or_fail_cleanly(text in ".{0,200}") {
        let _ = parse_pose_table(&text, "p.csv".as_ref());
        let _ = parse_pose_table(&format!("id,a:x,a:y,a:z\n{text}"), "p.csv".as_ref());
    }
}

#[test]
fn out_of_range_spreads_are_refused() {
    for spread in [-0.1, 1.5, f64::NAN] {
        assert!(sample_poses(1, 0, spread).is_err(), "{spread}");
    }
}

#[test]
fn generated_bodies_are_the_population_s_own_whatever_its_size_and_order() {
    let Some(data) = common::makehuman_dir() else {
        return;
    };
    let small = GeneratedBodies::sample(&data, 4, 9, Some(0.5)).unwrap();
    let large = GeneratedBodies::sample(&data, 7, 9, Some(0.5)).unwrap();
    let assets = small.assets();
    let rig = Rig::load(&data).unwrap();
    let parameters = sample_parameters(4, 9, &assets.measure_names());
    let poses = sample_poses(4, 9, 0.5).unwrap();
    let posed = posed_population(assets, &rig, &parameters, &poses).unwrap();
    // Bit for bit the held population's, made in reverse order, and body i
    // of 4 is body i of 7 (it depends on the seed and i only).
    for i in (0..4).rev() {
        assert_eq!(small.body(i).unwrap(), posed[i], "body {i}");
        assert_eq!(large.body(i).unwrap(), posed[i], "body {i}");
    }
    assert_eq!(small.bodies(1..3).unwrap(), posed[1..3]);
    let rest = GeneratedBodies::sample(&data, 4, 9, None).unwrap();
    assert_eq!(
        rest.body(2).unwrap(),
        assets.body(&parameters[2], 2).unwrap()
    );
    // Beyond the population, and a pose table of another length: typed errors.
    assert!(small.body(4).unwrap_err().to_string().contains("no body 4"));
    let refused =
        GeneratedBodies::new(assets.clone(), parameters, Some((rig, poses[..3].to_vec())));
    assert!(
        refused
            .unwrap_err()
            .to_string()
            .contains("4 shapes but 3 poses")
    );
}
