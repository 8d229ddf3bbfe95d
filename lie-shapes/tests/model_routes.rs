//! `ShapeModel::fit` picks the route its samples and options name: the held
//! inputs (meshes, borrowed or owned encodings) give one model bit for bit,
//! the streamed ones reach the statistics' route `options.route` names (the
//! statistics' own fit of the same batches about the same mean, bit for
//! bit), and what a route cannot take is refused by the option's name.

mod common;

use common::{grid, warps};
use lie_shapes::{
    EncodedMeshes, Encoding, FitRoute, MeshEncoder, MeshSynthesis, ModelError, ModelOptions,
    ModelStatistics, Samples, ShapeModel,
};
use lie_stats::{ComponentCount, Pga, PgaOptions, PgaRoute, Samples as Produced, SketchOptions};
use std::ops::Range;

/// Meshes of a grid's topology (dimension above the count, so that the
/// dual and blocked routes differ) and their encoder.
fn meshes(encoding: Encoding) -> (MeshEncoder, Vec<lie_shapes::Mesh>) {
    let template = grid(6);
    let meshes = warps(&template, 12);
    (MeshEncoder::new(&template, encoding).unwrap(), meshes)
}

/// The options with every mesh's coefficients.
fn options(encoding: Encoding, route: FitRoute) -> ModelOptions {
    ModelOptions {
        coefficients: true,
        ..ModelOptions::new(encoding, ComponentCount::Count(3)).with_route(route)
    }
}

#[test]
fn held_inputs_give_one_model_bit_for_bit() {
    for encoding in [Encoding::Lie, Encoding::LieMatrices] {
        let (encoder, meshes) = meshes(encoding);
        let options = options(encoding, FitRoute::Held);
        let encoded = encoder.encode_all(&meshes).unwrap();
        let from_meshes = ShapeModel::fit(encoder.clone(), &meshes, &options).unwrap();
        let borrowed = ShapeModel::fit(encoder.clone(), &encoded, &options).unwrap();
        let owned = ShapeModel::fit(encoder.clone(), encoded, &options).unwrap();
        let streamed = ShapeModel::fit(encoder, Samples::streamed(&meshes), &options).unwrap();
        let bytes = from_meshes.model.to_bytes();
        for (name, fit) in [
            ("borrowed", &borrowed),
            ("owned", &owned),
            ("streamed", &streamed),
        ] {
            assert_eq!(fit.model.to_bytes(), bytes, "{encoding:?} {name}");
            assert_eq!(
                fit.coefficients, from_meshes.coefficients,
                "{encoding:?} {name}"
            );
        }
        let without = ModelOptions {
            coefficients: false,
            ..options
        };
        let (encoder, _) = self::meshes(encoding);
        let model_only = ShapeModel::fit(encoder, Samples::streamed(&meshes), &without).unwrap();
        assert_eq!(model_only.coefficients, None);
        assert_eq!(model_only.model.to_bytes(), bytes);
    }
}

/// A Euclidean model's streamed fit on each route is the statistics' fit of
/// the same encodings about the same mean on the matching route, bit for
/// bit (the streamed Euclidean mean is the held one's: summed in mesh order).
#[test]
fn a_streamed_fit_takes_the_route_its_options_name() {
    let encoding = Encoding::LieMatrices;
    let (encoder, meshes) = meshes(encoding);
    let held = ShapeModel::fit(encoder.clone(), &meshes, &options(encoding, FitRoute::Held));
    let ModelStatistics::Euclidean(held) = held.unwrap().model.statistics().clone() else {
        panic!("a Euclidean model");
    };
    let sketch = SketchOptions::default();
    for (route, statistics_route) in [
        (FitRoute::Held, PgaRoute::Exact),
        (
            FitRoute::Blocked { columns: 5 },
            PgaRoute::Blocked { columns: 5 },
        ),
        (FitRoute::Sketched(sketch), PgaRoute::Sketched(sketch)),
    ] {
        let options = options(encoding, route);
        let fit = ShapeModel::fit(encoder.clone(), Samples::streamed(&meshes), &options).unwrap();
        let ModelStatistics::Euclidean(streamed) = fit.model.statistics() else {
            panic!("a Euclidean model");
        };
        let mut produce = |range: Range<usize>| match encoder.encode_all(&meshes[range]) {
            Ok(EncodedMeshes::Euclidean(vectors)) => {
                Ok::<_, lie_stats::StatsError<lie_groups::Rn>>(vectors)
            }
            other => panic!("{other:?}"),
        };
        let reference = Pga::fit(
            Produced::Batches {
                count: meshes.len(),
                produce: &mut produce,
            },
            &PgaOptions {
                components: ComponentCount::Count(3),
                mean: Some(held.mean().clone()),
                route: statistics_route,
                coefficients: true,
                ..PgaOptions::default()
            },
        )
        .map_err(ModelError::from)
        .unwrap();
        assert_eq!(streamed, &reference.pga, "{route:?}");
        assert_eq!(fit.coefficients, reference.coefficients, "{route:?}");
        if route != FitRoute::Held {
            assert_ne!(streamed.eigenvalues(), held.eigenvalues(), "{route:?}");
        }
    }
}

#[test]
fn what_a_route_or_an_input_cannot_take_is_refused_by_name() {
    let (encoder, meshes) = meshes(Encoding::Lie);
    let sketched = options(Encoding::Lie, FitRoute::Sketched(SketchOptions::default()));
    let encoded = encoder.encode_all(&meshes).unwrap();
    for refused in [
        ShapeModel::fit(encoder.clone(), &meshes, &sketched).unwrap_err(),
        ShapeModel::fit(encoder.clone(), &encoded, &sketched).unwrap_err(),
        ShapeModel::fit(encoder.clone(), encoded, &sketched).unwrap_err(),
    ] {
        assert!(refused.to_string().contains("options.route"), "{refused}");
    }
    let model = ShapeModel::fit(encoder, &meshes, &options(Encoding::Lie, FitRoute::Held))
        .unwrap()
        .model;
    let mut ignore = |_: &EncodedMeshes| {};
    let watched = Samples::Streamed {
        meshes: &meshes,
        each_batch: Some(&mut ignore),
    };
    let refused = model.batch().project(watched).unwrap_err();
    assert!(refused.to_string().contains("each_batch"), "{refused}");
    // Streamed meshes project as held ones.
    assert_eq!(
        model.batch().project(Samples::streamed(&meshes)).unwrap(),
        model.batch().project(&meshes).unwrap()
    );
    let lists: Vec<&[f64]> = vec![&[0.5, -0.2]; 3];
    let kept = model
        .batch()
        .synthesize(&lists, MeshSynthesis::meshes())
        .unwrap();
    let handed = model
        .batch()
        .synthesize(
            &lists,
            MeshSynthesis::WithMatrices(&|_, _, mesh| Ok::<_, ModelError>(mesh)),
        )
        .unwrap();
    assert_eq!(kept, handed);
}
