//! The shape model's bounded-memory routes against the held route on the
//! same meshes: the sketched one (`FitRoute::Sketched`: the mean by passes
//! and the randomized range finder) and the blocked one (`FitRoute::Blocked`:
//! the held route's mean, the exact PGA a block of tangents at a time).

mod common;

use common::{octahedron, octahedron_family};
use lie_shapes::{
    EncodedMeshes, Encoding, FitRoute, MeshEncoder, ModelOptions, ModelStatistics, ShapeModel,
};
use lie_stats::{ComponentCount, MeanOptions, MeanStep, SketchOptions};

const EPS: f64 = f64::EPSILON;

/// The model, the coefficients and how many meshes `each_batch` saw.
fn fit(
    encoding: Encoding,
    meshes: &[lie_shapes::Mesh],
    route: FitRoute,
) -> (ShapeModel, Vec<Vec<f64>>, usize) {
    fit_stepping(encoding, meshes, route, MeanStep::Fixed)
}

/// [`fit`] with the mean's iterations taking `step`.
fn fit_stepping(
    encoding: Encoding,
    meshes: &[lie_shapes::Mesh],
    route: FitRoute,
    step: MeanStep,
) -> (ShapeModel, Vec<Vec<f64>>, usize) {
    let encoder = MeshEncoder::new(&octahedron(1.0), encoding).unwrap();
    let options = ModelOptions {
        route,
        mean: MeanOptions {
            step,
            ..MeanOptions::default()
        },
        ..ModelOptions::new(encoding, ComponentCount::Count(4))
    };
    let mut seen = 0;
    let (model, coefficients) =
        common::fit_streamed(encoder, meshes, &options, |b| seen += b.len()).unwrap();
    (model, coefficients, seen)
}

/// This family has numerical rank 6 (the held fit refuses a seventh
/// direction), below the sketch's width `l = min(4 + p, n)`: the sketch's range
/// holds every sample, so the sketched fit is the exact one up to rounding.
/// Bound, per eigenvalue (Weyl: `|d lambda| <= |dC|_2`): each route's
/// covariance, or `B B^T` with `Q` orthonormalized, rounds its dot products
/// of length `d` and its factorizations of size `n` and `l` to
/// `(d + n + l) eps lambda_1`; two routes, twice that. The Lie mean comes
/// from two iterations (blocks of triangles, whole meshes) that each stop
/// within `tau` (1e-10) of the fixed point (their updates contract by less
/// than 1/2 here; the Newton step's within `tau^2`, `MeanStep::Newton`
/// taking the sketch's place in the second run), so the means differ by
/// `2 tau`, which moves each
/// sample's log by at most twice that and an eigenvalue by
/// `2 |X| |dX| <= 8 tau sqrt(lambda_1)`. The coefficients of the two
/// widest-gapped directions agree up to their signs within Davis-Kahan's
/// `|dC| / gap` times the largest sample's length `sqrt(n lambda_total)`.
#[test]
fn a_sketch_wider_than_the_rank_is_the_exact_fit() {
    let meshes = octahedron_family(20);
    let n = meshes.len() as f64;
    let l = (4 + SketchOptions::default().oversampling).min(meshes.len()) as f64;
    let sketched = FitRoute::Sketched(SketchOptions::default());
    let runs = [
        (Encoding::SumnerPopovic, MeanStep::Fixed),
        (Encoding::Lie, MeanStep::Fixed),
        (Encoding::Lie, MeanStep::Newton),
    ];
    for (encoding, step) in runs {
        let (held, held_c, _) = fit(encoding, &meshes, FitRoute::Held);
        let (sketch, sketch_c, seen) = fit_stepping(encoding, &meshes, sketched, step);
        assert_eq!(seen, meshes.len(), "each_batch sees every mesh once");
        let d = encoding.tangent_dimension(8) as f64;
        let lambda = held.eigenvalues();
        let mean_term = if encoding == Encoding::Lie {
            8.0 * 1e-10 * lambda[0].sqrt()
        } else {
            0.0
        };
        let bound = 2.0 * (d + n + l) * EPS * lambda[0] + mean_term;
        for (a, b) in sketch.eigenvalues().iter().zip(&lambda) {
            assert!(
                (a - b).abs() <= bound,
                "{encoding:?}: eigenvalue {a:e} against {b:e}, bound {bound:e}"
            );
        }
        if step == MeanStep::Fixed {
            // The Lie means stop apart (Newton's may land on the held bits).
            assert_eq!(
                sketch.total_variance().to_bits() == held.total_variance().to_bits(),
                encoding != Encoding::Lie
            );
        }
        assert!((sketch.total_variance() - held.total_variance()).abs() <= bound);
        let longest = (n * held.total_variance()).sqrt();
        for k in 0..2 {
            let gap = (lambda[k] - lambda[k + 1]).min(if k == 0 {
                f64::INFINITY
            } else {
                lambda[k - 1] - lambda[k]
            });
            let dot: f64 = held_c.iter().zip(&sketch_c).map(|(a, b)| a[k] * b[k]).sum();
            let sign = dot.signum();
            let tolerance = (bound / gap + 16.0 * EPS) * longest;
            for (a, b) in held_c.iter().zip(&sketch_c) {
                assert!(
                    (a[k] - sign * b[k]).abs() <= tolerance,
                    "{encoding:?}: coefficient {k}: {} against {}, bound {tolerance:e}",
                    a[k],
                    b[k]
                );
            }
        }
    }
}

#[test]
fn held_encodings_refuse_the_sketched_route_and_a_sketch_needs_a_count() {
    let meshes = octahedron_family(6);
    for encoding in [Encoding::Lie, Encoding::SumnerPopovic] {
        let encoder = MeshEncoder::new(&octahedron(1.0), encoding).unwrap();
        let samples: EncodedMeshes = encoder.encode_all(&meshes).unwrap();
        for route in [
            FitRoute::Blocked { columns: 3 },
            FitRoute::Sketched(SketchOptions::default()),
        ] {
            let options = ModelOptions {
                route,
                ..ModelOptions::new(encoding, ComponentCount::Count(2))
            };
            let refused = ShapeModel::fit(encoder.clone(), &samples, &options).unwrap_err();
            assert!(
                refused
                    .to_string()
                    .contains("sketched and blocked routes are for samples streamed"),
                "{refused}"
            );
        }
        let options = ModelOptions {
            route: FitRoute::Sketched(SketchOptions::default()),
            ..ModelOptions::new(encoding, ComponentCount::Count(2))
        };
        let all = ModelOptions {
            components: ComponentCount::All,
            ..options
        };
        let refused = common::fit_streamed(encoder, &meshes, &all, |_| {}).unwrap_err();
        assert!(refused.to_string().contains("needs a count"), "{refused}");
    }
}

/// The held and blocked routes' Lie mean iterates through the mesh kernels,
/// which give no Jacobians: a Newton step there is refused before any work,
/// held or streamed; the Euclidean encodings' mean (closed form) takes it.
#[test]
fn only_the_sketched_route_takes_newton_steps() {
    let meshes = octahedron_family(6);
    let newton = MeanOptions {
        step: MeanStep::Newton,
        ..MeanOptions::default()
    };
    for encoding in [Encoding::Lie, Encoding::SumnerPopovic] {
        let encoder = MeshEncoder::new(&octahedron(1.0), encoding).unwrap();
        let samples = encoder.encode_all(&meshes).unwrap();
        for route in [FitRoute::Held, FitRoute::Blocked { columns: 3 }] {
            let options = ModelOptions {
                route,
                mean: newton.clone(),
                ..ModelOptions::new(encoding, ComponentCount::Count(2))
            };
            let streamed = common::fit_streamed(encoder.clone(), &meshes, &options, |_| {});
            let held = ShapeModel::fit(encoder.clone(), &samples, &options).map(|f| f.model);
            for result in [streamed.map(|r| r.0), held] {
                match encoding {
                    Encoding::Lie => {
                        let refused = result.unwrap_err().to_string();
                        assert!(
                            refused.contains("Newton step of the mean is the sketched route's"),
                            "{refused}"
                        );
                    }
                    _ if route == FitRoute::Held => assert!(result.is_ok()),
                    _ => {}
                }
            }
        }
    }
}

/// `each_batch` sees every mesh once on every route: the held fit's dual
/// (dimension above the mesh count) and primal (below it, which reads the
/// meshes twice) routes, the sketched one (q + 2 passes after the mean) and
/// the blocked one (a pass per block, the later ones from the block on).
#[test]
fn each_batch_sees_every_mesh_once_on_every_route() {
    let sketched = FitRoute::Sketched(SketchOptions::default());
    // 8 triangles: dimension 48 (Lie) and 72 (Sumner-Popovic).
    for count in [20, 80] {
        let meshes = octahedron_family(count);
        for encoding in [Encoding::Lie, Encoding::SumnerPopovic] {
            for route in [FitRoute::Held, sketched, FitRoute::Blocked { columns: 7 }] {
                let (_, coefficients, seen) = fit(encoding, &meshes, route);
                assert_eq!(
                    (seen, coefficients.len()),
                    (count, count),
                    "{encoding:?} {route:?}"
                );
            }
        }
    }
}

/// A sketched model's directions are orthonormal to rounding (a Householder
/// basis), so its file reads back as any other.
#[test]
fn a_sketched_model_saves_and_loads_bit_for_bit() {
    let meshes = octahedron_family(20);
    let (model, _, _) = fit(
        Encoding::Lie,
        &meshes,
        FitRoute::Sketched(SketchOptions::default()),
    );
    let bytes = model.to_bytes();
    let back = ShapeModel::from_bytes(&bytes).unwrap();
    assert_eq!(back.to_bytes(), bytes);
    assert_eq!(back.eigenvalues(), model.eigenvalues());
}

/// Meshes read from files on every pass fit as the same meshes held, bit
/// for bit, on both routes; a file that cannot be read or encoded is named.
#[test]
fn mesh_files_read_on_every_pass_fit_as_the_meshes_held() {
    let folder = std::env::temp_dir().join(format!("lie-shapes-files-test-{}", std::process::id()));
    std::fs::create_dir_all(&folder).unwrap();
    let mut paths = Vec::new();
    let mut meshes = Vec::new();
    for (k, mesh) in octahedron_family(12).iter().enumerate() {
        let path = folder.join(format!(
            "body{k:02}.{}",
            if k % 2 == 0 { "obj" } else { "ply" }
        ));
        lie_shapes::io::write_mesh(&path, mesh).unwrap();
        meshes.push(lie_shapes::io::read_mesh(&path).unwrap());
        paths.push(path);
    }
    for encoding in [Encoding::Lie, Encoding::SumnerPopovic] {
        for route in [
            FitRoute::Held,
            FitRoute::Sketched(SketchOptions::default()),
            FitRoute::Blocked { columns: 5 },
        ] {
            let encoder = MeshEncoder::new(&octahedron(1.0), encoding).unwrap();
            let options = ModelOptions {
                route,
                ..ModelOptions::new(encoding, ComponentCount::Count(3))
            };
            let files = common::fit_and_project(
                encoder.clone(),
                lie_shapes::Samples::Files(&paths),
                &options,
            )
            .unwrap();
            let held = common::fit_streamed(encoder, &meshes, &options, |_| {}).unwrap();
            assert_eq!(
                files.0.to_bytes(),
                held.0.to_bytes(),
                "{encoding:?} {route:?}"
            );
            assert_eq!(files.1, held.1);
        }
    }
    let encoder = MeshEncoder::new(&octahedron(1.0), Encoding::Lie).unwrap();
    let options = ModelOptions::new(Encoding::Lie, ComponentCount::Count(3));
    let mut missing = paths.clone();
    missing[5] = folder.join("nowhere.obj");
    let error = common::fit_and_project(
        encoder.clone(),
        lie_shapes::Samples::Files(&missing),
        &options,
    )
    .unwrap_err();
    assert!(error.to_string().contains("nowhere.obj"), "{error}");
    // A mesh whose triangle 0 collapsed to a point cannot be encoded.
    let mut vertices = meshes[7].vertices().to_vec();
    let [a, b, c] = meshes[7].triangles()[0].map(|i| i as usize);
    (vertices[b], vertices[c]) = (vertices[a], vertices[a]);
    let collapsed = folder.join("collapsed.obj");
    lie_shapes::io::write_mesh(&collapsed, &meshes[7].with_vertices(vertices).unwrap()).unwrap();
    let mut bad = paths.clone();
    bad[7] = collapsed;
    // The held route finds it in the mean's blocks of triangles, the
    // sketched one in a whole batch of meshes: both name the file.
    let sketched = ModelOptions {
        route: FitRoute::Sketched(SketchOptions::default()),
        ..options.clone()
    };
    for options in [options, sketched] {
        let error =
            common::fit_and_project(encoder.clone(), lie_shapes::Samples::Files(&bad), &options)
                .unwrap_err();
        assert!(
            matches!(&error, lie_shapes::ModelError::MeshFile { mesh: 7, path, .. } if path.ends_with("collapsed.obj")),
            "{error}"
        );
        assert!(
            error.to_string().contains("collapsed.obj (mesh 7)"),
            "{error}"
        );
    }
    std::fs::remove_dir_all(&folder).unwrap();
}

/// The blocked route is the held fit: the same Lie mean bit for bit (the
/// held route's blocks of triangles, of another size, converge triangle by
/// triangle), and the same PGA to rounding. Its Gram entries are the held
/// ones' dot products of `d` terms summed in another order, at most
/// `2 gamma_d |x_i| |x_j|` apart, so the Gram matrices (and by Weyl the
/// eigenvalues) differ by at most `2 gamma_d n T` (`T` the total
/// variance), and the eigen-solvers add `n eps lambda_1` each; the test
/// allows twice the sum. Where the dimension is at most the mesh count
/// (Sumner-Popovic's 72 on 80 meshes), both take the covariance route,
/// which holds no tangents: bit for bit.
#[test]
fn the_blocked_route_is_the_held_fit() {
    for (count, columns) in [(20, 1), (20, 6), (20, 19), (20, 40), (80, 30)] {
        let meshes = octahedron_family(count);
        for encoding in [Encoding::Lie, Encoding::SumnerPopovic] {
            let (held, held_c, _) = fit(encoding, &meshes, FitRoute::Held);
            let (blocked, blocked_c, _) = fit(encoding, &meshes, FitRoute::Blocked { columns });
            if let (ModelStatistics::Lie(a), ModelStatistics::Lie(b)) =
                (held.statistics(), blocked.statistics())
            {
                assert_eq!(a.mean(), b.mean(), "the Lie mean, bit for bit");
            }
            let d = encoding.tangent_dimension(8);
            if d <= count {
                assert_eq!(held.to_bytes(), blocked.to_bytes(), "{encoding:?} {count}");
                assert_eq!(held_c, blocked_c);
                continue;
            }
            let n = count as f64;
            let lambda = held.eigenvalues();
            let gamma = d as f64 * EPS / (1.0 - d as f64 * EPS);
            let bound = 2.0 * (2.0 * gamma * n * held.total_variance() + 2.0 * n * EPS * lambda[0]);
            for (a, b) in blocked.eigenvalues().iter().zip(&lambda) {
                assert!(
                    (a - b).abs() <= bound,
                    "{encoding:?} {columns}: {a:e} against {b:e}, bound {bound:e}"
                );
            }
            // The coefficients of the widest-gapped direction (Davis-Kahan:
            // the perturbation over the gap, times the longest sample).
            let gap = lambda[0] - lambda[1];
            let tolerance = (bound / gap + 16.0 * EPS) * (n * held.total_variance()).sqrt();
            for (a, b) in held_c.iter().zip(&blocked_c) {
                assert!(
                    (a[0] - b[0]).abs() <= tolerance,
                    "{encoding:?} {columns}: {} against {}",
                    a[0],
                    b[0]
                );
            }
        }
    }
}
