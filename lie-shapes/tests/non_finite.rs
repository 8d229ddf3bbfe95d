//! NaN and infinity in every float argument of the crate's public API: a
//! checked function returns the typed error that names where the bad number
//! is (vertex, triangle, coefficient, body); the drawing functions draw
//! nothing for it and return; nothing panics, hangs, or returns a NaN.

mod common;

use common::octahedron;
use lie_groups::testing::strategies::non_finite;
use lie_groups::{FixedLieGroup, GT, LieGroup, Power};
use lie_shapes::{
    CanonicalTriangle, DeformationError, DeformationTemplate, Degeneracy, Encoding, MeshError,
    ModelError, ReconstructionError, Reconstructor, RegularizedGradients, ShapeModel,
    deformation_matrix, encode_triangle, interpolate_meshes,
};
use lie_stats::ComponentCount;
use nalgebra::{Matrix3, Vector3, Vector6};
use proptest::prelude::*;
use std::sync::OnceLock;

/// A small fitted model of octahedra, built once.
fn model() -> &'static ShapeModel {
    static MODEL: OnceLock<ShapeModel> = OnceLock::new();
    MODEL.get_or_init(|| {
        let meshes: Vec<_> = (0..5).map(|k| octahedron(1.0 + 0.15 * k as f64)).collect();
        common::fit_meshes(
            &octahedron(1.0),
            &meshes,
            Encoding::Lie,
            ComponentCount::Count(2),
        )
        .expect("fits")
    })
}

/// Six numbers with one of them replaced.
fn six(values: [f64; 6], index: usize, value: f64) -> [f64; 6] {
    let mut v = values;
    v[index % 6] = value;
    v
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    #[test]
    fn meshes_name_the_vertex(vertex in 0usize..6, coordinate in 0usize..3, value in non_finite()) {
        let mesh = octahedron(1.0);
        let mut vertices = mesh.vertices().to_vec();
        vertices[vertex][coordinate] = value;
        let expected = format!("vertex {vertex} has a non-finite coordinate");
        for result in [
            lie_shapes::Mesh::new(vertices.clone(), mesh.triangles().to_vec()),
            mesh.with_vertices(vertices),
        ] {
            match result {
                Err(MeshError::Invalid(message)) => assert!(message.contains(&expected), "{message}"),
                other => panic!("expected MeshError::Invalid, got {other:?}"),
            }
        }
    }

    #[test]
    fn triangles_and_their_encoding(index in 0usize..6, value in non_finite()) {
        let edges = |v: [f64; 6]| [Vector3::new(v[0], v[1], v[2]), Vector3::new(v[3], v[4], v[5])];
        let regular = [1.0, 0.0, 0.0, 0.3, 0.8, 0.1];
        assert_eq!(
            CanonicalTriangle::new(edges(six(regular, index, value))).unwrap_err(),
            Degeneracy::NonFinite
        );
        let template = CanonicalTriangle::new(edges(regular)).unwrap();
        assert_eq!(
            encode_triangle(&template, edges(six(regular, index, value))).unwrap_err(),
            Degeneracy::NonFinite
        );
        // An invalid element: the unchecked matrix does not panic, and the
        // checked decoding names the triangle.
        let broken = GT::exp(&Vector6::from_column_slice(&six([0.1; 6], index, value)));
        assert!(broken.validate().is_err());
        let _ = deformation_matrix(&template, &broken);
        let mesh = octahedron(1.0);
        let mut factors = vec![GT::identity(); 8];
        factors[index] = broken;
        let decoded = DeformationTemplate::new(&mesh).unwrap().decode(&Power::new(factors));
        assert!(
            matches!(decoded, Err(DeformationError::InvalidElement { triangle, .. }) if triangle == index),
            "{decoded:?}"
        );
    }

    #[test]
    fn decoding_and_reconstruction_name_the_triangle(triangle in 0usize..8, entry in 0usize..9, value in non_finite()) {
        let mesh = octahedron(1.0);
        let template = DeformationTemplate::new(&mesh).unwrap();
        let mut factors = template.encode(&octahedron(1.3)).unwrap().into_factors();
        let mut tangent = factors[triangle].log();
        tangent[entry % 6] = value;
        factors[triangle] = GT::exp(&tangent);
        let decoded = template.decode(&Power::new(factors));
        assert!(
            matches!(decoded, Err(DeformationError::InvalidElement { triangle: t, .. }) if t == triangle),
            "{decoded:?}"
        );
        let mut matrices = vec![Matrix3::identity(); 8];
        matrices[triangle][entry] = value;
        let reconstructor = Reconstructor::new(&mesh).unwrap();
        let rebuilt = reconstructor.reconstruct(&matrices);
        assert!(
            matches!(rebuilt, Err(ReconstructionError::NonFinite { triangle: t }) if t == triangle),
            "{rebuilt:?}"
        );
        let placed = reconstructor.reconstruct_at(&[Matrix3::identity(); 8], Vector3::new(value, 0.0, 0.0));
        assert!(placed.is_err(), "a non-finite centroid gave {placed:?}");
        let mut edges = vec![[Vector3::x(), -Vector3::x(), Vector3::zeros()]; 8];
        edges[triangle][entry % 3][entry / 3] = value;
        assert!(reconstructor.reconstruct_from_edges(&edges).is_err());
        let smooth = RegularizedGradients::new(&mesh).unwrap();
        let short = smooth.roughness(&matrices[..triangle]);
        assert!(matches!(short, Err(DeformationError::SizeMismatch { expected: 8, .. })), "{short:?}");
        let roughness = smooth.roughness(&matrices);
        assert!(
            matches!(roughness, Err(DeformationError::NonFinite { triangle: t }) if t == triangle),
            "{roughness:?}"
        );
    }

    #[test]
    fn models_refuse_bad_coefficients(k in 0usize..2, value in non_finite()) {
        let model = model();
        let mut coefficients = vec![0.1, -0.1];
        coefficients[k] = value;
        assert!(matches!(model.matrices(&coefficients), Err(ModelError::LieStatistics(_))));
        assert!(matches!(model.synthesize(&coefficients), Err(ModelError::LieStatistics(_))));
        let lists: Vec<&[f64]> = vec![&[0.1, 0.1], &coefficients];
        assert!(matches!(model.batch().synthesize(&lists, lie_shapes::MeshSynthesis::meshes()), Err(ModelError::LieStatistics(_))));
        let mesh = octahedron(1.0);
        let template = DeformationTemplate::new(&mesh).unwrap();
        let reconstructor = Reconstructor::new(&mesh).unwrap();
        let path = interpolate_meshes(&template, &reconstructor, &mesh, &octahedron(1.4), &[0.0, value]);
        assert!(matches!(path, Err(ModelError::LieStatistics(_))), "{path:?}");
    }
}
