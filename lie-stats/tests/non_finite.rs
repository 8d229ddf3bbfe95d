//! NaN and infinity in every float argument of the crate's public API, and
//! finite inputs at the edge of the floating-point range: every function
//! returns the typed error that names the bad argument, or a valid result;
//! none returns a NaN or panics.

use lie_groups::testing::Sampled;
use lie_groups::testing::strategies::{gaussian_tangent, non_finite, poisoned};
use lie_groups::{Factored, GA, GS, GT, LieGroup, LieGroupExt, Metric, Power, SO3};
use lie_stats::ScalarKernels;
use lie_stats::{
    ComponentCount, MeanOptions, MeanStart, Pga, PgaOptions, StatsError, Synthesis,
    approximate_mean, ga_mean, geodesic_path, gs_mean, karcher_mean, karcher_mean_of_power,
    pairwise_distances, total_variance,
};
use nalgebra::Vector2;
use proptest::prelude::*;

/// Three to six elements near the identity (where every mean converges).
fn samples<G: Sampled>() -> impl Strategy<Value = Vec<G>> {
    proptest::collection::vec(
        gaussian_tangent::<G::Scalar, G::Tangent>(G::sample_dim(), 0.3).prop_map(|x| G::exp(&x)),
        3..7,
    )
}

/// The element `exp` of `g`'s tangent with one coordinate poisoned: invalid.
fn broken<G: LieGroupExt<Scalar = f64> + Factored>(g: &G, index: usize, value: f64) -> G {
    let bad = G::exp(&poisoned(g.log(), index, value));
    assert!(bad.validate().is_err());
    bad
}

fn invalid_sample<G: LieGroupExt + Factored>(
    result: Result<impl std::fmt::Debug, StatsError<G>>,
) -> usize {
    match result {
        Err(StatsError::InvalidSample { index, .. }) => index,
        other => panic!("expected InvalidSample, got {other:?}"),
    }
}

fn bad_weight<G: LieGroupExt + Factored>(
    result: Result<impl std::fmt::Debug, StatsError<G>>,
) -> usize {
    match result {
        Err(StatsError::BadWeight { index, .. }) => index,
        other => panic!("expected BadWeight, got {other:?}"),
    }
}

fn is_invalid_option<G: LieGroupExt + Factored>(
    result: &Result<impl std::fmt::Debug, StatsError<G>>,
) -> bool {
    matches!(result, Err(StatsError::InvalidOption(_)))
}

fn is_invalid_input<G: LieGroupExt + Factored>(
    result: &Result<impl std::fmt::Debug, StatsError<G>>,
) -> bool {
    matches!(result, Err(StatsError::InvalidInput(_)))
}

/// Every mean of `samples`, with a poisoned weight and a poisoned sample.
fn check_means<G: LieGroupExt<Scalar = f64> + Factored>(
    samples: &[G],
    pick: usize,
    coordinate: usize,
    value: f64,
) {
    let i = pick % samples.len();
    let mut weights = vec![1.0; samples.len()];
    weights[i] = value;
    let options = MeanOptions::default();
    assert_eq!(
        bad_weight(karcher_mean(samples, Some(&weights), &options)),
        i
    );
    assert_eq!(bad_weight(approximate_mean(samples, Some(&weights))), i);
    let mut bad = samples.to_vec();
    bad[i] = broken(&samples[i], coordinate, value);
    assert_eq!(invalid_sample(karcher_mean(&bad, None, &options)), i);
    assert_eq!(invalid_sample(approximate_mean(&bad, None)), i);
    // The options' floats, and a start that is not an element.
    for options in [
        MeanOptions {
            tolerance: value,
            ..MeanOptions::default()
        },
        MeanOptions {
            spread_margin: value,
            ..MeanOptions::default()
        },
        MeanOptions {
            start: MeanStart::Given(broken(&samples[0], coordinate, value)),
            ..MeanOptions::default()
        },
    ] {
        assert!(is_invalid_option(&karcher_mean(samples, None, &options)));
    }
    // Paths and distances.
    let mut ts = vec![0.0, 0.5, 1.0];
    ts[pick % 3] = value;
    let path = geodesic_path(&samples[0], &samples[1], &ts);
    assert!(is_invalid_input(&path), "{path:?}");
    assert!(format!("{:?}", path.unwrap_err()).contains(&format!("t[{}]", pick % 3)));
    assert_eq!(
        invalid_sample(geodesic_path(
            &bad[i],
            &samples[(i + 1) % samples.len()],
            &[0.5]
        )),
        0
    );
    assert_eq!(
        invalid_sample(pairwise_distances(&bad, &Metric::frobenius())),
        i
    );
    assert_eq!(
        invalid_sample(total_variance(&samples[0], &bad, &Metric::frobenius())),
        i
    );
    let mean = broken(&samples[0], coordinate, value);
    assert!(is_invalid_option(&total_variance(
        &mean,
        samples,
        &Metric::frobenius()
    )));
}

/// PGA: fitting, rebuilding from parts, projecting and synthesizing.
fn check_pga<G: LieGroupExt<Scalar = f64> + Factored>(
    samples: &[G],
    pick: usize,
    coordinate: usize,
    value: f64,
) {
    let i = pick % samples.len();
    let mut bad = samples.to_vec();
    bad[i] = broken(&samples[i], coordinate, value);
    let options = PgaOptions::<G>::default();
    assert_eq!(invalid_sample(Pga::fit(&bad, &options)), i);
    for options in [
        PgaOptions {
            components: ComponentCount::VarianceFraction(value),
            ..PgaOptions::default()
        },
        PgaOptions {
            mean: Some(bad[i].clone()),
            ..PgaOptions::default()
        },
        PgaOptions {
            mean_options: MeanOptions {
                tolerance: value,
                ..MeanOptions::default()
            },
            ..PgaOptions::default()
        },
    ] {
        assert!(is_invalid_option(&Pga::fit(samples, &options)));
    }
    let pga = Pga::fit(samples, &options).expect("fits").pga;
    assert_eq!(invalid_sample(pga.project(&bad[i])), 0);
    assert_eq!(invalid_sample(pga.reconstruct(&bad[i], 1)), 0);
    let k = pga.components().len();
    let mut coefficients = vec![0.1; k];
    coefficients[pick % k] = value;
    assert!(is_invalid_input(&pga.synthesize(&coefficients)));
    let batch = pga.batch();
    assert_eq!(invalid_sample(batch.project(&bad)), i);
    let clean = vec![0.1; k];
    let lists: Vec<&[f64]> = vec![&clean, &coefficients];
    assert!(is_invalid_input(
        &batch.synthesize(&lists, Synthesis::elements())
    ));
    // From parts: each float of the mean, a direction, the variances.
    let parts = |mean: G, components: Vec<G::Tangent>, eigenvalues: Vec<f64>, total: f64| {
        Pga::from_parts(mean, Metric::frobenius(), components, eigenvalues, total)
    };
    let (mean, components, eigenvalues) = (
        pga.mean().clone(),
        pga.components().to_vec(),
        pga.eigenvalues().to_vec(),
    );
    let total = pga.total_variance();
    assert!(parts(mean.clone(), components.clone(), eigenvalues.clone(), total).is_ok());
    assert_eq!(
        invalid_sample(parts(
            bad[i].clone(),
            components.clone(),
            eigenvalues.clone(),
            total
        )),
        0
    );
    let mut bad_components = components.clone();
    bad_components[pick % k] = poisoned(bad_components[pick % k].clone(), coordinate, value);
    assert!(is_invalid_input(&parts(
        mean.clone(),
        bad_components,
        eigenvalues.clone(),
        total
    )));
    let mut bad_eigenvalues = eigenvalues.clone();
    bad_eigenvalues[pick % k] = value;
    assert!(is_invalid_input(&parts(
        mean.clone(),
        components.clone(),
        bad_eigenvalues,
        total
    )));
    assert!(is_invalid_input(&parts(
        mean,
        components,
        eigenvalues,
        value
    )));
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(32))]

    #[test]
    fn so3(samples in samples::<SO3>(), pick in 0usize..8, coordinate in 0usize..3, value in non_finite()) {
        check_means(&samples, pick, coordinate, value);
        check_pga(&samples, pick, coordinate, value);
    }

    #[test]
    fn gt(samples in samples::<GT>(), pick in 0usize..8, coordinate in 0usize..6, value in non_finite()) {
        check_means(&samples, pick, coordinate, value);
        check_pga(&samples, pick, coordinate, value);
    }

    #[test]
    fn power(samples in samples::<Power<GT>>(), pick in 0usize..8, coordinate in 0usize..24, value in non_finite()) {
        check_means(&samples, pick, coordinate, value);
        check_pga(&samples, pick, coordinate, value);
        let i = pick % samples.len();
        let mut weights = vec![1.0; samples.len()];
        weights[i] = value;
        assert_eq!(bad_weight(karcher_mean_of_power(&samples, Some(&weights), &MeanOptions::default(), &ScalarKernels)), i);
        let mut bad = samples.clone();
        bad[i] = broken(&samples[i], coordinate, value);
        assert_eq!(invalid_sample(karcher_mean_of_power(&bad, None, &MeanOptions::default(), &ScalarKernels)), i);
        let options = MeanOptions { tolerance: value, ..MeanOptions::default() };
        assert!(is_invalid_option(&karcher_mean_of_power(&samples, None, &options, &ScalarKernels)));
        // A start with fewer factors than the samples (this used to panic).
        let short = Power::new(samples[0].factors()[..1].to_vec());
        let options = MeanOptions { start: MeanStart::Given(short), ..MeanOptions::default() };
        assert!(is_invalid_option(&karcher_mean_of_power(&samples, None, &options, &ScalarKernels)));
    }

    #[test]
    fn closed_form_means(u in proptest::collection::vec(-2.0f64..2.0, 3..6), pick in 0usize..8, value in non_finite()) {
        let ga: Vec<GA> = u.iter().map(|&u| GA::new(u, u.exp()).unwrap()).collect();
        let gs: Vec<GS> = u.iter().map(|&u| GS::new(u.exp()).unwrap()).collect();
        let i = pick % u.len();
        let mut weights = vec![1.0; u.len()];
        weights[i] = value;
        assert_eq!(bad_weight(ga_mean(&ga, Some(&weights))), i);
        assert_eq!(bad_weight(gs_mean(&gs, Some(&weights))), i);
        let (mut bad_ga, mut bad_gs) = (ga.clone(), gs.clone());
        bad_ga[i] = broken(&ga[i], pick, value);
        bad_gs[i] = broken(&gs[i], 0, value);
        assert_eq!(invalid_sample(ga_mean(&bad_ga, None)), i);
        assert_eq!(invalid_sample(gs_mean(&bad_gs, None)), i);
    }
}

/// Weights near `f64::MAX` used to overflow their sum to infinity, which
/// made every normalized weight 0 and the "mean" the first sample.
#[test]
fn huge_weights_are_scaled_not_overflowed() {
    let samples = [GS::new(1.0).unwrap(), GS::new(4.0).unwrap()];
    let huge = [f64::MAX, f64::MAX];
    for mean in [
        gs_mean(&samples, Some(&huge)).unwrap(),
        approximate_mean(&samples, Some(&huge)).unwrap(),
        karcher_mean(&samples, Some(&huge), &MeanOptions::default())
            .unwrap()
            .mean,
    ] {
        assert!((mean.scale() - 2.0).abs() < 1e-14, "{mean:?}");
    }
    let tiny = [
        f64::MIN_POSITIVE * f64::EPSILON,
        3.0 * f64::MIN_POSITIVE * f64::EPSILON,
    ];
    let mean = gs_mean(&samples, Some(&tiny)).unwrap();
    assert!(
        (mean.scale() - 4f64.powf(0.75)).abs() < 1e-14,
        "subnormal weights: {mean:?}"
    );
}

/// V ratios beyond the floating-point range (1e-300 against 1e300): the
/// closed-form G_A mean stays finite where `r g(r)` used to be `inf * 0`.
#[test]
fn ga_mean_of_extreme_scales_is_finite_and_balanced() {
    let samples = [GA::new(1.0, 1e-300).unwrap(), GA::new(-1.0, 1e300).unwrap()];
    let mean = ga_mean(&samples, None).unwrap();
    mean.validate().unwrap();
    let balance: Vector2<f64> = samples.iter().map(|p| mean.between(p).log()).sum();
    assert!(balance.norm() < 1e-10 * 690.0, "{balance}");
}

/// Finite coefficients so large that `mu exp(sum a_k V_k)` overflows are an
/// error, not an element full of infinities.
#[test]
fn overflowing_synthesis_is_an_error() {
    let samples: Vec<GA> = [0.1f64, -0.2, 0.4]
        .iter()
        .map(|&v| GA::new(v * 3.0, v.exp()).unwrap())
        .collect();
    let pga = Pga::fit(&samples, &PgaOptions::default()).unwrap().pga;
    let huge = vec![1e300; pga.components().len()];
    assert!(matches!(
        pga.synthesize(&huge),
        Err(StatsError::InvalidInput(_))
    ));
    let lists: Vec<&[f64]> = vec![&huge];
    assert!(matches!(
        pga.batch().synthesize(&lists, Synthesis::elements()),
        Err(StatsError::InvalidInput(_))
    ));
    let far = geodesic_path(&samples[0], &samples[1], &[1e300]);
    assert!(matches!(far, Err(StatsError::InvalidInput(_))), "{far:?}");
}
