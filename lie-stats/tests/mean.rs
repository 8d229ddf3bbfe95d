//! The Karcher mean's laws, over several groups, and its errors.

use approx::assert_relative_eq;
use lie_groups::testing::Sampled;
use lie_groups::{GA, GS, GT, LieGroup, Power, Rn, SO3};
use lie_stats::{
    MeanOptions, MeanStart, StatsError, approximate_mean, ga_mean, gs_mean, karcher_mean,
};
use nalgebra::{DVector, Vector2, Vector3, Vector6};
use proptest::prelude::*;

fn mean_of<G: LieGroup>(samples: &[G], weights: Option<&[G::Scalar]>) -> G {
    karcher_mean(samples, weights, &MeanOptions::default())
        .expect("converges")
        .mean
}

/// Elements within a modest distance of the identity (where means are unique).
fn near<G: Sampled>(scale: f64) -> BoxedStrategy<G>
where
    G::Tangent: 'static,
{
    lie_groups::testing::strategies::gaussian_tangent::<G::Scalar, G::Tangent>(
        G::sample_dim(),
        scale,
    )
    .prop_map(|x| G::exp(&x))
    .boxed()
}

macro_rules! mean_laws {
    ($module:ident, $group:ty) => {
        mod $module {
            use super::*;
            proptest! {
                #![proptest_config(ProptestConfig::with_cases(64))]

                #[test]
                fn one_sample_or_copies_is_that_sample(p in near::<$group>(0.5), n in 1usize..5) {
                    let samples = vec![p.clone(); n];
                    prop_assert!(mean_of(&samples, None).distance(&p) < 1e-10);
                }

                #[test]
                fn two_points_mean_is_the_geodesic_midpoint(a in near::<$group>(0.4), b in near::<$group>(0.4)) {
                    let mean = mean_of(&[a.clone(), b.clone()], None);
                    prop_assert!(mean.distance(&a.interpolate(&b, 0.5)) < 1e-9);
                    let balance = mean.between(&a).log() + mean.between(&b).log();
                    prop_assert!(balance.iter().all(|c| c.abs() < 1e-9), "{balance:?}");
                }

                #[test]
                fn weighted_two_point_mean_is_at_the_weighted_fraction(a in near::<$group>(0.4), b in near::<$group>(0.4), w in 0.05f64..0.95) {
                    let mean = mean_of(&[a.clone(), b.clone()], Some(&[1.0 - w, w]));
                    prop_assert!(mean.distance(&a.interpolate(&b, w)) < 1e-9);
                }

                #[test]
                fn left_invariance(g in near::<$group>(1.0), p0 in near::<$group>(0.4), p1 in near::<$group>(0.4), p2 in near::<$group>(0.4)) {
                    let samples = [p0, p1, p2];
                    let moved: Vec<$group> = samples.iter().map(|p| g.compose(p)).collect();
                    prop_assert!(mean_of(&moved, None).distance(&g.compose(&mean_of(&samples, None))) < 1e-8);
                }

                #[test]
                fn samples_placed_symmetrically_about_a_point_have_it_as_mean(c in near::<$group>(1.0), x in near::<$group>(0.25), y in near::<$group>(0.25)) {
                    let (x, y) = (x.log(), y.log());
                    let samples: Vec<$group> = [x.clone(), -x, y.clone(), -y].iter().map(|t| c.compose(&<$group>::exp(t))).collect();
                    let result = karcher_mean(&samples, None, &MeanOptions::default()).unwrap();
                    // The point is a fixed point; it is *the* mean where the data is concentrated.
                    prop_assume!(result.spread_warning_count == 0);
                    let d = result.mean.distance(&c);
                    prop_assert!(d < 1e-9, "distance {d:e}");
                }
            }
        }
    };
}

mean_laws!(so3, SO3<f64>);
mean_laws!(ga, GA<f64>);
mean_laws!(gs, GS<f64>);
mean_laws!(gt, GT<f64>);
mean_laws!(power_gt, Power<GT<f64>>);
mean_laws!(rn, Rn<f64>);

proptest! {
    #![proptest_config(ProptestConfig::with_cases(128))]

    #[test]
    fn closed_form_means_are_the_iteration_fixed_points(
        us in proptest::collection::vec(-3.0f64..3.0, 2..12),
        log_vs in proptest::collection::vec(-2.0f64..2.0, 12),
        weights in proptest::collection::vec(0.1f64..1.0, 12),
    ) {
        let n = us.len();
        let samples: Vec<GA> = (0..n).map(|i| GA::new(us[i], log_vs[i].exp()).unwrap()).collect();
        let closed = ga_mean(&samples, Some(&weights[..n])).unwrap();
        let iterated = karcher_mean(&samples, Some(&weights[..n]), &MeanOptions { tolerance: 1e-13, ..MeanOptions::default() }).unwrap().mean;
        prop_assert!(closed.distance(&iterated) < 1e-11, "{closed:?} vs {iterated:?}");
        let scales: Vec<GS> = log_vs[..n].iter().map(|&l| GS::new(l.exp()).unwrap()).collect();
        let closed = gs_mean(&scales, Some(&weights[..n])).unwrap();
        let iterated = karcher_mean(&scales, Some(&weights[..n]), &MeanOptions::default()).unwrap().mean;
        prop_assert!(closed.distance(&iterated) < 1e-12);
    }
}

/// The Frechet mean of rotations about one axis is the mean angle; of a
/// symmetric set of rotations about x and -x (a reference computed by hand).
#[test]
fn so3_agrees_with_independent_references() {
    let angles = [0.3, 0.5, 1.3, -0.2];
    let about_z: Vec<SO3> = angles
        .iter()
        .map(|&t| SO3::exp(&Vector3::new(0.0, 0.0, t)))
        .collect();
    assert_relative_eq!(
        mean_of(&about_z, None).log(),
        Vector3::new(0.0, 0.0, 0.475),
        epsilon = 1e-12
    );
    // Reference: the L2 mean of rotations about orthogonal axes by the same angle t
    // lies on the diagonal; for R_x(t), R_y(t), R_z(t) the mean is about (1,1,1) by
    // symmetry, with angle found by scipy's Rotation.mean (chordal) differing; here
    // we check the symmetry and the first-order condition instead.
    let t = 0.8;
    let axes: Vec<SO3> = [Vector3::x(), Vector3::y(), Vector3::z()]
        .iter()
        .map(|a| SO3::exp(&(a * t)))
        .collect();
    let mean = mean_of(&axes, None).log();
    assert_relative_eq!(mean[0], mean[1], epsilon = 1e-12);
    assert_relative_eq!(mean[1], mean[2], epsilon = 1e-12);
    let m = SO3::exp(&mean);
    let balance: Vector3<f64> = axes.iter().map(|r| m.between(r).log()).sum();
    assert!(balance.norm() < 1e-10);
}

#[test]
fn per_factor_convergence_is_reported_and_worst_factor_named() {
    // Factor 1 is spread much more widely than factor 0: it needs more iterations.
    let samples: Vec<Power<GT>> = (0..4)
        .map(|k| {
            let s = if k % 2 == 0 { 1.0 } else { -1.0 };
            let mut x = DVector::zeros(12);
            x[0] = 0.01 * s;
            for j in 6..12 {
                x[j] = 0.9 * s * (j as f64 - 5.0) / 6.0 + 0.1 * k as f64;
            }
            Power::exp(&x)
        })
        .collect();
    let result = karcher_mean(&samples, None, &MeanOptions::default()).unwrap();
    assert_eq!(result.factor_updates.len(), 2);
    assert!(result.factor_updates.iter().all(|&u| u <= 1e-10));
    let err = karcher_mean(
        &samples,
        None,
        &MeanOptions {
            max_iterations: 1,
            start: MeanStart::FirstSample,
            ..MeanOptions::default()
        },
    )
    .unwrap_err();
    match err {
        StatsError::NotConverged {
            worst_factor,
            iterations,
            estimate,
            ..
        } => {
            assert_eq!(worst_factor, 1);
            assert_eq!(iterations, 1);
            assert_eq!(estimate.len(), 2);
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn samples_about_pi_apart_are_reported() {
    // Three rotations 120 degrees apart about z: the identity balances them,
    // but each is 2 pi/3 > pi/2 from it, where the mean is no longer unique.
    let third = 2.0 * std::f64::consts::PI / 3.0;
    let samples: Vec<SO3> = [0.0, third, -third]
        .iter()
        .map(|&t| SO3::exp(&Vector3::new(0.0, 0.0, t)))
        .collect();
    let result = karcher_mean(&samples, None, &MeanOptions::default()).unwrap();
    assert!(result.mean.angle() < 1e-9, "{:?}", result.mean);
    assert_eq!(result.spread_warning_count, 2, "{result:?}");
    assert_eq!(
        result
            .spread_warnings
            .iter()
            .map(|w| w.sample)
            .collect::<Vec<_>>(),
        vec![1, 2]
    );
    assert!(
        result
            .spread_warnings
            .iter()
            .all(|w| w.margin < std::f64::consts::FRAC_PI_2)
    );
    let close = [
        SO3::exp(&Vector3::new(0.0, 0.0, 0.3)),
        SO3::exp(&Vector3::new(0.0, 0.0, -0.3)),
    ];
    assert_eq!(
        karcher_mean(&close, None, &MeanOptions::default())
            .unwrap()
            .spread_warning_count,
        0
    );
}

#[test]
fn bad_input_is_a_typed_error() {
    let p = SO3::exp(&Vector3::new(0.1, 0.0, 0.0));
    let options = MeanOptions::default();
    assert!(matches!(
        karcher_mean::<SO3>(&[], None, &options),
        Err(StatsError::Empty)
    ));
    assert!(matches!(
        karcher_mean(&[p, p], Some(&[1.0]), &options),
        Err(StatsError::WeightCount { .. })
    ));
    assert!(matches!(
        karcher_mean(&[p, p], Some(&[1.0, -1.0]), &options),
        Err(StatsError::BadWeight { index: 1, .. })
    ));
    assert!(matches!(
        karcher_mean(&[p, p], Some(&[1.0, f64::NAN]), &options),
        Err(StatsError::BadWeight { index: 1, .. })
    ));
    assert!(matches!(
        karcher_mean(&[p, p], Some(&[0.0, 0.0]), &options),
        Err(StatsError::ZeroWeights)
    ));
    let bad = SO3::from_matrix_unchecked(nalgebra::Matrix3::from_element(f64::NAN));
    assert!(matches!(
        karcher_mean(&[p, bad], None, &options),
        Err(StatsError::InvalidSample { index: 1, .. })
    ));
    let mixed = [Power::<GT>::identity(2), Power::identity(3)];
    assert!(matches!(
        karcher_mean(&mixed, None, &MeanOptions::default()),
        Err(StatsError::DimensionMismatch { index: 1, .. })
    ));
    let bad_ga = GA::new_unchecked(1.0, -1.0);
    assert!(matches!(
        ga_mean(&[bad_ga], None),
        Err(StatsError::InvalidSample { .. })
    ));
    assert!(approximate_mean::<GS>(&[], None).is_err());
    let _ = (Vector2::<f64>::zeros(), Vector6::<f64>::zeros());
}

#[test]
fn the_per_factor_mean_of_a_power_equals_the_joint_one() {
    use lie_stats::karcher_mean_of_power;
    let samples: Vec<Power<GT>> = (0..9)
        .map(|i| {
            Power::exp(&DVector::from_fn(30, |j, _| {
                0.4 * (((i * 17 + j * 5) % 13) as f64 / 13.0 - 0.5)
            }))
        })
        .collect();
    let joint = karcher_mean(&samples, None, &MeanOptions::default()).unwrap();
    let per_factor = karcher_mean_of_power(&samples, None, &MeanOptions::default()).unwrap();
    assert!(joint.mean.distance(&per_factor.mean) < 1e-9);
    assert_eq!(per_factor.factor_updates.len(), 5);
    assert!(per_factor.factor_updates.iter().all(|&u| u <= 1e-10));
    let err = karcher_mean_of_power(
        &samples,
        None,
        &MeanOptions {
            max_iterations: 1,
            ..MeanOptions::default()
        },
    )
    .unwrap_err();
    assert!(matches!(err, StatsError::NotConverged { .. }));
}

/// The mesh mean runs each triangle's iteration through the SIMD batch
/// kernels (on processors with AVX2 or AVX-512); the scalar path is
/// `karcher_mean` on that triangle's column of G_T samples. Both iterate the
/// same map from the same start, with relative logs within 1e-15 of each
/// other, so they take the same steps to rounding (about 1e-15 per step);
/// where a last update lies within rounding of the tolerance, one run may
/// stop an iteration before the other, and the later one then moves by its
/// last update, at most `rho` (< 1, the iteration's contraction) times one
/// just above the tolerance. So the means differ by at most the tolerance
/// (plus rounding far below it) in the metric of the update norms, which
/// here is the distance's.
#[test]
fn the_batch_routed_mesh_mean_equals_the_scalar_path() {
    use lie_stats::karcher_mean_of_power;
    let (triangles, count) = (300, 37); // 37 samples: a partial register
    let mut numbers = lie_groups::testing::SplitMix64(3);
    let samples: Vec<Power<GT>> = (0..count)
        .map(|_| {
            let factors = (0..triangles)
                .map(|t| {
                    // Every 10th triangle widely spread (rotations up to
                    // 2.4 rad: the log's branch beyond 2 pi/3, and spread
                    // warnings), the others about 0.5.
                    let spread = if t % 10 == 0 { 1.4 } else { 0.5 };
                    let x = Vector6::from_fn(|_, _| spread * numbers.next_signed());
                    GT::exp(&x)
                })
                .collect();
            Power::new(factors)
        })
        .collect();
    let weights: Vec<f64> = (0..count).map(|i| 1.0 + (i % 5) as f64).collect();
    let tolerance = 1e-12;
    let options = MeanOptions::<GT> {
        tolerance,
        ..MeanOptions::default()
    };
    let mesh_options = MeanOptions {
        tolerance,
        ..MeanOptions::default()
    };
    let mesh = karcher_mean_of_power(&samples, Some(&weights), &mesh_options).unwrap();
    let mut warnings = Vec::new();
    let mut warning_count = 0;
    let mut iterations = 0;
    for t in 0..triangles {
        let column: Vec<GT> = samples.iter().map(|s| s.factors()[t]).collect();
        let scalar = karcher_mean(&column, Some(&weights), &options).unwrap();
        let distance = mesh.mean.factors()[t].distance(&scalar.mean);
        assert!(distance <= tolerance, "triangle {t}: {distance:e}");
        // The mean's own condition, not the other path's: the weighted logs
        // at it balance. The last update (at most the tolerance) lands the
        // iteration on the mean up to a contraction rho < 1 of itself, so
        // the residual is below the tolerance, plus the logs' rounding (1e-13
        // relative, the kernels' sweep) of tangents of norm up to `largest`.
        let mean = mesh.mean.factors()[t];
        let inverse = mean.inverse();
        let logs: Vec<Vector6<f64>> = column.iter().map(|g| inverse.compose(g).log()).collect();
        let total: f64 = weights.iter().sum();
        let balance = logs
            .iter()
            .zip(&weights)
            .map(|(x, w)| x * (w / total))
            .sum::<Vector6<f64>>();
        let largest = logs
            .iter()
            .map(|x| GT::exp(&Vector6::zeros()).distance(&GT::exp(x)))
            .fold(0.0, f64::max);
        let residual = GT::exp(&Vector6::zeros()).distance(&GT::exp(&balance));
        assert!(
            residual <= tolerance + 1e-13 * largest,
            "triangle {t}: balance {residual:e}"
        );
        iterations = iterations.max(scalar.iterations);
        warning_count += scalar.spread_warning_count;
        warnings.extend(
            scalar
                .spread_warnings
                .into_iter()
                .map(|w| (w.sample, t, w.margin)),
        );
    }
    assert_eq!(mesh.iterations, iterations);
    assert!(warning_count > 0);
    assert_eq!(mesh.spread_warning_count, warning_count);
    assert_eq!(mesh.spread_warnings.len(), warnings.len().min(100));
    for (w, (sample, factor, margin)) in mesh.spread_warnings.iter().zip(warnings) {
        assert_eq!((w.sample, w.factor), (sample, factor));
        // Margins `pi - angle` of relative rotations within 1e-15 of each
        // other and of means within the tolerance: within twice it.
        assert!((w.margin - margin).abs() <= 2.0 * tolerance);
    }
}

/// The mesh mean validates the samples while gathering them; its errors are
/// still `karcher_mean`'s, in its order: the first bad sample (invalid or of
/// another size) before bad weights or options.
#[test]
fn the_mesh_mean_names_the_first_bad_sample() {
    use lie_groups::FixedLieGroup;
    use lie_stats::karcher_mean_of_power;
    let good = |phase: f64| {
        Power::<GT>::exp(&DVector::from_fn(600, |i, _| {
            0.3 * (i as f64 + phase).sin()
        }))
    };
    let mut samples: Vec<Power<GT>> = (0..5).map(|i| good(i as f64)).collect();
    // Sample 1, triangle 70: a finite rotation that is not orthonormal.
    let mut factors = samples[1].clone().into_factors();
    let skewed = SO3::from_matrix_unchecked(nalgebra::Matrix3::new(
        1.0, 0.1, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0,
    ));
    factors[70] = GT::from_parts(skewed, GA::identity(), GS::identity());
    samples[1] = Power::new(factors);
    let options = MeanOptions::default();
    let invalid = |r: Result<_, StatsError<Power<GT>>>| match r {
        Err(StatsError::InvalidSample { index, .. }) => index,
        other => panic!("{other:?}"),
    };
    assert_eq!(invalid(karcher_mean_of_power(&samples, None, &options)), 1);
    let bad_weights = [1.0, 1.0, -1.0, 1.0, 1.0];
    assert_eq!(
        invalid(karcher_mean_of_power(
            &samples,
            Some(&bad_weights),
            &options
        )),
        1
    );
    samples[3] = Power::identity(99);
    assert_eq!(invalid(karcher_mean_of_power(&samples, None, &options)), 1);
    samples[1] = good(1.0);
    assert!(matches!(
        karcher_mean_of_power(&samples, None, &options),
        Err(StatsError::DimensionMismatch { index: 3, .. })
    ));
}
