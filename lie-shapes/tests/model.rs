//! The shape model: fit, project, synthesize, save and load, and bad files.

mod common;

use common::{octahedron, octahedron_family};
use lie_shapes::{Encoding, ModelError, ShapeModel, rms_edge_error};
use lie_stats::ComponentCount;
use nalgebra::Vector3;

#[test]
fn every_encoding_fits_and_reconstructs_with_all_components() {
    let meshes = octahedron_family(12);
    for encoding in [
        Encoding::Lie,
        Encoding::SumnerPopovic,
        Encoding::LieMatrices,
    ] {
        let model =
            ShapeModel::fit(&octahedron(1.0), &meshes, encoding, ComponentCount::All).unwrap();
        for m in &meshes {
            let rebuilt = model.reconstruct(m, model.component_count()).unwrap();
            let e = rms_edge_error(&rebuilt, m).unwrap();
            // This one-parameter family's tail variances fall below the numerical
            // rank (1e-12 of the largest), so "all" directions leave ~1e-6.
            assert!(
                e < 1e-5,
                "{encoding:?}: {e:e} with {} components",
                model.component_count()
            );
        }
        let errors: Vec<f64> = (0..=model.component_count())
            .map(|k| {
                meshes
                    .iter()
                    .map(|m| rms_edge_error(&model.reconstruct(m, k).unwrap(), m).unwrap())
                    .sum::<f64>()
            })
            .collect();
        assert!(
            errors[0] > errors[errors.len() - 1],
            "{encoding:?}: {errors:?}"
        );
    }
}

#[test]
fn saved_models_load_back_identically() {
    let meshes = octahedron_family(8);
    let dir = common::Scratch::new("model");
    for encoding in [
        Encoding::Lie,
        Encoding::SumnerPopovic,
        Encoding::Regularized,
    ] {
        let model = ShapeModel::fit(
            &octahedron(1.0),
            &meshes,
            encoding,
            ComponentCount::Count(3),
        )
        .unwrap();
        let path = dir.join("model.lsm");
        model.save(&path).unwrap();
        let back = ShapeModel::load(&path).unwrap();
        assert_eq!(back.encoding(), encoding);
        assert_eq!(back.eigenvalues(), model.eigenvalues());
        assert_eq!(
            back.project(&meshes[5]).unwrap(),
            model.project(&meshes[5]).unwrap()
        );
        assert_eq!(
            back.synthesize(&[0.1, -0.2]).unwrap(),
            model.synthesize(&[0.1, -0.2]).unwrap()
        );
        // The save's temporary file (`.lie-PID-N.tmp` beside it) is gone:
        // the folder holds the model alone.
        let names: Vec<_> = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(names, ["model.lsm"]);
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn truncated_and_corrupted_model_files_are_typed_errors() {
    let model = ShapeModel::fit(
        &octahedron(1.0),
        &octahedron_family(6),
        Encoding::Lie,
        ComponentCount::Count(2),
    )
    .unwrap();
    let bytes = model.to_bytes();
    for cut in 0..bytes.len() {
        assert!(
            matches!(
                ShapeModel::from_bytes(&bytes[..cut]),
                Err(ModelError::File { .. })
            ),
            "cut at {cut}"
        );
    }
    for position in (0..bytes.len()).step_by(7) {
        let mut flipped = bytes.clone();
        flipped[position] ^= 0x10;
        assert!(
            ShapeModel::from_bytes(&flipped).is_err(),
            "bit flip at {position}"
        );
    }
    let mut future = bytes.clone();
    future[8] = 9;
    assert!(
        ShapeModel::from_bytes(&future)
            .unwrap_err()
            .to_string()
            .contains("version 9")
    );
    assert!(
        ShapeModel::from_bytes(b"not a model at all")
            .unwrap_err()
            .to_string()
            .contains("LIESHAPE")
    );
    assert!(ShapeModel::load("/nonexistent/model.lsm".as_ref()).is_err());
}

#[test]
fn bad_input_is_a_typed_error() {
    let meshes = octahedron_family(4);
    assert!(
        ShapeModel::fit(
            &octahedron(1.0),
            &meshes[..1],
            Encoding::Lie,
            ComponentCount::All
        )
        .is_err()
    );
    assert!(
        ShapeModel::fit(
            &octahedron(1.0),
            &meshes,
            Encoding::Lie,
            ComponentCount::Count(99)
        )
        .is_err()
    );
    let model = ShapeModel::fit(
        &octahedron(1.0),
        &meshes,
        Encoding::Lie,
        ComponentCount::All,
    )
    .unwrap();
    assert!(model.synthesize(&[f64::NAN]).is_err());
    assert!(model.synthesize(&vec![0.0; 99]).is_err());
    let flat = octahedron(1.0)
        .with_vertices(vec![Vector3::zeros(); 6])
        .unwrap();
    assert!(matches!(model.project(&flat), Err(ModelError::Encode(_))));
    assert!(matches!(
        model.project_many(&[octahedron(1.1), flat]),
        Err(ModelError::Deformation { mesh: 1, .. })
    ));
}
