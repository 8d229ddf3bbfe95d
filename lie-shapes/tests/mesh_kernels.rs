//! The mesh kernels of the statistics (`MeshKernels`: the SIMD batch
//! route for `Power<GT>`) against the group's own closed forms, sample by
//! sample (`ScalarKernels`) and triangle by triangle (`karcher_mean`): the
//! same iteration, the same errors, and PGA's logs and synthesis within
//! rounding.

use approx::assert_relative_eq;
use lie_groups::prelude::*;
use lie_groups::{GA, GS, GT, Power, SO3};
use lie_shapes::MeshKernels;
use lie_stats::{
    ComponentCount, MeanOptions, Pga, PgaOptions, PowerKernels, ScalarKernels, StatsError,
    karcher_mean, karcher_mean_of_power,
};
use nalgebra::{DVector, Vector6};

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
    batch_routed_mean_equals_the_scalar_path(&MeshKernels);
    batch_routed_mean_equals_the_scalar_path(&ScalarKernels);
}

fn batch_routed_mean_equals_the_scalar_path(kernels: &impl PowerKernels<GT>) {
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
    let mesh = karcher_mean_of_power(&samples, Some(&weights), &mesh_options, kernels).unwrap();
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
    names_the_first_bad_sample(&MeshKernels);
    names_the_first_bad_sample(&ScalarKernels);
}

fn names_the_first_bad_sample(kernels: &impl PowerKernels<GT>) {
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
    assert_eq!(
        invalid(karcher_mean_of_power(&samples, None, &options, kernels)),
        1
    );
    let bad_weights = [1.0, 1.0, -1.0, 1.0, 1.0];
    assert_eq!(
        invalid(karcher_mean_of_power(
            &samples,
            Some(&bad_weights),
            &options,
            kernels
        )),
        1
    );
    samples[3] = Power::identity(99);
    assert_eq!(
        invalid(karcher_mean_of_power(&samples, None, &options, kernels)),
        1
    );
    samples[1] = good(1.0);
    assert!(matches!(
        karcher_mean_of_power(&samples, None, &options, kernels),
        Err(StatsError::DimensionMismatch { index: 3, .. })
    ));
}

/// Meshes of 700 triangles (two blocks of the batch kernels' 256 and a
/// tail), rotations up to about 2 rad from the identity.
fn meshes(count: usize) -> Vec<Power<GT>> {
    let mut numbers = lie_groups::testing::SplitMix64(11);
    (0..count)
        .map(|_| {
            Power::exp(&DVector::from_fn(6 * 700, |_, _| {
                0.8 * numbers.next_signed()
            }))
        })
        .collect()
}

/// PGA through the mesh kernels is PGA through the closed forms, to
/// rounding: each relative log is within 1e-15 relative of the scalar one
/// (the kernels' bound), so a coefficient `<log, v_k>` of 4,200 terms of
/// size about 1 moves by at most about 4,200 * 1e-15 ~ 4e-12 from the logs,
/// and by the components' change, which for eigenvalue gaps of order 1 is
/// of the same order; 1e-10 leaves that a factor of 25, and is 1e9 times
/// below what a wrong route (logs about another point, a dropped factor)
/// gives. Synthesis `mu exp(x)` through `exp_mesh` is within 1e-15 relative
/// per factor of `rplus`: the matrices within 1e-13 (about 50 ulps of
/// entries up to about 10).
#[test]
fn mesh_kernel_pga_is_the_scalar_pga() {
    let samples = meshes(9);
    let options = PgaOptions {
        components: ComponentCount::Count(4),
        ..PgaOptions::default()
    };
    let scalar = Pga::fit(&samples, &options).unwrap().pga;
    let mesh = Pga::fit(&samples, &options.clone().with_kernels(MeshKernels))
        .unwrap()
        .pga;
    for (a, b) in scalar.eigenvalues().iter().zip(mesh.eigenvalues()) {
        assert_relative_eq!(a, b, max_relative = 1e-12);
    }
    for sample in &samples {
        let (a, b) = (
            scalar.project(sample).unwrap(),
            mesh.project(sample).unwrap(),
        );
        for (a, b) in a.iter().zip(&b) {
            assert!((a - b).abs() <= 1e-10, "{a} against {b}");
        }
    }
    let coefficients = [1.5, -0.5, 0.25, 2.0];
    let (a, b) = (
        scalar.synthesize(&coefficients).unwrap(),
        mesh.synthesize(&coefficients).unwrap(),
    );
    for (a, b) in a.factors().iter().zip(b.factors()) {
        assert!((a.matrix() - b.matrix()).amax() <= 1e-13);
    }
    // The batch's projections take the kernels' relative logs (the single
    // projection above the closed forms'): the same bound.
    let batch = mesh.batch().project(&samples).unwrap();
    for (sample, b) in samples.iter().zip(&batch) {
        for (a, b) in scalar.project(sample).unwrap().iter().zip(b) {
            assert!((a - b).abs() <= 1e-10, "{a} against {b}");
        }
    }
}
