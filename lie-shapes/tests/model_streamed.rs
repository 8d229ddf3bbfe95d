//! `ShapeModel::fit_and_project_meshes`, which encodes the meshes as it
//! fits (never holding all their encodings): the same model as the fit of
//! held encodings (bit for bit for the Lie encoding, to rounding for the
//! Euclidean ones), every encoding shown once, errors naming the mesh.

mod common;

use common::{grid, warps};
use lie_shapes::{
    EncodedMeshes, Encoding, Mesh, MeshEncoder, ModelError, ModelOptions, ModelStatistics,
    ShapeModel,
};
use lie_stats::{ComponentCount, StatsError};

/// A model and its training meshes' coefficients.
type Fitted = (ShapeModel, Vec<Vec<f64>>);

/// The fit of `meshes` by `fit_and_project_meshes`, with every encoding it
/// showed, and by `fit_and_project` of the held encodings.
fn both_fits(meshes: &[Mesh], encoding: Encoding) -> (Fitted, Vec<EncodedMeshes>, Fitted) {
    let encoder = MeshEncoder::new(&grid(46), encoding).unwrap();
    let options = ModelOptions::new(encoding, ComponentCount::All);
    let mut shown = Vec::new();
    let streamed =
        common::fit_streamed(encoder.clone(), meshes, &options, |b| shown.push(b.clone())).unwrap();
    let held = common::fit_and_project(
        encoder.clone(),
        encoder.encode_all(meshes).unwrap(),
        &options,
    )
    .unwrap();
    (streamed, shown, held)
}

/// Every encoding shown once, in order, batch by batch: the held ones.
fn shown_are_the_encodings(shown: Vec<EncodedMeshes>, encoder: &MeshEncoder, meshes: &[Mesh]) {
    let all = match encoder.encode_all(meshes).unwrap() {
        EncodedMeshes::Lie(v) => v.len(),
        EncodedMeshes::Euclidean(v) => v.len(),
    };
    assert_eq!(shown.iter().map(EncodedMeshes::len).sum::<usize>(), all);
    let mut first = 0;
    for batch in shown {
        let part = encoder
            .encode_all(&meshes[first..first + batch.len()])
            .unwrap();
        first += batch.len();
        assert_eq!(batch, part);
    }
}

#[test]
fn the_lie_fit_of_meshes_is_the_fit_of_their_encodings_bit_for_bit() {
    let meshes = warps(&grid(46), 70); // two batches of the fit
    let ((model, coefficients), shown, (held, held_coefficients)) =
        both_fits(&meshes, Encoding::Lie);
    match (model.statistics(), held.statistics()) {
        (ModelStatistics::Lie(a), ModelStatistics::Lie(b)) => assert_eq!(a, b),
        other => panic!("{other:?}"),
    }
    assert_eq!(coefficients, held_coefficients);
    shown_are_the_encodings(shown, model.encoder(), &meshes);
}

/// The Euclidean fits sum the mean in the same order whether the encodings
/// are held or not: the same model and coefficients exactly.
#[test]
fn a_euclidean_fit_of_meshes_is_the_fit_of_their_encodings_bit_for_bit() {
    let meshes = warps(&grid(46), 12);
    for encoding in [
        Encoding::SumnerPopovic,
        Encoding::LieMatrices,
        Encoding::Regularized,
    ] {
        let ((model, coefficients), shown, (held, held_coefficients)) =
            both_fits(&meshes, encoding);
        shown_are_the_encodings(shown, model.encoder(), &meshes);
        match (model.statistics(), held.statistics()) {
            (ModelStatistics::Euclidean(a), ModelStatistics::Euclidean(b)) => assert_eq!(a, b),
            other => panic!("{encoding:?}: {other:?}"),
        }
        assert_eq!(coefficients, held_coefficients, "{encoding:?}");
    }
}

#[test]
fn bad_meshes_and_options_are_typed_errors() {
    let template = grid(46);
    let mut meshes = warps(&template, 5);
    // Triangle 3,000 of mesh 3 collapses to a point, and with it every
    // triangle with two of its corners: the first of them (in the second
    // block of the Lie mean) is the one named.
    let [a, b, c] = template.triangles()[3000];
    let mut vertices = meshes[3].vertices().to_vec();
    vertices[b as usize] = vertices[a as usize];
    vertices[c as usize] = vertices[a as usize];
    meshes[3] = template.with_vertices(vertices).unwrap();
    let first_collapsed = template
        .triangles()
        .iter()
        .position(|t| t.iter().filter(|v| [a, b, c].contains(v)).count() >= 2)
        .unwrap();
    assert!(first_collapsed >= 2048);
    let named = format!("triangle {first_collapsed} ");
    // Both kinds of statistics: Lie matrices are Euclidean but encoded by
    // the Lie encoding, which rejects degenerate targets.
    for encoding in [Encoding::Lie, Encoding::LieMatrices] {
        let encoder = MeshEncoder::new(&template, encoding).unwrap();
        let options = ModelOptions::new(encoding, ComponentCount::All);
        let Err(error) = common::fit_streamed(encoder.clone(), &meshes, &options, |_| {}) else {
            panic!("{encoding:?}: a mesh with a collapsed triangle was fitted");
        };
        match &error {
            ModelError::Deformation { mesh: 3, source } => {
                assert!(
                    source.to_string().contains(&named),
                    "{encoding:?}: {source}"
                )
            }
            other => panic!("{encoding:?}: {other}"),
        }
        let one = common::fit_streamed(encoder, &meshes[..1], &options, |_| {});
        assert!(
            matches!(
                one.as_ref().map(|_| ()),
                Err(ModelError::LieStatistics(StatsError::TooFewSamples {
                    needed: 2,
                    found: 1
                })) | Err(ModelError::EuclideanStatistics(StatsError::TooFewSamples {
                    needed: 2,
                    found: 1
                }))
            ),
            "{encoding:?}"
        );
    }
    let other = MeshEncoder::new(&template, Encoding::LieMatrices).unwrap();
    let options = ModelOptions::new(Encoding::Lie, ComponentCount::All);
    assert!(matches!(
        common::fit_streamed(other, &meshes, &options, |_| {}),
        Err(ModelError::EncodingMismatch { .. })
    ));
}
