//! Principal geodesic analysis: reconstruction, variance, PCA agreement, errors.

use approx::assert_relative_eq;
use lie_groups::testing::Sampled;
use lie_groups::{GT, LieGroup, Metric, Power, Rn, SO3, TangentVector};
use lie_stats::{ComponentCount, Pga, PgaOptions, StatsError, total_variance};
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
                    let pga = Pga::fit(&samples, &PgaOptions::default()).unwrap();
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
                    let pga = Pga::fit(&samples, &PgaOptions::default()).unwrap();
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
                    let pga = Pga::fit(&samples, &options).unwrap();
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
    let pga = Pga::fit(&samples, &PgaOptions::default()).unwrap();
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
    let pga = Pga::fit(&samples, &PgaOptions::default()).unwrap();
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
    let pga = Pga::fit(&samples, &PgaOptions::default()).unwrap();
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
    let pga = Pga::fit(&samples, &PgaOptions::default()).unwrap();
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
    let pga = Pga::fit(&[p, q, p], &default).unwrap();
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
    let pga = Pga::fit(&samples, &PgaOptions::default()).unwrap();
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
    let synthesized = batch.synthesize(&refs).unwrap();
    for (c, g) in many.iter().zip(&synthesized) {
        assert!(pga.synthesize(&c[..3]).unwrap().distance(g) < 1e-12);
    }
    assert!(batch.synthesize(&[&[f64::NAN][..]]).is_err());
}
