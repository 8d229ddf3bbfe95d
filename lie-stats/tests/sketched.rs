//! Statistics whose memory does not grow with the population: the PGA fit
//! by a randomized range finder (`Pga::fit` on `PgaRoute::Sketched`) against
//! the exact fit, and the Karcher mean by passes over a batch source
//! (`karcher_mean_batches`) against `karcher_mean`. The tolerances are the
//! bounds of `docs/math.md` section 14a.

mod common;

use lie_groups::testing::SplitMix64;
use lie_groups::{LieGroup, LieGroupExt, Metric, Power, Rn, SO3};
use lie_stats::{
    ComponentCount, MeanOptions, MeanStart, Pga, PgaOptions, PgaRoute, RangeFinder, SketchOptions,
    StatsError, karcher_mean, karcher_mean_batches,
};
use nalgebra::DVector;
use proptest::prelude::*;
use std::ops::Range;

const EPS: f64 = f64::EPSILON;

/// `gamma_m = m eps / (1 - m eps)`, the bound on the relative rounding of a
/// sum of `m` products (Higham, Lemma 3.1).
fn gamma(m: usize) -> f64 {
    let m = m as f64 * EPS;
    m / (1.0 - m)
}

/// `n` samples of `R^d` about 0, `x_i = sum_k c_ik sqrt(v_k) e_k` with the
/// `e_k` orthonormal (Gram-Schmidt of uniform vectors) and the `c_ik`
/// uniform of unit variance: variances near `v`, exactly of rank `v.len()`.
fn population(n: usize, d: usize, variances: &[f64], seed: u64) -> Vec<Rn> {
    let mut numbers = SplitMix64(seed);
    let mut directions: Vec<DVector<f64>> = Vec::new();
    for _ in variances {
        let mut e = DVector::from_fn(d, |_, _| numbers.next_signed());
        for _ in 0..2 {
            for f in &directions {
                let along = f.dot(&e);
                e -= f * along;
            }
        }
        directions.push(e.normalize());
    }
    (0..n)
        .map(|_| {
            let mut x = DVector::zeros(d);
            for (e, v) in directions.iter().zip(variances) {
                x += e * (numbers.next_signed() * 3f64.sqrt() * v.sqrt());
            }
            Rn::new(x)
        })
        .collect()
}

/// A source of the samples that records the ranges asked for.
fn source<'a, G: Clone + std::fmt::Debug>(
    samples: &'a [G],
    asked: &'a mut Vec<Range<usize>>,
) -> impl FnMut(Range<usize>) -> Result<Vec<G>, StatsError<G>> + 'a {
    move |range| {
        asked.push(range.clone());
        Ok(samples[range].to_vec())
    }
}

type Fitted<G> = (Pga<G>, Vec<Vec<f64>>);

fn sketched<G: LieGroupExt<Scalar = f64> + lie_groups::Factored>(
    samples: &[G],
    options: &PgaOptions<G>,
    sketch: &SketchOptions,
) -> Result<Fitted<G>, StatsError<G>> {
    let mut asked = Vec::new();
    common::fit_produced(
        samples.len(),
        options,
        PgaRoute::Sketched(*sketch),
        source(samples, &mut asked),
    )
}

/// Every variance of the exact fit about the same mean.
fn exact_variances(samples: &[Rn], mean: &Rn) -> (Vec<f64>, f64) {
    let options = PgaOptions {
        mean: Some(mean.clone()),
        ..PgaOptions::default()
    };
    let mut asked = Vec::new();
    let (pga, _) = common::fit_produced(
        samples.len(),
        &options,
        PgaRoute::Exact,
        source(samples, &mut asked),
    )
    .unwrap();
    (pga.eigenvalues().to_vec(), pga.total_variance())
}

/// Halko, Martinsson & Tropp (2011), Corollary 10.10: the expected
/// spectral norm of `(I - Q Q^T) X` with `k` directions, oversampling
/// `p >= 2` and `q` power iterations, from `X`'s singular values `sigma`.
fn expected_range_error(sigma: &[f64], k: usize, p: usize, q: usize) -> f64 {
    let e = (2 * q + 1) as f64;
    let (kf, pf) = (k as f64, p as f64);
    let next = sigma.get(k).copied().unwrap_or(0.0);
    let tail: f64 = sigma.iter().skip(k).map(|s| s.powf(2.0 * e)).sum();
    ((1.0 + (kf / (pf - 1.0)).sqrt()) * next.powf(e)
        + std::f64::consts::E * (kf + pf).sqrt() / pf * tail.sqrt())
    .powf(1.0 / e)
}

/// The rounding of the sketched and exact variances (`docs/math.md` 14a):
/// each Gram or sketch entry is a sum of at most `n + d` products, each
/// relatively rounded by `gamma_(n + d)`, summed over the `l` columns.
fn rounding(n: usize, d: usize, l: usize, total: f64) -> f64 {
    4.0 * gamma(n + d) * l as f64 * total
}

/// The sketched variances against the exact ones: never above (Cauchy
/// interlacing: they are the eigenvalues of `Q^T X X^T Q`), and below by
/// at most `2 sqrt(lambda_j) eps + eps^2` with `eps` the range error
/// (Weyl's inequality for singular values, `docs/math.md` 14a). The range
/// error is taken as 10 times its expectation (Markov: a fixed seed
/// exceeds it with probability at most 1/10 a priori).
#[test]
fn variances_are_within_the_range_finders_bound() {
    let mut variances = vec![1.0, 0.7, 0.5, 0.35, 0.25, 0.18, 0.12, 0.08, 0.05, 0.03];
    variances.extend(std::iter::repeat_n(1e-6, 190));
    let (n, d) = (300, 400);
    let samples = population(n, d, &variances, 11);
    let mean = Rn::new(DVector::zeros(d));
    let (exact, total) = exact_variances(&samples, &mean);
    let sigma: Vec<f64> = exact.iter().map(|v| v.sqrt()).collect();
    for (k, q, seed) in [(10, 0, 1), (10, 1, 2), (10, 2, 3), (5, 2, 4), (3, 1, 5)] {
        let sketch = SketchOptions {
            power_iterations: q,
            seed,
            ..SketchOptions::default()
        };
        let options = PgaOptions {
            components: ComponentCount::Count(k),
            mean: Some(mean.clone()),
            ..PgaOptions::default()
        };
        let (pga, _) = sketched(&samples, &options, &sketch).unwrap();
        assert_eq!(pga.total_variance(), total);
        let l = k + sketch.oversampling;
        let range = 10.0 * expected_range_error(&sigma, k, sketch.oversampling, q);
        let slack = rounding(n, d, l, total);
        for (j, (&found, &truth)) in pga.eigenvalues().iter().zip(&exact).enumerate() {
            let below = 2.0 * truth.sqrt() * range + range * range;
            assert!(
                found <= truth + slack,
                "k {k} q {q} j {j}: {found} above {truth}"
            );
            assert!(
                truth - found <= below + slack,
                "k {k} q {q} j {j}: {found} vs {truth}, bound {below}"
            );
        }
    }
}

/// An exactly rank-`r` population and `l >= r`: `X Omega` spans the range
/// of `X`, so the variances are the exact ones to rounding and the
/// directions too, to rounding over the eigengap (Davis-Kahan). More
/// components than the rank are refused as the exact fit refuses them.
#[test]
fn a_population_of_rank_r_is_found_to_rounding() {
    let variances = [4.0, 2.0, 1.0, 0.5, 0.25, 0.125];
    let (n, d) = (200, 300);
    let samples = population(n, d, &variances, 5);
    let mean = Rn::new(DVector::zeros(d));
    let (exact, total) = exact_variances(&samples, &mean);
    let exact_options = PgaOptions {
        components: ComponentCount::Count(4),
        mean: Some(mean.clone()),
        ..PgaOptions::default()
    };
    let mut asked = Vec::new();
    let (reference, _) = common::fit_produced(
        n,
        &exact_options,
        PgaRoute::Exact,
        source(&samples, &mut asked),
    )
    .unwrap();
    for (oversampling, q) in [(2, 0), (2, 2), (5, 1)] {
        let sketch = SketchOptions {
            oversampling,
            power_iterations: q,
            ..SketchOptions::default()
        };
        let (pga, _) = sketched(&samples, &exact_options, &sketch).unwrap();
        let slack = rounding(n, d, 4 + oversampling, total);
        for j in 0..4 {
            let (found, truth) = (pga.eigenvalues()[j], exact[j]);
            assert!((found - truth).abs() <= slack, "{found} {truth}");
            let gap = (exact[j] - exact[j + 1]).min(if j > 0 {
                exact[j - 1] - exact[j]
            } else {
                f64::INFINITY
            });
            let moved = (&pga.components()[j] - &reference.components()[j]).norm();
            assert!(moved <= 2.0 * slack / (gap - 2.0 * slack), "{j}: {moved}");
        }
        let too_many = PgaOptions {
            components: ComponentCount::Count(7),
            ..exact_options.clone()
        };
        let refused = sketched(&samples, &too_many, &sketch).unwrap_err();
        assert!(
            matches!(refused, StatsError::TooManyComponents { requested: 7, .. }),
            "{refused:?}"
        );
    }
}

/// Sample `i`'s coefficients are `sqrt(n) (Q^T x_i) . u_k` and `project`'s
/// are `<t_i, M^(-1/2) Q u_k>_M`: the same number in two orders, so within
/// `|t_i| (2 gamma_(d + l) sqrt(l) + 2 gamma_d + 8 eps)` (`|Q|_F = sqrt(l)`;
/// the last terms for the metric's scaling and the two logs' rounding).
fn assert_coefficients_are_projections<G>(samples: &[G], options: &PgaOptions<G>, k: usize)
where
    G: LieGroupExt<Scalar = f64> + lie_groups::Factored,
{
    let sketch = SketchOptions::default();
    let (pga, coefficients) = sketched(samples, options, &sketch).unwrap();
    assert_eq!(coefficients.len(), samples.len());
    let d = pga.mean().dim();
    let l = (k + sketch.oversampling).min(d).min(samples.len());
    for (sample, found) in samples.iter().zip(&coefficients) {
        let projected = pga.project(sample).unwrap();
        assert_eq!(found.len(), k);
        let t = pga.mean().between(sample).log();
        let norm = pga.metric().inner(pga.mean(), &t, &t).sqrt();
        let bound = norm * (2.0 * gamma(d + l) * (l as f64).sqrt() + 2.0 * gamma(d) + 8.0 * EPS);
        for (a, b) in found.iter().zip(&projected) {
            assert!((a - b).abs() <= bound, "{a} {b} {bound}");
        }
    }
}

#[test]
fn coefficients_are_the_projections_of_the_fitted_analysis() {
    let variances: Vec<f64> = (0..40).map(|j| 0.8f64.powi(j)).collect();
    let samples = population(150, 90, &variances, 3);
    let options = PgaOptions {
        components: ComponentCount::Count(6),
        mean: Some(Rn::new(DVector::from_element(90, 0.25))),
        ..PgaOptions::default()
    };
    assert_coefficients_are_projections(&samples, &options, 6);
    // SO(3)^30 (the metric weighs the coordinates) about a rotated mean.
    let mut numbers = SplitMix64(9);
    let rotations: Vec<Power<SO3>> = (0..130)
        .map(|_| Power::exp(&DVector::from_fn(90, |_, _| 0.4 * numbers.next_signed())))
        .collect();
    let mean = Power::exp(&DVector::from_fn(90, |j, _| 0.01 * j as f64));
    let options = PgaOptions {
        components: ComponentCount::Count(5),
        mean: Some(mean),
        metric: Metric::frobenius(),
        ..PgaOptions::default()
    };
    assert_coefficients_are_projections(&rotations, &options, 5);
}

/// Two runs give the same bits, and each reads the samples `q + 2` times in
/// ranges of at most 64, in order.
#[test]
fn the_fit_is_deterministic_and_reads_the_samples_q_plus_2_times() {
    let variances: Vec<f64> = (0..30).map(|j| 0.7f64.powi(j)).collect();
    let samples = population(150, 200, &variances, 8);
    let options = PgaOptions {
        components: ComponentCount::Count(4),
        mean: Some(Rn::new(DVector::zeros(200))),
        ..PgaOptions::default()
    };
    for q in [0, 3] {
        let sketch = SketchOptions {
            power_iterations: q,
            ..SketchOptions::default()
        };
        let mut asked = Vec::new();
        let first = common::fit_produced(
            150,
            &options,
            PgaRoute::Sketched(sketch),
            source(&samples, &mut asked),
        )
        .unwrap();
        let one = [0..64, 64..128, 128..150];
        assert_eq!(asked.len(), (q + 2) * 3);
        assert!(asked.chunks(3).all(|pass| pass == one));
        let second = sketched(&samples, &options, &sketch).unwrap();
        assert_eq!(first, second);
        let other = SketchOptions { seed: 99, ..sketch };
        assert_ne!(sketched(&samples, &options, &other).unwrap().1, first.1);
    }
}

/// Errors: a bad sample in a later pass, named by its index; a short
/// batch; no mean; component counts the sketch cannot give.
#[test]
fn a_sketched_fit_reports_bad_samples_batches_and_options() {
    let samples = population(130, 20, &[1.0, 0.5, 0.2], 4);
    let mean = Rn::new(DVector::zeros(20));
    let options = PgaOptions {
        components: ComponentCount::Count(2),
        mean: Some(mean.clone()),
        ..PgaOptions::default()
    };
    let sketch = SketchOptions::default();
    // Sample 100 turns bad in the third pass (the second power iteration).
    let mut calls = 0;
    let poisoned = common::fit_produced(130, &options, PgaRoute::Sketched(sketch), |range| {
        calls += 1;
        let mut batch = samples[range.clone()].to_vec();
        if calls > 6 && range.contains(&100) {
            batch[100 - range.start] = Rn::new(DVector::from_element(20, f64::NAN));
        }
        Ok::<_, StatsError<Rn>>(batch)
    });
    assert!(
        matches!(poisoned, Err(StatsError::InvalidSample { index: 100, .. })),
        "{poisoned:?}"
    );
    let short = common::fit_produced(130, &options, PgaRoute::Sketched(sketch), |range| {
        Ok::<_, StatsError<Rn>>(samples[range.start..range.end.min(129)].to_vec())
    });
    assert!(
        matches!(short, Err(StatsError::InvalidInput(ref m)) if m.contains("1 samples for indices 128..130")),
        "{short:?}"
    );
    let without_mean = PgaOptions {
        mean: None,
        ..options.clone()
    };
    let error = sketched(&samples, &without_mean, &sketch).unwrap_err();
    assert!(matches!(error, StatsError::InvalidOption(ref m) if m.contains("mean")));
    for components in [
        ComponentCount::All,
        ComponentCount::VarianceFraction(0.9),
        ComponentCount::Count(0),
    ] {
        let asked = PgaOptions {
            components,
            ..options.clone()
        };
        let error = sketched(&samples, &asked, &sketch).unwrap_err();
        assert!(matches!(error, StatsError::InvalidOption(_)), "{error:?}");
    }
    // More than the dimension (20), more than the samples (5).
    let error = sketched(
        &samples,
        &PgaOptions {
            components: ComponentCount::Count(21),
            ..options.clone()
        },
        &sketch,
    );
    assert_eq!(
        error.unwrap_err(),
        StatsError::TooManyComponents {
            requested: 21,
            available: 20
        }
    );
    let error = sketched(
        &samples[..5],
        &PgaOptions {
            components: ComponentCount::Count(6),
            ..options.clone()
        },
        &sketch,
    );
    assert_eq!(
        error.unwrap_err(),
        StatsError::TooManyComponents {
            requested: 6,
            available: 5
        }
    );
    // Beyond the rank (3) within `min(n, d)`: as the exact fit refuses it.
    let error = sketched(
        &samples,
        &PgaOptions {
            components: ComponentCount::Count(4),
            ..options.clone()
        },
        &sketch,
    );
    assert!(
        matches!(
            error,
            Err(StatsError::TooManyComponents { requested: 4, .. })
        ),
        "{error:?}"
    );
    let error = sketched(&samples[..1], &options, &sketch);
    assert!(matches!(error, Err(StatsError::TooFewSamples { .. })));
}

/// Random SO(3)^m samples, tangents uniform in `[-scale, scale)`.
fn rotations(n: usize, m: usize, scale: f64, seed: u64) -> Vec<Power<SO3>> {
    let mut numbers = SplitMix64(seed);
    (0..n)
        .map(|_| {
            Power::exp(&DVector::from_fn(3 * m, |_, _| {
                scale * numbers.next_signed()
            }))
        })
        .collect()
}

fn mean_batches<G: LieGroupExt<Scalar = f64> + lie_groups::Factored>(
    samples: &[G],
    weights: Option<&[f64]>,
    options: &MeanOptions<G>,
) -> Result<lie_stats::MeanResult<G>, StatsError<G>> {
    karcher_mean_batches(samples.len(), weights, options, |range| {
        Ok(samples[range].to_vec())
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(16))]

    /// The streamed mean adds the same logs in the same order as
    /// `karcher_mean`: the same result (or error), bit for bit, for every
    /// start, with and without weights.
    #[test]
    fn the_streamed_mean_is_karcher_mean(
        n in 1usize..200,
        seed in any::<u64>(),
        weighted in any::<bool>(),
        start in 0usize..3,
    ) {
        let samples = rotations(n, 4, 0.8, seed);
        let mut numbers = SplitMix64(seed ^ 1);
        let weights: Vec<f64> = (0..n).map(|_| numbers.next_f64()).collect();
        let weights = weighted.then_some(weights.as_slice());
        let options = MeanOptions {
            start: match start {
                0 => MeanStart::FirstSample,
                1 => MeanStart::ExpOfMeanLog,
                _ => MeanStart::Given(samples[n / 2].clone()),
            },
            ..MeanOptions::default()
        };
        let held = karcher_mean(&samples, weights, &options);
        prop_assert_eq!(mean_batches(&samples, weights, &options), held);
    }
}

/// Non-convergence is an error with the last estimate, as `karcher_mean`'s.
#[test]
fn a_streamed_mean_that_does_not_converge_says_so() {
    let samples = rotations(100, 3, 1.0, 2);
    let options = MeanOptions {
        max_iterations: 2,
        tolerance: 1e-300,
        ..MeanOptions::default()
    };
    let error = mean_batches(&samples, None, &options).unwrap_err();
    assert!(
        matches!(error, StatsError::NotConverged { iterations: 2, .. }),
        "{error:?}"
    );
    assert_eq!(Err(error), karcher_mean(&samples, None, &options));
}

/// A streamed mean names a bad sample by its index and passes the source's
/// own error on; no samples is an error.
#[test]
fn a_streamed_mean_reports_bad_samples_and_sources() {
    let mut samples = rotations(150, 2, 0.5, 3);
    let options = MeanOptions::default();
    let mut bad = samples[0].factors().to_vec();
    bad[1] = SO3::from_matrix_unchecked(nalgebra::Matrix3::from_element(f64::NAN));
    samples[140] = Power::new(bad);
    let error = mean_batches(&samples, None, &options).unwrap_err();
    assert!(
        matches!(error, StatsError::InvalidSample { index: 140, .. }),
        "{error:?}"
    );
    let failing = karcher_mean_batches(150, None, &options, |range| {
        if range.start >= 64 {
            Err(StatsError::InvalidInput(format!("source {}", range.start)))
        } else {
            Ok(samples[range].to_vec())
        }
    });
    assert_eq!(
        failing.unwrap_err(),
        StatsError::InvalidInput("source 64".to_string())
    );
    let empty =
        karcher_mean_batches::<SO3, StatsError<SO3>>(0, None, &MeanOptions::default(), |_| {
            Ok(Vec::new())
        });
    assert_eq!(empty.unwrap_err(), StatsError::Empty);
}

/// The sketched fit pass by pass, each pass summed over `partitions` (in
/// the order given) and merged.
fn partitioned(
    samples: &[Rn],
    options: &PgaOptions<Rn>,
    sketch: &SketchOptions,
    partitions: &[Range<usize>],
) -> Fitted<Rn> {
    let mut finder = RangeFinder::new(samples.len(), options, sketch).unwrap();
    loop {
        let mut merged = finder.sums();
        for range in partitions {
            let mut part = finder.sums();
            for first in range.clone().step_by(40) {
                let end = (first + 40).min(range.end);
                finder.add(&mut part, first, &samples[first..end]).unwrap();
            }
            merged.merge(part);
        }
        if finder.is_final_pass() {
            return finder.finish(merged).unwrap();
        }
        finder.end_pass(merged).unwrap();
    }
}

/// Partitions at the batch boundaries (64), merged in order, add the same
/// products in the same order as the whole fit: the same variances,
/// directions and coefficients, bit for bit; the total variance's squares
/// are summed per partition, so it moves by reordering only (`gamma_n T`).
/// Partitions elsewhere (one of one sample, merged out of order) reorder
/// the sums of `Y`, entries relatively within `gamma_n`; through the QR that
/// is amplified by at most `Y`'s condition, `(sigma_1 / sigma_l)^(2q+1)`
/// times `Omega`'s (below 40 here), so the variances agree to `1e-9`.
#[test]
fn partitions_merge_into_the_whole_fit() {
    let variances: Vec<f64> = (0..30).map(|j| 0.85f64.powi(j)).collect();
    let samples = population(150, 60, &variances, 21);
    let options = PgaOptions {
        components: ComponentCount::Count(3),
        mean: Some(Rn::new(DVector::from_element(60, 0.1))),
        ..PgaOptions::default()
    };
    let sketch = SketchOptions {
        oversampling: 5,
        power_iterations: 1,
        ..SketchOptions::default()
    };
    let (whole, coefficients) = sketched(&samples, &options, &sketch).unwrap();
    // Rounded as the whole fit is: `add` in batches of 40 is not 64, so
    // these partitions use batches of 64 within them.
    let mut finder = RangeFinder::new(150, &options, &sketch).unwrap();
    let aligned = loop {
        let mut merged = finder.sums();
        for range in [0..64, 64..128, 128..150] {
            let mut part = finder.sums();
            finder.add(&mut part, range.start, &samples[range]).unwrap();
            merged.merge(part);
        }
        if finder.is_final_pass() {
            break finder.finish(merged).unwrap();
        }
        finder.end_pass(merged).unwrap();
    };
    assert_eq!(aligned.0.eigenvalues(), whole.eigenvalues());
    assert_eq!(aligned.0.components(), whole.components());
    assert_eq!(aligned.1, coefficients);
    let total = whole.total_variance();
    assert!((aligned.0.total_variance() - total).abs() <= gamma(150) * total);
    for partitions in [vec![0..30, 30..31, 31..150], vec![100..150, 0..100]] {
        let (pga, found) = partitioned(&samples, &options, &sketch, &partitions);
        for (a, b) in pga.eigenvalues().iter().zip(whole.eigenvalues()) {
            assert!((a - b).abs() <= 1e-9 * b, "{partitions:?}: {a} {b}");
        }
        for (a, b) in found.iter().flatten().zip(coefficients.iter().flatten()) {
            assert!(
                (a - b).abs() <= 1e-9 * total.sqrt() * 150f64.sqrt(),
                "{a} {b}"
            );
        }
    }
}

/// The pass-by-pass fit refuses sums that are not one pass's over every
/// sample once, and samples beyond the count.
#[test]
fn a_range_finder_refuses_incomplete_or_foreign_sums() {
    let samples = population(100, 10, &[1.0, 0.5], 2);
    let options = PgaOptions {
        components: ComponentCount::Count(1),
        mean: Some(Rn::new(DVector::zeros(10))),
        ..PgaOptions::default()
    };
    let mut finder = RangeFinder::new(100, &options, &SketchOptions::default()).unwrap();
    let mut part = finder.sums();
    finder.add(&mut part, 0, &samples[..60]).unwrap();
    let error = finder.end_pass(part.clone()).unwrap_err();
    assert!(error.to_string().contains("over 60 samples"), "{error}");
    assert!(finder.add(&mut part, 60, &samples[..60]).is_err());
    let mut bad = samples[70..80].to_vec();
    bad[3] = Rn::new(DVector::from_element(10, f64::INFINITY));
    let error = finder.add(&mut part, 70, &bad).unwrap_err();
    assert!(
        matches!(error, StatsError::InvalidSample { index: 73, .. }),
        "{error:?}"
    );
    finder.add(&mut part, 60, &samples[60..]).unwrap();
    let stale = finder.sums();
    finder.end_pass(part).unwrap();
    let mut wrong = stale;
    assert!(finder.add(&mut wrong, 0, &samples[..1]).is_err());
    assert!(!finder.is_final_pass());
}

/// Partial sums that do not make up one pass of this fit are refused when
/// the pass ends (never a wrong fit, never a panic): a partition summed
/// twice with another missed, a stale partition of the previous pass, and
/// sums of another fit (another width).
#[test]
fn stale_overlapping_and_foreign_sums_are_refused() {
    let variances: Vec<f64> = (0..20).map(|j| 0.8f64.powi(j)).collect();
    let samples = population(100, 40, &variances, 5);
    let options = PgaOptions {
        components: ComponentCount::Count(3),
        mean: Some(Rn::new(DVector::zeros(40))),
        ..PgaOptions::default()
    };
    let sketch = SketchOptions::default();
    let sums_of = |finder: &mut RangeFinder<Rn>, range: Range<usize>| {
        let mut part = finder.sums();
        finder.add(&mut part, range.start, &samples[range]).unwrap();
        part
    };
    // 0..50 twice, 50..100 missed: the right count, the wrong samples.
    let mut finder = RangeFinder::new(100, &options, &sketch).unwrap();
    let mut merged = sums_of(&mut finder, 0..50);
    merged.merge(sums_of(&mut finder, 0..50));
    let refused = finder.end_pass(merged).unwrap_err();
    assert!(
        refused
            .to_string()
            .contains("miss or repeat samples from index 50"),
        "{refused}"
    );
    // A partition of the first pass merged into the second's sums.
    let mut finder = RangeFinder::new(100, &options, &sketch).unwrap();
    let stale = sums_of(&mut finder, 50..100);
    let mut merged = sums_of(&mut finder, 0..50);
    merged.merge(sums_of(&mut finder, 50..100));
    finder.end_pass(merged).unwrap();
    let mut merged = sums_of(&mut finder, 0..50);
    merged.merge(stale);
    let refused = finder.end_pass(merged).unwrap_err();
    assert!(refused.to_string().contains("sums of pass 0"), "{refused}");
    // Sums of a fit of another width, merged or added to.
    let wide = SketchOptions {
        oversampling: 12,
        ..sketch
    };
    let mut other = RangeFinder::new(100, &options, &wide).unwrap();
    let mut finder = RangeFinder::new(100, &options, &sketch).unwrap();
    let mut merged = sums_of(&mut finder, 0..50);
    merged.merge(sums_of(&mut other, 50..100));
    assert!(
        finder
            .end_pass(merged)
            .unwrap_err()
            .to_string()
            .contains("merged into")
    );
    let mut foreign = other.sums();
    assert!(finder.add(&mut foreign, 0, &samples[..10]).is_err());
}
