//! Principal geodesic analysis: reconstruction, variance, PCA agreement, errors.

mod common;

use approx::assert_relative_eq;
use lie_groups::testing::Sampled;
use lie_groups::{Factored, GT, LieGroup, LieGroupExt, Metric, Power, Rn, SO3, TangentVector};
use lie_stats::{ComponentCount, Pga, PgaOptions, StatsError, Synthesis, total_variance};
use nalgebra::{DMatrix, DVector, Vector3};
use proptest::prelude::*;

fn samples_of<G: Sampled>(n: usize, scale: f64) -> impl Strategy<Value = Vec<G>>
where
    G::Tangent: 'static,
{
    proptest::collection::vec(
        lie_groups::testing::strategies::gaussian_tangent::<G::Scalar, G::Tangent>(
            G::sample_dim(),
            scale,
        )
        .prop_map(|x| G::exp(&x)),
        n,
    )
}

macro_rules! pga_laws {
    ($module:ident, $group:ty) => {
        mod $module {
            use super::*;
            proptest! {
                #![proptest_config(ProptestConfig::with_cases(24))]

                #[test]
                fn all_components_reconstruct_every_sample(samples in samples_of::<$group>(7, 0.4)) {
                    let pga = Pga::fit(&samples, &PgaOptions::default()).unwrap().pga;
                    for p in &samples {
                        let back = pga.reconstruct(p, pga.components().len()).unwrap();
                        prop_assert!(back.distance(p) < 1e-8, "{}", back.distance(p));
                    }
                    let sum: f64 = pga.eigenvalues().iter().sum();
                    prop_assert!((sum - pga.total_variance()).abs() < 1e-9 * pga.total_variance().max(1.0));
                    let direct = total_variance(pga.mean(), &samples, &Metric::frobenius()).unwrap();
                    prop_assert!((direct - pga.total_variance()).abs() < 1e-9 * direct.max(1.0));
                }

                #[test]
                fn components_are_orthonormal_in_the_metric_and_sorted(samples in samples_of::<$group>(6, 0.5)) {
                    let pga = Pga::fit(&samples, &PgaOptions::default()).unwrap().pga;
                    let metric = Metric::frobenius();
                    for (i, a) in pga.components().iter().enumerate() {
                        for (j, b) in pga.components().iter().enumerate() {
                            let inner = metric.inner(pga.mean(), a, b);
                            let expected = if i == j { 1.0 } else { 0.0 };
                            prop_assert!((inner - expected).abs() < 1e-9, "<V_{}, V_{}> = {}", i, j, inner);
                        }
                    }
                    prop_assert!(pga.eigenvalues().windows(2).all(|w| w[0] >= w[1]));
                }

                #[test]
                fn the_variance_fraction_target_is_met(samples in samples_of::<$group>(8, 0.5), fraction in 0.3f64..0.999) {
                    let options = PgaOptions { components: ComponentCount::VarianceFraction(fraction), ..PgaOptions::default() };
                    let pga = Pga::fit(&samples, &options).unwrap().pga;
                    let kept: f64 = pga.explained_variance_ratios().iter().sum();
                    prop_assert!(kept >= fraction * (1.0 - 1e-12));
                    let one_fewer = kept - pga.explained_variance_ratios().last().unwrap();
                    prop_assert!(one_fewer < fraction, "one direction fewer would do: {one_fewer} >= {fraction}");
                }
            }
        }
    };
}

pga_laws!(so3, SO3<f64>);
pga_laws!(gt, GT<f64>);
pga_laws!(power_gt, Power<GT<f64>>); // dimension 18 > 6, 7, 8 samples: the dual route
pga_laws!(rn, Rn<f64>);

#[test]
fn pca_on_vectors_matches_a_direct_eigendecomposition() {
    let data: Vec<DVector<f64>> = (0..9)
        .map(|i| {
            let t = i as f64;
            DVector::from_vec(vec![
                t.sin() * 3.0,
                (2.0 * t).cos(),
                0.5 * t - 2.0,
                (t * 0.7).sin() * (t * 0.3).cos(),
            ])
        })
        .collect();
    let samples: Vec<Rn> = data.iter().cloned().map(Rn::new).collect();
    let pga = Pga::fit(&samples, &PgaOptions::default()).unwrap().pga;
    let mean = data.iter().fold(DVector::zeros(4), |s, x| s + x) / 9.0;
    assert_relative_eq!(pga.mean().vector(), &mean, epsilon = 1e-12);
    let mut covariance = DMatrix::zeros(4, 4);
    for x in &data {
        covariance += (x - &mean) * (x - &mean).transpose() / 9.0;
    }
    let eigen = covariance.symmetric_eigen();
    let mut values: Vec<f64> = eigen.eigenvalues.iter().copied().collect();
    values.sort_by(|a, b| b.partial_cmp(a).unwrap());
    for (got, want) in pga.eigenvalues().iter().zip(&values) {
        assert_relative_eq!(got, want, epsilon = 1e-12);
    }
    for (k, v) in pga.components().iter().enumerate() {
        let column = (0..4)
            .find(|&j| (eigen.eigenvalues[j] - values[k]).abs() < 1e-12)
            .unwrap();
        let reference = eigen.eigenvectors.column(column).into_owned();
        assert_relative_eq!(v.dot(&reference).abs(), 1.0, epsilon = 1e-10);
        // Deterministic sign: the largest-magnitude coordinate is positive.
        assert!(v[v.iamax()] > 0.0);
    }
}

#[test]
fn synthesis_is_mu_exp_not_exp_of_a_sum() {
    let samples: Vec<GT> = (0..6)
        .map(|i| {
            let t = i as f64 / 5.0 - 0.5;
            GT::exp(&nalgebra::Vector6::new(
                1.0 + t,
                0.5 * t,
                -t,
                0.3 * t,
                0.2,
                -0.4 * t * t,
            ))
        })
        .collect();
    let pga = Pga::fit(&samples, &PgaOptions::default()).unwrap().pga;
    let a = [0.7, -0.3];
    let synthesized = pga.synthesize(&a).unwrap();
    let step = pga.components()[0] * a[0] + pga.components()[1] * a[1];
    let group_way = pga.mean().compose(&GT::exp(&step));
    let flat_way = GT::exp(&(pga.mean().log() + step));
    assert!(synthesized.distance(&group_way) < 1e-14);
    assert!(
        synthesized.distance(&flat_way) > 1e-3,
        "they differ on a non-abelian group"
    );
    let samples: Vec<Rn> = (0..5)
        .map(|i| Rn::new(DVector::from_vec(vec![i as f64, (i * i) as f64])))
        .collect();
    let pga = Pga::fit(&samples, &PgaOptions::default()).unwrap().pga;
    let x = pga.components()[0].clone() * 0.5;
    assert_relative_eq!(
        pga.synthesize(&[0.5]).unwrap().vector(),
        &(pga.mean().vector() + x),
        epsilon = 1e-12
    );
}

#[test]
fn project_then_synthesize_with_k_components_is_the_best_k_reconstruction() {
    let samples: Vec<SO3> = (0..10)
        .map(|i| SO3::exp(&Vector3::new(0.1 * i as f64, 0.05 * (i % 3) as f64, 0.02)))
        .collect();
    let pga = Pga::fit(&samples, &PgaOptions::default()).unwrap().pga;
    let errors: Vec<f64> = (0..=pga.components().len())
        .map(|k| {
            samples
                .iter()
                .map(|p| pga.reconstruct(p, k).unwrap().distance(p).powi(2))
                .sum::<f64>()
        })
        .collect();
    assert!(
        errors.windows(2).all(|w| w[1] <= w[0] + 1e-12),
        "{errors:?}"
    );
    assert!(*errors.last().unwrap() < 1e-18);
    let sd = pga.standard_deviations();
    assert_relative_eq!(sd[0] * sd[0], pga.eigenvalues()[0], epsilon = 1e-15);
}

#[test]
fn bad_input_is_a_typed_error() {
    let p = SO3::exp(&Vector3::new(0.1, 0.0, 0.0));
    let q = SO3::exp(&Vector3::new(0.0, 0.2, 0.0));
    let default = PgaOptions::default();
    assert!(matches!(
        Pga::fit(&[p], &default),
        Err(StatsError::TooFewSamples {
            needed: 2,
            found: 1
        })
    ));
    let too_many = PgaOptions {
        components: ComponentCount::Count(3),
        ..PgaOptions::default()
    };
    assert!(matches!(
        Pga::fit(&[p, q], &too_many),
        Err(StatsError::TooManyComponents {
            requested: 3,
            available: 1
        })
    ));
    for f in [0.0, 1.5, f64::NAN] {
        let bad = PgaOptions {
            components: ComponentCount::VarianceFraction(f),
            ..PgaOptions::default()
        };
        assert!(matches!(
            Pga::fit(&[p, q], &bad),
            Err(StatsError::InvalidOption(_))
        ));
    }
    let nan = SO3::from_matrix_unchecked(nalgebra::Matrix3::from_element(f64::NAN));
    assert!(matches!(
        Pga::fit(&[p, nan], &default),
        Err(StatsError::InvalidSample { index: 1, .. })
    ));
    let pga = Pga::fit(&[p, q, p], &default).unwrap().pga;
    assert!(matches!(
        pga.synthesize(&[1.0, 2.0, 3.0]),
        Err(StatsError::InvalidInput(_))
    ));
    assert!(matches!(
        pga.synthesize(&[f64::NAN]),
        Err(StatsError::InvalidInput(_))
    ));
    assert!(pga.project(&nan).is_err());
    let _ = <Vector3<f64> as TangentVector<f64>>::zeros(3);
}

#[test]
fn batches_give_each_projection_and_synthesis() {
    let samples: Vec<Power<GT>> = (0..70)
        .map(|i| {
            Power::exp(&DVector::from_fn(18, |j, _| {
                0.3 * (((i * 13 + j * 7) % 11) as f64 / 11.0 - 0.5)
            }))
        })
        .collect();
    let pga = Pga::fit(&samples, &PgaOptions::default()).unwrap().pga;
    let batch = pga.batch();
    let many = batch.project(&samples).unwrap();
    for (p, c) in samples.iter().zip(&many) {
        let one = pga.project(p).unwrap();
        for (a, b) in one.iter().zip(c) {
            assert!((a - b).abs() < 1e-12, "{a} vs {b}");
        }
    }
    let bad = Power::<GT>::identity(2);
    assert!(matches!(
        batch.project(&[samples[0].clone(), bad]),
        Err(StatsError::DimensionMismatch { index: 1, .. })
    ));
    let refs: Vec<&[f64]> = many.iter().map(|c| &c[..3]).collect();
    let synthesized = batch.synthesize(&refs, Synthesis::elements()).unwrap();
    for (c, g) in many.iter().zip(&synthesized) {
        assert!(pga.synthesize(&c[..3]).unwrap().distance(g) < 1e-12);
    }
    assert!(
        batch
            .synthesize(&[&[f64::NAN][..]], Synthesis::elements())
            .is_err()
    );
    // Lists of different lengths in one block: each is synthesized from its
    // own prefix only (the product uses the longest list's directions).
    let mixed: Vec<&[f64]> = vec![&[], &many[1][..1], &many[2][..5], &many[3][..2]];
    for (c, g) in mixed
        .iter()
        .zip(&batch.synthesize(&mixed, Synthesis::elements()).unwrap())
    {
        assert!(pga.synthesize(c).unwrap().distance(g) < 1e-12);
    }
    // The batch matrices are built once and kept; a clone builds its own.
    let copy = pga.clone();
    assert_eq!(copy, pga);
    assert_eq!(copy.batch().project(&samples).unwrap(), many);
}

/// Samples of `GT^triangles` spread along a few directions of decreasing
/// size (well-separated variances) plus a little noise, and their mean.
fn low_rank_meshes(triangles: usize, n: usize) -> (Vec<Power<GT>>, Power<GT>) {
    let d = 6 * triangles;
    let mut numbers = lie_groups::testing::SplitMix64(5);
    let directions: Vec<DVector<f64>> = (0..4)
        .map(|k| DVector::from_fn(d, |_, _| 0.3 / (1.0 + k as f64) * numbers.next_signed()))
        .collect();
    let samples: Vec<Power<GT>> = (0..n)
        .map(|_| {
            let mut x = DVector::from_fn(d, |_, _| 0.002 * numbers.next_signed());
            for v in &directions {
                x.axpy(numbers.next_signed(), v, 1.0);
            }
            Power::exp(&x)
        })
        .collect();
    let mean = lie_stats::karcher_mean_of_power(
        &samples,
        None,
        &lie_stats::MeanOptions::default(),
        &lie_stats::ScalarKernels,
    )
    .unwrap()
    .mean;
    (samples, mean)
}

/// The straightforward PCA of the whitened tangents `sqrt(w_j) x_ij / sqrt(n)`
/// at `mean` (the rows of `Y`): the eigen-decomposition of the `d x d`
/// covariance `Y^T Y` by nalgebra, decreasing, each direction's
/// largest-magnitude entry positive. Returns (variances, whitened directions,
/// total variance).
fn reference_pca(samples: &[Power<GT>], mean: &Power<GT>) -> (Vec<f64>, Vec<DVector<f64>>, f64) {
    let (n, d) = (samples.len(), mean.dim());
    let metric = Metric::frobenius();
    let tangents: Vec<DVector<f64>> = samples.iter().map(|p| mean.between(p).log()).collect();
    let y = DMatrix::from_fn(n, d, |i, j| {
        metric.weight(mean, j).sqrt() * tangents[i][j] / (n as f64).sqrt()
    });
    let eigen = (y.transpose() * &y).symmetric_eigen();
    let mut order: Vec<usize> = (0..d).collect();
    order.sort_by(|&a, &b| {
        eigen.eigenvalues[b]
            .partial_cmp(&eigen.eigenvalues[a])
            .unwrap()
    });
    let values = order.iter().map(|&k| eigen.eigenvalues[k]).collect();
    let directions = order
        .iter()
        .map(|&k| {
            let v = eigen.eigenvectors.column(k).into_owned();
            if v[v.iamax()] < 0.0 { -v } else { v }
        })
        .collect();
    (values, directions, y.norm_squared())
}

/// Checks a fit against the reference within the derived bounds, given a
/// bound `delta` on the spectral norm of the perturbation of the Gram
/// matrix `X^T X` (whose nonzero eigenvalues are the covariance's) and the
/// relative rounding `unit` of the stored tangents:
/// - variances (Weyl): `|l~_k - l_k| <= delta`;
/// - directions `u_k = X a_k / sqrt(l_k)`: with `E = X~ - X` (`|E| <= unit
///   sqrt(T)`), Davis-Kahan `sin(a~_k, a_k) <= delta / gap_k`, `|X| <= sqrt(l_1)`
///   and `|a~ - a| <= sqrt(2) sin`:
///   `|u~_k - u_k| <= (unit sqrt(T) + sqrt(2 l_1) delta / gap_k) / sqrt(l~_k) +
///   delta / (sqrt(l~_k) (sqrt(l_k) + sqrt(l~_k)))`, in the metric's norm
///   (the whitened coordinates).
fn assert_within_bounds(
    pga: &Pga<Power<GT>>,
    reference: &(Vec<f64>, Vec<DVector<f64>>, f64),
    delta: f64,
    unit: f64,
) {
    let (values, directions, total) = reference;
    let mean = pga.mean();
    let scale: Vec<f64> = (0..mean.dim())
        .map(|j| Metric::frobenius().weight(mean, j).sqrt())
        .collect();
    for (k, (v, got)) in pga.components().iter().zip(pga.eigenvalues()).enumerate() {
        assert!(
            (got - values[k]).abs() <= delta,
            "variance {k}: {got} vs {}",
            values[k]
        );
        let gap = values
            .iter()
            .enumerate()
            .filter(|&(j, _)| j != k)
            .map(|(_, l)| (l - values[k]).abs())
            .fold(f64::INFINITY, f64::min)
            - 2.0 * delta;
        assert!(gap > 0.0);
        let bound = (unit * total.sqrt() + (2.0 * values[0]).sqrt() * delta / gap) / got.sqrt()
            + delta / (got.sqrt() * (values[k].sqrt() + got.sqrt()));
        assert!(
            bound < 1e-3,
            "the bound {bound} is too weak to test anything (k {k}, {values:?})"
        );
        let whitened = DVector::from_fn(v.len(), |j, _| v[j] * scale[j]);
        let error = (&whitened - &directions[k])
            .norm()
            .min((&whitened + &directions[k]).norm());
        assert!(error <= bound, "direction {k}: {error} > {bound}");
        // The fit's own sign rule holds exactly.
        assert!(whitened[whitened.iamax()] > 0.0);
    }
}

/// The fit (dual route with its stored blocks when the dimension exceeds the
/// sample count; primal with its streamed covariance otherwise), in f64 and
/// f32 storage, against the straightforward reference.
#[test]
fn blocked_fits_match_a_straightforward_reference() {
    // (triangles, samples): dual (d = 180 > 12), primal over several panels
    // of 64 samples (d = 18 < 150).
    for (triangles, n) in [(30, 12), (3, 150)] {
        let (samples, mean) = low_rank_meshes(triangles, n);
        let reference = reference_pca(&samples, &mean);
        let d = 6 * triangles;
        // f64 rounding of either route: each entry of `X^T X` or `X X^T` is a
        // dot product of d or n terms, `|fl - exact| <= gamma_m |x|^T |y|`,
        // which sums over the matrix to at most `gamma_d n T + gamma_n d T`;
        // plus each eigensolver's backward error (taken as `10 m eps T`).
        let eps = f64::EPSILON;
        let rounding = (2.0 * (d * n) as f64 + 20.0 * (n + d) as f64) * eps * reference.2;
        for (storage, unit) in [
            (lie_stats::TangentStorage::F64, 0.0),
            (lie_stats::TangentStorage::F32, 2f64.powi(-24)),
        ] {
            let pga = Pga::fit(
                &samples,
                &PgaOptions {
                    components: ComponentCount::Count(4),
                    mean: Some(mean.clone()),
                    storage,
                    ..PgaOptions::default()
                },
            )
            .unwrap()
            .pga;
            // Storage rounding: `X~ = X + E`, `|E| <= unit |X|_F`, so
            // `|X~^T X~ - X^T X| <= (2 unit + unit^2) T` (the products in f64).
            let delta = (2.0 * unit + unit * unit) * reference.2 + rounding;
            assert_within_bounds(&pga, &reference, delta, unit);
            // The total variance is taken from the f64 tangents in both storages.
            assert_relative_eq!(pga.total_variance(), reference.2, max_relative = 1e-13);
        }
    }
}

/// A tangent coordinate beyond f32's range cannot be stored in f32: an error
/// naming the sample and the coordinate, where f64 storage fits.
#[test]
fn tangents_beyond_f32_are_an_error_in_f32_storage() {
    let samples = [
        Rn::new(DVector::from_vec(vec![0.0, 0.0, 0.0])),
        Rn::new(DVector::from_vec(vec![0.0, 0.0, 4e39])),
    ];
    let options = |storage| PgaOptions {
        mean: Some(Rn::new(DVector::zeros(3))),
        storage,
        ..PgaOptions::default()
    };
    assert!(Pga::fit(&samples, &options(lie_stats::TangentStorage::F64)).is_ok());
    match Pga::fit(&samples, &options(lie_stats::TangentStorage::F32)) {
        Err(StatsError::InvalidInput(message)) => {
            assert!(
                message.contains("sample 1") && message.contains("coordinate 2"),
                "{message}"
            );
        }
        other => panic!("{other:?}"),
    }
}

/// the fit with coefficients gives the fit of `fit` and, for every sample, the
/// coefficients that projecting it gives, on both routes and in both
/// storages.
///
/// Bound (dual route): the coefficients come from the Gram matrix,
/// `c~_ik = sqrt(n) f_k (G~ a_k)_i`, the projection from the stored
/// direction, `c_ik = sqrt(n) x_i . u~_k` with `u~_k = f_k X~ a_k` rounded.
/// Their difference is `sqrt(n) (x~_i - x_i) . u_k` (storage rounding,
/// `<= unit |t_i|` with `|t_i| = sqrt(n) |x_i|` the tangent's metric norm)
/// plus the rounding of `G~` (`gamma_d |x_i| |x_j|` per entry), of the product
/// `X~ a_k` (`gamma_n sqrt(T)`) and of the two dot products of length d
/// (`gamma_d` each): with `|f_k| = 1/sqrt(l_k)` and `sum_j |x_j| |a_jk| <=
/// sqrt(T)`, `|c~ - c| <= |t_i| (unit + (gamma_d + gamma_n) sqrt(T / l_k) +
/// 2 gamma_d + 2 eps)`.
#[test]
fn fit_and_project_gives_the_fit_and_each_projection() {
    for (triangles, n) in [(30, 12), (3, 150)] {
        let (samples, mean) = low_rank_meshes(triangles, n);
        for (storage, unit) in [
            (lie_stats::TangentStorage::F64, 0.0),
            (lie_stats::TangentStorage::F32, 2f64.powi(-24)),
        ] {
            let options = PgaOptions {
                components: ComponentCount::Count(4),
                mean: Some(mean.clone()),
                storage,
                ..PgaOptions::default()
            };
            if let Err(message) = coefficients_within_the_bound(&samples, &options, unit) {
                panic!("{triangles} triangles, {storage:?}: {message}");
            }
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// The same on random meshes (the dual route: 18 coordinates, 7
    /// samples), the mean computed and every direction kept, so that the
    /// directions' signs come out both ways.
    #[test]
    fn fit_and_project_gives_each_projection_of_random_meshes(samples in samples_of::<Power<GT<f64>>>(7, 0.4)) {
        let result = coefficients_within_the_bound(&samples, &PgaOptions::default(), 0.0);
        prop_assert!(result.is_ok(), "{}", result.unwrap_err());
    }
}

/// Checks the fit with coefficients against `fit` and the batch projection of every
/// sample, within the bound derived above (`unit`: the storage's rounding).
fn coefficients_within_the_bound<G: LieGroupExt<Scalar = f64> + Factored>(
    samples: &[G],
    options: &PgaOptions<G>,
    unit: f64,
) -> Result<(), String> {
    let fitted = Pga::fit(samples, options).unwrap().pga;
    let projected = fitted.batch().project(samples).unwrap();
    let (pga, coefficients) = common::fit_owned(samples.to_vec(), options).unwrap();
    if pga != fitted {
        return Err("the fit differs from `fit`'s".into());
    }
    if coefficients.len() != samples.len() {
        return Err(format!("{} coefficient lists", coefficients.len()));
    }
    let (n, d) = (samples.len(), pga.mean().dim());
    let eps = f64::EPSILON;
    let gamma = |m: usize| m as f64 * eps / (1.0 - m as f64 * eps);
    let metric = options.metric.clone();
    let total = pga.total_variance();
    for (i, (got, want)) in coefficients.iter().zip(&projected).enumerate() {
        let t = pga.mean().between(&samples[i]).log();
        let norm = metric.inner(pga.mean(), &t, &t).sqrt();
        if got.len() != pga.components().len() {
            return Err(format!("sample {i}: {} coefficients", got.len()));
        }
        for (k, (a, b)) in got.iter().zip(want).enumerate() {
            let ratio = (total / pga.eigenvalues()[k]).sqrt();
            let bound = norm * (unit + (gamma(d) + gamma(n)) * ratio + 2.0 * gamma(d) + 2.0 * eps);
            if (a - b).abs() > bound {
                return Err(format!(
                    "sample {i}, coefficient {k}: {a} vs {b} (bound {bound})"
                ));
            }
        }
    }
    Ok(())
}

/// Bad samples are the same typed errors as `fit`'s.
#[test]
fn fit_and_project_reports_what_fit_reports() {
    let one = vec![Rn::new(DVector::from_vec(vec![1.0, 2.0]))];
    assert!(matches!(
        common::fit_owned(one, &PgaOptions::default()),
        Err(StatsError::TooFewSamples {
            needed: 2,
            found: 1
        })
    ));
    let mixed = vec![
        Rn::new(DVector::from_vec(vec![1.0, 2.0])),
        Rn::new(DVector::from_vec(vec![1.0, f64::NAN])),
    ];
    let (fit, owned) = (
        Pga::fit(&mixed, &PgaOptions::default()).unwrap_err(),
        common::fit_owned(mixed, &PgaOptions::default()).unwrap_err(),
    );
    assert_eq!(fit.to_string(), owned.to_string());
}

/// `Synthesis::Blocks` hands over blocks of at most 64 lists, in order, with
/// the elements `Synthesis::elements` makes (bit for bit), and stops at the
/// first error of its function: no later block is made.
#[test]
fn synthesis_by_blocks_hands_over_each_block_once_and_stops_at_an_error() {
    let (samples, mean) = low_rank_meshes(5, 12);
    let options = PgaOptions {
        mean: Some(mean),
        ..PgaOptions::default()
    };
    let pga = Pga::fit(&samples, &options).unwrap().pga;
    let k = pga.components().len();
    let lists: Vec<Vec<f64>> = (0..150)
        .map(|i| (0..(i % (k + 1))).map(|j| 0.1 * (i + j) as f64).collect())
        .collect();
    let slices: Vec<&[f64]> = lists.iter().map(|c| &c[..]).collect();
    let whole = pga
        .batch()
        .synthesize(&slices, Synthesis::elements())
        .unwrap();
    let mut seen = Vec::new();
    pga.batch()
        .synthesize(
            &slices,
            Synthesis::Blocks(&mut |first, block, elements| {
                assert_eq!(block, &slices[first..first + block.len()]);
                assert_eq!(elements, whole[first..first + block.len()]);
                seen.push((first, block.len()));
                Ok::<Vec<()>, StatsError<Power<GT>>>(Vec::new())
            }),
        )
        .unwrap();
    assert_eq!(seen, [(0, 64), (64, 64), (128, 22)]);
    let mut made = 0;
    let stopped = pga.batch().synthesize(
        &slices,
        Synthesis::Blocks(&mut |first, _, _| {
            made += 1;
            if first == 64 {
                Err(StatsError::InvalidInput("stop".into()))
            } else {
                Ok(Vec::<()>::new())
            }
        }),
    );
    assert_eq!(stopped, Err(StatsError::InvalidInput("stop".into())));
    assert_eq!(made, 2);
}
