//! `ShapeModel::fit_and_project_meshes`, which encodes the meshes as it
//! fits (never holding all their encodings): the same model as the fit of
//! held encodings (bit for bit for the Lie encoding, to rounding for the
//! Euclidean ones), every encoding shown once, errors naming the mesh.

use lie_groups::testing::SplitMix64;
use lie_shapes::{
    EncodedMeshes, Encoding, Mesh, MeshEncoder, ModelError, ModelOptions, ModelStatistics,
    ShapeModel,
};
use lie_stats::{ComponentCount, StatsError};
use nalgebra::Vector3;

/// A bumpy `side x side` grid: `2 (side - 1)^2` triangles (4,050 for 46,
/// so that the Lie mean runs in two blocks of triangles, 2,048 and 2,002).
fn grid(side: usize) -> Mesh {
    let vertices = (0..side * side)
        .map(|k| {
            let (x, y) = ((k % side) as f64 * 0.1, (k / side) as f64 * 0.1);
            Vector3::new(x, y, 0.1 * (3.0 * x).sin() * (2.0 * y).cos())
        })
        .collect();
    let mut triangles = Vec::new();
    for r in 0..side - 1 {
        for c in 0..side - 1 {
            let v = (r * side + c) as u32;
            let s = side as u32;
            triangles.push([v, v + 1, v + s]);
            triangles.push([v + 1, v + s + 1, v + s]);
        }
    }
    Mesh::new(vertices, triangles).expect("a valid grid")
}

/// `n` smooth warps of `template` (bend, stretch, twist) with small noise.
fn warps(template: &Mesh, n: usize) -> Vec<Mesh> {
    let mut numbers = SplitMix64(7);
    (0..n)
        .map(|k| {
            let a = 0.2 + k as f64 / n as f64;
            let vertices = template
                .vertices()
                .iter()
                .map(|p| {
                    let twist = nalgebra::Rotation3::from_euler_angles(0.3 * a * p.y, 0.0, 0.2 * a);
                    let noise = Vector3::from_fn(|_, _| 0.002 * numbers.next_signed());
                    twist * Vector3::new(p.x * (1.0 + a), p.y, p.z + 0.2 * a * p.x * p.x) + noise
                })
                .collect();
            template.with_vertices(vertices).expect("finite warp")
        })
        .collect()
}

/// A model and its training meshes' coefficients.
type Fitted = (ShapeModel, Vec<Vec<f64>>);

/// The fit of `meshes` by `fit_and_project_meshes`, with every encoding it
/// showed, and by `fit_and_project` of the held encodings.
fn both_fits(meshes: &[Mesh], encoding: Encoding) -> (Fitted, Vec<EncodedMeshes>, Fitted) {
    let encoder = MeshEncoder::new(&grid(46), encoding).unwrap();
    let options = ModelOptions::new(encoding, ComponentCount::All);
    let mut shown = Vec::new();
    let streamed = ShapeModel::fit_and_project_meshes(encoder.clone(), meshes, &options, |b| {
        shown.push(b.clone())
    })
    .unwrap();
    let held = ShapeModel::fit_and_project(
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
        let Err(error) =
            ShapeModel::fit_and_project_meshes(encoder.clone(), &meshes, &options, |_| {})
        else {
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
        let one = ShapeModel::fit_and_project_meshes(encoder, &meshes[..1], &options, |_| {});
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
        ShapeModel::fit_and_project_meshes(other, &meshes, &options, |_| {}),
        Err(ModelError::EncodingMismatch { .. })
    ));
}
