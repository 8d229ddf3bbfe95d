//! NaN and infinity in every float argument of the crate's public API: a
//! checked function returns the typed error that names where the bad number
//! is (vertex, triangle, coefficient, body); the drawing functions draw
//! nothing for it and return; nothing panics, hangs, or returns a NaN.

mod common;

use common::octahedron;
use lie_groups::testing::strategies::non_finite;
use lie_groups::{FixedLieGroup, GT, LieGroup, Power};
use lie_shapes::makehuman::{BodyParameters, MakeHumanError, write_parameters};
use lie_shapes::reproduce::{ReproduceError, ReproduceOptions, reproduce};
use lie_shapes::{
    CanonicalTriangle, Canvas, DeformationError, DeformationTemplate, Degeneracy, Encoding,
    LengthUnit, MeshError, ModelError, ReconstructionError, Reconstructor, RegularizedGradients,
    Series, ShapeModel, View, deformation_matrix, encode_triangle, fit_linear, interpolate_meshes,
    line_chart, predict_linear, render,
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
        ShapeModel::fit(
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
        assert!(matches!(model.matrices(&coefficients), Err(ModelError::Statistics(_))));
        assert!(matches!(model.synthesize(&coefficients), Err(ModelError::Statistics(_))));
        let lists: Vec<&[f64]> = vec![&[0.1, 0.1], &coefficients];
        assert!(matches!(model.synthesize_many(&lists), Err(ModelError::Statistics(_))));
        let mesh = octahedron(1.0);
        let template = DeformationTemplate::new(&mesh).unwrap();
        let reconstructor = Reconstructor::new(&mesh).unwrap();
        let path = interpolate_meshes(&template, &reconstructor, &mesh, &octahedron(1.4), &[0.0, value]);
        assert!(matches!(path, Err(ModelError::Statistics(_))), "{path:?}");
    }

    #[test]
    fn regression_refuses_non_finite_data(row in 0usize..4, column in 0usize..2, value in non_finite()) {
        let mut x: Vec<Vec<f64>> = (0..4).map(|i| vec![i as f64, (i * i) as f64]).collect();
        let y = vec![1.0, 2.0, 5.0, 10.0];
        assert!(fit_linear(&x, &y).is_some());
        let mut bad_y = y.clone();
        bad_y[row] = value;
        assert!(fit_linear(&x, &bad_y).is_none());
        x[row][column] = value;
        assert!(fit_linear(&x, &y).is_none());
        assert_eq!(predict_linear(&[1.0, 2.0, 3.0], &[1.0, value]), None);
        assert_eq!(predict_linear(&[1.0, value, 3.0], &[1.0, 1.0]), None);
        // Unit conversion is plain arithmetic: it propagates.
        assert!(!LengthUnit::Decimetre.to_millimetres(value).is_finite());
    }

    #[test]
    fn drawing_skips_what_it_cannot_place(index in 0usize..4, value in non_finite()) {
        let mut canvas = Canvas::new(16, 16, [255; 3]);
        let mut ends = [2.0, 3.0, 12.0, 9.0];
        ends[index] = value;
        canvas.line((ends[0], ends[1]), (ends[2], ends[3]), [0; 3]);
        assert!((0..16).all(|x| (0..16).all(|y| canvas.pixel(x, y) == [255; 3])), "a non-finite line drew pixels");
        let mut points = vec![(0.0, 1.0), (1.0, 2.0), (2.0, 1.5)];
        points[index % 3].1 = value;
        let chart = line_chart("t", "x", "y", &[Series { name: "s".into(), points }], 200, 120);
        assert_eq!((chart.width(), chart.height()), (200, 120));
        let mesh = octahedron(1.0);
        let mut low = [-1.0, -1.0, -1.0];
        low[index % 3] = value;
        let image = render(&mesh, View::Front, 24, 24, (Vector3::from(low), Vector3::repeat(1.0)));
        assert_eq!(image.width(), 24);
    }

    #[test]
    fn body_parameters_name_the_body(field in 0usize..13, value in non_finite()) {
        let mut p = BodyParameters::average();
        p.measures.push(("measure-waist-circ".into(), 0.2));
        let good = p.clone();
        let slot = match field {
            0 => &mut p.gender,
            1 => &mut p.age,
            2 => &mut p.years,
            3 => &mut p.muscle,
            4 => &mut p.weight,
            5 => &mut p.height,
            6 => &mut p.proportions,
            7 => &mut p.cupsize,
            8 => &mut p.firmness,
            9 => &mut p.african,
            10 => &mut p.asian,
            11 => &mut p.caucasian,
            _ => &mut p.measures[0].1,
        };
        *slot = value;
        let table = vec![good, p.clone()];
        let path = std::env::temp_dir().join(format!("lie-shapes-nonfinite-{}-{field}.csv", std::process::id()));
        let written = write_parameters(&path, &table);
        assert!(matches!(written, Err(MakeHumanError::BadParameter { body: 1, .. })), "{written:?}");
        assert!(!path.exists(), "a refused table was written");
        if let Some(dir) = common::makehuman_dir() {
            let assets = assets(&dir);
            let body = assets.body(&p, 4);
            assert!(matches!(body, Err(MakeHumanError::BadParameter { body: 4, .. })), "{body:?}");
        }
    }

    #[test]
    fn reproduce_options(which in 0usize..2, value in non_finite()) {
        let mut options = ReproduceOptions {
            data: "/nonexistent".into(),
            out: std::env::temp_dir().join("lie-shapes-nonfinite-reproduce"),
            ..ReproduceOptions::default()
        };
        if which == 0 {
            options.test_fraction = value;
        } else {
            options.sigmas = value;
        }
        assert!(matches!(reproduce(&options), Err(ReproduceError::Option(_))));
    }
}

fn assets(dir: &std::path::Path) -> &'static lie_shapes::makehuman::Assets {
    static ASSETS: OnceLock<lie_shapes::makehuman::Assets> = OnceLock::new();
    ASSETS.get_or_init(|| lie_shapes::makehuman::Assets::load(dir).expect("assets load"))
}
