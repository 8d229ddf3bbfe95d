//! The shape model: fit, project, synthesize, save and load, and bad files.

mod common;

use common::{octahedron, octahedron_family};
use lie_shapes::{Encoding, ModelError, ShapeModel, rms_edge_error};
use lie_stats::ComponentCount;
use nalgebra::Vector3;

/// The encodings whose full-component rebuilds these tests bound (the
/// regularized encoding has its own tests, in `regularized.rs`).
const REBUILDING: [Encoding; 3] = [
    Encoding::Lie,
    Encoding::SumnerPopovic,
    Encoding::LieMatrices,
];

#[test]
fn every_encoding_fits_and_reconstructs_with_all_components() {
    let meshes = octahedron_family(12);
    for encoding in REBUILDING {
        let model =
            common::fit_meshes(&octahedron(1.0), &meshes, encoding, ComponentCount::All).unwrap();
        // This one-parameter family's tail variances fall below PGA's
        // numerical rank (`1e-12 max(n, d)` of the largest), so "all"
        // directions drop them: each dropped one is below that threshold,
        // and their sum (the total less the kept, up to the sum's rounding
        // of n eps of the total) is the mean squared tangent residual over
        // the family. A tangent residual r changes a triangle's deformation
        // by at most |r| e^|xi| to first order (|xi| <= 0.7 here: a factor
        // of 2), which the least-squares solve passes on to each edge (an
        // orthogonal projection), so the RMS over the family of the edge
        // errors is at most 2 sqrt(dropped) times the longest edge.
        let n = meshes.len() as f64;
        let eigenvalues = model.eigenvalues();
        let kept: f64 = eigenvalues.iter().sum();
        let total = model.total_variance();
        let rounding = n * f64::EPSILON * total;
        let dropped = (total - kept).max(0.0) + rounding;
        let dimension = encoding.tangent_dimension(model.template().triangle_count());
        let rank = meshes.len().min(dimension);
        let threshold = 1e-12 * meshes.len().max(dimension) as f64 * eigenvalues[0];
        let most = (rank - eigenvalues.len()) as f64 * threshold + rounding;
        assert!(
            dropped <= most,
            "{encoding:?}: dropped {dropped:e} > {most:e}"
        );
        let squares: f64 = meshes
            .iter()
            .map(|m| {
                let rebuilt = model.reconstruct(m, model.component_count()).unwrap();
                rms_edge_error(&rebuilt, m).unwrap().powi(2)
            })
            .sum();
        let rms = (squares / n).sqrt();
        let bound = 2.0 * dropped.sqrt() * common::longest_edge(&meshes[meshes.len() - 1]);
        assert!(rms <= bound, "{encoding:?}: {rms:e} > {bound:e}");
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
fn a_family_of_full_numerical_rank_is_rebuilt_to_rounding_by_all_components() {
    // Four meshes of the family: three directions, all above the numerical
    // rank, so each mesh's tangent is in their span and is rebuilt exactly
    // but for rounding. The directions come from the Gram matrix's
    // eigenvectors scaled by 1 / sqrt(lambda_k), so projecting onto them and
    // back is the projector onto the span up to about eps sqrt(lambda_1 /
    // lambda_k) relative (16 eps for the few products involved); to first
    // order each triangle's deformation, so each edge, carries that (times 2
    // for exp's derivative here, see above) on top of the solve's own floor
    // (twice it, as the solve's rounding is of the floor's size).
    let meshes = octahedron_family(4);
    for encoding in REBUILDING {
        let model =
            common::fit_meshes(&octahedron(1.0), &meshes, encoding, ComponentCount::All).unwrap();
        assert_eq!(model.component_count(), 3, "{encoding:?}");
        let eigenvalues = model.eigenvalues();
        let spread = (eigenvalues[0] / eigenvalues[2]).sqrt();
        for m in &meshes {
            let rebuilt = model.reconstruct(m, 3).unwrap();
            let error = rms_edge_error(&rebuilt, m).unwrap();
            let floor = common::reconstruction_floor(&octahedron(1.0), m);
            let bound = 2.0 * floor + 2.0 * 16.0 * f64::EPSILON * spread * common::longest_edge(m);
            assert!(error <= bound, "{encoding:?}: {error:e} > {bound:e}");
        }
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
        let model = common::fit_meshes(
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
    let model = common::fit_meshes(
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
        common::fit_meshes(
            &octahedron(1.0),
            &meshes[..1],
            Encoding::Lie,
            ComponentCount::All
        )
        .is_err()
    );
    assert!(
        common::fit_meshes(
            &octahedron(1.0),
            &meshes,
            Encoding::Lie,
            ComponentCount::Count(99)
        )
        .is_err()
    );
    let model = common::fit_meshes(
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
        model.batch().project(&[octahedron(1.1), flat]),
        Err(ModelError::Deformation { mesh: 1, .. })
    ));
}
